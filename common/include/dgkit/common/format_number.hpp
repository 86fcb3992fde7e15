// One number through a printf format into a std::string (report tables and messages: "%.4f",
// "%.3g"). The format must take exactly one double; the result is cut at 63 characters.
#pragma once

#include <cstdio>
#include <string>

namespace dgkit {

inline std::string FormatNumber(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

}  // namespace dgkit
