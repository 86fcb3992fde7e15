// The GNSS engine on real receiver data against RTKLIB 2.4.3 b34 (Debian), issue 5 part 1:
//  a. ubx_20080526.ubx -> our RINEX 3.04 obs/nav vs convbin's (the data set's reference files and,
//     when convbin is installed, convbin run here on the same capture without its NMEA bytes), and
//     rnx2rtkp single point from our RINEX vs from convbin's;
//  b. single point on the GEONET rover with broadcast iono and Saastamoinen vs rnx2rtkp;
//  c. damaged real input: a malformed RINEX line, corrupted UBX frames.
// Files are kept under the build tree (gnss_test_files/) for inspection.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "dgkit/common/ubx.hpp"
#include "dgkit/common/ubx_messages.hpp"
#include "dgkit/gnss/lnav.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/solution_io.hpp"
#include "dgkit/gnss/spp.hpp"
#include "dgkit/gnss/ubx_input.hpp"
#include "gnss/gnss_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::gnss {
namespace {

const std::string kData = DGKIT_DATA_DIR;
const std::string kUbx = kData + "/gnss/rtklib-ubx/ubx_20080526.ubx";
const std::string kConvObs = kData + "/gnss/rtklib-ubx/ubx_20080526.obs";
const std::string kConvNav = kData + "/gnss/rtklib-ubx/ubx_20080526.nav";
const std::string kGeonet = kData + "/gnss/geonet-rtk";
const std::string kSppConf = kGeonet + "/rtklib-spp-brdc.conf";

#define REQUIRE_FILE(path)                                                                \
  do {                                                                                    \
    if (!gnss_test::ReadText(path)) GTEST_SKIP() << "real data file missing: " << (path); \
  } while (0)

// ---- A plain-text view of RINEX 3 observation records (independent of our reader) ----

struct TextObs {
  std::vector<std::string> types;                                    // of GPS
  std::map<std::string, std::map<std::string, std::string>> epochs;  // epoch line -> sat -> line
  std::vector<std::string> order;                                    // epoch lines in order
};

TextObs ReadTextObs(const std::string& text) {
  TextObs t;
  std::istringstream in(text);
  std::string line, cur;
  bool header = true;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
    if (header) {
      if (line.find("SYS / # / OBS TYPES") != std::string::npos && line[0] == 'G') {
        std::istringstream ss(line.substr(6, 54));
        for (std::string s; ss >> s;) t.types.push_back(s);
      }
      if (line.find("END OF HEADER") != std::string::npos) header = false;
      continue;
    }
    if (line.empty()) continue;
    if (line[0] == '>') {
      cur = line.substr(0, 35);
      t.order.push_back(cur);
      t.epochs[cur];
      continue;
    }
    t.epochs[cur][line.substr(0, 3)] = line;
  }
  return t;
}

struct Field16 {
  std::string value;  // the F14.3 text trimmed
  char lli = ' ';
};
Field16 FieldOf(const std::string& line, size_t k) {
  Field16 f;
  const size_t at = 3 + 16 * k;
  if (at < line.size()) {
    std::string v = line.substr(at, 14);
    const size_t a = v.find_first_not_of(' ');
    f.value = a == std::string::npos ? "" : v.substr(a);
    while (!f.value.empty() && f.value.back() == ' ') f.value.pop_back();
  }
  if (at + 14 < line.size()) f.lli = line[at + 14];
  return f;
}

struct ObsComparison {
  int epochs_compared = 0, values_compared = 0, value_mismatches = 0;
  int lli_equal = 0, lli_first_epoch_of_theirs = 0, lli_on_blank_value = 0, lli_other = 0;
  std::vector<std::string> ours_only_epochs;
};

// Every convbin value must be ours to the printed digit; LLI differences are only the two kinds
// docs/gnss.md names.
ObsComparison CompareObs(const TextObs& ours, const TextObs& theirs) {
  ObsComparison c;
  std::set<std::string> seen_sats;  // satellites already met in their file
  for (const std::string& ep : theirs.order) {
    auto it = ours.epochs.find(ep);
    EXPECT_NE(it, ours.epochs.end()) << "convbin epoch missing in ours: " << ep;
    if (it == ours.epochs.end()) continue;
    ++c.epochs_compared;
    const auto& their_sats = theirs.epochs.at(ep);
    EXPECT_EQ(it->second.size(), their_sats.size()) << ep;
    for (const auto& [sat, tline] : their_sats) {
      auto o = it->second.find(sat);
      EXPECT_NE(o, it->second.end()) << sat << " missing at " << ep;
      if (o == it->second.end()) continue;
      const bool first = seen_sats.insert(sat).second;
      for (size_t k = 0; k < theirs.types.size(); ++k) {
        const Field16 a = FieldOf(o->second, k), b = FieldOf(tline, k);
        ++c.values_compared;
        if (a.value != b.value) {
          ++c.value_mismatches;
          ADD_FAILURE() << sat << " " << theirs.types[k] << " at " << ep << ": ours '" << a.value
                        << "', convbin '" << b.value << "'";
        }
        if (theirs.types[k][0] != 'L') continue;
        const int la = a.lli == ' ' ? 0 : a.lli - '0', lb = b.lli == ' ' ? 0 : b.lli - '0';
        if (la == lb) {
          ++c.lli_equal;
        } else if (b.value.empty() && a.value.empty()) {
          ++c.lli_on_blank_value;
          std::printf("convbin LLI %d on a blank phase: %s at %s\n", lb, sat.c_str(), ep.c_str());
        } else if (first && lb == (la | 1)) {
          ++c.lli_first_epoch_of_theirs;
        } else {
          ++c.lli_other;
          ADD_FAILURE() << sat << " LLI at " << ep << ": ours " << la << ", convbin " << lb;
        }
      }
    }
  }
  for (const std::string& ep : ours.order) {
    if (!theirs.epochs.count(ep)) c.ours_only_epochs.push_back(ep);
  }
  return c;
}

struct Converted {
  std::string obs, nav;
  GnssStreamData data;
};
Converted ConvertUbx(const std::string& ubx_path) {
  Converted c;
  auto d = ReadUbxFile(ubx_path);
  EXPECT_TRUE(d.ok()) << d.message();
  if (!d.ok()) return c;
  c.data = std::move(*d);
  RinexWriteOptions w;
  w.date_utc = CalendarTime{2026, 1, 1, 0, 0, 0, 0};
  c.obs = FormatRinexObs(c.data.obs, w);
  c.nav = FormatRinexNav(c.data.nav, w);
  return c;
}

// The capture's UBX frames without the bytes between them (NMEA), as a new file.
std::string UbxOnlyCopy(const std::string& src, const std::string& dir) {
  auto text = gnss_test::ReadText(src);
  std::vector<uint8_t> in(text->begin(), text->end()), out;
  ubx::Framer f;
  f.Push(in,
         [&](const ubx::Frame& fr) { out.insert(out.end(), fr.bytes.begin(), fr.bytes.end()); });
  f.Finish([&](const ubx::Frame& fr) { out.insert(out.end(), fr.bytes.begin(), fr.bytes.end()); });
  const std::string path = dir + "/ubx_only.ubx";
  EXPECT_TRUE(gnss_test::WriteBytes(path, out));
  return path;
}

TEST(GnssRealData, UbxToRinexEqualsConvbinReference) {
  REQUIRE_FILE(kUbx);
  REQUIRE_FILE(kConvObs);
  const Converted ours = ConvertUbx(kUbx);
  const std::string dir = gnss_test::TestDir("convbin_reference");
  gnss_test::WriteText(dir + "/ours.obs", ours.obs);
  gnss_test::WriteText(dir + "/ours.nav", ours.nav);
  const TextObs a = ReadTextObs(ours.obs), b = ReadTextObs(*gnss_test::ReadText(kConvObs));
  EXPECT_EQ(a.types, (std::vector<std::string>{"C1C", "L1C", "D1C", "S1C"}));
  EXPECT_EQ(a.types, b.types);
  EXPECT_EQ(a.order.size(), 242u);
  ASSERT_EQ(b.order.size(), 237u);
  const ObsComparison c = CompareObs(a, b);
  EXPECT_EQ(c.value_mismatches, 0);
  EXPECT_EQ(c.lli_other, 0);
  // convbin dropped our first 5 epochs (because of the NMEA between the frames: see the UBX-only
  // test below); on its first epoch every satellite starts an arc for it, not for us.
  ASSERT_EQ(c.ours_only_epochs.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(c.ours_only_epochs[i], a.order[i]);
  EXPECT_EQ(c.lli_first_epoch_of_theirs, 11);
  EXPECT_EQ(c.lli_on_blank_value, 2);
  std::printf(
      "vs convbin reference: %d epochs, %d values equal to the printed digit, %d LLI equal, "
      "%d LLI on convbin's first epoch, %d LLI on blank phases, ours has %zu more epochs\n",
      c.epochs_compared, c.values_compared - c.value_mismatches, c.lli_equal,
      c.lli_first_epoch_of_theirs, c.lli_on_blank_value, c.ours_only_epochs.size());
  // Navigation: every GPS record identical, field by field as printed.
  int their_other = 0;
  const auto na = gnss_test::NavRecords(ours.nav, nullptr),
             nb = gnss_test::NavRecords(*gnss_test::ReadText(kConvNav), &their_other);
  EXPECT_EQ(na.size(), 18u);
  ASSERT_EQ(na.size(), nb.size());
  int fields = 0;
  for (const auto& [key, lines] : nb) {
    auto it = na.find(key);
    ASSERT_NE(it, na.end()) << key;
    ASSERT_EQ(it->second.size(), lines.size()) << key;
    for (size_t l = 0; l < lines.size(); ++l) {
      EXPECT_EQ(it->second[l], lines[l]) << key << " line " << l;
      fields += l == 0 ? 3 : (l == 7 ? 2 : 4);
    }
  }
  std::printf(
      "navigation: %zu GPS records, %d fields identical; convbin also wrote %d SBAS records "
      "(not decoded by dgkit)\n",
      nb.size(), fields, their_other);
}

TEST(GnssRealData, UbxToRinexEqualsConvbinRunOnTheSameFrames) {
  REQUIRE_FILE(kUbx);
  if (!gnss_test::HaveTool("convbin"))
    GTEST_SKIP() << "convbin (Debian package rtklib) not installed";
  const std::string dir = gnss_test::TestDir("convbin_live");
  const std::string ubx = UbxOnlyCopy(kUbx, dir);
  const std::string cmd = "cd " + dir +
                          " && convbin -r ubx -v 3.04 -od -os -oi -ot -ol -o conv.obs -n conv.nav "
                          "ubx_only.ubx > convbin.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Converted ours = ConvertUbx(ubx);
  gnss_test::WriteText(dir + "/ours.obs", ours.obs);
  gnss_test::WriteText(dir + "/ours.nav", ours.nav);
  const TextObs a = ReadTextObs(ours.obs), b = ReadTextObs(*gnss_test::ReadText(dir + "/conv.obs"));
  ASSERT_EQ(b.order.size(), 242u);  // without the NMEA bytes convbin keeps every epoch
  const ObsComparison c = CompareObs(a, b);
  EXPECT_EQ(c.value_mismatches, 0);
  EXPECT_TRUE(c.ours_only_epochs.empty());
  EXPECT_EQ(c.lli_first_epoch_of_theirs, 0);  // the same arcs: identical slip flags
  EXPECT_EQ(c.lli_on_blank_value, 2);
  EXPECT_EQ(c.lli_other, 0);
  std::printf(
      "vs convbin on the same frames: %d epochs, %d values, %d LLI equal, %d LLI on blank "
      "phases\n",
      c.epochs_compared, c.values_compared, c.lli_equal, c.lli_on_blank_value);
  const auto na = gnss_test::NavRecords(ours.nav, nullptr),
             nb = gnss_test::NavRecords(*gnss_test::ReadText(dir + "/conv.nav"), nullptr);
  EXPECT_EQ(na, nb);
}

std::map<std::string, std::string> PosLines(const std::string& path) {
  std::map<std::string, std::string> m;
  auto text = gnss_test::ReadText(path);
  if (!text) return m;
  std::istringstream in(*text);
  for (std::string l; std::getline(in, l);) {
    if (l.empty() || l[0] == '%') continue;
    m[l.substr(0, 23)] = l.substr(23);
  }
  return m;
}

TEST(GnssRealData, Rnx2rtkpSolvesOurRinexAsConvbins) {
  REQUIRE_FILE(kUbx);
  REQUIRE_FILE(kConvObs);
  if (!gnss_test::HaveTool("rnx2rtkp"))
    GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) not installed";
  const std::string dir = gnss_test::TestDir("rnx2rtkp_ubx");
  const Converted ours = ConvertUbx(kUbx);
  gnss_test::WriteText(dir + "/ours.obs", ours.obs);
  gnss_test::WriteText(dir + "/ours.nav", ours.nav);
  const std::string run = "rnx2rtkp -k " + kSppConf + " -o " + dir;
  ASSERT_EQ(std::system(
                (run + "/ours.pos " + dir + "/ours.obs " + dir + "/ours.nav 2>/dev/null").c_str()),
            0);
  ASSERT_EQ(std::system((run + "/conv.pos " + kConvObs + " " + kConvNav + " 2>/dev/null").c_str()),
            0);
  const auto pa = PosLines(dir + "/ours.pos"), pb = PosLines(dir + "/conv.pos");
  EXPECT_EQ(pa.size(), 242u);
  ASSERT_EQ(pb.size(), 237u);
  int identical = 0;
  double max_diff = 0;
  for (const auto& [t, line] : pb) {
    auto it = pa.find(t);
    ASSERT_NE(it, pa.end()) << t;
    if (it->second == line) {
      ++identical;
      continue;
    }
    // rnx2rtkp starts each epoch from the previous solution; our RINEX gives it 5 more epochs
    // before convbin's first, so the iteration may stop at a different 0.1 mm.
    double x1, y1, z1, x2, y2, z2;
    std::sscanf(it->second.c_str(), "%lf %lf %lf", &x1, &y1, &z1);
    std::sscanf(line.c_str(), "%lf %lf %lf", &x2, &y2, &z2);
    max_diff = std::max({max_diff, std::fabs(x1 - x2), std::fabs(y1 - y2), std::fabs(z1 - z2)});
  }
  EXPECT_LE(max_diff, 2e-4);
  std::printf(
      "rnx2rtkp single point: %d of %zu epochs print identically from our RINEX and from "
      "convbin's, the others within %.4f m\n",
      identical, pb.size(), max_diff);
}

TEST(GnssRealData, ConvbinsRinex3FilesReadBackAsOurDecode) {
  // Our RINEX 3 readers on files we did not write: convbin's mixed GPS + SBAS observation and
  // navigation files.
  REQUIRE_FILE(kConvObs);
  const Converted ours = ConvertUbx(kUbx);
  auto obs = ReadRinexObs(kConvObs);
  ASSERT_TRUE(obs.ok()) << obs.message();
  ASSERT_EQ(obs->epochs.size(), 237u);
  int values = 0;
  for (size_t k = 0; k < obs->epochs.size(); ++k) {
    const ObsEpoch& a = obs->epochs[k];
    const ObsEpoch& b = ours.data.obs.epochs[k + 5];
    ASSERT_EQ(a.t, b.t);
    ASSERT_EQ(a.sats.size(), b.sats.size());
    for (size_t s = 0; s < a.sats.size(); ++s) {
      const SignalObs& x = a.sats[s].signals[0];
      const SignalObs& y = b.sats[s].signals[0];
      ASSERT_EQ(a.sats[s].sat, b.sats[s].sat);
      EXPECT_EQ(x.has_cp(), y.has_cp());
      // convbin printed our values with %14.3f: reading gives them back to 0.5 mm / mcycle.
      EXPECT_NEAR(x.pr_m, y.pr_m, 5.0001e-4);
      EXPECT_NEAR(x.has_cp() ? x.cp_cycles : 0, y.has_cp() ? y.cp_cycles : 0, 5.0001e-4);
      EXPECT_NEAR(x.doppler_hz, y.doppler_hz, 5.0001e-4);
      EXPECT_EQ(x.cn0_dbhz, y.cn0_dbhz);
      values += 4;
    }
  }
  auto nav = ReadRinexNav(kConvNav);
  ASSERT_TRUE(nav.ok()) << nav.message();
  ASSERT_EQ(nav->size(), ours.data.nav.size());  // the SBAS records skipped
  for (const GpsEphemeris* e : ours.data.nav.All()) {
    const GpsEphemeris* r = nav->SelectIode(e->sat, e->toe, e->iode);
    ASSERT_NE(r, nullptr) << e->sat.ToString();
    auto same = [](double a, double b) {
      return std::fabs(a - b) <= 5e-12 * std::fabs(a) + 1e-300;
    };
    EXPECT_EQ(r->toc, e->toc);
    EXPECT_EQ(r->t_transmit, e->t_transmit);
    EXPECT_EQ(r->iodc, e->iodc);
    EXPECT_TRUE(same(r->sqrt_a_sqrtm, e->sqrt_a_sqrtm) && same(r->m0_rad, e->m0_rad) &&
                same(r->omega_dot_rps, e->omega_dot_rps) && same(r->af0_s, e->af0_s) &&
                same(r->tgd_s, e->tgd_s))
        << e->sat.ToString();
  }
  std::printf("convbin's RINEX 3.04 read back: %d observation values, %zu GPS ephemerides\n",
              values, nav->size());
}

TEST(GnssRealData, SubframeParityChainOfTheRealSfrbData) {
  // RXM-SFRB carries no parity, but the ICD makes D29 = D30 = 0 at the end of words 2 and 10 by
  // choosing their "t" bits; computing the parity chain from word 1 (D29* = D30* = 0) over the
  // real data must give those zeros in every GPS subframe.
  REQUIRE_FILE(kUbx);
  auto text = gnss_test::ReadText(kUbx);
  std::vector<uint8_t> in(text->begin(), text->end());
  int subframes = 0, ok2 = 0, ok10 = 0;
  ubx::Framer f;
  f.Push(in, [&](const ubx::Frame& fr) {
    if (fr.cls != 0x02 || fr.id != 0x11) return;
    auto sf = ubx::DecodeRxmSfrb(fr.payload);
    if (!sf.ok() || sf->is_sbas()) return;
    ++subframes;
    bool d29 = false, d30 = false;
    for (size_t i = 0; i < 10; ++i) {
      const uint32_t p = LnavParity(sf->words[i], d29, d30);
      d29 = (p >> 1) & 1;
      d30 = p & 1;
      if (i == 1 && !d29 && !d30) ++ok2;
      if (i == 9 && !d29 && !d30) ++ok10;
    }
  });
  EXPECT_EQ(subframes, 360);
  EXPECT_EQ(ok2, subframes);
  EXPECT_EQ(ok10, subframes);
}

TEST(GnssRealData, SinglePointOnGeonetMatchesRnx2rtkp) {
  const std::string obs = kGeonet + "/07590920.05o", nav = kGeonet + "/07590920.05n";
  const std::string ref_path = kGeonet + "/rtklib-spp-brdc.pos";
  REQUIRE_FILE(obs);
  REQUIRE_FILE(ref_path);
  std::string ref = ref_path;
  if (gnss_test::HaveTool("rnx2rtkp")) {
    // The reference again from the installed rnx2rtkp, the same configuration.
    const std::string dir = gnss_test::TestDir("rnx2rtkp_geonet");
    const std::string cmd =
        "rnx2rtkp -k " + kSppConf + " -o " + dir + "/spp.pos " + obs + " " + nav + " 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    ref = dir + "/spp.pos";
    const auto live = PosLines(ref), stored = PosLines(ref_path);
    EXPECT_EQ(live, stored) << "the installed rnx2rtkp differs from the data set's reference";
  }
  auto rtklib = ReadPos(ref);
  ASSERT_TRUE(rtklib.ok()) << rtklib.message();
  auto o = ReadRinexObs(obs);
  auto n = ReadRinexNav(nav);
  ASSERT_TRUE(o.ok() && n.ok());
  for (TropoMapping map : {TropoMapping::kCosZenith, TropoMapping::kNiell}) {
    SppOptions opt;  // 15 deg mask, Klobuchar, Saastamoinen: the configuration's models
    opt.tropo_mapping = map;
    SppRunStats st;
    const auto sols = SolveSinglePointAll(*o, *n, opt, &st);
    std::map<int64_t, Eigen::Vector3d> ours;
    for (const auto& s : sols) ours[(s.t.ns + 500'000) / 1'000'000] = s.r_e_m;
    double sum2 = 0, max_d = 0;
    int common = 0;
    for (const PosRecord& r : *rtklib) {
      auto it = ours.find((r.t.ns + 500'000) / 1'000'000);
      EXPECT_NE(it, ours.end()) << FormatIso(ToGpsCalendar(r.t));
      if (it == ours.end()) continue;
      const double d = (it->second - r.r_e_m).norm();
      sum2 += d * d;
      max_d = std::max(max_d, d);
      ++common;
    }
    const double rms = std::sqrt(sum2 / common);
    EXPECT_EQ(sols.size(), rtklib->size());
    EXPECT_EQ(common, static_cast<int>(rtklib->size()));
    EXPECT_LT(rms, 0.3);
    std::printf(
        "GEONET 0759 single point, %s mapping: %zu epochs (rnx2rtkp %zu), 3D RMS %.3f m, "
        "max %.3f m from rnx2rtkp; %llu epochs without a solution (too few satellites)\n",
        map == TropoMapping::kNiell ? "Niell" : "1/cos z", sols.size(), rtklib->size(), rms, max_d,
        static_cast<unsigned long long>(st.too_few_satellites));
  }
}

// RMS of the 3D differences over the epochs both solved; -1 when one epoch set differs.
double RmsAgainstPos(const std::vector<PvtSolution>& sols, const std::vector<PosRecord>& ref,
                     size_t* common_out) {
  std::map<int64_t, Eigen::Vector3d> ours;
  for (const auto& s : sols) ours[(s.t.ns + 500'000) / 1'000'000] = s.r_e_m;
  double sum2 = 0;
  size_t common = 0;
  for (const PosRecord& r : ref) {
    auto it = ours.find((r.t.ns + 500'000) / 1'000'000);
    if (it == ours.end()) continue;
    sum2 += (it->second - r.r_e_m).squaredNorm();
    ++common;
  }
  *common_out = common;
  return common ? std::sqrt(sum2 / static_cast<double>(common)) : -1;
}

TEST(GnssRealData, WithoutIonosphereCorrectionBothDataSetsMatchRnx2rtkp) {
  // The same comparison with the ionosphere off, on the GEONET rover and on the u-blox 6 data
  // (convbin's RINEX): the remaining models and the weighting of an uncorrected ionosphere.
  REQUIRE_FILE(kConvObs);
  if (!gnss_test::HaveTool("rnx2rtkp"))
    GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) not installed";
  const std::string dir = gnss_test::TestDir("rnx2rtkp_noiono");
  gnss_test::WriteText(
      dir + "/noiono.conf",
      "pos1-posmode       =single\npos1-ionoopt       =off\n"
      "pos1-tropopt       =saas\npos1-elmask        =15\nout-solformat      =xyz\n");
  const std::pair<std::string, std::string> sets[] = {
      {kGeonet + "/07590920.05o", kGeonet + "/07590920.05n"}, {kConvObs, kConvNav}};
  for (const auto& [obs, nav] : sets) {
    const std::string cmd = "rnx2rtkp -k " + dir + "/noiono.conf -o " + dir + "/r.pos " + obs +
                            " " + nav + " 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    auto ref = ReadPos(dir + "/r.pos");
    auto o = ReadRinexObs(obs);
    auto n = ReadRinexNav(nav);
    ASSERT_TRUE(ref.ok() && o.ok() && n.ok());
    SppOptions opt;
    opt.iono = IonoModel::kOff;
    opt.tropo_mapping = TropoMapping::kCosZenith;
    const auto sols = SolveSinglePointAll(*o, *n, opt);
    size_t common = 0;
    const double rms = RmsAgainstPos(sols, *ref, &common);
    EXPECT_EQ(sols.size(), ref->size());
    EXPECT_EQ(common, ref->size());
    EXPECT_LT(rms, 0.1);
    std::printf("%s, ionosphere off: %zu epochs, 3D RMS %.4f m from rnx2rtkp\n", obs.c_str(),
                common, rms);
  }
}

TEST(GnssRealData, SinglePointOnTheGeonetBaseIsWithinMetresOfItsKnownPosition) {
  const std::string obs = kGeonet + "/30400920.05o", nav = kGeonet + "/30400920.05n";
  REQUIRE_FILE(obs);
  auto o = ReadRinexObs(obs);
  auto n = ReadRinexNav(nav);
  ASSERT_TRUE(o.ok() && n.ok());
  const auto sols = SolveSinglePointAll(*o, *n, SppOptions{});
  ASSERT_GT(sols.size(), 100u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& s : sols) mean += s.r_e_m;
  mean /= static_cast<double>(sols.size());
  const Eigen::Vector3d base(-3978241.958, 3382840.234, 3649900.853);  // data README
  EXPECT_LT((mean - base).norm(), 3.0);
  std::printf("GEONET 3040 single point: mean %.2f m from the known base position\n",
              (mean - base).norm());
}

TEST(GnssRealData, MalformedLineInARealRinexFileIsReportedWithLineAndField) {
  const std::string obs = kGeonet + "/07590920.05o";
  REQUIRE_FILE(obs);
  std::string text = *gnss_test::ReadText(obs);
  // Line 29 is G07's line of the second epoch (types L1 C1 L2 P2): L1 in columns 0..13.
  size_t at = 0;
  for (int i = 1; i < 29; ++i) at = text.find('\n', at) + 1;
  ASSERT_EQ(text.substr(at, 14), "   -701908.445");
  text[at + 8] = 'x';
  const std::string dir = gnss_test::TestDir("bad_rinex");
  gnss_test::WriteText(dir + "/07590920.05o", text);
  auto r = ReadRinexObs(dir + "/07590920.05o");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), dir + "/07590920.05o:29: field 'L1 of G07': not a number: '-7019x8.445'");
}

TEST(GnssRealData, CorruptedFramesOfARealCaptureAreSkippedAndCounted) {
  REQUIRE_FILE(kUbx);
  std::string text = *gnss_test::ReadText(kUbx);
  // Damage one byte inside 10 RXM-RAW and 10 RXM-SFRB frames.
  std::vector<uint8_t> in(text.begin(), text.end());
  std::vector<uint64_t> raw_at, sfrb_at;
  ubx::Framer f;
  f.Push(in, [&](const ubx::Frame& fr) {
    if (fr.cls == 0x02 && fr.id == 0x10 && raw_at.size() < 10 && fr.offset > 20000) {
      raw_at.push_back(fr.offset);
    }
    if (fr.cls == 0x02 && fr.id == 0x11 && sfrb_at.size() < 10 && fr.offset > 20000) {
      sfrb_at.push_back(fr.offset);
    }
  });
  for (uint64_t o : raw_at) text[o + 20] ^= 0x40;
  for (uint64_t o : sfrb_at) text[o + 12] ^= 0x40;
  const std::string dir = gnss_test::TestDir("corrupt_ubx");
  gnss_test::WriteText(dir + "/bad.ubx", text);
  auto d = ReadUbxFile(dir + "/bad.ubx");
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->stats.checksum_errors, 20u);
  EXPECT_EQ(d->stats.epochs, 232u);
  EXPECT_GE(d->nav.size(), 16u);  // a few data sets lose a subframe but are heard again
  EXPECT_FALSE(d->problems.empty());
  std::printf(
      "20 damaged frames: %llu checksum errors, %llu epochs, %zu ephemerides; problems: %s\n",
      static_cast<unsigned long long>(d->stats.checksum_errors),
      static_cast<unsigned long long>(d->stats.epochs), d->nav.size(), d->problems.front().c_str());
}

}  // namespace
}  // namespace dgkit::gnss
