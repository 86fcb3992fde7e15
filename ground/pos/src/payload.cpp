// The payload file (docs/pos.md).
#include "dgkit/pos/payload.hpp"
#include "dgkit/common/one_line.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>

#include <toml++/toml.h>
#include <Eigen/LU>

namespace dgkit::pos {

namespace {

std::string Where(const std::string& path, const toml::source_region& src) {
  return path + ":" + std::to_string(src.begin.line);
}

struct Reader {
  std::string path;
  std::string error;
  bool Fail(const toml::node& n, const std::string& key, const std::string& why) {
    if (error.empty()) error = Where(path, n.source()) + ": key '" + key + "': " + why;
    return false;
  }
  bool Num(const toml::node& n, const std::string& key, double* v) {
    if (auto d = n.value<double>()) {
      if (!std::isfinite(*d)) return Fail(n, key, "not a finite number");
      *v = *d;
      return true;
    }
    return Fail(n, key, "expected a number");
  }
  bool NonNeg(const toml::node& n, const std::string& key, double* v) {
    if (!Num(n, key, v)) return false;
    if (*v < 0) return Fail(n, key, "must not be negative");
    return true;
  }
  bool Str(const toml::node& n, const std::string& key, std::string* v) {
    if (auto s = n.value<std::string>()) {
      *v = *s;
      return true;
    }
    return Fail(n, key, "expected a string");
  }
  bool Vec3(const toml::node& n, const std::string& key, Eigen::Vector3d* v) {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) return Fail(n, key, "expected an array of 3 numbers");
    for (int i = 0; i < 3; ++i)
      if (!Num(*a->get(i), key, &(*v)[i])) return false;
    return true;
  }
  bool Mat3(const toml::node& n, const std::string& key, Eigen::Matrix3d* m) {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) return Fail(n, key, "expected 3 rows of 3 numbers");
    for (int r = 0; r < 3; ++r) {
      Eigen::Vector3d row;
      if (!Vec3(*a->get(r), key, &row)) return false;
      m->row(r) = row.transpose();
    }
    const double orth = (*m * m->transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (orth > 1e-6 || std::abs(m->determinant() - 1) > 1e-6)
      return Fail(n, key, "not a rotation matrix (orthonormal, determinant +1)");
    return true;
  }
  bool Imu(const toml::table& t, PayloadImu* imu, const std::string& prefix) {
    for (auto&& [k, value] : t) {
      const toml::node& node = value;  // clang 14 cannot capture a structured binding
      const std::string key = std::string(k.str());
      const std::string full = prefix + key;
      double v = 0;
      auto opt = [&](std::optional<double>* o) {
        if (!NonNeg(node, full, &v)) return false;
        *o = v;
        return true;
      };
      bool ok = true;
      if (key == "model")
        ok = Str(node, full, &imu->model);
      else if (key == "preset")
        ok = Str(node, full, &imu->preset);
      else if (key == "rate_hz")
        ok = NonNeg(node, full, &imu->rate_hz);
      else if (key == "R_sens_b")
        ok = Mat3(node, full, &imu->R_sens_b);
      else if (key == "gyro_arw_deg_rthr")
        ok = opt(&imu->gyro_arw_deg_rthr);
      else if (key == "gyro_bias_instability_dph")
        ok = opt(&imu->gyro_bias_instability_dph);
      else if (key == "gyro_turn_on_bias_dps")
        ok = opt(&imu->gyro_turn_on_bias_dps);
      else if (key == "gyro_scale_factor_ppm")
        ok = opt(&imu->gyro_scale_factor_ppm);
      else if (key == "accel_vrw_mg_rthr")
        ok = opt(&imu->accel_vrw_mg_rthr);
      else if (key == "accel_bias_instability_mg")
        ok = opt(&imu->accel_bias_instability_mg);
      else if (key == "accel_turn_on_bias_mg")
        ok = opt(&imu->accel_turn_on_bias_mg);
      else if (key == "accel_scale_factor_ppm")
        ok = opt(&imu->accel_scale_factor_ppm);
      else if (key == "bias_tau_s")
        ok = opt(&imu->bias_tau_s);
      else
        ok = Fail(node, full, "unknown key");
      if (!ok) return false;
    }
    return true;
  }
};

}  // namespace

Result<Payload> ReadPayload(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    return Status::Error(path + ":" + std::to_string(e.source().begin.line) +
                         ": parse error: " + OneLine(e.description()));
  }
  Payload p;
  p.path = path;
  Reader r{path, {}};
  bool have_imu = false, have_ant = false;
  for (auto&& [k, node] : root) {
    const std::string key(k.str());
    bool ok = true;
    if (key == "format") {
      std::string f;
      ok = r.Str(node, key, &f) &&
           (f == "dgkit-payload" || r.Fail(node, key, "expected \"dgkit-payload\""));
    } else if (key == "version") {
      auto v = node.value<int64_t>();
      ok = (v && *v == 1) || r.Fail(node, key, "this dgkit reads payload version 1");
    } else if (key == "name") {
      ok = r.Str(node, key, &p.name);
    } else if (key == "imu") {
      const toml::table* t = node.as_table();
      ok = (t && r.Imu(*t, &p.imu, "imu.")) || (!t && r.Fail(node, key, "expected a table"));
      have_imu = ok;
    } else if (key == "gnss") {
      const toml::table* t = node.as_table();
      if (!t) {
        ok = r.Fail(node, key, "expected a table");
      } else {
        for (auto&& [k2, n2] : *t) {
          const std::string k2s(k2.str()), full = "gnss." + k2s;
          if (k2s == "r_b_ant_m")
            ok = r.Vec3(n2, full, &p.r_b_ant_m), have_ant = ok;
          else if (k2s == "r_b_ant_sigma_m")
            ok = r.NonNeg(n2, full, &p.r_b_ant_sigma_m);
          else if (k2s == "estimate_lever_arm") {
            auto b = n2.value<bool>();
            ok = b ? (p.estimate_lever_arm = *b, true) : r.Fail(n2, full, "expected true or false");
          } else
            ok = r.Fail(n2, full, "unknown key");
          if (!ok) break;
        }
      }
    } else if (key == "camera") {
      const toml::table* t = node.as_table();
      p.camera.present = true;
      if (!t) {
        ok = r.Fail(node, key, "expected a table");
      } else {
        for (auto&& [k2, n2] : *t) {
          const std::string k2s(k2.str()), full = "camera." + k2s;
          if (k2s == "mount") {
            ok = r.Str(n2, full, &p.camera.mount) &&
                 (p.camera.mount == "nadir" || r.Fail(n2, full, "only \"nadir\" is known"));
          } else if (k2s == "r_b_cam_m")
            ok = r.Vec3(n2, full, &p.camera.r_b_cam_m);
          else if (k2s == "r_b_cam_sigma_m")
            ok = r.NonNeg(n2, full, &p.camera.r_b_cam_sigma_m);
          else if (k2s == "boresight_deg")
            ok = r.Vec3(n2, full, &p.camera.boresight_deg);
          else if (k2s == "boresight_sigma_deg")
            ok = r.NonNeg(n2, full, &p.camera.boresight_sigma_deg);
          else if (k2s == "file")
            ok = r.Str(n2, full, &p.camera.file);
          else
            ok = r.Fail(n2, full, "unknown key");
          if (!ok) break;
        }
      }
    } else {
      ok = r.Fail(node, key, "unknown key");
    }
    if (!ok) return Status::Error(r.error);
  }
  if (!have_imu) return Status::Error(path + ":1: key 'imu': missing (the [imu] table)");
  if (!have_ant)
    return Status::Error(path + ":1: key 'gnss.r_b_ant_m': missing (the antenna lever arm)");
  return p;
}

Result<PayloadImu> ReadImuTable(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    return Status::Error(path + ":" + std::to_string(e.source().begin.line) +
                         ": parse error: " + OneLine(e.description()));
  }
  Reader r{path, {}};
  PayloadImu imu;
  const toml::table* t = root["imu"].as_table();
  if (!t) return Status::Error(path + ":1: key 'imu': missing (the [imu] table)");
  if (!r.Imu(*t, &imu, "imu.")) return Status::Error(r.error);
  return imu;
}

std::string FormatPayload(const Payload& p) {
  std::ostringstream o;
  auto v3 = [](const Eigen::Vector3d& v) {
    char b[128];
    std::snprintf(b, sizeof b, "[%.6g, %.6g, %.6g]", v.x(), v.y(), v.z());
    return std::string(b);
  };
  o << "format = \"dgkit-payload\"\nversion = 1\nname = \"" << p.name << "\"\n\n[imu]\n";
  o << "model = \"" << p.imu.model << "\"\n";
  if (!p.imu.preset.empty()) o << "preset = \"" << p.imu.preset << "\"\n";
  if (p.imu.rate_hz > 0) o << "rate_hz = " << p.imu.rate_hz << "\n";
  const Eigen::Matrix3d& R = p.imu.R_sens_b;
  o << "R_sens_b = [" << v3(R.row(0)) << ", " << v3(R.row(1)) << ", " << v3(R.row(2)) << "]\n";
  o << "\n[gnss]\nr_b_ant_m = " << v3(p.r_b_ant_m) << "\nr_b_ant_sigma_m = " << p.r_b_ant_sigma_m
    << "\nestimate_lever_arm = " << (p.estimate_lever_arm ? "true" : "false") << "\n";
  if (p.camera.present) {
    o << "\n[camera]\nmount = \"" << p.camera.mount << "\"\nr_b_cam_m = " << v3(p.camera.r_b_cam_m)
      << "\nr_b_cam_sigma_m = " << p.camera.r_b_cam_sigma_m
      << "\nboresight_deg = " << v3(p.camera.boresight_deg)
      << "\nboresight_sigma_deg = " << p.camera.boresight_sigma_deg << "\n";
    if (!p.camera.file.empty()) o << "file = \"" << p.camera.file << "\"\n";
  }
  return o.str();
}

}  // namespace dgkit::pos
