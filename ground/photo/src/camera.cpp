// Camera model and camera TOML (docs/photo.md §1).
#include "dgkit/photo/camera.hpp"
#include "dgkit/common/one_line.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "model_t.hpp"

namespace dgkit::photo {

namespace {
constexpr const char* kParamNames[kNumCameraParams] = {"c",  "xp", "yp", "k1", "k2",
                                                       "k3", "p1", "p2", "b1", "b2"};
}  // namespace

const char* CameraParamName(CameraParam p) {
  return kParamNames[static_cast<int>(p)];
}

std::optional<CameraParam> CameraParamFromName(const std::string& name) {
  std::string n = name;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char ch) { return std::tolower(ch); });
  for (int i = 0; i < kNumCameraParams; ++i)
    if (n == kParamNames[i]) return static_cast<CameraParam>(i);
  return std::nullopt;
}

std::array<double, kNumCameraParams> Camera::Params() const {
  return {c_mm, xp_mm, yp_mm, k1, k2, k3, p1, p2, b1, b2};
}

void Camera::SetParams(const std::array<double, kNumCameraParams>& p) {
  c_mm = p[0];
  xp_mm = p[1];
  yp_mm = p[2];
  k1 = p[3];
  k2 = p[4];
  k3 = p[5];
  p1 = p[6];
  p2 = p[7];
  b1 = p[8];
  b2 = p[9];
}

Eigen::Vector2d Camera::PixelToMm(const Eigen::Vector2d& px) const {
  return {(px.x() - 0.5 * (image_width_px - 1)) * pixel_x_mm,
          (0.5 * (image_height_px - 1) - px.y()) * pixel_y_mm};
}

Eigen::Vector2d Camera::MmToPixel(const Eigen::Vector2d& mm) const {
  return {mm.x() / pixel_x_mm + 0.5 * (image_width_px - 1),
          0.5 * (image_height_px - 1) - mm.y() / pixel_y_mm};
}

Eigen::Vector2d Camera::Correction(const Eigen::Vector2d& xb) const {
  const auto p = Params();
  double d[2];
  detail::AustralisCorrection(p.data(), xb.x(), xb.y(), d, static_cast<double*>(nullptr));
  return {d[0], d[1]};
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d xb(xy.x() - xp_mm, xy.y() - yp_mm);
  return xb + Correction(xb);
}

std::optional<Eigen::Vector2d> Camera::Distort(const Eigen::Vector2d& ideal) const {
  const auto p = Params();
  Eigen::Vector2d xb = ideal;  // start: no distortion
  for (int it = 0; it < 50; ++it) {
    double d[2], J[4];
    detail::AustralisCorrection(p.data(), xb.x(), xb.y(), d, J);
    const double fx = xb.x() + d[0] - ideal.x(), fy = xb.y() + d[1] - ideal.y();
    const double det = J[0] * J[3] - J[1] * J[2];
    if (!(std::abs(det) > 1e-12)) return std::nullopt;
    const Eigen::Vector2d step((J[3] * fx - J[1] * fy) / det, (-J[2] * fx + J[0] * fy) / det);
    xb -= step;
    if (!std::isfinite(xb.x()) || !std::isfinite(xb.y())) return std::nullopt;
    if (step.norm() < 1e-12) {
      return Eigen::Vector2d(xb.x() + xp_mm, xb.y() + yp_mm);
    }
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> Camera::ProjectCamera(const Eigen::Vector3d& X_c) const {
  if (!(X_c.z() < 0)) return std::nullopt;
  return Distort(Eigen::Vector2d(-c_mm * X_c.x() / X_c.z(), -c_mm * X_c.y() / X_c.z()));
}

Eigen::Vector3d Camera::RayCamera(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d u = Undistort(xy);
  return Eigen::Vector3d(u.x(), u.y(), -c_mm).normalized();
}

bool Camera::InFrame(const Eigen::Vector2d& px) const {
  return px.x() >= -0.5 && px.x() <= image_width_px - 0.5 && px.y() >= -0.5 &&
         px.y() <= image_height_px - 0.5;
}

// ---- TOML ----
namespace {

struct Rejected {
  std::string message;
};

class Reader {
 public:
  Reader(const std::string& file, const toml::table& t) : file_(file), t_(t) {}
  [[noreturn]] void Reject(const toml::node* n, const std::string& key,
                           const std::string& why) const {
    const auto& src = n ? n->source() : t_.source();
    throw Rejected{file_ + ":" + std::to_string(src.begin.line) + ": key '" + key + "': " + why};
  }
  const toml::node* Find(const std::string& key) {
    used_.insert(key);
    return t_.get(key);
  }
  double Number(const toml::node* n, const std::string& key) const {
    double v;
    if (const auto* f = n->as_floating_point())
      v = f->get();
    else if (const auto* i = n->as_integer())
      v = static_cast<double>(i->get());
    else
      Reject(n, key, "expected a number");
    if (!std::isfinite(v)) Reject(n, key, "not a finite number");
    return v;
  }
  double Double(const std::string& key, bool required, double def, double lo, double hi) {
    const toml::node* n = Find(key);
    if (!n) {
      if (required) Reject(nullptr, key, "missing (required)");
      return def;
    }
    const double v = Number(n, key);
    if (v < lo || v > hi) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%.9g is out of range [%g, %g]", v, lo, hi);
      Reject(n, key, buf);
    }
    return v;
  }
  int Int(const std::string& key, int lo, int hi) {
    const toml::node* n = Find(key);
    if (!n) Reject(nullptr, key, "missing (required)");
    const auto* i = n->as_integer();
    if (!i) Reject(n, key, "expected an integer");
    if (i->get() < lo || i->get() > hi)
      Reject(n, key,
             std::to_string(i->get()) + " is out of range [" + std::to_string(lo) + ", " +
                 std::to_string(hi) + "]");
    return static_cast<int>(i->get());
  }
  // A number or an array of `count` numbers; a single number is repeated.
  std::vector<double> Numbers(const std::string& key, size_t count, bool allow_scalar,
                              bool required) {
    const toml::node* n = Find(key);
    if (!n) {
      if (required) Reject(nullptr, key, "missing (required)");
      return std::vector<double>(count, 0.0);
    }
    if (const auto* a = n->as_array()) {
      if (a->size() != count)
        Reject(n, key,
               "expected " + std::to_string(count) + " numbers, got " + std::to_string(a->size()));
      std::vector<double> v;
      for (const auto& e : *a) v.push_back(Number(&e, key));
      return v;
    }
    if (!allow_scalar) Reject(n, key, "expected an array of " + std::to_string(count) + " numbers");
    return std::vector<double>(count, Number(n, key));
  }
  std::string Text(const std::string& key) {
    const toml::node* n = Find(key);
    if (!n) return {};
    const auto* s = n->as_string();
    if (!s) Reject(n, key, "expected a string");
    return s->get();
  }
  void Finish() const {
    for (const auto& [k, v] : t_)
      if (!used_.count(std::string(k.str())))
        Reject(&v, std::string(k.str()), "unknown key (see docs/photo.md §1)");
  }

 private:
  std::string file_;
  const toml::table& t_;
  std::set<std::string> used_;
};

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

Result<Camera> LoadCameraToml(const std::string& path) {
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    return Status::Error(path + ":" + std::to_string(e.source().begin.line) +
                         ": parse error: " + OneLine(e.description()));
  } catch (const std::exception& e) {
    return Status::Error(path + ": cannot read: " + e.what());
  }
  try {
    Reader r(path, t);
    Camera c;
    c.model = r.Text("model");
    c.image_width_px = r.Int("image_width_px", 1, 1000000);
    c.image_height_px = r.Int("image_height_px", 1, 1000000);
    const auto px = r.Numbers("pixel_size_mm", 2, true, true);
    c.pixel_x_mm = px[0];
    c.pixel_y_mm = px[1];
    if (!(px[0] > 0 && px[1] > 0 && px[0] < 1 && px[1] < 1))
      r.Reject(t.get("pixel_size_mm"), "pixel_size_mm", "must be in (0, 1) mm");
    c.c_mm = r.Double("focal_mm", true, 0, 0.1, 10000);
    const auto pp = r.Numbers("pp_mm", 2, false, false);
    c.xp_mm = pp[0];
    c.yp_mm = pp[1];
    c.k1 = r.Double("k1", false, 0, -1, 1);
    c.k2 = r.Double("k2", false, 0, -1, 1);
    c.k3 = r.Double("k3", false, 0, -1, 1);
    c.p1 = r.Double("p1", false, 0, -1, 1);
    c.p2 = r.Double("p2", false, 0, -1, 1);
    c.b1 = r.Double("b1", false, 0, -1, 1);
    c.b2 = r.Double("b2", false, 0, -1, 1);
    c.line_time_s = r.Double("line_time_s", false, 0, 0, 1);
    r.Finish();
    return c;
  } catch (const Rejected& e) {
    return Status::Error(e.message);
  }
}

std::string CameraToToml(const Camera& c) {
  std::ostringstream o;
  o << "# Camera (dgkit docs/photo.md §1): Australis / Fraser 1997, mm, image y up from the "
       "centre\n";
  if (!c.model.empty()) o << "model = \"" << c.model << "\"\n";
  o << "image_width_px = " << c.image_width_px << "\n";
  o << "image_height_px = " << c.image_height_px << "\n";
  o << "pixel_size_mm = [" << Num(c.pixel_x_mm) << ", " << Num(c.pixel_y_mm) << "]\n";
  o << "focal_mm = " << Num(c.c_mm) << "\n";
  o << "pp_mm = [" << Num(c.xp_mm) << ", " << Num(c.yp_mm) << "]\n";
  o << "k1 = " << Num(c.k1) << "\nk2 = " << Num(c.k2) << "\nk3 = " << Num(c.k3) << "\n";
  o << "p1 = " << Num(c.p1) << "\np2 = " << Num(c.p2) << "\n";
  o << "b1 = " << Num(c.b1) << "\nb2 = " << Num(c.b2) << "\n";
  o << "line_time_s = " << Num(c.line_time_s) << "\n";
  return o.str();
}

}  // namespace dgkit::photo
