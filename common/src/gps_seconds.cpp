// FormatGpsSeconds / ParseGpsSeconds (gps_seconds.hpp).
#include "dgkit/common/gps_seconds.hpp"

#include <cinttypes>
#include <cstdio>
#include <limits>

namespace dgkit {

std::string FormatGpsSeconds(GpsTime t) {
  const bool negative = t.ns < 0;
  // The magnitude as unsigned, so that the most negative int64 has one too.
  const uint64_t mag =
      negative ? uint64_t{0} - static_cast<uint64_t>(t.ns) : static_cast<uint64_t>(t.ns);
  const uint64_t whole = mag / static_cast<uint64_t>(kNsPerSecond);
  const uint64_t frac = mag % static_cast<uint64_t>(kNsPerSecond);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%" PRIu64 ".%09" PRIu64, negative ? "-" : "", whole, frac);
  return buf;
}

std::optional<GpsTime> ParseGpsSeconds(std::string_view text) {
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) negative = text[i++] == '-';
  uint64_t whole = 0, frac = 0;
  int whole_digits = 0, frac_digits = 0;
  for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++whole_digits) {
    if (whole_digits >= 10) return std::nullopt;  // 10 digits: beyond the year 2296
    whole = whole * 10 + static_cast<uint64_t>(text[i] - '0');
  }
  if (i < text.size() && text[i] == '.') {
    for (++i; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++frac_digits) {
      if (frac_digits >= 9) return std::nullopt;
      frac = frac * 10 + static_cast<uint64_t>(text[i] - '0');
    }
  }
  if (i != text.size() || whole_digits + frac_digits == 0) return std::nullopt;
  for (int k = frac_digits; k < 9; ++k) frac *= 10;
  // At most 9,999,999,999.999999999 s: fits in uint64; then the int64 range, sign included.
  const uint64_t mag = whole * static_cast<uint64_t>(kNsPerSecond) + frac;
  const uint64_t limit = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  if (mag > limit + (negative ? 1 : 0)) return std::nullopt;
  return GpsTime{negative ? static_cast<int64_t>(uint64_t{0} - mag) : static_cast<int64_t>(mag)};
}

}  // namespace dgkit
