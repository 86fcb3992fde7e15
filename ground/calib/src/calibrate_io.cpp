// Calibration inputs and outputs: EOPs with their covariance, calibrate.json and the text table
// (docs/calib.md §3, §5).
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dgkit/calib/calibrate.hpp"
#include "dgkit/common/csv.hpp"
#include "dgkit/common/format_number.hpp"
#include "dgkit/common/json_text.hpp"
#include "dgkit/photo/files.hpp"

namespace dgkit::calib {

namespace {

// JSON numbers: never NaN or inf in an output (they become 0; the estimators do not produce them).
double J(double v) {
  return std::isfinite(v) ? v : 0.0;
}
nlohmann::json J3(const Eigen::Vector3d& v, double scale = 1.0) {
  return nlohmann::json::array({J(v[0] * scale), J(v[1] * scale), J(v[2] * scale)});
}

}  // namespace

Result<std::vector<CalibrationEop>> ReadCalibrationEops(const std::string& eops_csv,
                                                        const std::string& ba_json) {
  auto eops = photo::ReadEopsCsv(eops_csv);
  if (!eops.ok()) return eops.status();
  std::vector<CalibrationEop> out;
  for (const auto& e : eops.value()) {
    CalibrationEop c;
    c.image_id = e.image_id;
    c.C_m = e.C_m;
    c.opk = e.opk;
    c.line = e.line;
    out.push_back(c);
  }
  if (!ba_json.empty()) {
    std::ifstream in(ba_json);
    if (!in) return Status::Error(ba_json + ": cannot open");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const std::exception& ex) {
      return Status::Error(ba_json + ": not JSON: " + ex.what());
    }
    if (!j.contains("eops") || !j["eops"].is_array())
      return Status::Error(ba_json + ": no 'eops' array (expected `dgkit ba --json` output)");
    std::map<std::string, Matrix6d> cov;
    size_t k = 0;
    for (const auto& e : j["eops"]) {
      const std::string where = ba_json + ": eops[" + std::to_string(k++) + "]";
      if (!e.contains("image_id") || !e["image_id"].is_string())
        return Status::Error(where + ": no 'image_id' string");
      if (!e.contains("covariance") || !e["covariance"].is_array() || e["covariance"].size() != 36)
        return Status::Error(where + ": 'covariance' is not an array of 36 numbers");
      Matrix6d C;
      for (int q = 0; q < 36; ++q) {
        const auto& v = e["covariance"][q];
        if (!v.is_number() || !std::isfinite(v.get<double>()))
          return Status::Error(where + ": covariance[" + std::to_string(q) +
                               "] is not a finite number");
        C(q / 6, q % 6) = v.get<double>();  // symmetric: row- or column-major alike
      }
      cov[e["image_id"].get<std::string>()] = 0.5 * (C + C.transpose());
    }
    for (auto& c : out) {
      auto it = cov.find(c.image_id);
      if (it == cov.end())
        return Status::Error(ba_json + ": no covariance for image '" + c.image_id + "' of " +
                             eops_csv + ":" + std::to_string(c.line));
      c.cov = it->second;
      c.full_covariance = true;
    }
    return out;
  }
  // The sd columns of the CSV.
  CsvReader csv;
  const std::vector<std::string> sd = {"sd_omega_deg", "sd_phi_deg", "sd_kappa_deg",
                                       "sd_x_m",       "sd_y_m",     "sd_z_m"};
  if (Status s = csv.Open(eops_csv, {"image_id"}); !s) return s;
  for (const auto& name : sd)
    if (!csv.Has(name))
      return Status::Error(eops_csv + ": no column '" + name +
                           "' (the EOPs need their σ: sd_* columns or --ba-json)");
  std::map<std::string, Matrix6d> cov;
  while (csv.Next()) {
    auto id = csv.Text("image_id");
    if (!id.ok()) return id.status();
    Matrix6d C = Matrix6d::Zero();
    for (int q = 0; q < 6; ++q) {
      auto v = csv.Number(sd[q]);
      if (!v.ok()) return v.status();
      if (!(v.value() > 0))
        return Status::Error(csv.Where() + ": field '" + sd[q] + "': must be > 0");
      const double s = q < 3 ? rot::DegToRad(v.value()) : v.value();
      C(q, q) = s * s;
    }
    cov[id.value()] = C;
  }
  for (auto& c : out) c.cov = cov[c.image_id];
  return out;
}

std::string CalibrationJson(const CalibrationRun& run, int indent) {
  nlohmann::json j;
  j["flight"] = run.flight;
  j["images"] = {{"events", run.events}, {"eops", run.eops}, {"used", run.used}};
  j["left_out"] = nlohmann::json::array();
  for (const auto& l : run.left_out)
    j["left_out"].push_back({{"image_id", l.image_id}, {"reason", l.reason}});
  nlohmann::json methods = nlohmann::json::object();
  for (int k = 0; k < 3; ++k) {
    const MethodEstimate& m = run.methods[k];
    if (!m.computed) continue;
    nlohmann::json mj;
    mj["dt_s"] = J(m.dt_s);
    mj["sd_dt_s"] = J(m.sd_dt_s);
    mj["dt_estimated"] = m.dt_estimated;
    mj["lever_arm_b_m"] = J3(m.r_b_cam_m);
    mj["sd_lever_arm_b_m"] = J3(m.sd_r_b_cam_m);
    mj["boresight_deg"] = J3(m.boresight_rad, 180.0 / rot::kPi);
    mj["sd_boresight_deg"] = J3(m.sd_boresight_rad, 180.0 / rot::kPi);
    mj["images_used"] = m.images_used;
    mj["sigma0"] = J(m.sigma0);
    mj["iterations"] = m.iterations;
    if (k == kRigorous) {
      nlohmann::json c = nlohmann::json::array();
      for (int a = 0; a < 7; ++a) {
        nlohmann::json row = nlohmann::json::array();
        for (int b = 0; b < 7; ++b) row.push_back(J(m.correlation(a, b)));
        c.push_back(row);
      }
      mj["correlation"] = c;
      mj["correlation_order"] = "x_m,y_m,z_m,omega,phi,kappa,dt";
      nlohmann::json cv = nlohmann::json::array();
      for (int a = 0; a < 7; ++a)
        for (int b = 0; b < 7; ++b) cv.push_back(J(m.covariance(a, b)));
      mj["covariance"] = cv;
      mj["outliers"] = m.outliers;
      mj["exposure_jitter_s"] = J(run.exposure_jitter_s);
      mj["exposure_jitter_source"] = run.jitter_source;
    }
    methods[MethodName(k)] = mj;
  }
  j["methods"] = methods;
  j["per_image"] = nlohmann::json::array();
  for (const auto& p : run.per_image) {
    nlohmann::json pj;
    pj["image_id"] = p.image_id;
    pj["t_trigger_gps_s"] = p.t_trigger.seconds();
    nlohmann::json la = nlohmann::json::object(), bo = nlohmann::json::object(),
                   re = nlohmann::json::object();
    for (int k = 0; k < 3; ++k) {
      if (!run.methods[k].computed) continue;
      la[MethodName(k)] = J3(p.lever_arm_b_m[k]);
      bo[MethodName(k)] = J3(p.boresight_rad[k], 180.0 / rot::kPi);
      re[MethodName(k)] = {J(p.residual[k][0]),
                           J(p.residual[k][1]),
                           J(p.residual[k][2]),
                           J(rot::RadToDeg(p.residual[k][3])),
                           J(rot::RadToDeg(p.residual[k][4])),
                           J(rot::RadToDeg(p.residual[k][5]))};
    }
    pj["lever_arm_b_m"] = la;
    pj["boresight_deg"] = bo;
    pj["residual"] = re;
    if (run.methods[kRigorous].computed) {
      pj["chi2"] = J(p.rigorous_chi2);
      pj["outlier"] = p.outlier;
    }
    j["per_image"].push_back(pj);
  }
  const Observability& ob = run.observability;
  j["observability"] = {{"warning", ob.warning},
                        {"message", ob.message},
                        {"corr_dt_along_track", J(ob.corr_dt_along_track)},
                        {"condition_number", J(ob.condition_number)},
                        {"mean_speed_mps", J(ob.mean_speed_mps)},
                        {"speed_spread_mps", J(ob.speed_spread_mps)},
                        {"sd_dt_data_s", J(ob.sd_dt_data_s)},
                        {"required_sd_dt_s", J(ob.required_sd_dt_s)},
                        {"variance_inflation", J(ob.variance_inflation)},
                        {"speed_spread_needed_mps", J(ob.speed_spread_needed_mps)}};
  const HotshoeCheck& hs = run.hotshoe;
  nlohmann::json hj = {{"count", hs.count},
                       {"latency_known", hs.latency_known},
                       {"latency_s", J(hs.latency_s)},
                       {"mean_delay_s", J(hs.mean_delay_s)},
                       {"sd_delay_s", J(hs.sd_delay_s)},
                       {"sd_mean_s", J(hs.sd_mean_s)},
                       {"estimate_minus_mean_s", J(hs.estimate_minus_mean_s)},
                       {"z", J(hs.z)}};
  hj["per_image"] = nlohmann::json::array();
  for (const auto& [id, d] : hs.per_image)
    hj["per_image"].push_back({{"image_id", id}, {"delay_s", J(d)}});
  j["hotshoe"] = hj;
  j["warnings"] = run.warnings;
  return JsonText(j, indent);
}

std::string CalibrationTable(const CalibrationRun& run) {
  std::ostringstream o;
  o << "Calibration of " << run.flight << ": " << run.used << " images (" << run.events
    << " events, " << run.eops << " EOPs)\n\n";
  o << "                           Delay (s) | Lever arm (m)              | Boresight (deg)\n";
  o << "                                     |      X        Y        Z   |   Omega     Phi      "
       "Kappa\n";
  for (int k = 0; k < 3; ++k) {
    const MethodEstimate& m = run.methods[k];
    if (!m.computed) continue;
    const char* title = k == kTraditional ? "Traditional calibration"
                        : k == kPaper     ? "Paper's method (eqs. 10-11)"
                                          : "Rigorous adjustment";
    o << title << "\n";
    const auto row = [&](const char* label, double dt, const Eigen::Vector3d& r,
                         const Eigen::Vector3d& b, bool show_dt) {
      o << "  " << label;
      for (size_t pad = std::string(label).size(); pad < 24; ++pad) o << ' ';
      o << (show_dt ? FormatNumber("%9.4f", dt) : std::string("        -")) << "  | "
        << FormatNumber("%8.4f", r[0]) << " " << FormatNumber("%8.4f", r[1]) << " "
        << FormatNumber("%8.4f", r[2]) << " | " << FormatNumber("%8.4f", rot::RadToDeg(b[0])) << " "
        << FormatNumber("%8.4f", rot::RadToDeg(b[1])) << " "
        << FormatNumber("%8.4f", rot::RadToDeg(b[2])) << "\n";
    };
    row("most probable value", m.dt_s, m.r_b_cam_m, m.boresight_rad, m.dt_estimated);
    row("standard deviation", m.sd_dt_s, m.sd_r_b_cam_m, m.sd_boresight_rad, m.dt_estimated);
  }
  o << "\n(traditional: the spread of one image's values, as the paper's Table 1; paper's and "
       "rigorous: the estimate's σ)\n";
  if (run.methods[kRigorous].computed) {
    const MethodEstimate& m = run.methods[kRigorous];
    o << "rigorous: sigma0 " << FormatNumber("%.3f", m.sigma0) << ", " << m.images_used
      << " images, " << m.outliers.size() << " outliers, exposure jitter "
      << FormatNumber("%.4f", run.exposure_jitter_s) << " s (" << run.jitter_source << ")\n";
    o << "observability: " << run.observability.message << "\n";
  }
  if (run.hotshoe.count > 0)
    o << "hot-shoe: " << run.hotshoe.count << " edges, mean delay "
      << FormatNumber("%.5f", run.hotshoe.mean_delay_s) << " s (sd "
      << FormatNumber("%.5f", run.hotshoe.sd_delay_s) << ", latency "
      << (run.hotshoe.latency_known ? FormatNumber("%.5f", run.hotshoe.latency_s) : "unknown")
      << "), rigorous - mean " << FormatNumber("%.5f", run.hotshoe.estimate_minus_mean_s) << " s\n";
  for (const auto& w : run.warnings) o << "warning: " << w << "\n";
  if (!run.left_out.empty()) o << "left out: " << run.left_out.size() << " images\n";
  return o.str();
}

}  // namespace dgkit::calib
