// The calibration file and the image-events CSV (docs/calib.md §1-2): round trips, and bad input
// named by file, line and key.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "dgkit/calib/calibration_file.hpp"
#include "dgkit/calib/image_events.hpp"
#include "dgkit/pos/map_frame.hpp"

namespace {

namespace fs = std::filesystem;
using dgkit::GpsTime;

std::string TempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "dgkit_calib_files_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

dgkit::calib::SystemCalibration Sample() {
  dgkit::calib::SystemCalibration cal;
  cal.method = "rigorous";
  cal.flight = "out/demo/cal-log \"quoted\"";
  cal.images_used = 123;
  cal.r_b_cam_m = {0.1234567890123, -0.05, 0.301};
  cal.boresight = {0.00123, -0.0456, 0.789};
  cal.dt_s = 0.1000123;
  cal.dt_estimated = true;
  Eigen::Matrix<double, 7, 7> a = Eigen::Matrix<double, 7, 7>::Random();
  cal.covariance = a * a.transpose() * 1e-6;
  return cal;
}

TEST(CalibrationFile, RoundTripIsExact) {
  const auto cal = Sample();
  const std::string path = TempPath("cal.toml");
  ASSERT_TRUE(dgkit::calib::WriteCalibration(path, cal).ok());
  auto back = dgkit::calib::ReadCalibration(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back.value().method, cal.method);
  EXPECT_EQ(back.value().flight, cal.flight);
  EXPECT_EQ(back.value().images_used, 123);
  EXPECT_EQ(back.value().r_b_cam_m, cal.r_b_cam_m);
  EXPECT_NEAR(back.value().boresight.omega_rad, cal.boresight.omega_rad, 1e-17);
  EXPECT_NEAR(back.value().boresight.kappa_rad, cal.boresight.kappa_rad, 1e-15);
  EXPECT_EQ(back.value().dt_s, cal.dt_s);
  EXPECT_TRUE(back.value().dt_estimated);
  EXPECT_EQ(back.value().covariance, cal.covariance);
}

TEST(CalibrationFile, BadInputIsNamed) {
  const auto cal = Sample();
  const std::string good = TempPath("good.toml");
  ASSERT_TRUE(dgkit::calib::WriteCalibration(good, cal).ok());
  std::ifstream in(good);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto expect_error = [&](const std::string& from, const std::string& to, const std::string& msg) {
    std::string t = text;
    const auto pos = t.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    t.replace(pos, from.size(), to);
    const std::string path = TempPath("bad.toml");
    WriteText(path, t);
    auto r = dgkit::calib::ReadCalibration(path);
    ASSERT_FALSE(r.ok()) << "accepted: " << to;
    EXPECT_NE(r.status().message().find(msg), std::string::npos) << r.status().message();
    EXPECT_EQ(r.status().message().rfind(path, 0), 0u) << r.status().message();
  };
  // Found by calib_fuzz (docs/robustness.md): a TOML syntax error quoting a newline is one line
  // (the newline written as \n).
  expect_error("dt_estimated = true", "dt_estimated = tru", "\\n");
  expect_error("dt_s = ", "dt_x = ", "key 'dt_s' missing");
  expect_error("r_b_cam_m = [", "r_b_cam_m = [1.0, ", "key 'r_b_cam_m': expected an array of 3");
  expect_error("mount = \"nadir\"", "mount = \"oblique\"", "not a known mount");
  expect_error("dt_s = ", "dt_s = nan\nx = ", ":9: key 'dt_s': expected a finite number");
  // A covariance with a negative variance is not positive semi-definite.
  expect_error("covariance = [\n  ", "covariance = [\n  -1.0, ", "covariance");
}

TEST(ImageEvents, RoundTripIsExactToTheNanosecond) {
  std::vector<dgkit::calib::ImageEvent> ev(3);
  ev[0] = {"IMG_0001", 0, GpsTime::FromNs(1'400'000'000'123'456'789LL), std::nullopt, 0};
  ev[1] = {"IMG_0002", 2, GpsTime::FromNs(1'400'000'002'000'000'001LL),
           GpsTime::FromNs(1'400'000'002'100'000'000LL), 0};
  ev[2] = {"IMG 3", 3, GpsTime::FromNs(5), std::nullopt, 0};
  const std::string path = TempPath("events.csv");
  ASSERT_TRUE(dgkit::calib::WriteImageEvents(path, ev).ok());
  auto back = dgkit::calib::ReadImageEvents(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back.value().size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.value()[i].image_id, ev[i].image_id);
    EXPECT_EQ(back.value()[i].trigger_seq, ev[i].trigger_seq);
    EXPECT_EQ(back.value()[i].t_trigger, ev[i].t_trigger);
    EXPECT_EQ(back.value()[i].t_hotshoe, ev[i].t_hotshoe);
  }
  EXPECT_EQ(back.value()[1].line, 3);
}

TEST(ImageEvents, BadRowsAreNamed) {
  const std::string path = TempPath("bad_events.csv");
  auto expect_error = [&](const std::string& text, const std::string& msg) {
    WriteText(path, text);
    auto r = dgkit::calib::ReadImageEvents(path);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.status().message().find(msg), std::string::npos) << r.status().message();
  };
  const std::string header = "image_id,trigger_seq,t_trigger_gps_s,t_hotshoe_gps_s\n";
  expect_error("image_id,t_trigger_gps_s\n", ":1: header lacks the column 'trigger_seq'");
  expect_error(header + "a,1,100.5,\na,2,101.5,\n", ":3: image 'a' listed twice");
  expect_error(header + "a,1,100.5x,\n",
               ":2: field 't_trigger_gps_s': '100.5x' is not GPS seconds");
  expect_error(header + "a,1,100.1234567891,\n", "is not GPS seconds");
  expect_error(header + "a,one,100.5,\n", ":2: field 'trigger_seq': 'one' is not an integer");
  expect_error(header + "a,1,100.5,nan\n", ":2: field 't_hotshoe_gps_s'");
}

TEST(MapFrame, OriginIsTheZeroAndEnuAxesPointEastNorthUp) {
  auto f = dgkit::pos::ParseMapOrigin("23.0,120.22,25.0");
  ASSERT_TRUE(f.ok()) << f.status().message();
  const auto& m = f.value();
  EXPECT_LT(m.ToMap(m.r_e_origin_m()).norm(), 1e-9);
  // 100 m up at the origin is +z of m; the round trip is exact to 1e-9 m.
  const Eigen::Vector3d up_e = m.ToEcef(Eigen::Vector3d(0, 0, 100));
  const auto g = dgkit::pos::ToGeodetic(up_e);
  EXPECT_NEAR(g.h_m, 125.0, 1e-6);
  const Eigen::Vector3d p(1234.5, -987.25, 310.0);
  EXPECT_LT((m.ToMap(m.ToEcef(p)) - p).norm(), 1e-9);
  // At the origin R_n_m is the NED -> ENU permutation; 1 km east it differs by the meridian
  // convergence, about sin(lat) * 1 km / R ≈ 6e-5 rad about the up axis.
  const Eigen::Matrix3d perm = dgkit::rot::RNedToEnu();
  EXPECT_LT((m.R_n_m(m.r_e_origin_m()) - perm).norm(), 1e-12);
  const Eigen::Matrix3d R_east = m.R_n_m(m.ToEcef(Eigen::Vector3d(1000, 0, 0)));
  const double angle = Eigen::AngleAxisd(R_east * perm.transpose()).angle();
  EXPECT_GT(angle, 1.0e-4);
  EXPECT_LT(angle, 2.0e-4);
}

TEST(MapFrame, BadOriginsAreRefused) {
  EXPECT_FALSE(dgkit::pos::ParseMapOrigin("23.0,120.22").ok());
  EXPECT_FALSE(dgkit::pos::ParseMapOrigin("23.0,120.22,25,1").ok());
  EXPECT_FALSE(dgkit::pos::ParseMapOrigin("95,120.22,25").ok());
  EXPECT_FALSE(dgkit::pos::ParseMapOrigin("23.0,east,25").ok());
  const std::string path = TempPath("frame.toml");
  WriteText(path, "origin_lat_deg = 23.0\norigin_lon_deg = \"x\"\norigin_h_m = 25.0\n");
  auto r = dgkit::pos::ReadMapFrame(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(":2: key 'origin_lon_deg'"), std::string::npos)
      << r.status().message();
}

}  // namespace
