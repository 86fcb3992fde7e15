// Issue 9 part 3: every number read from a RINEX file is finite or the read fails, naming the
// file, the line and the field. Each numeric field of a real navigation record (GEONET 3040,
// RINEX 2.10) and of a real observation epoch (GEONET 0759) is replaced in turn by "nan", "inf",
// "-inf", "NaN" and an overflowing exponent; and `dgkit gnss` on such a file exits 1 with the
// place (the case: af0 = nan gave exit 0 and "0 of 120 epochs solved").
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "gnss/gnss_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::gnss {
namespace {

const std::string kGeonet = DGKIT_DATA_DIR + "/gnss/geonet-rtk";
const std::string kNav = kGeonet + "/30400920.05n";
const std::string kObs = kGeonet + "/07590920.05o";

const char* const kBad[] = {"nan", "inf", "-inf", "NaN", "1.0D+999", "-nan"};

// Line `n` (1-based) of `text`: its offset.
size_t LineOffset(const std::string& text, int n) {
  size_t at = 0;
  for (int i = 1; i < n; ++i) at = text.find('\n', at) + 1;
  return at;
}

// `text` with columns [col, col + width) of line `n` replaced by `token`, right-aligned.
std::string Mutate(const std::string& text, int n, size_t col, size_t width,
                   const std::string& token) {
  std::string t = text;
  const size_t at = LineOffset(t, n);
  const size_t eol = t.find('\n', at);
  std::string line = t.substr(at, eol - at);
  if (line.size() < col + width) line.resize(col + width, ' ');
  line.replace(col, width, std::string(width - token.size(), ' ') + token);
  t.replace(at, eol - at, line);
  return t;
}

struct FieldAt {
  int line;
  size_t col, width;
  std::string name;
};

TEST(GnssRinexFinite, EveryNumericFieldOfANavigationRecord) {
  if (!gnss_test::ReadText(kNav)) GTEST_SKIP() << "real data missing: " << kNav;
  const std::string text = *gnss_test::ReadText(kNav);
  ASSERT_TRUE(ParseRinexNav(text, "nav").ok());
  // The first record: lines 13-20 (PRN 1, toc 05 4 2 2 0 0.0); the header's ION ALPHA, line 8.
  std::vector<FieldAt> fields = {{13, 17, 5, "toc second"}};
  const char* names[8][4] = {{"", "af0", "af1", "af2"},
                             {"IODE", "Crs", "Delta n", "M0"},
                             {"Cuc", "e", "Cus", "sqrt(A)"},
                             {"toe", "Cic", "OMEGA0", "Cis"},
                             {"i0", "Crc", "omega", "OMEGA DOT"},
                             {"IDOT", "codes on L2", "GPS week", "L2 P data flag"},
                             {"SV accuracy", "SV health", "TGD", "IODC"},
                             {"transmission time", "fit interval", "", ""}};
  for (int k = 1; k < 4; ++k) fields.push_back({13, 22 + 19 * (k - 1u), 19, names[0][k]});
  for (int l = 1; l < 8; ++l) {
    for (int k = 0; k < (l == 7 ? 2 : 4); ++k) {
      fields.push_back({13 + l, 3 + 19 * static_cast<size_t>(k), 19, names[l][k]});
    }
  }
  for (int i = 0; i < 4; ++i)
    fields.push_back({8, 2 + 12 * static_cast<size_t>(i), 12, "ION ALPHA"});
  ASSERT_EQ(fields.size(), 1u + 29u + 4u);
  int refused = 0;
  for (const FieldAt& f : fields) {
    for (const char* bad : kBad) {
      if (std::string(bad).size() > f.width) continue;
      auto nav = ParseRinexNav(Mutate(text, f.line, f.col, f.width, bad), "brdc.05n");
      ASSERT_FALSE(nav.ok()) << f.name << " = " << bad << " was accepted";
      const std::string want = "brdc.05n:" + std::to_string(f.line) + ": field '" + f.name + "': ";
      EXPECT_EQ(nav.message().rfind(want, 0), 0u) << nav.message() << "\nwanted " << want;
      ++refused;
    }
  }
  EXPECT_EQ(refused, 33 * 6 + 5);  // toc second (5 columns) takes the five tokens of <= 5
}

TEST(GnssRinexFinite, EveryNumericFieldOfAnObservationEpoch) {
  if (!gnss_test::ReadText(kObs)) GTEST_SKIP() << "real data missing: " << kObs;
  const std::string text = *gnss_test::ReadText(kObs);
  ASSERT_TRUE(ParseRinexObs(text, "obs").ok());
  // Line 18: the first epoch " 05  4  2  0  0  0.0000000  0  8G 3...": the second and the
  // receiver clock offset (blank here, columns 68-79); line 19: G03's L1 C1 L2 P2 (F14.3 each).
  std::vector<FieldAt> fields = {{18, 15, 11, "epoch second"},
                                 {18, 68, 12, "receiver clock offset"}};
  const char* codes[4] = {"L1", "C1", "L2", "P2"};
  for (size_t k = 0; k < 4; ++k)
    fields.push_back({19, 16 * k, 14, std::string(codes[k]) + " of G03"});
  for (const FieldAt& f : fields) {
    for (const char* bad : kBad) {
      auto obs = ParseRinexObs(Mutate(text, f.line, f.col, f.width, bad), "rover.05o");
      ASSERT_FALSE(obs.ok()) << f.name << " = " << bad << " was accepted";
      const std::string want = "rover.05o:" + std::to_string(f.line) + ": field '" + f.name + "': ";
      EXPECT_EQ(obs.message().rfind(want, 0), 0u) << obs.message() << "\nwanted " << want;
    }
  }
}

TEST(GnssRinexFinite, TheCliRefusesANanAf0WithFileLineAndField) {
  if (!gnss_test::ReadText(kNav)) GTEST_SKIP() << "real data missing: " << kNav;
  const std::string dir = gnss_test::TestDir("rinex_finite_cli");
  const std::string nav = dir + "/nan.05n";
  gnss_test::WriteText(nav, Mutate(*gnss_test::ReadText(kNav), 13, 22, 19, "nan"));
  const auto r = dgkit::testing::RunCommand(
      dgkit::testing::DgkitBinary(),
      {"gnss", "--mode", "single", "--rover", kObs, "--nav", nav, "-o", dir + "/spp.pos"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find(nav + ":13: field 'af0': not a finite number: 'nan'"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace dgkit::gnss
