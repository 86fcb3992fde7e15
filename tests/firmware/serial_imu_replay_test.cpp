// The serial IMU driver (MMQ-G, table-driven frames) in dglogd --replay of dgsim's UAV-MMQG-300
// flight: every frame of the simulated byte stream is logged verbatim as an imu_raw record
// (encoding frame_bytes), captured at the arrival of the chunk that completed it; the header holds
// the (assumed) layout.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/serial_imu_frame.hpp"
#include "dgkit/hal/ublox_emulator.hpp"
#include "test_paths.hpp"

namespace dgkit {
namespace {

namespace fs = std::filesystem;

TEST(SerialImuReplay, EveryMmqgFrameIsLoggedVerbatimAtItsArrival) {
  const fs::path root = fs::temp_directory_path() / ("dgkit_mmqg_" + std::to_string(getpid()));
  fs::remove_all(root);
  const std::string sim = (root / "sim").string(), log_dir = (root / "log").string();
  if (testing::Dgsim().empty()) {
    GTEST_SKIP() << "no dgsim: set DGKIT_DGSIM_EXECUTABLE (payload-only build)";
  }
  auto r = testing::RunCommand(testing::Dgsim(),
                               {"--preset", "UAV-MMQG-300", "--seed", "5", "--out", sim});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto p = testing::RunCommand(testing::Dglogd(), {"--replay", sim, "--out", log_dir});
  ASSERT_EQ(p.exit_code, 0) << p.err;

  // The frames dgsim wrote, each with the arrival time of the chunk that completes it.
  auto rec =
      hal::LoadUbxRecording(sim + "/devices/imu_mmqg.bin", sim + "/devices/imu_mmqg_chunks.csv");
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  auto layout = serial_imu::LoadLayout(DGKIT_SOURCE_DIR + "/common/layouts/mmq-g.assumed.json");
  ASSERT_TRUE(layout.ok()) << layout.status().message();
  std::vector<std::vector<uint8_t>> frames;
  std::vector<int64_t> arrivals;
  serial_imu::Framer framer(*layout);
  for (const auto& piece : rec->pieces) {
    framer.Push({rec->bytes.data() + piece.offset, piece.length},
                [&](const serial_imu::FrameView& f) {
                  frames.emplace_back(f.bytes.begin(), f.bytes.end());
                  arrivals.push_back(piece.arrival.ns);
                });
  }
  ASSERT_GT(frames.size(), 100'000u);
  EXPECT_EQ(framer.counters().checksum_errors, 0u);

  auto reader = log::LogReader::Open({log_dir});
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  const auto meta = nlohmann::json::parse(reader->header().metadata_json);
  EXPECT_EQ(meta["sources"][0]["record_layout"], "serial-frame");
  EXPECT_NE(meta["sources"][0]["layout_status"].get<std::string>().find("ASSUMED"),
            std::string::npos);
  size_t k = 0;
  log::Record record;
  while (reader->Next(&record)) {
    if (record.type != log::RecordType::kImuRaw) continue;
    auto raw = log::ImuRaw::Decode(record.payload);
    ASSERT_TRUE(raw.ok());
    ASSERT_EQ(raw->encoding, log::ImuEncoding::kFrameBytes);
    ASSERT_LT(k, frames.size());
    ASSERT_TRUE(std::equal(raw->data.begin(), raw->data.end(), frames[k].begin(), frames[k].end()))
        << "frame " << k;
    ASSERT_EQ(record.capture.ns, arrivals[k]) << "frame " << k;
    ASSERT_EQ(record.flags, 0) << "frame " << k << ": the live counter check saw a gap";
    ++k;
  }
  EXPECT_EQ(k, frames.size());
  EXPECT_TRUE(reader->damage().empty());
  fs::remove_all(root);
}

}  // namespace
}  // namespace dgkit
