// UBX decoders (units, lengths), JSON rendering, and encoders (known byte strings, round trips).
#include <gtest/gtest.h>

#include <bit>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/common/ubx_messages.hpp"

namespace dgkit::ubx {
namespace {

using bytes::StoreLE;

std::vector<uint8_t> Hex(const std::string& s) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i < s.size();) {
    if (s[i] == ' ') {
      ++i;
      continue;
    }
    out.push_back(static_cast<uint8_t>(std::stoi(s.substr(i, 2), nullptr, 16)));
    i += 2;
  }
  return out;
}

// Frames a payload, runs it through the framer and returns the payload the framer found.
std::vector<uint8_t> ThroughFramer(const std::vector<uint8_t>& frame, uint8_t* cls, uint8_t* id) {
  Framer framer;
  framer.Push(frame);
  framer.Finish();
  Frame f;
  EXPECT_TRUE(framer.Next(&f));
  *cls = f.cls;
  *id = f.id;
  return std::vector<uint8_t>(f.payload.begin(), f.payload.end());
}

TEST(UbxDecode, NavPvtUnits) {
  std::vector<uint8_t> p(92, 0);
  StoreLE<uint32_t>(&p[0], 123456789);
  StoreLE<uint16_t>(&p[4], 2024);
  p[6] = 3;
  p[7] = 14;
  p[8] = 15;
  p[9] = 9;
  p[10] = 26;
  p[11] = 0x07;
  StoreLE<int32_t>(&p[16], -250);
  p[20] = 3;
  p[21] = 0x81;  // gnssFixOK, carrSoln = 2 (fixed)
  p[23] = 17;
  StoreLE<int32_t>(&p[24], 1215000000);  // lon 121.5 deg
  StoreLE<int32_t>(&p[28], -250000000);  // lat -25 deg
  StoreLE<int32_t>(&p[32], 123456);      // 123.456 m
  StoreLE<int32_t>(&p[36], 100000);      // 100 m
  StoreLE<uint32_t>(&p[40], 1500);       // 1.5 m
  StoreLE<int32_t>(&p[48], -2500);       // -2.5 m/s
  StoreLE<int32_t>(&p[64], 18000000);    // 180 deg
  StoreLE<uint16_t>(&p[76], 155);        // 1.55
  StoreLE<int32_t>(&p[84], -9000000);    // -90 deg
  StoreLE<int16_t>(&p[88], -345);        // -3.45 deg
  auto r = DecodeNavPvt(p);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->itow_ms, 123456789u);
  EXPECT_EQ(r->year, 2024);
  EXPECT_EQ(r->second, 26);
  EXPECT_EQ(r->nano_ns, -250);
  EXPECT_EQ(r->fix_type, 3);
  EXPECT_EQ(r->num_sv, 17);
  EXPECT_DOUBLE_EQ(r->lon_deg, 121.5);
  EXPECT_DOUBLE_EQ(r->lat_deg, -25.0);
  EXPECT_DOUBLE_EQ(r->height_m, 123.456);
  EXPECT_DOUBLE_EQ(r->h_msl_m, 100.0);
  EXPECT_DOUBLE_EQ(r->h_acc_m, 1.5);
  EXPECT_DOUBLE_EQ(r->vel_n_mps, -2.5);
  EXPECT_DOUBLE_EQ(r->head_mot_deg, 180.0);
  EXPECT_DOUBLE_EQ(r->p_dop, 1.55);
  EXPECT_TRUE(r->has_head_veh);
  EXPECT_DOUBLE_EQ(r->head_veh_deg, -90.0);
  EXPECT_DOUBLE_EQ(r->mag_dec_deg, -3.45);
  // u-blox 7's 84-byte form: no vehicle heading.
  auto r84 = DecodeNavPvt(std::span<const uint8_t>(p).first(84));
  ASSERT_TRUE(r84.ok());
  EXPECT_FALSE(r84->has_head_veh);
  auto bad = DecodeNavPvt(std::span<const uint8_t>(p).first(90));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("NAV-PVT"), std::string::npos);
  EXPECT_NE(bad.message().find("90"), std::string::npos);
}

TEST(UbxDecode, NavSolCentimetres) {
  std::vector<uint8_t> p(52, 0);
  StoreLE<uint32_t>(&p[0], 420963000);
  StoreLE<int32_t>(&p[4], -8000);
  StoreLE<int16_t>(&p[8], 2024);
  p[10] = 3;
  p[11] = 0x0D;
  StoreLE<int32_t>(&p[12], -386930480);  // -3869304.80 m
  StoreLE<int32_t>(&p[16], 343655859);
  StoreLE<int32_t>(&p[20], 371735833);
  StoreLE<uint32_t>(&p[24], 280);  // 2.80 m
  StoreLE<int32_t>(&p[28], -17);   // -0.17 m/s
  StoreLE<uint16_t>(&p[44], 260);
  p[47] = 9;
  auto r = DecodeNavSol(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->ftow_ns, -8000);
  EXPECT_EQ(r->week, 2024);
  EXPECT_DOUBLE_EQ(r->ecef_x_m, -3869304.80);
  EXPECT_DOUBLE_EQ(r->ecef_z_m, 3717358.33);
  EXPECT_DOUBLE_EQ(r->p_acc_m, 2.80);
  EXPECT_DOUBLE_EQ(r->ecef_vx_mps, -0.17);
  EXPECT_DOUBLE_EQ(r->p_dop, 2.60);
  EXPECT_EQ(r->num_sv, 9);
  EXPECT_FALSE(DecodeNavSol(std::vector<uint8_t>(51)).ok());
}

TEST(UbxDecode, NavTimeGpsAndTimTp) {
  std::vector<uint8_t> t(16, 0);
  StoreLE<uint32_t>(&t[0], 107970000);
  StoreLE<int32_t>(&t[4], -1000);
  StoreLE<int16_t>(&t[8], 1481);
  t[10] = 14;
  t[11] = 0x07;
  StoreLE<uint32_t>(&t[12], 35);
  auto r = DecodeNavTimeGps(t);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->itow_ms, 107970000u);
  EXPECT_EQ(r->ftow_ns, -1000);
  EXPECT_EQ(r->week, 1481);
  EXPECT_EQ(r->leap_s, 14);
  EXPECT_EQ(r->t_acc_ns, 35u);

  std::vector<uint8_t> tp(16, 0);
  StoreLE<uint32_t>(&tp[0], 83498000);
  StoreLE<uint32_t>(&tp[4], 0x80000000u);  // 0.5 ms
  StoreLE<int32_t>(&tp[8], -1234);
  StoreLE<uint16_t>(&tp[12], 1458);
  tp[14] = 0x03;
  auto p = DecodeTimTp(tp);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->tow_ms, 83498000u);
  EXPECT_DOUBLE_EQ(p->tow_sub_ns, 500000.0);
  EXPECT_EQ(p->q_err_ps, -1234);
  EXPECT_EQ(p->week, 1458);
  EXPECT_FALSE(DecodeTimTp(std::vector<uint8_t>(15)).ok());
}

TEST(UbxDecode, TimTm2Fields) {
  std::vector<uint8_t> p(28, 0);
  p[0] = 0;
  p[1] = 0x80 | 0x40 | (1 << 3) | 0x04;  // rising, valid, GNSS time base, falling
  StoreLE<uint16_t>(&p[2], 42);
  StoreLE<uint16_t>(&p[4], 2200);
  StoreLE<uint16_t>(&p[6], 2201);
  StoreLE<uint32_t>(&p[8], 345600123);
  StoreLE<uint32_t>(&p[12], 456789);
  StoreLE<uint32_t>(&p[16], 345600124);
  StoreLE<uint32_t>(&p[20], 999999);
  StoreLE<uint32_t>(&p[24], 21);
  auto r = DecodeTimTm2(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->count, 42);
  EXPECT_EQ(r->week_rising, 2200);
  EXPECT_EQ(r->week_falling, 2201);
  EXPECT_EQ(r->tow_rising_ms, 345600123u);
  EXPECT_EQ(r->tow_sub_rising_ns, 456789u);
  EXPECT_EQ(r->tow_sub_falling_ns, 999999u);
  EXPECT_EQ(r->acc_est_ns, 21u);
  EXPECT_EQ(r->time_base(), 1);
  EXPECT_TRUE(r->new_rising_edge());
  EXPECT_TRUE(r->new_falling_edge());
  EXPECT_TRUE(r->time_valid());
  EXPECT_FALSE(DecodeTimTm2(std::vector<uint8_t>(27)).ok());
}

TEST(UbxDecode, RxmRawLayoutAndLength) {
  std::vector<uint8_t> p(8 + 24 * 2, 0);
  StoreLE<int32_t>(&p[0], 107964999);
  StoreLE<int16_t>(&p[4], 1481);
  p[6] = 2;
  StoreLE<double>(&p[8], 107061767.33946337);
  StoreLE<double>(&p[16], 20373182.790716607);
  StoreLE<float>(&p[24], -954.693115234375f);
  p[28] = 18;
  p[29] = 7;
  p[30] = 49;
  p[31] = 0;
  p[8 + 24 + 20] = 129;  // SBAS
  p[8 + 24 + 22] = static_cast<uint8_t>(-3);
  p[8 + 24 + 23] = 2;
  auto r = DecodeRxmRaw(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->itow_ms, 107964999);
  EXPECT_EQ(r->week, 1481);
  ASSERT_EQ(r->sats.size(), 2u);
  EXPECT_EQ(r->sats[0].cp_cycles, 107061767.33946337);
  EXPECT_EQ(r->sats[0].pr_m, 20373182.790716607);
  EXPECT_EQ(r->sats[0].doppler_hz, -954.693115234375);
  EXPECT_EQ(r->sats[0].sv, 18);
  EXPECT_EQ(r->sats[0].mes_qi, 7);
  EXPECT_EQ(r->sats[0].cno_dbhz, 49);
  EXPECT_EQ(r->sats[1].sv, 129);
  EXPECT_EQ(r->sats[1].cno_dbhz, -3);
  EXPECT_EQ(r->sats[1].lli, 2);
  p[6] = 3;  // numSV disagrees with the length
  auto bad = DecodeRxmRaw(p);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("RXM-RAW"), std::string::npos);
  EXPECT_NE(bad.message().find("80"), std::string::npos);  // 8 + 24*3
}

TEST(UbxDecode, RxmSfrbMasksGpsTopByteKeepsSbas) {
  std::vector<uint8_t> p(42, 0);
  p[0] = 3;
  p[1] = 18;
  StoreLE<uint32_t>(&p[2], 0xFF8B1234u);  // sign extension of bit 23
  StoreLE<uint32_t>(&p[6], 0x00123456u);
  StoreLE<uint32_t>(&p[38], 0xA5FFFFFFu);
  auto r = DecodeRxmSfrb(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->channel, 3);
  EXPECT_EQ(r->svid, 18);
  EXPECT_EQ(r->words[0], 0x008B1234u);
  EXPECT_EQ(r->words[1], 0x00123456u);
  EXPECT_EQ(r->words[9], 0x00FFFFFFu);
  EXPECT_EQ(r->raw_words[0], 0xFF8B1234u);
  EXPECT_FALSE(r->is_sbas());
  // SBAS (PRN >= 120): all 32 bits are message data.
  p[1] = 129;
  auto sbas = DecodeRxmSfrb(p);
  ASSERT_TRUE(sbas.ok());
  EXPECT_TRUE(sbas->is_sbas());
  EXPECT_EQ(sbas->words[9], 0xA5FFFFFFu);
  EXPECT_FALSE(DecodeRxmSfrb(std::vector<uint8_t>(41)).ok());
}

TEST(UbxDecode, RxmRawxLayoutAndScales) {
  std::vector<uint8_t> p(16 + 32, 0);
  StoreLE<double>(&p[0], 420963.992);
  StoreLE<uint16_t>(&p[8], 2024);
  p[10] = 18;
  p[11] = 1;
  p[12] = 0x01;
  p[13] = 1;
  StoreLE<double>(&p[16], 18191129.764003463);
  StoreLE<double>(&p[24], 95595025.38180187);
  StoreLE<float>(&p[32], 1130.42431640625f);
  p[36] = 6;
  p[37] = 3;
  p[38] = 2;
  p[39] = 8;
  StoreLE<uint16_t>(&p[40], 64500);
  p[42] = 50;
  p[43] = 0xF5;  // only the low 4 bits count
  p[44] = 0x01;
  p[45] = 0x08;
  p[46] = 0x0F;
  auto r = DecodeRxmRawx(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->rcv_tow_s, 420963.992);
  EXPECT_EQ(r->week, 2024);
  EXPECT_EQ(r->leap_s, 18);
  EXPECT_EQ(r->version, 1);
  ASSERT_EQ(r->meas.size(), 1u);
  const auto& m = r->meas[0];
  EXPECT_EQ(m.pr_m, 18191129.764003463);
  EXPECT_EQ(m.cp_cycles, 95595025.38180187);
  EXPECT_EQ(m.doppler_hz, 1130.42431640625);
  EXPECT_EQ(m.gnss_id, 6);
  EXPECT_EQ(m.sv_id, 3);
  EXPECT_EQ(m.sig_id, 2);
  EXPECT_EQ(m.freq_id, 8);
  EXPECT_EQ(m.locktime_ms, 64500);
  EXPECT_EQ(m.cno_dbhz, 50);
  EXPECT_EQ(m.pr_stdev, 5);
  EXPECT_DOUBLE_EQ(m.pr_stdev_m(), 0.32);
  EXPECT_DOUBLE_EQ(m.cp_stdev_cycles(), 0.004);
  EXPECT_DOUBLE_EQ(m.do_stdev_hz(), 0.512);
  EXPECT_TRUE(m.pr_valid());
  EXPECT_TRUE(m.cp_valid());
  EXPECT_FALSE(DecodeRxmRawx(std::span<const uint8_t>(p).first(47)).ok());
}

TEST(UbxDecode, RxmSfrbxKeepsWords) {
  std::vector<uint8_t> p(8 + 4 * 10, 0);
  p[0] = 0;
  p[1] = 12;
  p[4] = 10;
  p[5] = 4;
  p[6] = 2;
  StoreLE<uint32_t>(&p[8], 0xC22C0B3Fu);  // top 2 bits kept as given
  auto r = DecodeRxmSfrbx(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->sv_id, 12);
  EXPECT_EQ(r->channel, 4);
  EXPECT_EQ(r->version, 2);
  ASSERT_EQ(r->words.size(), 10u);
  EXPECT_EQ(r->words[0], 0xC22C0B3Fu);
  p[4] = 11;
  EXPECT_FALSE(DecodeRxmSfrbx(p).ok());
}

TEST(UbxDecode, AckAndMonVer) {
  auto ack = DecodeAck(0x01, std::vector<uint8_t>{0x06, 0x8A});
  ASSERT_TRUE(ack.ok());
  EXPECT_TRUE(ack->acknowledged);
  EXPECT_EQ(ack->cls, 0x06);
  EXPECT_EQ(ack->id, 0x8A);
  auto nak = DecodeAck(0x00, std::vector<uint8_t>{0x06, 0x00});
  ASSERT_TRUE(nak.ok());
  EXPECT_FALSE(nak->acknowledged);
  EXPECT_FALSE(DecodeAck(0x01, std::vector<uint8_t>{0x06}).ok());

  std::vector<uint8_t> v(40 + 60, 0);
  const std::string sw = "ROM CORE 3.01 (107888)", hw = "00080000", e1 = "FWVER=SPG 3.01",
                    e2 = "PROTVER=18.00";
  std::copy(sw.begin(), sw.end(), v.begin());
  std::copy(hw.begin(), hw.end(), v.begin() + 30);
  std::copy(e1.begin(), e1.end(), v.begin() + 40);
  std::copy(e2.begin(), e2.end(), v.begin() + 70);
  auto mv = DecodeMonVer(v);
  ASSERT_TRUE(mv.ok());
  EXPECT_EQ(mv->sw_version, sw);
  EXPECT_EQ(mv->hw_version, hw);
  ASSERT_EQ(mv->extensions.size(), 2u);
  EXPECT_EQ(mv->extensions[1], e2);
  EXPECT_FALSE(DecodeMonVer(std::vector<uint8_t>(45)).ok());
}

TEST(UbxJson, DecodedUnknownAndMalformed) {
  auto j = UbxToJson(0x05, 0x01, std::vector<uint8_t>{0x06, 0x01});
  EXPECT_EQ(j["name"], "ACK-ACK");
  EXPECT_EQ(j["ack_name"], "CFG-MSG");
  auto u = UbxToJson(0x42, 0x99, std::vector<uint8_t>{0xDE, 0xAD});
  EXPECT_EQ(u["name"], "UNKNOWN-0x42-0x99");
  EXPECT_EQ(u["payload_hex"], "dead");
  auto bad = UbxToJson(0x02, 0x11, std::vector<uint8_t>{1, 2, 3});
  EXPECT_EQ(bad["name"], "RXM-SFRB");
  EXPECT_TRUE(bad.contains("error"));
  EXPECT_EQ(bad["payload_hex"], "010203");
  // Without a decoder but named: hex.
  auto named = UbxToJson(0x01, 0x35, std::vector<uint8_t>{0x01});
  EXPECT_EQ(named["name"], "NAV-SAT");
  EXPECT_EQ(named["payload_hex"], "01");
}

// Byte strings of these commands as u-center prints them, quoted widely in receiver set-up
// notes (and checkable by hand with the Fletcher rule above).
TEST(UbxEncode, KnownCommandBytes) {
  EXPECT_EQ(EncodeFrame(0x0A, 0x04, {}).value(), Hex("B5 62 0A 04 00 00 0E 34"));  // poll MON-VER
  EXPECT_EQ(EncodeCfgMsg(0x01, 0x07, 1), Hex("B5 62 06 01 03 00 01 07 01 13 51"));
  EXPECT_EQ(EncodeCfgRate(200, 1, 1), Hex("B5 62 06 08 06 00 C8 00 01 00 01 00 DE 6A"));
  EXPECT_EQ(EncodeCfgRate(1000, 1, 1), Hex("B5 62 06 08 06 00 E8 03 01 00 01 00 01 39"));
  // UART1, 9600 baud 8N1, in UBX+NMEA+RTCM2, out UBX.
  EXPECT_EQ(EncodeCfgPrtUart(kPortUart1, 9600, kProtoUbx | kProtoNmea | kProtoRtcm2, kProtoUbx),
            Hex("B5 62 06 00 14 00 01 00 00 00 D0 08 00 00 80 25 00 00 07 00 01 00 00 00 00 00 "
                "A0 A9"));
}

TEST(UbxEncode, CfgPrtUsbAndMsgPortsLayout) {
  uint8_t cls = 0, id = 0;
  auto usb = ThroughFramer(EncodeCfgPrtUsb(kProtoUbx, kProtoUbx | kProtoNmea), &cls, &id);
  EXPECT_EQ(cls, 0x06);
  EXPECT_EQ(id, 0x00);
  ASSERT_EQ(usb.size(), 20u);
  EXPECT_EQ(usb[0], kPortUsb);
  EXPECT_EQ(bytes::LoadLE<uint32_t>(&usb[4]), 0u);  // no UART mode
  EXPECT_EQ(bytes::LoadLE<uint32_t>(&usb[8]), 0u);  // no baud
  EXPECT_EQ(bytes::LoadLE<uint16_t>(&usb[12]), kProtoUbx);
  EXPECT_EQ(bytes::LoadLE<uint16_t>(&usb[14]), kProtoUbx | kProtoNmea);

  auto uart = ThroughFramer(EncodeCfgPrtUart(kPortUart2, 115200, kProtoUbx, kProtoUbx), &cls, &id);
  EXPECT_EQ(uart[0], kPortUart2);
  EXPECT_EQ(bytes::LoadLE<uint32_t>(&uart[4]), kUartMode8N1);
  EXPECT_EQ(bytes::LoadLE<uint32_t>(&uart[8]), 115200u);

  auto ports = ThroughFramer(EncodeCfgMsgPorts(0x02, 0x15, {0, 1, 0, 1, 0, 0}), &cls, &id);
  EXPECT_EQ(cls, 0x06);
  EXPECT_EQ(id, 0x01);
  EXPECT_EQ(ports, (std::vector<uint8_t>{0x02, 0x15, 0, 1, 0, 1, 0, 0}));
}

TEST(UbxEncode, CfgValsetLayoutAndSizes) {
  EXPECT_EQ(CfgKeyValueBytes(cfg_key::kRateMeas), 2u);
  EXPECT_EQ(CfgKeyValueBytes(cfg_key::kRateTimeref), 1u);
  EXPECT_EQ(CfgKeyValueBytes(cfg_key::kUart1Baudrate), 4u);
  EXPECT_EQ(CfgKeyValueBytes(cfg_key::kUart1OutprotUbx), 1u);  // one bit, one byte
  EXPECT_EQ(CfgKeyValueBytes(cfg_key::kMsgoutUbxRxmRawxUart1), 1u);
  EXPECT_EQ(CfgKeyValueBytes(0x50000001), 8u);
  EXPECT_EQ(CfgKeyValueBytes(0x00000001), 0u);

  const CfgItem items[] = {{cfg_key::kRateMeas, 100},
                           {cfg_key::kMsgoutUbxRxmRawxUart1, 1},
                           {cfg_key::kUart1Baudrate, 460800},
                           {cfg_key::kUsbOutprotNmea, 0}};
  auto frame = EncodeCfgValset(kLayerRam | kLayerBbr, items);
  ASSERT_TRUE(frame.ok()) << frame.message();
  uint8_t cls = 0, id = 0;
  auto p = ThroughFramer(*frame, &cls, &id);
  EXPECT_EQ(cls, 0x06);
  EXPECT_EQ(id, 0x8A);
  // version 0, layers RAM|BBR, 2 reserved; then key (LE) + value (size from the key).
  EXPECT_EQ(p, Hex("00 03 00 00"
                   "01 00 21 30 64 00"
                   "A5 02 91 20 01"
                   "01 00 52 40 00 08 07 00"
                   "02 00 78 10 00"));
}

TEST(UbxEncode, CfgValsetRejectsBadValues) {
  const CfgItem too_big[] = {{cfg_key::kMsgoutUbxRxmRawxUart1, 256}};
  auto r = EncodeCfgValset(kLayerRam, too_big);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("0x209102A5"), std::string::npos);
  const CfgItem bit[] = {{cfg_key::kUart1OutprotUbx, 2}};
  EXPECT_FALSE(EncodeCfgValset(kLayerRam, bit).ok());
  const CfgItem reserved[] = {{0x70000001, 1}};
  EXPECT_FALSE(EncodeCfgValset(kLayerRam, reserved).ok());
  // A negative I2 value, sign-extended in 64 bits, fits two bytes.
  const CfgItem negative[] = {{0x30000099, static_cast<uint64_t>(int64_t{-2})}};
  auto n = EncodeCfgValset(kLayerRam, negative);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ((*n)[6 + 4 + 4], 0xFE);
  EXPECT_EQ((*n)[6 + 4 + 5], 0xFF);
}

TEST(UbxEncode, RoundTripThroughDecoders) {
  // Encode a TIM-TM2 payload as a frame and decode it back through the framer and decoder.
  std::vector<uint8_t> tm2(28, 0);
  StoreLE<uint16_t>(&tm2[2], 7);
  StoreLE<uint32_t>(&tm2[8], 1234567);
  auto frame = EncodeFrame(kTimTm2.cls, kTimTm2.id, tm2);
  ASSERT_TRUE(frame.ok());
  uint8_t cls = 0, id = 0;
  auto payload = ThroughFramer(*frame, &cls, &id);
  EXPECT_EQ(MessageName(cls, id), "TIM-TM2");
  auto d = DecodeTimTm2(payload);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->count, 7);
  EXPECT_EQ(d->tow_rising_ms, 1234567u);
  // ACK-ACK of a CFG-VALSET.
  auto ack = EncodeFrame(kAckAck.cls, kAckAck.id, std::vector<uint8_t>{0x06, 0x8A});
  auto ack_payload = ThroughFramer(*ack, &cls, &id);
  auto a = DecodeAck(id, ack_payload);
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(a->acknowledged);
  EXPECT_EQ(MessageName(a->cls, a->id), "CFG-VALSET");
}

}  // namespace
}  // namespace dgkit::ubx
