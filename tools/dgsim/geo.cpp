// dgsim rotations and Earth frames.
#include "geo.hpp"

#include <algorithm>
#include <cmath>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/NormalGravity.hpp>

namespace dgsim {

Eigen::Matrix3d Rx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
Eigen::Matrix3d Ry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
Eigen::Matrix3d Rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
Eigen::Matrix3d RbnFromRpy(double roll, double pitch, double yaw) {
  return Rz(yaw) * Ry(pitch) * Rx(roll);
}
Eigen::Vector3d RpyFromRbn(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}
Eigen::Matrix3d MatrixFromOpk(double omega, double phi, double kappa) {
  return Rx(omega) * Ry(phi) * Rz(kappa);
}
Eigen::Vector3d OpkFromMatrix(const Eigen::Matrix3d& R) {
  return {std::atan2(-R(1, 2), R(2, 2)), std::asin(std::clamp(R(0, 2), -1.0, 1.0)),
          std::atan2(-R(0, 1), R(0, 0))};
}
Eigen::Matrix3d NadirMountRcb() {
  Eigen::Matrix3d R;
  R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return R;
}
Eigen::Matrix3d NedToEnu() {
  Eigen::Matrix3d R;
  R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return R;
}

EarthFrames::EarthFrames(double lat_deg, double lon_deg, double h_m) {
  r_e_origin_ = EcefFromGeodetic({lat_deg * kDeg, lon_deg * kDeg, h_m});
  R_m_e_ = RneFromLatLon(lat_deg * kDeg, lon_deg * kDeg) * NedToEnu().transpose();
}

Geodetic EarthFrames::GeodeticFromEcef(const Eigen::Vector3d& r) {
  double lat, lon, h;
  GeographicLib::Geocentric::WGS84().Reverse(r.x(), r.y(), r.z(), lat, lon, h);
  return {lat * kDeg, lon * kDeg, h};
}
Eigen::Vector3d EarthFrames::EcefFromGeodetic(const Geodetic& g) {
  double x, y, z;
  GeographicLib::Geocentric::WGS84().Forward(g.lat_rad / kDeg, g.lon_rad / kDeg, g.h_m, x, y, z);
  return {x, y, z};
}
Eigen::Matrix3d EarthFrames::RneFromLatLon(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d R;  // columns: north, east, down in e
  R << -sl * co, -so, -cl * co, -sl * so, co, -cl * so, cl, 0, -sl;
  return R;
}
Eigen::Vector3d EarthFrames::NormalGravityEcef(const Eigen::Vector3d& r) {
  double gx, gy, gz;
  GeographicLib::NormalGravity::WGS84().U(r.x(), r.y(), r.z(), gx, gy, gz);
  return {gx, gy, gz};
}
double EarthFrames::EarthRate() {
  return GeographicLib::NormalGravity::WGS84().AngularVelocity();
}

}  // namespace dgsim
