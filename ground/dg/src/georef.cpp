// Direct georeferencing, eq. 7, with first-order covariance propagation (docs/dg.md §1).
#include "dgkit/dg/georef.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

namespace dgkit::dg {

namespace {

using Vec13 = Eigen::Matrix<double, kNumErrorStates, 1>;

int64_t SecondsToNs(double s) {
  return static_cast<int64_t>(std::llround(s * 1e9));
}

Eigen::Matrix3d ExpSo3(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

Eigen::Vector3d LogSo3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// The pieces of eq. 7 at one instant.
struct Pose {
  Eigen::Vector3d r_m_m;
  Eigen::Matrix3d R_b_m, R_n_m;
  pos::PosSample sample;
};

Result<Pose> PoseAt(const pos::Trajectory& traj, const pos::MapFrame& frame, GpsTime t) {
  auto s = pos::Interpolate(traj, t);
  if (!s.ok()) return s.status();
  Pose p;
  p.sample = s.value();
  p.r_m_m = frame.ToMap(p.sample.r_e_m);
  p.R_n_m = frame.R_n_m(p.sample.r_e_m);
  p.R_b_m = frame.R_b_m(p.sample);
  return p;
}

bool Finite(const Eigen::MatrixXd& m) {
  return m.allFinite();
}

}  // namespace

Eigen::Matrix3d OpkLeftJacobian(const rot::OmegaPhiKappa& opk) {
  Eigen::Matrix3d E;
  const Eigen::Matrix3d Rx = rot::Rx(opk.omega_rad);
  E.col(0) = Eigen::Vector3d::UnitX();
  E.col(1) = Rx * Eigen::Vector3d::UnitY();
  E.col(2) = Rx * rot::Ry(opk.phi_rad) * Eigen::Vector3d::UnitZ();
  return E;
}

calib::SystemCalibration CalibrationFromPayload(const pos::Payload& payload, double dt_s,
                                                double sd_dt_s) {
  calib::SystemCalibration c;
  c.method = "nominal";
  c.flight = payload.path;
  c.mount = payload.camera.mount;
  c.r_b_cam_m = payload.camera.r_b_cam_m;
  c.boresight = {rot::DegToRad(payload.camera.boresight_deg.x()),
                 rot::DegToRad(payload.camera.boresight_deg.y()),
                 rot::DegToRad(payload.camera.boresight_deg.z())};
  c.dt_s = dt_s;
  c.dt_estimated = false;
  const double sr = payload.camera.r_b_cam_sigma_m;
  const double sb = rot::DegToRad(payload.camera.boresight_sigma_deg);
  for (int k = 0; k < 3; ++k) {
    c.covariance(k, k) = sr * sr;
    c.covariance(3 + k, 3 + k) = sb * sb;
  }
  c.covariance(6, 6) = sd_dt_s * sd_dt_s;
  return c;
}

Result<photo::Eop> EopAt(const pos::Trajectory& traj, const pos::MapFrame& frame,
                         const calib::SystemCalibration& cal, GpsTime t_trigger, const Vec13& dx) {
  const GpsTime t_e = t_trigger + SecondsToNs(cal.dt_s + dx[12]);
  auto p = PoseAt(traj, frame, t_e);
  if (!p.ok()) return p.status();
  const Eigen::Matrix3d R_b_m =
      p->R_n_m * ExpSo3(dx.segment<3>(3)) * p->R_n_m.transpose() * p->R_b_m;
  const Eigen::Vector3d r_m = p->r_m_m + p->R_n_m * dx.segment<3>(0);
  const Eigen::Vector3d r_b_cam = cal.r_b_cam_m + dx.segment<3>(6);
  const rot::OmegaPhiKappa bore{cal.boresight.omega_rad + dx[9], cal.boresight.phi_rad + dx[10],
                                cal.boresight.kappa_rad + dx[11]};
  photo::Eop e;
  e.C_m = r_m + R_b_m * r_b_cam;
  e.opk = rot::OpkFromMatrix(R_b_m * rot::NadirMountRcb() * rot::MatrixFromOpk(bore));
  return e;
}

Result<GeorefResult> Georeference(const pos::Trajectory& traj, const pos::MapFrame& frame,
                                  const calib::SystemCalibration& cal,
                                  const std::vector<calib::ImageEvent>& events) {
  if (cal.mount != "nadir")
    return Status::Error("calibration: unknown mount '" + cal.mount + "' (only nadir)");
  if (!Finite(cal.covariance) || !cal.r_b_cam_m.allFinite() || !std::isfinite(cal.dt_s))
    return Status::Error("calibration: values are not finite");
  if (traj.samples.size() < 2) return Status::Error(traj.source + ": fewer than 2 POS samples");
  GeorefResult out;
  out.calibration = cal;
  const Eigen::Matrix3d R_c_b = cal.R_c_b();
  const Eigen::Matrix3d R_bore = cal.R_bore();
  const GpsTime t_first = traj.samples.front().t, t_last = traj.samples.back().t;
  const int64_t h_ns = 5'000'000;  // 5 ms either side for the angular rate
  for (const auto& ev : events) {
    const GpsTime t_e = ev.t_trigger + SecondsToNs(cal.dt_s);
    auto p = PoseAt(traj, frame, t_e);
    if (!p.ok()) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "exposure time %.6f s (trigger %.6f s + dt %.6f s) outside the POS "
                    "[%.3f, %.3f] s",
                    t_e.seconds(), ev.t_trigger.seconds(), cal.dt_s, t_first.seconds(),
                    t_last.seconds());
      out.left_out.push_back({ev.image_id, buf});
      continue;
    }
    DgEop d;
    d.t_trigger = ev.t_trigger;
    d.t_exposure = t_e;
    const Eigen::Matrix3d& R_b_m = p->R_b_m;
    const Eigen::Matrix3d& R_n_m = p->R_n_m;
    const Eigen::Matrix3d R_c_m = R_b_m * R_c_b;
    const Eigen::Vector3d a_m = R_b_m * cal.r_b_cam_m;
    d.eop.image_id = ev.image_id;
    d.eop.C_m = p->r_m_m + a_m;
    d.eop.opk = rot::OpkFromMatrix(R_c_m);

    // Velocity and angular rate (of b w.r.t. the Earth-fixed m) at t_e: v_m = R_n_m·v_n; the rate
    // from the interpolated attitude 5 ms either side (one-sided at the ends of the POS).
    d.v_m_mps = R_n_m * p->sample.v_n_mps;
    const GpsTime ta = std::max(t_first, t_e - h_ns), tb = std::min(t_last, t_e + h_ns);
    if (tb > ta) {
      auto pa = PoseAt(traj, frame, ta), pb = PoseAt(traj, frame, tb);
      if (pa.ok() && pb.ok())
        d.w_mb_m_rps = LogSo3(pb->R_b_m * pa->R_b_m.transpose()) / ((tb - ta) * 1e-9);
    }

    // Jacobian: psi (left rotation error of R_c_m in m) and dC, then d(ω φ κ) = E⁻¹·psi.
    Eigen::Matrix<double, 3, kNumErrorStates> Jpsi =
        Eigen::Matrix<double, 3, kNumErrorStates>::Zero();
    Eigen::Matrix<double, 3, kNumErrorStates> JC =
        Eigen::Matrix<double, 3, kNumErrorStates>::Zero();
    JC.block<3, 3>(0, 0) = R_n_m;    // POS position (NED at t_e)
    Jpsi.block<3, 3>(0, 3) = R_n_m;  // POS attitude phi_n
    JC.block<3, 3>(0, 3) = -rot::Skew(a_m) * R_n_m;
    JC.block<3, 3>(0, 6) = R_b_m;  // lever arm
    Eigen::Matrix3d Er;            // boresight, right Jacobian of Rx·Ry·Rz
    Er.col(0) = rot::Rz(cal.boresight.kappa_rad).transpose() *
                rot::Ry(cal.boresight.phi_rad).transpose() * Eigen::Vector3d::UnitX();
    Er.col(1) = rot::Rz(cal.boresight.kappa_rad).transpose() * Eigen::Vector3d::UnitY();
    Er.col(2) = Eigen::Vector3d::UnitZ();
    (void)R_bore;
    Jpsi.block<3, 3>(0, 9) = R_c_m * Er;
    Jpsi.col(12) = d.w_mb_m_rps;  // Δt
    JC.col(12) = d.v_m_mps + d.w_mb_m_rps.cross(a_m);
    d.J.topRows<3>() = OpkLeftJacobian(d.eop.opk).inverse() * Jpsi;
    d.J.bottomRows<3>() = JC;

    const Eigen::Matrix<double, 9, 9> P9 = pos::Unpack(p->sample.cov);
    d.pos_cov.block<3, 3>(0, 0) = P9.block<3, 3>(0, 0);
    d.pos_cov.block<3, 3>(0, 3) = P9.block<3, 3>(0, 6);
    d.pos_cov.block<3, 3>(3, 0) = P9.block<3, 3>(6, 0);
    d.pos_cov.block<3, 3>(3, 3) = P9.block<3, 3>(6, 6);
    Eigen::Matrix<double, kNumErrorStates, kNumErrorStates> P =
        Eigen::Matrix<double, kNumErrorStates, kNumErrorStates>::Zero();
    P.block<6, 6>(0, 0) = d.pos_cov;
    P.block<7, 7>(6, 6) = cal.covariance;
    d.cov = d.J * P * d.J.transpose();
    d.cov = 0.5 * (d.cov + d.cov.transpose()).eval();
    if (!d.cov.allFinite() || !d.J.allFinite() || !d.eop.C_m.allFinite()) {
      out.left_out.push_back({ev.image_id, "not finite (POS sample or calibration)"});
      continue;
    }
    out.eops.push_back(std::move(d));
  }
  if (out.eops.empty()) {
    std::string msg =
        "no image could be georeferenced (" + std::to_string(events.size()) + " image events";
    if (!out.left_out.empty())
      msg += "; first: " + out.left_out.front().image_id + ": " + out.left_out.front().reason;
    return Status::Error(msg + ")");
  }
  return out;
}

Status WriteEopCovariance(const std::string& path, const GeorefResult& r) {
  nlohmann::json j;
  j["format"] = "dgkit-eop-covariance";
  j["version"] = 1;
  j["state_order"] =
      "dr_n_N_m,dr_n_E_m,dr_n_D_m,phi_n_N_rad,phi_n_E_rad,phi_n_D_rad,dr_b_cam_x_m,dr_b_cam_y_m,"
      "dr_b_cam_z_m,bore_omega_rad,bore_phi_rad,bore_kappa_rad,dt_s";
  j["eop_order"] = "omega_rad,phi_rad,kappa_rad,x_m,y_m,z_m";
  j["calibration_covariance"] =
      std::vector<double>(r.calibration.covariance.data(), r.calibration.covariance.data() + 49);
  j["images"] = nlohmann::json::array();
  for (const auto& e : r.eops) {
    Eigen::Matrix<double, 6, kNumErrorStates, Eigen::RowMajor> Jr = e.J;
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> Pr = e.pos_cov;
    j["images"].push_back({{"image_id", e.eop.image_id},
                           {"t_exposure_gps_s", e.t_exposure.seconds()},
                           {"jacobian", std::vector<double>(Jr.data(), Jr.data() + 78)},
                           {"pos_covariance", std::vector<double>(Pr.data(), Pr.data() + 36)}});
  }
  std::ofstream f(path);
  if (!f) return Status::Error(path + ": cannot open for writing");
  f << j.dump(1) << "\n";
  if (!f) return Status::Error(path + ": write failed");
  return Status::Ok();
}

Result<EopCovarianceFile> ReadEopCovariance(const std::string& path) {
  std::ifstream f(path);
  if (!f) return Status::Error(path + ": cannot open");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    return Status::Error(path + ": not JSON: " + e.what());
  }
  auto numbers = [&](const nlohmann::json& a, size_t n, const std::string& where,
                     std::vector<double>* out) -> Status {
    if (!a.is_array() || a.size() != n)
      return Status::Error(path + ": " + where + ": expected an array of " + std::to_string(n) +
                           " numbers");
    out->clear();
    for (const auto& v : a) {
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        return Status::Error(path + ": " + where + ": not a finite number");
      out->push_back(v.get<double>());
    }
    return Status::Ok();
  };
  if (!j.is_object()) return Status::Error(path + ": not a JSON object");
  if (!j.contains("format") || !j["format"].is_string() || j["format"] != "dgkit-eop-covariance")
    return Status::Error(path + ": key 'format': not \"dgkit-eop-covariance\"");
  EopCovarianceFile out;
  std::vector<double> v;
  if (!j.contains("calibration_covariance"))
    return Status::Error(path + ": no key 'calibration_covariance'");
  if (Status s = numbers(j["calibration_covariance"], 49, "calibration_covariance", &v); !s)
    return s;
  out.calibration_cov = Eigen::Map<Eigen::Matrix<double, 7, 7>>(v.data());
  if (!j.contains("images") || !j["images"].is_array())
    return Status::Error(path + ": no array 'images'");
  for (size_t i = 0; i < j["images"].size(); ++i) {
    const auto& im = j["images"][i];
    const std::string where = "images[" + std::to_string(i) + "]";
    EopCovarianceFile::Image x;
    if (!im.is_object()) return Status::Error(path + ": " + where + ": not a JSON object");
    if (!im.contains("image_id") || !im["image_id"].is_string())
      return Status::Error(path + ": " + where + ": no 'image_id'");
    x.image_id = im["image_id"].get<std::string>();
    if (im.contains("t_exposure_gps_s") && !im["t_exposure_gps_s"].is_number())
      return Status::Error(path + ": " + where + ".t_exposure_gps_s: not a number");
    x.t_exposure_gps_s = im.value("t_exposure_gps_s", 0.0);
    if (!im.contains("jacobian") || !im.contains("pos_covariance"))
      return Status::Error(path + ": " + where + ": needs 'jacobian' and 'pos_covariance'");
    if (Status s = numbers(im["jacobian"], 78, where + ".jacobian", &v); !s) return s;
    x.J = Eigen::Map<Eigen::Matrix<double, 6, kNumErrorStates, Eigen::RowMajor>>(v.data());
    if (Status s = numbers(im["pos_covariance"], 36, where + ".pos_covariance", &v); !s) return s;
    x.pos_cov = Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(v.data());
    out.images.push_back(std::move(x));
  }
  return out;
}

}  // namespace dgkit::dg
