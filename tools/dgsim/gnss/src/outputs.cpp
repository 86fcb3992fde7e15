// UBX payload encoders and RINEX 3.04 observation writer (see outputs.hpp).
#include "dgsim/gnss/outputs.hpp"

#include <dgkit/common/bytes.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dgsim::gnss {
namespace {

using bytes::AppendLE;

int64_t TowMs(GpsTime t) {
  return static_cast<int64_t>(std::llround(static_cast<double>(ToWeekTow(t).tow_ns) * 1e-6));
}

// Smallest n with base * 2^n >= sigma (4-bit field).
uint8_t Log2Code(double sigma, double base) {
  for (int n = 0; n < 15; ++n)
    if (base * std::ldexp(1.0, n) >= sigma) return static_cast<uint8_t>(n);
  return 15;
}

std::string Pad(std::string s, size_t n) {
  s.resize(n, ' ');
  return s;
}
std::string HeaderLine(const std::string& content, const std::string& label) {
  return Pad(content, 60) + label + "\n";
}

}  // namespace

std::vector<uint8_t> RxmRawPayload(const SimEpoch& ep) {
  std::vector<uint8_t> p;
  GpsWeekTime wt = ToWeekTow(ep.tag);
  AppendLE<int32_t>(p, static_cast<int32_t>(wt.tow_ns / 1'000'000));
  AppendLE<int16_t>(p, static_cast<int16_t>(wt.week));
  const size_t n = std::min<size_t>(ep.obs.size(), 255);
  AppendLE<uint8_t>(p, static_cast<uint8_t>(n));
  AppendLE<uint8_t>(p, 0);
  for (size_t i = 0; i < n; ++i) {
    const auto& o = ep.obs[i];
    AppendLE<double>(p, o.carrier_cycles);
    AppendLE<double>(p, o.pseudorange_m);
    AppendLE<float>(p, static_cast<float>(o.doppler_hz));
    AppendLE<uint8_t>(p, static_cast<uint8_t>(o.prn));
    AppendLE<int8_t>(p, 7);  // mesQI: code and carrier locked
    AppendLE<int8_t>(p, static_cast<int8_t>(std::clamp(std::lround(o.cn0_dbhz), 0L, 127L)));
    AppendLE<uint8_t>(p, o.loss_of_lock ? 1 : 0);
  }
  return p;
}

std::vector<uint8_t> RxmSfrbPayload(int channel, int prn, const LnavSubframe& sf) {
  std::vector<uint8_t> p;
  AppendLE<uint8_t>(p, static_cast<uint8_t>(channel));
  AppendLE<uint8_t>(p, static_cast<uint8_t>(prn));
  for (uint32_t w : sf.data24) {
    uint32_t v = w & 0xFFFFFF;
    if (v & 0x800000) v |= 0xFF000000u;  // sign extension of bit 23, as the real receiver does
    AppendLE<uint32_t>(p, v);
  }
  return p;
}

std::vector<uint8_t> RxmRawxPayload(const SimEpoch& ep, int leap_s, const ReceiverNoiseConfig& nz) {
  std::vector<uint8_t> p;
  GpsWeekTime wt = ToWeekTow(ep.tag);
  AppendLE<double>(p, static_cast<double>(wt.tow_ns) * 1e-9);
  AppendLE<uint16_t>(p, static_cast<uint16_t>(wt.week));
  AppendLE<int8_t>(p, static_cast<int8_t>(leap_s));
  const size_t n = std::min<size_t>(ep.obs.size(), 255);
  AppendLE<uint8_t>(p, static_cast<uint8_t>(n));
  AppendLE<uint8_t>(p, 0x01);  // recStat: leap seconds determined
  AppendLE<uint8_t>(p, 0x01);  // version
  AppendLE<uint16_t>(p, 0);
  for (size_t i = 0; i < n; ++i) {
    const auto& o = ep.obs[i];
    const double sc = std::pow(10.0, (45.0 - o.cn0_dbhz) / 20.0);
    AppendLE<double>(p, o.pseudorange_m);
    AppendLE<double>(p, o.carrier_cycles);
    AppendLE<float>(p, static_cast<float>(o.doppler_hz));
    AppendLE<uint8_t>(p, 0);  // gnssId GPS
    AppendLE<uint8_t>(p, static_cast<uint8_t>(o.prn));
    AppendLE<uint8_t>(p, 0);  // sigId L1C/A
    AppendLE<uint8_t>(p, 0);  // freqId
    AppendLE<uint16_t>(p, static_cast<uint16_t>(std::min(o.lock_time_s * 1000.0, 64500.0)));
    AppendLE<uint8_t>(p, static_cast<uint8_t>(std::clamp(std::lround(o.cn0_dbhz), 0L, 255L)));
    AppendLE<uint8_t>(p, Log2Code(nz.code_sigma_m_at_45dbhz * sc, 0.01));
    uint8_t cp = static_cast<uint8_t>(
        std::clamp(std::lround(nz.phase_sigma_cyc_at_45dbhz * sc / 0.004), 1L, 15L));
    AppendLE<uint8_t>(p, cp);
    AppendLE<uint8_t>(p, Log2Code(nz.doppler_sigma_hz_at_45dbhz * sc, 0.002));
    AppendLE<uint8_t>(p, 0x07);  // trkStat: prValid, cpValid, halfCyc
    AppendLE<uint8_t>(p, 0);
  }
  return p;
}

std::vector<uint8_t> RxmSfrbxPayload(int channel, int prn, const LnavSubframe& sf) {
  std::vector<uint8_t> p;
  AppendLE<uint8_t>(p, 0);  // gnssId
  AppendLE<uint8_t>(p, static_cast<uint8_t>(prn));
  AppendLE<uint8_t>(p, 0);   // reserved (sigId on later firmware)
  AppendLE<uint8_t>(p, 0);   // freqId
  AppendLE<uint8_t>(p, 10);  // numWords
  AppendLE<uint8_t>(p, static_cast<uint8_t>(channel));
  AppendLE<uint8_t>(p, 0x02);  // version
  AppendLE<uint8_t>(p, 0);
  // What a u-blox 8/9 receiver sends (docs/ubx.md, "RXM-SFRBX, GPS L1 C/A"): word k as the
  // 32 bits D29* D30* D1..D30 of the broadcast (the last two bits of the previous word, then the
  // 30 bits on the air), all 32 complemented when D30* = 1. The data bits come out upright and
  // bit 30 is always 0. Written from IS-GPS-200's transmitted words and a real capture, not from
  // the ground decoder.
  uint32_t prev29 = static_cast<uint32_t>(sf.d29_star & 1);
  uint32_t prev30 = static_cast<uint32_t>(sf.d30_star & 1);
  for (int w = 0; w < 10; ++w) {
    const uint32_t onair = sf.onair30[w] & 0x3FFFFFFFu;
    const uint32_t q = (prev29 << 31) | (prev30 << 30) | onair;
    AppendLE<uint32_t>(p, prev30 ? ~q : q);
    prev29 = (onair >> 1) & 1u;
    prev30 = onair & 1u;
  }
  return p;
}

std::vector<uint8_t> NavPvtPayload(const PvtSolution& s) {
  std::vector<uint8_t> p;
  p.reserve(92);
  CalendarTime utc = GpsToUtc(s.t);
  const Geodetic g = EcefToGeodetic(s.r_e_m);
  const Eigen::Vector3d enu = EcefToEnuRotation(g.lat_rad, g.lon_rad) * s.v_e_mps;
  AppendLE<uint32_t>(p, static_cast<uint32_t>(TowMs(s.t)));
  AppendLE<uint16_t>(p, static_cast<uint16_t>(utc.year));
  AppendLE<uint8_t>(p, static_cast<uint8_t>(utc.month));
  AppendLE<uint8_t>(p, static_cast<uint8_t>(utc.day));
  AppendLE<uint8_t>(p, static_cast<uint8_t>(utc.hour));
  AppendLE<uint8_t>(p, static_cast<uint8_t>(utc.minute));
  AppendLE<uint8_t>(p, static_cast<uint8_t>(utc.second));
  AppendLE<uint8_t>(p, 0x07);  // valid: date, time, fully resolved
  AppendLE<uint32_t>(p, static_cast<uint32_t>(std::lround(s.t_acc_s * 1e9)));
  AppendLE<int32_t>(p, static_cast<int32_t>(utc.nanosecond));
  const bool fix = s.num_sv >= 4;
  AppendLE<uint8_t>(p, fix ? 3 : 0);     // fixType 3D
  AppendLE<uint8_t>(p, fix ? 0x01 : 0);  // gnssFixOK
  AppendLE<uint8_t>(p, 0xE0);            // flags2: confirmed date/time, available
  AppendLE<uint8_t>(p, static_cast<uint8_t>(s.num_sv));
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(g.lon_rad * 180 / M_PI * 1e7)));
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(g.lat_rad * 180 / M_PI * 1e7)));
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(g.h_m * 1e3)));
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(g.h_m * 1e3)));  // hMSL: no geoid
  AppendLE<uint32_t>(p, static_cast<uint32_t>(std::llround(s.h_acc_m * 1e3)));
  AppendLE<uint32_t>(p, static_cast<uint32_t>(std::llround(s.v_acc_m * 1e3)));
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(enu.y() * 1e3)));   // velN
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(enu.x() * 1e3)));   // velE
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(-enu.z() * 1e3)));  // velD
  const double gspeed = std::hypot(enu.x(), enu.y());
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(gspeed * 1e3)));
  double head = std::atan2(enu.x(), enu.y()) * 180 / M_PI;
  if (head < 0) head += 360;
  AppendLE<int32_t>(p, static_cast<int32_t>(std::llround(head * 1e5)));
  AppendLE<uint32_t>(p, static_cast<uint32_t>(std::llround(s.s_acc_mps * 1e3)));
  AppendLE<uint32_t>(p,
                     static_cast<uint32_t>(std::llround(
                         std::min(180.0, s.s_acc_mps / std::max(gspeed, 0.1) * 180 / M_PI) * 1e5)));
  AppendLE<uint16_t>(p, static_cast<uint16_t>(std::clamp(std::lround(s.pdop * 100), 0L, 9999L)));
  for (int i = 0; i < 6; ++i) AppendLE<uint8_t>(p, 0);
  AppendLE<int32_t>(p, 0);   // headVeh (not valid)
  AppendLE<int16_t>(p, 0);   // magDec
  AppendLE<uint16_t>(p, 0);  // magAcc
  return p;
}

std::vector<uint8_t> TimTpPayload(GpsTime pulse, double q_err_s) {
  std::vector<uint8_t> p;
  GpsWeekTime wt = ToWeekTow(pulse);
  AppendLE<uint32_t>(p, static_cast<uint32_t>(wt.tow_ns / 1'000'000));
  AppendLE<uint32_t>(p, 0);  // towSubMS: pulses on whole ms
  AppendLE<int32_t>(p, static_cast<int32_t>(std::lround(q_err_s * 1e12)));
  AppendLE<uint16_t>(p, static_cast<uint16_t>(wt.week));
  AppendLE<uint8_t>(p, 0x02);  // flags: time base GPS, UTC available
  AppendLE<uint8_t>(p, 0);
  return p;
}

std::vector<uint8_t> TimTm2Payload(const TimeMark& tm) {
  std::vector<uint8_t> p;
  uint8_t flags = 0x01 | (1 << 3) | (1 << 5) | (1 << 6);  // running, GNSS time base, UTC, valid
  if (tm.new_falling) flags |= 1 << 2;
  if (tm.new_rising) flags |= 1 << 7;
  GpsWeekTime r = ToWeekTow(tm.rising), f = ToWeekTow(tm.falling);
  AppendLE<uint8_t>(p, 0);  // EXTINT0
  AppendLE<uint8_t>(p, flags);
  AppendLE<uint16_t>(p, static_cast<uint16_t>(tm.count & 0xFFFF));
  AppendLE<uint16_t>(p, static_cast<uint16_t>(r.week));
  AppendLE<uint16_t>(p, static_cast<uint16_t>(f.week));
  AppendLE<uint32_t>(p, static_cast<uint32_t>(r.tow_ns / 1'000'000));
  AppendLE<uint32_t>(p, static_cast<uint32_t>(r.tow_ns % 1'000'000));
  AppendLE<uint32_t>(p, static_cast<uint32_t>(f.tow_ns / 1'000'000));
  AppendLE<uint32_t>(p, static_cast<uint32_t>(f.tow_ns % 1'000'000));
  AppendLE<uint32_t>(p, static_cast<uint32_t>(std::lround(tm.acc_est_s * 1e9)));
  return p;
}

std::string FormatRinex3ObsHeader(const RinexObsHeaderInfo& in) {
  std::string o;
  char buf[128];
  o += HeaderLine("     3.04           OBSERVATION DATA    G: GPS", "RINEX VERSION / TYPE");
  o += HeaderLine(Pad(in.program, 20) + Pad("dgkit", 20) + in.run_date, "PGM / RUN BY / DATE");
  o += HeaderLine("simulated by dgsim (see docs/dgsim.md)", "COMMENT");
  o += HeaderLine(in.marker_name, "MARKER NAME");
  o += HeaderLine("GEODETIC", "MARKER TYPE");
  o += HeaderLine(Pad("dgsim", 20) + "dgkit", "OBSERVER / AGENCY");
  o += HeaderLine(Pad("0", 20) + Pad(in.receiver_type, 20) + "1.0", "REC # / TYPE / VERS");
  o += HeaderLine(Pad("0", 20) + Pad(in.antenna_type, 16) + "NONE", "ANT # / TYPE");
  std::snprintf(buf, sizeof buf, "%14.4f%14.4f%14.4f", in.approx_r_e_m.x(), in.approx_r_e_m.y(),
                in.approx_r_e_m.z());
  o += HeaderLine(buf, "APPROX POSITION XYZ");
  o += HeaderLine("        0.0000        0.0000        0.0000", "ANTENNA: DELTA H/E/N");
  o += HeaderLine("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES");
  std::snprintf(buf, sizeof buf, "%10.3f", in.interval_s);
  o += HeaderLine(buf, "INTERVAL");
  CalendarTime c = ToGpsCalendar(in.first_obs);
  std::snprintf(buf, sizeof buf, "  %04d    %02d    %02d    %02d    %02d   %10.7f     GPS", c.year,
                c.month, c.day, c.hour, c.minute,
                c.second + static_cast<double>(c.nanosecond) * 1e-9);
  o += HeaderLine(buf, "TIME OF FIRST OBS");
  o += HeaderLine("", "END OF HEADER");
  return o;
}

std::string FormatRinex3ObsEpoch(const SimEpoch& ep) {
  std::string o;
  char buf[128];
  CalendarTime c = ToGpsCalendar(ep.tag);
  std::snprintf(buf, sizeof buf, "> %04d %02d %02d %02d %02d%11.7f  0%3d\n", c.year, c.month, c.day,
                c.hour, c.minute, c.second + static_cast<double>(c.nanosecond) * 1e-9,
                static_cast<int>(ep.obs.size()));
  o += buf;
  for (const auto& ob : ep.obs) {
    int ssi = std::clamp(static_cast<int>(ob.cn0_dbhz / 6.0), 1, 9);
    std::snprintf(buf, sizeof buf, "G%02d%14.3f %1d%14.3f%1d%1d%14.3f %1d%14.3f %1d\n", ob.prn,
                  ob.pseudorange_m, ssi, ob.carrier_cycles, ob.loss_of_lock ? 1 : 0, ssi,
                  ob.doppler_hz, ssi, ob.cn0_dbhz, ssi);
    o += buf;
  }
  return o;
}

}  // namespace dgsim::gnss
