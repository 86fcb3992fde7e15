// ground/dg: eq. 7 and its Jacobians (issue 13), statistics like the paper's Table 2, the error
// budget on a case with a closed-form answer.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>

#include "dg_test_util.hpp"
#include "dgkit/dg/georef.hpp"
#include "dgkit/dg/verify.hpp"

namespace dgkit::dg {
namespace {

using Vec13 = Eigen::Matrix<double, kNumErrorStates, 1>;

calib::SystemCalibration TestCalibration() {
  calib::SystemCalibration c;
  c.method = "rigorous";
  c.r_b_cam_m = Eigen::Vector3d(0.12, -0.04, 0.18);
  c.boresight = {rot::DegToRad(1.35), rot::DegToRad(0.51), rot::DegToRad(-0.28)};
  c.dt_s = 0.1;
  c.dt_estimated = true;
  for (int k = 0; k < 3; ++k) {
    c.covariance(k, k) = 0.01 * 0.01;
    c.covariance(3 + k, 3 + k) = std::pow(rot::DegToRad(0.005), 2);
  }
  c.covariance(6, 6) = 1e-3 * 1e-3;
  c.covariance(0, 6) = c.covariance(6, 0) = 0.3 * 0.01 * 1e-3;
  return c;
}

std::vector<calib::ImageEvent> Events(int n, double t0, double step) {
  std::vector<calib::ImageEvent> ev;
  for (int i = 0; i < n; ++i) {
    calib::ImageEvent e;
    e.image_id = "IMG" + std::to_string(i);
    e.trigger_seq = i + 1;
    e.t_trigger = GpsTime::FromNs(std::llround((dgtest::kT0 + t0 + i * step) * 1e9));
    ev.push_back(e);
  }
  return ev;
}

double WrapDeg(double a) {
  while (a > 180) a -= 360;
  while (a <= -180) a += 360;
  return a;
}

TEST(DgGeoref, Eq7AtTheExposureTimeMatchesTheClosedFormFlight) {
  const auto frame = dgtest::TaiwanFrame();
  const auto traj = dgtest::MakeTrajectory(frame, 30, 100, 0.02, rot::DegToRad(0.01));
  const auto cal = TestCalibration();
  auto r = Georeference(traj, frame, cal, Events(10, 1.013, 2.0));
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->eops.size(), 10u);
  dgtest::Flight f;
  for (const auto& e : r->eops) {
    const double t = (e.t_exposure.ns - static_cast<int64_t>(dgtest::kT0 * 1e9)) * 1e-9;
    EXPECT_EQ(e.t_exposure - e.t_trigger, 100'000'000);  // ns
    // Independent: closed-form attitude, m frame's n at the point.
    const Eigen::Vector3d r_e = frame.ToEcef(f.r_m(t));
    const Eigen::Matrix3d R_b_m = frame.R_n_m(r_e) * rot::RbnFromRpy(f.rpy(t));
    const Eigen::Vector3d C = f.r_m(t) + R_b_m * cal.r_b_cam_m;
    const Eigen::Matrix3d R_c_m = R_b_m * rot::NadirMountRcb() * cal.R_bore();
    EXPECT_LT((e.eop.C_m - C).norm(), 2e-4) << e.eop.image_id;  // Hermite on a curved path
    const Eigen::AngleAxisd d(rot::MatrixFromOpk(e.eop.opk) * R_c_m.transpose());
    EXPECT_LT(d.angle(), rot::DegToRad(2e-5)) << e.eop.image_id;
  }
}

TEST(DgGeoref, JacobianMatchesCentralDifferencesOfEq7) {
  const auto frame = dgtest::TaiwanFrame();
  const auto traj = dgtest::MakeTrajectory(frame, 30, 100, 0.02, rot::DegToRad(0.01));
  const auto cal = TestCalibration();
  auto r = Georeference(traj, frame, cal, Events(5, 3.3, 5.1));
  ASSERT_TRUE(r.ok()) << r.message();
  const double steps[kNumErrorStates] = {1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6, 1e-3,
                                         1e-3, 1e-3, 1e-6, 1e-6, 1e-6, 2e-4};
  for (const auto& e : r->eops) {
    for (int k = 0; k < kNumErrorStates; ++k) {
      Vec13 dx = Vec13::Zero();
      dx[k] = steps[k];
      auto a = EopAt(traj, frame, cal, e.t_trigger, dx);
      auto b = EopAt(traj, frame, cal, e.t_trigger, -dx);
      ASSERT_TRUE(a.ok() && b.ok());
      Eigen::Matrix<double, 6, 1> num;
      num << rot::DegToRad(WrapDeg(rot::RadToDeg(a->opk.omega_rad - b->opk.omega_rad))),
          rot::DegToRad(WrapDeg(rot::RadToDeg(a->opk.phi_rad - b->opk.phi_rad))),
          rot::DegToRad(WrapDeg(rot::RadToDeg(a->opk.kappa_rad - b->opk.kappa_rad))),
          a->C_m - b->C_m;
      num /= 2 * steps[k];
      const Eigen::Matrix<double, 6, 1> ana = e.J.col(k);
      // Δt goes through the interpolated velocity (linear) and a 10 ms attitude difference.
      const double tol = k == 12 ? 2e-3 * ana.norm() + 1e-6 : 1e-6 * ana.norm() + 1e-9;
      EXPECT_LT((ana - num).norm(), tol) << e.eop.image_id << " column " << k << "\nanalytic "
                                         << ana.transpose() << "\nnumeric  " << num.transpose();
    }
    // The covariance is J P Jᵀ with the POS and calibration blocks.
    Eigen::Matrix<double, 13, 13> P = Eigen::Matrix<double, 13, 13>::Zero();
    P.topLeftCorner<6, 6>() = e.pos_cov;
    P.bottomRightCorner<7, 7>() = cal.covariance;
    EXPECT_LT((e.cov - e.J * P * e.J.transpose()).norm(), 1e-15);
    EXPECT_NEAR(e.pos_cov(0, 0), 0.02 * 0.02, 1e-9);
  }
}

TEST(DgGeoref, CovarianceMatchesMonteCarloOfEq7) {
  // Draw the 13 error states from their covariance, apply them through eq. 7 itself, and compare
  // the scatter of the EOPs with the propagated covariance (2000 draws: sd within ~5 %).
  const auto frame = dgtest::TaiwanFrame();
  const auto traj = dgtest::MakeTrajectory(frame, 30, 100, 0.05, rot::DegToRad(0.02));
  const auto cal = TestCalibration();
  auto r = Georeference(traj, frame, cal, Events(1, 12.0, 1));
  ASSERT_TRUE(r.ok());
  const DgEop& e = r->eops[0];
  Eigen::Matrix<double, 13, 13> P = Eigen::Matrix<double, 13, 13>::Zero();
  P.topLeftCorner<6, 6>() = e.pos_cov;
  P.bottomRightCorner<7, 7>() = cal.covariance;
  const Eigen::Matrix<double, 13, 13> L = P.llt().matrixL();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd;
  const int n = 2000;
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < n; ++i) {
    Vec13 z;
    for (int k = 0; k < 13; ++k) z[k] = nd(rng);
    auto x = EopAt(traj, frame, cal, e.t_trigger, L * z);
    ASSERT_TRUE(x.ok());
    Eigen::Matrix<double, 6, 1> d;
    d << rot::DegToRad(WrapDeg(rot::RadToDeg(x->opk.omega_rad - e.eop.opk.omega_rad))),
        rot::DegToRad(WrapDeg(rot::RadToDeg(x->opk.phi_rad - e.eop.opk.phi_rad))),
        rot::DegToRad(WrapDeg(rot::RadToDeg(x->opk.kappa_rad - e.eop.opk.kappa_rad))),
        x->C_m - e.eop.C_m;
    S += d * d.transpose() / n;
  }
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(std::sqrt(S(k, k)) / std::sqrt(e.cov(k, k)), 1.0, 0.06) << "component " << k;
}

TEST(DgGeoref, ImagesOutsideThePosAreListedWithTheReason) {
  const auto frame = dgtest::TaiwanFrame();
  const auto traj = dgtest::MakeTrajectory(frame, 20, 50, 0.02, 1e-4);
  auto ev = Events(3, 5.0, 2.0);
  auto late = Events(1, 19.95, 1);  // + Δt 0.1 s: after the last sample
  late[0].image_id = "LATE";
  ev.push_back(late[0]);
  auto r = Georeference(traj, frame, TestCalibration(), ev);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->eops.size(), 3u);
  ASSERT_EQ(r->left_out.size(), 1u);
  EXPECT_EQ(r->left_out[0].image_id, "LATE");
  EXPECT_NE(r->left_out[0].reason.find("outside the POS"), std::string::npos);
  auto none = Georeference(traj, frame, TestCalibration(), late);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("LATE"), std::string::npos) << none.message();
}

TEST(DgGeoref, CovarianceFileRoundTripsAndBadOnesAreNamed) {
  const auto frame = dgtest::TaiwanFrame();
  const auto traj = dgtest::MakeTrajectory(frame, 30, 100, 0.02, rot::DegToRad(0.01));
  auto r = Georeference(traj, frame, TestCalibration(), Events(4, 2.0, 3.0));
  ASSERT_TRUE(r.ok());
  const std::string path = ::testing::TempDir() + "/dg_cov_" + std::to_string(::getpid()) + ".json";
  ASSERT_TRUE(WriteEopCovariance(path, r.value()).ok());
  auto back = ReadEopCovariance(path);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->calibration_cov, r->calibration.covariance);
  ASSERT_EQ(back->images.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back->images[i].image_id, r->eops[i].eop.image_id);
    EXPECT_EQ(back->images[i].J, r->eops[i].J);  // exact: JSON numbers round-trip
    EXPECT_EQ(back->images[i].pos_cov, r->eops[i].pos_cov);
  }
  {
    std::ofstream o(path);
    o << R"({"format": "dgkit-eop-covariance", "calibration_covariance": [1, 2],
             "images": []})";
  }
  auto bad = ReadEopCovariance(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("calibration_covariance: expected an array of 49"),
            std::string::npos)
      << bad.message();
  // Found by photo_fuzz (docs/robustness.md): JSON that is not an object, or an image whose
  // time is not a number, threw nlohmann's type_error out of the reader (std::terminate).
  for (const char* text :
       {"2", R"(["dgkit-eop-covariance"])", R"({"format": 7, "calibration_covariance": []})"}) {
    std::ofstream(path) << text;
    auto r2 = ReadEopCovariance(path);
    ASSERT_FALSE(r2.ok()) << text;
    EXPECT_EQ(r2.message().rfind(path + ": ", 0), 0u) << r2.message();
  }
  {
    std::string text;
    ASSERT_TRUE(WriteEopCovariance(path, r.value()).ok());
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    const size_t at = text.find("\"t_exposure_gps_s\":");
    ASSERT_NE(at, std::string::npos);
    text.insert(at + std::string("\"t_exposure_gps_s\":").size(), "\"x\",\"unused\":");
    std::ofstream(path) << text;
    auto r3 = ReadEopCovariance(path);
    ASSERT_FALSE(r3.ok());
    EXPECT_NE(r3.message().find("images[0].t_exposure_gps_s: not a number"), std::string::npos)
        << r3.message();
  }
  std::remove(path.c_str());
}

TEST(DgGeoref, NominalCalibrationFromThePayload) {
  pos::Payload p;
  p.path = "payload.toml";
  p.camera.r_b_cam_m = Eigen::Vector3d(0.12, -0.04, 0.18);
  p.camera.r_b_cam_sigma_m = 0.02;
  p.camera.boresight_deg = Eigen::Vector3d(0.5, 0, 0);
  p.camera.boresight_sigma_deg = 5;
  const auto c = CalibrationFromPayload(p, 0.1, 0.002);
  EXPECT_EQ(c.method, "nominal");
  EXPECT_FALSE(c.dt_estimated);
  EXPECT_DOUBLE_EQ(c.dt_s, 0.1);
  EXPECT_DOUBLE_EQ(c.boresight.omega_rad, rot::DegToRad(0.5));
  EXPECT_DOUBLE_EQ(c.covariance(0, 0), 0.02 * 0.02);
  EXPECT_DOUBLE_EQ(c.covariance(4, 4), std::pow(rot::DegToRad(5), 2));
  EXPECT_DOUBLE_EQ(c.covariance(6, 6), 0.002 * 0.002);
  EXPECT_EQ(c.covariance(0, 1), 0.0);
}

TEST(DgStats, LikeThePapersTable2) {
  // AVG = mean, STD with n − 1, RMS; 2D/3D rows combine the components (the paper's Table 2:
  // MMQG-600 traditional, E N U AVG 0.0560 −2.8740 −0.3470 → 2D 2.8745, 3D 2.8954).
  std::vector<Eigen::Vector3d> e = {{1, 2, -1}, {3, -2, 1}, {-1, 0, 3}, {1, 4, 1}};
  const Stats s = ComputeStats(e);
  EXPECT_EQ(s.count, 4);
  EXPECT_NEAR(s.avg_m[0], 1.0, 1e-15);
  EXPECT_NEAR(s.avg_m[1], 1.0, 1e-15);
  EXPECT_NEAR(s.avg_m[2], 1.0, 1e-15);
  EXPECT_NEAR(s.std_m[0], std::sqrt(8.0 / 3), 1e-14);   // (0 + 4 + 4 + 0) / 3
  EXPECT_NEAR(s.std_m[1], std::sqrt(20.0 / 3), 1e-14);  // (1 + 9 + 1 + 9) / 3
  EXPECT_NEAR(s.rms_m[2], std::sqrt(12.0 / 4), 1e-14);
  EXPECT_NEAR(s.rms_2d_m, std::hypot(s.rms_m[0], s.rms_m[1]), 1e-15);
  EXPECT_NEAR(s.std_3d_m, s.std_m.norm(), 1e-15);
  Stats paper;
  paper.avg_m = Eigen::Vector3d(0.0560, -2.8740, -0.3470);
  EXPECT_NEAR(std::hypot(paper.avg_m[0], paper.avg_m[1]), 2.8745, 1e-4);
  EXPECT_NEAR(paper.avg_m.norm(), 2.8954, 5e-4);
}

}  // namespace
}  // namespace dgkit::dg
