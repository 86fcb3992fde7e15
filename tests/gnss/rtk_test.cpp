// DGPS and L1 RTK (ground/gnss/rtk.hpp) on the GEONET pair against RTKLIB (docs/gnss.md,
// "Differential positioning and RTK"): kinematic fix rate and agreement with rnx2rtkp's fixed
// positions (the data set's reference file, and rnx2rtkp run here with a 10 deg mask), static,
// DGPS, instantaneous ambiguity resolution without wrong fixes; base epoch matching.
#include "dgkit/gnss/rtk.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/solution_io.hpp"
#include "gnss/gnss_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::gnss {
namespace {

const std::string kGeonet = DGKIT_DATA_DIR + "/gnss/geonet-rtk";
const std::string kRover = kGeonet + "/07590920.05o";
const std::string kBase = kGeonet + "/30400920.05o";
const std::string kNav = kGeonet + "/30400920.05n";
const std::string kRefPos = kGeonet + "/rtklib-kinematic-L1.pos";
const Eigen::Vector3d kBasePos(-3978241.958, 3382840.234, 3649900.853);
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Geonet {
  ObsData rover, base;
  NavStore nav;
};

const Geonet* LoadGeonet() {
  static std::optional<Geonet> g;
  static bool tried = false;
  if (!tried) {
    tried = true;
    auto r = ReadRinexObs(kRover);
    auto b = ReadRinexObs(kBase);
    auto n = ReadRinexNav(kNav);
    if (r.ok() && b.ok() && n.ok()) g = Geonet{std::move(*r), std::move(*b), std::move(*n)};
  }
  return g ? &*g : nullptr;
}

#define REQUIRE_GEONET()            \
  const Geonet* geo = LoadGeonet(); \
  if (!geo) GTEST_SKIP() << "GEONET data missing or unreadable under " << kGeonet;

int Count(const std::vector<PvtSolution>& s, SolutionQuality q) {
  int n = 0;
  for (const auto& x : s) n += x.quality == q;
  return n;
}

// RMS of the 3D differences of the epochs fixed in both, and how many there are.
double FixedRmsVs(const std::vector<PvtSolution>& ours, const std::vector<PosRecord>& ref,
                  int* common) {
  std::map<int64_t, Eigen::Vector3d> r;
  for (const auto& p : ref)
    if (p.q == 1) r[(p.t.ns + 500000) / 1000000] = p.r_e_m;
  double s = 0;
  *common = 0;
  for (const auto& x : ours) {
    if (x.quality != SolutionQuality::kFix) continue;
    auto it = r.find((x.t.ns + 500000) / 1000000);
    if (it == r.end()) continue;
    s += (x.r_e_m - it->second).squaredNorm();
    ++*common;
  }
  return *common ? std::sqrt(s / *common) : 1e9;
}

Eigen::Vector3d FixedMean(const std::vector<PvtSolution>& s, int* n) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  *n = 0;
  for (const auto& x : s)
    if (x.quality == SolutionQuality::kFix) m += x.r_e_m, ++*n;
  return *n ? Eigen::Vector3d(m / *n) : m;
}

// rnx2rtkp, the peer, on the GEONET pair (L1, ECEF output, the known base position) with the
// mode options `args`: its solutions, or nullopt when RTKLIB is not installed (tools/test.sh
// installs it). A run that fails or writes an unreadable file is a test failure.
std::optional<std::vector<PosRecord>> RunRnx2rtkp(const std::string& args,
                                                  const std::string& name) {
  if (!gnss_test::HaveTool("rnx2rtkp")) return std::nullopt;
  const std::string out = gnss_test::TestDir("rnx2rtkp_" + name) + "/out.pos";
  const std::string cmd = "rnx2rtkp " + args + " -f 1 -e -r " + std::to_string(kBasePos.x()) + " " +
                          std::to_string(kBasePos.y()) + " " + std::to_string(kBasePos.z()) +
                          " -o " + out + " " + kRover + " " + kBase + " " + kNav + " 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) {
    ADD_FAILURE() << "failed: " << cmd;
    return std::nullopt;
  }
  auto ref = ReadPos(out);
  if (!ref.ok()) {
    ADD_FAILURE() << ref.message();
    return std::nullopt;
  }
  return std::move(*ref);
}

TEST(GnssRtk, NearestBaseEpochWithinTolerance) {
  std::vector<ObsEpoch> base(3);
  base[0].t = GpsTime::FromSeconds(1000);
  base[1].t = GpsTime::FromSeconds(1030);
  base[2].t = GpsTime::FromSeconds(1060);
  EXPECT_EQ(NearestBaseEpoch(base, GpsTime::FromSeconds(1000), 1.0), 0u);
  EXPECT_EQ(NearestBaseEpoch(base, GpsTime::FromSeconds(1041), 30.0), 1u);
  EXPECT_EQ(NearestBaseEpoch(base, GpsTime::FromSeconds(1050), 30.0), 2u);
  EXPECT_EQ(NearestBaseEpoch(base, GpsTime::FromSeconds(1045), 30.0), 1u);  // tie: earlier
  EXPECT_EQ(NearestBaseEpoch(base, GpsTime::FromSeconds(1095), 30.0), std::nullopt);
  EXPECT_EQ(NearestBaseEpoch(base, GpsTime::FromSeconds(1015.5), 14.0), std::nullopt);
  EXPECT_EQ(NearestBaseEpoch({}, GpsTime::FromSeconds(1000), 30.0), std::nullopt);
}

TEST(GnssRtk, GeonetKinematicL1FixesAsRtklibAndAgreesToTheMillimetre) {
  REQUIRE_GEONET();
  auto ref = ReadPos(kRefPos);
  ASSERT_TRUE(ref.ok()) << ref.message();
  RtkOptions o;
  RtkRunStats st;
  const auto sols = SolveRtkAll(geo->rover, geo->base, kBasePos, geo->nav, o, &st);
  const int fixed = Count(sols, SolutionQuality::kFix);
  int common = 0;
  const double rms = FixedRmsVs(sols, *ref, &common);
  std::printf(
      "kinematic L1, 15 deg: %zu solutions, %d fixed (%.1f %%), %d float; %d fixed in "
      "both, 3D RMS %.4f m vs rnx2rtkp\n",
      sols.size(), fixed, 100.0 * fixed / sols.size(), Count(sols, SolutionQuality::kFloat), common,
      rms);
  EXPECT_EQ(sols.size(), 115u);  // as rnx2rtkp: the last 5 epochs have too few satellites
  EXPECT_GE(fixed, 0.99 * static_cast<double>(sols.size()));
  EXPECT_GE(common, 110);
  EXPECT_LT(rms, 0.01);
}

TEST(GnssRtk, GeonetKinematicL1TenDegreeMaskAgreesWithRnx2rtkp) {
  REQUIRE_GEONET();
  if (!gnss_test::HaveTool("rnx2rtkp"))
    GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) not installed";
  const auto ref = RunRnx2rtkp("-p 2 -m 10", "m10");
  ASSERT_TRUE(ref.has_value());
  int ref_fixed = 0;
  for (const auto& p : *ref) ref_fixed += p.q == 1;
  RtkOptions o;
  o.elevation_mask_rad = 10 * kDeg;
  o.spp.elevation_mask_rad = 10 * kDeg;
  const auto sols = SolveRtkAll(geo->rover, geo->base, kBasePos, geo->nav, o);
  const int fixed = Count(sols, SolutionQuality::kFix);
  int common = 0;
  const double rms = FixedRmsVs(sols, *ref, &common);
  std::printf(
      "kinematic L1, 10 deg: %zu solutions, %d fixed (%.1f %%; rnx2rtkp %d of %zu); %d "
      "fixed in both, 3D RMS %.4f m\n",
      sols.size(), fixed, 100.0 * fixed / sols.size(), ref_fixed, ref->size(), common, rms);
  EXPECT_EQ(sols.size(), 120u);
  EXPECT_GE(fixed, 0.99 * static_cast<double>(sols.size()));
  EXPECT_GE(common, ref_fixed - 1);
  EXPECT_LT(rms, 0.01);
}

// Fixed epochs of an instantaneous run, and how many are more than 5 cm from their mean.
struct InstantaneousResult {
  int fixed = 0, wrong = 0;
  size_t epochs = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
};
InstantaneousResult RunInstantaneous(const Geonet& g, RtkOptions o, RtkRunStats* st = nullptr) {
  o.instantaneous = true;
  o.partial_fix = false;  // single-epoch partial fixing gives wrong fixes here (docs/gnss.md)
  const auto sols = SolveRtkAll(g.rover, g.base, kBasePos, g.nav, o, st);
  InstantaneousResult r;
  r.epochs = sols.size();
  r.mean = FixedMean(sols, &r.fixed);
  for (const auto& x : sols)
    if (x.quality == SolutionQuality::kFix && (x.r_e_m - r.mean).norm() > 0.05) ++r.wrong;
  return r;
}

// rnx2rtkp -i (instantaneous AR, L1) with this mask: its fixed epoch count, or -1 without RTKLIB.
int Rnx2rtkpInstantaneousFixed(int mask_deg) {
  const auto ref =
      RunRnx2rtkp("-p 2 -i -m " + std::to_string(mask_deg), "inst" + std::to_string(mask_deg));
  if (!ref) return -1;
  int n = 0;
  for (const auto& p : *ref) n += p.q == 1;
  return n;
}

// Instantaneous AR (issue 5): more epochs fixed than rnx2rtkp -i (32 of 115 at 15 deg, data
// README), none wrong. The base (GEONET, dual frequency) has its L1 code smoothed divergence-free
// (docs/gnss.md, "Base code smoothing"); the rover stays single-epoch L1.
TEST(GnssRtk, GeonetInstantaneousFixesMoreThanRtklibWithNoWrongFix) {
  REQUIRE_GEONET();
  // The kinematic solution's fixed mean (rnx2rtkp's, data README) as an independent truth.
  const Eigen::Vector3d rtk_mean(-3976219.1883, 3382371.6062, 3652511.1455);
  for (const int mask_deg : {15, 10}) {
    RtkOptions o;
    o.elevation_mask_rad = mask_deg * kDeg;
    o.spp.elevation_mask_rad = mask_deg * kDeg;
    RtkRunStats st;
    const InstantaneousResult r = RunInstantaneous(*geo, o, &st);
    int peer = Rnx2rtkpInstantaneousFixed(mask_deg);
    // Without RTKLIB (a required package: tools/install-deps.sh) the 15 deg comparison uses the
    // data README's figure; the 10 deg one has no recorded figure, so it fails rather than
    // silently passing.
    if (peer < 0 && mask_deg == 15) peer = 32;
    ASSERT_GE(peer, 0) << "rnx2rtkp (Debian package rtklib) is needed for the " << mask_deg
                       << " deg comparison";
    std::printf(
        "instantaneous L1, %d deg: %d of %zu fixed (%.1f %%; rnx2rtkp -i %d), %d wrong (> 5 cm "
        "from the mean), mean %.4f m from the kinematic mean; %llu base codes smoothed\n",
        mask_deg, r.fixed, r.epochs, 100.0 * r.fixed / static_cast<double>(r.epochs), peer, r.wrong,
        (r.mean - rtk_mean).norm(), static_cast<unsigned long long>(st.base_code_smoothed));
    EXPECT_EQ(r.wrong, 0) << mask_deg;
    EXPECT_LT((r.mean - rtk_mean).norm(), 0.01) << mask_deg;
    EXPECT_GT(st.base_code_smoothed, 1000u) << mask_deg;
    EXPECT_GT(r.fixed, peer) << mask_deg;
  }
}

// The gain does not hang on one setting: time constants from 2 to 100 base epochs (30 s each).
TEST(GnssRtk, GeonetInstantaneousGainHoldsForSmoothingFrom2To100Epochs) {
  REQUIRE_GEONET();
  for (const double tau_s : {60.0, 300.0, 900.0, 3000.0}) {
    RtkOptions o;
    o.base_code_smoothing_s = tau_s;
    const InstantaneousResult r = RunInstantaneous(*geo, o);
    std::printf("instantaneous L1, base smoothing %.0f s: %d of %zu fixed, %d wrong\n", tau_s,
                r.fixed, r.epochs, r.wrong);
    EXPECT_EQ(r.wrong, 0) << tau_s;
    EXPECT_GT(r.fixed, 32) << tau_s;  // rnx2rtkp -i: 32
  }
}

// Without the base smoothing: RTKLIB's information, RTKLIB's result (31-32 of 115), none wrong;
// with RTKLIB's troposphere (hydrostatic only) at least as many.
TEST(GnssRtk, GeonetInstantaneousRawBaseHasNoWrongFix) {
  REQUIRE_GEONET();
  RtkOptions o;
  o.base_code_smoothing_s = 0;
  RtkRunStats st;
  const InstantaneousResult r = RunInstantaneous(*geo, o, &st);
  o.tropo_rel_humidity = 0;
  const InstantaneousResult dry = RunInstantaneous(*geo, o);
  std::printf(
      "instantaneous L1, raw base: %d of %zu fixed, %d wrong; hydrostatic troposphere "
      "only: %d fixed, %d wrong\n",
      r.fixed, r.epochs, r.wrong, dry.fixed, dry.wrong);
  EXPECT_EQ(st.base_code_smoothed, 0u);
  EXPECT_EQ(r.wrong, 0);
  EXPECT_EQ(dry.wrong, 0);
  EXPECT_GE(r.fixed, 0.25 * static_cast<double>(r.epochs));
  EXPECT_GE(dry.fixed, r.fixed);
}

TEST(GnssRtk, GeonetStaticAndDgps) {
  REQUIRE_GEONET();
  const Eigen::Vector3d rtk_mean(-3976219.1883, 3382371.6062, 3652511.1455);
  RtkOptions s;
  s.mode = RtkMode::kStatic;
  const auto st = SolveRtkAll(geo->rover, geo->base, kBasePos, geo->nav, s);
  int n = 0;
  const Eigen::Vector3d m = FixedMean(st, &n);
  double max_dev = 0;
  for (const auto& x : st)
    if (x.quality == SolutionQuality::kFix) max_dev = std::max(max_dev, (x.r_e_m - m).norm());
  std::printf("static L1: %d of %zu fixed, max %.4f m from the mean, mean %.4f m from kinematic\n",
              n, st.size(), max_dev, (m - rtk_mean).norm());
  EXPECT_GE(n, 0.95 * static_cast<double>(st.size()));
  EXPECT_LT(max_dev, 0.01);
  EXPECT_LT((m - rtk_mean).norm(), 0.01);

  RtkOptions d;
  d.mode = RtkMode::kDgps;
  const auto dg = SolveRtkAll(geo->rover, geo->base, kBasePos, geo->nav, d);
  ASSERT_EQ(dg.size(), 115u);
  double s2 = 0;
  for (const auto& x : dg) {
    EXPECT_EQ(x.quality, SolutionQuality::kDgps);
    s2 += (x.r_e_m - rtk_mean).squaredNorm();
  }
  const double rms = std::sqrt(s2 / dg.size());
  // rnx2rtkp -p 1 on the same data: 0.770 m (docs/gnss.md); run here when installed.
  double peer_rms = -1;
  if (const auto ref = RunRnx2rtkp("-p 1", "dgps"); ref && !ref->empty()) {
    double r2 = 0;
    for (const auto& p : *ref) r2 += (p.r_e_m - rtk_mean).squaredNorm();
    peer_rms = std::sqrt(r2 / static_cast<double>(ref->size()));
  } else {
    peer_rms = 0.770;  // without RTKLIB: the figure rnx2rtkp gave here (docs/gnss.md)
  }
  std::printf("dgps: %zu epochs, 3D RMS %.3f m from the RTK mean (rnx2rtkp -p 1: %.3f m)\n",
              dg.size(), rms, peer_rms);
  EXPECT_LT(rms, 1.0);
  EXPECT_LT(rms, peer_rms);  // the smoothed base code
}

TEST(GnssRtk, WithoutBaseEpochsTheRoverIsSinglePoint) {
  REQUIRE_GEONET();
  ObsData base = geo->base;
  base.epochs.erase(base.epochs.begin() + 10, base.epochs.end());  // base ends after 5 min
  RtkOptions o;
  o.base_time_tolerance_s = 1.0;
  RtkRunStats st;
  const auto sols = SolveRtkAll(geo->rover, base, kBasePos, geo->nav, o, &st);
  EXPECT_EQ(st.no_base, 110u);
  EXPECT_GT(Count(sols, SolutionQuality::kSingle), 100);
  EXPECT_GE(Count(sols, SolutionQuality::kFix), 8);
}

}  // namespace
}  // namespace dgkit::gnss
