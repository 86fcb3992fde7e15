// Readers of calibrate.json and verify.json (inputs.hpp): strict about what the report needs,
// tolerant of every other key.
#include "dgkit/report/inputs.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace dgkit::report {

namespace {

using nlohmann::json;

// Reads values out of one JSON document, remembering the first error with the key's path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  bool ok() const { return error_.empty(); }
  Status status() const { return ok() ? Status::Ok() : Status::Error(error_); }

  void Fail(const std::string& key, const std::string& reason) {
    if (error_.empty()) error_ = file_ + ": key '" + key + "': " + reason;
  }

  const json* Need(const json& obj, const std::string& name, const std::string& path) {
    if (!obj.is_object()) {
      Fail(Parent(path), "expected an object");
      return nullptr;
    }
    auto it = obj.find(name);
    if (it == obj.end()) {
      Fail(path, "missing");
      return nullptr;
    }
    return &*it;
  }
  static const json* Find(const json& obj, const std::string& name) {
    if (!obj.is_object()) return nullptr;
    auto it = obj.find(name);
    return it == obj.end() ? nullptr : &*it;
  }

  std::optional<double> Number(const json& v, const std::string& path) {
    if (!v.is_number()) {
      Fail(path, std::string("expected a number, got ") + v.type_name());
      return std::nullopt;
    }
    const double d = v.get<double>();
    if (!std::isfinite(d)) {
      Fail(path, "not a finite number");
      return std::nullopt;
    }
    return d;
  }
  double NeedNumber(const json& obj, const std::string& name, const std::string& path) {
    const json* v = Need(obj, name, path);
    if (!v) return 0;
    return Number(*v, path).value_or(0);
  }
  // Absent or null: empty.
  std::optional<double> OptNumber(const json& obj, const std::string& name,
                                  const std::string& path) {
    const json* v = Find(obj, name);
    if (!v || v->is_null()) return std::nullopt;
    return Number(*v, path);
  }
  std::optional<int> OptInt(const json& obj, const std::string& name, const std::string& path) {
    const json* v = Find(obj, name);
    if (!v || v->is_null()) return std::nullopt;
    if (!v->is_number_integer() && !v->is_number_unsigned()) {
      Fail(path, std::string("expected an integer, got ") + v->type_name());
      return std::nullopt;
    }
    return v->get<int>();
  }
  std::string NeedString(const json& obj, const std::string& name, const std::string& path) {
    const json* v = Need(obj, name, path);
    if (!v) return {};
    return String(*v, path);
  }
  std::string String(const json& v, const std::string& path) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();  // ids written as numbers
    Fail(path, std::string("expected a string, got ") + v.type_name());
    return {};
  }
  std::string OptString(const json& obj, const std::string& name, const std::string& path) {
    const json* v = Find(obj, name);
    if (!v || v->is_null()) return {};
    return String(*v, path);
  }
  Eigen::Vector3d Vec3(const json& v, const std::string& path) {
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    if (!v.is_array() || v.size() != 3) {
      Fail(path, "expected an array of 3 numbers");
      return out;
    }
    for (int k = 0; k < 3; ++k)
      out[k] = Number(v[k], path + "[" + std::to_string(k) + "]").value_or(0);
    return out;
  }
  Eigen::Vector3d NeedVec3(const json& obj, const std::string& name, const std::string& path) {
    const json* v = Need(obj, name, path);
    return v ? Vec3(*v, path) : Eigen::Vector3d::Zero();
  }
  const json* OptArray(const json& obj, const std::string& name, const std::string& path) {
    const json* v = Find(obj, name);
    if (!v || v->is_null()) return nullptr;
    if (!v->is_array()) {
      Fail(path, std::string("expected an array, got ") + v->type_name());
      return nullptr;
    }
    return v;
  }

 private:
  static std::string Parent(const std::string& path) {
    const size_t dot = path.find_last_of(".[");
    return dot == std::string::npos ? std::string("(top level)") : path.substr(0, dot);
  }
  std::string file_;
  std::string error_;
};

Result<json> ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  try {
    return json::parse(s.str());
  } catch (const json::parse_error& e) {
    // e.what() repeats the byte; keep nlohmann's reason after its "parse error ...: " prefix.
    std::string what = e.what();
    const size_t colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    return Status::Error(path + ": byte " + std::to_string(e.byte) + ": not JSON: " + what);
  } catch (const json::exception& e) {
    // Found by calib_fuzz: a number too large for a double is out_of_range, not parse_error.
    return Status::Error(path + ": not JSON: " + e.what());
  }
}

std::vector<LeftOut> ReadLeftOut(Reader& r, const json& j, const std::string& name,
                                 const char* id_key) {
  std::vector<LeftOut> out;
  const json* a = r.OptArray(j, name, name);
  if (!a) return out;
  for (size_t i = 0; i < a->size(); ++i) {
    const std::string p = name + "[" + std::to_string(i) + "]";
    LeftOut l;
    l.id = r.NeedString((*a)[i], id_key, p + "." + id_key);
    l.reason = r.OptString((*a)[i], "reason", p + ".reason");
    out.push_back(l);
  }
  return out;
}

void ReadStats(Reader& r, const json& j, const std::string& prefix, bool need_count,
               ErrorStats* s) {
  const std::string pre = prefix.empty() ? "" : prefix + ".";
  if (need_count) {
    const json* c = r.Need(j, "count", pre + "count");
    if (c) s->count = r.OptInt(j, "count", pre + "count");
  } else {
    s->count = r.OptInt(j, "count", pre + "count");
  }
  for (int a = 0; a < 5; ++a) {
    const std::string k = kAxisKey[a];
    const bool planar = a >= k2d;
    const std::string avg = "avg_" + k + "_m", sd = "std_" + k + "_m", rms = "rms_" + k + "_m";
    if (planar) {
      s->avg_m[a] = r.OptNumber(j, avg, pre + avg);
      s->std_m[a] = r.OptNumber(j, sd, pre + sd);
    } else {
      s->avg_m[a] = r.NeedNumber(j, avg, pre + avg);
      s->std_m[a] = r.NeedNumber(j, sd, pre + sd);
    }
    s->rms_m[a] = r.NeedNumber(j, rms, pre + rms);
  }
}

}  // namespace

Result<CalibrateSummary> ParseCalibrate(const json& j, const std::string& file) {
  Reader r(file);
  CalibrateSummary c;
  c.file = file;
  if (!j.is_object()) return Status::Error(file + ": key '(top level)': expected an object");
  c.flight = r.OptString(j, "flight", "flight");
  if (const json* im = Reader::Find(j, "images"); im && im->is_object()) {
    c.images_events = r.OptInt(*im, "events", "images.events");
    c.images_eops = r.OptInt(*im, "eops", "images.eops");
    c.images_used = r.OptInt(*im, "used", "images.used");
  }
  c.left_out = ReadLeftOut(r, j, "left_out", "image_id");
  const json* m = r.Need(j, "methods", "methods");
  if (m && !m->is_object()) r.Fail("methods", "expected an object");
  if (m && m->is_object()) {
    if (m->empty()) r.Fail("methods", "no method in it");
    std::vector<std::string> names = {"traditional", "paper", "rigorous"};
    for (auto it = m->begin(); it != m->end(); ++it)
      if (it.key() != "traditional" && it.key() != "paper" && it.key() != "rigorous")
        names.push_back(it.key());
    for (const std::string& name : names) {
      const json* mj = Reader::Find(*m, name);
      if (!mj) continue;
      const std::string p = "methods." + name;
      if (!mj->is_object()) {
        r.Fail(p, "expected an object");
        break;
      }
      MethodResult mr;
      mr.method = name;
      mr.dt_s = r.OptNumber(*mj, "dt_s", p + ".dt_s");
      mr.sd_dt_s = r.OptNumber(*mj, "sd_dt_s", p + ".sd_dt_s");
      mr.lever_arm_b_m = r.NeedVec3(*mj, "lever_arm_b_m", p + ".lever_arm_b_m");
      mr.sd_lever_arm_b_m = r.NeedVec3(*mj, "sd_lever_arm_b_m", p + ".sd_lever_arm_b_m");
      mr.boresight_deg = r.NeedVec3(*mj, "boresight_deg", p + ".boresight_deg");
      mr.sd_boresight_deg = r.NeedVec3(*mj, "sd_boresight_deg", p + ".sd_boresight_deg");
      mr.sigma0 = r.OptNumber(*mj, "sigma0", p + ".sigma0");
      // `dgkit calibrate` lists the outliers' image ids (docs/calib.md §5); a count is accepted
      // too.
      if (const json* o = r.Find(*mj, "outliers"); o && o->is_array()) {
        mr.outliers = static_cast<int>(o->size());
      } else {
        mr.outliers = r.OptInt(*mj, "outliers", p + ".outliers");
      }
      c.methods.push_back(mr);
    }
  }
  if (const json* pi = r.OptArray(j, "per_image", "per_image")) {
    for (size_t i = 0; i < pi->size(); ++i) {
      const std::string p = "per_image[" + std::to_string(i) + "]";
      const json& e = (*pi)[i];
      PerImageLeverArm pl;
      pl.image_id = r.NeedString(e, "image_id", p + ".image_id");
      pl.t_trigger_gps_s = r.OptNumber(e, "t_trigger_gps_s", p + ".t_trigger_gps_s");
      if (const json* la = Reader::Find(e, "lever_arm_b_m"); la && !la->is_null()) {
        if (!la->is_object()) {
          r.Fail(p + ".lever_arm_b_m", "expected an object of methods");
        } else {
          for (auto it = la->begin(); it != la->end(); ++it)
            if (!it.value().is_null())
              pl.lever_arm_b_m[it.key()] = r.Vec3(it.value(), p + ".lever_arm_b_m." + it.key());
        }
      }
      if (!r.ok()) break;
      c.per_image.push_back(pl);
    }
  }
  if (const json* ob = Reader::Find(j, "observability"); ob && ob->is_object()) {
    if (const json* w = Reader::Find(*ob, "warning"); w && !w->is_null()) {
      if (!w->is_boolean())
        r.Fail("observability.warning",
               std::string("expected true or false, got ") + w->type_name());
      else
        c.observability_warning = w->get<bool>();
    }
    c.observability_message = r.OptString(*ob, "message", "observability.message");
  }
  if (!r.ok()) return r.status();
  return c;
}

Result<CalibrateSummary> ReadCalibrate(const std::string& path) {
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  return ParseCalibrate(*j, path);
}

Result<VerifySummary> ParseVerify(const json& j, const std::string& file) {
  Reader r(file);
  VerifySummary v;
  v.file = file;
  if (!j.is_object()) return Status::Error(file + ": key '(top level)': expected an object");
  ReadStats(r, j, "", true, &v.stats);
  if (const json* f = Reader::Find(j, "floor"); f && !f->is_null()) {
    if (!f->is_object()) {
      r.Fail("floor", std::string("expected an object, got ") + f->type_name());
    } else {
      ErrorStats fl;
      ReadStats(r, *f, "floor", false, &fl);
      v.floor = fl;
    }
  }
  if (const json* pts = r.OptArray(j, "points", "points")) {
    for (size_t i = 0; i < pts->size() && r.ok(); ++i) {
      const std::string p = "points[" + std::to_string(i) + "]";
      const json& e = (*pts)[i];
      CheckPointError c;
      c.point_id = r.NeedString(e, "point_id", p + ".point_id");
      c.rays = r.OptInt(e, "rays", p + ".rays");
      c.err_enu_m = {r.NeedNumber(e, "e_err_m", p + ".e_err_m"),
                     r.NeedNumber(e, "n_err_m", p + ".n_err_m"),
                     r.NeedNumber(e, "u_err_m", p + ".u_err_m")};
      auto se = r.OptNumber(e, "sd_e_m", p + ".sd_e_m");
      auto sn = r.OptNumber(e, "sd_n_m", p + ".sd_n_m");
      auto su = r.OptNumber(e, "sd_u_m", p + ".sd_u_m");
      if (se && sn && su) c.sd_enu_m = Eigen::Vector3d(*se, *sn, *su);
      auto pe = r.OptNumber(e, "e_m", p + ".e_m");
      auto pn = r.OptNumber(e, "n_m", p + ".n_m");
      if (pe && pn) c.en_m = Eigen::Vector2d(*pe, *pn);
      v.points.push_back(c);
    }
  }
  v.not_verified = ReadLeftOut(r, j, "not_verified", "point_id");
  if (const json* b = r.OptArray(j, "budget", "budget")) {
    for (size_t i = 0; i < b->size() && r.ok(); ++i) {
      const std::string p = "budget[" + std::to_string(i) + "]";
      BudgetTerm t;
      t.term = r.NeedString((*b)[i], "term", p + ".term");
      for (int a = 0; a < 5; ++a) {
        const std::string k = std::string(kAxisKey[a]) + "_m";
        t.impact_m[a] = r.NeedNumber((*b)[i], k, p + "." + k);
      }
      v.budget.push_back(t);
    }
  }
  if (!r.ok()) return r.status();
  return v;
}

Result<VerifySummary> ReadVerify(const std::string& path) {
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  return ParseVerify(*j, path);
}

}  // namespace dgkit::report
