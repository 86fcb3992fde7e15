// GPS seconds since 1980-01-06 00:00:00 GPS as text, "SSSSSSSSSS.fffffffff": nine decimals, exact
// to the nanosecond both ways (no double on the way). The `t_gps_s`-style columns of dgkit's CSV
// files use it (`dgkit events`, the image-events CSV; docs/clock-model.md, docs/calib.md §2).
// A separate header from time.hpp so that the text form is one place without every user of
// GpsTime depending on it.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "dgkit/common/time.hpp"

namespace dgkit {

// Always nine decimals; negative times (before the GPS epoch) as "-S.fffffffff" with the
// fraction counted away from zero, e.g. -1 ns -> "-0.000000001".
std::string FormatGpsSeconds(GpsTime t);

// An optional sign, up to 10 whole digits, optionally '.' and up to 9 decimals (fewer are
// padded: "12.5" is 12.500000000 s); at least one digit; nothing else (no blanks, no exponent),
// within the range of GpsTime. nullopt for anything else.
std::optional<GpsTime> ParseGpsSeconds(std::string_view text);

// The range of a time column in GPS seconds (a double) that the text readers accept: 0 to 9e9 s
// (1980 to 2265). Its nanosecond count and the difference of two such times fit in int64 (found
// by the fuzzers: -1e300 s saturated GpsTime::FromSeconds and an interval overflowed).
inline constexpr double kMaxGpsSeconds = 9e9;
inline bool GpsSecondsInRange(double t_gps_s) {
  return t_gps_s >= 0 && t_gps_s < kMaxGpsSeconds;
}
// A time of week in seconds, [0, 604800).
inline bool TowSecondsInRange(double tow_s) {
  return tow_s >= 0 && tow_s < static_cast<double>(kSecondsPerWeek);
}

}  // namespace dgkit
