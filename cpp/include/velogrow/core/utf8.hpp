#pragma once
// Whether bytes are well-formed UTF-8 (RFC 3629: no overlong forms, no
// surrogates, nothing past U+10FFFF). Names a user gives come from Python
// strings and always are; names read from a file are checked, since Python
// could not show one that is not.
#include <cstdint>
#include <string_view>

namespace velogrow {

inline bool is_utf8(std::string_view s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  while (i < n) {
    const auto c = static_cast<uint8_t>(s[i]);
    int more;
    uint32_t cp;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      more = 1, cp = c & 0x1Fu;
    } else if ((c & 0xF0) == 0xE0) {
      more = 2, cp = c & 0x0Fu;
    } else if ((c & 0xF8) == 0xF0) {
      more = 3, cp = c & 0x07u;
    } else {
      return false;
    }
    if (n - i <= static_cast<std::size_t>(more))
      return false;
    for (int k = 1; k <= more; ++k) {
      const auto d = static_cast<uint8_t>(s[i + static_cast<std::size_t>(k)]);
      if ((d & 0xC0) != 0x80)
        return false;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    static constexpr uint32_t kLeast[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kLeast[more] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += static_cast<std::size_t>(more) + 1;
  }
  return true;
}

} // namespace velogrow
