// The serial IMU driver (firmware/serial_imu_driver.hpp) on a simulated byte stream, through the
// real pipeline and writer: every frame logged verbatim, and the frame counter followed live — a
// gap flags the next record and counts the frames skipped as drops; the wrap of the 16-bit counter
// is not a gap; a reconnect restarts the count.
#include "dgkit/firmware/serial_imu_driver.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/serial_imu_frame.hpp"
#include "dgkit/firmware/run.hpp"
#include "dgkit/hal/sim.hpp"
#include "test_paths.hpp"

namespace dgkit::firmware {
namespace {

namespace fs = std::filesystem;

const std::string kLayout = DGKIT_SOURCE_DIR + "/common/layouts/mmq-g.assumed.json";

std::string TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("dgkit_serial_imu_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  return p.string();
}

// One frame per chunk at 1 kHz from t0 with the given counters (field "counter").
std::vector<hal::SimByteStream::Chunk> Frames(const serial_imu::Layout& layout,
                                              const std::vector<uint32_t>& counters,
                                              int64_t t0_ns) {
  const int ci = layout.FieldIndex("counter");
  std::vector<hal::SimByteStream::Chunk> chunks;
  for (size_t k = 0; k < counters.size(); ++k) {
    std::vector<double> v(layout.fields.size(), 0.0);
    v[static_cast<size_t>(ci)] = counters[k];
    v[static_cast<size_t>(layout.FieldIndex("dtheta_x"))] = 1e-6 * static_cast<double>(k);
    auto frame = serial_imu::EncodeFrame(layout, v);
    EXPECT_TRUE(frame.ok());
    chunks.push_back({MonoTime{t0_ns + static_cast<int64_t>(k) * 1'000'000}, *frame});
  }
  return chunks;
}

struct Logged {
  std::vector<uint8_t> flags;
  std::vector<uint64_t> counters;
  std::vector<std::pair<int64_t, std::string>> notes;
  log::StatusRecord last_status;
};

Logged RunDriver(std::vector<hal::SimByteStream::Chunk> chunks, const serial_imu::Layout& layout,
                 SerialImuDriver::Counters* counters, const std::string& dir,
                 std::function<void(hal::SimByteStream&)> setup = {}) {
  hal::VirtualClock clock(MonoTime{999'000'000});
  hal::SimByteStream stream(&clock, std::move(chunks), "/dev/ttySIM");
  if (setup) setup(stream);
  SerialImuDriverOptions o;
  o.layout_path = kLayout;
  LoggerRun run;
  auto d = std::make_unique<SerialImuDriver>(o, &stream);
  SerialImuDriver* driver = d.get();
  run.drivers.push_back(std::move(d));
  run.pipeline.writer.directory = dir;
  run.pipeline.writer.sync = false;
  run.pipeline.writer.start_mono = clock.Now();
  run.pipeline.capture_watermark = true;
  run.pipeline.writer_idle_ns = 50'000'000;
  run.pipeline.min_free_bytes = 0;
  std::atomic<bool> stop{false};
  auto r = RunLogger(std::move(run), &clock, stop);
  EXPECT_TRUE(r.ok()) << r.status().message();
  if (r.ok()) *counters = driver->counters();  // the drivers are handed back in r
  Logged out;
  const auto field = serial_imu::CounterField(layout);
  auto reader = log::LogReader::Open({dir});
  EXPECT_TRUE(reader.ok()) << reader.status().message();
  if (!reader.ok()) return out;
  log::Record rec;
  while (reader->Next(&rec)) {
    if (rec.type == log::RecordType::kImuRaw) {
      auto raw = log::ImuRaw::Decode(rec.payload);
      EXPECT_TRUE(raw.ok());
      out.flags.push_back(rec.flags);
      out.counters.push_back(field->Read(raw->data));
    } else if (rec.type == log::RecordType::kStatus) {
      out.last_status = *log::StatusRecord::Decode(rec.payload);
    } else if (rec.type == log::RecordType::kNote) {
      auto note = log::Note::Decode(rec.payload);
      EXPECT_TRUE(note.ok());
      if (note.ok()) out.notes.emplace_back(rec.capture.ns, std::string(note->text));
    }
  }
  return out;
}

TEST(SerialImuDriver, CounterGapFlagsTheNextFrameAndCountsTheSkippedFramesAsDrops) {
  auto layout = serial_imu::LoadLayout(kLayout);
  ASSERT_TRUE(layout.ok()) << layout.status().message();
  // 65530 ... 65535, 0 ... 9 (the wrap is no gap), then 13 (10, 11, 12 never arrived), 14 ... 19,
  // then 5 (a reset: a gap, but not a plausible skip, so no drops).
  std::vector<uint32_t> c;
  for (uint32_t x = 65530; x <= 65535; ++x) c.push_back(x);
  for (uint32_t x = 0; x <= 9; ++x) c.push_back(x);
  for (uint32_t x = 13; x <= 19; ++x) c.push_back(x);
  c.push_back(5);
  SerialImuDriver::Counters counters;
  const Logged log =
      RunDriver(Frames(*layout, c, 1'000'000'000), *layout, &counters, TempDir("gap"));
  ASSERT_EQ(log.counters.size(), c.size());
  for (size_t k = 0; k < c.size(); ++k) {
    EXPECT_EQ(log.counters[k], c[k]) << k;  // every frame logged, in order
    const bool flagged = k == 16 || k == c.size() - 1;
    EXPECT_EQ(log.flags[k], flagged ? log::kFlagDiscontinuity : 0) << k;
  }
  EXPECT_EQ(counters.frames, c.size());
  EXPECT_EQ(counters.counter_gaps, 2u);
  EXPECT_EQ(counters.missed_frames, 3u);
  ASSERT_EQ(log.last_status.sources.size(), 1u);
  EXPECT_EQ(log.last_status.sources[0].drops, 3u);
  EXPECT_EQ(log.last_status.sources[0].records, c.size());
}

TEST(SerialImuDriver, AReconnectRestartsTheCountWithoutAGap) {
  auto layout = serial_imu::LoadLayout(kLayout);
  ASSERT_TRUE(layout.ok()) << layout.status().message();
  // 0 ... 49 at 1 kHz, an unplug of 30 ms after frame 24: the device restarts its counter at 0.
  std::vector<uint32_t> c;
  for (uint32_t x = 0; x < 25; ++x) c.push_back(x);
  for (uint32_t x = 0; x < 25; ++x) c.push_back(x);
  auto chunks = Frames(*layout, c, 1'000'000'000);
  for (size_t k = 25; k < chunks.size(); ++k) chunks[k].arrival = chunks[k].arrival + 40'000'000;
  SerialImuDriver::Counters counters;
  const Logged log = RunDriver(
      std::move(chunks), *layout, &counters, TempDir("reconnect"),
      [](hal::SimByteStream& s) { s.Unplug(MonoTime{1'025'000'000}, MonoTime{1'055'000'000}); });
  ASSERT_EQ(log.counters.size(), c.size());
  EXPECT_EQ(counters.reconnects, 1u);
  EXPECT_EQ(counters.counter_gaps, 0u);
  EXPECT_EQ(counters.missed_frames, 0u);
  EXPECT_EQ(log.last_status.sources[0].drops, 0u);
  EXPECT_EQ(log.flags[25], log::kFlagDiscontinuity);  // the reconnect's flag
}

// An IMU that goes quiet for 1.2 s: noted after 0.5 s, its return noted, the next frame flagged,
// nothing counted as dropped (the counter has no gap: the device itself paused).
TEST(SerialImuDriver, SilenceIsNotedAndTheFirstFrameAfterFlagged) {
  auto layout = serial_imu::LoadLayout(kLayout);
  ASSERT_TRUE(layout.ok()) << layout.status().message();
  std::vector<uint32_t> c;
  for (uint32_t x = 0; x < 40; ++x) c.push_back(x);
  auto chunks = Frames(*layout, c, 1'000'000'000);
  for (size_t k = 20; k < chunks.size(); ++k) chunks[k].arrival = chunks[k].arrival + 1'200'000'000;
  SerialImuDriver::Counters counters;
  const Logged log = RunDriver(std::move(chunks), *layout, &counters, TempDir("silence"));
  ASSERT_EQ(log.counters.size(), c.size());
  for (size_t k = 0; k < c.size(); ++k)
    EXPECT_EQ(log.flags[k], k == 20 ? log::kFlagDiscontinuity : 0) << k;
  EXPECT_EQ(counters.silences, 1u);
  EXPECT_EQ(counters.counter_gaps, 0u);
  EXPECT_EQ(log.last_status.sources[0].drops, 0u);
  int quiet = 0, again = 0;
  for (const auto& [t, text] : log.notes) {
    quiet += text == "imu: no data for 500 ms (cable, power or device?)";
    again += text == "imu: data again after 1201 ms of silence";
  }
  EXPECT_EQ(quiet, 1) << ::testing::PrintToString(log.notes);
  EXPECT_EQ(again, 1) << ::testing::PrintToString(log.notes);
}

}  // namespace
}  // namespace dgkit::firmware
