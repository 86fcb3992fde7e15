// dgsim kinematic consistency (issue 3, must show 2): integrating the error-free IMU output
// (true angular rate and specific force at the IMU's sample instants) with a test-only RK4
// strapdown integrator in ECEF, with WGS84 normal gravity and Earth rate, reproduces the truth
// trajectory within 1 cm after 10 minutes of flight. Also: the true increments are the integrals
// of the true rates, and position, velocity, acceleration and attitude are mutually consistent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>
#include <GeographicLib/NormalGravity.hpp>

#include "imu_model.hpp"
#include "scenario.hpp"
#include "simulate.hpp"
#include "trajectory.hpp"

namespace dgsim {
namespace {

// ---- Test-only strapdown integrator: r, v, q_b_e in ECEF; RK4 over two IMU samples ----
struct Nav {
  Eigen::Vector3d r, v;
  Eigen::Quaterniond q;  // R_b_e
};
struct NavDot {
  Eigen::Vector3d rd, vd;
  Eigen::Vector4d qd;  // d/dt of (w, x, y, z)
};

const double kOmega = GeographicLib::NormalGravity::WGS84().AngularVelocity();

Eigen::Vector3d Gravity(const Eigen::Vector3d& r) {
  double gx, gy, gz;
  GeographicLib::NormalGravity::WGS84().U(r.x(), r.y(), r.z(), gx, gy, gz);
  return {gx, gy, gz};
}

Eigen::Vector4d Coeffs(const Eigen::Quaterniond& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}
Eigen::Quaterniond FromCoeffs(const Eigen::Vector4d& c) {
  return Eigen::Quaterniond(c[0], c[1], c[2], c[3]);
}

NavDot Derivative(const Nav& s, const Eigen::Vector3d& w_ib_b, const Eigen::Vector3d& f_b) {
  const Eigen::Vector3d W(0, 0, kOmega);
  NavDot d;
  d.rd = s.v;
  d.vd = s.q * f_b - 2.0 * W.cross(s.v) + Gravity(s.r);
  // q' = 1/2 q (x) (0, w_ib_b) - 1/2 (0, W) (x) q
  const Eigen::Quaterniond wb(0, w_ib_b.x(), w_ib_b.y(), w_ib_b.z());
  const Eigen::Quaterniond we(0, W.x(), W.y(), W.z());
  d.qd = 0.5 * (Coeffs(s.q * wb) - Coeffs(we * s.q));
  return d;
}

Nav Add(const Nav& s, const NavDot& d, double h) {
  Nav o;
  o.r = s.r + h * d.rd;
  o.v = s.v + h * d.vd;
  o.q = FromCoeffs(Coeffs(s.q) + h * d.qd);
  return o;
}

// One RK4 step of length h with the IMU values at the start, middle and end.
Nav Rk4(const Nav& s, const ImuState& a, const ImuState& m, const ImuState& b, double h) {
  const NavDot k1 = Derivative(s, a.w_ib_b, a.f_b);
  const NavDot k2 = Derivative(Add(s, k1, h / 2), m.w_ib_b, m.f_b);
  const NavDot k3 = Derivative(Add(s, k2, h / 2), m.w_ib_b, m.f_b);
  const NavDot k4 = Derivative(Add(s, k3, h), b.w_ib_b, b.f_b);
  Nav o;
  o.r = s.r + h / 6 * (k1.rd + 2 * k2.rd + 2 * k3.rd + k4.rd);
  o.v = s.v + h / 6 * (k1.vd + 2 * k2.vd + 2 * k3.vd + k4.vd);
  o.q = FromCoeffs(Coeffs(s.q) + h / 6 * (k1.qd + 2 * k2.qd + 2 * k3.qd + k4.qd)).normalized();
  return o;
}

Truth BuildOrDie(const Scenario& s) {
  auto t = Truth::Build(s);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.message());
  return std::move(t).value();
}

TEST(DgsimKinematics, Rk4OnErrorFreeImuReproducesTruthAfterTenMinutes) {
  Scenario s = Preset("UAV-ADIS-300").value();
  s.imu.dec_rate = 1;  // 1230 Hz: the ADIS16488 run with DEC_RATE = 1
  s.imu.errors = false;
  const Truth truth = BuildOrDie(s);
  ASSERT_GT(truth.duration_s(), 600.0);
  ImuModel imu(s.imu, 1);
  const double T = imu.true_period_s();
  const int64_t n = static_cast<int64_t>(600.0 / T) / 2 * 2;  // even: RK4 steps span 2 samples

  ImuState a = truth.Imu(imu.SampleTime(0));
  Nav nav{a.r_e, a.v_e, Eigen::Quaterniond(a.R_b_e)};
  double max_pos_err = 0;
  for (int64_t k = 0; k < n; k += 2) {
    const ImuState m = truth.Imu(imu.SampleTime(k + 1));
    const ImuState b = truth.Imu(imu.SampleTime(k + 2));
    nav = Rk4(nav, a, m, b, imu.SampleTime(k + 2) - imu.SampleTime(k));
    a = b;
    if ((k / 2) % 1000 == 0) max_pos_err = std::max(max_pos_err, (nav.r - b.r_e).norm());
  }
  const double pos_err = (nav.r - a.r_e).norm();
  const double vel_err = (nav.v - a.v_e).norm();
  const Eigen::AngleAxisd dq(nav.q.toRotationMatrix().transpose() * a.R_b_e);
  std::printf(
      "  after %.1f s (incl. static, take-off, climb, %zu lines): |dr| = %.3g m, "
      "|dv| = %.3g m/s, attitude %.3g rad; max |dr| on the way %.3g m\n",
      imu.SampleTime(n) - imu.SampleTime(0), truth.lines().size(), pos_err, vel_err, dq.angle(),
      std::max(max_pos_err, pos_err));
  EXPECT_LT(pos_err, 0.01);
  EXPECT_LT(std::max(max_pos_err, pos_err), 0.01);
}

// At 205 Hz (4-node Gauss-Legendre) and at the ADIS16488's full 2460 Hz (DEC_RATE = 0: 2 nodes).
class DgsimIncrements : public ::testing::TestWithParam<int> {};

TEST_P(DgsimIncrements, TrueIncrementsAreIntegralsOfTrueRates) {
  Scenario s = Preset("smoke").value();
  s.imu.dec_rate = GetParam();
  const Truth truth = BuildOrDie(s);
  ImuModel imu(s.imu, 1);
  ASSERT_EQ(imu.true_period_s() < kShortIntervalS, GetParam() == 0);
  double max_dth = 0, max_dv = 0;
  // ~300 samples spread over the whole flight (static, take-off, climb, lines, the turn).
  const int64_t n = static_cast<int64_t>(truth.duration_s() / imu.true_period_s()) - 1;
  for (int64_t k = 1; k < n; k += n / 293) {
    const double t0 = imu.SampleTime(k - 1), t1 = imu.SampleTime(k);
    const TrueImuOutput o = TrueImuInterval(truth, t0, t1);
    // Composite Simpson with 64 sub-intervals, independent of the simulator's Gauss-Legendre.
    Eigen::Vector3d sth = Eigen::Vector3d::Zero(), sv = Eigen::Vector3d::Zero();
    const int m = 64;
    const double h = (t1 - t0) / m;
    for (int i = 0; i <= m; ++i) {
      const double wgt = (i == 0 || i == m) ? 1 : (i % 2 ? 4 : 2);
      const ImuState st = truth.Imu(t0 + i * h);
      sth += wgt * st.w_ib_b;
      sv += wgt * st.f_b;
    }
    sth *= h / 3;
    sv *= h / 3;
    max_dth = std::max(max_dth, (sth - o.dtheta).norm());
    max_dv = std::max(max_dv, (sv - o.dv).norm());
  }
  std::printf("  max |dtheta - Simpson| = %.3g rad, max |dv - Simpson| = %.3g m/s\n", max_dth,
              max_dv);
  EXPECT_LT(max_dth, 1e-11);
  EXPECT_LT(max_dv, 1e-9);
}
INSTANTIATE_TEST_SUITE_P(DecRate, DgsimIncrements, ::testing::Values(11, 0));

TEST(DgsimKinematics, PositionVelocityAttitudeAreConsistent) {
  const Truth truth = BuildOrDie(Preset("smoke").value());
  const double h = 1e-3;
  double max_v = 0, max_a = 0, max_w = 0;
  for (double t = 0.3; t < truth.duration_s() - 1; t += 0.731) {
    const ImuState a = truth.Imu(t - h), m = truth.Imu(t), b = truth.Imu(t + h);
    max_v = std::max(max_v, ((b.p_m - a.p_m) / (2 * h) - m.v_m).norm());
    max_a = std::max(max_a, ((b.v_m - a.v_m) / (2 * h) - m.a_m).norm());
    // R_b_m(t+h) ~ R_b_m(t-h) exp([w_eb_b] 2h) to second order at the midpoint.
    const Eigen::AngleAxisd rel(a.R_b_m.transpose() * b.R_b_m);
    const Eigen::Vector3d w_fd = rel.angle() * rel.axis() / (2 * h);
    max_w = std::max(max_w, (w_fd - m.w_eb_b).norm());
  }
  std::printf("  central differences: |dv| %.3g m/s, |da| %.3g m/s^2, |dw| %.3g rad/s\n", max_v,
              max_a, max_w);
  EXPECT_LT(max_v, 1e-4);  // h^2/6 * jerk-type terms with vibration up to ~30 Hz
  EXPECT_LT(max_a, 5e-3);
  EXPECT_LT(max_w, 5e-4);
}

TEST(DgsimKinematics, StaticStartIsStaticAndLevelFlightFeelsGravity) {
  const Truth truth = BuildOrDie(Preset("smoke").value());
  const ImuState st = truth.Imu(1.0);
  EXPECT_LT(st.v_m.norm(), 1e-12);
  // At rest the gyros sense only Earth rate and the accelerometers only normal gravity.
  EXPECT_NEAR(st.w_ib_b.norm(), kOmega, 1e-12);
  double gx, gy, gz;
  GeographicLib::NormalGravity::WGS84().U(st.r_e.x(), st.r_e.y(), st.r_e.z(), gx, gy, gz);
  EXPECT_NEAR(st.f_b.norm(), Eigen::Vector3d(gx, gy, gz).norm(), 1e-9);
}

TEST(DgsimKinematics, WindMakesGroundSpeedAndCrabDifferByLineAndTurnsAreBanked) {
  const Truth truth = BuildOrDie(Preset("UAV-ADIS-300").value());
  ASSERT_GE(truth.lines().size(), 2u);
  const FlightLine& a = truth.lines()[0];
  const FlightLine& b = truth.lines()[1];
  const ImuState sa = truth.Imu(0.5 * (a.t_start + a.t_end));
  const ImuState sb = truth.Imu(0.5 * (b.t_start + b.t_end));
  auto crab_deg = [](const ImuState& st, double course) {
    double d = st.rpy_n0.z() - course;
    d = std::remainder(d, 2 * 3.14159265358979323846);
    return d * 180.0 / 3.14159265358979323846;
  };
  std::printf(
      "  line 0: ground speed %.2f m/s, crab %.2f deg; line 1: %.2f m/s, %.2f deg; "
      "max bank %.1f deg\n",
      a.ground_speed_mps, crab_deg(sa, a.course_rad), b.ground_speed_mps,
      crab_deg(sb, b.course_rad), a.max_bank_deg_next_turn);
  EXPECT_GT(std::abs(a.ground_speed_mps - b.ground_speed_mps), 1.0);
  EXPECT_GT(std::abs(crab_deg(sa, a.course_rad)), 2.0);
  EXPECT_GT(std::abs(crab_deg(sb, b.course_rad)), 2.0);
  // Coordinated turns: 20..45 deg of bank, and level wings on the lines (only vibration).
  EXPECT_GT(a.max_bank_deg_next_turn, 20.0);
  EXPECT_LE(a.max_bank_deg_next_turn, 45.0);
  EXPECT_LT(std::abs(sa.rpy_n0.x()), 0.1 * 3.14159265358979323846 / 180.0);
  // Airspeed is held: |v_ground - wind| = 120 km/h on the line (up to gusts and vibration).
  const Scenario& s = truth.scenario();
  const double to = (s.wind.from_deg + 180.0) * 3.14159265358979323846 / 180.0;
  const Eigen::Vector2d w = s.wind.mean_speed_mps * Eigen::Vector2d(std::sin(to), std::cos(to));
  const Eigen::Vector2d air = Eigen::Vector2d(a.ground_speed_mps * std::sin(a.course_rad),
                                              a.ground_speed_mps * std::cos(a.course_rad)) -
                              w;
  EXPECT_NEAR(air.norm(), 120.0 / 3.6, 1e-9);
}

}  // namespace
}  // namespace dgsim
