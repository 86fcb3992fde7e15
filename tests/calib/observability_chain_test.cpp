// Issue 13 must-show 3 through the real chain (tools/calib_chain.sh: dgsim → dglogd --replay →
// dgkit rinex, gnss kinematic, pos, ba, events → dgkit calibrate; docs/calib.md §4.3
// "Observability"). The check: σ(Δt) from the flight alone (priors left out) against the required
// 1 ms. `calibration-single-heading` photographs two northbound lines at one airspeed: Δt and the
// along-track lever arm are separated only by the gusts' spread of the ground speed → the
// warning, naming the flight pattern that separates them. `calibration-two-speeds` flies each
// heading at 120 and 90 km/h → no warning, Δt within 1 ms and the lever arm within 3 cm of
// dgsim's truth (truth/mounting.toml). About 40 s wall for the two flights.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib/chain_util.hpp"
#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using dgkit::testing::RunCommand;

using dgkit::calib_test::Array;
using dgkit::calib_test::Text;

struct Flight {
  nlohmann::json j;
  std::vector<double> lever;
  bool ok = false;
};

Flight RunChain(const std::string& preset) {
  Flight f;
  const std::string out = (fs::temp_directory_path() / ("dgkit_observability_" + preset)).string();
  const auto r =
      RunCommand(DGKIT_SOURCE_DIR + "/tools/calib_chain.sh", {DGKIT_BINARY_DIR, out, "1", preset});
  EXPECT_EQ(r.exit_code, 0) << preset << ": " << r.err;
  if (r.exit_code != 0) return f;
  f.j = nlohmann::json::parse(Text(out + "/calibrate.json"));
  f.lever = Array(Text(out + "/sim/truth/mounting.toml"), "camera_lever_arm_b_m");
  f.ok = f.lever.size() == 3;
  const auto& o = f.j["observability"];
  std::printf(
      "%s: %d images, sigma(dt) from the flight alone %.2f ms, corr %.3f (variance x%.0f), "
      "along-track speed %.2f +- %.2f m/s, warning %s; rigorous dt %.5f +- %.5f s\n",
      preset.c_str(), f.j["images"]["used"].get<int>(), o["sd_dt_data_s"].get<double>() * 1e3,
      o["corr_dt_along_track"].get<double>(), o["variance_inflation"].get<double>(),
      o["mean_speed_mps"].get<double>(), o["speed_spread_mps"].get<double>(),
      o["warning"].get<bool>() ? "yes" : "no", f.j["methods"]["rigorous"]["dt_s"].get<double>(),
      f.j["methods"]["rigorous"]["sd_dt_s"].get<double>());
  return f;
}

TEST(ObservabilityChain, SingleHeadingWarnsAndNamesTheSecondSpeed) {
  const Flight f = RunChain("calibration-single-heading");
  ASSERT_TRUE(f.ok);
  const auto& o = f.j["observability"];
  EXPECT_TRUE(o["warning"].get<bool>()) << o["message"];
  EXPECT_GT(o["sd_dt_data_s"].get<double>(), 1e-3);
  EXPECT_DOUBLE_EQ(o["required_sd_dt_s"].get<double>(), 1e-3);
  // The speed spread it asks for is more than the flight's (gusts, ~1 m/s).
  EXPECT_GT(o["speed_spread_needed_mps"].get<double>(), o["speed_spread_mps"].get<double>());
  const std::string msg = o["message"];
  EXPECT_NE(msg.find("two different ground speeds"), std::string::npos) << msg;
  bool listed = false;
  for (const auto& w : f.j["warnings"]) listed |= w.get<std::string>() == msg;
  EXPECT_TRUE(listed);
}

TEST(ObservabilityChain, TwoSpeedsSeparateTheDelayFromTheLeverArm) {
  const Flight f = RunChain("calibration-two-speeds");
  ASSERT_TRUE(f.ok);
  const auto& o = f.j["observability"];
  EXPECT_FALSE(o["warning"].get<bool>()) << o["message"];
  EXPECT_LT(o["sd_dt_data_s"].get<double>(), 1e-3);
  EXPECT_GT(o["speed_spread_mps"].get<double>(), 4.0);  // 35.6, 30.6, 27.1, 22.1 m/s
  // Every image used: the RTK after the turns (tests/gnss/rtk_chain_test.cpp) gives the POS no
  // metre errors to reject.
  EXPECT_EQ(f.j["images"]["used"], 108);
  const auto& rig = f.j["methods"]["rigorous"];
  EXPECT_TRUE(rig["outliers"].empty());
  EXPECT_NEAR(rig["dt_s"].get<double>(), 0.1, 1e-3);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(rig["lever_arm_b_m"][k].get<double>(), f.lever[static_cast<size_t>(k)], 0.03) << k;
}

}  // namespace
