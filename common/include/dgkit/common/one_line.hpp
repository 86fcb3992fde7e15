// Text from elsewhere (a third-party parser's description, a file's bytes) made fit for a
// one-line message (docs/conventions.md: bad input is one line naming the file and the place):
// newline, carriage return and tab as \n \r \t, other control bytes as \xHH.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace dgkit {

inline std::string OneLine(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace dgkit
