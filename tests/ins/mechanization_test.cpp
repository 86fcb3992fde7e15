// Mechanization against dgsim's error-free IMU (docs/ins.md, "Verification"): the smoke flight
// (static, take-off, climb, two lines, a 42° turn; 139 s at 205 Hz) from the true start state.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "dgkit/common/rotation.hpp"
#include "dgkit/ins/imu_text.hpp"
#include "dgkit/ins/mechanization.hpp"
#include "ins/ins_test_util.hpp"

namespace dgkit::ins {
namespace {

using test::TempDir;

// Earth-rate, gravity and transport-rate building blocks.
TEST(InsEarth, NormalGravityAndRates) {
  const Eigen::Vector3d g0 = GravityN(0, 0);
  EXPECT_NEAR(g0.z(), 9.7803253359, 1e-9);  // WGS84 equatorial normal gravity
  EXPECT_NEAR(g0.x(), 0, 1e-12);
  const Eigen::Vector3d g = GravityN(rot::DegToRad(45), 1000);
  EXPECT_NEAR(g.z(), 9.8061992 - 3.0860e-3, 2e-5);  // free-air gradient ~ 0.3086 mGal/m
  const Eigen::Vector3d w = EarthRateN(rot::DegToRad(30));
  EXPECT_NEAR(w.x(), kOmegaIe_rps * std::sqrt(3) / 2, 1e-15);
  EXPECT_NEAR(w.z(), -kOmegaIe_rps / 2, 1e-15);
  const Eigen::Vector3d rho = TransportRateN(0, 0, {0, 100, 0});
  EXPECT_NEAR(rho.x(), 100 / 6378137.0, 1e-12);
}

// At rest on the Earth the exact specific force and Earth rate keep the state still.
TEST(InsMechanization, StationaryStaysStill) {
  NavState s;
  s.lat_rad = rot::DegToRad(23);
  s.lon_rad = rot::DegToRad(120);
  s.h_m = 30;
  s.q_b_n = Eigen::Quaterniond(rot::RbnFromRpy({0.02, -0.01, 1.0}));
  const Eigen::Matrix3d R = s.q_b_n.toRotationMatrix();
  const double dt = 0.005;
  Increment inc;
  inc.dt_s = dt;
  inc.dtheta_b_rad = R.transpose() * EarthRateN(s.lat_rad) * dt;
  inc.dv_b_mps = -R.transpose() * GravityN(s.lat_rad, s.h_m) * dt;
  Mechanizer m;
  m.Reset(s);
  for (int64_t k = 1; k <= 60 * 200; ++k) m.Step(inc, GpsTime::FromNs(k * 5000000));
  const EarthRadii er = Radii(s.lat_rad);
  const double dn = (m.state().lat_rad - s.lat_rad) * er.M_m;
  const double de = (m.state().lon_rad - s.lon_rad) * er.N_m * std::cos(s.lat_rad);
  EXPECT_LT(std::abs(dn), 1e-4);
  EXPECT_LT(std::abs(de), 1e-4);
  EXPECT_LT(std::abs(m.state().h_m - s.h_m), 1e-4);
  EXPECT_LT(m.state().v_n_mps.norm(), 1e-5);
  EXPECT_LT(Eigen::AngleAxisd(m.state().q_b_n.inverse() * s.q_b_n).angle(), 1e-9);
}

class InsSmokeErrorFree : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(TempDir("smoke_errfree"));
    std::ofstream(*dir_ + "/s.toml") << "preset = \"smoke\"\n[imu]\nerrors = false\n"
                                        "[gnss]\nenabled = false\n";
    ok_ = test::Run(test::Dgsim() + " --scenario " + *dir_ + "/s.toml --out " + *dir_ +
                    "/sim >/dev/null 2>&1") == 0;
  }
  static std::string* dir_;
  static bool ok_;
};
std::string* InsSmokeErrorFree::dir_ = nullptr;
bool InsSmokeErrorFree::ok_ = false;

TEST_F(InsSmokeErrorFree, DriftFromTheTrueStartIsCentimetres) {
  ASSERT_TRUE(ok_) << "dgsim failed";
  const std::string sim = *dir_ + "/sim";
  auto imu = test::DgsimImu(sim);
  ASSERT_TRUE(imu.ok()) << imu.message();
  const pos::Trajectory truth = test::TruthTrajectory(sim);
  ASSERT_EQ(truth.samples.size(), imu->samples.size());  // one truth row per sample (smoke)
  ASSERT_LT(std::abs(static_cast<double>(truth.samples[0].t - imu->samples[0].t)), 2.0);
  NavState s;
  const pos::Geodetic g = pos::ToGeodetic(truth.samples[0].r_e_m);
  s.t = imu->samples[0].t;
  s.lat_rad = g.lat_rad;
  s.lon_rad = g.lon_rad;
  s.h_m = g.h_m;
  s.v_n_mps = truth.samples[0].v_n_mps;
  s.q_b_n = truth.samples[0].q_b_n;
  Mechanizer m;
  m.Reset(s);
  double worst_m = 0, worst_att_rad = 0, worst_v = 0;
  for (size_t k = 1; k < imu->samples.size(); ++k) {
    const io::ImuSample& x = imu->samples[k];
    m.Step({x.dt_s, x.dtheta_b_rad, x.dv_b_mps}, x.t);
    const NavState& e = m.state();
    const Eigen::Vector3d r = pos::FromGeodetic({e.lat_rad, e.lon_rad, e.h_m});
    worst_m = std::max(worst_m, (r - truth.samples[k].r_e_m).norm());
    worst_v = std::max(worst_v, (e.v_n_mps - truth.samples[k].v_n_mps).norm());
    worst_att_rad = std::max(worst_att_rad,
                             Eigen::AngleAxisd(e.q_b_n.inverse() * truth.samples[k].q_b_n).angle());
  }
  const double span_s = imu->samples.back().t.seconds() - imu->samples.front().t.seconds();
  std::printf(
      "smoke error-free, %.1f s at %.1f Hz: max position error %.4f m, velocity %.5f "
      "m/s, attitude %.2e deg\n",
      span_s, imu->nominal_rate_hz, worst_m, worst_v, rot::RadToDeg(worst_att_rad));
  EXPECT_GT(span_s, 130);
  EXPECT_LT(worst_m, 0.01);
  EXPECT_LT(rot::RadToDeg(worst_att_rad), 1e-4);
}

// The 7-column increment text reads back exactly what was written (seconds of week).
TEST_F(InsSmokeErrorFree, IncrementTextRoundTrip) {
  ASSERT_TRUE(ok_);
  auto imu = test::DgsimImu(*dir_ + "/sim");
  ASSERT_TRUE(imu.ok()) << imu.message();
  const int week = ToWeekTow(imu->samples[0].t).week;
  const std::string path = *dir_ + "/imu.txt";
  ASSERT_TRUE(WriteIncrementText(path, *imu, week).ok());
  ImuTextOptions o;
  o.gps_week = week;
  o.nominal_rate_hz = imu->nominal_rate_hz;
  auto back = ReadIncrementText(path, o);
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->samples.size(), imu->samples.size());
  for (size_t k = 0; k < imu->samples.size(); ++k) {
    ASSERT_EQ(back->samples[k].t, imu->samples[k].t) << k;
    ASSERT_EQ(back->samples[k].dtheta_b_rad, imu->samples[k].dtheta_b_rad) << k;
    ASSERT_EQ(back->samples[k].dv_b_mps, imu->samples[k].dv_b_mps) << k;
  }
  EXPECT_TRUE(back->gaps.empty());
}

// Found by pos_fuzz (docs/robustness.md): a time of -1e300 s saturated the nanosecond count and
// the next interval overflowed int64 (UBSan); times outside the GPS range are now refused.
TEST(InsImuText, FuzzTimeOutsideTheGpsRangeIsRefused) {
  const std::string dir = TempDir("fuzzimu");
  const std::string p = dir + "/imu.txt";
  std::ofstream(p) << "-1e300 0 0 0 0 0 -0.049\n100.005 0 0 0 0 0 -0.049\n";
  auto r = ReadIncrementText(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find(p + ":1: field 1 (time): -1e300 s is not a GPS time"),
            std::string::npos)
      << r.message();
  std::ofstream(p) << "100.000 0 0 0 0 0 -0.049\n1e19 0 0 0 0 0 -0.049\n";
  r = ReadRateText(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find(p + ":2: field 1 (time)"), std::string::npos) << r.message();
  ImuTextOptions week;
  week.gps_week = 2400;
  std::ofstream(p) << "604800.5 0 0 0 0 0 -0.049\n";
  r = ReadIncrementText(p, week);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("not a GPS time of week"), std::string::npos) << r.message();
  std::ofstream(p) << "604799.5 0 0 0 0 0 -0.049\n604799.505 0 0 0 0 0 -0.049\n";
  r = ReadIncrementText(p, week);
  EXPECT_TRUE(r.ok()) << r.message();
}

TEST(InsImuText, BadInputIsNamed) {
  const std::string dir = TempDir("badimu");
  const std::string p = dir + "/imu.txt";
  std::ofstream(p) << "100.000 0 0 0 0 0 -0.049\n100.005 0 0 0 0 0 -0.049\n"
                      "100.004 0 0 0 0 0 -0.049\n";
  auto r = ReadIncrementText(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find(p + ":3: field 1 (time)"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("backwards"), std::string::npos) << r.message();
  std::ofstream(p) << "100.000 0 0 0 0 0 -0.049\n100.005 0 0 x 0 0 -0.049\n";
  r = ReadIncrementText(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find(p + ":2: field 4 (z1)"), std::string::npos) << r.message();
  std::ofstream(p) << "100.000 0 0 0 0 0\n";
  r = ReadIncrementText(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find(p + ":1: 6 fields"), std::string::npos) << r.message();
  // A gap: recorded and flagged; rates become increments over their own interval.
  std::ofstream(p) << "100.000 0 0 0.1 0 0 -9.8\n100.005 0 0 0.1 0 0 -9.8\n"
                      "100.010 0 0 0.1 0 0 -9.8\n100.030 0 0 0.1 0 0 -9.8\n"
                      "100.035 0 0 0.1 0 0 -9.8\n";
  r = ReadRateText(p);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->samples.size(), 4u);
  ASSERT_EQ(r->gaps.size(), 1u);
  EXPECT_EQ(r->gaps[0].missing, 3u);
  EXPECT_TRUE(r->samples[2].flagged);
  EXPECT_NEAR(r->samples[2].dt_s, 0.005, 1e-12);
  EXPECT_NEAR(r->samples[2].dtheta_b_rad.z(), 0.1 * 0.005, 1e-12);
  EXPECT_NEAR(r->samples[0].dv_b_mps.z(), -9.8 * 0.005, 1e-12);
}

}  // namespace
}  // namespace dgkit::ins
