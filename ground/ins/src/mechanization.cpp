// Strapdown mechanization in NED (docs/ins.md): the velocity update with the rotation and
// sculling corrections, position by the trapezoid rule, attitude as body and navigation-frame
// quaternion updates with the coning correction (Savage's two-sample, previous-sample form).
#include "dgkit/ins/mechanization.hpp"

#include <cmath>

#include <GeographicLib/NormalGravity.hpp>

#include "dgkit/common/rotation.hpp"

namespace dgkit::ins {

namespace {
constexpr double kA = 6378137.0;
constexpr double kE2 = 6.69437999014e-3;

Eigen::Quaterniond QuatFromRotVec(const Eigen::Vector3d& v) {
  const double a = v.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  const Eigen::Vector3d u = v / a;
  const double s = std::sin(0.5 * a);
  return Eigen::Quaterniond(std::cos(0.5 * a), u.x() * s, u.y() * s, u.z() * s);
}
}  // namespace

EarthRadii Radii(double lat_rad) {
  const double s = std::sin(lat_rad);
  const double w = 1 - kE2 * s * s;
  return {kA * (1 - kE2) / (w * std::sqrt(w)), kA / std::sqrt(w)};
}

Eigen::Vector3d EarthRateN(double lat_rad) {
  return {kOmegaIe_rps * std::cos(lat_rad), 0, -kOmegaIe_rps * std::sin(lat_rad)};
}

Eigen::Vector3d TransportRateN(double lat_rad, double h_m, const Eigen::Vector3d& v) {
  const EarthRadii r = Radii(lat_rad);
  return {v.y() / (r.N_m + h_m), -v.x() / (r.M_m + h_m),
          -v.y() * std::tan(lat_rad) / (r.N_m + h_m)};
}

Eigen::Vector3d GravityN(double lat_rad, double h_m) {
  double gy = 0, gz = 0;
  GeographicLib::NormalGravity::WGS84().Gravity(rot::RadToDeg(lat_rad), h_m, gy, gz);
  return {gy, 0, -gz};  // gammay northward, gammaz upward (negative)
}

void Mechanizer::Reset(const NavState& s) {
  state_ = s;
  prev_state_ = s;
  have_prev_ = false;
  prev_inc_ = {};
}

void Mechanizer::Step(const Increment& inc, GpsTime t) {
  const NavState s0 = state_;
  const double dt = inc.dt_s;
  const Increment& p = have_prev_ ? prev_inc_ : inc;
  const bool prev_ok = have_prev_;
  // Midpoint of the step, extrapolated from the last two states (slowly varying terms only).
  const double lat_x = prev_ok ? 1.5 * s0.lat_rad - 0.5 * prev_state_.lat_rad : s0.lat_rad;
  const double h_x = prev_ok ? 1.5 * s0.h_m - 0.5 * prev_state_.h_m : s0.h_m;
  const Eigen::Vector3d v_x =
      prev_ok ? Eigen::Vector3d(1.5 * s0.v_n_mps - 0.5 * prev_state_.v_n_mps) : s0.v_n_mps;
  const Eigen::Vector3d w_ie = EarthRateN(lat_x), w_en = TransportRateN(lat_x, h_x, v_x);
  if (std::abs(lat_x - g_lat_rad_) > 1e-7 || std::abs(h_x - g_h_m_) > 0.01) {
    g_n_ = GravityN(lat_x, h_x);
    g_lat_rad_ = lat_x;
    g_h_m_ = h_x;
  }
  const Eigen::Vector3d& g = g_n_;

  // Velocity: specific force with the rotation and sculling corrections.
  const Eigen::Vector3d& dth = inc.dtheta_b_rad;
  const Eigen::Vector3d& dv = inc.dv_b_mps;
  Eigen::Vector3d dv_f_b = dv + 0.5 * dth.cross(dv);
  if (prev_ok) dv_f_b += (p.dtheta_b_rad.cross(dv) + p.dv_b_mps.cross(dth)) / 12.0;
  const Eigen::Vector3d zeta = (w_ie + w_en) * dt;
  const Eigen::Matrix3d R0 = s0.q_b_n.toRotationMatrix();
  const Eigen::Vector3d dv_f_n =
      (Eigen::Matrix3d::Identity() - 0.5 * rot::Skew(zeta)) * R0 * dv_f_b;
  const Eigen::Vector3d dv_g = (g - (2 * w_ie + w_en).cross(v_x)) * dt;
  NavState s1 = s0;
  s1.t = t;
  s1.v_n_mps = s0.v_n_mps + dv_f_n + dv_g;

  // Position: trapezoid velocity, radii at the mid latitude and height.
  const Eigen::Vector3d v_mid = 0.5 * (s0.v_n_mps + s1.v_n_mps);
  s1.h_m = s0.h_m - v_mid.z() * dt;
  const double h_mid = 0.5 * (s0.h_m + s1.h_m);
  EarthRadii r = Radii(s0.lat_rad);
  s1.lat_rad = s0.lat_rad + v_mid.x() / (r.M_m + h_mid) * dt;
  double lat_mid = 0.5 * (s0.lat_rad + s1.lat_rad);
  r = Radii(lat_mid);
  s1.lat_rad = s0.lat_rad + v_mid.x() / (r.M_m + h_mid) * dt;
  lat_mid = 0.5 * (s0.lat_rad + s1.lat_rad);
  s1.lon_rad = s0.lon_rad + v_mid.y() / ((r.N_m + h_mid) * std::cos(lat_mid)) * dt;

  // Attitude: the body turns by phi (coning-corrected), the n frame by zeta at the midpoint.
  Eigen::Vector3d phi = dth;
  if (prev_ok) phi += p.dtheta_b_rad.cross(dth) / 12.0;
  const Eigen::Vector3d zeta_mid =
      (EarthRateN(lat_mid) + TransportRateN(lat_mid, h_mid, v_mid)) * dt;
  s1.q_b_n = (QuatFromRotVec(-zeta_mid) * s0.q_b_n * QuatFromRotVec(phi)).normalized();

  prev_state_ = s0;
  state_ = s1;
  prev_inc_ = inc;
  have_prev_ = true;
}

}  // namespace dgkit::ins
