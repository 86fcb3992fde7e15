// dglogd --replay (issue 4, must-show 1): on the smoke preset (firmware_replay_test) and, compiled
// with DGKIT_REPLAY_HIL, on the full 10-minute ADIS-300 HIL scenario (firmware_replay_hil_test):
// dgsim's device streams through the daemon's drivers and writer on the simulated HAL, read back
// and compared with what dgsim wrote; a replay of that log gives the same record stream.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "cli_runner.hpp"
#include "dgkit/common/adis16488.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/firmware/replay.hpp"
#include "test_paths.hpp"

namespace dgkit::firmware {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

using testing::Dglogd;
using testing::Dgsim;

std::string Tmp(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("dgkit_replay_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p.string();
}

// The record stream of a log (every record but the status ones, which hold the free disk space
// and the header-dependent byte count), as comparable bytes.
struct Stream {
  std::vector<std::string> records;  // type, flags, source, capture, payload
  std::map<log::RecordType, size_t> count;
  std::vector<int64_t> imu_captures;
  std::vector<std::vector<uint8_t>> imu_payloads;
  std::vector<std::vector<uint8_t>> gnss_frames;
  std::map<uint16_t, std::vector<log::GpioEvent>> gpio;
  log::StatusRecord last_status;
};

Stream ReadStream(const std::string& dir) {
  Stream s;
  auto r = log::LogReader::Open({dir});
  EXPECT_TRUE(r.ok()) << r.status().message();
  if (!r.ok()) return s;
  log::Record rec;
  while (r->Next(&rec)) {
    ++s.count[rec.type];
    if (rec.type == log::RecordType::kStatus) {
      s.last_status = *log::StatusRecord::Decode(rec.payload);
      continue;
    }
    std::string b;
    b.push_back(static_cast<char>(rec.type));
    b.push_back(static_cast<char>(rec.flags));
    b.append(reinterpret_cast<const char*>(&rec.source), 2);
    b.append(reinterpret_cast<const char*>(&rec.capture.ns), 8);
    b.append(rec.payload.begin(), rec.payload.end());
    s.records.push_back(std::move(b));
    if (rec.type == log::RecordType::kImuRaw) {
      s.imu_captures.push_back(rec.capture.ns);
      s.imu_payloads.emplace_back(rec.payload.begin(), rec.payload.end());
    } else if (rec.type == log::RecordType::kGnssRaw) {
      s.gnss_frames.emplace_back(rec.payload.begin(), rec.payload.end());
    } else if (rec.type == log::RecordType::kGpioEvent) {
      s.gpio[rec.source].push_back(*log::GpioEvent::Decode(rec.payload));
    }
  }
  EXPECT_TRUE(r->damage().empty());
  EXPECT_TRUE(r->torn_tails().empty());
  return s;
}

class ReplaySmoke : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim_ = new std::string(Tmp("sim"));
    if (Dgsim().empty())
      GTEST_SKIP() << "no dgsim: set DGKIT_DGSIM_EXECUTABLE (payload-only build)";
#ifdef DGKIT_REPLAY_HIL
    // Issue 4, must-show 1: the 10-minute ADIS-300 flight, ADIS16488 at 2460 Hz, u-blox M8 at
    // 10 Hz, PPS, 2 Hz triggers with hot-shoe.
    auto r = RunCommand(
        Dgsim(), {"--scenario", DGKIT_SOURCE_DIR + "/tools/dgsim/scenarios/adis-300-hil.toml",
                  "--out", *sim_});
#else
    auto r = RunCommand(Dgsim(), {"--preset", "smoke", "--seed", "7", "--out", *sim_});
#endif
    ASSERT_EQ(r.exit_code, 0) << r.err;
    log1_ = new std::string(Tmp("log1"));
    auto p = RunCommand(Dglogd(), {"--replay", *sim_, "--out", *log1_});
    ASSERT_EQ(p.exit_code, 0) << p.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(fs::path(*sim_).parent_path());
    delete sim_;
    delete log1_;
  }
  static std::string* sim_;
  static std::string* log1_;
};
std::string* ReplaySmoke::sim_ = nullptr;
std::string* ReplaySmoke::log1_ = nullptr;

TEST_F(ReplaySmoke, EveryImuSampleIsLoggedAtItsSimulatedDataReadyTime) {
  auto in = LoadDgsimOutput(*sim_);
  ASSERT_TRUE(in.ok()) << in.status().message();
  ASSERT_TRUE(in->has_imu);
  const Stream s = ReadStream(*log1_);
  ASSERT_EQ(s.imu_captures.size(), in->adis_samples.size());
  for (size_t k = 0; k < s.imu_captures.size(); ++k) {
    ASSERT_EQ(s.imu_captures[k], in->data_ready[k].kernel_time.ns) << "sample " << k;
    auto raw = log::ImuRaw::Decode(s.imu_payloads[k]);
    ASSERT_TRUE(raw.ok());
    ASSERT_EQ(raw->word_count(), adis16488::kSampleWordCount);
    for (size_t w = 0; w < adis16488::kSampleWordCount; ++w) {
      ASSERT_EQ(raw->word(w), in->adis_samples[k].words[w]) << "sample " << k << " word " << w;
    }
  }
  ASSERT_FALSE(s.last_status.sources.empty());
  for (const auto& src : s.last_status.sources) {
    EXPECT_EQ(src.drops, 0u) << "source " << src.source;
    EXPECT_EQ(src.ring_overflows, 0u) << "source " << src.source;
  }
}

TEST_F(ReplaySmoke, EveryGpioEdgeIsLoggedWithItsKernelTimestamp) {
  auto in = LoadDgsimOutput(*sim_);
  ASSERT_TRUE(in.ok());
  const Stream s = ReadStream(*log1_);
  ASSERT_FALSE(in->lines.empty());
  // Replay sources: gpio lines from 3, in the input's order (devices.hpp).
  for (size_t i = 0; i < in->lines.size(); ++i) {
    const uint16_t source = static_cast<uint16_t>(3 + i);
    const auto it = s.gpio.find(source);
    ASSERT_NE(it, s.gpio.end()) << in->lines[i].name;
    ASSERT_EQ(it->second.size(), in->lines[i].events.size()) << in->lines[i].name;
    for (size_t k = 0; k < it->second.size(); ++k) {
      ASSERT_EQ(it->second[k].kernel_time, in->lines[i].events[k].kernel_time)
          << in->lines[i].name << " edge " << k;
    }
  }
}

TEST_F(ReplaySmoke, EveryUbxFrameOfTheStreamIsLoggedVerbatimAndPpsIsPaired) {
  const std::string ubx = testing::ReadWholeFile(*sim_ + "/devices/ublox.ubx");
  ASSERT_FALSE(ubx.empty());
  std::vector<std::vector<uint8_t>> frames;
  ubx::Framer framer;
  framer.Push({reinterpret_cast<const uint8_t*>(ubx.data()), ubx.size()},
              [&](const ubx::Frame& f) { frames.emplace_back(f.bytes.begin(), f.bytes.end()); });
  framer.Finish([&](const ubx::Frame& f) { frames.emplace_back(f.bytes.begin(), f.bytes.end()); });
  ASSERT_GT(frames.size(), 1000u);
  const Stream s = ReadStream(*log1_);
  ASSERT_EQ(s.gnss_frames.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i)
    ASSERT_EQ(s.gnss_frames[i], frames[i]) << "frame " << i;
  // The live time sync paired the PPS edges with the GNSS seconds (TIM-TP) and locked.
  ASSERT_GT(s.count.at(log::RecordType::kClockSync), 100u);
  EXPECT_EQ(s.last_status.sources.size(), 5u);  // imu, gnss, pps, trigger, hotshoe
}

TEST_F(ReplaySmoke, ReplayingTheLogGivesTheSameRecordStream) {
  const std::string log2 = Tmp("log2");
  auto p = RunCommand(Dglogd(), {"--replay", *log1_, "--out", log2});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const Stream a = ReadStream(*log1_), b = ReadStream(log2);
  ASSERT_EQ(a.records.size(), b.records.size());
  for (size_t i = 0; i < a.records.size(); ++i) ASSERT_EQ(a.records[i], b.records[i]) << i;
  EXPECT_EQ(a.count, b.count);
}

TEST(Replay, BadInputNamesTheFileAndThePlaceAndExits1) {
  const std::string dir = Tmp("bad");
  fs::create_directories(dir + "/devices");
  std::ofstream(dir + "/scenario.toml") << "[imu]\nmodel = \"ADIS16488\"\ndec_rate = 11\n";
  std::ofstream(dir + "/devices/gpio_edges.csv")
      << "line,seq,edge,mono_ns\npps,1,rising,1000\ndr,1,sideways,2000\n";
  auto r = RunCommand(Dglogd(), {"--replay", dir, "--out", Tmp("bad-out")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "dglogd: " + dir +
                       "/devices/gpio_edges.csv:3: field 'edge': 'sideways' is not "
                       "rising/falling\n");
  auto missing = RunCommand(Dglogd(), {"--replay", dir + "/absent", "--out", Tmp("bad-out")});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.err, "dglogd: " + dir + "/absent: not a directory\n");
  EXPECT_EQ(RunCommand(Dglogd(), {"--replay", dir}).exit_code, 2);
  EXPECT_EQ(RunCommand(Dglogd(), {"--replay", dir, "--out", "x", "--speed", "fast"}).exit_code, 2);
}

}  // namespace
}  // namespace dgkit::firmware
