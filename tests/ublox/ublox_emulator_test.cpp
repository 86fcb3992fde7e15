// The u-blox receiver emulator (hal/include/dgkit/hal/ublox_emulator.hpp): ACK/NAK of CFG
// messages, MON-VER, baud changes, fault injection, the simulated transport's frame-boundary
// rule, chunk files, and the real pseudo-terminal transport.
#include "dgkit/hal/ublox_emulator.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/ubx_messages.hpp"
#include "dgkit/hal/real.hpp"
#include "ublox/ublox_test_util.hpp"

namespace dgkit::hal {
namespace {

using ublox_testing::Frames;
using ublox_testing::Msg;
using ublox_testing::TempDir;

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kDelay = 2 * kMs;

// An emulator whose answers are collected with their arrival times.
struct Bench {
  explicit Bench(UbloxEmulatorOptions o = {}) : emu(std::move(o)) {
    emu.set_output([this](MonoTime t, std::vector<uint8_t> b) {
      for (Msg& m : Frames(b)) out.push_back({t, std::move(m)});
    });
  }
  // Host bytes at time t (ms) and line speed baud; returns the answers they caused.
  std::vector<std::pair<MonoTime, Msg>> Send(const std::vector<uint8_t>& bytes, int64_t t_ms,
                                             uint32_t baud = 9600) {
    const size_t before = out.size();
    emu.OnHostBytes(bytes, MonoTime{t_ms * kMs}, baud);
    return {out.begin() + static_cast<ptrdiff_t>(before), out.end()};
  }
  UbloxEmulator emu;
  std::vector<std::pair<MonoTime, Msg>> out;
};

bool IsAckOf(const Msg& m, bool ack, uint8_t cls, uint8_t id) {
  return m.cls == 0x05 && m.id == (ack ? 0x01 : 0x00) && m.payload == std::vector<uint8_t>{cls, id};
}

std::vector<uint8_t> Frame(uint8_t cls, uint8_t id, std::vector<uint8_t> payload) {
  return *ubx::EncodeFrame(cls, id, payload);
}

std::vector<uint8_t> Valset(std::vector<ubx::CfgItem> items) {
  return *ubx::EncodeCfgValset(ubx::kLayerRam, items);
}

TEST(UbloxEmulator, AcknowledgesEveryCfgMessageWithItsClassAndId) {
  Bench b;
  auto a = b.Send(ubx::EncodeCfgMsg(0x02, 0x15, 1), 1000);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x01));
  EXPECT_EQ(a[0].first.ns, 1000 * kMs + kDelay);  // the answer arrives after the response delay
  a = b.Send(ubx::EncodeCfgRate(100, 1, 1), 1010);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x08));
  a = b.Send(ubx::EncodeCfgPrtUart(1, 9600, ubx::kProtoUbx, ubx::kProtoUbx), 1020);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x00));
  a = b.Send(Frame(0x06, 0x24, std::vector<uint8_t>(36, 0)), 1030);  // CFG-NAV5: not modelled
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x24));
  // CFG-RST is not acknowledged by a receiver (it resets).
  EXPECT_TRUE(b.Send(Frame(0x06, 0x04, {0, 0, 1, 0}), 1040).empty());
  // Two messages in one write: two ACKs, in order.
  std::vector<uint8_t> two = ubx::EncodeCfgMsg(0x0D, 0x01, 1);
  const std::vector<uint8_t> second = ubx::EncodeCfgMsg(0x0D, 0x03, 1);
  two.insert(two.end(), second.begin(), second.end());
  a = b.Send(two, 1050);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x01));
  EXPECT_TRUE(IsAckOf(a[1].second, true, 0x06, 0x01));

  const UbloxEmulatorConfig c = b.emu.config();
  EXPECT_EQ(c.message_rate(0x02, 0x15), 1);
  EXPECT_EQ(c.message_rate(0x0D, 0x01), 1);
  EXPECT_EQ(c.message_rate(0x0D, 0x03), 1);
  EXPECT_EQ(c.message_rate(0x01, 0x07), 0);
  EXPECT_EQ(c.meas_rate_ms, 100);
  EXPECT_EQ(c.out_proto_mask, ubx::kProtoUbx);
  EXPECT_EQ(b.emu.counters().acks, 6u);
  EXPECT_EQ(b.emu.counters().naks, 0u);
}

TEST(UbloxEmulator, NaksWhatAReceiverRejectsAndAppliesNothingOfIt) {
  UbloxEmulatorOptions o;
  o.unsupported_messages = {{0x01, 0x07}};
  Bench b(o);
  auto nak = [&](const std::vector<uint8_t>& msg, uint8_t id, const char* what) {
    auto a = b.Send(msg, 1000);
    ASSERT_EQ(a.size(), 1u) << what;
    EXPECT_TRUE(IsAckOf(a[0].second, false, 0x06, id)) << what;
  };
  nak(Frame(0x06, 0x08, {100, 0, 1, 0, 1}), 0x08, "CFG-RATE of 5 bytes");
  nak(ubx::EncodeCfgRate(10, 1, 1), 0x08, "CFG-RATE 10 ms");
  nak(ubx::EncodeCfgPrtUart(1, 12345, ubx::kProtoUbx, ubx::kProtoUbx), 0x00, "baud 12345");
  nak(Frame(0x06, 0x01, {0x02, 0x15, 1, 1}), 0x01, "CFG-MSG of 4 bytes");
  nak(ubx::EncodeCfgMsg(0x01, 0x07, 1), 0x01, "an unsupported message");
  nak(Valset({{ubx::cfg_key::kRateMeas, 100}}), 0x8A, "CFG-VALSET on a u-blox 8");
  const UbloxEmulatorConfig c = b.emu.config();
  EXPECT_EQ(c.meas_rate_ms, 1000);
  EXPECT_EQ(c.baud, 9600u);
  EXPECT_EQ(c.message_rate(0x02, 0x15), 0);
  // Disabling an unsupported message is fine.
  auto a = b.Send(ubx::EncodeCfgMsg(0x01, 0x07, 0), 1100);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x01));
  EXPECT_EQ(b.emu.counters().naks, 6u);
}

TEST(UbloxEmulator, Ublox9AppliesValsetKeysAllOrNothing) {
  Bench b(UbloxEmulatorOptions::UbloxF9());
  namespace k = ubx::cfg_key;
  auto a = b.Send(Valset({{k::kUart1Baudrate, 115200},
                          {k::kRateMeas, 100},
                          {k::kMsgoutUbxRxmRawxUart1, 1},
                          {k::kMsgoutUbxRxmRawxUsb, 1},  // another port's key: stored only
                          {0x2091017E, 1}}),             // TIM-TP on UART1
                  1000);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x8A));
  UbloxEmulatorConfig c = b.emu.config();
  EXPECT_EQ(c.meas_rate_ms, 100);
  EXPECT_EQ(c.message_rate(0x02, 0x15), 1);
  EXPECT_EQ(c.message_rate(0x0D, 0x01), 1);
  EXPECT_EQ(c.valset.at(k::kMsgoutUbxRxmRawxUsb), 1u);
  EXPECT_EQ(b.emu.BaudAt(MonoTime{1000 * kMs + kDelay - 1}), 9600u);
  EXPECT_EQ(b.emu.BaudAt(MonoTime{1000 * kMs + kDelay}), 115200u);
  // A key with the reserved size code 0 makes the whole message invalid: the rate key before it
  // is not applied.
  std::vector<uint8_t> p = {0, ubx::kLayerRam, 0, 0};
  bytes::AppendLE<uint32_t>(p, k::kRateMeas);
  bytes::AppendLE<uint16_t>(p, 200);
  bytes::AppendLE<uint32_t>(p, 0x00000001);
  p.push_back(1);
  a = b.Send(Frame(0x06, 0x8A, p), 1100, 115200);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, false, 0x06, 0x8A));
  // A value cut short: NAK.
  std::vector<uint8_t> cut = {0, ubx::kLayerRam, 0, 0};
  bytes::AppendLE<uint32_t>(cut, k::kRateMeas);
  cut.push_back(50);
  a = b.Send(Frame(0x06, 0x8A, cut), 1200, 115200);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, false, 0x06, 0x8A));
  c = b.emu.config();
  EXPECT_EQ(c.meas_rate_ms, 100);
}

TEST(UbloxEmulator, AnswersMonVerPollsWithTheConfiguredVersions) {
  struct Case {
    UbloxEmulatorOptions o;
    std::string sw, hw;
  };
  for (const Case& c :
       {Case{UbloxEmulatorOptions::Ublox6(), "6.02 (36023)", "00040007"},
        Case{UbloxEmulatorOptions::UbloxM8(), "ROM CORE 3.01 (107888)", "00080000"}}) {
    Bench b(c.o);
    auto a = b.Send(Frame(0x0A, 0x04, {}), 500);
    ASSERT_EQ(a.size(), 1u);
    const Msg& m = a[0].second;
    ASSERT_EQ(m.cls, 0x0A);
    ASSERT_EQ(m.id, 0x04);
    auto v = ubx::DecodeMonVer(m.payload);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->sw_version, c.sw);
    EXPECT_EQ(v->hw_version, c.hw);
    EXPECT_EQ(v->extensions, c.o.extensions);
    // A MON-VER with a payload is not a poll: no answer.
    EXPECT_TRUE(b.Send(Frame(0x0A, 0x04, std::vector<uint8_t>(40, 0)), 600).empty());
  }
}

TEST(UbloxEmulator, SwitchesBaudAfterTheAckAndIgnoresHostBytesAtAWrongSpeed) {
  Bench b;
  auto a = b.Send(ubx::EncodeCfgPrtUart(1, 115200, ubx::kProtoUbx, ubx::kProtoUbx), 1000);
  ASSERT_EQ(a.size(), 1u);
  const MonoTime ack_at = a[0].first;
  EXPECT_EQ(b.emu.BaudAt(ack_at + -1), 9600u);  // the ACK leaves at the old speed
  // A message sent before the ACK is out still meets the old speed.
  a = b.Send(ubx::EncodeCfgRate(200, 1, 1), 1001, 9600);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x08));
  EXPECT_EQ(b.emu.BaudAt(ack_at), 115200u);
  // After the switch, 9600 is noise to the receiver.
  const std::vector<uint8_t> msg = ubx::EncodeCfgMsg(0x02, 0x15, 1);
  EXPECT_TRUE(b.Send(msg, 1010, 9600).empty());
  EXPECT_EQ(b.emu.counters().ignored_bytes, msg.size());
  EXPECT_EQ(b.emu.config().message_rate(0x02, 0x15), 0);
  a = b.Send(msg, 1020, 115200);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x01));
  // An unknown host speed (0) is never judged.
  EXPECT_EQ(b.Send(msg, 1030, 0).size(), 1u);

  // USB has no line speed; with the check off, any speed is heard.
  UbloxEmulatorOptions usb;
  usb.port_id = ubx::kPortUsb;
  Bench u(usb);
  EXPECT_EQ(u.Send(msg, 1000, 460800).size(), 1u);
  UbloxEmulatorOptions lax;
  lax.ignore_wrong_baud = false;
  Bench l(lax);
  EXPECT_EQ(l.Send(msg, 1000, 460800).size(), 1u);
}

TEST(UbloxEmulator, InjectedNakAndDroppedAckHitTheNthMessageOfThatClassAndId) {
  Bench b;
  b.emu.NakNth(0x06, 0x01, 2);
  b.emu.DropAckNth(0x06, 0x08, 1);
  b.emu.DropAckNth(0x06, 0x00, 1);
  auto one = [&](const std::vector<uint8_t>& m, int64_t t, uint32_t baud = 9600) {
    return b.Send(m, t, baud);
  };
  auto a = one(ubx::EncodeCfgMsg(0x02, 0x15, 1), 1000);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x01));
  a = one(ubx::EncodeCfgMsg(0x02, 0x13, 1), 1010);  // the 2nd CFG-MSG: NAKed, not applied
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, false, 0x06, 0x01));
  EXPECT_EQ(b.emu.config().message_rate(0x02, 0x13), 0);
  a = one(ubx::EncodeCfgMsg(0x02, 0x13, 1), 1020);  // the retry (3rd) goes through
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x01));
  EXPECT_EQ(b.emu.config().message_rate(0x02, 0x13), 1);
  // The 1st CFG-RATE is applied but never acknowledged; the 2nd is.
  EXPECT_TRUE(one(ubx::EncodeCfgRate(200, 1, 1), 1030).empty());
  EXPECT_EQ(b.emu.config().meas_rate_ms, 200);
  a = one(ubx::EncodeCfgRate(100, 1, 1), 1040);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, true, 0x06, 0x08));
  // A CFG-PRT whose ACK is lost still switches the port.
  EXPECT_TRUE(one(ubx::EncodeCfgPrtUart(1, 115200, ubx::kProtoUbx, ubx::kProtoUbx), 1050).empty());
  EXPECT_EQ(b.emu.BaudAt(MonoTime{1050 * kMs + kDelay}), 115200u);

  const auto ev = b.emu.events();
  using O = UbloxEmulatorEvent::Outcome;
  ASSERT_EQ(ev.size(), 6u);
  const O expect[] = {O::kAck, O::kNak, O::kAck, O::kAckDropped, O::kAck, O::kAckDropped};
  const bool injected[] = {false, true, false, true, false, true};
  for (size_t i = 0; i < ev.size(); ++i) {
    EXPECT_EQ(ev[i].outcome, expect[i]) << i;
    EXPECT_EQ(ev[i].injected, injected[i]) << i;
  }
  EXPECT_EQ(b.emu.counters().acks_dropped, 2u);
}

TEST(UbloxEmulator, CfgPollsAreAnsweredThenAcknowledged) {
  Bench b;
  b.Send(ubx::EncodeCfgRate(250, 2, 0), 900);
  b.Send(ubx::EncodeCfgMsg(0x0D, 0x03, 5), 910);
  auto a = b.Send(Frame(0x06, 0x08, {}), 1000);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].second.payload, (std::vector<uint8_t>{250, 0, 2, 0, 0, 0}));
  EXPECT_TRUE(IsAckOf(a[1].second, true, 0x06, 0x08));
  a = b.Send(Frame(0x06, 0x01, {0x0D, 0x03}), 1010);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].second.payload, (std::vector<uint8_t>{0x0D, 0x03, 5}));
  a = b.Send(Frame(0x06, 0x00, {1}), 1020);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(a[0].second.payload.size(), 20u);
  EXPECT_EQ(bytes::LoadLE<uint32_t>(&a[0].second.payload[8]), 9600u);
  EXPECT_TRUE(IsAckOf(a[1].second, true, 0x06, 0x00));
}

TEST(UbloxEmulator, DamagedHostFramesAreCountedAndNotAnswered) {
  Bench b;
  std::vector<uint8_t> bad = ubx::EncodeCfgMsg(0x02, 0x15, 1);
  bad.back() ^= 0xFF;
  std::vector<uint8_t> bytes = {'$', 'G', 'P'};
  bytes.insert(bytes.end(), bad.begin(), bad.end());
  EXPECT_TRUE(b.Send(bytes, 1000).empty());
  EXPECT_EQ(b.emu.counters().checksum_errors, 1u);
  EXPECT_EQ(b.emu.counters().garbage_bytes, bytes.size());
  EXPECT_EQ(b.emu.counters().messages, 0u);
}

TEST(UbloxEmulator, PowerCycleRestoresThePowerOnConfiguration) {
  Bench b;
  b.emu.NakNth(0x06, 0x01, 2);
  b.Send(ubx::EncodeCfgPrtUart(1, 115200, ubx::kProtoUbx, ubx::kProtoUbx), 1000);
  b.Send(ubx::EncodeCfgMsg(0x02, 0x15, 1), 1100, 115200);
  EXPECT_EQ(b.emu.BaudAt(MonoTime{1200 * kMs}), 115200u);
  b.emu.PowerCycle();
  const UbloxEmulatorConfig c = b.emu.config();
  EXPECT_EQ(c.baud, 9600u);
  EXPECT_EQ(c.message_rate(0x02, 0x15), 0);
  EXPECT_EQ(c.out_proto_mask, ubx::kProtoUbx | ubx::kProtoNmea);
  // Faults count on over a power cycle: the 2nd CFG-MSG of the emulator's life is NAKed.
  auto a = b.Send(ubx::EncodeCfgMsg(0x02, 0x15, 1), 1300, 9600);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(IsAckOf(a[0].second, false, 0x06, 0x01));
}

// ---- Simulated transport ----

TEST(SimUbloxDevice, AnswersArriveBetweenFramesNeverInsideOne) {
  VirtualClock clock(MonoTime{0});
  clock.AddParticipant();
  SimUbloxDevice dev(&clock);
  const std::vector<uint8_t> f = ublox_testing::CountedFrame(0x01, 0x07, 92, 7);
  const std::vector<uint8_t> g = ublox_testing::CountedFrame(0x0D, 0x01, 16, 8);
  UbxRecording rec;
  rec.bytes = f;
  rec.bytes.insert(rec.bytes.end(), g.begin(), g.end());
  rec.pieces = {{0, 50, MonoTime{10 * kMs}},
                {50, f.size() - 50, MonoTime{20 * kMs}},
                {f.size(), g.size(), MonoTime{30 * kMs}}};
  dev.Play(RecordingSource(rec));
  EXPECT_EQ(dev.chunks_played(), 3u);
  SimByteStream* s = dev.stream();
  // A command at 11 ms (the frame half delivered): its ACK (due 13 ms) waits for the rest.
  clock.SleepUntil(MonoTime{11 * kMs});
  ASSERT_TRUE(s->Write(ubx::EncodeCfgMsg(0x01, 0x07, 1)).ok());
  // At 21 ms the stream is between frames: the ACK comes at 23 ms, before g.
  uint8_t buf[512];
  std::vector<std::pair<int64_t, std::vector<uint8_t>>> got;
  bool wrote_second = false;
  while (!s->exhausted()) {
    MonoTime cap;
    auto n = s->Read(buf, 100 * kMs, &cap);
    ASSERT_TRUE(n.ok());
    if (*n) got.push_back({cap.ns, std::vector<uint8_t>(buf, buf + *n)});
    if (!wrote_second && clock.Now().ns >= 20 * kMs) {
      clock.SleepUntil(MonoTime{21 * kMs});
      ASSERT_TRUE(s->Write(ubx::EncodeCfgMsg(0x0D, 0x01, 1)).ok());
      wrote_second = true;
    }
  }
  std::vector<uint8_t> all;
  std::vector<int64_t> when;
  for (auto& [t, b] : got) {
    all.insert(all.end(), b.begin(), b.end());
    when.push_back(t);
  }
  const std::vector<Msg> frames = Frames(all);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[0].bytes, f);
  EXPECT_TRUE(IsAckOf(frames[1], true, 0x06, 0x01));
  EXPECT_TRUE(IsAckOf(frames[2], true, 0x06, 0x01));
  EXPECT_EQ(frames[3].bytes, g);
  // Reads at 11 (the first chunk, waiting since 10 ms), 20 (the rest of f, then the first ACK),
  // 23 (the second ACK), 30 ms (g).
  EXPECT_EQ(when, (std::vector<int64_t>{11 * kMs, 20 * kMs, 23 * kMs, 30 * kMs}));
  clock.RemoveParticipant();
}

// ---- Chunk files ----

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(UbxRecording, LoadsChunkFilesAndRejectsBadOnesWithFileAndLine) {
  TempDir dir;
  const std::string ubx = dir / "ublox.ubx", csv = dir / "ublox_chunks.csv";
  WriteFile(ubx, std::string(30, 'x'));
  WriteFile(csv, "offset,length,mono_ns\n0,10,100\n10,15,100\n25,5,250\n");
  auto r = LoadUbxRecording(ubx, csv);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->pieces.size(), 3u);
  EXPECT_EQ(r->pieces[1].offset, 10u);
  EXPECT_EQ(r->pieces[1].length, 15u);
  EXPECT_EQ(r->pieces[2].arrival.ns, 250);
  struct Bad {
    std::string text, error;
  };
  const Bad bad[] = {
      {"off,len,t\n", csv + ":1: header must be 'offset,length,mono_ns', found 'off,len,t'"},
      {"offset,length,mono_ns\n0,10,100\n11,20,200\n",
       csv + ":3: offset 11, expected 10 (chunks must be contiguous)"},
      {"offset,length,mono_ns\n0,10,100\n10,20,99\n",
       csv + ":3: mono_ns 99 is before the previous 100 (times must not decrease)"},
      {"offset,length,mono_ns\n0,31,100\n",
       csv + ":2: chunk ends at 31, past the end of " + ubx + " (30 bytes)"},
      {"offset,length,mono_ns\n0,10,100\n",
       csv + ": the chunks cover 10 of the 30 bytes of " + ubx},
      {"offset,length,mono_ns\n0,x,100\n", csv + ":2: field length: expected an integer"},
      {"offset,length,mono_ns\n0,0,100\n", csv + ":2: length must be > 0"},
      {"", csv + ": empty (no header)"},
  };
  for (const Bad& b : bad) {
    WriteFile(csv, b.text);
    auto e = LoadUbxRecording(ubx, csv);
    ASSERT_FALSE(e.ok()) << b.text;
    EXPECT_EQ(e.message(), b.error);
  }
  auto missing = LoadDgsimUbloxStream(dir / "nowhere");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.message(), dir / "nowhere" + "/devices/ublox.ubx: cannot read");
}

TEST(UbxRecording, EvenlySpacedPiecesCoverEveryByte) {
  std::vector<uint8_t> bytes(1000);
  const UbxRecording r = EvenlySpacedRecording(bytes, 300, MonoTime{5}, 10);
  ASSERT_EQ(r.pieces.size(), 4u);
  EXPECT_EQ(r.pieces[3].offset, 900u);
  EXPECT_EQ(r.pieces[3].length, 100u);
  EXPECT_EQ(r.pieces[3].arrival.ns, 35);
  UbxChunkSource src = RecordingSource(r);
  UbxChunk c;
  size_t total = 0;
  while (src(&c)) total += c.bytes.size();
  EXPECT_EQ(total, 1000u);
}

// ---- Pseudo-terminal transport ----

// Reads from the driver side until `want` frames came or `timeout_ms` passed.
std::vector<Msg> ReadFrames(ByteStream& s, size_t want, int timeout_ms) {
  std::vector<uint8_t> all;
  const MonoTime end = MonotonicNow() + timeout_ms * kMs;
  uint8_t buf[512];
  while (MonotonicNow() < end && Frames(all).size() < want) {
    MonoTime cap;
    auto n = s.Read(buf, 20 * kMs, &cap);
    if (!n.ok()) break;
    all.insert(all.end(), buf, buf + *n);
  }
  return Frames(all);
}

TEST(PtyUbloxDevice, AnswersOnARealPtyHonoursTheBaudAndUnplugs) {
  TempDir dir;
  const std::string link = dir / "ttyGNSS";
  UbxRecording rec = ublox_testing::FrameStream(3, MonoTime{0}, 10 * kMs);
  auto dev = PtyUbloxDevice::Start(UbloxEmulatorOptions::UbloxM8(), link, RecordingSource(rec));
  ASSERT_TRUE(dev.ok()) << dev.message();
  auto s = TermiosStream::Open(link, 9600);
  ASSERT_TRUE(s.ok()) << s.message();
  // The measurement chunks, byte for byte.
  std::vector<Msg> got = ReadFrames(**s, 3, 2000);
  ASSERT_EQ(got.size(), 3u);
  std::vector<uint8_t> all;
  for (const Msg& m : got) all.insert(all.end(), m.bytes.begin(), m.bytes.end());
  EXPECT_EQ(all, rec.bytes);
  // The device thread marks its source done just after writing the last bytes, which the host
  // may read first (it failed 8 of 12 runs under load without the wait).
  for (const MonoTime until = MonotonicNow() + 2000 * kMs;
       !(*dev)->source_done() && MonotonicNow() < until;)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_TRUE((*dev)->source_done());

  ASSERT_TRUE((*s)->Write(ubx::EncodeCfgMsg(0x02, 0x15, 1)).ok());
  got = ReadFrames(**s, 1, 2000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(IsAckOf(got[0], true, 0x06, 0x01));
  // The host at the wrong speed: the receiver hears noise and stays silent.
  ASSERT_TRUE((*s)->SetBaud(115200).ok());
  ASSERT_TRUE((*s)->Write(ubx::EncodeCfgMsg(0x02, 0x13, 1)).ok());
  EXPECT_TRUE(ReadFrames(**s, 1, 300).empty());
  EXPECT_GT((*dev)->emulator().counters().ignored_bytes, 0u);
  // Back to 9600: switch the receiver to 115200, then follow it.
  ASSERT_TRUE((*s)->SetBaud(9600).ok());
  ASSERT_TRUE((*s)->Write(ubx::EncodeCfgPrtUart(1, 115200, ubx::kProtoUbx, ubx::kProtoUbx)).ok());
  got = ReadFrames(**s, 1, 2000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(IsAckOf(got[0], true, 0x06, 0x00));
  ASSERT_TRUE((*s)->SetBaud(115200).ok());
  ASSERT_TRUE((*s)->Write(Frame(0x0A, 0x04, {})).ok());
  got = ReadFrames(**s, 1, 2000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x04);

  // Unplug: the driver side sees a hang-up, the node is gone, reopening fails.
  ASSERT_TRUE((*dev)->Unplug().ok());
  EXPECT_FALSE((*dev)->plugged());
  uint8_t buf[16];
  MonoTime cap;
  EXPECT_FALSE((*s)->Read(buf, 500 * kMs, &cap).ok());
  struct stat st {};
  EXPECT_NE(lstat(link.c_str(), &st), 0);
  EXPECT_FALSE((*s)->Reopen().ok());
  // Replug without losing power: the receiver still runs at 115200, which the stream restores.
  ASSERT_TRUE((*dev)->Replug(false).ok());
  ASSERT_TRUE((*s)->Reopen().ok());
  ASSERT_TRUE((*s)->Write(Frame(0x0A, 0x04, {})).ok());
  EXPECT_EQ(ReadFrames(**s, 1, 2000).size(), 1u);
  // Replug after a power loss: back at 9600.
  ASSERT_TRUE((*dev)->Unplug().ok());
  EXPECT_FALSE((*s)->Read(buf, 500 * kMs, &cap).ok());
  ASSERT_TRUE((*dev)->Replug(true).ok());
  ASSERT_TRUE((*s)->Reopen().ok());
  ASSERT_TRUE((*s)->Write(Frame(0x0A, 0x04, {})).ok());
  EXPECT_TRUE(ReadFrames(**s, 1, 300).empty());
  ASSERT_TRUE((*s)->SetBaud(9600).ok());
  ASSERT_TRUE((*s)->Write(Frame(0x0A, 0x04, {})).ok());
  EXPECT_EQ(ReadFrames(**s, 1, 2000).size(), 1u);
  const PtyUbloxCounters c = (*dev)->counters();
  EXPECT_EQ(c.unplugs, 2u);
  EXPECT_EQ(c.replugs, 2u);
  EXPECT_EQ(c.chunks_sent, 3u);
}

}  // namespace
}  // namespace dgkit::hal
