// L1 RTK after the turns of dgsim's `calibration` preset through the real chain (as
// tools/calib_chain.sh: dgsim → dglogd --replay → dgkit rinex → dgkit gnss --mode kinematic with
// the simulated base; docs/gnss.md, "Differential positioning and RTK"). The preset banks 42° in
// its turns: for ~9 s only 3 satellites remain (no solution), the others lose lock and come back
// flagged, the 3 kept ones slip. After each turn every ambiguity restarts from the code (σ of
// 2-5 cycles); a partial fix of such floats passed the ratio test by chance and was held (1.5-2.7
// m off with Q = 1). Scored against truth/antenna.csv; rnx2rtkp (Debian rtklib) on the same RINEX
// is run beside it when installed and its counts printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "cli_runner.hpp"
#include "dgkit/gnss/solution_io.hpp"
#include "gnss/gnss_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::gnss {
namespace {

using dgkit::testing::RunCommand;

struct Truth {
  std::vector<std::array<double, 4>> path;  // t_gps_s, x, y, z (antenna, ECEF)
  Eigen::Vector3d At(double t) const { return gnss_test::InterpolatePath(path, t); }
};

struct Score {
  int solutions = 0, fixed = 0, wrong = 0;
  double rms = 0, max_wrong = 0;
};

Score ScorePos(const std::string& path, const Truth& truth) {
  Score s;
  auto recs = ReadPos(path);
  EXPECT_TRUE(recs.ok()) << recs.message();
  if (!recs.ok()) return s;
  double se = 0;
  for (const PosRecord& r : *recs) {
    ++s.solutions;
    if (r.q != 1) continue;
    ++s.fixed;
    const double d = (r.r_e_m - truth.At(r.t.seconds())).norm();
    if (d > 0.10) {
      ++s.wrong;
      s.max_wrong = std::max(s.max_wrong, d);
    } else {
      se += d * d;
    }
  }
  const int right = s.fixed - s.wrong;
  s.rms = right > 0 ? std::sqrt(se / right) : 0;
  return s;
}

TEST(GnssRtkChain, CalibrationPresetHasNoWrongFixAfterTheTurns) {
  const std::string dir = gnss_test::TestDir("rtk_chain_calibration");
  const std::string bin = DGKIT_BINARY_DIR;
  auto run = [&](const std::string& prog, const std::vector<std::string>& args) {
    const auto r = RunCommand(bin + prog, args);
    EXPECT_EQ(r.exit_code, 0) << prog << ": " << r.err;
    return r.exit_code == 0;
  };
  ASSERT_TRUE(
      run("/tools/dgsim", {"--preset", "calibration", "--seed", "1", "--out", dir + "/sim"}));
  ASSERT_TRUE(run("/firmware/dglogd", {"--replay", dir + "/sim", "--out", dir + "/log"}));
  ASSERT_TRUE(run("/ground/dgkit", {"rinex", dir + "/log", "-o", dir + "/rinex"}));
  // truth/gnss.toml [base] r_e_m = [x, y, z]
  std::ifstream toml(dir + "/sim/truth/gnss.toml");
  std::string line, base_pos;
  bool in_base = false;
  while (std::getline(toml, line)) {
    if (line.rfind("[", 0) == 0) in_base = line == "[base]";
    if (in_base && line.rfind("r_e_m = [", 0) == 0) {
      base_pos = line.substr(9, line.find(']') - 9);
      base_pos.erase(std::remove(base_pos.begin(), base_pos.end(), ' '), base_pos.end());
    }
  }
  ASSERT_FALSE(base_pos.empty());
  ASSERT_TRUE(
      run("/ground/dgkit", {"gnss", "--mode", "kinematic", "--rover", dir + "/rinex/log.obs",
                            "--base", dir + "/sim/base/base.obs", "--base-pos", base_pos, "--nav",
                            dir + "/sim/base/base.nav", "-o", dir + "/kinematic.pos"}));
  Truth truth;
  {
    std::ifstream csv(dir + "/sim/truth/antenna.csv");
    std::getline(csv, line);
    while (std::getline(csv, line)) {
      std::array<double, 4> v{};
      if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3]) == 4)
        truth.path.push_back(v);
    }
  }
  ASSERT_GT(truth.path.size(), 1000u);
  // The flight has what the test is about: outage epochs (< 4 satellites) and loss-of-lock flags.
  int epochs = 0, outage = 0, lli = 0;
  {
    std::ifstream csv(dir + "/sim/truth/gnss_epochs.csv");
    std::getline(csv, line);  // t_tag,t_true,bias,drift,num_sv,outage,loss_of_lock,...
    while (std::getline(csv, line)) {
      std::stringstream ss(line);
      std::string f[7];
      for (auto& x : f) std::getline(ss, x, ',');
      ++epochs;
      outage += std::stoi(f[5]);
      lli += std::stoi(f[6]);
    }
  }
  EXPECT_GT(outage, 100);
  EXPECT_GT(lli, 50);

  const Score s = ScorePos(dir + "/kinematic.pos", truth);
  std::printf(
      "dgsim calibration (seed 1), dgkit gnss kinematic L1: %d solutions of %d epochs (%d in "
      "outage), %d fixed (%.1f %% of the solutions), %d wrong fixes (> 10 cm), fixed 3D RMS "
      "%.4f m\n",
      s.solutions, epochs, outage, s.fixed, 100.0 * s.fixed / std::max(1, s.solutions), s.wrong,
      s.rms);
  EXPECT_EQ(s.wrong, 0) << "max " << s.max_wrong << " m";
  EXPECT_GE(s.fixed, 0.95 * s.solutions);
  EXPECT_LE(s.rms, 0.02);

  if (!gnss_test::HaveTool("rnx2rtkp")) {
    std::printf("rnx2rtkp not installed: no comparison\n");
    return;
  }
  std::ofstream(dir + "/rtk.conf") << "pos1-posmode=kinematic\npos1-frequency=l1\npos1-elmask=15\n"
                                      "pos1-tropopt=saas\npos1-ionoopt=brdc\npos1-navsys=1\n"
                                      "pos2-armode=fix-and-hold\n";
  std::string xyz = base_pos;
  std::replace(xyz.begin(), xyz.end(), ',', ' ');
  const std::string cmd = "cd " + dir + " && rnx2rtkp -k rtk.conf -p 2 -f 1 -e -r " + xyz +
                          " -o rtklib.pos rinex/log.obs sim/base/base.obs sim/base/base.nav" +
                          " > rnx2rtkp.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Score k = ScorePos(dir + "/rtklib.pos", truth);
  std::printf(
      "  rnx2rtkp (same RINEX, kinematic L1, fix-and-hold): %d solutions, %d fixed (%.1f %%), %d "
      "wrong fixes (> 10 cm, max %.2f m), fixed 3D RMS %.4f m\n",
      k.solutions, k.fixed, 100.0 * k.fixed / std::max(1, k.solutions), k.wrong, k.max_wrong,
      k.rms);
  EXPECT_GE(s.fixed, k.fixed);
}

}  // namespace
}  // namespace dgkit::gnss
