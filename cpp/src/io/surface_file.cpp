#include "velogrow/io/surface_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

#include "velogrow/core/errors.hpp"

namespace velogrow {

namespace {

bool ends_with_nocase(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size())
    return false;
  const std::string_view tail = s.substr(s.size() - suffix.size());
  for (std::size_t k = 0; k < suffix.size(); ++k) {
    char c = tail[k];
    if (c >= 'A' && c <= 'Z')
      c = static_cast<char>(c - 'A' + 'a');
    if (c != suffix[k])
      return false;
  }
  return true;
}

std::string reason(int err) {
  return std::strerror(err);
}

/// Closes the file on every path out of a function.
struct FileCloser {
  std::FILE *f;
  ~FileCloser() {
    if (f)
      std::fclose(f);
  }
};

std::string read_file(const std::string &path) {
  errno = 0;
  FileCloser file{std::fopen(path.c_str(), "rb")};
  if (!file.f)
    throw IoError("cannot open surface file '" + path + "': " + reason(errno));
  // A device or pipe may never end (/dev/zero would fill memory).
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError("cannot read surface file '" + path + "': not a regular file");
  std::string data;
  char buf[1 << 16];
  for (;;) {
    const std::size_t got = std::fread(buf, 1, sizeof buf, file.f);
    data.append(buf, got);
    if (got < sizeof buf) {
      if (std::ferror(file.f)) {
        const int err = errno;
        throw IoError("cannot read surface file '" + path + "': " + reason(err));
      }
      break;
    }
  }
  return data;
}

void write_file_atomically(const std::string &path, const std::string &data) {
  const std::string tmp = path + ".tmp";
  bool created = false; // only remove a temporary file this call made
  auto fail = [&](const std::string &what, const std::string &why) {
    std::error_code ignored;
    if (created)
      std::filesystem::remove(tmp, ignored);
    throw IoError("cannot write surface file '" + path + "': " + what + ": " + why);
  };
  errno = 0;
  std::FILE *f = std::fopen(tmp.c_str(), "wb");
  if (!f)
    fail("cannot create '" + tmp + "'", reason(errno));
  created = true;
  bool ok = std::fwrite(data.data(), 1, data.size(), f) == data.size() && std::fflush(f) == 0;
  int err = errno;
#if defined(__unix__) || defined(__APPLE__)
  // Make the data durable before the rename makes it visible.
  if (ok && ::fsync(::fileno(f)) != 0) {
    ok = false;
    err = errno;
  }
#endif
  if (std::fclose(f) != 0 && ok) {
    ok = false;
    err = errno;
  }
  if (!ok)
    fail("writing '" + tmp + "' failed", reason(err));
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    fail("cannot rename '" + tmp + "' to it", ec.message());
}

} // namespace

bool is_text_surface_path(std::string_view path) {
  return ends_with_nocase(path, ".txt") || ends_with_nocase(path, ".vgt");
}

void save_surface(const Surface &s, const std::string &path) {
  // Encode first: an unsound surface must not replace a good file.
  const std::string data = is_text_surface_path(path) ? serialize_text(s) : serialize_binary(s);
  write_file_atomically(path, data);
}

Surface load_surface(const std::string &path) {
  const std::string data = read_file(path);
  const std::string_view view(data);
  if (view.starts_with(kBinaryMagic))
    return deserialize_binary(view, path);
  if (view.starts_with(kTextHeader))
    return deserialize_text(view, path);
  // Neither signature: report in the format the name suggests.
  return is_text_surface_path(path) ? deserialize_text(view, path) : deserialize_binary(view, path);
}

} // namespace velogrow
