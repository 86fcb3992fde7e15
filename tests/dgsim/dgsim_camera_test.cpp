// dgsim camera (issue 3, must show 4): reprojecting the control points with the true EOPs and the
// camera model written by dgsim gives its noise-free image measurements within 1e-6 px, and points
// outside the frame or behind the camera are never observed. The reprojection here is the test's
// own: collinearity from eops.csv (omega, phi, kappa: R_c_m = Rx Ry Rz) and camera.toml, and a
// Newton inversion of the Australis correction (the simulator uses a fixed-point iteration).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include <toml++/toml.h>
#include <Eigen/Dense>

#include "camera.hpp"
#include "dgsim_test_util.hpp"
#include "rng.hpp"
#include "scenario.hpp"

namespace dgsim {
namespace {

constexpr double kD = 3.14159265358979323846 / 180.0;

Eigen::Matrix3d RotX(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d RotY(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d RotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

struct Iop {
  double c, xp, yp, k1, k2, k3, p1, p2, b1, b2, pix;
  int w, h;
};

// Measured (distorted) coordinates relative to the principal point -> ideal, Australis.
Eigen::Vector2d Correct(const Iop& k, const Eigen::Vector2d& b) {
  const double x = b.x(), y = b.y(), r2 = x * x + y * y;
  const double rad = k.k1 * r2 + k.k2 * r2 * r2 + k.k3 * r2 * r2 * r2;
  return {x + x * rad + k.p1 * (r2 + 2 * x * x) + 2 * k.p2 * x * y + k.b1 * x + k.b2 * y,
          y + y * rad + k.p2 * (r2 + 2 * y * y) + 2 * k.p1 * x * y};
}

// Pixel of a point, or false when it is not imaged (behind the camera, or its ideal image beyond
// 1.25 x the half-format); Newton with a numerical Jacobian.
bool Reproject(const Iop& k, const Eigen::Vector3d& C, const Eigen::Vector3d& opk_deg,
               const Eigen::Vector3d& X, Eigen::Vector2d* px) {
  const Eigen::Matrix3d R =
      RotX(opk_deg.x() * kD) * RotY(opk_deg.y() * kD) * RotZ(opk_deg.z() * kD);
  const Eigen::Vector3d xc = R.transpose() * (X - C);
  if (xc.z() >= -1.0) return false;
  const Eigen::Vector2d ideal(-k.c * xc.x() / xc.z(), -k.c * xc.y() / xc.z());
  // Imaged only where the lens model holds: ideal image within 1.25 x the half-format.
  if (std::abs(ideal.x()) > 1.25 * 0.5 * k.w * k.pix ||
      std::abs(ideal.y()) > 1.25 * 0.5 * k.h * k.pix)
    return false;
  Eigen::Vector2d b = ideal;
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d r = Correct(k, b) - ideal;
    Eigen::Matrix2d J;
    const double e = 1e-6;
    J.col(0) =
        (Correct(k, b + Eigen::Vector2d(e, 0)) - Correct(k, b - Eigen::Vector2d(e, 0))) / (2 * e);
    J.col(1) =
        (Correct(k, b + Eigen::Vector2d(0, e)) - Correct(k, b - Eigen::Vector2d(0, e))) / (2 * e);
    b -= J.inverse() * r;
  }
  EXPECT_LT((Correct(k, b) - ideal).norm(), 1e-12) << "Newton did not converge";
  const Eigen::Vector2d mm = b + Eigen::Vector2d(k.xp, k.yp);
  *px = {mm.x() / k.pix + 0.5 * (k.w - 1), 0.5 * (k.h - 1) - mm.y() / k.pix};
  return true;
}

class DgsimCameraFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::TempDir("camera"));
    const auto r = test::RunDgsim("--preset calibration --seed 3 --out " + *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string* dir_;
};
std::string* DgsimCameraFiles::dir_ = nullptr;

TEST_F(DgsimCameraFiles, ReprojectionMatchesNoiseFreeMeasurementsAndFrameRules) {
  const std::string t = *dir_ + "/truth/";
  const toml::table cam = toml::parse_file(t + "camera.toml");
  Iop k;
  k.c = cam["c_mm"].value_or(0.0);
  k.xp = cam["xp_mm"].value_or(0.0);
  k.yp = cam["yp_mm"].value_or(0.0);
  k.k1 = cam["k1"].value_or(0.0);
  k.k2 = cam["k2"].value_or(0.0);
  k.k3 = cam["k3"].value_or(0.0);
  k.p1 = cam["p1"].value_or(0.0);
  k.p2 = cam["p2"].value_or(0.0);
  k.b1 = cam["b1"].value_or(0.0);
  k.b2 = cam["b2"].value_or(0.0);
  k.pix = cam["pixel_mm"].value_or(0.0);
  k.w = static_cast<int>(cam["width_px"].value_or(int64_t{0}));
  k.h = static_cast<int>(cam["height_px"].value_or(int64_t{0}));
  ASSERT_GT(k.c, 0);
  ASSERT_NE(k.k1, 0);

  const test::Csv eops = test::ReadCsv(t + "eops.csv");
  const test::Csv pts = test::ReadCsv(t + "points.csv");
  const test::Csv meas = test::ReadCsv(t + "measurements.csv");
  ASSERT_GT(eops.rows.size(), 50u);
  ASSERT_GE(pts.rows.size(), 30u + 1);
  ASSERT_GT(meas.rows.size(), 100u);
  std::map<std::string, Eigen::Vector3d> point;
  int gcps = 0;
  for (size_t i = 0; i < pts.rows.size(); ++i) {
    point[pts.Str(i, "point_id")] = {pts.Num(i, "e_m"), pts.Num(i, "n_m"), pts.Num(i, "u_m")};
    gcps += pts.Str(i, "kind") == "gcp";
  }
  EXPECT_GE(gcps, 30);
  std::map<int, std::pair<Eigen::Vector3d, Eigen::Vector3d>> eop;
  for (size_t i = 0; i < eops.rows.size(); ++i)
    eop[static_cast<int>(eops.Num(i, "image_id"))] = {
        {eops.Num(i, "e_m"), eops.Num(i, "n_m"), eops.Num(i, "u_m")},
        {eops.Num(i, "omega_deg"), eops.Num(i, "phi_deg"), eops.Num(i, "kappa_deg")}};

  // 1. Every measurement reprojects to its noise-free pixel.
  double max_err = 0;
  std::set<std::pair<int, std::string>> observed;
  for (size_t i = 0; i < meas.rows.size(); ++i) {
    const int id = static_cast<int>(meas.Num(i, "image_id"));
    const std::string pid = meas.Str(i, "point_id");
    observed.insert({id, pid});
    Eigen::Vector2d px;
    ASSERT_TRUE(Reproject(k, eop[id].first, eop[id].second, point[pid], &px));
    const Eigen::Vector2d got(meas.Num(i, "col_px"), meas.Num(i, "row_px"));
    max_err = std::max(max_err, (px - got).norm());
    // The mm columns: y up, from the image centre.
    EXPECT_NEAR(meas.Num(i, "x_mm"), (got.x() - 0.5 * (k.w - 1)) * k.pix, 1e-9);
    EXPECT_NEAR(meas.Num(i, "y_mm"), (0.5 * (k.h - 1) - got.y()) * k.pix, 1e-9);
  }
  std::printf("  %zu measurements, max reprojection difference %.3g px\n", meas.rows.size(),
              max_err);
  EXPECT_LT(max_err, 1e-6);

  // 2. Every (image, point) pair: observed exactly when in front and inside the frame.
  int inside = 0, outside = 0, behind = 0;
  for (const auto& [id, e] : eop) {
    for (const auto& [pid, X] : point) {
      Eigen::Vector2d px;
      const bool front = Reproject(k, e.first, e.second, X, &px);
      const bool in =
          front && px.x() >= -0.5 && px.x() <= k.w - 0.5 && px.y() >= -0.5 && px.y() <= k.h - 0.5;
      (in ? inside : front ? outside : behind)++;
      EXPECT_EQ(observed.count({id, pid}) == 1, in) << "image " << id << " point " << pid;
    }
  }
  EXPECT_EQ(static_cast<size_t>(inside), meas.rows.size());
  EXPECT_GT(outside, 0);
}

// The noise vectors (survey, pixel, BA EOP noise) are drawn in one documented order, z (y) first,
// whatever the compiler: C++ leaves the order of function arguments unspecified, and
// `Vector3d(Normal(), Normal(), Normal())` gave other outputs under clang than under gcc.
TEST(DgsimRng, NoiseVectorsAreDrawnInTheirDocumentedOrder) {
  dgsim::Rng a(7, "survey"), b(7, "survey");
  const Eigen::Vector3d v = a.Normal3(2.0);
  const double z = b.Normal(2.0), y = b.Normal(2.0), x = b.Normal(2.0);
  EXPECT_EQ(v, Eigen::Vector3d(x, y, z));
  const Eigen::Vector2d w = a.Normal2(0.5);
  const double wy = b.Normal(0.5), wx = b.Normal(0.5);
  EXPECT_EQ(w, Eigen::Vector2d(wx, wy));
  EXPECT_NE(v.x(), v.z());
}

TEST(DgsimCamera, PointsBehindOrOutsideAreNeverObserved) {
  Scenario s = Preset("smoke").value();
  CameraModel cam(s.camera);
  // A nadir camera 300 m up at the origin, image top to the north.
  Exposure e;
  e.id = 1;
  e.eop.p_m = {0, 0, 300};
  e.eop.R_c_m = Eigen::Matrix3d::Identity();  // c = m: looks along -U
  std::vector<ControlPoint> pts(5);
  pts[0].p_m = {10, 20, 0};    // in view
  pts[1].p_m = {10, 20, 600};  // its mirror above the camera: projects inside if sign ignored
  const double half_w = 0.5 * s.camera.width_px * s.camera.pixel_mm / s.camera.c_mm * 300;
  pts[2].p_m = {1.2 * half_w, 0, 0};  // beyond the right edge (barrel distortion included)
  pts[3].p_m = {0.9 * half_w, 0, 0};  // inside near the right edge
  pts[4].p_m = {0, 0, 299.5};         // 0.5 m below the camera: too close, not in front
  for (auto& p : pts) p.p_m_survey = p.p_m;
  const auto m = MakeMeasurements(s, {e}, pts, 1);
  std::set<size_t> seen;
  for (const auto& x : m) seen.insert(x.point);
  EXPECT_EQ(seen, (std::set<size_t>{0, 3}));
  // The mirror point would land on the same pixel as point 0 if "behind" were ignored.
  const Eigen::Vector3d mirror = pts[1].p_m - e.eop.p_m;
  EXPECT_FALSE(cam.ProjectCamera(mirror).has_value());
}

}  // namespace
}  // namespace dgsim
