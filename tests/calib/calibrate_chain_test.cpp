// Issue 13 must-show 1 through the real chain (tools/calib_chain.sh): dgsim's calibration flight
// (ADIS16488, 300 m, Δt = 0.1 s; scenario tests/calib/data/calibration-no-turn-outages.toml, the
// preset with the GNSS kept through the turns) → dglogd --replay → dgkit rinex, gnss kinematic,
// pos, ba (its tie points), events → image events (the n-th trigger edge is the n-th image of
// truth/exposures.csv: today's dgsim has no misfires) → dgkit calibrate. Compared with dgsim's
// truth (truth/mounting.toml, expressed in the accelerometer triad frame the POS is in). 24 s
// wall, 21.7 s CPU (docs/performance.md, "Calibration").
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib/chain_util.hpp"
#include "cli_runner.hpp"
#include "dgsim_triad_frame.hpp"
#include "test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using dgkit::testing::RunCommand;

using dgkit::calib_test::Array;
using dgkit::calib_test::Text;

TEST(CalibrateChain, CalibrationFlightRecoversTheMounting) {
  const std::string out = (fs::temp_directory_path() / "dgkit_calibrate_chain").string();
  const auto r =
      RunCommand(DGKIT_SOURCE_DIR + "/tools/calib_chain.sh",
                 {DGKIT_BINARY_DIR, out, "1",
                  DGKIT_SOURCE_DIR + "/tests/calib/data/calibration-no-turn-outages.toml"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(Text(out + "/calibrate.json"));
  const std::string truth = Text(out + "/sim/truth/mounting.toml");
  const auto lever_b = Array(truth, "camera_lever_arm_b_m");
  const auto bore_b = Array(truth, "boresight_deg");
  const double dt = 0.1;
  ASSERT_EQ(lever_b.size(), 3u);
  ASSERT_EQ(bore_b.size(), 3u);
  // The POS is in the accelerometer triad's frame (tests/dgsim_triad_frame.hpp), so the
  // calibration finds the mounting against it: the truth is expressed there (the rotation common
  // to both triads is unobservable from the flight and belongs to the boresight).
  const auto in_s = dgkit::test_truth::MountingInTriadFrame(
      Eigen::Vector3d(lever_b[0], lever_b[1], lever_b[2]),
      {dgkit::rot::DegToRad(bore_b[0]), dgkit::rot::DegToRad(bore_b[1]),
       dgkit::rot::DegToRad(bore_b[2])},
      dgkit::test_truth::TruthMatrix3(out + "/sim/truth/mounting.toml", "R_mount"),
      dgkit::test_truth::AccelTriadRotation(out + "/sim"));
  ASSERT_TRUE(in_s.r_s_cam_m.allFinite());
  const std::vector<double> lever = {in_s.r_s_cam_m.x(), in_s.r_s_cam_m.y(), in_s.r_s_cam_m.z()};
  const std::vector<double> bore = {dgkit::rot::RadToDeg(in_s.boresight.omega_rad),
                                    dgkit::rot::RadToDeg(in_s.boresight.phi_rad),
                                    dgkit::rot::RadToDeg(in_s.boresight.kappa_rad)};
  // dgsim writes the same truth, computed its own way (the polar decomposition of accel_T instead
  // of its antisymmetric part): the two agree to second order in the misalignments.
  const std::string imu_truth = Text(out + "/sim/truth/imu.toml");
  const auto bore_dgsim = Array(imu_truth, "boresight_accel_triad_deg");
  const auto lever_dgsim = Array(imu_truth, "camera_lever_arm_accel_triad_m");
  ASSERT_EQ(bore_dgsim.size(), 3u);
  ASSERT_EQ(lever_dgsim.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(bore_dgsim[k], bore[k], 1e-4) << k;
    EXPECT_NEAR(lever_dgsim[k], lever[k], 1e-6) << k;
  }
  std::printf(
      "truth boresight in b %.4f %.4f %.4f deg, in the triad frame %.4f %.4f %.4f deg; "
      "rigorous %.4f %.4f %.4f deg\n",
      bore_b[0], bore_b[1], bore_b[2], bore[0], bore[1], bore[2],
      j["methods"]["rigorous"]["boresight_deg"][0].get<double>(),
      j["methods"]["rigorous"]["boresight_deg"][1].get<double>(),
      j["methods"]["rigorous"]["boresight_deg"][2].get<double>());
  EXPECT_EQ(j["images"]["used"], 108);
  const auto& rig = j["methods"]["rigorous"];
  // Δt within 1 ms, the lever arm within 3 cm.
  EXPECT_NEAR(rig["dt_s"].get<double>(), dt, 1e-3);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(rig["lever_arm_b_m"][k].get<double>(), lever[k], 0.03) << k;
  // Honest σ: every parameter's error within 3.5 σ. (ω is not within the 0.01°: it
  // carries the POS's residual tilt from the accelerometer bias, docs/ins.md.)
  for (int k = 0; k < 3; ++k) {
    const double e_l = rig["lever_arm_b_m"][k].get<double>() - lever[k];
    EXPECT_LT(std::abs(e_l) / rig["sd_lever_arm_b_m"][k].get<double>(), 3.5) << k;
    const double e_b = rig["boresight_deg"][k].get<double>() - bore[k];
    EXPECT_LT(std::abs(e_b) / rig["sd_boresight_deg"][k].get<double>(), 3.5) << k;
  }
  EXPECT_LT(std::abs(rig["dt_s"].get<double>() - dt) / rig["sd_dt_s"].get<double>(), 3.5);
  // φ and κ meet the 0.01° bar.
  EXPECT_NEAR(rig["boresight_deg"][1].get<double>(), bore[1], 0.01);
  EXPECT_NEAR(rig["boresight_deg"][2].get<double>(), bore[2], 0.01);
  // Traditional: the along-track lever arm is biased by v·Δt (mean along-track speed × 0.1 s).
  const double v = j["observability"]["mean_speed_mps"].get<double>();
  const double trad_x = j["methods"]["traditional"]["lever_arm_b_m"][0].get<double>() - lever[0];
  EXPECT_NEAR(trad_x, v * dt, 0.1 * v * dt);
  // The paper's method in between.
  const double paper_x = j["methods"]["paper"]["lever_arm_b_m"][0].get<double>() - lever[0];
  const double rig_x = rig["lever_arm_b_m"][0].get<double>() - lever[0];
  EXPECT_LT(std::abs(paper_x), std::abs(trad_x));
  EXPECT_GT(std::abs(paper_x), std::abs(rig_x));
  EXPECT_FALSE(j["observability"]["warning"].get<bool>()) << j["observability"]["message"];
  // The hot-shoe edges (latency 0 in dgsim) agree with the estimate.
  EXPECT_EQ(j["hotshoe"]["count"], 108);
  EXPECT_NEAR(j["hotshoe"]["mean_delay_s"].get<double>(), dt, 2e-4);
  EXPECT_LT(std::abs(j["hotshoe"]["z"].get<double>()), 3.5);
  // Nothing left out silently: every image used or listed.
  EXPECT_EQ(j["per_image"].size(), 108u);
  EXPECT_EQ(j["left_out"].size(), rig["outliers"].size());
  // The report reads this calibrate.json as written (two components, one schema: docs/calib.md
  // §5 and docs/report.md); its Table 1 holds the rigorous estimate.
  const auto rep = RunCommand(DGKIT_BINARY_DIR + "/ground/dgkit",
                              {"report", "--calibrate", out + "/calibrate.json", "--json", "-"});
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const auto rj = nlohmann::json::parse(rep.out);
  EXPECT_NE(rj.dump().find("rigorous"), std::string::npos);
}

}  // namespace
