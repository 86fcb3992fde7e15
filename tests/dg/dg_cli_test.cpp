// dgkit georef / dgkit verify through the built binary (issue 13 must-show 7): bad input is named
// in one line with a non-zero exit; triggers outside the POS and check points seen by one image
// are listed, never dropped silently.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "dg_test_util.hpp"
#include "dgkit/calib/calibration_file.hpp"
#include "dgkit/calib/image_events.hpp"
#include "dgkit/photo/camera.hpp"
#include "dgkit/photo/files.hpp"
#include "dgkit/pos/pos_io.hpp"
#include "photo/photo_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit {
namespace {

namespace fs = std::filesystem;
const std::string kDgkit = DGKIT_BINARY_DIR + "/ground/dgkit";

class DgCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("dg_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const auto frame = dgtest::TaiwanFrame();
    ASSERT_TRUE(pos::WriteMapFrame(P("frame.toml"), frame).ok());
    const auto traj = dgtest::MakeTrajectory(frame, 30, 50, 0.02, rot::DegToRad(0.01));
    ASSERT_TRUE(pos::WriteBinary(P("pos.bin"), traj).ok());
    std::vector<calib::ImageEvent> ev;
    for (int i = 0; i < 8; ++i) {
      calib::ImageEvent e;
      e.image_id = "IMG" + std::to_string(i);
      e.trigger_seq = i + 1;
      e.t_trigger = GpsTime::FromNs(std::llround((dgtest::kT0 + 2.0 + 1.5 * i) * 1e9));
      ev.push_back(e);
    }
    calib::ImageEvent late = ev.back();
    late.image_id = "LATE";
    late.trigger_seq = 99;
    late.t_trigger = GpsTime::FromNs(std::llround((dgtest::kT0 + 40.0) * 1e9));
    ev.push_back(late);
    ASSERT_TRUE(calib::WriteImageEvents(P("events.csv"), ev).ok());
    ASSERT_TRUE(calib::WriteImageEvents(P("late.csv"), {late}).ok());
    calib::SystemCalibration cal;
    cal.method = "rigorous";
    cal.r_b_cam_m = Eigen::Vector3d(0.1, 0, 0.2);
    cal.dt_s = 0.1;
    cal.covariance.diagonal() << 1e-4, 1e-4, 1e-4, 1e-8, 1e-8, 1e-8, 1e-6;
    ASSERT_TRUE(calib::WriteCalibration(P("cal.toml"), cal).ok());
    std::ofstream(P("camera.toml")) << photo::CameraToToml(phototest::Canon5d());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string P(const std::string& f) const { return (dir_ / f).string(); }
  testing::CommandResult Georef(std::vector<std::string> extra) {
    std::vector<std::string> a = {"georef",        "--pos",    P("pos.bin"),    "--frame",
                                  P("frame.toml"), "--camera", P("camera.toml")};
    a.insert(a.end(), extra.begin(), extra.end());
    return testing::RunCommand(kDgkit, a);
  }
  fs::path dir_;
};

TEST_F(DgCli, TriggersOutsideThePosAreListedAndTheOthersGeoreferenced) {
  auto r = Georef({"--image-events", P("events.csv"), "--calibration", P("cal.toml"), "-o",
                   P("out"), "--crs", "EPSG:3826", "--json", P("georef.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("dgkit georef: left out: image LATE: exposure time"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("outside the POS"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(testing::ReadWholeFile(P("georef.json")));
  EXPECT_EQ(j["images"], 8);
  ASSERT_EQ(j["left_out"].size(), 1u);
  EXPECT_EQ(j["left_out"][0]["image_id"], "LATE");
  for (const char* f : {"eops.csv", "eop_covariance.json", "metashape.csv", "pix4d_opk.csv",
                        "pix4d_ypr.csv", "geo.txt", "colmap/images.txt", "colmap/cameras.txt",
                        "photo_centres.geojson", "photo_centres.kml"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  auto eops = photo::ReadEopsCsv(P("out/eops.csv"));
  ASSERT_TRUE(eops.ok()) << eops.message();
  EXPECT_EQ(eops->size(), 8u);
}

TEST_F(DgCli, NoImageInsideThePosIsBadInputNamingIt) {
  auto r =
      Georef({"--image-events", P("late.csv"), "--calibration", P("cal.toml"), "-o", P("out")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no image could be georeferenced"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("LATE"), std::string::npos) << r.err;
}

TEST_F(DgCli, BadFilesAndUsageAreNamed) {
  {
    std::ofstream o(P("bad_cal.toml"));
    o << "method = \"rigorous\"\nr_b_cam_m = [0.1, 0.2]\n";
  }
  auto r = Georef(
      {"--image-events", P("events.csv"), "--calibration", P("bad_cal.toml"), "-o", P("out")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad_cal.toml"), std::string::npos) << r.err;
  {
    std::ofstream o(P("bad_events.csv"));
    o << "image_id,trigger_seq,t_trigger_gps_s,t_hotshoe_gps_s\nA,1,1300000002.0,\nB,2,abc,\n";
  }
  r = Georef(
      {"--image-events", P("bad_events.csv"), "--calibration", P("cal.toml"), "-o", P("out")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad_events.csv:3"), std::string::npos) << r.err;
  r = Georef({"--image-events", P("events.csv"), "--payload", P("payload.toml"), "-o", P("out")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--dt"), std::string::npos) << r.err;
  r = Georef({"--image-events", P("events.csv"), "--calibration", P("cal.toml"), "-o", P("out"),
              "--crs", "EPSG:4978"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not a projected CRS"), std::string::npos) << r.err;
  r = Georef({"--image-events", P("events.csv"), "--calibration", P("cal.toml"), "-o", P("out"),
              "--height", "msl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.find("Aborted"), std::string::npos);
}

TEST_F(DgCli, VerifyListsACheckPointSeenByOneImage) {
  ASSERT_EQ(Georef({"--image-events", P("events.csv"), "--calibration", P("cal.toml"), "--eops",
                    P("dg.csv")})
                .exit_code,
            0);
  auto eops = photo::ReadEopsCsv(P("dg.csv"));
  ASSERT_TRUE(eops.ok());
  const auto cam = phototest::Canon5d();
  // Two check points under the images, one visible in a single image only (its other rays cut).
  std::vector<photo::ObjectPoint> pts(3);
  pts[0].id = "CHK_A";
  pts[0].kind = photo::PointKind::kCheck;
  pts[1].id = "CHK_ONE";
  pts[1].kind = photo::PointKind::kCheck;
  pts[2].id = "CHK_NONE";
  pts[2].kind = photo::PointKind::kCheck;
  pts[2].xyz_m = Eigen::Vector3d(9000, 9000, 0);
  const Eigen::Vector3d c = eops.value()[3].C_m;
  pts[0].xyz_m = Eigen::Vector3d(c.x() + 10, c.y() + 5, 0);
  pts[1].xyz_m = Eigen::Vector3d(c.x() - 20, c.y() - 10, 0);
  std::vector<photo::ImageObservation> obs;
  for (const auto& p : pts)
    for (const auto& e : eops.value()) {
      Eigen::Vector2d px;
      if (!phototest::ProjectPx(cam, rot::MatrixFromOpk(e.opk), e.C_m, p.xyz_m, &px)) continue;
      if (p.id == "CHK_ONE" && e.image_id != "IMG3") continue;
      photo::ImageObservation o;
      o.image_id = e.image_id;
      o.point_id = p.id;
      o.colrow_px = px;
      obs.push_back(o);
    }
  ASSERT_TRUE(photo::WritePointsCsv(P("points.csv"), pts).ok());
  ASSERT_TRUE(photo::WriteMeasurementsCsv(P("meas.csv"), obs, false).ok());
  auto r = testing::RunCommand(
      kDgkit, {"verify", P("dg.csv"), "--camera", P("camera.toml"), "--measurements",
               P("meas.csv") + ":0.5", "--points", P("points.csv"), "--json", P("verify.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("not verified: CHK_ONE: seen by 1 image (IMG3)"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("not verified: CHK_NONE: not measured in any image"), std::string::npos)
      << r.err;
  const auto j = nlohmann::json::parse(testing::ReadWholeFile(P("verify.json")));
  EXPECT_EQ(j["count"], 1);
  ASSERT_EQ(j["not_verified"].size(), 2u);
  EXPECT_LT(std::abs(j["points"][0]["e_err_m"].get<double>()), 1e-6);
  // Bad input: a compare file that is not a verify.json, a points file with a bad row.
  std::ofstream(P("other.json")) << "{\"count\": 3}";
  r = testing::RunCommand(
      kDgkit, {"verify", P("dg.csv"), "--camera", P("camera.toml"), "--measurements", P("meas.csv"),
               "--points", P("points.csv"), "--compare", P("other.json"), "--json", P("v2.json")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("other.json: no number 'rms_e_m'"), std::string::npos) << r.err;
  std::ofstream(P("bad_points.csv"))
      << "point_id,kind,x_m,y_m,z_m,sigma_x_m,sigma_y_m,sigma_z_m\nA,check,1,2,zz,0,0,0\n";
  r = testing::RunCommand(
      kDgkit, {"verify", P("dg.csv"), "--camera", P("camera.toml"), "--measurements", P("meas.csv"),
               "--points", P("bad_points.csv")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad_points.csv:2"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dgkit
