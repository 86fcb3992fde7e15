// dglogd's u-blox driver (firmware/include/dgkit/firmware/ublox_driver.hpp) on the simulated
// transport: configuration with every ACK checked (NAK and lost-ACK retries, baud alternation,
// u-blox 6 / 8 / 9), the one-line failures, logging every frame with its arrival time, frames
// that come while configuring, unplug and reconnect, checksum errors and garbage.
#include "dgkit/firmware/ublox_driver.hpp"

#include <gtest/gtest.h>

#include "dgkit/common/ubx_messages.hpp"
#include "ublox/ublox_sim_harness.hpp"

namespace dgkit::firmware {
namespace {

using hal::SimUbloxDevice;
using hal::UbloxEmulatorEvent;
using hal::UbloxEmulatorOptions;
using hal::VirtualClock;
using ublox_testing::DriverRun;
using ublox_testing::RunSimDriver;
using ublox_testing::TempDir;
using O = UbloxEmulatorEvent::Outcome;

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kS = 1'000'000'000;
const MonoTime kStart{10 * kS};

UbloxDriverOptions M8() {
  UbloxDriverOptions o;
  o.model = GnssModel::kUblox8;
  return o;
}

// The outcome sequence (class id outcome) of what the emulator received.
std::vector<std::string> Trace(const std::vector<UbloxEmulatorEvent>& ev) {
  std::vector<std::string> out;
  for (const UbloxEmulatorEvent& e : ev) {
    const char* o = e.outcome == O::kAck          ? "ACK"
                    : e.outcome == O::kNak        ? "NAK"
                    : e.outcome == O::kAckDropped ? "DROP"
                    : e.outcome == O::kAnswered   ? "ANSWER"
                                                  : "-";
    out.push_back(ubx::MessageName(e.cls, e.id) + " " + o);
  }
  return out;
}

TEST(UbloxDriverSim, ConfiguresAnM8ThroughOneNakAndOneLostAck) {
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock, UbloxEmulatorOptions::UbloxM8());
  dev.emulator().NakNth(0x06, 0x01, 1);      // the first CFG-MSG (RXM-RAWX) is refused once
  dev.emulator().DropAckNth(0x06, 0x08, 1);  // the first CFG-RATE's ACK is lost
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();

  EXPECT_EQ(Trace(dev.emulator().events()),
            (std::vector<std::string>{"CFG-PRT ACK", "MON-VER ANSWER", "CFG-RATE DROP",
                                      "CFG-RATE ACK", "CFG-MSG NAK", "CFG-MSG ACK", "CFG-MSG ACK",
                                      "CFG-MSG ACK", "CFG-MSG ACK", "CFG-MSG ACK"}));
  const hal::UbloxEmulatorConfig c = dev.emulator().config();
  EXPECT_EQ(c.baud, 115200u);
  EXPECT_EQ(dev.stream()->baud(), 115200u);  // the driver's line followed
  EXPECT_EQ(c.out_proto_mask, ubx::kProtoUbx);
  EXPECT_EQ(c.meas_rate_ms, 100);
  EXPECT_EQ(c.nav_rate, 1);
  EXPECT_EQ(c.time_ref, 1);
  for (ubx::MsgId m : {ubx::kRxmRawx, ubx::kRxmSfrbx, ubx::kNavPvt, ubx::kTimTp, ubx::kTimTm2}) {
    EXPECT_EQ(c.message_rate(m.cls, m.id), 1) << ubx::MessageName(m.cls, m.id);
  }
  EXPECT_EQ(c.message_rate(0x02, 0x10), 0);  // not the u-blox 6 message
  // One ACK timeout (1 s) plus the exchanges at 2 ms each.
  const int64_t took = r.configured_at - kStart;
  EXPECT_GE(took, 1 * kS);
  EXPECT_LT(took, 1 * kS + 50 * kMs);
  EXPECT_EQ(r.counters.naks, 1u);
  EXPECT_EQ(r.counters.ack_timeouts, 1u);

  const nlohmann::json& m = r.metadata;
  EXPECT_EQ(m["source"], 2);
  EXPECT_EQ(m["type"], "gnss_raw");
  EXPECT_EQ(m["name"], "gnss");
  EXPECT_EQ(m["model"], "ublox8");
  EXPECT_EQ(m["sw_version"], "ROM CORE 3.01 (107888)");
  EXPECT_EQ(m["hw_version"], "00080000");
  EXPECT_EQ(m["extensions"], (nlohmann::json{"FWVER=SPG 3.01", "PROTVER=18.00"}));
  EXPECT_EQ(m["baud"], 115200);
  EXPECT_EQ(m["rate_hz"], 10);
  EXPECT_EQ(m["configured"], true);
  EXPECT_EQ(m["configuration"]["acked"].size(), 7u);
  EXPECT_EQ(m["configuration"]["acked"][2], "CFG-MSG RXM-RAWX");
  EXPECT_EQ(m["configuration"]["ack_timeouts"], 1);
  EXPECT_EQ(m["configuration"]["naks"], 1);
  // Nothing streamed: the log holds no gnss_raw record (the ACKs are not logged).
  ASSERT_TRUE(r.log.ok);
  EXPECT_TRUE(r.log.gnss.empty());
}

TEST(UbloxDriverSim, ASecondNakFailsConfigureWithOneLineNamingDeviceAndMessage) {
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock, UbloxEmulatorOptions::UbloxM8(), "/dev/ttyS1");
  dev.emulator().NakNth(0x06, 0x01, 1);
  dev.emulator().NakNth(0x06, 0x01, 2);
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
  ASSERT_FALSE(r.configure.ok());
  EXPECT_EQ(r.configure.message(), "gnss (/dev/ttyS1): CFG-MSG RXM-RAWX: NAK after 2 tries");
  EXPECT_EQ(r.metadata["configured"], false);
}

TEST(UbloxDriverSim, LostAcksAreRetriedThreeTimesThenFail) {
  {
    VirtualClock clock(kStart);
    SimUbloxDevice dev(&clock);
    for (int n = 1; n <= 3; ++n) dev.emulator().DropAckNth(0x06, 0x08, n);
    TempDir dir;
    const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
    ASSERT_TRUE(r.configure.ok()) << r.configure.message();
    EXPECT_EQ(r.counters.ack_timeouts, 3u);
  }
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock, UbloxEmulatorOptions::UbloxM8(), "/dev/ttyS1");
  for (int n = 1; n <= 4; ++n) dev.emulator().DropAckNth(0x06, 0x08, n);
  UbloxDriverOptions o = M8();
  o.ack_timeout_ns = 250 * kMs;
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), o, dir.str());
  ASSERT_FALSE(r.configure.ok());
  EXPECT_EQ(r.configure.message(),
            "gnss (/dev/ttyS1): CFG-RATE 100 ms: no ACK after 4 tries (250 ms each)");
}

TEST(UbloxDriverSim, ALostCfgPrtAckIsRecoveredAtTheNewSpeed) {
  // The receiver switches to 115200 with its ACK lost; the retry at 9600 would be noise to it, so
  // the driver retries at the new speed.
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock);
  dev.emulator().DropAckNth(0x06, 0x00, 1);
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  const auto trace = Trace(dev.emulator().events());
  ASSERT_GE(trace.size(), 3u);
  EXPECT_EQ(trace[0], "CFG-PRT DROP");
  EXPECT_EQ(trace[1], "CFG-PRT ACK");
  EXPECT_EQ(dev.emulator().counters().ignored_bytes, 0u);
  EXPECT_EQ(dev.emulator().config().baud, 115200u);
  EXPECT_EQ(r.counters.ack_timeouts, 1u);
}

TEST(UbloxDriverSim, AReceiverAlreadyAtTheTargetSpeedIsFoundOnTheRetry) {
  VirtualClock clock(kStart);
  UbloxEmulatorOptions e = UbloxEmulatorOptions::UbloxM8();
  e.initial_baud = 115200;  // kept from an earlier run
  SimUbloxDevice dev(&clock, e);
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  // The first CFG-PRT went out at 9600 and was noise to the receiver.
  EXPECT_EQ(
      dev.emulator().counters().ignored_bytes,
      ubx::EncodeCfgPrtUart(1, 115200, ubx::kProtoUbx | ubx::kProtoNmea, ubx::kProtoUbx).size());
  EXPECT_EQ(r.counters.ack_timeouts, 1u);
}

TEST(UbloxDriverSim, Ublox6EnablesRawAndSfrbAndToleratesAMissingNavPvt) {
  VirtualClock clock(kStart);
  UbloxEmulatorOptions e = UbloxEmulatorOptions::Ublox6();
  e.unsupported_messages = {{0x01, 0x07}};
  SimUbloxDevice dev(&clock, e);
  UbloxDriverOptions o;
  o.model = GnssModel::kUblox6;
  o.rate_hz = 5;
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), o, dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  const hal::UbloxEmulatorConfig c = dev.emulator().config();
  EXPECT_EQ(c.message_rate(0x02, 0x10), 1);  // RXM-RAW
  EXPECT_EQ(c.message_rate(0x02, 0x11), 1);  // RXM-SFRB
  EXPECT_EQ(c.message_rate(0x02, 0x15), 0);
  EXPECT_EQ(c.message_rate(0x0D, 0x01), 1);
  EXPECT_EQ(c.meas_rate_ms, 200);
  EXPECT_EQ(r.metadata["sw_version"], "6.02 (36023)");
  EXPECT_EQ(r.metadata["hw_version"], "00040007");
  EXPECT_EQ(r.metadata["configuration"]["refused_optional"], (nlohmann::json{"CFG-MSG NAV-PVT"}));
  // RXM-RAW itself is not optional.
  VirtualClock clock2(kStart);
  e.unsupported_messages = {{0x02, 0x10}};
  SimUbloxDevice dev2(&clock2, e, "/dev/ttyS1");
  TempDir dir2;
  const DriverRun r2 = RunSimDriver(clock2, dev2.stream(), o, dir2.str());
  ASSERT_FALSE(r2.configure.ok());
  EXPECT_EQ(r2.configure.message(), "gnss (/dev/ttyS1): CFG-MSG RXM-RAW: NAK after 2 tries");
}

TEST(UbloxDriverSim, Ublox9IsConfiguredThroughValset) {
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock, UbloxEmulatorOptions::UbloxF9());
  UbloxDriverOptions o;
  o.model = GnssModel::kUblox9;
  o.baud = 460800;
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), o, dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  EXPECT_EQ(Trace(dev.emulator().events()),
            (std::vector<std::string>{"CFG-VALSET ACK", "MON-VER ANSWER", "CFG-VALSET ACK"}));
  const hal::UbloxEmulatorConfig c = dev.emulator().config();
  namespace k = ubx::cfg_key;
  EXPECT_EQ(c.baud, 460800u);
  EXPECT_EQ(dev.stream()->baud(), 460800u);
  EXPECT_EQ(c.meas_rate_ms, 100);
  EXPECT_EQ(c.valset.at(k::kUart1OutprotNmea), 0u);
  EXPECT_EQ(c.valset.at(k::kRateTimeref), 1u);
  for (ubx::MsgId m : {ubx::kRxmRawx, ubx::kRxmSfrbx, ubx::kNavPvt, ubx::kTimTp, ubx::kTimTm2}) {
    EXPECT_EQ(c.message_rate(m.cls, m.id), 1) << ubx::MessageName(m.cls, m.id);
  }
  EXPECT_EQ(r.metadata["hw_version"], "00190000");
}

TEST(UbloxDriverSim, Ublox9OnUart2UsesTheUart2Keys) {
  // A ZED-F9P wired on UART2: the port keys and the message outputs of UART2 (u-blox F9 HPG 1.32
  // interface description, CFG-UART2 / CFG-UART2OUTPROT / CFG-MSGOUT), not those of UART1.
  VirtualClock clock(kStart);
  UbloxEmulatorOptions e = UbloxEmulatorOptions::UbloxF9();
  e.port_id = ubx::kPortUart2;
  SimUbloxDevice dev(&clock, e, "/dev/ttyS2");
  UbloxDriverOptions o;
  o.model = GnssModel::kUblox9;
  o.port = GnssPort::kUart2;
  o.baud = 230400;
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), o, dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  EXPECT_EQ(Trace(dev.emulator().events()),
            (std::vector<std::string>{"CFG-VALSET ACK", "MON-VER ANSWER", "CFG-VALSET ACK"}));
  const hal::UbloxEmulatorConfig c = dev.emulator().config();
  EXPECT_EQ(c.baud, 230400u);
  EXPECT_EQ(dev.stream()->baud(), 230400u);
  EXPECT_EQ(c.out_proto_mask, ubx::kProtoUbx);  // NMEA off, UBX on, on UART2
  // The documented key IDs, as bytes on the wire would carry them.
  EXPECT_EQ(c.valset.at(0x40530001), 230400u);  // CFG-UART2-BAUDRATE
  EXPECT_EQ(c.valset.at(0x10750001), 1u);       // CFG-UART2INPROT-UBX
  EXPECT_EQ(c.valset.at(0x10760001), 1u);       // CFG-UART2OUTPROT-UBX
  EXPECT_EQ(c.valset.at(0x10760002), 0u);       // CFG-UART2OUTPROT-NMEA
  for (uint32_t key : {0x209102A6u, 0x20910233u, 0x20910008u, 0x2091017Fu, 0x2091017Au}) {
    EXPECT_EQ(c.valset.at(key), 1u) << std::hex << key;  // RAWX SFRBX NAV-PVT TIM-TP TIM-TM2
  }
  EXPECT_EQ(c.valset.count(0x40520001), 0u);  // nothing of UART1 touched
  EXPECT_EQ(c.valset.count(0x209102A5), 0u);
  for (ubx::MsgId m : {ubx::kRxmRawx, ubx::kRxmSfrbx, ubx::kNavPvt, ubx::kTimTp, ubx::kTimTm2}) {
    EXPECT_EQ(c.message_rate(m.cls, m.id), 1) << ubx::MessageName(m.cls, m.id);
  }
}

TEST(UbloxDriverSim, ConfigureFalseOnlyPollsMonVerAndSilenceIsNotFatal) {
  VirtualClock clock(kStart);
  UbloxEmulatorOptions e;
  e.initial_baud = 115200;
  SimUbloxDevice dev(&clock, e);
  UbloxDriverOptions o = M8();
  o.configure = false;
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), o, dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  EXPECT_EQ(Trace(dev.emulator().events()), (std::vector<std::string>{"MON-VER ANSWER"}));
  EXPECT_EQ(r.metadata["configured"], false);
  EXPECT_EQ(r.metadata["sw_version"], "ROM CORE 3.01 (107888)");
  // Nobody answers: recorded in the metadata, not an error.
  VirtualClock clock2(kStart);
  hal::SimByteStream silent(&clock2, {}, "/dev/ttyS1");
  TempDir dir2;
  const DriverRun r2 = RunSimDriver(clock2, &silent, o, dir2.str());
  ASSERT_TRUE(r2.configure.ok()) << r2.configure.message();
  EXPECT_EQ(r2.metadata["mon_ver_error"],
            "gnss (/dev/ttyS1): MON-VER: no answer after 1 tries (1000 ms each)");
}

TEST(UbloxDriverSim, LogsEveryFrameWithItsArrivalIncludingThoseDuringConfiguration) {
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock);
  // 10 Hz from the very start: the first frames arrive while the driver is configuring.
  const hal::UbxRecording rec = ublox_testing::FrameStream(60, kStart + 1 * kMs, 100 * kMs);
  dev.Play(hal::RecordingSource(rec));
  dev.emulator().DropAckNth(0x06, 0x08, 1);  // configuring takes > 1 s
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  ASSERT_TRUE(r.log.ok);
  EXPECT_EQ(r.log.damage, 0u);
  ASSERT_EQ(r.log.gnss.size(), rec.pieces.size());
  size_t during = 0;
  for (size_t k = 0; k < rec.pieces.size(); ++k) {
    const auto& p = rec.pieces[k];
    const auto& g = r.log.gnss[k];
    EXPECT_EQ(g.payload, std::vector<uint8_t>(rec.bytes.begin() + p.offset,
                                              rec.bytes.begin() + p.offset + p.length))
        << k;
    EXPECT_EQ(g.capture, p.arrival.ns) << k;
    EXPECT_EQ(g.flags, 0) << k;
    EXPECT_EQ(g.source, 2);
    if (p.arrival < r.configured_at) ++during;
  }
  EXPECT_GE(during, 10u);
  EXPECT_EQ(r.counters.held_frames, during);
  EXPECT_EQ(r.counters.frames, rec.pieces.size());
  ASSERT_FALSE(r.log.statuses.empty());
  EXPECT_EQ(r.log.statuses.back().sources.at(0).records, rec.pieces.size());
  EXPECT_EQ(r.log.statuses.back().sources.at(0).drops, 0u);
}

TEST(UbloxDriverSim, AnUnplugIsReconnectedLoggedAndFlagged) {
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock);
  const MonoTime first = kStart + 2 * kS;
  const hal::UbxRecording rec = ublox_testing::FrameStream(40, first, 100 * kMs);  // 2 .. 5.9 s
  dev.Play(hal::RecordingSource(rec));
  const MonoTime from = first + 1050 * kMs, to = first + 1620 * kMs;
  dev.stream()->Unplug(from, to);
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  // Frames 11..16 (3.1 .. 3.6 s) were sent while unplugged: lost. Everything else is logged.
  std::vector<int64_t> expect;
  for (size_t k = 0; k < rec.pieces.size(); ++k) {
    const int64_t t = rec.pieces[k].arrival.ns;
    if (t < from.ns || t >= to.ns) expect.push_back(t);
  }
  ASSERT_EQ(expect.size(), 34u);
  ASSERT_EQ(r.log.gnss.size(), expect.size());
  for (size_t i = 0; i < expect.size(); ++i) {
    EXPECT_EQ(r.log.gnss[i].capture, expect[i]) << i;
    // The first frame after the gap says data was lost before it.
    EXPECT_EQ(r.log.gnss[i].flags,
              expect[i] == (first + 1700 * kMs).ns ? log::kFlagDiscontinuity : 0)
        << i;
  }
  // Reopen tried at the loss and every 100 ms: it succeeds at 3.65 s, 0.600 s after the loss.
  EXPECT_EQ(r.counters.reconnects, 1u);
  EXPECT_EQ(r.counters.reopen_failures, 6u);
  EXPECT_EQ(r.counters.last_gap_ns, 600 * kMs);
  std::vector<std::string> notes;
  for (const auto& [t, text] : r.log.notes) notes.push_back(text);
  ASSERT_GE(notes.size(), 3u) << ::testing::PrintToString(notes);
  EXPECT_EQ(r.log.notes[0].first, from.ns);
  EXPECT_EQ(notes[0], "gnss (ublox-sim): device lost: ublox-sim: hang-up");
  EXPECT_EQ(r.log.notes[1].first, (from + 600 * kMs).ns);
  EXPECT_EQ(notes[1],
            "gnss (ublox-sim): reconnected after a gap of 0.600 s (lost at 13.050 s: ublox-sim: "
            "hang-up); reconnect 1");
  EXPECT_EQ(notes[2], "gnss (ublox-sim): configuration restored after reconnect");
  ASSERT_FALSE(r.log.statuses.empty());
  EXPECT_EQ(r.log.statuses.back().sources.at(0).reconnects, 1u);
}

TEST(UbloxDriverSim, ChecksumErrorsAndGarbageAreCountedAndReported) {
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock);
  hal::UbxRecording rec;
  const std::string nmea = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n";
  std::vector<std::vector<uint8_t>> frames;
  for (uint32_t k = 0; k < 6; ++k) frames.push_back(ublox_testing::CountedFrame(0x01, 0x07, 92, k));
  frames[2][50] ^= 0x01;  // damaged in transit
  MonoTime t = kStart + 2 * kS;
  for (uint32_t k = 0; k < 6; ++k) {
    std::vector<uint8_t> chunk = frames[k];
    if (k == 4) chunk.insert(chunk.begin(), nmea.begin(), nmea.end());
    rec.pieces.push_back({rec.bytes.size(), chunk.size(), t});
    rec.bytes.insert(rec.bytes.end(), chunk.begin(), chunk.end());
    t = t + 100 * kMs;
  }
  dev.Play(hal::RecordingSource(rec));
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  ASSERT_EQ(r.log.gnss.size(), 5u);
  const uint8_t expect_flags[] = {0, 0, log::kFlagDiscontinuity, 0,
                                  0};  // frame 3 follows the bad one
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(r.log.gnss[i].flags, expect_flags[i]) << i;
  EXPECT_EQ(r.log.gnss[2].payload, frames[3]);
  EXPECT_EQ(r.counters.checksum_errors, 1u);
  EXPECT_EQ(r.counters.garbage_bytes, frames[2].size() + nmea.size());
  EXPECT_EQ(r.log.statuses.back().sources.at(0).checksum_errors, 1u);
  ASSERT_FALSE(r.log.notes.empty());
  EXPECT_EQ(r.log.notes.back().second,
            "gnss (ublox-sim): " + std::to_string(frames[2].size() + nmea.size()) +
                " bytes outside UBX frames since the last note (total " +
                std::to_string(frames[2].size() + nmea.size()) + ")");
}

// A receiver that goes quiet (a pulled cable, lost power: no read error) is noted after 2 s of
// silence, its return is noted with the length of the gap, and the first frame after it flagged.
TEST(UbloxDriverSim, ASilentReceiverIsNotedAndTheFirstFrameAfterFlagged) {
  VirtualClock clock(kStart);
  SimUbloxDevice dev(&clock);
  hal::UbxRecording rec;
  MonoTime t = kStart + 2 * kS;
  for (uint32_t k = 0; k < 20; ++k) {
    if (k == 10) t = t + 5 * kS;  // 5.1 s without a byte between frames 9 and 10
    const std::vector<uint8_t> f = ublox_testing::CountedFrame(0x01, 0x07, 92, k);
    rec.pieces.push_back({rec.bytes.size(), f.size(), t});
    rec.bytes.insert(rec.bytes.end(), f.begin(), f.end());
    t = t + 100 * kMs;
  }
  dev.Play(hal::RecordingSource(rec));
  TempDir dir;
  const DriverRun r = RunSimDriver(clock, dev.stream(), M8(), dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  ASSERT_EQ(r.log.gnss.size(), 20u);  // nothing lost
  for (size_t i = 0; i < 20; ++i)
    EXPECT_EQ(r.log.gnss[i].flags, i == 10 ? log::kFlagDiscontinuity : 0) << i;
  EXPECT_EQ(r.counters.silences, 1u);
  const int64_t last = rec.pieces[9].arrival.ns, back = rec.pieces[10].arrival.ns;
  std::vector<std::pair<int64_t, std::string>> quiet, again;
  for (const auto& n : r.log.notes) {
    if (n.second.find("no data for") != std::string::npos) quiet.push_back(n);
    if (n.second.find("data again") != std::string::npos) again.push_back(n);
  }
  ASSERT_EQ(quiet.size(), 1u) << ::testing::PrintToString(r.log.notes);
  EXPECT_EQ(quiet[0].second, "gnss (ublox-sim): no data for 2.000 s (cable, power or receiver?)");
  EXPECT_GE(quiet[0].first, last + 2 * kS);
  EXPECT_LE(quiet[0].first, last + 2 * kS + 100 * kMs);  // noticed at a read timeout (50 ms)
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].first, back);
  EXPECT_EQ(again[0].second, "gnss (ublox-sim): data again after 5.100 s of silence");
}

TEST(UbloxDriverSim, OptionsComeFromTheGnssConfigTable) {
  GnssConfig g;
  g.model = GnssModel::kUblox6;
  g.source = 7;
  g.device = "/dev/ttyACM0";
  g.baud = 230400;
  g.rate_hz = 4;
  g.configure = false;
  g.port = GnssPort::kUsb;
  g.initial_baud = 38400;
  g.ack_timeout_ms = 300;
  const UbloxDriverOptions o = UbloxDriverOptionsFromConfig(g);
  EXPECT_EQ(o.source, 7);
  EXPECT_EQ(o.model, GnssModel::kUblox6);
  EXPECT_EQ(o.port, GnssPort::kUsb);
  EXPECT_EQ(o.baud, 230400u);
  EXPECT_EQ(o.initial_baud, 38400u);
  EXPECT_EQ(o.rate_hz, 4u);
  EXPECT_FALSE(o.configure);
  EXPECT_EQ(o.ack_timeout_ns, 300 * kMs);
  EXPECT_LE(o.read_timeout_ns, 100 * kMs);
  EXPECT_LE(o.reconnect_interval_ns, 100 * kMs);
}

}  // namespace
}  // namespace dgkit::firmware
