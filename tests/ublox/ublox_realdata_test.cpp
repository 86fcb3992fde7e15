// Real u-blox captures (../shared/data/gnss) streamed through the u-blox emulator in timed
// chunks into dglogd's u-blox driver and a Pipeline on the virtual clock: the log holds exactly
// every UBX frame of the file, byte for byte, in order, each captured at the arrival time of the
// chunk that completed it, and the bytes outside frames are reported.
#include <gtest/gtest.h>

#include <random>

#include "test_paths.hpp"
#include "ublox/ublox_sim_harness.hpp"
#include "ubx/ubx_test_util.hpp"

namespace dgkit::firmware {
namespace {

using ublox_testing::DriverRun;
using ublox_testing::TempDir;

const std::string kDataDir = DGKIT_DATA_DIR;

struct Capture {
  const char* path;
  GnssModel model;
  size_t expect_frames;  // from the data README (0: not stated)
};

// Random chunk sizes in [1, max_chunk] (seeded), one chunk every period_ns from `first`.
hal::UbxRecording Chunked(const std::vector<uint8_t>& bytes, size_t max_chunk, uint32_t seed,
                          MonoTime first, int64_t period_ns) {
  hal::UbxRecording rec;
  rec.bytes = bytes;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<size_t> size(1, max_chunk);
  int64_t k = 0;
  for (uint64_t off = 0; off < bytes.size(); ++k) {
    const uint64_t n = std::min<uint64_t>(size(rng), bytes.size() - off);
    rec.pieces.push_back({off, n, first + k * period_ns});
    off += n;
  }
  return rec;
}

void StreamCapture(const Capture& c, size_t max_chunk, uint32_t seed) {
  const std::string path = kDataDir + "/" + c.path;
  auto bytes = ubx::testing::ReadFileBytes(path);
  if (!bytes) GTEST_SKIP() << "real data file missing: " << path;
  // The reference: the common framer over the whole file.
  const ubx::testing::Recording ref = ubx::testing::RunFramer(*bytes, 0);
  if (c.expect_frames != 0) {
    ASSERT_EQ(ref.frames.size(), c.expect_frames);
  }
  const MonoTime start{5'000'000'000};
  const hal::UbxRecording rec =
      Chunked(*bytes, max_chunk, seed, start + 500'000'000, 5'000'000);  // after configuration

  hal::VirtualClock clock(start);
  hal::SimUbloxDevice dev(&clock, c.model == GnssModel::kUblox6
                                      ? hal::UbloxEmulatorOptions::Ublox6()
                                      : hal::UbloxEmulatorOptions::UbloxM8());
  dev.Play(hal::RecordingSource(rec));
  UbloxDriverOptions o;
  o.model = c.model;
  TempDir dir;
  const DriverRun r = ublox_testing::RunSimDriver(clock, dev.stream(), o, dir.str());
  ASSERT_TRUE(r.configure.ok()) << r.configure.message();
  ASSERT_TRUE(r.log.ok);
  EXPECT_EQ(r.log.damage, 0u);

  ASSERT_EQ(r.log.gnss.size(), ref.frames.size()) << path;
  size_t piece = 0;
  for (size_t i = 0; i < ref.frames.size(); ++i) {
    const ubx::testing::RecordedFrame& f = ref.frames[i];
    // The chunk holding the frame's last byte.
    const uint64_t last = f.offset + f.bytes.size() - 1;
    while (rec.pieces[piece].offset + rec.pieces[piece].length <= last) ++piece;
    ASSERT_EQ(r.log.gnss[i].payload, f.bytes) << path << " frame " << i << " at " << f.offset;
    ASSERT_EQ(r.log.gnss[i].capture, rec.pieces[piece].arrival.ns) << path << " frame " << i;
    ASSERT_EQ(r.log.gnss[i].flags, 0) << path << " frame " << i;
  }
  EXPECT_EQ(r.counters.checksum_errors, ref.stats.checksum_errors);
  EXPECT_EQ(r.counters.garbage_bytes, ref.stats.garbage_bytes);
  ASSERT_FALSE(r.log.statuses.empty());
  EXPECT_EQ(r.log.statuses.back().sources.at(0).records, ref.frames.size());
  EXPECT_EQ(r.log.statuses.back().sources.at(0).checksum_errors, ref.stats.checksum_errors);
  // The garbage (NMEA between frames, gpsd's comment lines) is reported in notes, in total.
  uint64_t noted = 0;
  for (const auto& [t, text] : r.log.notes) {
    const size_t at = text.find(" bytes outside UBX frames");
    if (at == std::string::npos) continue;
    const size_t begin = text.rfind(' ', at - 1) + 1;
    noted += std::stoull(text.substr(begin, at - begin));
  }
  EXPECT_EQ(noted, ref.stats.garbage_bytes);
  std::printf("%s: %zu frames, %llu garbage bytes, %zu chunks (max %zu bytes)\n", c.path,
              ref.frames.size(), static_cast<unsigned long long>(ref.stats.garbage_bytes),
              rec.pieces.size(), max_chunk);
}

TEST(UbloxRealData, RtklibUblox6CaptureIsLoggedFrameByFrame) {
  // 242 RXM-RAW + 842 RXM-SFRB; the last frame of the file is truncated (not a frame).
  const Capture c{"gnss/rtklib-ubx/ubx_20080526.ubx", GnssModel::kUblox6, 242 + 842};
  StreamCapture(c, 700, 1);
  StreamCapture(c, 64, 2);
}

TEST(UbloxRealData, GpsdNeoM8tCaptureIsLoggedFrameByFrame) {
  const Capture c{"gnss/gpsd/ublox-neo-m8t.log", GnssModel::kUblox8, 0};
  StreamCapture(c, 700, 3);
  StreamCapture(c, 1, 4);  // one byte per read
}

}  // namespace
}  // namespace dgkit::firmware
