// BundleReportText, BundleSummaryJson (bundle_report.hpp).
#include "dgkit/photo/bundle_report.hpp"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dgkit/common/format_number.hpp"
#include "dgkit/common/json_text.hpp"

namespace dgkit::photo {

std::vector<EopOut> EopsWithSigmas(const BundleResult& b) {
  std::vector<EopOut> eo;
  eo.reserve(b.eops.size());
  for (const auto& e : b.eops) {
    EopOut o;
    o.eop = e.eop;
    for (int k = 0; k < 3; ++k) {
      o.sd_opk_rad[k] = std::sqrt(e.cov(k, k));
      o.sd_C_m[k] = std::sqrt(e.cov(k + 3, k + 3));
    }
    eo.push_back(o);
  }
  return eo;
}

std::string BundleReportText(const BundleResult& b, const std::vector<ImageObservation>& obs,
                             const BundleOptions& opt) {
  const std::vector<EopOut> eo = EopsWithSigmas(b);
  std::ostringstream rep;
  rep << "dgkit ba report\n\n";
  rep << "images " << b.eops.size() << ", points " << b.points.size() << ", observations "
      << b.observations << ", unknowns " << b.unknowns << ", redundancy " << b.redundancy
      << ", iterations " << b.iterations << "\n";
  rep << "sigma0 " << FormatNumber("%.4f", b.sigma0) << " (unit weight), "
      << FormatNumber("%.4f", b.sigma0_px) << " px\n";
  rep << "outliers flagged " << b.outliers << " (|v|/sigma > " << opt.outlier_k << ")\n";
  rep << "solver: " << b.solver_report << "\n";
  rep << "time: adjustment " << FormatNumber("%.2f", b.solve_s) << " s (of it initial values "
      << FormatNumber("%.2f", b.init_s) << " s, " << b.init_refinements
      << " adjustments of the oriented part while growing), covariances "
      << FormatNumber("%.2f", b.covariance_s) << " s\n";
  rep << "phases: " << b.phases << "\n\n";
  rep << "camera";
  for (int q = 0; q < kNumCameraParams; ++q) {
    const auto p = static_cast<CameraParam>(q);
    rep << " " << CameraParamName(p) << "=" << FormatNumber("%.9g", b.camera.Params()[q]);
    if (b.camera_cov(q, q) > 0) rep << "±" << FormatNumber("%.3g", std::sqrt(b.camera_cov(q, q)));
  }
  rep << "\n\nimage  n  rms_px  sd_X_m sd_Y_m sd_Z_m sd_omega_deg sd_phi_deg sd_kappa_deg\n";
  for (size_t i = 0; i < b.eops.size(); ++i) {
    rep << b.eops[i].eop.image_id << " " << b.eops[i].observations << " "
        << FormatNumber("%.3f", b.eops[i].rms_px);
    for (int k = 0; k < 3; ++k) rep << " " << FormatNumber("%.4f", eo[i].sd_C_m[k]);
    for (int k = 0; k < 3; ++k)
      rep << " " << FormatNumber("%.5f", eo[i].sd_opk_rad[k] * 180.0 / M_PI);
    rep << "\n";
  }
  rep << "\nresiduals (measured - adjusted, px): image point v_col v_row |v|/sigma flag\n";
  for (const auto& rr : b.residuals) {
    const auto& o = obs[rr.observation];
    rep << o.image_id << " " << o.point_id << " " << FormatNumber("%.3f", rr.v_px.x()) << " "
        << FormatNumber("%.3f", rr.v_px.y()) << " " << FormatNumber("%.2f", rr.normalised)
        << (rr.outlier ? " OUTLIER" : "") << "\n";
  }
  rep << "\ncheck points: id dx_m dy_m dz_m rays sd_pred_x sd_pred_y sd_pred_z\n";
  for (const auto& c : b.check_points)
    rep << c.id << " " << FormatNumber("%.4f", c.d_m.x()) << " " << FormatNumber("%.4f", c.d_m.y())
        << " " << FormatNumber("%.4f", c.d_m.z()) << " " << c.rays << " "
        << FormatNumber("%.4f", c.sd_pred_m.x()) << " " << FormatNumber("%.4f", c.sd_pred_m.y())
        << " " << FormatNumber("%.4f", c.sd_pred_m.z()) << "\n";
  rep << "check RMS (3-D) " << FormatNumber("%.4f", b.check_rms_m) << " m, predicted "
      << FormatNumber("%.4f", b.check_rms_predicted_m) << " m\n";
  rep << "\nhigh correlations (|rho| > " << opt.high_correlation
      << "): " << b.high_correlations.size() << "\n";
  for (const auto& c : b.high_correlations)
    rep << c.a << " ~ " << c.b << " " << FormatNumber("%.3f", c.rho) << "\n";
  rep << "\nleft out: " << b.left_out.size() << "\n";
  for (const auto& l : b.left_out) rep << l.what << ": " << l.why << "\n";

  return rep.str();
}

std::string BundleSummaryJson(const BundleResult& b, const std::vector<ImageObservation>& obs) {
  nlohmann::json j;
  j["sigma0"] = b.sigma0;
  j["sigma0_px"] = b.sigma0_px;
  j["redundancy"] = b.redundancy;
  j["observations"] = b.observations;
  j["unknowns"] = b.unknowns;
  j["iterations"] = b.iterations;
  j["solve_s"] = b.solve_s;
  j["covariance_s"] = b.covariance_s;
  j["init_s"] = b.init_s;
  j["init_refinements"] = b.init_refinements;
  j["flags_changed_after"] = b.flags_changed_after;
  j["phases"] = b.phases;
  j["images"] = b.eops.size();
  j["points"] = b.points.size();
  j["outliers"] = b.outliers;
  j["check_rms_m"] = b.check_rms_m;
  j["check_rms_predicted_m"] = b.check_rms_predicted_m;
  j["check_points"] = nlohmann::json::array();
  for (const auto& c : b.check_points)
    j["check_points"].push_back(
        {{"id", c.id},
         {"dx_m", c.d_m.x()},
         {"dy_m", c.d_m.y()},
         {"dz_m", c.d_m.z()},
         {"rays", c.rays},
         {"sd_pred_m", {c.sd_pred_m.x(), c.sd_pred_m.y(), c.sd_pred_m.z()}}});
  j["eops"] = nlohmann::json::array();
  for (const auto& e : b.eops) {
    std::vector<double> cv(e.cov.data(), e.cov.data() + 36);
    j["eops"].push_back({{"image_id", e.eop.image_id},
                         {"x_m", e.eop.C_m.x()},
                         {"y_m", e.eop.C_m.y()},
                         {"z_m", e.eop.C_m.z()},
                         {"omega_deg", e.eop.opk.omega_rad * 180.0 / M_PI},
                         {"phi_deg", e.eop.opk.phi_rad * 180.0 / M_PI},
                         {"kappa_deg", e.eop.opk.kappa_rad * 180.0 / M_PI},
                         {"covariance_order", "omega_rad,phi_rad,kappa_rad,x_m,y_m,z_m"},
                         {"covariance", cv}});
  }
  nlohmann::json camj;
  for (int q = 0; q < kNumCameraParams; ++q) {
    camj[CameraParamName(static_cast<CameraParam>(q))] = b.camera.Params()[q];
    if (b.camera_cov(q, q) > 0)
      camj[std::string("sd_") + CameraParamName(static_cast<CameraParam>(q))] =
          std::sqrt(b.camera_cov(q, q));
  }
  j["camera"] = camj;
  j["outlier_list"] = nlohmann::json::array();
  for (const auto& rr : b.residuals)
    if (rr.outlier)
      j["outlier_list"].push_back({{"image_id", obs[rr.observation].image_id},
                                   {"point_id", obs[rr.observation].point_id},
                                   {"normalised", rr.normalised}});
  j["high_correlations"] = nlohmann::json::array();
  for (const auto& c : b.high_correlations)
    j["high_correlations"].push_back({{"a", c.a}, {"b", c.b}, {"rho", c.rho}});
  j["left_out"] = nlohmann::json::array();
  for (const auto& l : b.left_out) j["left_out"].push_back({{"what", l.what}, {"why", l.why}});
  return JsonText(j, 1);
}

}  // namespace dgkit::photo
