// `dgkit rinex` and `dgkit gnss` on a log whose first segment's header has one flipped byte
// (issue 9, must-show 6): a warning naming the segment, then every intact GNSS record — the same
// epochs as from the undamaged log.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace dgkit {
namespace {

namespace fs = std::filesystem;

const std::string kBin = DGKIT_BINARY_DIR;

std::string FirstSegment(const std::string& run) {
  std::vector<std::string> segs;
  for (const auto& e : fs::directory_iterator(run))
    if (e.path().extension() == ".dglog") segs.push_back(e.path().string());
  std::sort(segs.begin(), segs.end());
  return segs.empty() ? std::string() : segs.front();
}

TEST(GnssLogSalvage, AFlippedHeaderByteKeepsEveryEpochWithAWarning) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("gnss_salvage_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto sim = testing::RunCommand(
      kBin + "/tools/dgsim", {"--preset", "smoke", "--seed", "3", "--out", (dir / "sim").string()});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  auto rep = testing::RunCommand(kBin + "/firmware/dglogd", {"--replay", (dir / "sim").string(),
                                                             "--out", (dir / "log").string()});
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const std::string log = (dir / "log").string();
  auto good =
      testing::RunCommand(kBin + "/ground/dgkit", {"rinex", log, "-o", (dir / "a").string()});
  ASSERT_EQ(good.exit_code, 0) << good.err;
  EXPECT_EQ(good.err.find("salvaged"), std::string::npos);

  const std::string seg = FirstSegment(log);
  ASSERT_FALSE(seg.empty());
  {
    std::fstream f(seg, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(20);
    char c = 0;
    f.get(c);
    f.seekp(20);
    f.put(static_cast<char>(c ^ 0x10));  // a byte of the run UUID
  }
  auto bad =
      testing::RunCommand(kBin + "/ground/dgkit", {"rinex", log, "-o", (dir / "b").string()});
  ASSERT_EQ(bad.exit_code, 0) << bad.err;
  EXPECT_NE(bad.err.find("dgkit rinex: warning: " + seg + ": segment 0: damaged header, salvaged"),
            std::string::npos)
      << bad.err;
  EXPECT_NE(bad.err.find(seg + ": damaged bytes [0, "), std::string::npos) << bad.err;
  // The same epochs: the first line of stdout is "OBS: N epochs".
  auto first_line = [](const std::string& s) {
    return s.substr(s.find(':'), s.find('\n') - s.find(':'));
  };
  EXPECT_EQ(first_line(bad.out), first_line(good.out)) << bad.out << " vs " << good.out;

  auto gnss =
      testing::RunCommand(kBin + "/ground/dgkit",
                          {"gnss", "--mode", "single", "--rover", log, "--nav",
                           (dir / "sim/base/base.nav").string(), "-o", (dir / "s.pos").string()});
  EXPECT_EQ(gnss.exit_code, 0) << gnss.err;
  EXPECT_NE(gnss.err.find("damaged header, salvaged"), std::string::npos) << gnss.err;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace dgkit
