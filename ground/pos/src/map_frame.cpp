// The mapping frame m (docs/pos.md, "The mapping frame").
#include "dgkit/pos/map_frame.hpp"
#include "dgkit/common/one_line.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "dgkit/common/rotation.hpp"

namespace dgkit::pos {

MapFrame::MapFrame(const Geodetic& origin)
    : origin_(origin),
      r_e_origin_m_(FromGeodetic(origin)),
      R_e_m_(rot::REnuToEFromLatLon(origin.lat_rad, origin.lon_rad).transpose()) {}

Eigen::Vector3d MapFrame::ToMap(const Eigen::Vector3d& r_e_m) const {
  return R_e_m_ * (r_e_m - r_e_origin_m_);
}

Eigen::Vector3d MapFrame::ToEcef(const Eigen::Vector3d& r_m_m) const {
  return r_e_origin_m_ + R_e_m_.transpose() * r_m_m;
}

Eigen::Matrix3d MapFrame::R_n_m(const Eigen::Vector3d& r_e_m) const {
  const Geodetic g = ToGeodetic(r_e_m);
  return R_e_m_ * rot::RneFromLatLon(g.lat_rad, g.lon_rad);
}

Eigen::Matrix3d MapFrame::R_b_m(const PosSample& s) const {
  return R_n_m(s.r_e_m) * s.q_b_n.toRotationMatrix();
}

namespace {

Status CheckOrigin(double lat_deg, double lon_deg, double h_m, const std::string& where) {
  if (!std::isfinite(lat_deg) || std::fabs(lat_deg) > 90.0)
    return Status::Error(where + ": latitude " + std::to_string(lat_deg) +
                         " not in [-90, 90] degrees");
  if (!std::isfinite(lon_deg) || std::fabs(lon_deg) > 360.0)
    return Status::Error(where + ": longitude " + std::to_string(lon_deg) +
                         " not in [-360, 360] degrees");
  if (!std::isfinite(h_m) || std::fabs(h_m) > 1e5)
    return Status::Error(where + ": height " + std::to_string(h_m) + " not within ±100 km");
  return Status::Ok();
}

MapFrame FromDegrees(double lat_deg, double lon_deg, double h_m) {
  return MapFrame(Geodetic{rot::DegToRad(lat_deg), rot::DegToRad(lon_deg), h_m});
}

}  // namespace

Result<MapFrame> ParseMapOrigin(const std::string& text) {
  double v[3];
  std::stringstream ss(text);
  std::string part;
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n == 3) return Status::Error("origin '" + text + "': expected LAT,LON,H (3 numbers)");
    char* end = nullptr;
    v[n] = std::strtod(part.c_str(), &end);
    if (part.empty() || end == part.c_str() || *end != '\0')
      return Status::Error("origin '" + text + "': '" + part + "' is not a number");
    ++n;
  }
  if (n != 3) return Status::Error("origin '" + text + "': expected LAT,LON,H (3 numbers)");
  if (Status st = CheckOrigin(v[0], v[1], v[2], "origin '" + text + "'"); !st.ok()) return st;
  return FromDegrees(v[0], v[1], v[2]);
}

Result<MapFrame> ReadMapFrame(const std::string& path) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    return Status::Error(path + ":" + std::to_string(e.source().begin.line) + ": " +
                         OneLine(e.description()));
  }
  double v[3];
  const char* keys[3] = {"origin_lat_deg", "origin_lon_deg", "origin_h_m"};
  for (int i = 0; i < 3; ++i) {
    const toml::node* n = tbl.get(keys[i]);
    if (!n) return Status::Error(path + ": key '" + keys[i] + "' missing");
    auto d = n->value<double>();
    if (!d || !std::isfinite(*d))
      return Status::Error(path + ":" + std::to_string(n->source().begin.line) + ": key '" +
                           keys[i] + "': expected a finite number");
    v[i] = *d;
  }
  if (Status st = CheckOrigin(v[0], v[1], v[2], path); !st.ok()) return st;
  return FromDegrees(v[0], v[1], v[2]);
}

Status WriteMapFrame(const std::string& path, const MapFrame& frame) {
  std::ofstream out(path);
  if (!out) return Status::Error(path + ": cannot write");
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "# The mapping frame m: local ENU at this origin (WGS84, ellipsoidal height).\n"
                "origin_lat_deg = %.12f\norigin_lon_deg = %.12f\norigin_h_m = %.4f\n",
                rot::RadToDeg(frame.origin().lat_rad), rot::RadToDeg(frame.origin().lon_rad),
                frame.origin().h_m);
  out << buf;
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

}  // namespace dgkit::pos
