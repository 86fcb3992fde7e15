// RINEX observation files: writer 3.04, readers 2.10/2.11 and 3.0x (docs/gnss.md, "RINEX").
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "dgkit/gnss/rinex.hpp"
#include "rinex_internal.hpp"
#include "text_fields.hpp"

namespace dgkit::gnss {

using internal::Column;
using internal::FieldError;
using internal::IsBlank;
using internal::LineReader;
using internal::ParseDecimal;
using internal::ParseInt;
using internal::Trim;

// ---------------------------------------------------------------------------------------------
// Shared helpers (also used by rinex_nav.cpp through these declarations).

namespace internal {

std::string HeaderLine(const std::string& content, const char* label) {
  std::string l = content.substr(0, 60);
  l.resize(60, ' ');
  l += label;
  l += '\n';
  return l;
}

std::string PgmRunByDate(const RinexWriteOptions& o) {
  CalendarTime c;
  if (o.date_utc) {
    c = *o.date_utc;
  } else {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    c.year = tm.tm_year + 1900;
    c.month = tm.tm_mon + 1;
    c.day = tm.tm_mday;
    c.hour = tm.tm_hour;
    c.minute = tm.tm_min;
    c.second = tm.tm_sec;
  }
  char date[32];
  std::snprintf(date, sizeof date, "%04d%02d%02d %02d%02d%02d UTC", c.year, c.month, c.day, c.hour,
                c.minute, c.second);
  std::string content = o.program.substr(0, 20);
  content.resize(20, ' ');
  std::string by = o.run_by.substr(0, 20);
  by.resize(20, ' ');
  return HeaderLine(content + by + date, "PGM / RUN BY / DATE");
}

Result<std::string> ReadWholeFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status::Error(path + ": " + std::strerror(errno));
  std::string s;
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  const bool err = std::ferror(f);
  std::fclose(f);
  if (err) return Status::Error(path + ": read error");
  return s;
}

Status WriteWholeFile(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Status::Error(path + ": " + std::strerror(errno));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) return Status::Error(path + ": write error");
  return Status::Ok();
}

// Calendar fields of a RINEX time; nullopt-style error through `ok`.
std::optional<GpsTime> GpsFromFields(int year, int month, int day, int hour, int minute,
                                     double second) {
  if (second < 0 || second >= 61) return std::nullopt;
  const int whole = static_cast<int>(std::floor(second));
  const int64_t ns = std::llround((second - whole) * 1e9);
  CalendarTime c{year, month, day, hour, minute, whole, 0};
  auto t = FromGpsCalendar(c);
  if (!t) return std::nullopt;
  return *t + ns;
}

}  // namespace internal

Result<std::string> ReadTextFile(const std::string& path) {
  return internal::ReadWholeFile(path);
}

// ---------------------------------------------------------------------------------------------
// Writer

namespace {

struct SignalKey {
  char band, attr;
  auto operator<=>(const SignalKey&) const = default;
};

struct TypeRef {
  char type;  // C L D S
  SignalKey sig;
};

std::string FormatEpochTime(GpsTime t) {
  // RINEX 3 epochs have 0.1 us resolution.
  const int64_t t100 = (t.ns >= 0 ? (t.ns + 50) / 100 : -((-t.ns + 50) / 100)) * 100;
  const CalendarTime c = ToGpsCalendar(GpsTime{t100});
  char buf[64];
  std::snprintf(buf, sizeof buf, " %04d %02d %02d %02d %02d %02d.%07lld", c.year, c.month, c.day,
                c.hour, c.minute, c.second, static_cast<long long>(c.nanosecond / 100));
  return buf;
}

void AppendValue(std::string* line, bool present, double v, uint8_t lli, uint8_t ssi,
                 uint64_t* dropped) {
  char buf[40];
  if (present && !(v > -1e9 && v < 1e10)) {
    if (dropped) ++*dropped;
    present = false;
  }
  if (!present) {
    line->append(16, ' ');
    return;
  }
  std::snprintf(buf, sizeof buf, "%14.3f", v);
  line->append(buf);
  line->push_back(lli ? static_cast<char>('0' + (lli & 7)) : ' ');
  line->push_back(ssi ? static_cast<char>('0' + std::min<int>(ssi, 9)) : ' ');
}

void RStrip(std::string* s) {
  while (!s->empty() && s->back() == ' ') s->pop_back();
}

}  // namespace

std::string FormatRinexObs(const ObsData& data, const RinexWriteOptions& options,
                           uint64_t* values_dropped) {
  // Observation types from the data.
  std::map<System, std::map<SignalKey, uint8_t>> present;  // have bits per signal
  for (const ObsEpoch& e : data.epochs) {
    for (const SatObs& s : e.sats) {
      auto& m = present[s.sat.sys];
      for (int i = 0; i < s.num_signals; ++i) {
        const SignalObs& g = s.signals[static_cast<size_t>(i)];
        m[{g.band, g.attr}] |= g.have;
      }
    }
  }
  std::map<System, std::vector<TypeRef>> types;
  for (const auto& [sys, sigs] : present) {
    auto& v = types[sys];
    for (const auto& [key, have] : sigs) {
      if (have & kHavePr) v.push_back({'C', key});
      if (have & kHaveCp) v.push_back({'L', key});
      if (have & kHaveDoppler) v.push_back({'D', key});
      if (have & kHaveCn0) v.push_back({'S', key});
    }
  }

  if (types.empty()) {
    // No observations: the header's types (from a file read), else GPS L1 code, so that the file
    // is still valid RINEX (a reader needs SYS / # / OBS TYPES).
    for (const auto& [sys, codes] : data.header.obs_types) {
      for (const std::string& c : codes) {
        if (c.size() == 3) types[sys].push_back({c[0], {c[1], c[2]}});
      }
    }
    if (types.empty()) types[System::kGps].push_back({'C', {'1', 'C'}});
  }
  const ObsHeader& h = data.header;
  std::string out;
  out.reserve(data.epochs.size() * 12 * 70 + 4096);
  {
    char sys = 'M';
    if (types.size() == 1) sys = SystemLetter(types.begin()->first);
    if (types.empty()) sys = 'G';
    char buf[96];
    std::snprintf(buf, sizeof buf, "%9.2f           %-20s%c%-19s", 3.04, "OBSERVATION DATA", sys,
                  sys == 'M'   ? ": Mixed"
                  : sys == 'G' ? ": GPS"
                  : sys == 'R' ? ": GLONASS"
                  : sys == 'E' ? ": Galileo"
                  : sys == 'C' ? ": BeiDou"
                  : sys == 'J' ? ": QZSS"
                  : sys == 'S' ? ": SBAS payload"
                               : ": IRNSS");
    out += internal::HeaderLine(buf, "RINEX VERSION / TYPE");
  }
  out += internal::PgmRunByDate(options);
  for (const std::string& c : options.comments) out += internal::HeaderLine(c, "COMMENT");
  for (const std::string& c : h.comments) out += internal::HeaderLine(c, "COMMENT");
  out += internal::HeaderLine(h.marker_name, "MARKER NAME");
  if (!h.marker_number.empty()) out += internal::HeaderLine(h.marker_number, "MARKER NUMBER");
  if (!h.marker_type.empty()) out += internal::HeaderLine(h.marker_type, "MARKER TYPE");
  {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%-20.20s%-40.40s", h.observer.c_str(), h.agency.c_str());
    out += internal::HeaderLine(buf, "OBSERVER / AGENCY");
    std::snprintf(buf, sizeof buf, "%-20.20s%-20.20s%-20.20s", h.receiver_number.c_str(),
                  h.receiver_type.c_str(), h.receiver_version.c_str());
    out += internal::HeaderLine(buf, "REC # / TYPE / VERS");
    std::snprintf(buf, sizeof buf, "%-20.20s%-20.20s", h.antenna_number.c_str(),
                  h.antenna_type.c_str());
    out += internal::HeaderLine(buf, "ANT # / TYPE");
    std::snprintf(buf, sizeof buf, "%14.4f%14.4f%14.4f", h.approx_r_e_m.x(), h.approx_r_e_m.y(),
                  h.approx_r_e_m.z());
    out += internal::HeaderLine(buf, "APPROX POSITION XYZ");
    std::snprintf(buf, sizeof buf, "%14.4f%14.4f%14.4f", h.antenna_delta_hen_m.x(),
                  h.antenna_delta_hen_m.y(), h.antenna_delta_hen_m.z());
    out += internal::HeaderLine(buf, "ANTENNA: DELTA H/E/N");
  }
  bool any_s = false;
  for (const auto& [sys, v] : types) {
    std::string line;
    char buf[16];
    std::snprintf(buf, sizeof buf, "%c  %3zu", SystemLetter(sys), v.size());
    line = buf;
    int on_line = 0;
    for (const TypeRef& t : v) {
      if (on_line == 13) {
        out += internal::HeaderLine(line, "SYS / # / OBS TYPES");
        line = "      ";
        on_line = 0;
      }
      line += ' ';
      line += t.type;
      line += t.sig.band;
      line += t.sig.attr;
      any_s |= t.type == 'S';
      ++on_line;
    }
    out += internal::HeaderLine(line, "SYS / # / OBS TYPES");
  }
  if (any_s) out += internal::HeaderLine("DBHZ", "SIGNAL STRENGTH UNIT");
  if (h.interval_s > 0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%10.3f", h.interval_s);
    out += internal::HeaderLine(buf, "INTERVAL");
  }
  if (!data.epochs.empty()) {
    auto first_last = [&out](GpsTime t, const char* label) {
      const int64_t t100 = (t.ns + 50) / 100 * 100;
      const CalendarTime c = ToGpsCalendar(GpsTime{t100});
      char buf[96];
      std::snprintf(buf, sizeof buf, "  %04d    %02d    %02d    %02d    %02d   %2d.%07lld     GPS",
                    c.year, c.month, c.day, c.hour, c.minute, c.second,
                    static_cast<long long>(c.nanosecond / 100));
      out += internal::HeaderLine(buf, label);
    };
    first_last(data.epochs.front().t, "TIME OF FIRST OBS");
    first_last(data.epochs.back().t, "TIME OF LAST OBS");
  }
  for (const auto& [sys, v] : types) {
    for (const TypeRef& t : v) {
      if (t.type != 'L') continue;
      const std::string s{SystemLetter(sys), ' ', 'L', t.sig.band, t.sig.attr};
      out += internal::HeaderLine(s, "SYS / PHASE SHIFT");
    }
  }
  if (types.count(System::kGlonass)) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%3zu", h.glonass_fcn.size());
    std::string line = buf;
    int on_line = 0;
    for (const auto& [slot, fcn] : h.glonass_fcn) {
      if (on_line == 8) {
        out += internal::HeaderLine(line, "GLONASS SLOT / FRQ #");
        line = "   ";
        on_line = 0;
      }
      std::snprintf(buf, sizeof buf, " R%02d %2d", slot, fcn);
      line += buf;
      ++on_line;
    }
    out += internal::HeaderLine(line, "GLONASS SLOT / FRQ #");
    out += internal::HeaderLine(" C1C    0.000 C1P    0.000 C2C    0.000 C2P    0.000",
                                "GLONASS COD/PHS/BIS");
  }
  out += internal::HeaderLine("", "END OF HEADER");

  std::string line;
  for (const ObsEpoch& e : data.epochs) {
    line = ">";
    line += FormatEpochTime(e.t);
    char buf[48];
    std::snprintf(buf, sizeof buf, "  %d%3zu", e.flag, e.sats.size());
    line += buf;
    if (e.rcv_clock_s != 0) {
      std::snprintf(buf, sizeof buf, "      %15.12f", e.rcv_clock_s);
      line += buf;
    }
    out += line;
    out += '\n';
    for (const SatObs& s : e.sats) {
      const auto it = types.find(s.sat.sys);
      line = s.sat.ToString();
      for (const TypeRef& t : it->second) {
        const SignalObs* g = s.Find(t.sig.band, t.sig.attr);
        if (!g) {
          line.append(16, ' ');
          continue;
        }
        switch (t.type) {
          case 'C':
            AppendValue(&line, g->has_pr(), g->pr_m, 0, 0, values_dropped);
            break;
          case 'L':
            AppendValue(&line, g->has_cp(), g->cp_cycles, g->lli, g->ssi, values_dropped);
            break;
          case 'D':
            AppendValue(&line, g->has_doppler(), g->doppler_hz, 0, 0, values_dropped);
            break;
          default:
            AppendValue(&line, g->has_cn0(), g->cn0_dbhz, 0, 0, values_dropped);
            break;
        }
      }
      RStrip(&line);
      out += line;
      out += '\n';
    }
  }
  return out;
}

Status WriteRinexObs(const std::string& path, const ObsData& data,
                     const RinexWriteOptions& options) {
  return internal::WriteWholeFile(path, FormatRinexObs(data, options));
}

// ---------------------------------------------------------------------------------------------
// Reader

namespace {

// Where one observation type of a system goes.
struct TypeSlot {
  char type = 0;  // C L D S, 0 = ignored
  char band = '1', attr = 'C';
  std::string code;  // as in the file, for messages ("C1", "L1C")
};

// RINEX 2 observation types onto RINEX 3 signals (docs/gnss.md, "RINEX 2 observation types").
std::vector<TypeSlot> MapRinex2Types(System sys, const std::vector<std::string>& types2) {
  std::set<std::string> has(types2.begin(), types2.end());
  std::vector<TypeSlot> out;
  for (const std::string& t : types2) {
    TypeSlot s;
    s.code = t;
    const char k = t[0];
    const char band = t.size() > 1 ? t[1] : '?';
    // Which signal the phase, Doppler and C/N0 of a band belong to.
    auto carrier_attr = [&](char b) -> char {
      if (sys == System::kGalileo) return 'X';
      if (b == '1') {
        if (has.count("C1") || !has.count("P1")) return 'C';
        return sys == System::kGlonass ? 'P' : 'W';
      }
      if (b == '2') {
        if (has.count("P2") || !has.count("C2")) return sys == System::kGlonass ? 'P' : 'W';
        return sys == System::kGlonass ? 'C' : 'X';
      }
      return 'X';
    };
    if (band < '1' || band > '8') {
      out.push_back(s);  // ignored
      continue;
    }
    s.band = band;
    if (k == 'C') {
      s.type = 'C';
      if (sys == System::kGalileo || band == '5' || band == '6' || band == '7' || band == '8') {
        s.attr = 'X';
      } else if (band == '1') {
        s.attr = 'C';
      } else {  // C2: L2C (GPS) or C/A on L2 (GLONASS)
        s.attr = sys == System::kGlonass ? 'C' : 'X';
      }
    } else if (k == 'P') {
      s.type = 'C';
      s.attr = sys == System::kGlonass ? 'P' : 'W';
    } else if (k == 'L' || k == 'D' || k == 'S') {
      s.type = k;
      s.attr = carrier_attr(band);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<TypeSlot> MapRinex3Types(const std::vector<std::string>& types3) {
  std::vector<TypeSlot> out;
  for (const std::string& t : types3) {
    TypeSlot s;
    s.code = t;
    if (t.size() == 3 && (t[0] == 'C' || t[0] == 'L' || t[0] == 'D' || t[0] == 'S') &&
        t[1] >= '1' && t[1] <= '9') {
      s.type = t[0];
      s.band = t[1];
      s.attr = t[2];
    }
    out.push_back(s);
  }
  return out;
}

struct ObsParser {
  const std::string& name;
  LineReader lines;
  ObsData data;
  double version = 0;
  std::vector<std::string> types2;                    // RINEX 2: one list for all systems
  std::map<System, std::vector<TypeSlot>> slots;      // per system
  std::map<System, std::vector<std::string>> types3;  // RINEX 3 header lists
  char file_sys = 'G';

  ObsParser(std::string_view text, const std::string& n) : name(n), lines(text) {}

  Status Error(std::string_view field, const std::string& reason) const {
    return FieldError(name, lines.line_no(), field, reason);
  }
  static std::string Quote(std::string_view s) { return "'" + std::string(s) + "'"; }

  Status Header() {
    std::string_view line;
    bool first = true;
    int pending_types = 0;  // RINEX 2/3 continuation of a type list
    System pending_sys = System::kGps;
    while (lines.Next(&line)) {
      const std::string_view label = Trim(Column(line, 60, 20));
      if (first) {
        first = false;
        if (label != "RINEX VERSION / TYPE") {
          return Error("RINEX VERSION / TYPE", "the first line is not a RINEX version line");
        }
        auto v = ParseDecimal(Column(line, 0, 9));
        if (!v)
          return Error("RINEX VERSION / TYPE",
                       "no version number in " + Quote(Trim(Column(line, 0, 9))));
        version = *v;
        if (version < 2 || version >= 4) {
          return Error("RINEX VERSION / TYPE", "version " + std::string(Trim(Column(line, 0, 9))) +
                                                   " not supported (2.10-3.05)");
        }
        if (Column(line, 20, 1) != "O") {
          return Error("RINEX VERSION / TYPE",
                       "not an observation file (type " + Quote(Column(line, 20, 1)) + ")");
        }
        const std::string_view sys = Column(line, 40, 1);
        file_sys = sys.empty() || sys == " " ? 'G' : sys[0];
        data.header.rinex_version = version;
        continue;
      }
      if (label == "END OF HEADER") return FinishHeader();
      if (label == "COMMENT") {
        data.header.comments.emplace_back(Trim(Column(line, 0, 60)));
      } else if (label == "MARKER NAME") {
        data.header.marker_name = std::string(Trim(Column(line, 0, 60)));
      } else if (label == "MARKER NUMBER") {
        data.header.marker_number = std::string(Trim(Column(line, 0, 20)));
      } else if (label == "MARKER TYPE") {
        data.header.marker_type = std::string(Trim(Column(line, 0, 20)));
      } else if (label == "OBSERVER / AGENCY") {
        data.header.observer = std::string(Trim(Column(line, 0, 20)));
        data.header.agency = std::string(Trim(Column(line, 20, 40)));
      } else if (label == "REC # / TYPE / VERS") {
        data.header.receiver_number = std::string(Trim(Column(line, 0, 20)));
        data.header.receiver_type = std::string(Trim(Column(line, 20, 20)));
        data.header.receiver_version = std::string(Trim(Column(line, 40, 20)));
      } else if (label == "ANT # / TYPE") {
        data.header.antenna_number = std::string(Trim(Column(line, 0, 20)));
        data.header.antenna_type = std::string(Trim(Column(line, 20, 20)));
      } else if (label == "APPROX POSITION XYZ" || label == "ANTENNA: DELTA H/E/N") {
        Eigen::Vector3d v;
        for (int i = 0; i < 3; ++i) {
          std::string_view f = Column(line, static_cast<size_t>(14 * i), 14);
          if (IsBlank(f)) {
            v[i] = 0;
            continue;
          }
          auto x = ParseDecimal(f);
          if (!x) return Error(label, "not a number: " + Quote(Trim(f)));
          v[i] = *x;
        }
        if (label == "APPROX POSITION XYZ") {
          data.header.approx_r_e_m = v;
        } else {
          data.header.antenna_delta_hen_m = v;
        }
      } else if (label == "INTERVAL") {
        auto x = ParseDecimal(Column(line, 0, 10));
        if (!x) return Error("INTERVAL", "not a number: " + Quote(Trim(Column(line, 0, 10))));
        data.header.interval_s = *x;
      } else if (label == "# / TYPES OF OBSERV") {
        if (version >= 3) return Error(label, "a RINEX 2 label in a RINEX 3 file");
        size_t col = 6;
        if (pending_types == 0) {
          auto n = ParseInt(Column(line, 0, 6));
          if (!n || *n < 0 || *n > 99) {
            return Error(label, "bad number of types " + Quote(Trim(Column(line, 0, 6))));
          }
          pending_types = static_cast<int>(*n);
        }
        for (int k = 0; k < 9 && pending_types > 0; ++k, col += 6) {
          std::string_view t = Trim(Column(line, col, 6));
          if (t.size() != 2) return Error(label, "bad observation type " + Quote(t));
          types2.emplace_back(t);
          --pending_types;
        }
      } else if (label == "SYS / # / OBS TYPES") {
        if (version < 3) return Error(label, "a RINEX 3 label in a RINEX 2 file");
        if (pending_types == 0) {
          auto sys = SystemFromLetter(line.empty() ? ' ' : line[0]);
          if (!sys) return Error(label, "unknown system " + Quote(Column(line, 0, 1)));
          auto n = ParseInt(Column(line, 3, 3));
          if (!n || *n < 0 || *n > 999) {
            return Error(label, "bad number of types " + Quote(Trim(Column(line, 3, 3))));
          }
          pending_sys = *sys;
          pending_types = static_cast<int>(*n);
        }
        size_t col = 7;
        for (int k = 0; k < 13 && pending_types > 0; ++k, col += 4) {
          std::string_view t = Trim(Column(line, col, 3));
          if (t.size() != 3) return Error(label, "bad observation type " + Quote(t));
          types3[pending_sys].emplace_back(t);
          --pending_types;
        }
      } else if (label == "GLONASS SLOT / FRQ #") {
        for (size_t col = 4; col + 6 <= 60; col += 7) {
          std::string_view sv = Column(line, col, 3);
          if (IsBlank(sv)) continue;
          auto sat = ParseSatId(sv);
          auto k = ParseInt(Column(line, col + 4, 2));
          if (!sat || !k) return Error(label, "bad slot entry " + Quote(Column(line, col, 6)));
          data.header.glonass_fcn[sat->prn] = static_cast<int>(*k);
        }
      }
      // Other labels are not needed to read the data.
    }
    return Error("END OF HEADER", "the file ends inside the header");
  }

  Status FinishHeader() {
    if (version < 3) {
      if (types2.empty()) return Error("# / TYPES OF OBSERV", "no observation types in the header");
      for (int s = 0; s < kNumSystems; ++s) {
        const System sys = static_cast<System>(s);
        slots[sys] = MapRinex2Types(sys, types2);
      }
      for (const TypeSlot& t : slots[System::kGps]) {
        if (t.type) data.header.obs_types[System::kGps].push_back({t.type, t.band, t.attr});
      }
    } else {
      if (types3.empty()) return Error("SYS / # / OBS TYPES", "no observation types in the header");
      for (const auto& [sys, list] : types3) {
        slots[sys] = MapRinex3Types(list);
        data.header.obs_types[sys] = list;
      }
    }
    return Status::Ok();
  }

  // One observation field of 16 characters at `col` into the satellite's signals.
  Status Field(std::string_view line, size_t col, const TypeSlot& slot, SatObs* so) {
    std::string_view f = Column(line, col, 16);
    std::string_view value = Column(f, 0, 14);
    if (IsBlank(value) || slot.type == 0) return Status::Ok();
    auto v = ParseDecimal(value);
    if (!v) {
      return Error(slot.code + " of " + so->sat.ToString(), "not a number: " + Quote(Trim(value)));
    }
    const char lli_c = f.size() > 14 ? f[14] : ' ';
    const char ssi_c = f.size() > 15 ? f[15] : ' ';
    if ((lli_c != ' ' && (lli_c < '0' || lli_c > '9')) ||
        (ssi_c != ' ' && (ssi_c < '0' || ssi_c > '9'))) {
      return Error(slot.code + " of " + so->sat.ToString(),
                   "bad LLI/signal strength flags " + Quote(Column(f, 14, 2)));
    }
    SignalObs* s = so->FindOrAdd(slot.band, slot.attr);
    if (!s) return Status::Ok();  // beyond kMaxSignals: dropped
    const uint8_t lli = lli_c == ' ' ? 0 : static_cast<uint8_t>(lli_c - '0');
    const uint8_t ssi = ssi_c == ' ' ? 0 : static_cast<uint8_t>(ssi_c - '0');
    switch (slot.type) {
      case 'C':
        s->pr_m = *v;
        s->have |= kHavePr;
        if (!s->ssi) s->ssi = ssi;
        break;
      case 'L':
        s->cp_cycles = *v;
        s->have |= kHaveCp;
        s->lli = lli & 7;
        s->ssi = ssi;
        break;
      case 'D':
        s->doppler_hz = *v;
        s->have |= kHaveDoppler;
        break;
      default:
        s->cn0_dbhz = *v;
        s->have |= kHaveCn0;
        break;
    }
    return Status::Ok();
  }

  Status EpochTime(std::string_view line, bool v3, ObsEpoch* e, int* flag, int* nsat) {
    // RINEX 3: "> yyyy mm dd hh mm ss.sssssss  f nnn"; RINEX 2: " yy mm dd hh mm ss.sssssss  fnnn".
    struct F {
      size_t col, width;
      const char* name;
    };
    const F f3[] = {{2, 4, "epoch year"},  {7, 2, "epoch month"},          {10, 2, "epoch day"},
                    {13, 2, "epoch hour"}, {16, 2, "epoch minute"},        {18, 11, "epoch second"},
                    {31, 1, "epoch flag"}, {32, 3, "number of satellites"}};
    const F f2[] = {{1, 2, "epoch year"},  {4, 2, "epoch month"},          {7, 2, "epoch day"},
                    {10, 2, "epoch hour"}, {13, 2, "epoch minute"},        {15, 11, "epoch second"},
                    {28, 1, "epoch flag"}, {29, 3, "number of satellites"}};
    const F* f = v3 ? f3 : f2;
    int v[5];
    // The date may be blank on event records (flag 2..5) of RINEX 2: then only flag and count.
    std::string_view flag_text = Column(line, f[6].col, 1);
    auto fl = ParseInt(flag_text);
    if (!fl || *fl < 0 || *fl > 6) return Error(f[6].name, "not 0..6: " + Quote(flag_text));
    *flag = static_cast<int>(*fl);
    std::string_view n_text = Column(line, f[7].col, f[7].width);
    auto n = IsBlank(n_text) ? std::optional<int64_t>(0) : ParseInt(n_text);
    if (!n || *n < 0) return Error(f[7].name, "not a count: " + Quote(Trim(n_text)));
    *nsat = static_cast<int>(*n);
    const bool date_blank = IsBlank(Column(line, f[0].col, f[5].col + f[5].width - f[0].col));
    if (date_blank && *flag >= 2 && *flag <= 5) return Status::Ok();
    for (int i = 0; i < 5; ++i) {
      std::string_view t = Column(line, f[i].col, f[i].width);
      auto x = ParseInt(t);
      if (!x) return Error(f[i].name, "not an integer: " + Quote(Trim(t)));
      v[i] = static_cast<int>(*x);
    }
    std::string_view st = Column(line, f[5].col, f[5].width);
    auto sec = ParseDecimal(st);
    if (!sec) return Error(f[5].name, "not a number: " + Quote(Trim(st)));
    int year = v[0];
    if (!v3) year += year < 80 ? 2000 : 1900;
    auto t = internal::GpsFromFields(year, v[1], v[2], v[3], v[4], *sec);
    if (!t)
      return Error("epoch time", "not a valid date/time: " + Quote(Trim(Column(line, 0, 30))));
    e->t = *t;
    return Status::Ok();
  }

  Status Body() {
    const bool v3 = version >= 3;
    std::string_view line;
    std::vector<SatId> sats;
    while (lines.Next(&line)) {
      if (IsBlank(line)) continue;
      if (v3 && line[0] != '>') {
        return Error("epoch", "expected an epoch line starting with '>', found " +
                                  Quote(Trim(Column(line, 0, 20))));
      }
      ObsEpoch e;
      int flag = 0, nsat = 0;
      if (Status st = EpochTime(line, v3, &e, &flag, &nsat); !st.ok()) return st;
      e.flag = static_cast<uint8_t>(flag);
      if (flag >= 2 && flag <= 5) {
        // Event: nsat special records follow (header lines for flag 3/4).
        for (int i = 0; i < nsat; ++i) {
          if (!lines.Next(&line)) return Error("event record", "the file ends inside an event");
        }
        continue;
      }
      // Receiver clock offset.
      std::string_view clk = v3 ? Column(line, 41, 15) : Column(line, 68, 12);
      if (!IsBlank(clk)) {
        auto c = ParseDecimal(clk);
        if (!c) return Error("receiver clock offset", "not a number: " + Quote(Trim(clk)));
        e.rcv_clock_s = *c;
      }
      sats.clear();
      if (!v3) {
        // Satellite list: 12 per line from column 32, continuation lines below.
        size_t col = 32;
        for (int i = 0; i < nsat; ++i) {
          if (i > 0 && i % 12 == 0) {
            if (!lines.Next(&line)) return Error("satellite list", "the file ends inside it");
            col = 32;
          }
          std::string_view sv = Column(line, col, 3);
          auto sat = ParseSatId(sv.size() == 3 ? sv : std::string_view{});
          if (!sat) return Error("satellite list", "bad satellite " + Quote(sv));
          if (sv[0] == ' ' && file_sys != 'M') {
            if (auto s = SystemFromLetter(file_sys)) sat->sys = *s;
          }
          sats.push_back(*sat);
          col += 3;
        }
      }
      e.sats.reserve(static_cast<size_t>(nsat));
      for (int i = 0; i < nsat; ++i) {
        if (!lines.Next(&line)) {
          return Error("observations", "the file ends inside an epoch (" + std::to_string(i) +
                                           " of " + std::to_string(nsat) + " satellites)");
        }
        SatObs so;
        const std::vector<TypeSlot>* sl = nullptr;
        if (v3) {
          auto sat = ParseSatId(Column(line, 0, 3));
          if (!sat) return Error("satellite", "bad satellite " + Quote(Column(line, 0, 3)));
          so.sat = *sat;
          auto it = slots.find(sat->sys);
          if (it == slots.end()) {
            return Error("satellite", "system of " + sat->ToString() +
                                          " has no SYS / # / OBS TYPES in the header");
          }
          sl = &it->second;
          for (size_t k = 0; k < sl->size(); ++k) {
            if (Status st = Field(line, 3 + 16 * k, (*sl)[k], &so); !st.ok()) return st;
          }
        } else {
          so.sat = sats[static_cast<size_t>(i)];
          sl = &slots[so.sat.sys];
          const size_t ntypes = sl->size();
          for (size_t k = 0; k < ntypes; ++k) {
            if (k > 0 && k % 5 == 0) {
              if (!lines.Next(&line)) return Error("observations", "the file ends inside them");
            }
            if (Status st = Field(line, 16 * (k % 5), (*sl)[k], &so); !st.ok()) return st;
          }
        }
        if (flag == 6) continue;  // cycle-slip records: not observations
        if (so.num_signals > 0) e.sats.push_back(so);
      }
      if (flag == 6) continue;
      data.epochs.push_back(std::move(e));
    }
    return Status::Ok();
  }
};

}  // namespace

Result<ObsData> ParseRinexObs(std::string_view text, const std::string& name) {
  ObsParser p(text, name);
  if (Status st = p.Header(); !st.ok()) return st;
  if (Status st = p.Body(); !st.ok()) return st;
  return std::move(p.data);
}

Result<ObsData> ReadRinexObs(const std::string& path) {
  auto text = internal::ReadWholeFile(path);
  if (!text.ok()) return text.status();
  return ParseRinexObs(*text, path);
}

}  // namespace dgkit::gnss
