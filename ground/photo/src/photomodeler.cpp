// Importer of the PhotoModeler text export read by DBAT (docs/photo.md §2).
#include "dgkit/photo/photomodeler.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "dgkit/common/csv.hpp"

namespace dgkit::photo {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Line-oriented reader that knows where it is.
class Lines {
 public:
  explicit Lines(const std::string& path) : path_(path), in_(path) {}
  bool ok() const { return static_cast<bool>(in_); }
  // Next line (trailing CR removed); false at the end.
  bool Next(std::string* s) {
    if (!std::getline(in_, *s)) return false;
    if (!s->empty() && s->back() == '\r') s->pop_back();
    ++line_;
    return true;
  }
  std::string Where() const { return path_ + ":" + std::to_string(line_); }

 private:
  std::string path_;
  std::ifstream in_;
  int line_ = 0;
};

bool Blank(const std::string& s) {
  return s.find_first_not_of(" \t") == std::string::npos;
}

// All the numbers of a line; false if a token is not a finite number.
bool Numbers(const std::string& s, std::vector<double>* v, std::string* bad) {
  v->clear();
  std::istringstream is(s);
  std::string tok;
  while (is >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(x)) {
      *bad = tok;
      return false;
    }
    v->push_back(x);
  }
  return true;
}

std::string IdText(double id) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f", id);
  return b;
}

}  // namespace

Result<PhotoModelerBlock> ReadPhotoModelerExport(const std::string& path) {
  Lines in(path);
  if (!in.ok()) return Status::Error(path + ": cannot open");
  PhotoModelerBlock b;
  std::string s, bad;
  std::vector<double> v;
  // A numeric line with at least `n` numbers (the first `skip` are the line's image number).
  auto need = [&](size_t n, const char* what) -> Status {
    if (!in.Next(&s)) return Status::Error(in.Where() + ": end of file, expected " + what);
    if (!Numbers(s, &v, &bad))
      return Status::Error(in.Where() + ": " + what + ": '" + bad + "' is not a number");
    if (v.size() < n)
      return Status::Error(in.Where() + ": " + what + ": " + std::to_string(v.size()) +
                           " numbers, expected " + std::to_string(n));
    return Status::Ok();
  };
  if (!in.Next(&b.title)) return Status::Error(path + ":1: empty file");
  if (Status st = need(2, "tolerance, iterations, image width and height (px)"); !st) return st;
  // Found by photo_fuzz: a size beyond int overflowed the conversion below (UBSan); 1e6 px a side
  // is far above any camera.
  if (v.size() < 4 || !(v[2] >= 1) || !(v[3] >= 1) || v[2] != std::floor(v[2]) ||
      v[3] != std::floor(v[3]) || v[2] > 1e6 || v[3] > 1e6)
    return Status::Error(in.Where() +
                         ": no image size (width and height in px after the tolerance and the "
                         "iteration count; DBAT's extended header)");
  const int width_px = static_cast<int>(v[2]), height_px = static_cast<int>(v[3]);
  if (Status st = need(9, "default standard deviations"); !st) return st;
  if (Status st = need(10, "default camera (c xp yp xs ys K1 K2 K3 P1 P2)"); !st) return st;
  // The block's camera: the default camera of line 4 (DBAT's block-invariant reading; the image
  // lists repeat it, rounded).
  const std::vector<double> def_cam(v.begin(), v.begin() + 10);
  if (Status st = need(10, "default camera standard deviations"); !st) return st;

  // ---- Images: "N name", "N X Y Z kappa phi omega", "N sd...", covariance line (may be blank),
  // "N c xp yp xs ys K1 K2 K3 P1 P2", "N sd..."; a blank line ends the list. ----
  std::map<long, std::string> image_name;  // PhotoModeler's 0-based photo number -> image id
  std::vector<double> inner0;
  while (true) {
    if (!in.Next(&s)) return Status::Error(in.Where() + ": end of file in the image list");
    if (Blank(s)) break;
    std::istringstream is(s);
    long n = -1;
    std::string name;
    if (!(is >> n) || !std::getline(is >> std::ws, name) || name.empty())
      return Status::Error(in.Where() + ": expected 'PHOTO_NUMBER FILE_NAME'");
    const size_t slash = name.find_last_of("/\\");
    const std::string id = slash == std::string::npos ? name : name.substr(slash + 1);
    if (image_name.count(n))
      return Status::Error(in.Where() + ": photo number " + std::to_string(n) + " given twice");
    image_name[n] = id;
    if (Status st = need(7, "camera station (N X Y Z kappa phi omega)"); !st) return st;
    Eop e;
    e.image_id = id;
    e.C_m = Eigen::Vector3d(v[1], v[2], v[3]);
    e.opk = {v[6] * kDegToRad, v[5] * kDegToRad, v[4] * kDegToRad};
    e.file = path;
    if (Status st = need(7, "camera station standard deviations"); !st) return st;
    if (!in.Next(&s)) return Status::Error(in.Where() + ": end of file in the image list");
    if (Status st = need(11, "camera (N c xp yp xs ys K1 K2 K3 P1 P2)"); !st) return st;
    std::vector<double> inner(v.begin() + 1, v.begin() + 11);
    if (inner0.empty()) {
      inner0 = inner;
    } else {
      for (size_t q = 0; q < inner.size(); ++q)
        if (std::abs(inner[q] - inner0[q]) > 1e-9 * (1 + std::abs(inner0[q])))
          return Status::Error(in.Where() +
                               ": this image has another camera than the first one (dgkit ba "
                               "adjusts one camera)");
    }
    if (Status st = need(11, "camera standard deviations"); !st) return st;
    b.eops.push_back(e);
  }
  if (b.eops.empty()) return Status::Error(in.Where() + ": no images");
  {
    const std::vector<double>& cam0 = def_cam;
    const double c = cam0[0], xp = cam0[1], yp = cam0[2], xs = cam0[3], ys = cam0[4];
    if (!(c > 0) || !(xs > 0) || !(ys > 0))
      return Status::Error(path + ": camera: c, xs and ys must be > 0");
    Camera& cam = b.camera;
    cam.model = "PhotoModeler export " + path;
    cam.image_width_px = width_px;
    cam.image_height_px = height_px;
    cam.pixel_x_mm = xs / width_px;
    cam.pixel_y_mm = ys / height_px;
    cam.c_mm = c;
    cam.xp_mm = xp - 0.5 * xs;
    cam.yp_mm = 0.5 * ys - yp;
    cam.k1 = cam0[5];
    cam.k2 = cam0[6];
    cam.k3 = cam0[7];
    cam.p1 = cam0[8];
    cam.p2 = cam0[9];
  }

  // ---- Control points, then object points: "id x y z sx sy sz" until a blank line. ----
  std::map<std::string, size_t> point_at;
  std::string id_decrease;  // where the object point ids first decrease (smart points appended)
  double last_id = -1e300;
  for (int section = 0; section < 2; ++section) {
    const char* what =
        section == 0 ? "control point (id x y z sx sy sz)" : "object point (id x y z sx sy sz)";
    while (true) {
      if (!in.Next(&s)) return Status::Error(in.Where() + ": end of file, expected " + what);
      if (Blank(s)) break;
      if (!Numbers(s, &v, &bad))
        return Status::Error(in.Where() + ": " + what + ": '" + bad + "' is not a number");
      if (v.size() < 7)
        return Status::Error(in.Where() + ": " + what + ": " + std::to_string(v.size()) +
                             " numbers, expected 7");
      const std::string id = IdText(v[0]);
      if (section == 1) {
        if (v[0] < last_id && id_decrease.empty()) id_decrease = in.Where();
        last_id = v[0];
      }
      auto it = point_at.find(id);
      if (section == 0) {
        if (it != point_at.end())
          return Status::Error(in.Where() + ": control point " + id + " given twice");
        ObjectPoint p;
        p.id = id;
        p.kind = PointKind::kGcp;
        p.xyz_m = Eigen::Vector3d(v[1], v[2], v[3]);
        p.sigma_m = Eigen::Vector3d(v[4], v[5], v[6]);
        p.file = path;
        p.line = 0;
        if (!(p.sigma_m.minCoeff() > 0))
          return Status::Error(in.Where() + ": control point " + id +
                               ": its sigmas must be > 0 (a fixed point is not supported)");
        point_at[id] = b.points.size();
        b.points.push_back(p);
      } else if (it == point_at.end()) {
        ObjectPoint p;
        p.id = id;
        p.kind = PointKind::kTie;
        p.xyz_m = Eigen::Vector3d(v[1], v[2], v[3]);
        p.file = path;
        point_at[id] = b.points.size();
        b.points.push_back(p);
      }
    }
  }

  // ---- Marked points: "photo id x_px y_px sx sy" until a blank line (or the end). ----
  std::map<std::pair<std::string, std::string>, int> seen;
  bool smart = false, normal = false;  // marks with sigma 0 (smart points) and with a sigma
  while (in.Next(&s) && !Blank(s)) {
    if (!Numbers(s, &v, &bad))
      return Status::Error(in.Where() + ": marked point: '" + bad + "' is not a number");
    if (v.size() < 6)
      return Status::Error(in.Where() + ": marked point (photo id x y sx sy): " +
                           std::to_string(v.size()) + " numbers, expected 6");
    // Found by photo_fuzz: a photo id beyond long overflowed the conversion (UBSan).
    const bool id_ok = std::abs(v[0]) < 1e15 && v[0] == std::floor(v[0]);
    auto im = id_ok ? image_name.find(static_cast<long>(v[0])) : image_name.end();
    if (im == image_name.end())
      return Status::Error(in.Where() + ": marked point on photo " + IdText(v[0]) +
                           ", which is not in the image list");
    const std::string pid = IdText(v[1]);
    if (!point_at.count(pid)) {
      b.dropped_marks.push_back(im->second + " " + pid + " (" + in.Where() + ")");
      continue;
    }
    ImageObservation o;
    o.image_id = im->second;
    o.point_id = pid;
    o.colrow_px = Eigen::Vector2d(v[2] - 0.5, v[3] - 0.5);
    const double sx = v[4], sy = v[5];
    if (sx < 0 || sy < 0)
      return Status::Error(in.Where() + ": marked point: negative standard deviation");
    o.sigma_px = (sx == 0 && sy == 0) ? 1.0 : 0.5 * (sx + sy);
    (sx == 0 && sy == 0 ? smart : normal) = true;
    o.file = path;
    const std::string where = in.Where();
    o.line = std::atoi(where.substr(where.rfind(':') + 1).c_str());
    if (!seen.emplace(std::make_pair(o.image_id, o.point_id), o.line).second)
      return Status::Error(where + ": point " + pid + " marked twice on image " + o.image_id);
    b.marks.push_back(o);
  }
  if (b.marks.empty()) return Status::Error(path + ": no marked points");
  if (!id_decrease.empty() && smart && normal)
    return Status::Error(id_decrease +
                         ": the object point ids decrease here and there are both normal and "
                         "smart (sigma 0) marks: DBAT renumbers the smart points in this case, "
                         "dgkit does not import such a file");
  // As DBAT (prob2dbatstruct): when some marks have sigma 0, every mark gets 1 px.
  if (smart)
    for (auto& o : b.marks) o.sigma_px = 1.0;
  return b;
}

Result<Eigen::Vector3d> ApplyDbatControlFile(const std::string& path, PhotoModelerBlock* block) {
  std::ifstream f(path);
  if (!f) return Status::Error(path + ": cannot open");
  struct Row {
    Eigen::Vector3d xyz, sd;
  };
  std::map<std::string, Row> rows;
  std::string s;
  for (int line = 1; std::getline(f, s); ++line) {
    if (!s.empty() && s.back() == '\r') s.pop_back();
    if (Blank(s) || s.find_first_not_of(" \t") == s.find('#')) continue;
    const auto fld = SplitCsvLine(s);
    const std::string where = path + ":" + std::to_string(line);
    if (fld.size() < 8)
      return Status::Error(where + ": " + std::to_string(fld.size()) +
                           " fields, expected 8 (Id, Name, X, Y, Z, sigmaX, sigmaY, sigmaZ)");
    double x[6];
    static const char* kNames[6] = {"X", "Y", "Z", "sigmaX", "sigmaY", "sigmaZ"};
    for (int k = 0; k < 6; ++k) {
      char* end = nullptr;
      x[k] = std::strtod(fld[2 + k].c_str(), &end);
      if (fld[2 + k].empty() || *end != '\0' || !std::isfinite(x[k]))
        return Status::Error(where + ": field " + kNames[k] + " '" + fld[2 + k] +
                             "' is not a number");
    }
    if (!(x[3] > 0 && x[4] > 0 && x[5] > 0))
      return Status::Error(where + ": the sigmas must be > 0");
    if (!rows.emplace(fld[0], Row{{x[0], x[1], x[2]}, {x[3], x[4], x[5]}}).second)
      return Status::Error(where + ": id " + fld[0] + " given twice");
  }
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& p : block->points) {
    if (p.kind != PointKind::kGcp) continue;
    auto it = rows.find(p.id);
    if (it == rows.end())
      return Status::Error(path + ": control point " + p.id + " of the export is not in the file");
    offset += p.xyz_m - it->second.xyz;
    ++n;
  }
  if (n == 0) return Status::Error(path + ": the export has no control points");
  offset /= n;
  for (auto& p : block->points) {
    if (p.kind != PointKind::kGcp) continue;
    const Row& r = rows.at(p.id);
    p.xyz_m = r.xyz + offset;
    p.sigma_m = r.sd;
    p.file = path;
  }
  return offset;
}

}  // namespace dgkit::photo
