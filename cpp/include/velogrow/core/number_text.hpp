#pragma once
// Numbers as error messages show them.
#include <charconv>
#include <cstdio>
#include <string>

namespace velogrow {

/// Four significant digits ("%.4g"): sizes and speeds in messages.
inline std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

/// Six significant digits ("%.6g"): a value the user typed or should type.
inline std::string six_digits(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// The shortest text that reads back as v: a stored value quoted exactly.
inline std::string exact_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

} // namespace velogrow
