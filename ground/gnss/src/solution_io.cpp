// RTKLIB-layout .pos files with ECEF coordinates (docs/gnss.md, "Solution files").
#include "dgkit/gnss/solution_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "dgkit/common/rotation.hpp"
#include "dgkit/gnss/models.hpp"
#include "rinex_internal.hpp"
#include "text_fields.hpp"

namespace dgkit::gnss {

namespace {

// Time rounded to `decimals` digits as "yyyy/mm/dd hh:mm:ss.sss" (GPST).
std::string CalendarText(GpsTime t, int decimals) {
  int64_t unit = 1;
  for (int i = 0; i < 9 - decimals; ++i) unit *= 10;
  const int64_t ns = (t.ns >= 0 ? (t.ns + unit / 2) / unit : -((-t.ns + unit / 2) / unit)) * unit;
  const CalendarTime c = ToGpsCalendar(GpsTime{ns});
  char buf[48];
  std::snprintf(buf, sizeof buf, "%04d/%02d/%02d %02d:%02d:%02d.%0*lld", c.year, c.month, c.day,
                c.hour, c.minute, c.second, decimals, static_cast<long long>(c.nanosecond / unit));
  return buf;
}

std::string WeekTowText(GpsTime t) {
  const int64_t ns = (t.ns + 500'000) / 1'000'000 * 1'000'000;
  const GpsWeekTime wt = ToWeekTow(GpsTime{ns});
  char buf[48];
  std::snprintf(buf, sizeof buf, "%4d %10.3f", wt.week, wt.tow_seconds());
  return buf;
}

double SignedSqrt(double v) {
  return v < 0 ? -std::sqrt(-v) : std::sqrt(v);
}

}  // namespace

std::string FormatPos(const std::vector<PvtSolution>& sols, const PosWriteOptions& o) {
  std::string out;
  out += "% program   : " + o.program + "\n";
  for (const std::string& f : o.input_files) out += "% inp file  : " + f + "\n";
  if (!sols.empty()) {
    auto line = [&out](const char* what, GpsTime t) {
      const GpsWeekTime wt = ToWeekTow(t);
      char buf[96];
      std::snprintf(buf, sizeof buf, "%% %s : %s GPST (week%04d %8.1fs)\n", what,
                    CalendarText(t, 1).c_str(), wt.week, std::round(wt.tow_seconds() * 10) / 10);
      out += buf;
    };
    line("obs start", sols.front().t);
    line("obs end  ", sols.back().t);
  }
  out += "%\n";
  out += "% (x/y/z-ecef=WGS84,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n";
  out += o.time_format == PosTimeFormat::kCalendar ? "%  GPST                      x-ecef(m)"
                                                   : "%  GPST              x-ecef(m)";
  out +=
      "      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  "
      "sdzx(m) age(s)  ratio\n";
  char buf[256];
  for (const PvtSolution& s : sols) {
    const Eigen::Matrix3d& c = s.cov_r_e_m2;
    const std::string t =
        o.time_format == PosTimeFormat::kCalendar ? CalendarText(s.t, 3) : WeekTowText(s.t);
    std::snprintf(
        buf, sizeof buf,
        "%s %14.4f %14.4f %14.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f\n",
        t.c_str(), s.r_e_m.x(), s.r_e_m.y(), s.r_e_m.z(), static_cast<int>(s.quality), s.num_sats,
        std::sqrt(std::max(c(0, 0), 0.0)), std::sqrt(std::max(c(1, 1), 0.0)),
        std::sqrt(std::max(c(2, 2), 0.0)), SignedSqrt(c(0, 1)), SignedSqrt(c(1, 2)),
        SignedSqrt(c(2, 0)), s.age_s, s.ratio);
    out += buf;
  }
  return out;
}

Status WritePos(const std::string& path, const std::vector<PvtSolution>& sols,
                const PosWriteOptions& options) {
  return internal::WriteWholeFile(path, FormatPos(sols, options));
}

std::string FormatSolutionCsv(const std::vector<PvtSolution>& sols) {
  std::string out =
      "gps_week,gps_tow_s,x_m,y_m,z_m,lat_deg,lon_deg,h_m,sd_e_m,sd_n_m,sd_u_m,q,ns,ratio,age_s,"
      "vx_mps,vy_mps,vz_mps,pdop\n";
  char buf[384];
  for (const PvtSolution& s : sols) {
    const int64_t ms_ns = (s.t.ns + 500'000) / 1'000'000 * 1'000'000;
    const GpsWeekTime wt = ToWeekTow(GpsTime{ms_ns});
    const Geodetic g = EcefToGeodetic(s.r_e_m);
    const Eigen::Matrix3d r_enu_e = rot::ReneFromLatLon(g.lat_rad, g.lon_rad);
    const Eigen::Matrix3d c_enu = r_enu_e.transpose() * s.cov_r_e_m2 * r_enu_e;
    char vel[96] = ",,";
    if (s.has_velocity)
      std::snprintf(vel, sizeof vel, "%.4f,%.4f,%.4f", s.v_e_mps.x(), s.v_e_mps.y(), s.v_e_mps.z());
    std::snprintf(buf, sizeof buf,
                  "%d,%.3f,%.4f,%.4f,%.4f,%.9f,%.9f,%.4f,%.4f,%.4f,%.4f,%d,%d,%.1f,%.2f,%s,%.2f\n",
                  wt.week, wt.tow_seconds(), s.r_e_m.x(), s.r_e_m.y(), s.r_e_m.z(),
                  rot::RadToDeg(g.lat_rad), rot::RadToDeg(g.lon_rad), g.h_m,
                  std::sqrt(std::max(c_enu(0, 0), 0.0)), std::sqrt(std::max(c_enu(1, 1), 0.0)),
                  std::sqrt(std::max(c_enu(2, 2), 0.0)), static_cast<int>(s.quality), s.num_sats,
                  s.ratio, s.age_s, vel, s.pdop);
    out += buf;
  }
  return out;
}

Status WriteSolutionCsv(const std::string& path, const std::vector<PvtSolution>& sols) {
  return internal::WriteWholeFile(path, FormatSolutionCsv(sols));
}

Result<std::vector<PosRecord>> ReadPos(const std::string& path) {
  auto text = internal::ReadWholeFile(path);
  if (!text.ok()) return text.status();
  std::vector<PosRecord> rows;
  internal::LineReader lines(*text);
  std::string_view line;
  while (lines.Next(&line)) {
    if (internal::IsBlank(line) || line[0] == '%') continue;
    // Split on blanks.
    std::vector<std::string_view> f;
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && line[i] == ' ') ++i;
      const size_t b = i;
      while (i < line.size() && line[i] != ' ') ++i;
      if (i > b) f.push_back(line.substr(b, i - b));
    }
    auto err = [&](const char* field, const std::string& why) {
      return internal::FieldError(path, lines.line_no(), field, why);
    };
    if (f.size() < 15) return err("line", "expected 15 columns, found " + std::to_string(f.size()));
    PosRecord r;
    size_t k = 0;
    if (f[0].find('/') != std::string_view::npos) {
      int y, mo, d, h, mi;
      double sec;
      const std::string ts = std::string(f[0]) + " " + std::string(f[1]);
      if (std::sscanf(ts.c_str(), "%d/%d/%d %d:%d:%lf", &y, &mo, &d, &h, &mi, &sec) != 6) {
        return err("GPST", "not a date and time: '" + ts + "'");
      }
      auto t = internal::GpsFromFields(y, mo, d, h, mi, sec);
      if (!t) return err("GPST", "not a valid date and time: '" + ts + "'");
      r.t = *t;
    } else {
      auto w = internal::ParseInt(f[0]);
      auto tow = internal::ParseDecimal(f[1]);
      if (!w || !tow) return err("GPST", "not 'week tow'");
      r.t = FromWeekTowSeconds(static_cast<int32_t>(*w), *tow);
    }
    k = 2;
    const char* names[13] = {"x-ecef", "y-ecef", "z-ecef", "Q",    "ns",  "sdx",  "sdy",
                             "sdz",    "sdxy",   "sdyz",   "sdzx", "age", "ratio"};
    double v[13];
    for (int j = 0; j < 13; ++j, ++k) {
      auto x = internal::ParseDecimal(f[k]);
      if (!x) return err(names[j], "not a number: '" + std::string(f[k]) + "'");
      v[j] = *x;
    }
    r.r_e_m = {v[0], v[1], v[2]};
    r.q = static_cast<int>(v[3]);
    r.ns = static_cast<int>(v[4]);
    for (int j = 0; j < 6; ++j) r.sd[j] = v[5 + j];
    r.age_s = v[11];
    r.ratio = v[12];
    rows.push_back(r);
  }
  return rows;
}

nlohmann::json SolutionSummaryJson(const std::vector<PvtSolution>& sols, uint64_t epochs) {
  nlohmann::json j;
  j["epochs"] = epochs;
  j["solutions"] = sols.size();
  int by_q[7] = {};
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double ratio = 0;
  for (const PvtSolution& s : sols) {
    ++by_q[static_cast<int>(s.quality)];
    mean += s.r_e_m;
    ratio += s.ratio;
  }
  j["fixed"] = by_q[1];
  j["float"] = by_q[2];
  j["dgps"] = by_q[4];
  j["single"] = by_q[5];
  if (!sols.empty()) {
    mean /= static_cast<double>(sols.size());
    Eigen::Vector3d var = Eigen::Vector3d::Zero();
    for (const PvtSolution& s : sols) var += (s.r_e_m - mean).cwiseAbs2();
    var /= static_cast<double>(sols.size());
    j["mean_ecef_m"] = {mean.x(), mean.y(), mean.z()};
    j["std_ecef_m"] = {std::sqrt(var.x()), std::sqrt(var.y()), std::sqrt(var.z())};
    j["mean_ratio"] = ratio / static_cast<double>(sols.size());
    j["first"] = FormatIso(ToGpsCalendar(sols.front().t));
    j["last"] = FormatIso(ToGpsCalendar(sols.back().t));
  }
  return j;
}

}  // namespace dgkit::gnss
