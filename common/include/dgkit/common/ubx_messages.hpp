// UBX messages: decoded structs with units in their names, decoders (payload → Result<T>, an
// error naming the message and the lengths when the payload has the wrong size), a JSON
// rendering of any frame, and encoders for the configuration messages we send (CFG-PRT,
// CFG-MSG, CFG-RATE for u-blox 6/7/8, CFG-VALSET for u-blox 9+). Conventions: docs/ubx.md.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/common/ubx.hpp"

namespace dgkit::ubx {

// Class and id of the messages dgkit decodes or sends.
struct MsgId {
  uint8_t cls;
  uint8_t id;
};
inline constexpr MsgId kNavPvt{0x01, 0x07};
inline constexpr MsgId kNavSol{0x01, 0x06};
inline constexpr MsgId kNavTimeGps{0x01, 0x20};
inline constexpr MsgId kTimTp{0x0D, 0x01};
inline constexpr MsgId kTimTm2{0x0D, 0x03};
inline constexpr MsgId kRxmRaw{0x02, 0x10};
inline constexpr MsgId kRxmSfrb{0x02, 0x11};
inline constexpr MsgId kRxmSfrbx{0x02, 0x13};
inline constexpr MsgId kRxmRawx{0x02, 0x15};
inline constexpr MsgId kAckNak{0x05, 0x00};
inline constexpr MsgId kAckAck{0x05, 0x01};
inline constexpr MsgId kMonVer{0x0A, 0x04};
inline constexpr MsgId kCfgPrt{0x06, 0x00};
inline constexpr MsgId kCfgMsg{0x06, 0x01};
inline constexpr MsgId kCfgRate{0x06, 0x08};
inline constexpr MsgId kCfgValset{0x06, 0x8A};

// ---------------------------------------------------------------------------------------------
// Decoded messages

// NAV-PVT (01 07): 92 bytes (u-blox 8/9), 84 bytes (u-blox 7, without head_veh/mag_dec).
struct NavPvt {
  uint32_t itow_ms = 0;
  uint16_t year = 0;
  uint8_t month = 0, day = 0, hour = 0, minute = 0, second = 0;
  uint8_t valid = 0;  // bit0 validDate, bit1 validTime, bit2 fullyResolved, bit3 validMag
  uint32_t t_acc_ns = 0;
  int32_t nano_ns = 0;   // fraction of the UTC second, may be negative
  uint8_t fix_type = 0;  // 0 none, 1 DR, 2 2D, 3 3D, 4 GNSS+DR, 5 time only
  uint8_t flags = 0;     // bit0 gnssFixOK, bit1 diffSoln, bits 6-7 carrSoln
  uint8_t flags2 = 0;
  uint8_t num_sv = 0;
  double lon_deg = 0, lat_deg = 0;  // 1e-7 deg raw
  double height_m = 0;              // above the ellipsoid
  double h_msl_m = 0;               // above mean sea level
  double h_acc_m = 0, v_acc_m = 0;
  double vel_n_mps = 0, vel_e_mps = 0, vel_d_mps = 0;
  double g_speed_mps = 0;
  double head_mot_deg = 0;
  double s_acc_mps = 0;
  double head_acc_deg = 0;
  double p_dop = 0;
  bool has_head_veh = false;  // 92-byte form only
  double head_veh_deg = 0;
  double mag_dec_deg = 0, mag_acc_deg = 0;
};

// NAV-SOL (01 06), 52 bytes.
struct NavSol {
  uint32_t itow_ms = 0;
  int32_t ftow_ns = 0;
  int16_t week = 0;
  uint8_t gps_fix = 0;
  uint8_t flags = 0;  // bit0 gpsFixOK, bit1 diffSoln, bit2 wknSet, bit3 towSet
  double ecef_x_m = 0, ecef_y_m = 0, ecef_z_m = 0;  // cm raw
  double p_acc_m = 0;
  double ecef_vx_mps = 0, ecef_vy_mps = 0, ecef_vz_mps = 0;  // cm/s raw
  double s_acc_mps = 0;
  double p_dop = 0;
  uint8_t num_sv = 0;
};

// NAV-TIMEGPS (01 20), 16 bytes.
struct NavTimeGps {
  uint32_t itow_ms = 0;
  int32_t ftow_ns = 0;
  int16_t week = 0;
  int8_t leap_s = 0;
  uint8_t valid = 0;  // bit0 towValid, bit1 weekValid, bit2 leapSValid
  uint32_t t_acc_ns = 0;
};

// TIM-TP (0D 01), 16 bytes: the time of the next time pulse.
struct TimTp {
  uint32_t tow_ms = 0;
  uint32_t tow_sub_ms = 0;  // raw, units of 2^-32 ms
  double tow_sub_ns = 0;    // the same in ns
  int32_t q_err_ps = 0;     // quantization error of the pulse
  uint16_t week = 0;
  uint8_t flags = 0;     // bit0 timeBase (0 GNSS, 1 UTC), bit1 utc available
  uint8_t ref_info = 0;  // reserved before u-blox 8
};

// TIM-TM2 (0D 03), 28 bytes: time mark on EXTINT.
struct TimTm2 {
  uint8_t channel = 0;
  uint8_t flags = 0;  // bit0 mode, bit1 run, bit2 newFallingEdge, bits3-4 timeBase,
                      // bit5 utc, bit6 time valid, bit7 newRisingEdge
  uint16_t count = 0;
  uint16_t week_rising = 0, week_falling = 0;
  uint32_t tow_rising_ms = 0, tow_sub_rising_ns = 0;
  uint32_t tow_falling_ms = 0, tow_sub_falling_ns = 0;
  uint32_t acc_est_ns = 0;
  uint8_t time_base() const { return (flags >> 3) & 0x3; }
  bool new_rising_edge() const { return flags & 0x80; }
  bool new_falling_edge() const { return flags & 0x04; }
  bool time_valid() const { return flags & 0x40; }
};

// RXM-RAW (02 10), 8 + 24*numSV bytes (u-blox 6 and earlier, Antaris 4).
struct RxmRawSat {
  double cp_cycles = 0;   // carrier phase, L1 cycles
  double pr_m = 0;        // pseudorange
  double doppler_hz = 0;  // R4 in the message
  uint8_t sv = 0;         // PRN; SBAS 120..158
  int8_t mes_qi = 0;      // measurement quality (>= 4 code lock, >= 5 carrier lock)
  int8_t cno_dbhz = 0;
  uint8_t lli = 0;  // loss-of-lock indicator, RINEX definition
};
struct RxmRaw {
  int32_t itow_ms = 0;  // measurement time of week (x.999 s on the timing receivers)
  int16_t week = 0;
  std::vector<RxmRawSat> sats;
};

// RXM-SFRB (02 11), 42 bytes: one GPS subframe (or SBAS message) of 10 words.
struct RxmSfrb {
  uint8_t channel = 0;
  uint8_t svid = 0;
  // The data bits of each word (docs/ubx.md): for GPS the low 24 bits (the top byte, a sign
  // extension, is masked); for SBAS (svid >= 120) all 32 bits, which carry the message.
  std::array<uint32_t, 10> words{};
  std::array<uint32_t, 10> raw_words{};  // as the receiver sent them
  bool is_sbas() const { return svid >= 120; }
};

// RXM-RAWX (02 15), 16 + 32*numMeas bytes (u-blox 8+).
struct RxmRawxMeas {
  double pr_m = 0;
  double cp_cycles = 0;
  double doppler_hz = 0;  // R4 in the message
  uint8_t gnss_id = 0;    // 0 GPS, 1 SBAS, 2 Galileo, 3 BeiDou, 5 QZSS, 6 GLONASS
  uint8_t sv_id = 0;
  uint8_t sig_id = 0;   // reserved on u-blox 8 (message version 0)
  uint8_t freq_id = 0;  // GLONASS frequency slot + 7
  uint16_t locktime_ms = 0;
  uint8_t cno_dbhz = 0;
  uint8_t pr_stdev = 0, cp_stdev = 0, do_stdev = 0;  // low 4 bits, raw codes
  uint8_t trk_stat = 0;            // bit0 prValid, bit1 cpValid, bit2 halfCyc, bit3 subHalfCyc
  double pr_stdev_m() const;       // 0.01 * 2^n m
  double cp_stdev_cycles() const;  // 0.004 * n cycles
  double do_stdev_hz() const;      // 0.002 * 2^n Hz
  bool pr_valid() const { return trk_stat & 0x01; }
  bool cp_valid() const { return trk_stat & 0x02; }
};
struct RxmRawx {
  double rcv_tow_s = 0;
  uint16_t week = 0;
  int8_t leap_s = 0;
  uint8_t rec_stat = 0;  // bit0 leapSec valid, bit1 clkReset
  uint8_t version = 0;   // reserved on u-blox 8
  std::vector<RxmRawxMeas> meas;
};

// RXM-SFRBX (02 13), 8 + 4*numWords bytes: a broadcast navigation data subframe.
struct RxmSfrbx {
  uint8_t gnss_id = 0, sv_id = 0;
  uint8_t sig_id = 0;  // reserved before u-blox 9
  uint8_t freq_id = 0;
  uint8_t channel = 0;
  uint8_t version = 0;
  // As given. GPS L1 C/A: one navigation word per entry, bits 31-30 D29*/D30*, bits 29-0 the
  // word (bit 29 first transmitted); docs/ubx.md, "RXM-SFRBX, GPS L1 C/A".
  std::vector<uint32_t> words;
};

// ACK-ACK (05 01) and ACK-NAK (05 00), 2 bytes.
struct Ack {
  bool acknowledged = false;  // true for ACK-ACK
  uint8_t cls = 0, id = 0;    // the message acknowledged
};

// MON-VER (0A 04), 40 + 30*N bytes.
struct MonVer {
  std::string sw_version, hw_version;
  std::vector<std::string> extensions;
};

Result<NavPvt> DecodeNavPvt(std::span<const uint8_t> payload);
Result<NavSol> DecodeNavSol(std::span<const uint8_t> payload);
Result<NavTimeGps> DecodeNavTimeGps(std::span<const uint8_t> payload);
Result<TimTp> DecodeTimTp(std::span<const uint8_t> payload);
Result<TimTm2> DecodeTimTm2(std::span<const uint8_t> payload);
Result<RxmRaw> DecodeRxmRaw(std::span<const uint8_t> payload);
Result<RxmSfrb> DecodeRxmSfrb(std::span<const uint8_t> payload);
Result<RxmRawx> DecodeRxmRawx(std::span<const uint8_t> payload);
Result<RxmSfrbx> DecodeRxmSfrbx(std::span<const uint8_t> payload);
// `acknowledged` from the id (ACK-ACK 0x01, ACK-NAK 0x00).
Result<Ack> DecodeAck(uint8_t id, std::span<const uint8_t> payload);
Result<MonVer> DecodeMonVer(std::span<const uint8_t> payload);

// True for the class/id pairs above that have a decoder.
bool HasDecoder(uint8_t cls, uint8_t id);

// JSON of one message: {"name": ..., decoded fields...}; for a message without a decoder
// {"name", "payload_hex"}; for a decodable message whose payload is malformed also "error".
nlohmann::json UbxToJson(uint8_t cls, uint8_t id, std::span<const uint8_t> payload);

// ---------------------------------------------------------------------------------------------
// Encoders (complete frames with checksum)

// CFG-PRT protocol mask bits (u-blox 6/M8 protocol descriptions).
inline constexpr uint16_t kProtoUbx = 0x0001;
inline constexpr uint16_t kProtoNmea = 0x0002;
inline constexpr uint16_t kProtoRtcm2 = 0x0004;
inline constexpr uint16_t kProtoRtcm3 = 0x0020;  // u-blox 8 protocol 20+
// CFG-PRT port IDs.
inline constexpr uint8_t kPortI2c = 0, kPortUart1 = 1, kPortUart2 = 2, kPortUsb = 3, kPortSpi = 4;
// UART mode 8 data bits, no parity, 1 stop bit (bit 4 set for Antaris 4 compatibility).
inline constexpr uint32_t kUartMode8N1 = 0x000008D0;

std::vector<uint8_t> EncodeCfgPrtUart(uint8_t port_id, uint32_t baud, uint16_t in_proto_mask,
                                      uint16_t out_proto_mask, uint32_t mode = kUartMode8N1);
std::vector<uint8_t> EncodeCfgPrtUsb(uint16_t in_proto_mask, uint16_t out_proto_mask);
// CFG-MSG, 3-byte form: output rate of (cls, id) on the port this command arrives on.
std::vector<uint8_t> EncodeCfgMsg(uint8_t cls, uint8_t id, uint8_t rate);
// CFG-MSG, 8-byte form: one rate per port (I2C, UART1, UART2, USB, SPI, reserved).
std::vector<uint8_t> EncodeCfgMsgPorts(uint8_t cls, uint8_t id,
                                       const std::array<uint8_t, 6>& rates);
// CFG-RATE: measurement period ms, navigation rate in measurement cycles, time reference
// (0 UTC, 1 GPS).
std::vector<uint8_t> EncodeCfgRate(uint16_t meas_rate_ms, uint16_t nav_rate, uint16_t time_ref);

// CFG-VALSET (u-blox 9+) layers.
inline constexpr uint8_t kLayerRam = 0x01, kLayerBbr = 0x02, kLayerFlash = 0x04;

// Configuration key IDs, from pyubx2 src/pyubx2/ubxtypes_configdb.py (which transcribes the
// u-blox ZED-F9P interface description's configuration database). The UART2 keys were checked
// against u-blox F9 HPG 1.32 Interface Description UBX-22008968 R01, section 6.9.34-6.9.36
// (CFG-UART2, CFG-UART2INPROT, CFG-UART2OUTPROT, pp. 271-273) and its CFG-MSGOUT group (
// every message has five keys in the order I2C, UART1, UART2, USB, SPI); docs/ubx.md.
namespace cfg_key {
inline constexpr uint32_t kRateMeas = 0x30210001;                // CFG-RATE-MEAS U2 ms
inline constexpr uint32_t kRateNav = 0x30210002;                 // CFG-RATE-NAV U2 cycles
inline constexpr uint32_t kRateTimeref = 0x20210003;             // CFG-RATE-TIMEREF E1
inline constexpr uint32_t kUart1Baudrate = 0x40520001;           // CFG-UART1-BAUDRATE U4
inline constexpr uint32_t kUart1InprotUbx = 0x10730001;          // CFG-UART1INPROT-UBX L
inline constexpr uint32_t kUart1OutprotUbx = 0x10740001;         // CFG-UART1OUTPROT-UBX L
inline constexpr uint32_t kUart1OutprotNmea = 0x10740002;        // CFG-UART1OUTPROT-NMEA L
inline constexpr uint32_t kUart2Baudrate = 0x40530001;           // CFG-UART2-BAUDRATE U4
inline constexpr uint32_t kUart2InprotUbx = 0x10750001;          // CFG-UART2INPROT-UBX L
inline constexpr uint32_t kUart2OutprotUbx = 0x10760001;         // CFG-UART2OUTPROT-UBX L
inline constexpr uint32_t kUart2OutprotNmea = 0x10760002;        // CFG-UART2OUTPROT-NMEA L
inline constexpr uint32_t kUsbOutprotUbx = 0x10780001;           // CFG-USBOUTPROT-UBX L
inline constexpr uint32_t kUsbOutprotNmea = 0x10780002;          // CFG-USBOUTPROT-NMEA L
inline constexpr uint32_t kMsgoutUbxRxmRawxUart1 = 0x209102A5;   // U1
inline constexpr uint32_t kMsgoutUbxRxmRawxUart2 = 0x209102A6;   // U1
inline constexpr uint32_t kMsgoutUbxRxmRawxUsb = 0x209102A7;     // U1
inline constexpr uint32_t kMsgoutUbxRxmSfrbxUart1 = 0x20910232;  // U1
inline constexpr uint32_t kMsgoutUbxRxmSfrbxUart2 = 0x20910233;  // U1
inline constexpr uint32_t kMsgoutUbxRxmSfrbxUsb = 0x20910234;    // U1
inline constexpr uint32_t kMsgoutUbxNavPvtUart1 = 0x20910007;    // U1
inline constexpr uint32_t kMsgoutUbxNavPvtUart2 = 0x20910008;    // U1
inline constexpr uint32_t kMsgoutUbxNavPvtUsb = 0x20910009;      // U1
inline constexpr uint32_t kMsgoutUbxTimTm2Uart1 = 0x20910179;    // U1
inline constexpr uint32_t kMsgoutUbxTimTm2Uart2 = 0x2091017A;    // U1
inline constexpr uint32_t kMsgoutUbxTimTm2Usb = 0x2091017B;      // U1
}  // namespace cfg_key

// Value size in bytes from a key ID's size bits 28-30 (1 bit and 1 byte both take one byte);
// 0 for a reserved size code.
size_t CfgKeyValueBytes(uint32_t key_id);

struct CfgItem {
  uint32_t key_id = 0;
  uint64_t value = 0;  // the low CfgKeyValueBytes(key_id) bytes are sent, little-endian
};
// CFG-VALSET version 0; error on a key with a reserved size code or a value that does not fit.
Result<std::vector<uint8_t>> EncodeCfgValset(uint8_t layers, std::span<const CfgItem> items);

}  // namespace dgkit::ubx
