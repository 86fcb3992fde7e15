// Synthetic antenna trajectories for the dgsim GNSS tests (test-only, analytic): a static
// point, a straight line and a circle at 33 m/s, 300 m above the ground near Tainan, Taiwan,
// and a sharp turn with a steep bank.
#pragma once

#include "dgsim/gnss/models.hpp"
#include "dgsim/gnss/receiver.hpp"

#include <cmath>

namespace dgsim_test {

using dgkit::GpsTime;
using dgsim::gnss::AntennaState;
using dgsim::gnss::AntennaTrajectory;
using dgsim::gnss::Geodetic;

inline constexpr double kLat0 = 23.0 * M_PI / 180, kLon0 = 120.2 * M_PI / 180, kGroundH = 20.0;

// Local ENU frame at the origin (lat0, lon0, ground height).
inline Eigen::Vector3d OriginEcef() {
  const Geodetic g{kLat0, kLon0, kGroundH};
  return dgsim::gnss::GeodeticToEcef(g);
}
struct Enu {
  Eigen::Vector3d origin_e = OriginEcef();
  Eigen::Matrix3d R_e_enu = dgsim::gnss::EcefToEnuRotation(kLat0, kLon0);
  Eigen::Vector3d ToEcef(const Eigen::Vector3d& p_enu) const {
    return origin_e + R_e_enu.transpose() * p_enu;
  }
  Eigen::Vector3d DirToEcef(const Eigen::Vector3d& d_enu) const {
    return R_e_enu.transpose() * d_enu;
  }
};

inline AntennaTrajectory StaticPoint(const Eigen::Vector3d& r_e_m) {
  return [r_e_m](GpsTime) {
    AntennaState s;
    s.r_e_m = r_e_m;
    return s;
  };
}

// Level flight east at `speed` m/s, `height` m above the origin, through the origin at t0.
inline AntennaTrajectory Line(GpsTime t0, double speed = 33.0, double height = 300.0) {
  Enu f;
  return [f, t0, speed, height](GpsTime t) {
    const double dt = static_cast<double>(t - t0) * 1e-9;
    AntennaState s;
    s.r_e_m = f.ToEcef({speed * dt, 0, height});
    s.v_e_mps = f.DirToEcef({speed, 0, 0});
    s.up_e = f.DirToEcef({0, 0, 1});
    return s;
  };
}

// Counter-clockwise circle of radius `radius` around the origin, coordinated turn: the antenna
// boresight leans toward the centre by the bank angle atan(v^2 / (g R)).
inline AntennaTrajectory Circle(GpsTime t0, double radius = 600.0, double speed = 33.0,
                                double height = 300.0) {
  Enu f;
  return [f, t0, radius, speed, height](GpsTime t) {
    const double dt = static_cast<double>(t - t0) * 1e-9;
    const double w = speed / radius, a = w * dt;
    const double bank = std::atan(speed * speed / (9.80665 * radius));
    AntennaState s;
    s.r_e_m = f.ToEcef({radius * std::cos(a), radius * std::sin(a), height});
    s.v_e_mps = f.DirToEcef({-speed * std::sin(a), speed * std::cos(a), 0});
    Eigen::Vector3d inward(-std::cos(a), -std::sin(a), 0);
    s.up_e = f.DirToEcef(std::cos(bank) * Eigen::Vector3d(0, 0, 1) + std::sin(bank) * inward);
    return s;
  };
}

// Straight east until t_turn, then a 180-degree turn of radius `radius` to the north (bank
// atan(v^2/(gR)), rolled in and out over 1 s), then straight west.
inline AntennaTrajectory SharpTurn(GpsTime t0, double t_turn_s, double radius = 70.0,
                                   double speed = 33.0, double height = 300.0) {
  Enu f;
  return [f, t0, t_turn_s, radius, speed, height](GpsTime t) {
    const double dt = static_cast<double>(t - t0) * 1e-9;
    const double turn_s = M_PI * radius / speed;
    const double bank_max = std::atan(speed * speed / (9.80665 * radius));
    AntennaState s;
    const double x_turn = speed * t_turn_s;
    double bank = 0;
    Eigen::Vector3d inward(0, 0, 0);
    if (dt < t_turn_s) {
      s.r_e_m = f.ToEcef({speed * dt, 0, height});
      s.v_e_mps = f.DirToEcef({speed, 0, 0});
    } else if (dt < t_turn_s + turn_s) {
      const double a = (dt - t_turn_s) * speed / radius;  // 0..pi
      s.r_e_m = f.ToEcef({x_turn + radius * std::sin(a), radius - radius * std::cos(a), height});
      s.v_e_mps = f.DirToEcef({speed * std::cos(a), speed * std::sin(a), 0});
      inward = Eigen::Vector3d(-std::sin(a), std::cos(a), 0);
      const double ramp = std::min({1.0, (dt - t_turn_s) / 1.0, (t_turn_s + turn_s - dt) / 1.0});
      bank = bank_max * std::max(ramp, 0.0);
    } else {
      const double d = (dt - t_turn_s - turn_s) * speed;
      s.r_e_m = f.ToEcef({x_turn - d, 2 * radius, height});
      s.v_e_mps = f.DirToEcef({-speed, 0, 0});
    }
    s.up_e = f.DirToEcef(std::cos(bank) * Eigen::Vector3d(0, 0, 1) + std::sin(bank) * inward);
    return s;
  };
}

}  // namespace dgsim_test
