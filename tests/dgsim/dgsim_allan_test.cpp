// dgsim IMU noise: the Allan deviation of a simulated 2-hour static ADIS16488 and MMQ-G recovers
// the preset's angle / velocity random walk and bias instability within 10 % (issue 3, must show
// 1).
//
// The test runs the simulator's IMU model on a static truth (Earth rate and gravity at the origin)
// at the preset's own output rate and computes the overlapping Allan deviation itself. Extraction:
//  - random walk N: least-squares fit of sigma^2(tau) = N^2/tau + C over tau in [tau0, 20 tau0];
//  - bias instability F (the Allan floor, the paper's "in-run bias stability"): weighted fit of
//    sigma^2(tau) = a/tau + F^2 over tau in [1 s, T/10], weights (T/tau)/sigma^4;
//  the three axes of a triad share the spec, so their Allan variances are averaged.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "imu_model.hpp"
#include "scenario.hpp"

namespace dgsim {
namespace {

struct AllanCurve {
  std::vector<double> tau, avar;
};

// Overlapping Allan variance of a rate signal given by its per-sample increments d (x tau0).
AllanCurve Allan(const std::vector<double>& d, double tau0) {
  std::vector<double> theta(d.size() + 1, 0.0);
  for (size_t i = 0; i < d.size(); ++i) theta[i + 1] = theta[i] + d[i];
  AllanCurve c;
  const size_t n = d.size();
  double last = 0;
  for (double mf = 1; mf <= n / 9.0; mf *= std::pow(10.0, 0.1)) {
    const size_t m = static_cast<size_t>(std::llround(mf));
    if (m == last) continue;
    last = static_cast<double>(m);
    double s = 0;
    const size_t count = n + 1 - 2 * m;
    for (size_t k = 0; k < count; ++k) {
      const double x = theta[k + 2 * m] - 2 * theta[k + m] + theta[k];
      s += x * x;
    }
    const double tau = m * tau0;
    c.tau.push_back(tau);
    c.avar.push_back(s / (2.0 * tau * tau * count));
  }
  return c;
}

double FitRandomWalk(const AllanCurve& c, double tau0) {
  // sigma^2 = a / tau + b, weights 1/sigma^4 (relative errors), tau <= 20 tau0.
  double S11 = 0, S12 = 0, S22 = 0, R1 = 0, R2 = 0;
  for (size_t i = 0; i < c.tau.size(); ++i) {
    if (c.tau[i] > 20 * tau0 * 1.0001) break;
    const double w = 1.0 / (c.avar[i] * c.avar[i]);
    const double x1 = 1.0 / c.tau[i], x2 = 1.0;
    S11 += w * x1 * x1;
    S12 += w * x1 * x2;
    S22 += w * x2 * x2;
    R1 += w * x1 * c.avar[i];
    R2 += w * x2 * c.avar[i];
  }
  const double a = (R1 * S22 - R2 * S12) / (S11 * S22 - S12 * S12);
  return std::sqrt(a);
}

// sigma^2 = a / tau + F^2 over tau in [1 s, T/10], weights (T/tau)/sigma^4 (the Allan variance's
// relative uncertainty grows as sqrt(tau/T)); returns F.
double FitFloor(const AllanCurve& c, double T) {
  double S11 = 0, S12 = 0, S22 = 0, R1 = 0, R2 = 0;
  for (size_t i = 0; i < c.tau.size(); ++i) {
    if (c.tau[i] < 1.0 || c.tau[i] > T / 10) continue;
    const double w = (T / c.tau[i]) / (c.avar[i] * c.avar[i]);
    const double x1 = 1.0 / c.tau[i];
    S11 += w * x1 * x1;
    S12 += w * x1;
    S22 += w;
    R1 += w * x1 * c.avar[i];
    R2 += w * c.avar[i];
  }
  const double b = (S11 * R2 - S12 * R1) / (S11 * S22 - S12 * S12);
  return std::sqrt(b);
}

struct Extracted {
  double gyro_N, gyro_F, accel_N, accel_F;  // rad/sqrt(s), rad/s, m/s/sqrt(s), m/s^2
};

// Simulates `hours` of static output and extracts the four figures.
Extracted RunStatic(const ImuParams& p, uint64_t seed, double hours) {
  ImuModel imu(p, seed);
  const double dt = imu.true_period_s();
  const size_t n = static_cast<size_t>(hours * 3600.0 / dt);
  // Static truth at the origin: Earth rate and gravity (their constant increments cancel in the
  // Allan differences; they are there so that the scale factor and misalignment act as in flight).
  const Eigen::Vector3d w_true(6.71e-5, 0.0, -2.85e-5);  // 23 deg N, facing north
  const Eigen::Vector3d f_true(0.0, 0.0, -9.788);
  std::array<std::vector<double>, 6> err;
  for (auto& e : err) e.resize(n);
  for (size_t k = 0; k < n; ++k) {
    ImuSample s;
    s.dt = dt;
    s.dtheta_true = w_true * dt;
    s.dv_true = f_true * dt;
    imu.Measure(&s);
    for (int i = 0; i < 3; ++i) {
      err[i][k] = s.dtheta_meas[i] - s.dtheta_true[i];
      err[3 + i][k] = s.dv_meas[i] - s.dv_true[i];
    }
  }
  auto pooled = [&](int first) {
    AllanCurve sum;
    for (int i = first; i < first + 3; ++i) {
      AllanCurve c = Allan(err[i], dt);
      if (sum.tau.empty()) {
        sum = c;
        for (double& v : sum.avar) v /= 3.0;
      } else {
        for (size_t j = 0; j < c.avar.size(); ++j) sum.avar[j] += c.avar[j] / 3.0;
      }
    }
    return sum;
  };
  const double T = n * dt;
  const AllanCurve g = pooled(0), a = pooled(3);
  Extracted x;
  x.gyro_N = FitRandomWalk(g, dt);
  x.gyro_F = FitFloor(g, T);
  x.accel_N = FitRandomWalk(a, dt);
  x.accel_F = FitFloor(a, T);
  return x;
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kMg = 9.80665e-3;

void ExpectWithin10(double got, double want, const char* what) {
  std::printf("  %-28s preset %.6g  Allan %.6g  (%+.1f %%)\n", what, want, got,
              100.0 * (got / want - 1.0));
  EXPECT_NEAR(got / want, 1.0, 0.10) << what;
}

TEST(DgsimAllan, Adis16488TwoHourStatic) {
  const ImuParams p = Preset("UAV-ADIS-300").value().imu;
  const Extracted x = RunStatic(p, 11, 2.0);
  ExpectWithin10(x.gyro_N / kDeg * 60.0, p.gyro_arw_deg_rthr, "gyro ARW deg/sqrt(h)");
  ExpectWithin10(x.gyro_F / kDeg * 3600.0, p.gyro_bias_instability_dph, "gyro bias inst. deg/h");
  ExpectWithin10(x.accel_N / kMg * 60.0, p.accel_vrw_mg_rthr, "accel VRW mg/sqrt(h)");
  ExpectWithin10(x.accel_F / kMg, p.accel_bias_instability_mg, "accel bias inst. mg");
}

TEST(DgsimAllan, MmqgTwoHourStatic) {
  const ImuParams p = Preset("UAV-MMQG-300").value().imu;
  const Extracted x = RunStatic(p, 12, 2.0);
  ExpectWithin10(x.gyro_N / kDeg * 60.0, p.gyro_arw_deg_rthr, "gyro ARW deg/sqrt(h)");
  ExpectWithin10(x.gyro_F / kDeg * 3600.0, p.gyro_bias_instability_dph, "gyro bias inst. deg/h");
  ExpectWithin10(x.accel_F / kMg, p.accel_bias_instability_mg, "accel bias inst. mg");
}

// The MMQ-G accelerometer's VRW (0.5 mg/sqrt(h)) lies below its 3 mg bias-instability floor at
// every tau above 8 microseconds ((N/F)^2), so no record at 200 Hz can show it on the full curve.
// Its white-noise component is checked on its own: the same model with the bias instability off.
TEST(DgsimAllan, MmqgAccelVrwWithoutFloor) {
  ImuParams p = Preset("UAV-MMQG-300").value().imu;
  p.accel_bias_instability_mg = 0.0;
  const Extracted x = RunStatic(p, 13, 2.0);
  ExpectWithin10(x.accel_N / kMg * 60.0, p.accel_vrw_mg_rthr, "accel VRW mg/sqrt(h)");
}

}  // namespace
}  // namespace dgsim
