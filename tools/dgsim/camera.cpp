// dgsim camera model, control points, exposures and image measurements.
#include "camera.hpp"

#include <cmath>

#include "rng.hpp"

namespace dgsim {

Eigen::Vector2d CameraModel::Correction(double xb, double yb) const {
  const double r2 = xb * xb + yb * yb;
  const double radial = p_.k1 * r2 + p_.k2 * r2 * r2 + p_.k3 * r2 * r2 * r2;
  const double dx =
      xb * radial + p_.p1 * (r2 + 2 * xb * xb) + 2 * p_.p2 * xb * yb + p_.b1 * xb + p_.b2 * yb;
  const double dy = yb * radial + p_.p2 * (r2 + 2 * yb * yb) + 2 * p_.p1 * xb * yb;
  return {dx, dy};
}

std::optional<Eigen::Vector2d> CameraModel::ProjectCamera(const Eigen::Vector3d& X_c) const {
  if (!(X_c.z() < -1.0)) return std::nullopt;  // behind or at the camera
  const double xu = -p_.c_mm * X_c.x() / X_c.z();
  const double yu = -p_.c_mm * X_c.y() / X_c.z();
  // The distortion polynomial describes the lens only over the format; far outside it is not
  // monotonic. Points whose ideal image lies beyond 1.25 x the half-format are not imaged.
  const double half_w = 0.5 * p_.width_px * p_.pixel_mm, half_h = 0.5 * p_.height_px * p_.pixel_mm;
  if (std::abs(xu) > 1.25 * half_w || std::abs(yu) > 1.25 * half_h) return std::nullopt;
  // Solve xb + dx(xb, yb) = xu: the correction is a small contraction over the format.
  double xb = xu, yb = yu;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Vector2d d = Correction(xb, yb);
    const double nx = xu - d.x(), ny = yu - d.y();
    const bool done = std::abs(nx - xb) < 1e-14 && std::abs(ny - yb) < 1e-14;
    xb = nx;
    yb = ny;
    if (done) break;
  }
  return Eigen::Vector2d(xb + p_.xp_mm, yb + p_.yp_mm);
}

Eigen::Vector2d CameraModel::MmToPixel(const Eigen::Vector2d& xy) const {
  return {xy.x() / p_.pixel_mm + 0.5 * (p_.width_px - 1),
          0.5 * (p_.height_px - 1) - xy.y() / p_.pixel_mm};
}

bool CameraModel::InFrame(const Eigen::Vector2d& px) const {
  return px.x() >= -0.5 && px.x() <= p_.width_px - 0.5 && px.y() >= -0.5 &&
         px.y() <= p_.height_px - 0.5;
}

std::vector<ControlPoint> MakeControlPoints(const Scenario& s, const Truth& truth,
                                            uint64_t noise_seed) {
  std::vector<ControlPoint> pts;
  Rng layout(static_cast<uint64_t>(s.site.layout_seed), "layout");
  Rng survey(noise_seed, "survey");
  auto grid = [&](int64_t count, double size, double jitter, bool gcp, const char* prefix) {
    if (count <= 0) return;
    const int k = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
    const double cell = size / k;
    for (int64_t i = 0; i < count; ++i) {
      const int row = static_cast<int>(i / k), col = static_cast<int>(i % k);
      const double e = -0.5 * size + (col + 0.5) * cell + layout.Uniform(-jitter, jitter) * cell;
      const double n = -0.5 * size + (row + 0.5) * cell + layout.Uniform(-jitter, jitter) * cell;
      const double u = truth.TerrainU(e, n) + layout.Uniform(0.0, s.site.point_height_spread_m);
      ControlPoint p;
      char id[32];
      std::snprintf(id, sizeof id, "%s%03d", prefix, static_cast<int>(i + 1));
      p.id = id;
      p.is_gcp = gcp;
      p.p_m = {e, n, u};
      pts.push_back(p);
    }
  };
  grid(s.site.gcp_count, s.site.control_field_size_m, 0.3, true, "GCP");
  grid(s.site.check_count, s.site.zone_size_m, 0.4, false, "CHK");
  for (auto& p : pts) {
    const double sg = s.site.gcp_sigma_m;
    p.p_m_survey = p.p_m + survey.Normal3(sg);
  }
  return pts;
}

std::vector<Exposure> MakeExposures(const Scenario& s, const Truth& truth, uint64_t noise_seed) {
  std::vector<Exposure> out;
  Rng jitter(noise_seed, "exposure");
  const FlightParams& f = s.flight;
  const CameraParams& c = s.camera;
  const double along = c.height_px * c.pixel_mm / c.c_mm * f.height_agl_m;
  const double base = (1.0 - f.forward_overlap) * along;
  const double A = f.line_azimuth_deg * kDeg;
  const Eigen::Vector2d u_a(std::sin(A), std::cos(A));
  const Eigen::Vector2d centre(f.block_center_e_m, f.block_center_n_m);
  int id = 0;
  for (const FlightLine& L : truth.lines()) {
    if (c.photo_lines == "first-heading" && L.index % 2 != 0) continue;  // a return leg
    const Eigen::Vector2d d(std::sin(L.course_rad), std::cos(L.course_rad));
    const double s1 = (centre - 0.5 * f.block_length_m * u_a - L.start_en_m).dot(d);
    const double s2 = (centre + 0.5 * f.block_length_m * u_a - L.start_en_m).dot(d);
    const double s_in = std::min(s1, s2) - 0.5 * along, s_out = std::max(s1, s2) + 0.5 * along;
    const double length = (L.t_end - L.t_start) * L.ground_speed_mps;
    // Along-line distance of each trigger: every `base` metres, or every trigger_interval_s.
    const double step = c.trigger_interval_s > 0 ? c.trigger_interval_s * L.ground_speed_mps : base;
    for (double sj = std::max(0.0, s_in); sj <= std::min(s_out, length) + 1e-9; sj += step) {
      Exposure e;
      e.id = ++id;
      e.line = L.index;
      e.t_trigger = L.t_start + sj / L.ground_speed_mps;
      e.t_exposure = e.t_trigger + c.exposure_delay_s + jitter.Normal(c.exposure_jitter_s);
      e.t_hotshoe = e.t_exposure + c.hotshoe_latency_s;
      e.eop = truth.Camera(e.t_exposure);
      out.push_back(e);
    }
  }
  return out;
}

std::vector<Measurement> MakeMeasurements(const Scenario& s, const std::vector<Exposure>& ex,
                                          const std::vector<ControlPoint>& pts,
                                          uint64_t noise_seed) {
  std::vector<Measurement> out;
  Rng noise(noise_seed, "pixels");
  CameraModel cam(s.camera);
  for (const Exposure& e : ex) {
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3d X_c = e.eop.R_c_m.transpose() * (pts[i].p_m - e.eop.p_m);
      auto mm = cam.ProjectCamera(X_c);
      if (!mm) continue;
      const Eigen::Vector2d px = cam.MmToPixel(*mm);
      if (!cam.InFrame(px)) continue;
      Measurement m;
      m.image_id = e.id;
      m.point = i;
      m.mm = *mm;
      m.px = px;
      const double sp = s.camera.pixel_noise_px;
      m.px_noisy = px + noise.Normal2(sp);
      out.push_back(m);
    }
  }
  return out;
}

}  // namespace dgsim
