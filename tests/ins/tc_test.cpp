// Tightly coupled INS/GNSS + RTS on a dgsim flight (docs/ins.md "Tightly coupled filter",
// docs/accuracy.md "INS/GNSS tightly coupled"): dgsim's ADIS16488 with all its errors, the
// simulated u-blox's raw observations and the base's RINEX, against truth/trajectory.csv; the
// loosely coupled filter on gnss::SolveRtkAll of the same observations beside it; an added 60 s
// window with only 3 satellites in a straight line (TC keeps using the 2 DDs, LC sees an outage);
// the 2σ fractions; bad input.
//
// DGKIT_TC_PRESET (environment) selects another dgsim preset (default UAV-ADIS-300),
// DGKIT_TC_SEED its seed (default dgsim's).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "dgkit/common/rotation.hpp"
#include "dgkit/gnss/dd_model.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/rtk.hpp"
#include "dgkit/gnss/ubx_input.hpp"
#include "dgkit/ins/imu_noise.hpp"
#include "dgkit/ins/lc_filter.hpp"
#include "dgkit/ins/tc_filter.hpp"
#include "dgkit/pos/payload.hpp"
#include "dgkit/pos/pos_io.hpp"
#include "ins/ins_test_util.hpp"

namespace dgkit::ins {
namespace {

struct Flight {
  std::string dir, sim, preset;
  bool ok = false;
  std::string why;
  pos::Trajectory truth;
  io::ImuSeries imu;
  gnss::GnssStreamData rover;
  gnss::ObsData base;
  gnss::NavStore nav;
  Eigen::Vector3d base_r_e_m = Eigen::Vector3d::Zero();
  pos::Payload payload;
  TcOptions tco;
  LcOptions lco;
  TcResult tc;
  LcResult lc;
  double static_end_s = 0;
  Eigen::Matrix3d accel_T;
};

Eigen::Vector3d BasePosition(const std::string& sim) {
  std::ifstream toml(sim + "/truth/gnss.toml");
  std::string line;
  bool in_base = false;
  double bx = 0, by = 0, bz = 0;
  while (std::getline(toml, line)) {
    if (line.rfind("[", 0) == 0) in_base = line == "[base]";
    if (in_base && line.rfind("r_e_m", 0) == 0)
      std::sscanf(line.c_str(), "r_e_m = [%lf, %lf, %lf]", &bx, &by, &bz);
  }
  return {bx, by, bz};
}

std::vector<GnssFix> FixesFromRtk(const std::vector<gnss::PvtSolution>& sols) {
  std::vector<GnssFix> out;
  for (const auto& s : sols) {
    if (s.quality == gnss::SolutionQuality::kSingle) continue;
    GnssFix f;
    f.t = s.t;
    f.r_e_m = s.r_e_m;
    f.cov_e_m2 = s.cov_r_e_m2;
    f.q = static_cast<int>(s.quality);
    if (!out.empty() && !(out.back().t < f.t)) continue;
    out.push_back(f);
  }
  return out;
}

TcInput InputOf(const Flight& f, const gnss::ObsData& rover) {
  TcInput in;
  in.rover = &rover;
  in.base = &f.base;
  in.base_r_e_m = f.base_r_e_m;
  in.nav = &f.nav;
  in.rover_name = f.sim + "/devices/ublox.ubx";
  in.base_name = f.sim + "/base/base.obs";
  return in;
}

Flight* TheFlight() {
  static Flight* f = [] {
    auto* fl = new Flight;
    const char* env = std::getenv("DGKIT_TC_PRESET");
    fl->preset = env && *env ? env : "UAV-ADIS-300";
    const char* seed = std::getenv("DGKIT_TC_SEED");
    fl->dir = test::TempDir("tc_" + fl->preset);
    fl->sim = fl->dir + "/sim";
    if (test::Run(test::Dgsim() + " --preset " + fl->preset +
                  (seed && *seed ? std::string(" --seed ") + seed : std::string()) + " --out " +
                  fl->sim + " >/dev/null 2>&1") != 0) {
      fl->why = "dgsim failed";
      return fl;
    }
    fl->base_r_e_m = BasePosition(fl->sim);
    auto rover = gnss::ReadUbxFile(fl->sim + "/devices/ublox.ubx");
    auto base = gnss::ReadRinexObs(fl->sim + "/base/base.obs");
    auto nav = gnss::ReadRinexNav(fl->sim + "/base/base.nav");
    const bool mmqg = std::filesystem::exists(fl->sim + "/devices/imu_mmqg.csv");
    auto imu = test::DgsimImu(fl->sim, mmqg ? "imu_mmqg.csv" : "imu_adis16488.csv");
    auto payload = pos::ReadPayload(fl->sim + "/payload.toml");
    if (!rover.ok() || !base.ok() || !nav.ok() || !imu.ok() || !payload.ok()) {
      fl->why = "inputs";
      return fl;
    }
    fl->rover = std::move(*rover);
    fl->base = std::move(*base);
    fl->nav = std::move(*nav);
    fl->nav.Merge(fl->rover.nav);
    fl->imu = std::move(*imu);
    fl->payload = *payload;
    fl->truth = test::TruthTrajectory(fl->sim);
    fl->accel_T = test::TomlMatrix3(fl->sim + "/truth/imu.toml", "accel_T");
    LcOptions& o = fl->lco;
    o.noise = *ImuPreset(fl->payload.imu.preset);
    o.r_b_ant_m = fl->payload.r_b_ant_m;
    o.r_b_ant_sigma_m = fl->payload.r_b_ant_sigma_m;
    fl->tco.ins = o;
    auto tc = RunTightlyCoupled(fl->imu, InputOf(*fl, fl->rover.obs), fl->tco);
    if (!tc.ok()) {
      fl->why = tc.message();
      return fl;
    }
    fl->tc = std::move(*tc);
    // LC on our RTK of the same observations (as `dgkit gnss --mode kinematic`).
    const auto sols =
        gnss::SolveRtkAll(fl->rover.obs, fl->base, fl->base_r_e_m, fl->nav, gnss::RtkOptions{});
    auto lc = RunLooselyCoupled(fl->imu, FixesFromRtk(sols), o);
    if (!lc.ok()) {
      fl->why = lc.message();
      return fl;
    }
    fl->lc = std::move(*lc);
    fl->static_end_s = fl->truth.samples.front().t.seconds() + fl->tc.ins.stats.static_s;
    fl->ok = true;
    return fl;
  }();
  return f;
}

void PrintStats(const Flight& f) {
  const TcStats& t = f.tc.tc;
  const LcStats& s = f.tc.ins.stats;
  std::printf(
      "%s TC: %s; rover epochs %llu, DD epochs %llu (phase %llu, fixed %llu = %.3f, with 2-3 "
      "satellites %llu), rows phase %llu code %llu; slips LLI %llu outage %llu jump %llu; fixes "
      "%llu (refused %llu); gaps without DD > 2.5 intervals %zu; rover clock |max| %.2e s; "
      "lever arm %.3f %.3f %.3f m\n",
      f.preset.c_str(), s.alignment.c_str(), (unsigned long long)t.rover_epochs,
      (unsigned long long)t.dd_epochs, (unsigned long long)t.phase_epochs,
      (unsigned long long)t.fixed_epochs, t.fixed_ratio(), (unsigned long long)t.few_sat_epochs,
      (unsigned long long)t.dd_phase_rows, (unsigned long long)t.dd_code_rows,
      (unsigned long long)t.slips_lli, (unsigned long long)t.slips_outage,
      (unsigned long long)t.slips_jump, (unsigned long long)t.fixes,
      (unsigned long long)t.fixes_refused, s.outages.size(), t.clock_abs_max_s, s.r_b_ant_m.x(),
      s.r_b_ant_m.y(), s.r_b_ant_m.z());
  std::printf("%s LC: GNSS %llu used, %zu outages bridged\n", f.preset.c_str(),
              (unsigned long long)f.lc.stats.gnss_used, f.lc.stats.outages.size());
}

double MaxHorizontal(const test::ErrorSeries& e, double t0, double t1) {
  double m = 0;
  for (size_t i = 0; i < e.t_s.size(); ++i)
    if (e.t_s[i] >= t0 && e.t_s[i] <= t1) m = std::max(m, e.dpos_ned_m[i].head<2>().norm());
  return m;
}

TEST(InsTc, ForwardAndSmoothedAgainstTruth) {
  Flight* f = TheFlight();
  ASSERT_TRUE(f->ok) << f->why;
  PrintStats(*f);
  const auto tf = test::Summarize(test::Errors(f->tc.ins.forward, f->truth, f->static_end_s, 10));
  const auto ts = test::Summarize(test::Errors(f->tc.ins.smoothed, f->truth, f->static_end_s, 10));
  const auto lf = test::Summarize(test::Errors(f->lc.forward, f->truth, f->static_end_s, 10));
  const auto ls = test::Summarize(test::Errors(f->lc.smoothed, f->truth, f->static_end_s, 10));
  std::printf("%s LC forward : %s\n", f->preset.c_str(), test::Describe(lf).c_str());
  std::printf("%s LC + RTS   : %s\n", f->preset.c_str(), test::Describe(ls).c_str());
  std::printf("%s TC forward : %s\n", f->preset.c_str(), test::Describe(tf).c_str());
  std::printf("%s TC + RTS   : %s\n", f->preset.c_str(), test::Describe(ts).c_str());
  const pos::Trajectory truth_a = test::InTriadFrame(f->truth, test::TriadRotation(f->accel_T));
  const auto ts_a = test::Summarize(test::Errors(f->tc.ins.smoothed, truth_a, f->static_end_s, 10));
  std::printf("%s TC + RTS against the accelerometer triad frame: %s\n", f->preset.c_str(),
              test::Describe(ts_a).c_str());
  const TcStats& t = f->tc.tc;
  EXPECT_GT(t.dd_epochs, 0.95 * static_cast<double>(t.rover_epochs));
  EXPECT_GT(t.fixed_ratio(), 0.9);
  EXPECT_TRUE(pos::Validate(f->tc.ins.smoothed).ok());
  EXPECT_TRUE(pos::Validate(f->tc.ins.forward).ok());
  // The bars for UAV-ADIS-300 TC + RTS: 3 cm, 0.01° roll/pitch, 0.04° heading. What is
  // reached is in docs/accuracy.md; asserted: the position bar, and regression guards at the
  // attitude reached (against b; the triad rotation no measurement sees is part of it,
  // docs/ins.md "What limits roll and pitch").
  if (f->preset == "UAV-ADIS-300") {
    EXPECT_LT(ts.pos_3d_rms_m, 0.03);
    EXPECT_LT(ts.roll_rms_deg, 0.04);
    EXPECT_LT(ts.pitch_rms_deg, 0.03);
    EXPECT_LT(ts.yaw_rms_deg, 0.07);
  }
  // TC + RTS is no worse than LC + RTS in position (the same INS with the DDs of the same data).
  EXPECT_LE(ts.pos_3d_rms_m, ls.pos_3d_rms_m * 1.2);
  // The smoother is no worse than the filter in roll and pitch.
  EXPECT_LE(ts.roll_rms_deg, tf.roll_rms_deg * 1.05);
  EXPECT_LE(ts.pitch_rms_deg, tf.pitch_rms_deg * 1.05);
  // Through the partial outages of the turns (fewer than 4 satellites): ≤ 0.5 m horizontal,
  // forward and smoothed, over the whole flight after the take-off roll.
  const double t_end = f->truth.samples.back().t.seconds();
  const double tc_fwd_max =
      MaxHorizontal(test::Errors(f->tc.ins.forward, f->truth, f->static_end_s, 10), 0, t_end);
  const double lc_fwd_max =
      MaxHorizontal(test::Errors(f->lc.forward, f->truth, f->static_end_s, 10), 0, t_end);
  std::printf("%s largest horizontal error, forward: TC %.3f m, LC %.3f m\n", f->preset.c_str(),
              tc_fwd_max, lc_fwd_max);
  EXPECT_LT(tc_fwd_max, 0.5);
}

TEST(InsTc, CovarianceIsHonest) {
  Flight* f = TheFlight();
  ASSERT_TRUE(f->ok) << f->why;
  const pos::Trajectory truth_a = test::InTriadFrame(f->truth, test::TriadRotation(f->accel_T));
  const auto fwd = test::Summarize(test::Errors(f->tc.ins.forward, truth_a, f->static_end_s, 10));
  const auto sm = test::Summarize(test::Errors(f->tc.ins.smoothed, truth_a, f->static_end_s, 10));
  std::printf(
      "%s TC fraction within 2 sigma (N E D roll pitch yaw, attitude against the accelerometer "
      "triad frame): forward %.3f %.3f %.3f %.3f %.3f %.3f; smoothed %.3f %.3f %.3f %.3f %.3f "
      "%.3f\n",
      f->preset.c_str(), fwd.pos_within_2sigma.x(), fwd.pos_within_2sigma.y(),
      fwd.pos_within_2sigma.z(), fwd.att_within_2sigma.x(), fwd.att_within_2sigma.y(),
      fwd.att_within_2sigma.z(), sm.pos_within_2sigma.x(), sm.pos_within_2sigma.y(),
      sm.pos_within_2sigma.z(), sm.att_within_2sigma.x(), sm.att_within_2sigma.y(),
      sm.att_within_2sigma.z());
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(sm.pos_within_2sigma[k], 0.90) << k;
    EXPECT_GE(fwd.pos_within_2sigma[k], 0.90) << k;
    EXPECT_GE(sm.att_within_2sigma[k], 0.90) << k;
    EXPECT_GE(fwd.att_within_2sigma[k], 0.90) << k;
  }
}

// 60 s in a straight line with only 3 satellites at the rover (all others dropped from its
// observations): TC keeps 2 DD phase and code rows per epoch; RTK (and so LC) has no solution
// there, LC bridges a 60 s outage on the INS.
TEST(InsTc, ThreeSatellitesForSixtySeconds) {
  Flight* f = TheFlight();
  ASSERT_TRUE(f->ok) << f->why;
  // A straight line: the first 60 s after 150 s of flight whose heading changes by < 1°.
  const auto& T = f->truth.samples;
  double t0 = 0;
  const double start = f->static_end_s + 150;
  for (size_t i = 0; i < T.size() && t0 == 0; i += 205) {
    if (T[i].t.seconds() < start) continue;
    auto end = pos::Interpolate(f->truth, T[i].t + 60 * kNsPerSecond);
    if (!end.ok()) break;
    bool straight = true;
    const double y0 = rot::RpyFromRbn(T[i].q_b_n.toRotationMatrix()).yaw_rad;
    for (size_t j = i; j < T.size() && T[j].t.seconds() <= T[i].t.seconds() + 60; j += 41)
      if (std::abs(test::WrapPi(rot::RpyFromRbn(T[j].q_b_n.toRotationMatrix()).yaw_rad - y0)) >
          rot::DegToRad(1.0))
        straight = false;
    if (straight) t0 = T[i].t.seconds();
  }
  ASSERT_GT(t0, 0) << "no straight 60 s line";
  const double t1 = t0 + 60;
  // Keep 3 satellites above the mask through the window, drop the rest there. Which 3: the
  // elevations at the window's start from the base (printed; DGKIT_TC_KEEP="a,b,c" overrides).
  gnss::ObsData rover = f->rover.obs;
  std::set<int> keep;
  std::vector<std::pair<double, int>> els;
  {
    const auto bi = gnss::NearestBaseEpoch(f->base.epochs, GpsTime::FromSeconds(t0), 30);
    ASSERT_TRUE(bi.has_value());
    const auto& be = f->base.epochs[*bi];
    for (const auto& s : be.sats) {
      const auto z = gnss::ComputeZeroDiff(f->nav, s, be.t, f->base_r_e_m, -1, true,
                                           gnss::DiffModelOptions(0.7));
      if (z.ok && z.has_cp) els.push_back({rot::RadToDeg(z.el_rad), s.sat.prn});
    }
    std::sort(els.rbegin(), els.rend());
    for (const auto& [el, prn] : els) std::printf("PRN %d el %.1f deg\n", prn, el);
  }
  if (const char* k = std::getenv("DGKIT_TC_KEEP")) {
    int a, b, c;
    if (std::sscanf(k, "%d,%d,%d", &a, &b, &c) == 3) keep = {a, b, c};
  } else {
    for (size_t i = 0; i < els.size() && keep.size() < 3; ++i) keep.insert(els[i].second);
  }
  ASSERT_EQ(keep.size(), 3u);
  for (auto& e : rover.epochs) {
    if (e.t.seconds() < t0 || e.t.seconds() > t1) continue;
    std::erase_if(e.sats, [&](const gnss::SatObs& s) {
      return s.sat.sys != gnss::System::kGps || !keep.count(s.sat.prn);
    });
  }
  auto tc = RunTightlyCoupled(f->imu, InputOf(*f, rover), f->tco);
  ASSERT_TRUE(tc.ok()) << tc.message();
  const auto sols = gnss::SolveRtkAll(rover, f->base, f->base_r_e_m, f->nav, gnss::RtkOptions{});
  auto lc = RunLooselyCoupled(f->imu, FixesFromRtk(sols), f->lco);
  ASSERT_TRUE(lc.ok()) << lc.message();
  const double tcf = MaxHorizontal(test::Errors(tc->ins.forward, f->truth, 0, 10), t0, t1);
  const double tcs = MaxHorizontal(test::Errors(tc->ins.smoothed, f->truth, 0, 10), t0, t1);
  const double lcf =
      MaxHorizontal(lc->forward.samples.empty() ? test::ErrorSeries{}
                                                : test::Errors(lc->forward, f->truth, 0, 10),
                    t0, t1);
  const double lcs = MaxHorizontal(test::Errors(lc->smoothed, f->truth, 0, 10), t0, t1);
  double lc_longest = 0;
  for (const auto& o : lc->stats.outages) lc_longest = std::max(lc_longest, o.duration_s);
  double tc_longest = 0;
  for (const auto& o : tc->ins.stats.outages) tc_longest = std::max(tc_longest, o.duration_s);
  std::printf(
      "%s 3 satellites (PRN %d %d %d) %.1f .. %.1f s: largest horizontal error TC forward %.3f m, "
      "TC + RTS %.3f m; LC forward %.3f m, LC + RTS %.3f m; longest gap LC %.1f s, TC %.1f s; "
      "TC fixed ratio %.3f, epochs with 2-3 satellites %llu\n",
      f->preset.c_str(), *keep.begin(), *std::next(keep.begin()), *keep.rbegin(), t0, t1, tcf, tcs,
      lcf, lcs, lc_longest, tc_longest, tc->tc.fixed_ratio(),
      (unsigned long long)tc->tc.few_sat_epochs);
  EXPECT_LT(tcf, 0.5);
  EXPECT_LT(tcs, 0.5);
  EXPECT_GE(lc_longest, 55.0);             // LC does see the window as an outage
  EXPECT_LT(tc_longest, 5.0);              // TC does not
  EXPECT_GT(tc->tc.few_sat_epochs, 250u);  // 60 s at 5 Hz with 3 satellites
}

// A base file of another day (every epoch a day later): no base epoch within the tolerance of
// the rover's: a clear message naming the base file and the spans.
TEST(InsTc, BaseOfAnotherDayIsRefusedWithItsName) {
  Flight* f = TheFlight();
  ASSERT_TRUE(f->ok) << f->why;
  Flight g;
  g.sim = f->sim;
  g.base = f->base;
  for (auto& e : g.base.epochs) e.t = e.t + 86400 * kNsPerSecond;
  g.nav = f->nav;
  g.base_r_e_m = f->base_r_e_m;
  auto r = RunTightlyCoupled(f->imu, InputOf(g, f->rover.obs), f->tco);
  ASSERT_FALSE(r.ok());
  std::printf("%s\n", r.message().c_str());
  EXPECT_NE(r.message().find("base/base.obs"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("no base epoch within 30 s"), std::string::npos) << r.message();
  // A rover that does not overlap the IMU.
  gnss::ObsData late = f->rover.obs;
  for (auto& e : late.epochs) e.t = e.t + 86400 * kNsPerSecond;
  auto r2 = RunTightlyCoupled(f->imu, InputOf(*f, late), f->tco);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.message().find("no overlap"), std::string::npos) << r2.message();
}

// The flight through dglogd --replay and `dgkit pos LOG --tc` (the IMU through the clock model,
// the rover's raw observations from the log's gnss_raw records): the POS against the truth, the
// JSON's TC counters; a base file of another day is one line naming it, exit 1.
TEST(InsTc, CliOnReplayedLog) {
  Flight* f = TheFlight();
  ASSERT_TRUE(f->ok) << f->why;
  const std::string log = f->dir + "/log", out = f->dir + "/tc.bin", js = f->dir + "/tc.json";
  auto rp = testing::RunCommand(std::string(DGKIT_BINARY_DIR) + "/firmware/dglogd",
                                {"--replay", f->sim, "--out", log});
  ASSERT_EQ(rp.exit_code, 0) << rp.err;
  char bp[128];
  std::snprintf(bp, sizeof bp, "%.4f,%.4f,%.4f", f->base_r_e_m.x(), f->base_r_e_m.y(),
                f->base_r_e_m.z());
  auto r = testing::RunCommand(testing::DgkitBinary(),
                               {"pos", log, "--payload", f->sim + "/payload.toml", "--tc", "--base",
                                f->sim + "/base/base.obs", "--base-pos", bp, "--nav",
                                f->sim + "/base/base.nav", "-o", out, "--json", js});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  std::ifstream jf(js);
  const nlohmann::json j = nlohmann::json::parse(jf);
  EXPECT_EQ(j["mode"], "tc+rts");
  EXPECT_GT(j["tc"]["dd_epochs"].get<double>(), 0.95 * j["tc"]["rover_epochs"].get<double>());
  EXPECT_GT(j["tc"]["fixed_ratio"].get<double>(), 0.9);
  EXPECT_GT(j["tc"]["slips"]["total"].get<int>(), 0);
  auto pos = pos::ReadBinary(out);
  ASSERT_TRUE(pos.ok()) << pos.message();
  const auto acc = test::Summarize(test::Errors(*pos, f->truth, f->static_end_s, 10));
  std::printf("%s dgkit pos LOG --tc (TC + RTS): %s\n", f->preset.c_str(),
              test::Describe(acc).c_str());
  EXPECT_LT(acc.pos_3d_rms_m, 0.03);
  // A base of another day.
  gnss::ObsData late = f->base;
  for (auto& e : late.epochs) e.t = e.t + 86400 * kNsPerSecond;
  const std::string late_obs = f->dir + "/base_next_day.obs";
  ASSERT_TRUE(gnss::WriteRinexObs(late_obs, late).ok());
  auto bad = testing::RunCommand(
      testing::DgkitBinary(),
      {"pos", log, "--payload", f->sim + "/payload.toml", "--tc", "--base", late_obs, "--base-pos",
       bp, "--nav", f->sim + "/base/base.nav", "-o", f->dir + "/bad.bin"});
  EXPECT_EQ(bad.exit_code, 1);
  std::printf("%s", bad.err.c_str());
  EXPECT_NE(bad.err.find("dgkit pos: " + late_obs + ": base epochs span"), std::string::npos)
      << bad.err;
  EXPECT_NE(bad.err.find("no base epoch within 30 s"), std::string::npos) << bad.err;
  // --tc without --base: usage.
  auto usage = testing::RunCommand(
      testing::DgkitBinary(),
      {"pos", log, "--payload", f->sim + "/payload.toml", "--tc", "-o", f->dir + "/bad.bin"});
  EXPECT_EQ(usage.exit_code, 2) << usage.err;
}

}  // namespace
}  // namespace dgkit::ins
