// RINEX GPS navigation files: writer 3.04, readers 2.10/2.11 and 3.0x (docs/gnss.md, "RINEX").
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "dgkit/gnss/rinex.hpp"
#include "rinex_internal.hpp"
#include "text_fields.hpp"

namespace dgkit::gnss {

using internal::Column;
using internal::FieldError;
using internal::IsBlank;
using internal::LineReader;
using internal::ParseDecimal;
using internal::ParseFortranDouble;
using internal::ParseInt;
using internal::Trim;

namespace {

// Fortran D format with the mantissa in [0.1, 1) and no leading zero, as RTKLIB and most GNSS
// software write it: " -.174204818904D-03" for D19.12. Rounded to nearest by printf.
std::string FormatD(double v, int width, int digits) {
  std::string s;
  if (v == 0 || !std::isfinite(v)) {
    s = "." + std::string(static_cast<size_t>(digits), '0') + "D+00";
  } else {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*E", digits - 1, std::fabs(v));
    // buf: "d.ddddE+xx"
    std::string mant;
    mant += buf[0];
    const char* p = buf + 2;
    while (*p && *p != 'E') mant += *p++;
    const int exp = std::atoi(p + 1) + 1;
    char e[16];
    std::snprintf(e, sizeof e, "D%+03d", exp);
    s = (v < 0 ? "-." : ".") + mant + e;
  }
  if (static_cast<int>(s.size()) < width) s.insert(0, static_cast<size_t>(width) - s.size(), ' ');
  return s;
}

const char* const kFieldNames[8][4] = {
    {"toc", "af0", "af1", "af2"},
    {"IODE", "Crs", "Delta n", "M0"},
    {"Cuc", "e", "Cus", "sqrt(A)"},
    {"toe", "Cic", "OMEGA0", "Cis"},
    {"i0", "Crc", "omega", "OMEGA DOT"},
    {"IDOT", "codes on L2", "GPS week", "L2 P data flag"},
    {"SV accuracy", "SV health", "TGD", "IODC"},
    {"transmission time", "fit interval", "spare", "spare"},
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writer

std::string FormatRinexNav(const NavStore& nav, const RinexWriteOptions& options) {
  std::string out;
  char buf[128];
  std::snprintf(buf, sizeof buf, "%9.2f           %-20s%-20s", 3.04, "N: GNSS NAV DATA", "G: GPS");
  out += internal::HeaderLine(buf, "RINEX VERSION / TYPE");
  out += internal::PgmRunByDate(options);
  for (const std::string& c : options.comments) out += internal::HeaderLine(c, "COMMENT");
  if (nav.iono.valid) {
    std::string a = "GPSA ", b = "GPSB ";
    for (int i = 0; i < 4; ++i) {
      a += FormatD(nav.iono.alpha[static_cast<size_t>(i)], 12, 4);
      b += FormatD(nav.iono.beta[static_cast<size_t>(i)], 12, 4);
    }
    out += internal::HeaderLine(a, "IONOSPHERIC CORR");
    out += internal::HeaderLine(b, "IONOSPHERIC CORR");
  }
  if (nav.utc.valid) {
    std::snprintf(buf, sizeof buf, "GPUT %s%s %6d %4d", FormatD(nav.utc.a0_s, 17, 10).c_str(),
                  FormatD(nav.utc.a1_s_per_s, 16, 9).c_str(), nav.utc.tot_s, nav.utc.wnt);
    out += internal::HeaderLine(buf, "TIME SYSTEM CORR");
  }
  if (nav.leap_seconds) {
    if (nav.utc.valid) {
      std::snprintf(buf, sizeof buf, "%6d%6d%6d%6dGPS", *nav.leap_seconds, nav.utc.dt_lsf_s,
                    nav.utc.wn_lsf, nav.utc.dn);
    } else {
      std::snprintf(buf, sizeof buf, "%6d", *nav.leap_seconds);
    }
    out += internal::HeaderLine(buf, "LEAP SECONDS");
  }
  out += internal::HeaderLine("", "END OF HEADER");

  for (const GpsEphemeris* e : nav.All()) {
    const CalendarTime c = ToGpsCalendar(e->toc);
    const double week_start_s = static_cast<double>(e->week) * kSecondsPerWeek;
    const double ttr_s = static_cast<double>(e->t_transmit.ns) * 1e-9 - week_start_s;
    const double v[8][4] = {
        {0, e->af0_s, e->af1_s_per_s, e->af2_sps2},
        {static_cast<double>(e->iode), e->crs_m, e->delta_n_rps, e->m0_rad},
        {e->cuc_rad, e->e, e->cus_rad, e->sqrt_a_sqrtm},
        {e->toe_s, e->cic_rad, e->omega0_rad, e->cis_rad},
        {e->i0_rad, e->crc_m, e->omega_rad, e->omega_dot_rps},
        {e->idot_rps, static_cast<double>(e->codes_on_l2), static_cast<double>(e->week),
         static_cast<double>(e->l2p_data_flag)},
        {e->ura_m, static_cast<double>(e->health), e->tgd_s, static_cast<double>(e->iodc)},
        {ttr_s, e->fit_interval_h, 0, 0},
    };
    std::snprintf(buf, sizeof buf, "%s %04d %02d %02d %02d %02d %02d", e->sat.ToString().c_str(),
                  c.year, c.month, c.day, c.hour, c.minute, c.second);
    out += buf;
    for (int k = 1; k < 4; ++k) out += FormatD(v[0][k], 19, 12);
    out += '\n';
    for (int l = 1; l < 8; ++l) {
      out += "    ";
      const int n = l == 7 ? 2 : 4;
      for (int k = 0; k < n; ++k) out += FormatD(v[l][k], 19, 12);
      out += '\n';
    }
  }
  return out;
}

Status WriteRinexNav(const std::string& path, const NavStore& nav,
                     const RinexWriteOptions& options) {
  return internal::WriteWholeFile(path, FormatRinexNav(nav, options));
}

// ---------------------------------------------------------------------------------------------
// Reader

namespace {

struct NavParser {
  const std::string& name;
  LineReader lines;
  NavStore nav;
  double version = 0;

  NavParser(std::string_view text, const std::string& n) : name(n), lines(text) {}
  Status Error(std::string_view field, const std::string& reason) const {
    return FieldError(name, lines.line_no(), field, reason);
  }
  static std::string Quote(std::string_view s) { return "'" + std::string(s) + "'"; }

  Status D(std::string_view line, size_t col, size_t width, std::string_view field, double* v) {
    std::string_view t = Column(line, col, width);
    if (IsBlank(t)) {
      *v = 0;
      return Status::Ok();
    }
    auto x = ParseFortranDouble(t);
    if (!x) return Error(field, "not a finite number: " + Quote(Trim(t)));
    *v = *x;
    return Status::Ok();
  }

  Status Header() {
    std::string_view line;
    bool first = true;
    while (lines.Next(&line)) {
      const std::string_view label = Trim(Column(line, 60, 20));
      if (first) {
        first = false;
        if (label != "RINEX VERSION / TYPE") {
          return Error("RINEX VERSION / TYPE", "the first line is not a RINEX version line");
        }
        auto v = ParseDecimal(Column(line, 0, 9));
        if (!v) return Error("RINEX VERSION / TYPE", "no version number");
        version = *v;
        if (version < 2 || version >= 4) {
          return Error("RINEX VERSION / TYPE", "version " + std::string(Trim(Column(line, 0, 9))) +
                                                   " not supported (2.10-3.05)");
        }
        const std::string_view type = Column(line, 20, 1);
        if (type != "N") {
          return Error("RINEX VERSION / TYPE",
                       "not a GPS navigation file (type " + Quote(type) + ")");
        }
        continue;
      }
      if (label == "END OF HEADER") return Status::Ok();
      if (label == "ION ALPHA" || label == "ION BETA") {
        auto& a = label == "ION ALPHA" ? nav.iono.alpha : nav.iono.beta;
        for (int i = 0; i < 4; ++i) {
          if (Status st =
                  D(line, 2 + 12 * static_cast<size_t>(i), 12, label, &a[static_cast<size_t>(i)]);
              !st.ok())
            return st;
        }
        nav.iono.valid = true;
      } else if (label == "IONOSPHERIC CORR") {
        const std::string_view which = Column(line, 0, 4);
        if (which == "GPSA" || which == "GPSB") {
          auto& a = which == "GPSA" ? nav.iono.alpha : nav.iono.beta;
          for (int i = 0; i < 4; ++i) {
            if (Status st =
                    D(line, 5 + 12 * static_cast<size_t>(i), 12, label, &a[static_cast<size_t>(i)]);
                !st.ok())
              return st;
          }
          nav.iono.valid = true;
        }
      } else if (label == "DELTA-UTC: A0,A1,T,W") {
        if (Status st = D(line, 3, 19, "A0", &nav.utc.a0_s); !st.ok()) return st;
        if (Status st = D(line, 22, 19, "A1", &nav.utc.a1_s_per_s); !st.ok()) return st;
        auto t = ParseInt(Column(line, 41, 9));
        auto w = ParseInt(Column(line, 50, 9));
        if (!t || !w) return Error(label, "bad reference time or week");
        nav.utc.tot_s = static_cast<int>(*t);
        nav.utc.wnt = static_cast<int>(*w);
        nav.utc.valid = true;
      } else if (label == "TIME SYSTEM CORR") {
        if (Column(line, 0, 4) == "GPUT") {
          if (Status st = D(line, 5, 17, "a0", &nav.utc.a0_s); !st.ok()) return st;
          if (Status st = D(line, 22, 16, "a1", &nav.utc.a1_s_per_s); !st.ok()) return st;
          auto t = ParseInt(Column(line, 38, 7));
          auto w = ParseInt(Column(line, 45, 5));
          if (!t || !w) return Error(label, "bad reference time or week");
          nav.utc.tot_s = static_cast<int>(*t);
          nav.utc.wnt = static_cast<int>(*w);
          nav.utc.valid = true;
        }
      } else if (label == "LEAP SECONDS") {
        auto n = ParseInt(Column(line, 0, 6));
        if (!n) return Error(label, "not an integer: " + Quote(Trim(Column(line, 0, 6))));
        nav.leap_seconds = static_cast<int>(*n);
        nav.utc.dt_ls_s = static_cast<int>(*n);
      }
    }
    return Error("END OF HEADER", "the file ends inside the header");
  }

  Status Body() {
    const bool v3 = version >= 3;
    const size_t first_col = v3 ? 23 : 22;
    const size_t cont_col = v3 ? 4 : 3;
    std::string_view line;
    while (lines.Next(&line)) {
      if (IsBlank(line)) continue;
      SatId sat{System::kGps, 0};
      int year, month, day, hour, minute;
      double sec = 0;
      if (v3) {
        auto s = ParseSatId(Column(line, 0, 3));
        if (!s) return Error("satellite", "bad satellite " + Quote(Column(line, 0, 3)));
        sat = *s;
        if (sat.sys != System::kGps) {
          // Skip the record: GLONASS and SBAS have 3 more lines, the others 7.
          const int more = (sat.sys == System::kGlonass || sat.sys == System::kSbas) ? 3 : 7;
          for (int i = 0; i < more; ++i) {
            if (!lines.Next(&line)) return Error("record", "the file ends inside a record");
          }
          continue;
        }
        const size_t cols[6] = {4, 9, 12, 15, 18, 21};
        const size_t widths[6] = {4, 2, 2, 2, 2, 2};
        const char* names[6] = {"toc year", "toc month",  "toc day",
                                "toc hour", "toc minute", "toc second"};
        int v[6];
        for (int i = 0; i < 6; ++i) {
          auto x = ParseInt(Column(line, cols[i], widths[i]));
          if (!x)
            return Error(names[i],
                         "not an integer: " + Quote(Trim(Column(line, cols[i], widths[i]))));
          v[i] = static_cast<int>(*x);
        }
        year = v[0];
        month = v[1];
        day = v[2];
        hour = v[3];
        minute = v[4];
        sec = v[5];
      } else {
        auto prn = ParseInt(Column(line, 0, 2));
        if (!prn || *prn < 1 || *prn > 63) {
          return Error("PRN", "not a satellite number: " + Quote(Trim(Column(line, 0, 2))));
        }
        sat.prn = static_cast<uint8_t>(*prn);
        const size_t cols[5] = {3, 6, 9, 12, 15};
        const char* names[5] = {"toc year", "toc month", "toc day", "toc hour", "toc minute"};
        int v[5];
        for (int i = 0; i < 5; ++i) {
          auto x = ParseInt(Column(line, cols[i], 2));
          if (!x)
            return Error(names[i], "not an integer: " + Quote(Trim(Column(line, cols[i], 2))));
          v[i] = static_cast<int>(*x);
        }
        auto s = ParseDecimal(Column(line, 17, 5));
        if (!s) return Error("toc second", "not a number: " + Quote(Trim(Column(line, 17, 5))));
        year = v[0] + (v[0] < 80 ? 2000 : 1900);
        month = v[1];
        day = v[2];
        hour = v[3];
        minute = v[4];
        sec = *s;
      }
      auto toc = internal::GpsFromFields(year, month, day, hour, minute, sec);
      if (!toc) return Error("toc", "not a valid date/time");
      double v[8][4] = {};
      for (int k = 1; k < 4; ++k) {
        if (Status st = D(line, first_col + 19 * static_cast<size_t>(k - 1), 19, kFieldNames[0][k],
                          &v[0][k]);
            !st.ok())
          return st;
      }
      for (int l = 1; l < 8; ++l) {
        if (!lines.Next(&line)) {
          return Error(kFieldNames[l][0], "the file ends inside the record of " + sat.ToString());
        }
        for (int k = 0; k < 4; ++k) {
          if (Status st =
                  D(line, cont_col + 19 * static_cast<size_t>(k), 19, kFieldNames[l][k], &v[l][k]);
              !st.ok())
            return st;
        }
      }
      GpsEphemeris e;
      e.sat = sat;
      e.toc = *toc;
      e.af0_s = v[0][1];
      e.af1_s_per_s = v[0][2];
      e.af2_sps2 = v[0][3];
      e.iode = static_cast<int>(std::lround(v[1][0]));
      e.crs_m = v[1][1];
      e.delta_n_rps = v[1][2];
      e.m0_rad = v[1][3];
      e.cuc_rad = v[2][0];
      e.e = v[2][1];
      e.cus_rad = v[2][2];
      e.sqrt_a_sqrtm = v[2][3];
      e.toe_s = v[3][0];
      e.cic_rad = v[3][1];
      e.omega0_rad = v[3][2];
      e.cis_rad = v[3][3];
      e.i0_rad = v[4][0];
      e.crc_m = v[4][1];
      e.omega_rad = v[4][2];
      e.omega_dot_rps = v[4][3];
      e.idot_rps = v[5][0];
      e.codes_on_l2 = static_cast<int>(std::lround(v[5][1]));
      // Found by gnss_fuzz: week 16301 overflowed the nanosecond count of toe (UBSan); a GPS week
      // beyond 9999 (year 2171) is a damaged file, as in common/time.cpp.
      if (!(v[5][2] >= 0 && v[5][2] <= 9999)) {
        return Error("GPS week", "not a GPS week (0 to 9999): " + std::to_string(v[5][2]));
      }
      int week = static_cast<int>(std::lround(v[5][2]));
      const int toc_week = ToWeekTow(e.toc).week;
      if (week < 1024 && toc_week >= 1024) {
        // A week modulo 1024: put it next to the week of toc.
        week += 1024 * static_cast<int>(std::lround((toc_week - week) / 1024.0));
      }
      e.l2p_data_flag = static_cast<int>(std::lround(v[5][3]));
      e.ura_m = v[6][0];
      e.ura_index = UraIndexFromMetres(e.ura_m);
      e.health = static_cast<int>(std::lround(v[6][1]));
      e.tgd_s = v[6][2];
      e.iodc = static_cast<int>(std::lround(v[6][3]));
      if (e.toe_s < 0 || e.toe_s >= kSecondsPerWeek) {
        return Error("toe", "not a time of week: " + std::to_string(e.toe_s));
      }
      // The week of the file goes with toe; toe may lie in the week after toc's.
      e.week = week;
      e.toe = FromWeekTowSeconds(week, e.toe_s);
      const double ttr = v[7][0];
      e.t_transmit = std::fabs(ttr) < 2.0 * kSecondsPerWeek ? FromWeekTowSeconds(week, ttr) : e.toe;
      const double fit = v[7][1];
      // Hours; files that write the subframe flag instead give 0 (4 h) or 1.
      if (fit == 1.0) {
        e.fit_interval_flag = true;
        e.fit_interval_h = FitIntervalHours(true, e.iodc);
      } else {
        e.fit_interval_h = fit > 0 ? fit : 4.0;
        e.fit_interval_flag = fit > 4.0;
      }
      if (!(e.sqrt_a_sqrtm > 0))
        return Error("sqrt(A)", "not positive in the record of " + sat.ToString());
      nav.Add(e);
    }
    return Status::Ok();
  }
};

}  // namespace

Result<NavStore> ParseRinexNav(std::string_view text, const std::string& name) {
  NavParser p(text, name);
  if (Status st = p.Header(); !st.ok()) return st;
  if (Status st = p.Body(); !st.ok()) return st;
  return std::move(p.nav);
}

Result<NavStore> ReadRinexNav(const std::string& path) {
  auto text = internal::ReadWholeFile(path);
  if (!text.ok()) return text.status();
  return ParseRinexNav(*text, path);
}

}  // namespace dgkit::gnss
