// Issue 9 part 4: no input aborts the `dgkit` binary. Directory names, file names and payloads
// that are not UTF-8 go through every --json and dump path (info, dump, ubx --dump/--json,
// rinex --json, gnss --json): each run exits 0 or 1 with a message, never 134 (an uncaught
// nlohmann type_error.316), and what it prints as JSON parses. A segment whose header has one
// flipped byte is salvaged by info, dump: a warning naming it, then every intact record.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "cli_runner.hpp"
#include "dgkit/common/bytes.hpp"
#include "dgkit/common/crc32c.hpp"
#include "dgkit/common/log_writer.hpp"
#include "dgkit/common/ubx.hpp"
#include "test_paths.hpp"

namespace dgkit {
namespace {

namespace fs = std::filesystem;
using testing::DgkitBinary;
using testing::RunCommand;

const std::string kUbxCapture = DGKIT_DATA_DIR + "/gnss/rtklib-ubx/ubx_20080526.ubx";

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/dgkit-cli-robust-XXXXXX";
    path_ = mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path_); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A MON-VER frame whose software and hardware version strings are `sw` and `hw` (cut or padded
// with NULs to 30 and 10 bytes) and one 30-byte extension.
std::vector<uint8_t> MonVerFrame(const std::string& sw, const std::string& hw,
                                 const std::string& ext) {
  std::vector<uint8_t> p(40 + 30, 0);
  std::copy_n(sw.begin(), std::min<size_t>(sw.size(), 30), p.begin());
  std::copy_n(hw.begin(), std::min<size_t>(hw.size(), 10), p.begin() + 30);
  std::copy_n(ext.begin(), std::min<size_t>(ext.size(), 30), p.begin() + 40);
  return *ubx::EncodeFrame(0x0A, 0x04, p);
}

// A run of one segment: 50 IMU records, the MON-VER frame, a note with `note_text`.
uint64_t WriteRun(const std::string& dir, const std::vector<uint8_t>& mon_ver,
                  const std::string& note_text, const std::string& metadata_extra = "") {
  log::WriterOptions o;
  o.directory = dir;
  o.metadata_json = R"({"format":"dgkit-log","host":"robust")" + metadata_extra + "}";
  o.start_mono = MonoTime{1'000'000'000};
  o.sync = false;
  auto w = log::LogWriter::Open(o);
  EXPECT_TRUE(w.ok()) << w.message();
  std::vector<uint8_t> imu(4 + 2 * 20, 0x5C);
  imu[0] = 1;
  uint64_t n = 0;
  int64_t t = 1'000'000'000;
  for (int i = 0; i < 50; ++i, t += 10'000'000, ++n)
    EXPECT_TRUE(w->Append(log::RecordType::kImuRaw, 0, 1, MonoTime{t}, imu).ok());
  EXPECT_TRUE(w->Append(log::RecordType::kGnssRaw, 0, 2, MonoTime{t}, mon_ver).ok());
  log::Note note;
  note.text = note_text;
  EXPECT_TRUE(w->Append(log::RecordType::kNote, 0, 0, MonoTime{t + 1}, note.Encode()).ok());
  EXPECT_TRUE(w->Close().ok());
  return n + 2;
}

std::string OnlySegment(const std::string& dir) {
  std::vector<std::string> s;
  for (const auto& e : fs::directory_iterator(dir)) s.push_back(e.path().string());
  EXPECT_EQ(s.size(), 1u);
  return s.empty() ? "" : s[0];
}

// Exit 0 or 1, and a message on stderr when 1; never a signal or an abort (128 + n).
#define EXPECT_CLEAN_EXIT(r, what)                                             \
  do {                                                                         \
    EXPECT_TRUE((r).exit_code == 0 || (r).exit_code == 1)                      \
        << what << ": exit " << (r).exit_code << "\n"                          \
        << (r).err;                                                            \
    if ((r).exit_code == 1) {                                                  \
      EXPECT_FALSE((r).err.empty()) << what;                                   \
    }                                                                          \
    EXPECT_EQ((r).err.find("terminate called"), std::string::npos) << (r).err; \
  } while (0)

// Every line of `text` is a JSON value.
void ExpectJsonLines(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  int n = 0;
  for (std::string l; std::getline(in, l); ++n) {
    EXPECT_TRUE(nlohmann::json::accept(l)) << what << ": line " << n + 1 << ": " << l;
  }
  EXPECT_GT(n, 0) << what;
}

std::string ReadFile(const std::string& path) {
  return testing::ReadWholeFile(path);
}

// Runs every JSON/dump path of the CLI on inputs under `dir` (its name and the names inside may be
// any bytes) holding a log whose MON-VER and note carry `junk`.
void RunEveryJsonPath(const std::string& dir, const std::string& junk, bool with_real_data) {
  const std::string run = dir + "/run" + junk;
  const uint64_t records =
      WriteRun(run, MonVerFrame("ROM " + junk, junk, "FWVER=" + junk), "note " + junk);
  const std::string segment = OnlySegment(run);

  auto info = RunCommand(DgkitBinary(), {"info", run, "--json", "-"});
  EXPECT_CLEAN_EXIT(info, "info --json");
  EXPECT_EQ(info.exit_code, 0) << info.err;
  ASSERT_TRUE(nlohmann::json::accept(info.out)) << info.out;
  EXPECT_EQ(nlohmann::json::parse(info.out)["records"], records);
  auto info_text = RunCommand(DgkitBinary(), {"info", segment});
  EXPECT_CLEAN_EXIT(info_text, "info");
  EXPECT_EQ(info_text.exit_code, 0) << info_text.err;

  auto dump = RunCommand(DgkitBinary(), {"dump", run});
  EXPECT_CLEAN_EXIT(dump, "dump");
  EXPECT_EQ(dump.exit_code, 0) << dump.err;
  ExpectJsonLines(dump.out, "dump");
  EXPECT_EQ(std::count(dump.out.begin(), dump.out.end(), '\n'), static_cast<long>(records));

  // A u-blox capture: the MON-VER frame, then (with real data) RTKLIB's u-blox 6 recording.
  const std::string capture = dir + "/cap" + junk + ".ubx";
  {
    const std::vector<uint8_t> mv = MonVerFrame(junk, junk, junk);
    std::string bytes(mv.begin(), mv.end());
    if (with_real_data) bytes += ReadFile(kUbxCapture);
    std::ofstream(capture, std::ios::binary) << bytes;
  }
  auto ubx_dump = RunCommand(DgkitBinary(), {"ubx", capture, "--dump"});
  EXPECT_CLEAN_EXIT(ubx_dump, "ubx --dump");
  EXPECT_EQ(ubx_dump.exit_code, 0) << ubx_dump.err;
  ExpectJsonLines(ubx_dump.out, "ubx --dump");
  auto ubx_json = RunCommand(DgkitBinary(), {"ubx", capture, "--json", "-"});
  EXPECT_CLEAN_EXIT(ubx_json, "ubx --json");
  EXPECT_EQ(ubx_json.exit_code, 0) << ubx_json.err;
  EXPECT_TRUE(nlohmann::json::accept(ubx_json.out)) << ubx_json.out;

  if (!with_real_data) return;
  const std::string out = dir + "/out" + junk;
  fs::create_directories(out);
  auto rinex = RunCommand(DgkitBinary(),
                          {"rinex", capture, "-o", out, "--json", out + "/rinex" + junk + ".json"});
  EXPECT_CLEAN_EXIT(rinex, "rinex --json");
  EXPECT_EQ(rinex.exit_code, 0) << rinex.err;
  EXPECT_TRUE(nlohmann::json::accept(ReadFile(out + "/rinex" + junk + ".json")));
  auto gnss = RunCommand(DgkitBinary(), {"gnss", "--rover", capture, "-o", out + "/g.pos", "--json",
                                         out + "/gnss" + junk + ".json"});
  EXPECT_CLEAN_EXIT(gnss, "gnss --json");
  EXPECT_EQ(gnss.exit_code, 0) << gnss.err;
  EXPECT_TRUE(nlohmann::json::accept(ReadFile(out + "/gnss" + junk + ".json")));
  // The log holds no observations: exit 1 with a message, not an abort.
  auto rinex_log = RunCommand(DgkitBinary(), {"rinex", run, "-o", out, "--json", out + "/l.json"});
  EXPECT_CLEAN_EXIT(rinex_log, "rinex LOG --json");
}

TEST(CliRobust, NonUtf8NamesAndPayloadsNeverAbort) {
  // The issue's cases: a directory and names holding 0xFF, a MON-VER string holding 0xFF.
  if (!fs::exists(kUbxCapture)) GTEST_SKIP() << "real data missing: " << kUbxCapture;
  TempDir tmp;
  const std::string dir = tmp.path() + "/flight-\xff\xfe";
  fs::create_directories(dir);
  RunEveryJsonPath(dir, "-\xff-\xc3(-\xed\xa0\x80-\xf8\x88\x80\x80\x80", true);
}

TEST(CliRobust, RandomBytesInNamesAndPayloads) {
  // A property test: names and strings of random bytes (never '/' or NUL in a name; each holds at
  // least one byte that is not UTF-8), 12 seeds, through info, dump and ubx.
  TempDir tmp;
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> byte(1, 255), len(1, 12);
    std::string junk;
    const int n = len(rng);
    for (int i = 0; i < n; ++i) {
      char c = static_cast<char>(byte(rng));
      if (c == '/') c = '\x80';
      junk += c;
    }
    junk += static_cast<char>(0x80 + seed);  // a lone continuation byte
    const std::string dir = tmp.path() + "/s" + std::to_string(seed) + junk;
    fs::create_directories(dir);
    SCOPED_TRACE("seed " + std::to_string(seed));
    RunEveryJsonPath(dir, junk, seed <= 2 && fs::exists(kUbxCapture));
  }
}

// The header of the only segment of `run` with the byte at `offset` flipped.
void FlipByte(const std::string& segment, uint64_t offset) {
  std::fstream f(segment, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(offset));
  char c;
  f.get(c);
  f.seekp(static_cast<std::streamoff>(offset));
  f.put(static_cast<char>(c ^ 0x10));
}

TEST(CliSalvage, AFlippedHeaderByteKeepsEveryRecordWithAWarning) {
  // A byte of every header field: magic, version, flags, index, run UUID, start times, metadata
  // length, metadata (docs/log-format.md, section 4).
  TempDir tmp;
  const std::string metadata_probe = R"(,"site":"salvage test")";
  for (uint64_t offset : {0u, 3u, 7u, 8u, 9u, 10u, 12u, 20u, 33u, 44u, 48u, 51u, 60u, 80u}) {
    SCOPED_TRACE("flipped header byte " + std::to_string(offset));
    const std::string run = tmp.path() + "/run" + std::to_string(offset);
    const uint64_t records =
        WriteRun(run, MonVerFrame("ROM CORE 1.00", "0004", "PROTVER 15"), "landed", metadata_probe);
    const std::string seg = OnlySegment(run);
    FlipByte(seg, offset);
    auto info = RunCommand(DgkitBinary(), {"info", run, "--json", "-"});
    // Something was lost (the header's bytes): exit 1 after the summary, as for any damage.
    EXPECT_EQ(info.exit_code, 1) << info.err;
    ASSERT_TRUE(nlohmann::json::accept(info.out)) << info.out << info.err;
    const nlohmann::json j = nlohmann::json::parse(info.out);
    EXPECT_EQ(j["records"], records);  // every record is intact and read
    EXPECT_EQ(j["header_lost"], true);
    EXPECT_TRUE(j["metadata"].is_null());
    EXPECT_TRUE(j["run_uuid"].is_null());
    ASSERT_EQ(j["segments"].size(), 1u);
    EXPECT_EQ(j["segments"][0]["header_valid"], false);
    ASSERT_EQ(j["damaged"].size(), 1u);
    EXPECT_EQ(j["damaged"][0]["begin"], 0);
    EXPECT_EQ(j["damaged"][0]["reason"].get<std::string>().rfind("damaged header: ", 0), 0u);
    const auto lines = info.err_lines();
    ASSERT_EQ(lines.size(), 2u) << info.err;
    EXPECT_EQ(lines[0].rfind("dgkit info: warning: " + seg +
                                 ": segment 0: damaged header, "
                                 "salvaged: its intact records are read, its metadata",
                             0),
              0u)
        << lines[0];
    EXPECT_EQ(lines[1].rfind("dgkit info: " + seg + ": damaged bytes [0, ", 0), 0u) << lines[1];
    EXPECT_NE(lines[1].find("damaged header: "), std::string::npos) << lines[1];

    auto text = RunCommand(DgkitBinary(), {"info", run});
    EXPECT_EQ(text.exit_code, 1);
    EXPECT_NE(text.out.find("header damaged, its metadata lost; intact records salvaged"),
              std::string::npos)
        << text.out;

    auto dump = RunCommand(DgkitBinary(), {"dump", run});
    EXPECT_EQ(dump.exit_code, 1) << dump.err;
    ExpectJsonLines(dump.out, "dump");
    EXPECT_EQ(std::count(dump.out.begin(), dump.out.end(), '\n'), static_cast<long>(records));
    EXPECT_NE(dump.out.find("\"landed\""), std::string::npos);
    EXPECT_EQ(dump.err_lines().size(), 2u) << dump.err;
    EXPECT_EQ(dump.err.rfind("dgkit dump: warning: " + seg + ": segment 0: damaged header", 0), 0u)
        << dump.err;
  }
}

TEST(CliSalvage, AnotherVersionOrNotALogIsStillRefused) {
  TempDir tmp;
  // A header of format version 2 whose CRC verifies: a later format, not damage.
  const std::string run = tmp.path() + "/v2";
  WriteRun(run, MonVerFrame("ROM", "0004", ""), "x");
  const std::string seg = OnlySegment(run);
  std::string bytes = testing::ReadWholeFile(seg);
  bytes[8] = 2;
  const uint32_t m = bytes::LoadLE<uint32_t>(reinterpret_cast<const uint8_t*>(bytes.data()) + 48);
  const uint32_t crc = Crc32c(reinterpret_cast<const uint8_t*>(bytes.data()), 52 + m);
  bytes::StoreLE(reinterpret_cast<uint8_t*>(bytes.data()) + 52 + m, crc);
  std::ofstream(seg, std::ios::binary | std::ios::trunc) << bytes;
  auto r = RunCommand(DgkitBinary(), {"info", run});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "dgkit info: " + seg + ": unsupported format version 2 (this reader reads 1)\n");
  // Two damaged magic bytes: not taken for a dgkit segment.
  const std::string run2 = tmp.path() + "/magic";
  WriteRun(run2, MonVerFrame("ROM", "0004", ""), "x");
  const std::string seg2 = OnlySegment(run2);
  FlipByte(seg2, 1);
  FlipByte(seg2, 2);
  r = RunCommand(DgkitBinary(), {"dump", run2});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "dgkit dump: " + seg2 + ": not a dgkit log (bad magic)\n");
  EXPECT_EQ(r.out, "");
}

}  // namespace
}  // namespace dgkit
