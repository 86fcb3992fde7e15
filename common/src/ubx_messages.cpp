// UBX message decoders, JSON rendering and configuration encoders (docs/ubx.md).
// Field layouts: u-blox 6 / M8 / ZED-F9P protocol descriptions as transcribed in
// ../shared/reference/sensors-and-protocols.md.
#include "dgkit/common/ubx_messages.hpp"

#include <cmath>
#include <cstdio>
#include <string_view>

#include "dgkit/common/bytes.hpp"

namespace dgkit::ubx {

using bytes::LoadLE;

namespace {

Status LengthError(const char* name, size_t got, const std::string& expected) {
  return Status::Error(std::string("UBX ") + name + ": payload of " + std::to_string(got) +
                       " bytes, expected " + expected);
}

// A fixed-size text field, up to its first NUL.
std::string FixedString(const uint8_t* p, size_t n) {
  size_t len = 0;
  while (len < n && p[len] != 0) ++len;
  return std::string(reinterpret_cast<const char*>(p), len);
}

template <typename T>
T At(std::span<const uint8_t> p, size_t off) {
  return LoadLE<T>(p.data() + off);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Decoders

Result<NavPvt> DecodeNavPvt(std::span<const uint8_t> p) {
  if (p.size() != 92 && p.size() != 84) return LengthError("NAV-PVT", p.size(), "92 (or 84)");
  NavPvt m;
  m.itow_ms = At<uint32_t>(p, 0);
  m.year = At<uint16_t>(p, 4);
  m.month = p[6];
  m.day = p[7];
  m.hour = p[8];
  m.minute = p[9];
  m.second = p[10];
  m.valid = p[11];
  m.t_acc_ns = At<uint32_t>(p, 12);
  m.nano_ns = At<int32_t>(p, 16);
  m.fix_type = p[20];
  m.flags = p[21];
  m.flags2 = p[22];
  m.num_sv = p[23];
  m.lon_deg = At<int32_t>(p, 24) * 1e-7;
  m.lat_deg = At<int32_t>(p, 28) * 1e-7;
  m.height_m = At<int32_t>(p, 32) * 1e-3;
  m.h_msl_m = At<int32_t>(p, 36) * 1e-3;
  m.h_acc_m = At<uint32_t>(p, 40) * 1e-3;
  m.v_acc_m = At<uint32_t>(p, 44) * 1e-3;
  m.vel_n_mps = At<int32_t>(p, 48) * 1e-3;
  m.vel_e_mps = At<int32_t>(p, 52) * 1e-3;
  m.vel_d_mps = At<int32_t>(p, 56) * 1e-3;
  m.g_speed_mps = At<int32_t>(p, 60) * 1e-3;
  m.head_mot_deg = At<int32_t>(p, 64) * 1e-5;
  m.s_acc_mps = At<uint32_t>(p, 68) * 1e-3;
  m.head_acc_deg = At<uint32_t>(p, 72) * 1e-5;
  m.p_dop = At<uint16_t>(p, 76) * 0.01;
  if (p.size() == 92) {
    m.has_head_veh = true;
    m.head_veh_deg = At<int32_t>(p, 84) * 1e-5;
    m.mag_dec_deg = At<int16_t>(p, 88) * 1e-2;
    m.mag_acc_deg = At<uint16_t>(p, 90) * 1e-2;
  }
  return m;
}

Result<NavSol> DecodeNavSol(std::span<const uint8_t> p) {
  if (p.size() != 52) return LengthError("NAV-SOL", p.size(), "52");
  NavSol m;
  m.itow_ms = At<uint32_t>(p, 0);
  m.ftow_ns = At<int32_t>(p, 4);
  m.week = At<int16_t>(p, 8);
  m.gps_fix = p[10];
  m.flags = p[11];
  m.ecef_x_m = At<int32_t>(p, 12) * 0.01;
  m.ecef_y_m = At<int32_t>(p, 16) * 0.01;
  m.ecef_z_m = At<int32_t>(p, 20) * 0.01;
  m.p_acc_m = At<uint32_t>(p, 24) * 0.01;
  m.ecef_vx_mps = At<int32_t>(p, 28) * 0.01;
  m.ecef_vy_mps = At<int32_t>(p, 32) * 0.01;
  m.ecef_vz_mps = At<int32_t>(p, 36) * 0.01;
  m.s_acc_mps = At<uint32_t>(p, 40) * 0.01;
  m.p_dop = At<uint16_t>(p, 44) * 0.01;
  m.num_sv = p[47];
  return m;
}

Result<NavTimeGps> DecodeNavTimeGps(std::span<const uint8_t> p) {
  if (p.size() != 16) return LengthError("NAV-TIMEGPS", p.size(), "16");
  NavTimeGps m;
  m.itow_ms = At<uint32_t>(p, 0);
  m.ftow_ns = At<int32_t>(p, 4);
  m.week = At<int16_t>(p, 8);
  m.leap_s = At<int8_t>(p, 10);
  m.valid = p[11];
  m.t_acc_ns = At<uint32_t>(p, 12);
  return m;
}

Result<TimTp> DecodeTimTp(std::span<const uint8_t> p) {
  if (p.size() != 16) return LengthError("TIM-TP", p.size(), "16");
  TimTp m;
  m.tow_ms = At<uint32_t>(p, 0);
  m.tow_sub_ms = At<uint32_t>(p, 4);
  m.tow_sub_ns = std::ldexp(static_cast<double>(m.tow_sub_ms), -32) * 1e6;
  m.q_err_ps = At<int32_t>(p, 8);
  m.week = At<uint16_t>(p, 12);
  m.flags = p[14];
  m.ref_info = p[15];
  return m;
}

Result<TimTm2> DecodeTimTm2(std::span<const uint8_t> p) {
  if (p.size() != 28) return LengthError("TIM-TM2", p.size(), "28");
  TimTm2 m;
  m.channel = p[0];
  m.flags = p[1];
  m.count = At<uint16_t>(p, 2);
  m.week_rising = At<uint16_t>(p, 4);
  m.week_falling = At<uint16_t>(p, 6);
  m.tow_rising_ms = At<uint32_t>(p, 8);
  m.tow_sub_rising_ns = At<uint32_t>(p, 12);
  m.tow_falling_ms = At<uint32_t>(p, 16);
  m.tow_sub_falling_ns = At<uint32_t>(p, 20);
  m.acc_est_ns = At<uint32_t>(p, 24);
  return m;
}

Result<RxmRaw> DecodeRxmRaw(std::span<const uint8_t> p) {
  if (p.size() < 8) return LengthError("RXM-RAW", p.size(), "at least 8");
  const size_t n = p[6];
  if (p.size() != 8 + 24 * n) {
    return LengthError("RXM-RAW", p.size(), "8 + 24*numSV = " + std::to_string(8 + 24 * n));
  }
  RxmRaw m;
  m.itow_ms = At<int32_t>(p, 0);
  m.week = At<int16_t>(p, 4);
  m.sats.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t o = 8 + 24 * i;
    RxmRawSat& s = m.sats[i];
    s.cp_cycles = At<double>(p, o);
    s.pr_m = At<double>(p, o + 8);
    s.doppler_hz = At<float>(p, o + 16);
    s.sv = p[o + 20];
    s.mes_qi = At<int8_t>(p, o + 21);
    s.cno_dbhz = At<int8_t>(p, o + 22);
    s.lli = p[o + 23];
  }
  return m;
}

Result<RxmSfrb> DecodeRxmSfrb(std::span<const uint8_t> p) {
  if (p.size() != 42) return LengthError("RXM-SFRB", p.size(), "42");
  RxmSfrb m;
  m.channel = p[0];
  m.svid = p[1];
  // GPS: only the low 24 bits are data, the top byte is the sign extension of bit 23 (gpsd
  // masks it the same way). SBAS: the 250-bit message fills the words' full 32 bits (RTKLIB's
  // sbsdecodemsg reads all of them; on ubx_20080526.ubx half of the SBAS top bytes are not a
  // sign extension), so nothing is masked.
  const uint32_t mask = m.is_sbas() ? 0xFFFFFFFFu : 0x00FFFFFFu;
  for (size_t i = 0; i < 10; ++i) {
    m.raw_words[i] = At<uint32_t>(p, 2 + 4 * i);
    m.words[i] = m.raw_words[i] & mask;
  }
  return m;
}

double RxmRawxMeas::pr_stdev_m() const {
  return 0.01 * std::ldexp(1.0, pr_stdev);
}
double RxmRawxMeas::cp_stdev_cycles() const {
  return 0.004 * cp_stdev;
}
double RxmRawxMeas::do_stdev_hz() const {
  return 0.002 * std::ldexp(1.0, do_stdev);
}

Result<RxmRawx> DecodeRxmRawx(std::span<const uint8_t> p) {
  if (p.size() < 16) return LengthError("RXM-RAWX", p.size(), "at least 16");
  const size_t n = p[11];
  if (p.size() != 16 + 32 * n) {
    return LengthError("RXM-RAWX", p.size(), "16 + 32*numMeas = " + std::to_string(16 + 32 * n));
  }
  RxmRawx m;
  m.rcv_tow_s = At<double>(p, 0);
  m.week = At<uint16_t>(p, 8);
  m.leap_s = At<int8_t>(p, 10);
  m.rec_stat = p[12];
  m.version = p[13];
  m.meas.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t o = 16 + 32 * i;
    RxmRawxMeas& s = m.meas[i];
    s.pr_m = At<double>(p, o);
    s.cp_cycles = At<double>(p, o + 8);
    s.doppler_hz = At<float>(p, o + 16);
    s.gnss_id = p[o + 20];
    s.sv_id = p[o + 21];
    s.sig_id = p[o + 22];
    s.freq_id = p[o + 23];
    s.locktime_ms = At<uint16_t>(p, o + 24);
    s.cno_dbhz = p[o + 26];
    s.pr_stdev = p[o + 27] & 0x0F;
    s.cp_stdev = p[o + 28] & 0x0F;
    s.do_stdev = p[o + 29] & 0x0F;
    s.trk_stat = p[o + 30];
  }
  return m;
}

Result<RxmSfrbx> DecodeRxmSfrbx(std::span<const uint8_t> p) {
  if (p.size() < 8) return LengthError("RXM-SFRBX", p.size(), "at least 8");
  const size_t n = p[4];
  if (p.size() != 8 + 4 * n) {
    return LengthError("RXM-SFRBX", p.size(), "8 + 4*numWords = " + std::to_string(8 + 4 * n));
  }
  RxmSfrbx m;
  m.gnss_id = p[0];
  m.sv_id = p[1];
  m.sig_id = p[2];
  m.freq_id = p[3];
  m.channel = p[5];
  m.version = p[6];
  m.words.resize(n);
  for (size_t i = 0; i < n; ++i) m.words[i] = At<uint32_t>(p, 8 + 4 * i);
  return m;
}

Result<Ack> DecodeAck(uint8_t id, std::span<const uint8_t> p) {
  const char* name = id == kAckAck.id ? "ACK-ACK" : "ACK-NAK";
  if (p.size() != 2) return LengthError(name, p.size(), "2");
  return Ack{id == kAckAck.id, p[0], p[1]};
}

Result<MonVer> DecodeMonVer(std::span<const uint8_t> p) {
  if (p.size() < 40 || (p.size() - 40) % 30 != 0) {
    return LengthError("MON-VER", p.size(), "40 + 30*N");
  }
  MonVer m;
  m.sw_version = FixedString(p.data(), 30);
  m.hw_version = FixedString(p.data() + 30, 10);
  for (size_t o = 40; o < p.size(); o += 30) m.extensions.push_back(FixedString(p.data() + o, 30));
  return m;
}

bool HasDecoder(uint8_t cls, uint8_t id) {
  for (MsgId m : {kNavPvt, kNavSol, kNavTimeGps, kTimTp, kTimTm2, kRxmRaw, kRxmSfrb, kRxmRawx,
                  kRxmSfrbx, kAckAck, kAckNak, kMonVer}) {
    if (m.cls == cls && m.id == id) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// JSON

namespace {

using nlohmann::json;

json ToJson(const NavPvt& m) {
  json j = {{"itow_ms", m.itow_ms},
            {"year", m.year},
            {"month", m.month},
            {"day", m.day},
            {"hour", m.hour},
            {"minute", m.minute},
            {"second", m.second},
            {"valid", m.valid},
            {"t_acc_ns", m.t_acc_ns},
            {"nano_ns", m.nano_ns},
            {"fix_type", m.fix_type},
            {"flags", m.flags},
            {"flags2", m.flags2},
            {"num_sv", m.num_sv},
            {"lon_deg", m.lon_deg},
            {"lat_deg", m.lat_deg},
            {"height_m", m.height_m},
            {"h_msl_m", m.h_msl_m},
            {"h_acc_m", m.h_acc_m},
            {"v_acc_m", m.v_acc_m},
            {"vel_n_mps", m.vel_n_mps},
            {"vel_e_mps", m.vel_e_mps},
            {"vel_d_mps", m.vel_d_mps},
            {"g_speed_mps", m.g_speed_mps},
            {"head_mot_deg", m.head_mot_deg},
            {"s_acc_mps", m.s_acc_mps},
            {"head_acc_deg", m.head_acc_deg},
            {"p_dop", m.p_dop}};
  if (m.has_head_veh) {
    j["head_veh_deg"] = m.head_veh_deg;
    j["mag_dec_deg"] = m.mag_dec_deg;
    j["mag_acc_deg"] = m.mag_acc_deg;
  }
  return j;
}

json ToJson(const NavSol& m) {
  return {{"itow_ms", m.itow_ms},
          {"ftow_ns", m.ftow_ns},
          {"week", m.week},
          {"gps_fix", m.gps_fix},
          {"flags", m.flags},
          {"ecef_x_m", m.ecef_x_m},
          {"ecef_y_m", m.ecef_y_m},
          {"ecef_z_m", m.ecef_z_m},
          {"p_acc_m", m.p_acc_m},
          {"ecef_vx_mps", m.ecef_vx_mps},
          {"ecef_vy_mps", m.ecef_vy_mps},
          {"ecef_vz_mps", m.ecef_vz_mps},
          {"s_acc_mps", m.s_acc_mps},
          {"p_dop", m.p_dop},
          {"num_sv", m.num_sv}};
}

json ToJson(const NavTimeGps& m) {
  return {{"itow_ms", m.itow_ms}, {"ftow_ns", m.ftow_ns}, {"week", m.week},
          {"leap_s", m.leap_s},   {"valid", m.valid},     {"t_acc_ns", m.t_acc_ns}};
}

json ToJson(const TimTp& m) {
  return {{"tow_ms", m.tow_ms},
          {"tow_sub_ms", m.tow_sub_ms},
          {"tow_sub_ns", m.tow_sub_ns},
          {"q_err_ps", m.q_err_ps},
          {"week", m.week},
          {"flags", m.flags},
          {"ref_info", m.ref_info}};
}

json ToJson(const TimTm2& m) {
  return {{"channel", m.channel},
          {"flags", m.flags},
          {"count", m.count},
          {"time_base", m.time_base()},
          {"new_rising_edge", m.new_rising_edge()},
          {"new_falling_edge", m.new_falling_edge()},
          {"time_valid", m.time_valid()},
          {"week_rising", m.week_rising},
          {"tow_rising_ms", m.tow_rising_ms},
          {"tow_sub_rising_ns", m.tow_sub_rising_ns},
          {"week_falling", m.week_falling},
          {"tow_falling_ms", m.tow_falling_ms},
          {"tow_sub_falling_ns", m.tow_sub_falling_ns},
          {"acc_est_ns", m.acc_est_ns}};
}

json ToJson(const RxmRaw& m) {
  json sats = json::array();
  for (const auto& s : m.sats) {
    sats.push_back({{"sv", s.sv},
                    {"pr_m", s.pr_m},
                    {"cp_cycles", s.cp_cycles},
                    {"doppler_hz", s.doppler_hz},
                    {"mes_qi", s.mes_qi},
                    {"cno_dbhz", s.cno_dbhz},
                    {"lli", s.lli}});
  }
  return {{"itow_ms", m.itow_ms}, {"week", m.week}, {"num_sv", m.sats.size()}, {"sats", sats}};
}

json ToJson(const RxmSfrb& m) {
  return {{"channel", m.channel}, {"svid", m.svid}, {"sbas", m.is_sbas()}, {"words", m.words}};
}

json ToJson(const RxmRawx& m) {
  json meas = json::array();
  for (const auto& s : m.meas) {
    meas.push_back({{"gnss_id", s.gnss_id},
                    {"sv_id", s.sv_id},
                    {"sig_id", s.sig_id},
                    {"freq_id", s.freq_id},
                    {"pr_m", s.pr_m},
                    {"cp_cycles", s.cp_cycles},
                    {"doppler_hz", s.doppler_hz},
                    {"locktime_ms", s.locktime_ms},
                    {"cno_dbhz", s.cno_dbhz},
                    {"pr_stdev_m", s.pr_stdev_m()},
                    {"cp_stdev_cycles", s.cp_stdev_cycles()},
                    {"do_stdev_hz", s.do_stdev_hz()},
                    {"trk_stat", s.trk_stat}});
  }
  return {{"rcv_tow_s", m.rcv_tow_s},
          {"week", m.week},
          {"leap_s", m.leap_s},
          {"rec_stat", m.rec_stat},
          {"version", m.version},
          {"num_meas", m.meas.size()},
          {"meas", meas}};
}

json ToJson(const RxmSfrbx& m) {
  return {{"gnss_id", m.gnss_id}, {"sv_id", m.sv_id},     {"sig_id", m.sig_id},
          {"freq_id", m.freq_id}, {"channel", m.channel}, {"version", m.version},
          {"words", m.words}};
}

json ToJson(const Ack& m) {
  return {{"ack_class", m.cls}, {"ack_id", m.id}, {"ack_name", MessageName(m.cls, m.id)}};
}

json ToJson(const MonVer& m) {
  return {{"sw_version", m.sw_version}, {"hw_version", m.hw_version}, {"extensions", m.extensions}};
}

template <typename T>
json Render(const std::string& name, const Result<T>& r, std::span<const uint8_t> payload) {
  if (!r.ok()) {
    return {{"name", name}, {"error", r.message()}, {"payload_hex", bytes::ToHex(payload)}};
  }
  json j = ToJson(r.value());
  j["name"] = name;
  return j;
}

}  // namespace

nlohmann::json UbxToJson(uint8_t cls, uint8_t id, std::span<const uint8_t> payload) {
  const std::string name = MessageName(cls, id);
  auto is = [&](MsgId m) { return m.cls == cls && m.id == id; };
  if (is(kNavPvt)) return Render(name, DecodeNavPvt(payload), payload);
  if (is(kNavSol)) return Render(name, DecodeNavSol(payload), payload);
  if (is(kNavTimeGps)) return Render(name, DecodeNavTimeGps(payload), payload);
  if (is(kTimTp)) return Render(name, DecodeTimTp(payload), payload);
  if (is(kTimTm2)) return Render(name, DecodeTimTm2(payload), payload);
  if (is(kRxmRaw)) return Render(name, DecodeRxmRaw(payload), payload);
  if (is(kRxmSfrb)) return Render(name, DecodeRxmSfrb(payload), payload);
  if (is(kRxmRawx)) return Render(name, DecodeRxmRawx(payload), payload);
  if (is(kRxmSfrbx)) return Render(name, DecodeRxmSfrbx(payload), payload);
  if (is(kAckAck) || is(kAckNak)) return Render(name, DecodeAck(id, payload), payload);
  if (is(kMonVer)) return Render(name, DecodeMonVer(payload), payload);
  return {{"name", name}, {"payload_hex", bytes::ToHex(payload)}};
}

// ---------------------------------------------------------------------------------------------
// Encoders

namespace {

// The payloads built here are far below kMaxPayloadBytes, so EncodeFrame cannot fail.
std::vector<uint8_t> BuildFrame(MsgId m, const std::vector<uint8_t>& payload) {
  return std::move(EncodeFrame(m.cls, m.id, payload).value());
}

std::vector<uint8_t> CfgPrtPayload(uint8_t port_id, uint32_t mode, uint32_t baud, uint16_t in_mask,
                                   uint16_t out_mask) {
  std::vector<uint8_t> p;
  p.push_back(port_id);
  p.push_back(0);                      // reserved
  bytes::AppendLE<uint16_t>(p, 0);     // txReady: disabled
  bytes::AppendLE<uint32_t>(p, mode);  // UART mode (0 for USB)
  bytes::AppendLE<uint32_t>(p, baud);  // baud rate (0 for USB)
  bytes::AppendLE<uint16_t>(p, in_mask);
  bytes::AppendLE<uint16_t>(p, out_mask);
  bytes::AppendLE<uint16_t>(p, 0);  // flags
  bytes::AppendLE<uint16_t>(p, 0);  // reserved
  return p;
}

}  // namespace

std::vector<uint8_t> EncodeCfgPrtUart(uint8_t port_id, uint32_t baud, uint16_t in_proto_mask,
                                      uint16_t out_proto_mask, uint32_t mode) {
  return BuildFrame(kCfgPrt, CfgPrtPayload(port_id, mode, baud, in_proto_mask, out_proto_mask));
}

std::vector<uint8_t> EncodeCfgPrtUsb(uint16_t in_proto_mask, uint16_t out_proto_mask) {
  return BuildFrame(kCfgPrt, CfgPrtPayload(kPortUsb, 0, 0, in_proto_mask, out_proto_mask));
}

std::vector<uint8_t> EncodeCfgMsg(uint8_t cls, uint8_t id, uint8_t rate) {
  return BuildFrame(kCfgMsg, {cls, id, rate});
}

std::vector<uint8_t> EncodeCfgMsgPorts(uint8_t cls, uint8_t id,
                                       const std::array<uint8_t, 6>& rates) {
  std::vector<uint8_t> p{cls, id};
  p.insert(p.end(), rates.begin(), rates.end());
  return BuildFrame(kCfgMsg, p);
}

std::vector<uint8_t> EncodeCfgRate(uint16_t meas_rate_ms, uint16_t nav_rate, uint16_t time_ref) {
  std::vector<uint8_t> p;
  bytes::AppendLE<uint16_t>(p, meas_rate_ms);
  bytes::AppendLE<uint16_t>(p, nav_rate);
  bytes::AppendLE<uint16_t>(p, time_ref);
  return BuildFrame(kCfgRate, p);
}

size_t CfgKeyValueBytes(uint32_t key_id) {
  switch ((key_id >> 28) & 0x7) {
    case 1:  // one bit, sent as one byte
    case 2:
      return 1;
    case 3:
      return 2;
    case 4:
      return 4;
    case 5:
      return 8;
    default:
      return 0;
  }
}

Result<std::vector<uint8_t>> EncodeCfgValset(uint8_t layers, std::span<const CfgItem> items) {
  std::vector<uint8_t> p{0x00, layers, 0x00, 0x00};  // version 0, layers, reserved
  for (const CfgItem& item : items) {
    const size_t n = CfgKeyValueBytes(item.key_id);
    char key[16];
    std::snprintf(key, sizeof key, "0x%08X", item.key_id);
    if (n == 0) {
      return Status::Error(std::string("CFG-VALSET: key ") + key + " has a reserved size code");
    }
    const bool one_bit = ((item.key_id >> 28) & 0x7) == 1;
    if (n < 8) {
      // The value must fit: zero-extended, or sign-extended for signed keys.
      const uint64_t high = item.value >> (8 * n);
      const uint64_t all_ones = ~uint64_t{0} >> (8 * n);
      const bool sign_set = (item.value >> (8 * n - 1)) & 1;
      const bool fits = high == 0 || (high == all_ones && sign_set && !one_bit);
      if (!fits || (one_bit && item.value > 1)) {
        return Status::Error(std::string("CFG-VALSET: value ") + std::to_string(item.value) +
                             " does not fit key " + key);
      }
    }
    bytes::AppendLE<uint32_t>(p, item.key_id);
    for (size_t i = 0; i < n; ++i) p.push_back(static_cast<uint8_t>(item.value >> (8 * i)));
  }
  return EncodeFrame(kCfgValset.cls, kCfgValset.id, p);
}

}  // namespace dgkit::ubx
