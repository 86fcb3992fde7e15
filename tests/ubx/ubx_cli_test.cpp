// `dgkit ubx`: runs the built binary (as GeographicLib tests its tools) on the real capture and
// on bad input, checking output and exit codes.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include "test_paths.hpp"

namespace {

const std::string kDgkit = DGKIT_BINARY_DIR + "/ground/dgkit";
const std::string kData = DGKIT_DATA_DIR;
const std::string kUbx = kData + "/gnss/rtklib-ubx/ubx_20080526.ubx";
const std::string kM8t = kData + "/gnss/gpsd/ublox-neo-m8t.log";

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string TempDir() {
  auto dir =
      std::filesystem::temp_directory_path() / ("dgkit_ubx_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

CliRun Dgkit(const std::string& args) {
  const std::string dir = TempDir();
  const std::string out = dir + "/out", err = dir + "/err";
  const std::string cmd = "'" + kDgkit + "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

class UbxCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kDgkit)) GTEST_SKIP() << "dgkit not built at " << kDgkit;
  }
};

TEST_F(UbxCli, JsonSummaryOfTheRtklibCapture) {
  if (!std::filesystem::exists(kUbx)) GTEST_SKIP() << "real data file missing: " << kUbx;
  const CliRun r = Dgkit("ubx '" + kUbx + "' --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(Lines(r.out), 1);  // one JSON object
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["RXM-RAW"], 242);
  EXPECT_EQ(j["RXM-SFRB"], 842);
  EXPECT_EQ(j["frames"], 242 + 842);
  EXPECT_EQ(j["checksum_errors"], 0);
  EXPECT_GT(j["garbage_bytes"].get<int>(), 0);  // the NMEA sentences
  EXPECT_EQ(j["truncated_tail"], true);
  EXPECT_EQ(j["truncated_tail_offset"].get<int64_t>() + j["truncated_tail_bytes"].get<int64_t>(),
            262144);
  EXPECT_EQ(j["bytes"], 262144);
}

TEST_F(UbxCli, HumanSummary) {
  if (!std::filesystem::exists(kUbx)) GTEST_SKIP() << "real data file missing: " << kUbx;
  const CliRun r = Dgkit("ubx '" + kUbx + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1084 UBX frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RXM-RAW   242"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RXM-SFRB  842"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("checksum errors: 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truncated tail: 18 bytes at offset 262126"), std::string::npos) << r.out;
}

TEST_F(UbxCli, DumpOneJsonLinePerFrame) {
  if (!std::filesystem::exists(kUbx)) GTEST_SKIP() << "real data file missing: " << kUbx;
  const CliRun r = Dgkit("ubx '" + kUbx + "' --dump");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  int raw = 0, sfrb = 0;
  int64_t last_offset = -1;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    ASSERT_TRUE(j.contains("offset"));
    EXPECT_GT(j["offset"].get<int64_t>(), last_offset);
    last_offset = j["offset"].get<int64_t>();
    EXPECT_FALSE(j.contains("error")) << line;
    if (j["name"] == "RXM-RAW") {
      ++raw;
      EXPECT_EQ(j["week"], 1481);
      EXPECT_EQ(j["sats"].size(), j["num_sv"].get<size_t>());
    }
    if (j["name"] == "RXM-SFRB") {
      ++sfrb;
      EXPECT_EQ(j["words"].size(), 10u);
    }
  }
  EXPECT_EQ(raw, 242);
  EXPECT_EQ(sfrb, 842);
}

TEST_F(UbxCli, GpsdCommentLinesAreSkippedAndCounted) {
  if (!std::filesystem::exists(kM8t)) GTEST_SKIP() << "real data file missing: " << kM8t;
  const CliRun r = Dgkit("ubx '" + kM8t + "' --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["RXM-RAWX"], 39);
  EXPECT_EQ(j["NAV-SOL"], 39);
  EXPECT_EQ(j["garbage_bytes"], 0);
  EXPECT_GT(j["comment_bytes"].get<int>(), 0);
  const CliRun raw = Dgkit("ubx '" + kM8t + "' --json - --no-skip-comments");
  ASSERT_EQ(raw.exit_code, 0) << raw.err;
  const auto k = nlohmann::json::parse(raw.out);
  EXPECT_EQ(k["comment_bytes"], 0);
  EXPECT_EQ(k["garbage_bytes"], j["comment_bytes"]);  // bytes counted honestly either way
  EXPECT_EQ(k["RXM-RAWX"], 39);
}

// One rule for the leading '#' block (common/ubx.hpp LeadingCommentSkipper): `dgkit ubx` and
// `dgkit rinex` (the GNSS reader) agree on a capture whose comment block is longer than one read
// chunk (64 KiB) and than gpsd's: every RXM-RAWX frame and epoch of the real M8T capture is found.
TEST_F(UbxCli, UbxAndTheGnssReaderSkipTheSameLongCommentBlock) {
  if (!std::filesystem::exists(kM8t)) GTEST_SKIP() << "real data file missing: " << kM8t;
  const std::string dir = TempDir();
  const std::string commented = dir + "/long_comment.ubx";
  {
    std::ofstream out(commented, std::ios::binary);
    for (int i = 0; i < 2000; ++i)
      out << "# comment line " << i << " of a long header, padded......\n";
    out << Slurp(kM8t);
  }
  ASSERT_GT(std::filesystem::file_size(commented), 100000u);
  const CliRun u = Dgkit("ubx '" + commented + "' --json -");
  ASSERT_EQ(u.exit_code, 0) << u.err;
  const auto j = nlohmann::json::parse(u.out);
  EXPECT_EQ(j["RXM-RAWX"], 39);
  EXPECT_EQ(j["garbage_bytes"], 0);
  const CliRun plain = Dgkit("rinex '" + kM8t + "' -o '" + dir + "/plain' --json -");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const CliRun r = Dgkit("rinex '" + commented + "' -o '" + dir + "/commented' --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = nlohmann::json::parse(plain.out), b = nlohmann::json::parse(r.out);
  EXPECT_GT(a["epochs"].get<int>(), 0);
  EXPECT_EQ(b["epochs"], a["epochs"]);
  EXPECT_EQ(b["stats"]["garbage_bytes"], 0) << r.out;
  EXPECT_EQ(b["stats"]["frames"], a["stats"]["frames"]);
}

void ExpectBadInput(const CliRun& r, const std::string& path, const std::string& reason) {
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("dgkit ubx: " + path + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
}

TEST_F(UbxCli, BadInputExitsOneWithOneLine) {
  const std::string dir = TempDir();
  const std::string missing = dir + "/missing.ubx";
  ExpectBadInput(Dgkit("ubx '" + missing + "'"), missing, "no such file");
  ExpectBadInput(Dgkit("ubx '" + dir + "'"), dir, "is a directory");
  const std::string empty = dir + "/empty.ubx";
  std::ofstream(empty).close();
  ExpectBadInput(Dgkit("ubx '" + empty + "'"), empty, "empty file");
  const std::string text = dir + "/nmea.txt";
  std::ofstream(text)
      << "$GPGGA,231120.00,2037.7569,N,08704.0845,W,2,07,,76.92,M,-15.012,M,,*7E\r\n";
  ExpectBadInput(Dgkit("ubx '" + text + "'"), text, "no UBX frame");
  ExpectBadInput(Dgkit("ubx '" + text + "' --json -"), text, "no UBX frame");
}

TEST_F(UbxCli, UsageErrorsExitTwo) {
  EXPECT_EQ(Dgkit("ubx").exit_code, 2);
  EXPECT_EQ(Dgkit("ubx a b").exit_code, 2);
  EXPECT_EQ(Dgkit("ubx --frobnicate x").exit_code, 2);
  EXPECT_EQ(Dgkit("ubx --json - --dump x").exit_code, 2);
  EXPECT_EQ(Dgkit("ubx --help").exit_code, 0);
}

}  // namespace
