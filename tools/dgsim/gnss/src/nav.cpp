// RINEX navigation reader/writer and ephemeris time shift for dgsim (see nav.hpp).
#include "dgsim/gnss/nav.hpp"

#include "dgsim/gnss/models.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace dgsim::gnss {
namespace {

std::string Trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

class LineParser {
 public:
  LineParser(std::string path) : path_(std::move(path)) {}
  // Parses a Fortran real (D or E exponent) at columns [col, col+width); blank is 0.
  bool Real(const std::string& line, int line_no, size_t col, size_t width, const char* field,
            double* out, Status* status) const {
    std::string s = col < line.size() ? Trim(line.substr(col, width)) : "";
    if (s.empty()) {
      *out = 0.0;
      return true;
    }
    for (char& c : s)
      if (c == 'D' || c == 'd') c = 'E';
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(*out)) {
      *status = Status::Error(path_ + ":" + std::to_string(line_no) + ": field " + field +
                              ": not a number: '" + s + "'");
      return false;
    }
    return true;
  }
  bool Int(const std::string& line, int line_no, size_t col, size_t width, const char* field,
           int* out, Status* status) const {
    double v = 0;
    if (!Real(line, line_no, col, width, field, &v, status)) return false;
    if (v != std::floor(v)) {
      *status = Status::Error(path_ + ":" + std::to_string(line_no) + ": field " + field +
                              ": not an integer");
      return false;
    }
    *out = static_cast<int>(v);
    return true;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

Result<NavData> ReadRinexNav(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::Error(path + ": cannot open RINEX navigation file");
  LineParser p(path);
  Status st;
  NavData nav;
  std::string line;
  int line_no = 0;
  double version = 0;
  bool end_of_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    std::string label = line.size() > 60 ? Trim(line.substr(60)) : "";
    if (line_no == 1) {
      if (label != "RINEX VERSION / TYPE")
        return Status::Error(path + ":1: field RINEX VERSION / TYPE: missing");
      if (!p.Real(line, 1, 0, 9, "RINEX version", &version, &st)) return st;
      char type = line.size() > 20 ? line[20] : ' ';
      if (type != 'N')
        return Status::Error(path + ":1: field file type: '" + std::string(1, type) +
                             "' is not a navigation file (N)");
      if (version >= 3.0 && line.size() > 40 && line[40] != 'G' && line[40] != 'M')
        return Status::Error(path + ":1: field satellite system: no GPS records");
      if (version < 2.0 || version >= 5.0)
        return Status::Error(path + ":1: field RINEX version: unsupported " +
                             std::to_string(version));
      continue;
    }
    if (label == "END OF HEADER") {
      end_of_header = true;
      break;
    }
    auto& h = nav.header;
    if (label == "ION ALPHA" || label == "ION BETA") {
      auto& a = label == "ION ALPHA" ? h.iono_alpha : h.iono_beta;
      for (int i = 0; i < 4; ++i)
        if (!p.Real(line, line_no, 2 + 12 * i, 12, label.c_str(), &a[i], &st)) return st;
      h.has_iono = true;
    } else if (label == "IONOSPHERIC CORR") {
      std::string kind = line.substr(0, 4);
      if (kind == "GPSA" || kind == "GPSB") {
        auto& a = kind == "GPSA" ? h.iono_alpha : h.iono_beta;
        for (int i = 0; i < 4; ++i)
          if (!p.Real(line, line_no, 5 + 12 * i, 12, "IONOSPHERIC CORR", &a[i], &st)) return st;
        h.has_iono = true;
      }
    } else if (label == "DELTA-UTC: A0,A1,T,W") {
      if (!p.Real(line, line_no, 3, 19, "A0", &h.utc_a0_s, &st) ||
          !p.Real(line, line_no, 22, 19, "A1", &h.utc_a1_s_per_s, &st) ||
          !p.Int(line, line_no, 41, 9, "T", &h.utc_tot_s, &st) ||
          !p.Int(line, line_no, 50, 9, "W", &h.utc_wnt, &st))
        return st;
      h.has_utc = true;
    } else if (label == "TIME SYSTEM CORR" && line.substr(0, 4) == "GPUT") {
      if (!p.Real(line, line_no, 5, 17, "A0", &h.utc_a0_s, &st) ||
          !p.Real(line, line_no, 22, 16, "A1", &h.utc_a1_s_per_s, &st) ||
          !p.Int(line, line_no, 38, 7, "T", &h.utc_tot_s, &st) ||
          !p.Int(line, line_no, 45, 5, "W", &h.utc_wnt, &st))
        return st;
      h.has_utc = true;
    } else if (label == "LEAP SECONDS") {
      if (!p.Int(line, line_no, 0, 6, "LEAP SECONDS", &h.leap_seconds, &st)) return st;
    }
  }
  if (!end_of_header)
    return Status::Error(path + ":" + std::to_string(line_no) + ": END OF HEADER missing");
  if (nav.header.has_utc && nav.header.utc_wnt < 1024) {
    // RINEX 2 gives the UTC week as broadcast (mod 1024 or full); resolved below from the data.
  }

  const bool v3 = version >= 3.0;
  const size_t c0 = v3 ? 23 : 22;  // first data column of the epoch line
  const size_t o0 = v3 ? 4 : 3;    // first data column of the orbit lines
  while (std::getline(in, line)) {
    ++line_no;
    if (Trim(line).empty()) continue;
    int rec_line = line_no;
    int prn = 0, year = 0, month = 0, day = 0, hour = 0, minute = 0;
    double second = 0;
    bool gps = true;
    if (v3) {
      char sys = line[0];
      gps = sys == 'G';
      if (!p.Int(line, line_no, 1, 2, "PRN", &prn, &st) ||
          !p.Int(line, line_no, 4, 4, "year", &year, &st) ||
          !p.Int(line, line_no, 9, 2, "month", &month, &st) ||
          !p.Int(line, line_no, 12, 2, "day", &day, &st) ||
          !p.Int(line, line_no, 15, 2, "hour", &hour, &st) ||
          !p.Int(line, line_no, 18, 2, "minute", &minute, &st) ||
          !p.Real(line, line_no, 21, 2, "second", &second, &st))
        return st;
    } else {
      if (!p.Int(line, line_no, 0, 2, "PRN", &prn, &st) ||
          !p.Int(line, line_no, 2, 3, "year", &year, &st) ||
          !p.Int(line, line_no, 5, 3, "month", &month, &st) ||
          !p.Int(line, line_no, 8, 3, "day", &day, &st) ||
          !p.Int(line, line_no, 11, 3, "hour", &hour, &st) ||
          !p.Int(line, line_no, 14, 3, "minute", &minute, &st) ||
          !p.Real(line, line_no, 17, 5, "second", &second, &st))
        return st;
      year += year < 80 ? 2000 : 1900;
    }
    // Record length: GPS 8 lines; other systems in a mixed RINEX 3 file are skipped by their
    // own length (GLONASS/SBAS 4 lines, others 8).
    int nlines = 8;
    if (v3 && (line[0] == 'R' || line[0] == 'S')) nlines = 4;
    std::array<double, 32> v{};
    bool ok = true;
    for (int k = 0; k < 3 && gps; ++k)
      ok = ok && p.Real(line, line_no, c0 + 19 * k, 19, "clock", &v[k], &st);
    if (!ok) return st;
    static const char* kNames[7][4] = {{"IODE", "Crs", "Delta n", "M0"},
                                       {"Cuc", "e", "Cus", "sqrt(A)"},
                                       {"Toe", "Cic", "OMEGA0", "Cis"},
                                       {"i0", "Crc", "omega", "OMEGA DOT"},
                                       {"IDOT", "codes on L2", "GPS week", "L2 P flag"},
                                       {"SV accuracy", "SV health", "TGD", "IODC"},
                                       {"transmission time", "fit interval", "spare", "spare"}};
    for (int l = 1; l < nlines; ++l) {
      if (!std::getline(in, line)) {
        return Status::Error(path + ":" + std::to_string(line_no) +
                             ": record truncated (expected " + std::to_string(nlines) +
                             " lines from line " + std::to_string(rec_line) + ")");
      }
      ++line_no;
      if (!gps) continue;
      for (int k = 0; k < 4; ++k) {
        if (l == 7 && k >= 2) break;
        if (!p.Real(line, line_no, o0 + 19 * k, 19, kNames[l - 1][k], &v[3 + 4 * (l - 1) + k], &st))
          return st;
      }
    }
    if (!gps) continue;
    if (prn < 1 || prn > 32)
      return Status::Error(path + ":" + std::to_string(rec_line) +
                           ": field PRN: " + std::to_string(prn) + " outside 1..32");
    CalendarTime c{year, month, day, hour, minute, static_cast<int>(second), 0};
    c.nanosecond = static_cast<int64_t>(std::llround((second - std::floor(second)) * 1e9));
    auto toc = FromGpsCalendar(c);
    if (!toc)
      return Status::Error(path + ":" + std::to_string(rec_line) + ": field epoch: invalid date");
    LnavEphemeris e;
    e.prn = prn;
    e.toc = *toc;
    e.af0_s = v[0];
    e.af1_s_per_s = v[1];
    e.af2_s_per_s2 = v[2];
    e.iode = static_cast<int>(v[3]);
    e.crs_m = v[4];
    e.delta_n_rps = v[5];
    e.m0_rad = v[6];
    e.cuc_rad = v[7];
    e.e = v[8];
    e.cus_rad = v[9];
    e.sqrt_a_sqrt_m = v[10];
    e.toe_s = v[11];
    e.cic_rad = v[12];
    e.omega0_rad = v[13];
    e.cis_rad = v[14];
    e.i0_rad = v[15];
    e.crc_m = v[16];
    e.omega_rad = v[17];
    e.omega_dot_rps = v[18];
    e.idot_rps = v[19];
    e.codes_on_l2 = static_cast<int>(v[20]);
    int week = static_cast<int>(v[21]);
    e.l2p_data_flag = static_cast<int>(v[22]);
    e.ura_m = v[23];
    e.health = static_cast<int>(v[24]);
    e.tgd_s = v[25];
    e.iodc = static_cast<int>(v[26]);
    double tt = v[27];
    e.fit_interval_h = v[28] == 0 ? 4 : v[28];
    if (e.sqrt_a_sqrt_m < 1000 || e.e < 0 || e.e >= 1)
      return Status::Error(path + ":" + std::to_string(rec_line) +
                           ": field sqrt(A)/e: not a GPS orbit");
    // The week in RINEX goes with toe. Resolve a 1024-rollover week against the toc date.
    int toc_week = ToWeekTow(e.toc).week;
    if (week < 1024 && toc_week >= 1024) week += (toc_week - week + 512) / 1024 * 1024;
    e.toe = FromWeekTowSeconds(week, e.toe_s);
    // toc and toe differ by at most a few hours; fix a week mismatch at a week boundary.
    while (e.toe - e.toc > kNsPerWeek / 2) e.toe = e.toe - kNsPerWeek;
    while (e.toc - e.toe > kNsPerWeek / 2) e.toe = e.toe + kNsPerWeek;
    e.week = ToWeekTow(e.toe).week;
    GpsTime trans = FromWeekTowSeconds(week, tt);
    while (trans - e.toe > kNsPerWeek / 2) trans = trans - kNsPerWeek;
    while (e.toe - trans > kNsPerWeek / 2) trans = trans + kNsPerWeek;
    e.transmission = trans;
    nav.ephemerides.push_back(e);
  }
  if (nav.ephemerides.empty()) return Status::Error(path + ": no GPS ephemeris records");
  std::stable_sort(nav.ephemerides.begin(), nav.ephemerides.end(),
                   [](const LnavEphemeris& a, const LnavEphemeris& b) {
                     return a.prn != b.prn ? a.prn < b.prn : a.toe < b.toe;
                   });
  // Drop exact repeats (same PRN, toe and IODE), as broadcast files carry each upload many times.
  std::vector<LnavEphemeris> unique;
  for (const auto& e : nav.ephemerides) {
    if (!unique.empty() && unique.back().prn == e.prn && unique.back().toe == e.toe &&
        unique.back().iode == e.iode)
      continue;
    unique.push_back(e);
  }
  nav.ephemerides = std::move(unique);
  if (nav.header.has_utc && nav.header.utc_wnt < 1024) {
    int w = nav.ephemerides.front().week;
    nav.header.utc_wnt += (w - nav.header.utc_wnt + 512) / 1024 * 1024;
  }
  return nav;
}

namespace {

std::string D19(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%19.12E", v);
  return buf;
}

std::string HeaderLine(const std::string& content, const std::string& label) {
  std::string s = content;
  s.resize(60, ' ');
  s += label;
  return s + "\n";
}

}  // namespace

std::string FormatRinex3Nav(const NavData& nav, const std::string& program) {
  std::ostringstream o;
  o << HeaderLine("     3.04           N: GNSS NAV DATA    G: GPS", "RINEX VERSION / TYPE");
  {
    std::string pgm = program.substr(0, 20);
    pgm.resize(20, ' ');
    o << HeaderLine(pgm + "dgsim", "PGM / RUN BY / DATE");
  }
  o << HeaderLine("time-shifted GPS broadcast ephemerides (dgsim)", "COMMENT");
  char buf[128];
  const auto& h = nav.header;
  if (h.has_iono) {
    std::snprintf(buf, sizeof buf, "GPSA %12.4E%12.4E%12.4E%12.4E", h.iono_alpha[0],
                  h.iono_alpha[1], h.iono_alpha[2], h.iono_alpha[3]);
    o << HeaderLine(buf, "IONOSPHERIC CORR");
    std::snprintf(buf, sizeof buf, "GPSB %12.4E%12.4E%12.4E%12.4E", h.iono_beta[0], h.iono_beta[1],
                  h.iono_beta[2], h.iono_beta[3]);
    o << HeaderLine(buf, "IONOSPHERIC CORR");
  }
  if (h.has_utc) {
    std::snprintf(buf, sizeof buf, "GPUT %17.10E%16.9E%7d%5d", h.utc_a0_s, h.utc_a1_s_per_s,
                  h.utc_tot_s, h.utc_wnt);
    o << HeaderLine(buf, "TIME SYSTEM CORR");
  }
  if (h.leap_seconds != 0) {
    std::snprintf(buf, sizeof buf, "%6d", h.leap_seconds);
    o << HeaderLine(buf, "LEAP SECONDS");
  }
  o << HeaderLine("", "END OF HEADER");
  std::vector<const LnavEphemeris*> order;
  for (const auto& e : nav.ephemerides) order.push_back(&e);
  std::stable_sort(order.begin(), order.end(), [](const auto* a, const auto* b) {
    return a->toc != b->toc ? a->toc < b->toc : a->prn < b->prn;
  });
  for (const LnavEphemeris* e : order) {
    CalendarTime c = ToGpsCalendar(e->toc);
    std::snprintf(buf, sizeof buf, "G%02d %04d %02d %02d %02d %02d %02d", e->prn, c.year, c.month,
                  c.day, c.hour, c.minute, c.second);
    o << buf << D19(e->af0_s) << D19(e->af1_s_per_s) << D19(e->af2_s_per_s2) << "\n";
    auto orbit = [&](double a, double b, double c2, double d) {
      o << "    " << D19(a) << D19(b) << D19(c2) << D19(d) << "\n";
    };
    GpsWeekTime trans = ToWeekTow(e->transmission);
    double trans_s = trans.tow_seconds() + (trans.week - e->week) * 604800.0;
    orbit(e->iode, e->crs_m, e->delta_n_rps, e->m0_rad);
    orbit(e->cuc_rad, e->e, e->cus_rad, e->sqrt_a_sqrt_m);
    orbit(e->toe_s, e->cic_rad, e->omega0_rad, e->cis_rad);
    orbit(e->i0_rad, e->crc_m, e->omega_rad, e->omega_dot_rps);
    orbit(e->idot_rps, e->codes_on_l2, e->week, e->l2p_data_flag);
    orbit(e->ura_m, e->health, e->tgd_s, e->iodc);
    o << "    " << D19(trans_s) << D19(e->fit_interval_h) << "\n";
  }
  return o.str();
}

NavTimeShift ComputeNavTimeShift(GpsTime source_epoch, GpsTime scenario_epoch) {
  int64_t d_s = (scenario_epoch.ns - source_epoch.ns) / kNsPerSecond;
  if ((scenario_epoch.ns - source_epoch.ns) % kNsPerSecond < 0) --d_s;  // floor
  NavTimeShift s;
  int64_t w = d_s >= 0 ? d_s / kSecondsPerWeek : -((-d_s + kSecondsPerWeek - 1) / kSecondsPerWeek);
  s.whole_weeks = static_cast<int>(w);
  s.extra_s = d_s - w * kSecondsPerWeek;
  s.extra_s -= s.extra_s % 16;  // LNAV toe/toc resolution
  return s;
}

NavData ShiftNav(const NavData& nav, const NavTimeShift& shift) {
  NavData out = nav;
  const int64_t dns = shift.total_ns();
  for (auto& e : out.ephemerides) {
    double old_toe_s = e.toe_s;
    e.toc = e.toc + dns;
    e.toe = e.toe + dns;
    e.transmission = e.transmission + dns;
    GpsWeekTime wt = ToWeekTow(e.toe);
    e.week = wt.week;
    e.toe_s = wt.tow_seconds();
    // Keep the ECEF orbit: Omega(t) = Omega0 + (OmegaDot - we) tk - we toe_s must not change.
    double om = e.omega0_rad + kOmegaEarthRadPerS * (e.toe_s - old_toe_s);
    om = std::remainder(om, 2.0 * kGpsPi);
    e.omega0_rad = om;
  }
  out.header.utc_wnt += shift.whole_weeks;
  return out;
}

const LnavEphemeris* SelectEphemeris(const NavData& nav, int prn, GpsTime t) {
  const LnavEphemeris* best = nullptr;
  const LnavEphemeris* nearest = nullptr;
  for (const auto& e : nav.ephemerides) {
    if (e.prn != prn) continue;
    double dt = std::fabs(static_cast<double>(t - e.toe)) * 1e-9;
    if (dt > 4 * 3600.0) continue;
    if (!nearest || dt < std::fabs(static_cast<double>(t - nearest->toe)) * 1e-9) nearest = &e;
    if (e.transmission <= t && dt <= 2 * 3600.0 + 1) {
      if (!best || e.toe > best->toe) best = &e;
    }
  }
  return best ? best : nearest;
}

}  // namespace dgsim::gnss
