// IMU text inputs (docs/ins.md, "IMU input files").
#include "dgkit/ins/imu_text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "dgkit/common/gps_seconds.hpp"

namespace dgkit::ins {

namespace {

std::vector<std::string> Tokens(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool ParseNum(const std::string& s, double* v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*v);
}

// Seven numbers per line: time and two vectors.
Result<io::ImuSeries> ReadSeven(const std::string& path, const ImuTextOptions& o, bool rates) {
  std::ifstream f(path);
  if (!f) return Status::Error(path + ": cannot open");
  io::ImuSeries imu;
  imu.source = path;
  std::string line;
  int line_no = 0;
  bool have_prev = false;
  GpsTime t_prev;
  static const char* kNames[7] = {"time", "x1", "y1", "z1", "x2", "y2", "z2"};
  while (std::getline(f, line)) {
    ++line_no;
    const auto tok = Tokens(line);
    if (tok.empty() || tok[0][0] == '#' || tok[0][0] == '%') continue;
    if (tok.size() < 7)
      return Status::Error(path + ":" + std::to_string(line_no) + ": " +
                           std::to_string(tok.size()) + " fields, expected 7 (time, 3 + 3)");
    double v[7];
    for (int i = 0; i < 7; ++i)
      if (!ParseNum(tok[i], &v[i]))
        return Status::Error(path + ":" + std::to_string(line_no) + ": field " +
                             std::to_string(i + 1) + " (" + kNames[i] + "): not a number: '" +
                             tok[i] + "'");
    if (!(o.gps_week >= 0 ? TowSecondsInRange(v[0]) : GpsSecondsInRange(v[0])))
      return Status::Error(path + ":" + std::to_string(line_no) + ": field 1 (time): " + tok[0] +
                           (o.gps_week >= 0 ? " s is not a GPS time of week (0 to 604800 s)"
                                            : " s is not a GPS time (0 to 9e9 s)"));
    const GpsTime t =
        o.gps_week >= 0 ? FromWeekTowSeconds(o.gps_week, v[0]) : GpsTime::FromSeconds(v[0]);
    if (have_prev && !(t_prev < t))
      return Status::Error(path + ":" + std::to_string(line_no) + ": field 1 (time): " + tok[0] +
                           " s does not follow the previous sample (time going backwards or "
                           "repeated)");
    const Eigen::Vector3d a(v[1], v[2], v[3]), b(v[4], v[5], v[6]);
    if (rates && !have_prev) {
      have_prev = true;
      t_prev = t;
      continue;
    }
    io::ImuSample s;
    s.t = t;
    s.dt_s = have_prev ? static_cast<double>(t - t_prev) * 1e-9 : 0.0;
    const double scale = rates ? s.dt_s : 1.0;
    s.dtheta_b_rad = o.R_sens_b * a * scale;
    s.dv_b_mps = o.R_sens_b * b * scale;
    imu.samples.push_back(s);
    have_prev = true;
    t_prev = t;
  }
  if (imu.samples.size() < 2) return Status::Error(path + ": fewer than 2 IMU samples");
  // The first increment's interval: the nominal period.
  imu.nominal_rate_hz = o.nominal_rate_hz;
  if (Status st = CheckImuSeries(&imu); !st.ok()) return st;
  const double T = 1.0 / imu.nominal_rate_hz;
  if (imu.samples[0].dt_s == 0) imu.samples[0].dt_s = T;
  // After a gap a sample's increment covers its own interval (one period), as a logger's would:
  // rates × the whole gap would double-count it; the INS bridges the gap itself.
  for (auto& s : imu.samples) {
    if (!s.flagged || s.dt_s <= 1.5 * T) continue;
    if (rates) {
      s.dtheta_b_rad *= T / s.dt_s;
      s.dv_b_mps *= T / s.dt_s;
    }
    s.dt_s = T;
  }
  return imu;
}

}  // namespace

Status CheckImuSeries(io::ImuSeries* imu) {
  auto& v = imu->samples;
  if (v.size() < 2) return Status::Error(imu->source + ": fewer than 2 IMU samples");
  std::vector<double> dts;
  dts.reserve(v.size());
  for (size_t k = 1; k < v.size(); ++k) {
    if (!(v[k - 1].t < v[k].t))
      return Status::Error(imu->source + ": sample " + std::to_string(k) + " (t " +
                           std::to_string(v[k].t.seconds()) +
                           " s): time does not increase (going backwards or repeated)");
    if (!v[k].dtheta_b_rad.allFinite() || !v[k].dv_b_mps.allFinite())
      return Status::Error(imu->source + ": sample " + std::to_string(k) + ": not finite");
    dts.push_back(static_cast<double>(v[k].t - v[k - 1].t) * 1e-9);
  }
  if (imu->nominal_rate_hz <= 0) {
    std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
    imu->nominal_rate_hz = 1.0 / dts[dts.size() / 2];
  }
  const double T = 1.0 / imu->nominal_rate_hz;
  if (imu->gaps.empty()) {
    for (size_t k = 1; k < v.size(); ++k) {
      const double dt = static_cast<double>(v[k].t - v[k - 1].t) * 1e-9;
      if (dt > 1.5 * T) {
        imu->gaps.push_back({v[k - 1].t, v[k].t, static_cast<uint64_t>(std::llround(dt / T)) - 1});
        v[k].flagged = true;
      }
    }
  }
  return Status::Ok();
}

Result<io::ImuSeries> ReadIncrementText(const std::string& path, const ImuTextOptions& o) {
  return ReadSeven(path, o, false);
}

Result<io::ImuSeries> ReadRateText(const std::string& path, const ImuTextOptions& o) {
  return ReadSeven(path, o, true);
}

Status WriteIncrementText(const std::string& path, const io::ImuSeries& imu, int gps_week) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return Status::Error(path + ": cannot open for writing");
  for (const auto& s : imu.samples) {
    const double t = gps_week >= 0
                         ? static_cast<double>(s.t.ns - FromWeekTow(gps_week, 0).ns) * 1e-9
                         : s.t.seconds();
    std::fprintf(f, "%.9f %.17g %.17g %.17g %.17g %.17g %.17g\n", t, s.dtheta_b_rad.x(),
                 s.dtheta_b_rad.y(), s.dtheta_b_rad.z(), s.dv_b_mps.x(), s.dv_b_mps.y(),
                 s.dv_b_mps.z());
  }
  if (std::fclose(f) != 0) return Status::Error(path + ": write failed");
  return Status::Ok();
}

Result<io::ImuSeries> ReadDgsimImuCsv(const std::string& csv_path, double first_t_gps_s,
                                      double period_s, const ImuTextOptions& o) {
  std::ifstream f(csv_path);
  if (!f) return Status::Error(csv_path + ": cannot open");
  std::string line;
  if (!std::getline(f, line)) return Status::Error(csv_path + ":1: empty file");
  const auto header = Tokens(line);
  auto col = [&](const std::string& n) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == n) return static_cast<int>(i);
    return -1;
  };
  const int iseq = col("seq");
  const int ith[3] = {col("dtheta_x_rad"), col("dtheta_y_rad"), col("dtheta_z_rad")};
  const int idv[3] = {col("dv_x_mps"), col("dv_y_mps"), col("dv_z_mps")};
  for (int c : {iseq, ith[0], ith[1], ith[2], idv[0], idv[1], idv[2]})
    if (c < 0)
      return Status::Error(csv_path + ":1: missing a column (seq, dtheta_*_rad, dv_*_mps)");
  io::ImuSeries imu;
  imu.source = csv_path;
  imu.nominal_rate_hz = o.nominal_rate_hz > 0 ? o.nominal_rate_hz : 1.0 / period_s;
  int line_no = 1;
  const GpsTime t_first = GpsTime::FromSeconds(first_t_gps_s);
  while (std::getline(f, line)) {
    ++line_no;
    const auto tok = Tokens(line);
    if (tok.empty()) continue;
    double seq, th[3], dv[3];
    bool ok = static_cast<int>(tok.size()) == static_cast<int>(header.size()) &&
              ParseNum(tok[iseq], &seq);
    for (int i = 0; i < 3 && ok; ++i)
      ok = ParseNum(tok[ith[i]], &th[i]) && ParseNum(tok[idv[i]], &dv[i]);
    if (!ok) return Status::Error(csv_path + ":" + std::to_string(line_no) + ": bad row");
    io::ImuSample s;
    s.t = t_first + std::llround((seq - 1) * period_s * 1e9);  // seq 1 is the first sample
    s.dt_s = period_s;
    s.dtheta_b_rad = o.R_sens_b * Eigen::Vector3d(th[0], th[1], th[2]);
    s.dv_b_mps = o.R_sens_b * Eigen::Vector3d(dv[0], dv[1], dv[2]);
    imu.samples.push_back(s);
  }
  if (Status st = CheckImuSeries(&imu); !st.ok()) return st;
  return imu;
}

}  // namespace dgkit::ins
