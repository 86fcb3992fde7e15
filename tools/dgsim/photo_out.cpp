// dgsim: tie points and the photogrammetry files (docs/dgsim.md §6.1).
#include "photo_out.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "rng.hpp"
#include "writers.hpp"

namespace dgsim {

namespace {

#define DGSIM_TRY(expr)         \
  do {                          \
    dgkit::Status st_ = (expr); \
    if (!st_.ok()) return st_;  \
  } while (0)

std::string Num17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string t = buf;
  if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
  return t;
}

}  // namespace

dgkit::Result<PhotoOutputSummary> WritePhotoOutputs(const Scenario& s, const Truth& truth,
                                                    const std::vector<Exposure>& exposures,
                                                    const std::vector<ControlPoint>& points,
                                                    const std::vector<Measurement>& meas,
                                                    uint64_t noise_seed,
                                                    const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "photo", ec);
  if (ec) return dgkit::Status::Error(out_dir + "/photo: cannot create: " + ec.message());
  const std::string pdir = out_dir + "/photo/", tdir = out_dir + "/truth/";
  const PhotoParams& pp = s.photo;
  const CameraParams& cp = s.camera;
  CameraModel cam(cp);
  PhotoOutputSummary sum;

  // ---- Tie points over what the images see ----
  struct Tie {
    Eigen::Vector3d p_m;
    std::vector<Measurement> rays;
  };
  std::vector<Tie> ties;
  if (pp.tie_spacing_m > 0 && !exposures.empty()) {
    double e0 = std::numeric_limits<double>::infinity(), e1 = -e0, n0 = e0, n1 = -e0;
    const double half_diag_mm = 0.5 * std::hypot(cp.width_px, cp.height_px) * cp.pixel_mm;
    for (const Exposure& e : exposures) {
      const double agl = e.eop.p_m.z() - truth.TerrainU(e.eop.p_m.x(), e.eop.p_m.y());
      const double r = 1.3 * std::max(agl, 1.0) * half_diag_mm / cp.c_mm;
      e0 = std::min(e0, e.eop.p_m.x() - r);
      e1 = std::max(e1, e.eop.p_m.x() + r);
      n0 = std::min(n0, e.eop.p_m.y() - r);
      n1 = std::max(n1, e.eop.p_m.y() + r);
    }
    Rng layout(noise_seed, "tie_layout");
    const double d = pp.tie_spacing_m;
    const int64_t ne = static_cast<int64_t>(std::ceil((e1 - e0) / d));
    const int64_t nn = static_cast<int64_t>(std::ceil((n1 - n0) / d));
    if (ne * nn > 20000000)
      return dgkit::Status::Error(WhereKey(s, "photo.tie_spacing_m") +
                                  ": key 'photo.tie_spacing_m': more than 2e7 tie points");
    for (int64_t i = 0; i < nn; ++i)
      for (int64_t j = 0; j < ne; ++j) {
        Tie t;
        const double e = e0 + (j + 0.5 + layout.Uniform(-0.4, 0.4)) * d;
        const double n = n0 + (i + 0.5 + layout.Uniform(-0.4, 0.4)) * d;
        t.p_m = {e, n, truth.TerrainU(e, n) + layout.Uniform(0.0, pp.tie_height_spread_m)};
        ties.push_back(t);
      }
    // Project every tie into every image near it (a coarse distance test first).
    Rng noise(noise_seed, "tie_pixels");
    for (const Exposure& e : exposures) {
      const double agl = e.eop.p_m.z() - truth.TerrainU(e.eop.p_m.x(), e.eop.p_m.y());
      const double r = 1.3 * std::max(agl, 1.0) * half_diag_mm / cp.c_mm;
      for (size_t k = 0; k < ties.size(); ++k) {
        const Eigen::Vector3d dx = ties[k].p_m - e.eop.p_m;
        if (std::abs(dx.x()) > r || std::abs(dx.y()) > r) continue;
        auto mm = cam.ProjectCamera(e.eop.R_c_m.transpose() * dx);
        if (!mm) continue;
        const Eigen::Vector2d px = cam.MmToPixel(*mm);
        if (!cam.InFrame(px)) continue;
        Measurement m;
        m.image_id = e.id;
        m.point = k;
        m.mm = *mm;
        m.px = px;
        const double sp = cp.pixel_noise_px;
        m.px_noisy = px + noise.Normal2(sp);
        ties[k].rays.push_back(m);
      }
    }
  }

  // ---- Write: truth of the ties, and the measurement file ----
  CsvWriter tp, tm, mw, pw;
  DGSIM_TRY(tp.Open(tdir + "tie_points.csv", "point_id,e_m,n_m,u_m,rays"));
  DGSIM_TRY(tm.Open(tdir + "tie_measurements.csv",
                    "image_id,point_id,col_px,row_px,col_px_measured,row_px_measured,mismatch"));
  DGSIM_TRY(mw.Open(pdir + "measurements.csv", "image_id,point_id,col_px,row_px,sigma_px"));
  const double sigma_px = std::max(cp.pixel_noise_px, 1e-3);
  for (const auto& m : meas)
    mw.Int(m.image_id)
        .Str(points[m.point].id)
        .Num(m.px_noisy.x())
        .Num(m.px_noisy.y())
        .Num(sigma_px)
        .EndRow();
  Rng mis(noise_seed, "tie_mismatch");
  int max_id = 0;  // ids have gaps when images misfired or were lost (camera_events.hpp)
  for (const Exposure& e : exposures) max_id = std::max(max_id, e.id);
  std::vector<int64_t> per_image(static_cast<size_t>(max_id) + 1, 0);
  int64_t serial = 0;
  for (const Tie& t : ties) {
    if (static_cast<int64_t>(t.rays.size()) < pp.tie_min_rays) continue;
    char id[32];
    std::snprintf(id, sizeof id, "T%06lld", static_cast<long long>(++serial));
    tp.Str(id)
        .Num(t.p_m.x())
        .Num(t.p_m.y())
        .Num(t.p_m.z())
        .Int(static_cast<int64_t>(t.rays.size()))
        .EndRow();
    ++sum.tie_points;
    for (const Measurement& m : t.rays) {
      Eigen::Vector2d px = m.px_noisy;
      bool mismatch = false;
      if (mis.Uniform01() < pp.mismatch_fraction) {
        const double a = mis.Uniform(0.0, 2.0 * 3.14159265358979323846);
        const double len = mis.Uniform(pp.mismatch_min_px, pp.mismatch_max_px);
        for (double sgn : {1.0, -1.0}) {
          const Eigen::Vector2d q =
              m.px_noisy + sgn * len * Eigen::Vector2d(std::cos(a), std::sin(a));
          if (cam.InFrame(q)) {
            px = q;
            mismatch = true;
            break;
          }
        }
      }
      sum.mismatches += mismatch;
      ++sum.tie_measurements;
      ++per_image[m.image_id];
      tm.Int(m.image_id)
          .Str(id)
          .Num(m.px.x())
          .Num(m.px.y())
          .Num(px.x())
          .Num(px.y())
          .Int(mismatch ? 1 : 0)
          .EndRow();
      mw.Int(m.image_id).Str(id).Num(px.x()).Num(px.y()).Num(sigma_px).EndRow();
    }
  }
  sum.min_ties_per_image = exposures.empty() ? 0 : std::numeric_limits<int64_t>::max();
  for (const Exposure& e : exposures)
    sum.min_ties_per_image = std::min(sum.min_ties_per_image, per_image[e.id]);
  DGSIM_TRY(tp.Close());
  DGSIM_TRY(tm.Close());
  DGSIM_TRY(mw.Close());

  // ---- Surveyed control and check points with their sigma ----
  DGSIM_TRY(
      pw.Open(pdir + "points.csv", "point_id,kind,x_m,y_m,z_m,sigma_x_m,sigma_y_m,sigma_z_m"));
  const double sg = std::max(s.site.gcp_sigma_m, 1e-4);
  for (const auto& p : points)
    pw.Str(p.id)
        .Str(p.is_gcp ? "gcp" : "check")
        .Num(p.p_m_survey.x())
        .Num(p.p_m_survey.y())
        .Num(p.p_m_survey.z())
        .Num(sg)
        .Num(sg)
        .Num(sg)
        .EndRow();
  DGSIM_TRY(pw.Close());

  // ---- Camera in dgkit's camera TOML keys ----
  std::ostringstream c;
  c << "# dgsim camera in dgkit's camera TOML (docs/photo.md §1): the true interior orientation\n";
  c << "model = \"" << cp.model << "\"\n";
  c << "image_width_px = " << cp.width_px << "\nimage_height_px = " << cp.height_px << "\n";
  c << "pixel_size_mm = [" << Num17(cp.pixel_mm) << ", " << Num17(cp.pixel_mm) << "]\n";
  c << "focal_mm = " << Num17(cp.c_mm) << "\n";
  c << "pp_mm = [" << Num17(cp.xp_mm) << ", " << Num17(cp.yp_mm) << "]\n";
  for (auto [k, v] : {std::pair{"k1", cp.k1},
                      {"k2", cp.k2},
                      {"k3", cp.k3},
                      {"p1", cp.p1},
                      {"p2", cp.p2},
                      {"b1", cp.b1},
                      {"b2", cp.b2}})
    c << k << " = " << Num17(v) << "\n";
  c << "line_time_s = 0.0\n";
  DGSIM_TRY(WriteTextFile(pdir + "camera.toml", c.str()));

  // ---- The mapping frame the points and EOPs are in (docs/pos.md, "The mapping frame") ----
  std::ostringstream f;
  f << "# The mapping frame m of this flight: local ENU at this origin (WGS84, ellipsoidal "
       "height)\n";
  f << "origin_lat_deg = " << Num17(s.site.origin_lat_deg) << "\n";
  f << "origin_lon_deg = " << Num17(s.site.origin_lon_deg) << "\n";
  f << "origin_h_m = " << Num17(s.site.origin_h_m) << "\n";
  DGSIM_TRY(WriteTextFile(pdir + "frame.toml", f.str()));
  return sum;
}

}  // namespace dgsim
