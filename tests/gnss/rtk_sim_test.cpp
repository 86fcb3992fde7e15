// L1 RTK on dgsim's smoke flight (docs/gnss.md, "Differential positioning and RTK"): the u-blox 6
// stream of the simulated aircraft as rover (UBX read directly), the simulated base (RINEX 3.04)
// with its true position, against the truth antenna path; and an injected cycle slip without a
// loss-of-lock flag, which the Doppler-vs-phase test must catch.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "cli_runner.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/rtk.hpp"
#include "dgkit/gnss/ubx_input.hpp"
#include "gnss/gnss_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::gnss {
namespace {

struct Flight {
  ObsData rover, base;
  NavStore nav;
  Eigen::Vector3d base_r = Eigen::Vector3d::Zero();
  std::vector<std::array<double, 4>> truth;  // t_gps_s, x, y, z
};

std::optional<Flight> Simulate(const std::string& preset);

const Flight* SimulateFlight(const std::string& preset = "smoke") {
  static std::map<std::string, std::optional<Flight>> cache;
  auto it = cache.find(preset);
  if (it == cache.end()) it = cache.emplace(preset, Simulate(preset)).first;
  return it->second ? &*it->second : nullptr;
}

std::optional<Flight> Simulate(const std::string& preset) {
  std::optional<Flight> f;
  const std::string dir = gnss_test::TestDir("rtk_sim_" + preset);
  const std::string dgsim = DGKIT_BINARY_DIR + "/tools/dgsim";
  auto r = dgkit::testing::RunCommand(dgsim, {"--preset", preset, "--out", dir + "/sim"});
  if (r.exit_code != 0) {
    ADD_FAILURE() << "dgsim failed: " << r.err;
    return f;
  }
  Flight fl;
  auto rov = ReadObservationInput(dir + "/sim/devices/ublox.ubx");
  auto base = ReadRinexObs(dir + "/sim/base/base.obs");
  auto nav = ReadRinexNav(dir + "/sim/base/base.nav");
  if (!rov.ok() || !base.ok() || !nav.ok()) {
    ADD_FAILURE() << "cannot read the simulated flight";
    return f;
  }
  fl.rover = std::move(rov->obs);
  fl.base = std::move(*base);
  fl.nav = std::move(rov->nav);
  fl.nav.Merge(*nav);
  // truth/gnss.toml [base] r_e_m = [x, y, z]
  std::ifstream toml(dir + "/sim/truth/gnss.toml");
  std::string line;
  bool in_base = false;
  while (std::getline(toml, line)) {
    if (line.rfind("[", 0) == 0) in_base = line == "[base]";
    if (in_base && line.rfind("r_e_m", 0) == 0) {
      std::sscanf(line.c_str(), "r_e_m = [%lf, %lf, %lf]", &fl.base_r.x(), &fl.base_r.y(),
                  &fl.base_r.z());
    }
  }
  std::ifstream csv(dir + "/sim/truth/antenna.csv");
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::array<double, 4> v{};
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3]) == 4)
      fl.truth.push_back(v);
  }
  if (fl.base_r.norm() < 6e6 || fl.truth.size() < 100) {
    ADD_FAILURE() << "no base position or truth in " << dir;
    return f;
  }
  f = std::move(fl);
  return f;
}

Eigen::Vector3d TruthAt(const Flight& f, double t) {
  return gnss_test::InterpolatePath(f.truth, t);
}

struct Score {
  int solutions = 0, fixed = 0, wrong = 0;
  double rms = 0, max = 0;
};
Score ScoreAgainstTruth(const Flight& f, const std::vector<PvtSolution>& sols) {
  Score s;
  s.solutions = static_cast<int>(sols.size());
  double se = 0;
  for (const auto& x : sols) {
    if (x.quality != SolutionQuality::kFix) continue;
    const double d = (x.r_e_m - TruthAt(f, x.t.seconds())).norm();
    se += d * d;
    s.max = std::max(s.max, d);
    s.wrong += d > 0.10;
    ++s.fixed;
  }
  s.rms = s.fixed ? std::sqrt(se / s.fixed) : 1e9;
  return s;
}

TEST(GnssRtkSim, SmokeFlightFixesAndMatchesTheAntennaTruth) {
  const Flight* f = SimulateFlight();
  ASSERT_NE(f, nullptr);
  RtkOptions o;
  RtkRunStats st;
  const auto sols = SolveRtkAll(f->rover, f->base, f->base_r, f->nav, o, &st);
  const Score s = ScoreAgainstTruth(*f, sols);
  std::printf(
      "dgsim smoke, kinematic L1: %d solutions of %zu epochs, %d fixed (%.1f %%), 3D RMS "
      "%.4f m (max %.4f) vs truth, %d wrong fixes (> 10 cm); slips: %llu LLI, %llu "
      "Doppler, %llu jump\n",
      s.solutions, f->rover.epochs.size(), s.fixed, 100.0 * s.fixed / s.solutions, s.rms, s.max,
      s.wrong, static_cast<unsigned long long>(st.slips_lli),
      static_cast<unsigned long long>(st.slips_doppler),
      static_cast<unsigned long long>(st.slips_jump));
  EXPECT_GE(s.solutions, static_cast<int>(f->rover.epochs.size()) - 2);
  EXPECT_GE(s.fixed, 0.98 * s.solutions);
  EXPECT_LE(s.rms, 0.02);
  EXPECT_EQ(s.wrong, 0);
  EXPECT_GT(st.slips_lli, 0u);  // the simulation has slips (flagged by the receiver)
}

// The 10-minute ADIS-300 flight: turns banked to 42 deg tilt the antenna, satellites drop (128
// epochs below 4: no solution from anything) and slip; ambiguities restart after a gap.
TEST(GnssRtkSim, Adis300FlightFixesAndMatchesTheAntennaTruth) {
  const Flight* f = SimulateFlight("UAV-ADIS-300");
  ASSERT_NE(f, nullptr);
  RtkOptions o;
  RtkRunStats st;
  const auto sols = SolveRtkAll(f->rover, f->base, f->base_r, f->nav, o, &st);
  const Score s = ScoreAgainstTruth(*f, sols);
  std::printf(
      "dgsim UAV-ADIS-300, kinematic L1: %d solutions of %zu epochs, %d fixed (%.1f %% of "
      "the solutions, %.1f %% of the epochs), 3D RMS %.4f m (max %.4f) vs truth, %d wrong "
      "fixes (> 10 cm); slips: %llu LLI, %llu Doppler, %llu jump, %llu outage\n",
      s.solutions, f->rover.epochs.size(), s.fixed, 100.0 * s.fixed / s.solutions,
      100.0 * s.fixed / static_cast<double>(f->rover.epochs.size()), s.rms, s.max, s.wrong,
      static_cast<unsigned long long>(st.slips_lli),
      static_cast<unsigned long long>(st.slips_doppler),
      static_cast<unsigned long long>(st.slips_jump),
      static_cast<unsigned long long>(st.slips_outage));
  EXPECT_GE(s.fixed, 0.98 * s.solutions);
  EXPECT_LE(s.rms, 0.02);
  EXPECT_EQ(s.wrong, 0);
}

TEST(GnssRtkSim, UnflaggedCycleSlipIsCaughtByDoppler) {
  const Flight* f = SimulateFlight();
  ASSERT_NE(f, nullptr);
  ObsData rover = f->rover;
  // +7 cycles on the first satellite of epoch 300 from there on, without any LLI flag.
  const size_t k0 = 300;
  ASSERT_GT(rover.epochs.size(), k0 + 50);
  const SatId victim = rover.epochs[k0].sats.front().sat;
  for (size_t k = k0; k < rover.epochs.size(); ++k) {
    for (SatObs& so : rover.epochs[k].sats) {
      if (so.sat != victim) continue;
      for (int i = 0; i < so.num_signals; ++i)
        if (so.signals[static_cast<size_t>(i)].has_cp())
          so.signals[static_cast<size_t>(i)].cp_cycles += 7;
    }
  }
  RtkOptions o;
  RtkRunStats ref_st, st;
  SolveRtkAll(f->rover, f->base, f->base_r, f->nav, o, &ref_st);
  const auto sols = SolveRtkAll(rover, f->base, f->base_r, f->nav, o, &st);
  const Score s = ScoreAgainstTruth(*f, sols);
  std::printf(
      "injected slip on %s: Doppler slips %llu (without it %llu), %d fixed, 3D RMS %.4f m, "
      "%d wrong\n",
      victim.ToString().c_str(), static_cast<unsigned long long>(st.slips_doppler),
      static_cast<unsigned long long>(ref_st.slips_doppler), s.fixed, s.rms, s.wrong);
  EXPECT_EQ(st.slips_doppler, ref_st.slips_doppler + 1);
  EXPECT_EQ(s.wrong, 0);
  EXPECT_LE(s.rms, 0.02);
}

}  // namespace
}  // namespace dgkit::gnss
