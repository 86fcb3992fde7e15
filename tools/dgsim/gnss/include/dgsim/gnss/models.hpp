// dgsim GNSS: the simulator's own physical models, written from IS-GPS-200 and the published
// models (no code shared with ground/gnss, design guide principle 4).
//   - WGS 84 geodesy: ECEF <-> geodetic, local ENU, azimuth/elevation
//   - LNAV satellite position, velocity and clock (IS-GPS-200 20.3.3.4.3, 20.3.3.3.3)
//   - Klobuchar ionosphere (IS-GPS-200 20.3.3.5.2.5), Saastamoinen troposphere with a standard
//     atmosphere and the Black & Eisner (1984) mapping function
//   - a deterministic normal generator: std::mt19937_64 + Box-Muller (no std::normal_distribution,
//     whose output is implementation-defined)
#pragma once

#include "dgsim/gnss/nav.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <random>

namespace dgsim::gnss {

inline constexpr double kGpsPi = 3.1415926535898;              // IS-GPS-200 value of pi
inline constexpr double kMuEarth = 3.986005e14;                // m^3/s^2 (IS-GPS-200)
inline constexpr double kOmegaEarthRadPerS = 7.2921151467e-5;  // rad/s (IS-GPS-200)
inline constexpr double kSpeedOfLight = 299792458.0;           // m/s
inline constexpr double kRelativisticF = -4.442807633e-10;     // s/m^(1/2) (IS-GPS-200)
inline constexpr double kL1Hz = 1575.42e6;
inline constexpr double kL1WavelengthM = kSpeedOfLight / kL1Hz;
inline constexpr double kWgs84A = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;

struct Geodetic {
  double lat_rad = 0, lon_rad = 0, h_m = 0;  // WGS 84 ellipsoidal
};
Geodetic EcefToGeodetic(const Eigen::Vector3d& r_e_m);
Eigen::Vector3d GeodeticToEcef(const Geodetic& g);
// Rows are the east, north, up unit vectors at (lat, lon): v_enu = R * v_ecef.
Eigen::Matrix3d EcefToEnuRotation(double lat_rad, double lon_rad);

struct AzEl {
  double az_rad = 0, el_rad = 0;
};
AzEl AzimuthElevation(const Geodetic& receiver, const Eigen::Vector3d& los_unit_e);

// Satellite state from the broadcast ephemeris at GPS time t (ECEF at t, WGS 84).
struct SatState {
  Eigen::Vector3d r_e_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_e_mps = Eigen::Vector3d::Zero();
  double clock_s = 0;     // af0 + af1 dt + af2 dt^2 + relativistic term (no TGD)
  double clock_rate = 0;  // d(clock_s)/dt, s/s
  double eccentric_anomaly_rad = 0;
};
SatState EvalLnav(const LnavEphemeris& eph, GpsTime t);

// Klobuchar L1 ionospheric group delay in metres for a receiver at `rx` and a satellite at
// (az, el), at GPS time t. Uses the eight broadcast coefficients of the header.
double KlobucharDelayM(const NavHeader& header, const Geodetic& rx, const AzEl& azel, GpsTime t);

// Saastamoinen zenith delays (hydrostatic + wet) from a standard atmosphere at height h
// (ellipsoidal height used as height above sea level; 1013.25 hPa, 15 C at sea level, lapse
// rate 6.5 K/km, the given relative humidity at every height), mapped with Black & Eisner's
// 1.001/sqrt(0.002001 + sin^2 el). Returns the slant delay in metres (0 for el <= 0).
double TroposphereDelayM(const Geodetic& rx, double el_rad, double relative_humidity = 0.7);

// Deterministic pseudo-random numbers: identical sequences on every platform for a given seed.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // Uniform in (0, 1): 53 random bits, never 0.
  double Uniform();
  // Standard normal by Box-Muller (both values of a pair are used).
  double Normal();
  uint64_t Bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

// Seed of an independent stream for (seed, a, b, c): SplitMix64 mixing, so streams of different
// satellites, receivers and purposes never overlap and adding one does not move the others.
uint64_t StreamSeed(uint64_t seed, uint64_t a, uint64_t b = 0, uint64_t c = 0);

}  // namespace dgsim::gnss
