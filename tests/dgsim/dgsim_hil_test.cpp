// The hardware-in-the-loop scenario (tools/dgsim/scenarios/adis-300-hil.toml, the input of
// dglogd's replay must-show in issue 4): the 10-minute UAV-ADIS-300 flight with the ADIS16488 at
// its full 2460 Hz, a u-blox M8 at 10 Hz, PPS, 2 Hz triggers with hot-shoe. The file is loaded and
// checked; its settings are then run on the short smoke flight and the streams measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>

#include "dgsim_test_util.hpp"
#include "imu_model.hpp"
#include "scenario.hpp"
#include "test_paths.hpp"
#include "trajectory.hpp"

namespace dgsim {
namespace {

namespace fs = std::filesystem;
const std::string kHil = DGKIT_SOURCE_DIR + "/tools/dgsim/scenarios/adis-300-hil.toml";

TEST(DgsimHil, ScenarioFileIsTheTenMinuteFlightAtFullRate) {
  auto s = LoadScenarioFile(kHil);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(s->preset, "UAV-ADIS-300");
  EXPECT_EQ(s->imu.model, "ADIS16488");
  EXPECT_EQ(s->imu.dec_rate, 0);
  ImuModel imu(s->imu, 1);
  EXPECT_DOUBLE_EQ(imu.nominal_rate_hz(), 2460.0);
  EXPECT_EQ(s->gnss.receiver, "ublox-m8");
  EXPECT_DOUBLE_EQ(s->gnss.rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(s->camera.trigger_interval_s, 0.5);
  EXPECT_TRUE(s->gnss.enabled && s->gnss.tim_tp && s->gnss.tim_tm2);
  auto truth = Truth::Build(s.value());
  ASSERT_TRUE(truth.ok()) << truth.message();
  EXPECT_NEAR(truth->duration_s(), 614, 5);
}

// The same settings on the 139-s smoke flight, through the binary.
TEST(DgsimHil, ItsSettingsGiveTheStreamsTheReplayNeeds) {
  const std::string dir = test::TempDir("hil");
  std::string text = test::ReadFile(kHil);
  text = std::regex_replace(text, std::regex("preset = \"UAV-ADIS-300\""), "preset = \"smoke\"");
  ASSERT_NE(text.find("preset = \"smoke\""), std::string::npos);
  test::WriteText(dir + "/hil-smoke.toml", text);
  const auto r = test::RunDgsim("--scenario " + dir + "/hil-smoke.toml --out " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string out = dir + "/out";

  // DR edges at 2460 Hz, one 56-byte sample record each.
  const test::Csv gpio = test::ReadCsv(out + "/devices/gpio_edges.csv");
  std::map<std::string, std::vector<int64_t>> mono;
  for (const auto& row : gpio.rows)
    mono[row[0]].push_back(std::strtoll(row[3].c_str(), nullptr, 10));
  const auto& dr = mono["dr"];
  ASSERT_GT(dr.size(), 1000u);
  const double rate = (dr.size() - 1) / (static_cast<double>(dr.back() - dr.front()) * 1e-9);
  std::printf("DR: %zu edges, %.2f Hz on the logger clock; %zu triggers, %zu hot-shoe, %zu PPS\n",
              dr.size(), rate, mono["trigger"].size(), mono["hotshoe"].size(), mono["pps"].size());
  EXPECT_NEAR(rate, 2460.0, 2460.0 * 50e-6);  // IMU clock 10 ppm, logger clock 12 ppm
  EXPECT_EQ(fs::file_size(out + "/devices/imu_adis16488.bin"), 56u * dr.size());
  // Triggers every 0.5 s along the lines (the steps between lines are the turns).
  const auto& trig = mono["trigger"];
  ASSERT_GT(trig.size(), 50u);
  int at_half_second = 0;
  for (size_t i = 1; i < trig.size(); ++i)
    if (std::fabs((trig[i] - trig[i - 1]) * 1e-9 - 0.5) < 1e-4) ++at_half_second;
  EXPECT_GE(at_half_second, static_cast<int>(trig.size()) - 3);  // 2 lines
  EXPECT_EQ(mono["hotshoe"].size(), trig.size());
  EXPECT_GT(mono["pps"].size(), 130u);
  // u-blox M8 at 10 Hz; a TIM-TM2 for every hot-shoe edge (epochs are 5x faster than triggers).
  const test::Csv ep = test::ReadCsv(out + "/truth/gnss_epochs.csv");
  EXPECT_NEAR(static_cast<double>(ep.rows.size()), 10 * 138.9, 2);
  const std::string ubx = test::ReadFile(out + "/devices/ublox.ubx");
  size_t rawx = 0, tm2 = 0;
  for (size_t p = 0; p + 8 <= ubx.size();) {
    const uint8_t cls = static_cast<uint8_t>(ubx[p + 2]), id = static_cast<uint8_t>(ubx[p + 3]);
    const size_t n = static_cast<uint8_t>(ubx[p + 4]) | static_cast<uint8_t>(ubx[p + 5]) << 8;
    rawx += cls == 0x02 && id == 0x15;
    tm2 += cls == 0x0D && id == 0x03;
    p += 8 + n;
  }
  EXPECT_EQ(rawx, ep.rows.size());
  EXPECT_EQ(tm2, trig.size());
  // Truth trajectory every 12th sample; devices at full rate.
  const test::Csv traj = test::ReadCsv(out + "/truth/trajectory.csv");
  EXPECT_EQ(traj.rows.size(), (dr.size() + 11) / 12);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dgsim
