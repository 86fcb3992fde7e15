// u-blox 8 RXM-SFRBX GPS subframes as a real receiver sends them (issue 9, must-show 1), on
// ../shared/data/gnss/ublox-m8-sfrbx/rxm_sfrbx_gps.ubx and the ephemeris RTKLIB's convbin decoded
// from it (rxm_sfrbx_gps.nav):
//  - the words follow the rule of docs/ubx.md ("RXM-SFRBX, GPS L1 C/A"), checked on the raw bits
//    without our decoder;
//  - our decoder passes every word's parity and writes convbin's ephemeris, field for field;
//  - one flipped bit anywhere in a real subframe rejects it and is counted; the intact one passes;
//  - `dgkit rinex` on the capture writes the same navigation file and reports no parity failure.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "dgkit/common/bytes.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/common/ubx_messages.hpp"
#include "dgkit/gnss/lnav.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/ubx_input.hpp"
#include "gnss/gnss_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::gnss {
namespace {

const std::string kDir = DGKIT_DATA_DIR + "/gnss/ublox-m8-sfrbx";
const std::string kUbx = kDir + "/rxm_sfrbx_gps.ubx";
const std::string kConvNav = kDir + "/rxm_sfrbx_gps.nav";

#define REQUIRE_FILE(path)                                                                \
  do {                                                                                    \
    if (!gnss_test::ReadText(path)) GTEST_SKIP() << "real data file missing: " << (path); \
  } while (0)

struct SfrbxFrame {
  uint8_t cls = 0, id = 0;
  std::vector<uint8_t> payload;
  ubx::RxmSfrbx sf;
};

std::vector<SfrbxFrame> ReadSfrbx(const std::string& path) {
  auto text = gnss_test::ReadText(path);
  std::vector<uint8_t> in(text->begin(), text->end());
  std::vector<SfrbxFrame> out;
  ubx::Framer f;
  auto take = [&](const ubx::Frame& fr) {
    if (fr.cls != 0x02 || fr.id != 0x13) return;
    auto sf = ubx::DecodeRxmSfrbx(fr.payload);
    ASSERT_TRUE(sf.ok()) << sf.message();
    out.push_back({fr.cls, fr.id, {fr.payload.begin(), fr.payload.end()}, *sf});
  };
  f.Push(in, take);
  f.Finish(take);
  return out;
}

bool IsGpsLnav(const ubx::RxmSfrbx& sf) {
  return sf.gnss_id == 0 && sf.words.size() == 10;
}

// A fixed week reference (the capture is of GPS week 2089, 2020-01-22): the test does not depend
// on the day it runs.
UbxDecodeOptions FixedWeekReference() {
  UbxDecodeOptions o;
  o.week_reference = *FromGpsCalendar(CalendarTime{2026, 1, 1, 0, 0, 0, 0});
  return o;
}

// Our navigation records equal convbin's, every line, but for the transmission time of message
// (the first field of the last line): we write the HOW time of the first subframe 1 that completed
// the data set (302916 s here), as convbin does for u-blox 6 RXM-SFRB; convbin's RXM-SFRBX path
// writes the latest subframe 1 of the same data set it heard (303006 s, three frames later; found
// by cutting this capture after each G27 subframe and running convbin on the pieces).
void ExpectConvbinsRecords(const std::map<std::string, std::vector<std::string>>& ours,
                           const std::map<std::string, std::vector<std::string>>& theirs) {
  ASSERT_EQ(ours.size(), theirs.size());
  for (const auto& [key, lines] : theirs) {
    auto it = ours.find(key);
    ASSERT_NE(it, ours.end()) << key;
    ASSERT_EQ(it->second.size(), lines.size());
    for (size_t l = 0; l + 1 < lines.size(); ++l)
      EXPECT_EQ(it->second[l], lines[l]) << "line " << l;
    const std::string& a = it->second.back();
    const std::string& b = lines.back();
    ASSERT_GE(a.size(), 42u);
    ASSERT_GE(b.size(), 42u);
    EXPECT_EQ(a.substr(4, 19), "  .302916000000D+06") << a;  // first complete subframe 1
    EXPECT_EQ(b.substr(4, 19), "  .303006000000D+06") << b;  // convbin: the last one heard
    EXPECT_EQ(a.substr(23), b.substr(23)) << "fit interval";
  }
}

TEST(GnssSfrbxRealData, WordsFollowTheComplementRule) {
  // Reconstructs the broadcast from the raw bits alone (IS-GPS-200: D29*, D30* of word 1 are 0,
  // being the solved t bits of the previous word 10): word k as received is the 32 bits
  // D29* D30* D1..D30 of the broadcast, complemented when D30* = 1.
  REQUIRE_FILE(kUbx);
  const auto frames = ReadSfrbx(kUbx);
  int gps = 0, words = 0, complemented = 0;
  for (const auto& f : frames) {
    if (!IsGpsLnav(f.sf)) continue;
    ++gps;
    EXPECT_EQ((f.sf.words[0] >> 22) & 0xFF, 0x8Bu) << "preamble upright";
    EXPECT_EQ(f.sf.words[0] >> 30, 0u) << "word 1 follows D29* = D30* = 0";
    bool prev_complemented = false;
    for (size_t k = 0; k + 1 < 10; ++k) {
      EXPECT_EQ((f.sf.words[k] >> 30) & 1u, 0u) << "bit 30 of word " << k + 1;
      // The broadcast D29, D30 of word k, then what word k+1 must carry in its top bits.
      const uint32_t on_air = (f.sf.words[k] & 3u) ^ (prev_complemented ? 3u : 0u);
      const bool next_complemented = (on_air & 1u) != 0;
      EXPECT_EQ(f.sf.words[k + 1] >> 30, on_air ^ (next_complemented ? 3u : 0u))
          << "PRN " << int{f.sf.sv_id} << " word " << k + 2;
      complemented += next_complemented ? 1 : 0;
      prev_complemented = next_complemented;
      ++words;
    }
  }
  EXPECT_EQ(gps, 131);
  EXPECT_EQ(words, 131 * 9);
  EXPECT_EQ(complemented, 488);  // a decoder chaining the previous word's bits fails on these
}

TEST(GnssSfrbxRealData, EverySubframePassesParityAndTheEphemerisEqualsConvbins) {
  REQUIRE_FILE(kUbx);
  REQUIRE_FILE(kConvNav);
  auto d = ReadUbxFile(kUbx, FixedWeekReference());
  ASSERT_TRUE(d.ok()) << d.message();
  const UbxDecodeStats& s = d->stats;
  EXPECT_EQ(s.rxm_sfrbx, 131u);
  EXPECT_EQ(s.lnav.subframes, 131u);
  EXPECT_EQ(s.lnav.words_bad_parity, 0u);
  EXPECT_EQ(s.lnav.subframes_bad_parity, 0u);
  EXPECT_EQ(s.lnav.subframes_bad_preamble, 0u);
  EXPECT_EQ(s.other_subframes, 0u);
  EXPECT_EQ(s.subframes_dated_by_clock, 131u);  // no measurement epoch in this capture
  RinexWriteOptions w;
  w.date_utc = CalendarTime{2026, 1, 1, 0, 0, 0, 0};
  const auto ours = gnss_test::NavRecords(FormatRinexNav(d->nav, w), nullptr);
  const auto theirs = gnss_test::NavRecords(*gnss_test::ReadText(kConvNav), nullptr);
  ASSERT_EQ(theirs.size(), 1u);  // G27, toc 2020-01-22 14:00:00, IODE 57
  ExpectConvbinsRecords(ours, theirs);
}

TEST(GnssSfrbxRealData, OneFlippedBitRejectsARealSubframeTheIntactOnePasses) {
  REQUIRE_FILE(kUbx);
  const auto frames = ReadSfrbx(kUbx);
  LnavDecoder dec;
  const GpsTime t_rx = FixedWeekReference().week_reference;
  uint64_t flips = 0, intact = 0;
  for (const auto& f : frames) {
    if (!IsGpsLnav(f.sf)) continue;
    const auto sat = SatFromUbxGnssId(f.sf.gnss_id, f.sf.sv_id);
    ASSERT_TRUE(sat);
    std::array<uint32_t, 10> good{};
    std::copy(f.sf.words.begin(), f.sf.words.end(), good.begin());
    for (size_t w = 0; w < 10; ++w) {
      for (int bit = 0; bit < 32; ++bit) {
        auto bad = good;
        bad[w] ^= 1u << bit;
        EXPECT_FALSE(dec.AddWords30(*sat, bad, t_rx).accepted)
            << "PRN " << int{f.sf.sv_id} << " word " << w + 1 << " bit " << bit;
        ++flips;
      }
    }
    EXPECT_TRUE(dec.AddWords30(*sat, good, t_rx).accepted);
    ++intact;
  }
  EXPECT_EQ(intact, 131u);
  EXPECT_EQ(dec.stats().subframes_bad_parity, flips);
  EXPECT_EQ(dec.stats().words_bad_parity, flips);  // each word is checked on its own bits

  // The same through the UBX path: one damaged frame (checksum recomputed) among intact ones.
  UbxGnssDecoder u(FixedWeekReference());
  int n = 0;
  for (const auto& f : frames) {
    std::vector<uint8_t> payload = f.payload;
    if (n++ == 40) payload[8 + 4 * 3] ^= 0x10;  // word 4, bit 4
    u.AddFrame(f.cls, f.id, payload);
  }
  const GnssStreamData data = u.Finish();
  EXPECT_EQ(data.stats.lnav.subframes_bad_parity, 1u);
  EXPECT_EQ(data.stats.lnav.words_bad_parity, 1u);
  EXPECT_EQ(data.stats.lnav.subframes, 131u);
}

TEST(GnssSfrbxRealData, DgkitRinexWritesConvbinsEphemerisAndNoParityFailure) {
  REQUIRE_FILE(kUbx);
  REQUIRE_FILE(kConvNav);
  const std::string dir = gnss_test::TestDir("sfrbx_rinex");
  const auto r =
      testing::RunCommand(DGKIT_BINARY_DIR + "/ground/dgkit", {"rinex", kUbx, "-o", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("parity"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no measurement epoch"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("1 GPS ephemerides"), std::string::npos) << r.out;
  const auto ours =
      gnss_test::NavRecords(*gnss_test::ReadText(dir + "/rxm_sfrbx_gps.nav"), nullptr);
  const auto theirs = gnss_test::NavRecords(*gnss_test::ReadText(kConvNav), nullptr);
  ExpectConvbinsRecords(ours, theirs);
}

}  // namespace
}  // namespace dgkit::gnss
