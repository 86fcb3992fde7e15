// MMQ-G serial frames (docs/dgsim.md §9): devices/imu_mmqg.bin holds one frame of the table-driven
// layout (common/layouts/mmq-g.assumed.json, docs/imu-codecs.md §2) per sample; common's framer and
// decoder read back the samples of imu_mmqg.csv; imu_mmqg_chunks.csv gives each frame's arrival
// on the logger clock at the serial link's pace. A serial IMU has no DR line.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>

#include "dgkit/common/serial_imu_frame.hpp"
#include "dgsim_test_util.hpp"
#include "test_paths.hpp"

namespace dgsim {
namespace {

namespace fs = std::filesystem;
namespace si = dgkit::serial_imu;

class DgsimMmqg : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::TempDir("mmqg"));
    // The short flight with the MMQ-G presets' increment LSBs (1e-8 rad, 1e-6 m/s).
    test::WriteText(*dir_ + "/mmqg.toml",
                    "preset = \"smoke\"\n[imu]\nmodel = \"MMQ-G\"\ngyro_quant_rad = 1e-8\n"
                    "accel_quant_mps = 1e-6\n");
    const auto r = test::RunDgsim("--scenario " + *dir_ + "/mmqg.toml --out " + *dir_ + "/out");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string out() { return *dir_ + "/out"; }
  static std::string* dir_;
};
std::string* DgsimMmqg::dir_;

TEST_F(DgsimMmqg, FramesDecodeToTheSamplesOfTheCsv) {
  auto layout = si::LoadLayout(DGKIT_SOURCE_DIR + "/common/layouts/mmq-g.assumed.json");
  ASSERT_TRUE(layout.ok()) << layout.message();
  const std::string bin = test::ReadFile(out() + "/devices/imu_mmqg.bin");
  const test::Csv csv = test::ReadCsv(out() + "/devices/imu_mmqg.csv");
  ASSERT_GT(csv.rows.size(), 20000u);  // 200 Hz x 139 s
  EXPECT_EQ(bin.size(), layout->frame_length * csv.rows.size());
  si::Framer framer(layout.value());
  size_t k = 0;
  double worst_th = 0, worst_v = 0;
  framer.Push(std::span(reinterpret_cast<const uint8_t*>(bin.data()), bin.size()),
              [&](const si::FrameView& f) {
                auto smp = si::DecodeFrame(layout.value(), f.bytes);
                ASSERT_TRUE(smp.ok()) << smp.message();
                ASSERT_LT(k, csv.rows.size());
                EXPECT_EQ(f.stream_offset, k * layout->frame_length);
                EXPECT_EQ(*smp->counter, (k + 1) & 0xFFFF);
                const char* ax = "xyz";
                for (int i = 0; i < 3; ++i) {
                  const std::string a(1, ax[i]);
                  worst_th = std::max(worst_th, std::fabs((*smp->dtheta_s_rad)[i] -
                                                          csv.Num(k, "dtheta_" + a + "_rad")));
                  worst_v = std::max(
                      worst_v, std::fabs((*smp->dv_sens_mps)[i] - csv.Num(k, "dv_" + a + "_mps")));
                }
                ++k;
              });
  framer.Finish();
  EXPECT_EQ(k, csv.rows.size());
  EXPECT_EQ(framer.counters().garbage_bytes, 0u);
  EXPECT_EQ(framer.counters().checksum_errors, 0u);
  std::printf("MMQ-G frames: %zu, worst |dtheta - csv| %.2e rad, |dv - csv| %.2e m/s\n", k,
              worst_th, worst_v);
  // The increments are quantized to 1e-8 rad / 1e-6 m/s by the simulator: multiples of the
  // layout's LSBs (1e-9 rad, 1e-7 m/s), so the frames carry them exactly (to double rounding).
  EXPECT_LT(worst_th, 1e-15);
  EXPECT_LT(worst_v, 1e-13);
}

TEST_F(DgsimMmqg, ChunksAreTheFramesArrivalsAtTheSerialPace) {
  const std::string bin_path = out() + "/devices/imu_mmqg.bin";
  const test::Csv ch = test::ReadCsv(out() + "/devices/imu_mmqg_chunks.csv");
  ASSERT_EQ(ch.header, (std::vector<std::string>{"offset", "length", "mono_ns"}));
  const test::Csv traj = test::ReadCsv(out() + "/truth/trajectory.csv");
  ASSERT_EQ(ch.rows.size(), traj.rows.size());  // one frame per sample
  // Logger clock through the PPS edges (mono = quadratic in GPS time).
  const test::Csv edges = test::ReadCsv(out() + "/truth/edges.csv");
  std::vector<double> tp, mp;
  size_t dr = 0;
  for (size_t i = 0; i < edges.rows.size(); ++i) {
    if (edges.Str(i, "line") == "dr") ++dr;
    if (edges.Str(i, "line") != "pps") continue;
    tp.push_back(edges.Num(i, "t_event_gps_s"));
    mp.push_back(edges.Num(i, "mono_ns"));
  }
  EXPECT_EQ(dr, 0u) << "a serial IMU has no data-ready line";
  Eigen::MatrixXd a(tp.size(), 3);
  Eigen::VectorXd b(tp.size());
  for (size_t i = 0; i < tp.size(); ++i) {
    const double dt = tp[i] - tp[0];
    a.row(static_cast<Eigen::Index>(i)) << 1.0, dt, dt * dt;
    b[static_cast<Eigen::Index>(i)] = mp[i];
  }
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
  int64_t next = 0, prev = INT64_MIN;
  double lo = 1, hi = -1;
  for (size_t k = 0; k < ch.rows.size(); ++k) {
    const int64_t off = std::strtoll(ch.rows[k][0].c_str(), nullptr, 10);
    const int64_t len = std::strtoll(ch.rows[k][1].c_str(), nullptr, 10);
    const int64_t mono = std::strtoll(ch.rows[k][2].c_str(), nullptr, 10);
    EXPECT_EQ(off, next);
    EXPECT_EQ(len, 34);
    EXPECT_GE(mono, prev);
    next += len;
    prev = mono;
    // Sent 100 us after the sample instant, 340 bits at 460800 baud, read 200 us (+- 50 us) later.
    const double dt = traj.Num(k, "t_gps_s") - tp[0];
    const double expect_mono =
        c[0] + c[1] * (dt + 100e-6 + 340.0 / 460800 + 200e-6) + c[2] * dt * dt;
    const double d = (static_cast<double>(mono) - expect_mono) * 1e-9;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_EQ(next, static_cast<int64_t>(fs::file_size(bin_path)));
  std::printf("MMQ-G frame arrival - expected: %.1f .. %.1f us\n", lo * 1e6, hi * 1e6);
  // 5.5 sigma of the 50-us read jitter over 28k frames; the clock fit carries the 8-us GPIO
  // latency of the PPS edges and the 1.2e-7 s rounding of GPS seconds in the CSV.
  EXPECT_GT(lo, -0.30e-3);
  EXPECT_LT(hi, 0.30e-3);
}

TEST(DgsimMmqgBad, MissingLayoutNamesTheKey) {
  const std::string dir = test::TempDir("mmqg_bad");
  test::WriteText(dir + "/bad.toml",
                  "preset = \"smoke\"\n[imu]\nmodel = \"MMQ-G\"\nserial_layout = \"nope.json\"\n");
  const auto r = test::RunDgsim("--scenario " + dir + "/bad.toml --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.toml:4: key 'imu.serial_layout': file not found"), std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dgsim
