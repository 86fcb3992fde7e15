// The calibration file (docs/calib.md §1).
#include "dgkit/calib/calibration_file.hpp"
#include "dgkit/common/one_line.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <toml++/toml.h>
#include <Eigen/Eigenvalues>

namespace dgkit::calib {

namespace {

std::string Where(const std::string& path, const toml::node& n) {
  return path + ":" + std::to_string(n.source().begin.line);
}

struct Reader {
  const std::string& path;
  const toml::table& tbl;
  Status error = Status::Ok();

  const toml::node* Need(const char* key) {
    const toml::node* n = tbl.get(key);
    if (!n && error.ok()) error = Status::Error(path + ": key '" + std::string(key) + "' missing");
    return n;
  }
  bool Num(const toml::node& n, const std::string& key, double* v) {
    auto d = n.value<double>();
    if (!d || !std::isfinite(*d)) {
      if (error.ok())
        error = Status::Error(Where(path, n) + ": key '" + key + "': expected a finite number");
      return false;
    }
    *v = *d;
    return true;
  }
  bool Array(const char* key, int count, double* v) {
    const toml::node* n = Need(key);
    if (!n) return false;
    const toml::array* a = n->as_array();
    if (!a || static_cast<int>(a->size()) != count) {
      if (error.ok())
        error = Status::Error(Where(path, *n) + ": key '" + key + "': expected an array of " +
                              std::to_string(count) + " numbers");
      return false;
    }
    for (int i = 0; i < count; ++i)
      if (!Num(*a->get(i), key, &v[i])) return false;
    return true;
  }
};

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

Result<SystemCalibration> ReadCalibration(const std::string& path) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    return Status::Error(path + ":" + std::to_string(e.source().begin.line) + ": " +
                         OneLine(e.description()));
  }
  Reader r{path, tbl};
  SystemCalibration cal;
  auto text = [&](const char* key, std::string* v, bool required) {
    const toml::node* n = tbl.get(key);
    if (!n) {
      if (required && r.error.ok())
        r.error = Status::Error(path + ": key '" + std::string(key) + "' missing");
      return;
    }
    if (auto s = n->value<std::string>()) {
      *v = *s;
    } else if (r.error.ok()) {
      r.error = Status::Error(Where(path, *n) + ": key '" + key + "': expected a string");
    }
  };
  text("method", &cal.method, true);
  text("flight", &cal.flight, false);
  text("mount", &cal.mount, false);
  if (r.error.ok() && cal.mount != "nadir")
    return Status::Error(path + ": key 'mount': '" + cal.mount + "' is not a known mount (nadir)");
  double lever[3], bore[3], cov[49];
  r.Array("r_b_cam_m", 3, lever);
  r.Array("boresight_deg", 3, bore);
  if (const toml::node* n = r.Need("dt_s")) r.Num(*n, "dt_s", &cal.dt_s);
  if (const toml::node* n = tbl.get("dt_estimated")) {
    if (auto b = n->value<bool>()) {
      cal.dt_estimated = *b;
    } else if (r.error.ok()) {
      r.error = Status::Error(Where(path, *n) + ": key 'dt_estimated': expected true or false");
    }
  }
  if (const toml::node* n = tbl.get("images_used")) {
    if (auto i = n->value<int64_t>(); i && *i >= 0) {
      cal.images_used = static_cast<int>(*i);
    } else if (r.error.ok()) {
      r.error = Status::Error(Where(path, *n) + ": key 'images_used': expected a count");
    }
  }
  r.Array("covariance", 49, cov);
  if (!r.error.ok()) return r.error;
  cal.r_b_cam_m = Eigen::Vector3d(lever[0], lever[1], lever[2]);
  cal.boresight = {rot::DegToRad(bore[0]), rot::DegToRad(bore[1]), rot::DegToRad(bore[2])};
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) cal.covariance(i, j) = cov[7 * i + j];
  const double scale = std::max(1e-30, cal.covariance.cwiseAbs().maxCoeff());
  if ((cal.covariance - cal.covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    return Status::Error(Where(path, *tbl.get("covariance")) + ": key 'covariance': not symmetric");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 7, 7>> es(cal.covariance);
  if (es.eigenvalues().minCoeff() < -1e-9 * scale)
    return Status::Error(Where(path, *tbl.get("covariance")) +
                         ": key 'covariance': not positive semi-definite");
  return cal;
}

Status WriteCalibration(const std::string& path, const SystemCalibration& cal) {
  std::ofstream out(path);
  if (!out) return Status::Error(path + ": cannot write");
  out << "# dgkit system calibration (docs/calib.md §1): R_c_b = R_mount · R_bore,\n"
         "# R_bore = Rx(ω)·Ry(φ)·Rz(κ); t_exposure = t_trigger + dt_s.\n";
  out << "method = \"" << cal.method << "\"\n";
  std::string flight;
  for (char c : cal.flight) {
    if (c == '"' || c == '\\') flight += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) flight += c;
  }
  out << "flight = \"" << flight << "\"\n";
  out << "images_used = " << cal.images_used << "\n";
  out << "mount = \"" << cal.mount << "\"\n";
  out << "r_b_cam_m = [" << Num(cal.r_b_cam_m.x()) << ", " << Num(cal.r_b_cam_m.y()) << ", "
      << Num(cal.r_b_cam_m.z()) << "]\n";
  out << "boresight_deg = [" << Num(rot::RadToDeg(cal.boresight.omega_rad)) << ", "
      << Num(rot::RadToDeg(cal.boresight.phi_rad)) << ", "
      << Num(rot::RadToDeg(cal.boresight.kappa_rad)) << "]\n";
  out << "dt_s = " << Num(cal.dt_s) << "\n";
  out << "dt_estimated = " << (cal.dt_estimated ? "true" : "false") << "\n";
  out << "# Standard deviations (from the covariance), for reading:\n";
  const auto sd = cal.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  out << "sd_r_b_cam_m = [" << Num(sd[0]) << ", " << Num(sd[1]) << ", " << Num(sd[2]) << "]\n";
  out << "sd_boresight_deg = [" << Num(rot::RadToDeg(sd[3])) << ", " << Num(rot::RadToDeg(sd[4]))
      << ", " << Num(rot::RadToDeg(sd[5])) << "]\n";
  out << "sd_dt_s = " << Num(sd[6]) << "\n";
  out << "# 7 x 7, row-major, order [r_b_cam x y z (m), boresight omega phi kappa (rad), dt (s)]\n";
  out << "covariance = [\n";
  for (int i = 0; i < 7; ++i) {
    out << "  ";
    for (int j = 0; j < 7; ++j) out << Num(cal.covariance(i, j)) << (i == 6 && j == 6 ? "" : ", ");
    out << "\n";
  }
  out << "]\n";
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

}  // namespace dgkit::calib
