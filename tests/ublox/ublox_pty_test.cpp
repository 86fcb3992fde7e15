// Issue 4, must-show 2 (real serial): the u-blox emulator on the master side of a pseudo-terminal
// pair, dglogd's u-blox driver on the slave through the real TermiosStream, in real time, with a
// real Pipeline writing a log. The driver configures the receiver through one NAK and one lost
// ACK (both retried), logs the stream; closing and reopening the emulator's side makes the driver
// reconnect within 1 s and log the gap (note, discontinuity flag, reconnects counter).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "dgkit/firmware/pipeline.hpp"
#include "dgkit/firmware/ublox_driver.hpp"
#include "dgkit/hal/real.hpp"
#include "dgkit/hal/ublox_emulator.hpp"
#include "ublox/ublox_test_util.hpp"

namespace dgkit::firmware {
namespace {

using ublox_testing::TempDir;
constexpr int64_t kMs = 1'000'000;

void SleepMs(int ms) {
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

TEST(UbloxPty, ConfiguresThroughNakAndLostAckLogsAndReconnectsAfterUnplug) {
  TempDir dir("ublox_pty");
  const std::string link = dir / "ttyGNSS";
  // 20 Hz frames (RXM-RAWX sized), starting once the driver is configured.
  const int kFrames = 200;
  const hal::UbxRecording rec = ublox_testing::FrameStream(kFrames, MonoTime{0}, 50 * kMs);
  auto dev = hal::PtyUbloxDevice::Start(hal::UbloxEmulatorOptions::UbloxM8(), link,
                                        hal::RecordingSource(rec), 1.0, 600 * kMs);
  ASSERT_TRUE(dev.ok()) << dev.message();
  hal::UbloxEmulator& emu = (*dev)->emulator();
  emu.NakNth(0x06, 0x01, 1);      // CFG-MSG RXM-RAWX refused once
  emu.DropAckNth(0x06, 0x08, 1);  // CFG-RATE's ACK lost once

  UbloxDriverOptions o;
  o.model = GnssModel::kUblox8;
  o.initial_baud = 9600;
  o.baud = 115200;
  o.ack_timeout_ns = 200 * kMs;
  auto serial = hal::TermiosStream::Open(link, o.initial_baud);
  ASSERT_TRUE(serial.ok()) << serial.message();
  UbloxDriver driver(o, serial->get());
  hal::MonotonicClock clock;
  const MonoTime t0 = clock.Now();
  const Status configured = driver.Configure(&clock);
  const int64_t configure_ns = clock.Now() - t0;
  ASSERT_TRUE(configured.ok()) << configured.message();
  EXPECT_EQ(driver.Metadata()["sw_version"], "ROM CORE 3.01 (107888)");
  EXPECT_EQ(driver.Metadata()["configuration"]["naks"], 1);
  EXPECT_EQ(driver.Metadata()["configuration"]["ack_timeouts"], 1);
  EXPECT_EQ(emu.config().baud, 115200u);
  EXPECT_EQ(emu.config().message_rate(0x02, 0x15), 1);
  EXPECT_EQ(emu.counters().naks, 1u);
  EXPECT_EQ(emu.counters().acks_dropped, 1u);
  EXPECT_GE(configure_ns, 200 * kMs);  // the lost ACK's timeout

  PipelineOptions po;
  po.writer.directory = dir / "log";
  po.writer.start_mono = clock.Now();
  po.min_free_bytes = 0;
  auto p = Pipeline::Create(po, &clock);
  ASSERT_TRUE(p.ok()) << p.status().message();
  Channel* ch = (*p)->AddChannel(driver.source(), driver.large_records(), driver.ring_slots());
  (*p)->Start();
  std::atomic<bool> stop{false};
  DriverContext ctx;
  ctx.out = ch;
  ctx.clock = &clock;
  ctx.stop = &stop;
  ctx.note = [&](MonoTime t, const std::string& s) { (*p)->Note(t, s); };
  std::thread th([&] { driver.Run(ctx); });

  SleepMs(1600);  // ~1 s of frames
  ASSERT_TRUE((*dev)->Unplug().ok());
  const MonoTime unplugged_at = clock.Now();
  SleepMs(500);
  ASSERT_TRUE((*dev)->Replug(false).ok());
  const MonoTime replugged_at = (*dev)->replugged_at();
  SleepMs(1200);
  const MonoTime stop_at = clock.Now();
  stop = true;
  th.join();
  const int64_t stop_latency_ns = clock.Now() - stop_at;
  ch->Close(clock.Now());
  ASSERT_TRUE((*p)->StopAndJoin().ok());
  const UbloxDriver::Counters& k = driver.counters();

  const ublox_testing::ReadBack log = ublox_testing::ReadLog(dir / "log");
  ASSERT_TRUE(log.ok);
  EXPECT_EQ(log.damage, 0u);
  // The reconnect note, and how long after the replug it came.
  int64_t reconnect_note_at = -1;
  std::string reconnect_note;
  for (const auto& [t, text] : log.notes) {
    if (text.find("reconnected after a gap of ") != std::string::npos) {
      reconnect_note_at = t;
      reconnect_note = text;
    }
  }
  ASSERT_GE(reconnect_note_at, 0) << "no reconnect note";
  const int64_t reconnect_latency_ns = reconnect_note_at - replugged_at.ns;
  EXPECT_GE(reconnect_latency_ns, 0);
  EXPECT_LT(reconnect_latency_ns, 1'000'000'000);
  EXPECT_EQ(reconnect_note.rfind("gnss (" + link + "): reconnected after a gap of 0.", 0), 0u)
      << reconnect_note;
  EXPECT_EQ(k.reconnects, 1u);
  EXPECT_GE(k.last_gap_ns, 450 * kMs);
  EXPECT_LT(k.last_gap_ns, 1500 * kMs);

  // Every logged frame is one of the stream's, byte for byte, in order; the only gap is the
  // unplug, and the first frame after it carries the discontinuity flag.
  std::vector<int> index;
  for (const ublox_testing::LogRecord& g : log.gnss) {
    int found = -1;
    for (int j = index.empty() ? 0 : index.back() + 1; j < kFrames; ++j) {
      const auto& pc = rec.pieces[static_cast<size_t>(j)];
      if (g.payload.size() == pc.length &&
          std::equal(g.payload.begin(), g.payload.end(), rec.bytes.begin() + pc.offset)) {
        found = j;
        break;
      }
    }
    ASSERT_GE(found, 0) << "record " << index.size()
                        << " is not a frame of the stream (or out of order)";
    index.push_back(found);
  }
  ASSERT_GE(index.size(), 30u);
  int gaps = 0;
  for (size_t i = 0; i < index.size(); ++i) {
    const bool after_gap = i > 0 && index[i] != index[i - 1] + 1;
    gaps += after_gap;
    EXPECT_EQ(log.gnss[i].flags, after_gap ? log::kFlagDiscontinuity : 0) << "record " << i;
    if (after_gap) {
      EXPECT_GT(log.gnss[i].capture, reconnect_note_at);
      EXPECT_LT(log.gnss[i - 1].capture, unplugged_at.ns + 50 * kMs);
    }
  }
  EXPECT_EQ(gaps, 1);
  EXPECT_EQ(index.front(), 0);  // nothing lost before the unplug
  ASSERT_FALSE(log.statuses.empty());
  EXPECT_EQ(log.statuses.back().sources.at(0).reconnects, 1u);
  EXPECT_EQ(log.statuses.back().sources.at(0).records, log.gnss.size());
  EXPECT_LT(stop_latency_ns, 150 * kMs);
  std::printf(
      "configure %.1f ms (1 NAK, 1 lost ACK at 200 ms); %zu frames logged; unplug gap %.1f ms; "
      "reconnect %.1f ms after the replug; %llu reopen failures; stop seen after %.1f ms\n",
      configure_ns * 1e-6, log.gnss.size(), k.last_gap_ns * 1e-6, reconnect_latency_ns * 1e-6,
      static_cast<unsigned long long>(k.reopen_failures), stop_latency_ns * 1e-6);
}

}  // namespace
}  // namespace dgkit::firmware
