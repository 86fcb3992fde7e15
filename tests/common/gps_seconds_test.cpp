// The text form of GPS seconds: exact both ways, and what is not GPS seconds is refused.
#include "dgkit/common/gps_seconds.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace dgkit {
namespace {

TEST(GpsSeconds, FormatsNineDecimalsExactly) {
  EXPECT_EQ(FormatGpsSeconds(GpsTime{0}), "0.000000000");
  EXPECT_EQ(FormatGpsSeconds(GpsTime{1}), "0.000000001");
  EXPECT_EQ(FormatGpsSeconds(GpsTime{-1}), "-0.000000001");
  EXPECT_EQ(FormatGpsSeconds(GpsTime{-1'500'000'000}), "-1.500000000");
  // 2026-12-16 is ~1.4e9 s after the GPS epoch; a double would lose the last digits there.
  EXPECT_EQ(FormatGpsSeconds(GpsTime{1'450'000'000'123'456'789}), "1450000000.123456789");
  EXPECT_EQ(FormatGpsSeconds(GpsTime{std::numeric_limits<int64_t>::min()}),
            "-9223372036.854775808");
}

TEST(GpsSeconds, ParseIsTheInverseOfFormat) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int64_t> ns(-50'000'000'000'000'000, 50'000'000'000'000'000);
  for (int k = 0; k < 10000; ++k) {
    const GpsTime t{ns(rng)};
    const auto back = ParseGpsSeconds(FormatGpsSeconds(t));
    ASSERT_TRUE(back.has_value()) << FormatGpsSeconds(t);
    ASSERT_EQ(back->ns, t.ns) << FormatGpsSeconds(t);
  }
}

TEST(GpsSeconds, ParsesShorterFractionsAndSigns) {
  EXPECT_EQ(ParseGpsSeconds("12.5")->ns, 12'500'000'000);
  EXPECT_EQ(ParseGpsSeconds("12")->ns, 12'000'000'000);
  EXPECT_EQ(ParseGpsSeconds(".25")->ns, 250'000'000);
  EXPECT_EQ(ParseGpsSeconds("12.")->ns, 12'000'000'000);
  EXPECT_EQ(ParseGpsSeconds("+3.000000001")->ns, 3'000'000'001);
  EXPECT_EQ(ParseGpsSeconds("-3.000000001")->ns, -3'000'000'001);
  // The ends of the range of GpsTime.
  EXPECT_EQ(ParseGpsSeconds("9223372036.854775807")->ns, std::numeric_limits<int64_t>::max());
  EXPECT_EQ(ParseGpsSeconds("-9223372036.854775808")->ns, std::numeric_limits<int64_t>::min());
}

TEST(GpsSeconds, RefusesWhatIsNotGpsSeconds) {
  for (const char* bad :
       {"", "-", ".", "1e9", " 12.5", "12.5 ", "12,5", "1.0000000001", "12345678901",
        "9223372036.854775808", "-9223372036.854775809", "0x10", "nan", "12.5.1"}) {
    EXPECT_FALSE(ParseGpsSeconds(bad).has_value()) << "'" << bad << "'";
  }
}

}  // namespace
}  // namespace dgkit
