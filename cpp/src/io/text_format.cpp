#include "velogrow/io/text_format.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <type_traits>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/utf8.hpp"
#include "velogrow/io/surface_state.hpp"
#include "velogrow/ops/active.hpp"

namespace velogrow {

namespace {

/// Bytes a point line takes at least ("pt", index, 14 floats, boundary,
/// valence, 17 separators and the newline), to bound num_points.
constexpr std::size_t kMinPointLineBytes = 36;

template <class T> void put(std::string &out, T v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string encode_name(std::string_view name) {
  static constexpr char hex[] = "0123456789ABCDEF";
  std::string out;
  for (char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c <= 0x20 || c >= 0x7f || c == '%') {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

bool is_space(char c) {
  return c == ' ' || c == '\t';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front()))
    s.remove_prefix(1);
  while (!s.empty() && is_space(s.back()))
    s.remove_suffix(1);
  return s;
}

/// Whitespace-separated tokens of one line, read front to back.
class Tokens {
public:
  explicit Tokens(std::string_view line) : rest_(line) {}
  std::string_view next() {
    rest_ = trim(rest_);
    std::size_t k = 0;
    while (k < rest_.size() && !is_space(rest_[k]))
      ++k;
    const std::string_view t = rest_.substr(0, k);
    rest_.remove_prefix(k);
    return t;
  }
  std::size_t count() const {
    Tokens copy = *this;
    std::size_t c = 0;
    while (!copy.next().empty())
      ++c;
    return c;
  }

private:
  std::string_view rest_;
};

template <class What> std::string describe(const What &what) {
  if constexpr (std::is_invocable_v<const What &>)
    return what();
  else
    return std::string(what);
}

class Parser {
public:
  Parser(std::string_view text, std::string_view source) : text_(text), src_(source) {}

  [[noreturn]] void fail(const std::string &msg) const {
    throw FormatError(std::string(src_) + ": line " + std::to_string(line_no_) + ": " + msg);
  }
  [[noreturn]] void fail_anywhere(const std::string &msg) const {
    throw FormatError(std::string(src_) + ": " + msg);
  }

  /// Next line that is neither blank nor a comment; false at the end.
  bool next_line(std::string_view &line) {
    while (at_ < text_.size()) {
      std::size_t end = text_.find('\n', at_);
      if (end == std::string_view::npos)
        end = text_.size();
      line = text_.substr(at_, end - at_);
      at_ = end < text_.size() ? end + 1 : end;
      ++line_no_;
      if (!line.empty() && line.back() == '\r')
        line.remove_suffix(1);
      const std::string_view t = trim(line);
      if (!t.empty() && t.front() != '#')
        return true;
    }
    line_no_ = lines_total() + 1;
    return false;
  }
  std::size_t remaining_bytes() const { return text_.size() - at_; }
  int line_no() const { return line_no_; }
  void set_line_no(int n) { line_no_ = n; }

  /// Parses one token; `what` (a string or a callable making one, so the
  /// hot path builds no strings) names the field in the error.
  template <class T, class What> T number(std::string_view tok, const What &what) {
    if (tok.empty())
      fail("missing " + describe(what));
    T v{};
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (r.ec == std::errc::result_out_of_range)
      fail("number '" + std::string(tok) + "' for " + describe(what) + " is out of range");
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
      fail("bad number '" + std::string(tok) + "' for " + describe(what));
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v))
        fail("non-finite value '" + std::string(tok) + "' for " + describe(what));
    }
    return v;
  }
  template <class T, class What> T number_in(std::string_view tok, const What &what, T lo, T hi) {
    const auto v = number<T>(tok, what);
    if (v < lo || v > hi)
      fail(describe(what) + " = " + std::to_string(v) + " is out of range [" + std::to_string(lo) +
           ", " + std::to_string(hi) + "]");
    return v;
  }

  std::string decode_name(std::string_view tok) {
    std::string out;
    for (std::size_t k = 0; k < tok.size(); ++k) {
      if (tok[k] != '%') {
        out += tok[k];
        continue;
      }
      auto digit = [&](std::size_t at) -> int {
        if (at >= tok.size())
          return -1;
        const char c = tok[at];
        if (c >= '0' && c <= '9')
          return c - '0';
        if (c >= 'A' && c <= 'F')
          return c - 'A' + 10;
        if (c >= 'a' && c <= 'f')
          return c - 'a' + 10;
        return -1;
      };
      const int hi = digit(k + 1), lo = digit(k + 2);
      if (hi < 0 || lo < 0)
        fail("bad percent escape in channel name '" + std::string(tok) + "'");
      out += static_cast<char>(hi * 16 + lo);
      k += 2;
    }
    return out;
  }

private:
  int lines_total() const {
    int n = 0;
    for (char c : text_)
      n += c == '\n';
    return n + (!text_.empty() && text_.back() != '\n' ? 1 : 0);
  }

  std::string_view text_;
  std::string_view src_;
  std::size_t at_ = 0;
  int line_no_ = 0;
};

struct KeyValue {
  std::string_view value;
  int line = 0;
};

constexpr const char *kKeys[] = {"r_min",
                                 "r_max",
                                 "dt",
                                 "cell_size",
                                 "substep_fraction",
                                 "relax",
                                 "face_normals",
                                 "threads",
                                 "reorder_fraction",
                                 "time",
                                 "steps_done",
                                 "initial_components",
                                 "appended_since_reorder",
                                 "num_points"};

/// An "active" line (its head already read): rebuilds the operator.
void read_active(Parser &ps, Tokens &t, Surface &s) {
  const std::size_t k = s.active_operators().size();
  const std::string which = "active operator " + std::to_string(k);
  const std::string_view raw_kind = t.next();
  if (raw_kind.empty())
    ps.fail(which + " has no kind");
  const std::string kind = ps.decode_name(raw_kind);
  if (kind.size() > kMaxActiveKindLength)
    ps.fail(which + " has a kind of " + std::to_string(kind.size()) + " bytes (at most " +
            std::to_string(kMaxActiveKindLength) + ")");
  const std::string_view raw_name = t.next();
  if (raw_name.empty())
    ps.fail(which + " (" + kind + ") has no name");
  const std::string name = ps.decode_name(raw_name);
  if (name.size() > kMaxChannelNameLength)
    ps.fail(which + " has a name of " + std::to_string(name.size()) + " bytes, longer than " +
            std::to_string(kMaxChannelNameLength));
  const std::string named = kind + " operator '" + name + "'";
  const double duration = ps.number<double>(t.next(), "the duration of " + named);
  const double elapsed = ps.number<double>(t.next(), "the elapsed time of " + named);
  const std::size_t count = t.count();
  if (count > kMaxActiveStateSize)
    ps.fail(named + " has " + std::to_string(count) + " state values (at most " +
            std::to_string(kMaxActiveStateSize) + ")");
  std::vector<double> state(count);
  for (std::size_t j = 0; j < count; ++j)
    state[j] = ps.number<double>(
        t.next(), [&] { return "state value " + std::to_string(j) + " of " + named; });
  try {
    s.active_operators().push_back(make_active_operator(kind, name, duration, elapsed, state));
  } catch (const InvalidInput &e) {
    ps.fail(which + ": " + e.what());
  }
}

} // namespace

std::string serialize_text(const Surface &s) {
  if (const std::string defect = find_state_defect(s); !defect.empty())
    throw InvalidInput("cannot save surface: " + defect);
  const Params &p = s.params();
  std::string out;
  out.reserve(256 + static_cast<std::size_t>(s.num_points()) * 200);
  out += kTextHeader;
  out += ' ';
  put(out, kTextFormatVersion);
  out += "\n# velogrow surface state; floats are shortest round-trip decimals\n";
  auto kv = [&](const char *key, auto v) {
    out += key;
    out += " = ";
    put(out, v);
    out += '\n';
  };
  kv("r_min", p.r_min);
  kv("r_max", p.r_max);
  kv("dt", p.dt);
  kv("cell_size", p.cell_size);
  kv("substep_fraction", p.substep_fraction);
  kv("relax", p.relax);
  out += p.face_normals ? "face_normals = true\n" : "face_normals = false\n";
  kv("threads", p.threads);
  kv("reorder_fraction", p.reorder_fraction);
  kv("time", s.time());
  kv("steps_done", s.steps_done());
  kv("initial_components", s.initial_components());
  kv("appended_since_reorder", s.appended_since_reorder());
  kv("num_points", s.num_points());
  out += "# pt index | position | normal | velocity | color | uv | boundary valence ring...\n";
  for (int32_t i = 0; i < s.num_points(); ++i) {
    out += "pt ";
    put(out, i);
    for (const glm::vec3 &v : {s.positions()[i], s.normals()[i], s.velocities()[i], s.colors()[i]})
      for (int c = 0; c < 3; ++c) {
        out += ' ';
        put(out, v[c]);
      }
    for (int c = 0; c < 2; ++c) {
      out += ' ';
      put(out, s.uvs()[i][c]);
    }
    out += s.is_boundary(i) ? " 1 " : " 0 ";
    put(out, s.valence(i));
    for (int32_t j : s.ring(i)) {
      out += ' ';
      put(out, j);
    }
    out += '\n';
  }
  auto channel = [&](const char *type, const std::string &name, const auto &values) {
    out += "channel ";
    out += type;
    out += ' ';
    out += encode_name(name);
    for (const auto v : values) {
      out += ' ';
      put(out, v);
    }
    out += '\n';
  };
  for (const auto &[name, ch] : s.float_channels())
    channel("float", name, ch);
  for (const auto &[name, ch] : s.int_channels())
    channel("int", name, ch);
  if (!s.active_operators().empty())
    out += "# active <kind> <name> <duration> <elapsed> <state...>\n";
  for (const auto &op : s.active_operators()) {
    out += "active ";
    out += encode_name(op->kind());
    out += ' ';
    out += encode_name(op->name());
    for (const double v : {op->duration(), op->elapsed()}) {
      out += ' ';
      put(out, v);
    }
    for (const double v : op->state()) {
      out += ' ';
      put(out, v);
    }
    out += '\n';
  }
  out += "end\n";
  return out;
}

Surface deserialize_text(std::string_view text, std::string_view source) {
  Parser ps(text, source);
  std::string_view line;
  int version = 0;
  // The header must be the very first line.
  {
    const std::size_t end = text.find('\n');
    std::string_view first = text.substr(0, end == std::string_view::npos ? text.size() : end);
    if (!first.empty() && first.back() == '\r')
      first.remove_suffix(1);
    ps.set_line_no(1);
    Tokens t(first);
    if (t.next() != kTextHeader)
      ps.fail("bad header: not a velogrow text surface file (expected '" +
              std::string(kTextHeader) + " " + std::to_string(kTextFormatVersion) + "')");
    const std::string_view vt = t.next();
    version = ps.number<int>(vt, "the format version");
    if (version < 1 || version > kTextFormatVersion)
      ps.fail("unsupported format version " + std::to_string(version) + " (this build reads 1 to " +
              std::to_string(kTextFormatVersion) + ")");
    if (!t.next().empty())
      ps.fail("unexpected text after the format version");
    ps.set_line_no(0);
    ps.next_line(line); // consume the header
  }

  // key = value lines, up to the first point line.
  std::map<std::string_view, KeyValue> keys;
  bool have_line = false;
  while ((have_line = ps.next_line(line))) {
    const std::string_view first = Tokens(line).next();
    if (first == "pt" || first == "channel" || first == "active" || first == "end")
      break;
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos)
      ps.fail("expected 'key = value', found '" + std::string(trim(line)) + "'");
    const std::string_view key = trim(line.substr(0, eq));
    const std::string_view value = trim(line.substr(eq + 1));
    bool known = false;
    for (const char *k : kKeys)
      known = known || key == k;
    if (!known)
      ps.fail("unknown key '" + std::string(key) + "'");
    if (value.empty() || Tokens(value).count() != 1)
      ps.fail("key '" + std::string(key) + "' needs a single value, found '" + std::string(value) +
              "'");
    if (auto it = keys.find(key); it != keys.end())
      ps.fail("duplicate key '" + std::string(key) + "' (first on line " +
              std::to_string(it->second.line) + ")");
    keys[key] = {value, ps.line_no()};
  }
  const int body_line = ps.line_no();
  for (const char *k : kKeys)
    if (!keys.count(k))
      ps.fail_anywhere("missing key '" + std::string(k) + "' before the first point line");
  auto get = [&](const char *k) -> std::string_view {
    const KeyValue &kv = keys.at(k);
    ps.set_line_no(kv.line);
    return kv.value;
  };
  Params p;
  p.r_min = ps.number<float>(get("r_min"), "r_min");
  p.r_max = ps.number<float>(get("r_max"), "r_max");
  p.dt = ps.number<float>(get("dt"), "dt");
  p.cell_size = ps.number<float>(get("cell_size"), "cell_size");
  p.substep_fraction = ps.number<float>(get("substep_fraction"), "substep_fraction");
  p.relax = ps.number<float>(get("relax"), "relax");
  p.reorder_fraction = ps.number<float>(get("reorder_fraction"), "reorder_fraction");
  p.threads = ps.number<int32_t>(get("threads"), "threads");
  const std::string_view fn = get("face_normals");
  if (fn == "true" || fn == "1")
    p.face_normals = true;
  else if (fn == "false" || fn == "0")
    p.face_normals = false;
  else
    ps.fail("face_normals must be true or false, not '" + std::string(fn) + "'");
  try {
    p.validate();
  } catch (const InvalidInput &e) {
    ps.fail_anywhere(std::string("invalid parameters: ") + e.what());
  }
  const double time = ps.number<double>(get("time"), "time");
  const auto steps = ps.number<int64_t>(get("steps_done"), "steps_done");
  const auto comps = ps.number<int32_t>(get("initial_components"), "initial_components");
  const auto appended =
      ps.number_in<int64_t>(get("appended_since_reorder"), "appended_since_reorder", 0,
                            std::numeric_limits<int64_t>::max());
  const auto n = ps.number_in<int64_t>(get("num_points"), "num_points", 0,
                                       std::numeric_limits<int32_t>::max());
  // Bound the allocation by the text that is actually there.
  const std::size_t left = ps.remaining_bytes() + line.size() + 1;
  if (static_cast<uint64_t>(n) > left / kMinPointLineBytes)
    ps.fail("num_points = " + std::to_string(n) + " but the rest of the file (" +
            std::to_string(left) + " bytes) can hold at most " +
            std::to_string(left / kMinPointLineBytes) + " point lines (truncated?)");
  if (n == 1 || n == 2)
    ps.fail("num_points = " + std::to_string(n) + ": a surface has 0 or at least 3 points");
  Surface s = make_blank_surface(p, static_cast<int32_t>(n), appended);
  s.set_time(time);
  s.set_steps_done(steps);
  s.set_initial_components(comps);
  ps.set_line_no(body_line);

  static constexpr const char *kFields[14] = {
      "position x", "position y", "position z", "normal x", "normal y", "normal z", "velocity x",
      "velocity y", "velocity z", "color r",    "color g",  "color b",  "uv u",     "uv v"};
  for (int32_t i = 0; i < static_cast<int32_t>(n); ++i) {
    auto pname = [i] { return "point " + std::to_string(i); };
    if (i > 0)
      have_line = ps.next_line(line);
    if (!have_line)
      ps.fail("truncated: expected the line of " + pname() + " of " + std::to_string(n));
    Tokens t(line);
    const std::string_view head = t.next();
    if (head != "pt")
      ps.fail("expected 'pt " + std::to_string(i) + " ...', found '" + std::string(head) + "'");
    const auto idx = ps.number<int64_t>(t.next(), [&] { return "the index of " + pname(); });
    if (idx != i)
      ps.fail("point line has index " + std::to_string(idx) + ", expected " + std::to_string(i));
    float f[14];
    for (int k = 0; k < 14; ++k)
      f[k] = ps.number<float>(t.next(), [&] { return std::string(kFields[k]) + " of " + pname(); });
    s.positions()[i] = glm::vec3(f[0], f[1], f[2]);
    s.normals()[i] = glm::vec3(f[3], f[4], f[5]);
    s.velocities()[i] = glm::vec3(f[6], f[7], f[8]);
    s.colors()[i] = glm::vec3(f[9], f[10], f[11]);
    s.uvs()[i] = glm::vec2(f[12], f[13]);
    s.set_boundary(i, ps.number_in<int>(
                          t.next(), [&] { return "boundary flag of " + pname(); }, 0, 1) != 0);
    const int v = ps.number_in<int>(
        t.next(), [&] { return "valence of " + pname(); }, 0, kMaxValence);
    s.set_valence(i, v);
    int32_t *ring = s.ring_data(i);
    for (int k = 0; k < v; ++k)
      ring[k] = ps.number<int32_t>(
          t.next(), [&] { return "ring entry " + std::to_string(k) + " of " + pname(); });
    if (const std::size_t extra = t.count(); extra)
      ps.fail(std::to_string(extra) + " unexpected extra token(s) after the ring of " + pname() +
              " (valence " + std::to_string(v) + ")");
  }
  if (n > 0)
    have_line = ps.next_line(line);
  for (;; have_line = ps.next_line(line)) {
    if (!have_line)
      ps.fail("truncated: missing the final 'end' line");
    Tokens t(line);
    const std::string_view head = t.next();
    if (head == "end") {
      if (!t.next().empty())
        ps.fail("unexpected text after 'end'");
      break;
    }
    if (head == "active" && version >= 2) {
      read_active(ps, t, s);
      continue;
    }
    if (head != "channel")
      ps.fail(std::string(version >= 2 ? "expected 'channel', 'active' or 'end'"
                                       : "expected 'channel' or 'end'") +
              ", found '" + std::string(head) + "'");
    const std::string_view type = t.next();
    if (type != "float" && type != "int")
      ps.fail("channel type must be float or int, not '" + std::string(type) + "'");
    const std::string_view raw = t.next();
    if (raw.empty())
      ps.fail("channel line without a name");
    const std::string name = ps.decode_name(raw);
    if (name.size() > kMaxChannelNameLength)
      ps.fail("channel name of " + std::to_string(name.size()) + " bytes is longer than " +
              std::to_string(kMaxChannelNameLength));
    if (!is_utf8(name))
      ps.fail("channel name '" + std::string(raw) + "' is not UTF-8 text");
    if (s.float_channels().count(name) || s.int_channels().count(name))
      ps.fail("duplicate channel name '" + name + "'");
    const std::string cname = "channel '" + name + "'";
    if (const std::size_t got = t.count(); got != static_cast<std::size_t>(n))
      ps.fail(cname + " has " + std::to_string(got) + " values for " + std::to_string(n) +
              " points");
    if (type == "float") {
      Array<float> &dst = s.float_channel(name);
      for (int32_t i = 0; i < static_cast<int32_t>(n); ++i)
        dst[i] = ps.number<float>(t.next(),
                                  [&] { return "value " + std::to_string(i) + " of " + cname; });
    } else {
      Array<int32_t> &dst = s.int_channel(name);
      for (int32_t i = 0; i < static_cast<int32_t>(n); ++i)
        dst[i] = ps.number<int32_t>(t.next(),
                                    [&] { return "value " + std::to_string(i) + " of " + cname; });
    }
  }
  if (ps.next_line(line))
    ps.fail("unexpected content after 'end'");
  if (const std::string defect = find_state_defect(s); !defect.empty())
    ps.fail_anywhere(defect);
  return s;
}

} // namespace velogrow
