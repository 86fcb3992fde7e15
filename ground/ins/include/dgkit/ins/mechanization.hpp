// Strapdown mechanization in the local-level NED frame (docs/ins.md, "Mechanization"): attitude,
// velocity and position from angle and velocity increments, with the two-sample (previous-sample)
// coning and sculling corrections, Earth rate, transport rate and WGS84 normal gravity with
// height (GeographicLib::NormalGravity). The INS state is the IMU centre.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dgkit/common/time.hpp"

namespace dgkit::ins {

inline constexpr double kOmegaIe_rps = 7.292115e-5;  // WGS84 Earth rate

struct NavState {
  GpsTime t;
  double lat_rad = 0, lon_rad = 0, h_m = 0;           // geodetic (WGS84), ellipsoidal height
  Eigen::Vector3d v_n_mps = Eigen::Vector3d::Zero();  // NED
  Eigen::Quaterniond q_b_n = Eigen::Quaterniond::Identity();
};

// Radii of curvature (meridian M, prime vertical N) at a latitude.
struct EarthRadii {
  double M_m = 0, N_m = 0;
};
EarthRadii Radii(double lat_rad);
Eigen::Vector3d EarthRateN(double lat_rad);  // w_ie_n
Eigen::Vector3d TransportRateN(double lat_rad, double h_m,
                               const Eigen::Vector3d& v_n_mps);  // w_en_n
Eigen::Vector3d GravityN(double lat_rad, double h_m);  // normal gravity (incl. centrifugal), NED

// One increment pair over (t_{k-1}, t_k]; the previous pair feeds the coning and sculling terms.
struct Increment {
  double dt_s = 0;
  Eigen::Vector3d dtheta_b_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d dv_b_mps = Eigen::Vector3d::Zero();
};

// The strapdown integrator: holds the state and the previous increment (and the previous state
// for the midpoint extrapolation of the slowly varying terms).
class Mechanizer {
 public:
  void Reset(const NavState& s);
  // Advances by one increment ending at time t.
  void Step(const Increment& inc, GpsTime t);
  const NavState& state() const { return state_; }
  NavState& mutable_state() { return state_; }

 private:
  NavState state_, prev_state_;
  Increment prev_inc_;
  bool have_prev_ = false;
  // Normal gravity, recomputed when the latitude moves by 1e-7 rad (0.6 m: < 5e-9 m/s²) or the
  // height by 1 cm (3e-8 m/s²) — GeographicLib's evaluation was 10 % of an hour's forward pass.
  double g_lat_rad_ = 1e9, g_h_m_ = 1e9;
  Eigen::Vector3d g_n_ = Eigen::Vector3d::Zero();
};

}  // namespace dgkit::ins
