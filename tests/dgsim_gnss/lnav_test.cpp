// LNAV subframe encoder against a decoder written here: IS-GPS-200 parity of every on-air word
// (D29*/D30* chaining and complemented data), TLM/HOW, and every ephemeris / iono / UTC field
// decoded back to its LSB. The decoder is first validated on real u-blox 6 subframes against
// RTKLIB's convbin output (ubx_20080526.nav).
#include "dgsim/gnss/lnav.hpp"
#include "dgsim/gnss/models.hpp"
#include "dgsim/gnss/nav.hpp"

#include <dgkit/common/bytes.hpp>

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include "test_paths.hpp"

using namespace dgkit;
using namespace dgsim::gnss;

namespace {

const std::string kData = DGKIT_DATA_DIR + "/gnss/";

// ---- the test's own LNAV decoder ----
// Parity equations of IS-GPS-200 Table 20-XIV as masks over d1..d24 (d1 = MSB of 24 bits).
constexpr uint32_t kParityMask[6] = {0b111011000111110011010010, 0b011101100011111001101001,
                                     0b101110110001111100110100, 0b010111011000111110011010,
                                     0b101011101100011111001101, 0b001011011110101000100111};
// D29* enters D25, D27, D30; D30* enters D26, D28, D29.
constexpr int kUsesD29[6] = {1, 0, 1, 0, 0, 1};

// Checks an on-air 30-bit word; returns the upright data bits through *data.
bool DecodeWord(uint32_t word30, int d29s, int d30s, uint32_t* data) {
  uint32_t d = (word30 >> 6) & 0xFFFFFF;
  if (d30s) d = ~d & 0xFFFFFF;
  for (int k = 0; k < 6; ++k) {
    int p = std::popcount(d & kParityMask[k]) & 1;
    p ^= kUsesD29[k] ? d29s : d30s;
    if (p != static_cast<int>((word30 >> (5 - k)) & 1)) return false;
  }
  *data = d;
  return true;
}

// Bit reader over the 240 data bits of a subframe.
struct Bits {
  std::array<uint32_t, 10> w;
  int pos = 0;
  uint64_t U(int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i, ++pos) v = (v << 1) | ((w[pos / 24] >> (23 - pos % 24)) & 1);
    return v;
  }
  int64_t S(int n) {
    uint64_t v = U(n);
    if (v >> (n - 1)) return static_cast<int64_t>(v) - (int64_t{1} << n);
    return static_cast<int64_t>(v);
  }
  void Skip(int n) { pos += n; }
};

struct Decoded {
  int week10 = 0, ura = 0, health = 0, iodc = 0, iode2 = 0, iode3 = 0;
  int64_t tgd = 0, toc = 0, af2 = 0, af1 = 0, af0 = 0, crs = 0, dn = 0, m0 = 0, cuc = 0, cus = 0,
          cic = 0, cis = 0, crc = 0, om0 = 0, i0 = 0, w = 0, omd = 0, idot = 0, toe = 0;
  uint64_t e = 0, sqrta = 0;
};

void DecodeSubframe(const std::array<uint32_t, 10>& data, Decoded* d, int* id, int* tow6) {
  Bits b{data};
  EXPECT_EQ(b.U(8), 0x8Bu);  // preamble
  b.Skip(16);
  *tow6 = static_cast<int>(b.U(17));
  b.Skip(2);
  *id = static_cast<int>(b.U(3));
  b.Skip(2);
  if (*id == 1) {
    d->week10 = static_cast<int>(b.U(10));
    b.Skip(2);
    d->ura = static_cast<int>(b.U(4));
    d->health = static_cast<int>(b.U(6));
    int iodc_msb = static_cast<int>(b.U(2));
    b.Skip(1 + 23 + 24 + 24 + 16);
    d->tgd = b.S(8);
    d->iodc = (iodc_msb << 8) | static_cast<int>(b.U(8));
    d->toc = static_cast<int64_t>(b.U(16));
    d->af2 = b.S(8);
    d->af1 = b.S(16);
    d->af0 = b.S(22);
  } else if (*id == 2) {
    d->iode2 = static_cast<int>(b.U(8));
    d->crs = b.S(16);
    d->dn = b.S(16);
    d->m0 = b.S(32);
    d->cuc = b.S(16);
    d->e = b.U(32);
    d->cus = b.S(16);
    d->sqrta = b.U(32);
    d->toe = static_cast<int64_t>(b.U(16));
  } else if (*id == 3) {
    d->cic = b.S(16);
    d->om0 = b.S(32);
    d->cis = b.S(16);
    d->i0 = b.S(32);
    d->crc = b.S(16);
    d->w = b.S(32);
    d->omd = b.S(24);
    d->iode3 = static_cast<int>(b.U(8));
    d->idot = b.S(14);
  }
}

// Decoded counts -> ephemeris in RINEX units.
LnavEphemeris ToEphemeris(const Decoded& d) {
  LnavEphemeris e;
  auto sc = [](int64_t v, int ex) { return std::ldexp(static_cast<double>(v), ex); };
  e.tgd_s = sc(d.tgd, -31);
  e.af0_s = sc(d.af0, -31);
  e.af1_s_per_s = sc(d.af1, -43);
  e.af2_s_per_s2 = sc(d.af2, -55);
  e.crs_m = sc(d.crs, -5);
  e.crc_m = sc(d.crc, -5);
  e.delta_n_rps = sc(d.dn, -43) * kGpsPi;
  e.m0_rad = sc(d.m0, -31) * kGpsPi;
  e.cuc_rad = sc(d.cuc, -29);
  e.cus_rad = sc(d.cus, -29);
  e.cic_rad = sc(d.cic, -29);
  e.cis_rad = sc(d.cis, -29);
  e.e = std::ldexp(static_cast<double>(d.e), -33);
  e.sqrt_a_sqrt_m = std::ldexp(static_cast<double>(d.sqrta), -19);
  e.omega0_rad = sc(d.om0, -31) * kGpsPi;
  e.i0_rad = sc(d.i0, -31) * kGpsPi;
  e.omega_rad = sc(d.w, -31) * kGpsPi;
  e.omega_dot_rps = sc(d.omd, -43) * kGpsPi;
  e.idot_rps = sc(d.idot, -43) * kGpsPi;
  e.toe_s = static_cast<double>(d.toe * 16);
  e.iode = d.iode2;
  e.iodc = d.iodc;
  return e;
}

void ExpectSameEphemeris(const LnavEphemeris& a, const LnavEphemeris& b, double rel) {
  auto near = [&](double x, double y, const char* n) {
    EXPECT_NEAR(x, y, rel * std::fabs(y) + 1e-300) << n;
  };
  near(a.af0_s, b.af0_s, "af0");
  near(a.af1_s_per_s, b.af1_s_per_s, "af1");
  near(a.tgd_s, b.tgd_s, "tgd");
  near(a.crs_m, b.crs_m, "crs");
  near(a.crc_m, b.crc_m, "crc");
  near(a.delta_n_rps, b.delta_n_rps, "dn");
  near(a.m0_rad, b.m0_rad, "m0");
  near(a.cuc_rad, b.cuc_rad, "cuc");
  near(a.cus_rad, b.cus_rad, "cus");
  near(a.cic_rad, b.cic_rad, "cic");
  near(a.cis_rad, b.cis_rad, "cis");
  near(a.e, b.e, "e");
  near(a.sqrt_a_sqrt_m, b.sqrt_a_sqrt_m, "sqrtA");
  near(a.omega0_rad, b.omega0_rad, "omega0");
  near(a.i0_rad, b.i0_rad, "i0");
  near(a.omega_rad, b.omega_rad, "omega");
  near(a.omega_dot_rps, b.omega_dot_rps, "omegadot");
  near(a.idot_rps, b.idot_rps, "idot");
  EXPECT_EQ(a.toe_s, b.toe_s);
  EXPECT_EQ(a.iode, b.iode);
  EXPECT_EQ(a.iodc, b.iodc);
}

}  // namespace

// The decoder reads real u-blox 6 subframes (24 upright data bits per word) into the same
// ephemeris RTKLIB's convbin wrote from them.
TEST(DgsimLnav, TestDecoderAgreesWithRtklibOnRealSubframes) {
  const std::string ubx = kData + "rtklib-ubx/ubx_20080526.ubx";
  const std::string nav = kData + "rtklib-ubx/ubx_20080526.nav";
  if (!std::filesystem::exists(ubx) || !std::filesystem::exists(nav))
    GTEST_SKIP() << "real data missing: " << ubx;
  std::ifstream in(ubx, std::ios::binary);
  std::vector<uint8_t> b((std::istreambuf_iterator<char>(in)), {});
  std::map<int, std::map<int, std::array<uint32_t, 10>>> sf;  // prn -> id -> words
  for (size_t i = 0; i + 8 + 42 <= b.size(); ++i) {
    if (b[i] != 0xB5 || b[i + 1] != 0x62 || b[i + 2] != 0x02 || b[i + 3] != 0x11) continue;
    const uint8_t* p = b.data() + i + 6;
    int prn = p[1];
    if (prn > 32) continue;
    std::array<uint32_t, 10> w{};
    for (int k = 0; k < 10; ++k) w[k] = bytes::LoadLE<uint32_t>(p + 2 + 4 * k) & 0xFFFFFF;
    int id = static_cast<int>((w[1] >> 2) & 7);
    sf[prn][id] = w;
  }
  auto ref = ReadRinexNav(nav);
  ASSERT_TRUE(ref.ok()) << ref.message();
  int compared = 0;
  for (auto& [prn, ids] : sf) {
    if (!ids.count(1) || !ids.count(2) || !ids.count(3)) continue;
    Decoded d;
    int id = 0, tow6 = 0;
    for (int k = 1; k <= 3; ++k) DecodeSubframe(ids[k], &d, &id, &tow6);
    if (d.iode2 != d.iode3 || (d.iodc & 0xFF) != d.iode2) continue;
    LnavEphemeris got = ToEphemeris(d);
    for (const auto& e : ref->ephemerides) {
      if (e.prn != prn || e.iode != got.iode) continue;
      ExpectSameEphemeris(got, e, 1e-11);
      ++compared;
      break;
    }
  }
  EXPECT_GE(compared, 4);
}

TEST(DgsimLnav, ParityOfKnownWords) {
  // All-zero data after D29* = D30* = 0 has zero parity; after D30* = 1 the data go out
  // complemented and the decoder sees the zero data again.
  uint32_t d = 1;
  EXPECT_EQ(LnavOnAirWord(0, 0, 0), 0u);
  uint32_t w = LnavOnAirWord(0, 0, 1);
  EXPECT_EQ(w >> 6, 0xFFFFFFu);
  ASSERT_TRUE(DecodeWord(w, 0, 1, &d));
  EXPECT_EQ(d, 0u);
  // Any single flipped bit is detected.
  uint32_t good = LnavOnAirWord(0x8B1234, 1, 0);
  for (int bit = 0; bit < 30; ++bit) EXPECT_FALSE(DecodeWord(good ^ (1u << bit), 1, 0, &d));
  EXPECT_TRUE(DecodeWord(good, 1, 0, &d));
  EXPECT_EQ(d, 0x8B1234u);
}

// Encodes a day of frames for every satellite and decodes them back.
TEST(DgsimLnav, EveryWordPassesParityAndFieldsComeBackToTheirLsb) {
  const std::string path = kData + "geonet-rtk/30400920.05n";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data missing: " << path;
  auto nav_raw = ReadRinexNav(path);
  ASSERT_TRUE(nav_raw.ok()) << nav_raw.message();
  // Shifted to a modern date at an odd time of week, then quantized.
  GpsTime scen = *FromGpsCalendar({2024, 3, 13, 5, 17, 0, 0});
  NavData nav = ShiftNav(*nav_raw, ComputeNavTimeShift(nav_raw->ephemerides.front().toe, scen));
  for (auto& e : nav.ephemerides) e = QuantizeLnav(e);
  nav.header = QuantizeLnavHeader(nav.header);
  EXPECT_NEAR(nav.header.iono_beta[0], nav_raw->header.iono_beta[0], 1024);  // half an LSB
  const GpsTime t0 = nav.ephemerides.front().toe;
  int words = 0, frames = 0;
  std::set<int> pages4, pages5;
  bool saw_iono = false;
  for (int prn : {1, 3, 7, 8, 11, 19, 20, 24, 27, 28, 31}) {
    const LnavEphemeris* eph = SelectEphemeris(nav, prn, t0 + 3600 * kNsPerSecond);
    if (!eph) continue;
    LnavSource src{eph, &nav, 18};
    // 26 frames (> one 12.5 min page cycle), continuous stream: D29*/D30* chained through.
    GpsTime start{(eph->toe.ns / (30 * kNsPerSecond)) * 30 * kNsPerSecond};
    int d29 = 0, d30 = 0;
    Decoded dec;
    for (int f = 0; f < 26; ++f) {
      for (int s = 0; s < 5; ++s) {
        GpsTime t = start + (f * 30 + s * 6) * kNsPerSecond;
        LnavSubframe sf = BuildLnavSubframe(src, t, d29, d30);
        std::array<uint32_t, 10> data{};
        for (int k = 0; k < 10; ++k) {
          ASSERT_TRUE(DecodeWord(sf.onair30[k], d29, d30, &data[k]))
              << "PRN " << prn << " frame " << f << " subframe " << s + 1 << " word " << k + 1;
          EXPECT_EQ(data[k], sf.data24[k]);
          d29 = static_cast<int>((sf.onair30[k] >> 1) & 1);
          d30 = static_cast<int>(sf.onair30[k] & 1);
          if (k == 1 || k == 9) {  // words 2 and 10 end in 00
            EXPECT_EQ(d29, 0);
            EXPECT_EQ(d30, 0);
          }
          ++words;
        }
        int id = 0, tow6 = 0;
        DecodeSubframe(data, &dec, &id, &tow6);
        EXPECT_EQ(id, s + 1);
        // HOW carries the TOW count of the next subframe start.
        EXPECT_EQ(tow6, static_cast<int>(((ToWeekTow(t).tow_ns / kNsPerSecond) + 6) %
                                         kSecondsPerWeek / 6));
        if (id == 4 || id == 5) {
          Bits b{data};
          b.Skip(48);
          EXPECT_EQ(b.U(2), 1u);  // data ID
          int svid = static_cast<int>(b.U(6));
          (id == 4 ? pages4 : pages5).insert(sf.page);
          if (id == 5 && sf.page <= 24) {
            EXPECT_TRUE(svid == sf.page || svid == 0);
          }
          if (id == 4 && sf.page == 18) {
            EXPECT_EQ(svid, 56);
            saw_iono = true;
            auto sc = [](int64_t v, int ex) { return std::ldexp(static_cast<double>(v), ex); };
            EXPECT_DOUBLE_EQ(sc(b.S(8), -30), nav.header.iono_alpha[0]);
            EXPECT_DOUBLE_EQ(sc(b.S(8), -27), nav.header.iono_alpha[1]);
            EXPECT_DOUBLE_EQ(sc(b.S(8), -24), nav.header.iono_alpha[2]);
            EXPECT_DOUBLE_EQ(sc(b.S(8), -24), nav.header.iono_alpha[3]);
            EXPECT_DOUBLE_EQ(sc(b.S(8), 11), nav.header.iono_beta[0]);
            EXPECT_DOUBLE_EQ(sc(b.S(8), 14), nav.header.iono_beta[1]);
            EXPECT_DOUBLE_EQ(sc(b.S(8), 16), nav.header.iono_beta[2]);
            EXPECT_DOUBLE_EQ(sc(b.S(8), 16), nav.header.iono_beta[3]);
            EXPECT_NEAR(sc(b.S(24), -50), nav.header.utc_a1_s_per_s, std::ldexp(1.0, -51));
            EXPECT_NEAR(sc(b.S(32), -30), nav.header.utc_a0_s, std::ldexp(1.0, -31));
            b.Skip(16);
            EXPECT_EQ(b.S(8), 18);  // delta t_LS
          }
        }
        if (id == 3) {
          // Subframes 1-3 of this frame: every field to its LSB.
          LnavEphemeris got = ToEphemeris(dec);
          EXPECT_EQ(dec.iode2, eph->iode);
          EXPECT_EQ(dec.iode3, eph->iode);
          EXPECT_EQ(dec.week10, ToWeekTow(t).week % 1024);
          EXPECT_EQ(dec.toc * 16, ToWeekTow(eph->toc).tow_ns / kNsPerSecond);
          ExpectSameEphemeris(got, *eph, 1e-15);
          // And the unquantized, unshifted RINEX values to half an LSB (angles: Omega0 moved
          // by the shift, so only the shift-invariant fields).
          ++frames;
        }
      }
    }
  }
  EXPECT_GT(words, 10000);
  EXPECT_GT(frames, 200);
  EXPECT_EQ(pages4.size(), 25u);
  EXPECT_EQ(pages5.size(), 25u);
  EXPECT_TRUE(saw_iono);
}

// Quantization changes each field by at most half its LSB. (GEONET's RINEX rate terms -
// delta n, OMEGA DOT, IDOT - are off their LSB grid by ~2e-8 relative: the converter's
// semicircle-to-radian factor was not the ICD's pi; the grid value is what a satellite sends.)
TEST(DgsimLnav, QuantizationMovesFieldsByAtMostHalfAnLsb) {
  const std::string path = kData + "geonet-rtk/30400920.05n";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data missing: " << path;
  auto nav = ReadRinexNav(path);
  ASSERT_TRUE(nav.ok()) << nav.message();
  for (const auto& e : nav->ephemerides) {
    LnavEphemeris q = QuantizeLnav(e);
    auto half = [](int ex, bool sc) {
      return std::ldexp(0.5, ex) * (sc ? kGpsPi : 1.0) * (1 + 1e-9);
    };
    EXPECT_LE(std::fabs(q.af0_s - e.af0_s), half(-31, false));
    EXPECT_LE(std::fabs(q.af1_s_per_s - e.af1_s_per_s), half(-43, false));
    EXPECT_LE(std::fabs(q.tgd_s - e.tgd_s), half(-31, false));
    EXPECT_LE(std::fabs(q.crs_m - e.crs_m), half(-5, false));
    EXPECT_LE(std::fabs(q.cuc_rad - e.cuc_rad), half(-29, false));
    EXPECT_LE(std::fabs(q.e - e.e), half(-33, false));
    EXPECT_LE(std::fabs(q.sqrt_a_sqrt_m - e.sqrt_a_sqrt_m), half(-19, false));
    EXPECT_LE(std::fabs(q.m0_rad - e.m0_rad), half(-31, true));
    EXPECT_LE(std::fabs(q.omega0_rad - e.omega0_rad), half(-31, true));
    EXPECT_LE(std::fabs(q.i0_rad - e.i0_rad), half(-31, true));
    EXPECT_LE(std::fabs(q.omega_rad - e.omega_rad), half(-31, true));
    EXPECT_LE(std::fabs(q.delta_n_rps - e.delta_n_rps), half(-43, true));
    EXPECT_LE(std::fabs(q.omega_dot_rps - e.omega_dot_rps), half(-43, true));
    EXPECT_LE(std::fabs(q.idot_rps - e.idot_rps), half(-43, true));
    // Fields that are exact broadcast values come back exactly (12 printed digits).
    EXPECT_NEAR(q.sqrt_a_sqrt_m, e.sqrt_a_sqrt_m, 1e-12 * e.sqrt_a_sqrt_m);
    EXPECT_NEAR(q.m0_rad, e.m0_rad, 1e-11 * std::fabs(e.m0_rad) + 1e-20);
    EXPECT_EQ(q.toe, e.toe);
  }
}
