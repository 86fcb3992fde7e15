// The status socket (firmware/status_socket.hpp) on a real UNIX socket in a temporary directory.
#include "dgkit/firmware/status_socket.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "fwdrivers/fwdrivers_test_util.hpp"

namespace dgkit::firmware {
namespace {

using testing::TempDir;

// Connects, reads to EOF. Returns what came, or "<connect failed: ...>".
std::string Query(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string e = std::string("<connect failed: ") + std::strerror(errno) + ">";
    ::close(fd);
    return e;
  }
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return out;
}

PipelineStatus SomeStatus() {
  PipelineStatus p;
  p.writing = true;
  p.records_written = 123456;
  p.bytes_written = 9'876'543;
  p.disk_free_bytes = 5ull << 30;
  p.pps_locked = true;
  p.clock_offset_ns = 1'234'567'890'123'456'789;
  p.clock_drift_ppb = -20'000.5;
  p.segment_path = "/var/lib/dglogd/runs/x/3f2a9c01-000002.dglog";
  return p;
}

std::vector<SourceSnapshot> Sources(uint64_t imu_records, uint64_t gnss_records) {
  SourceSnapshot imu{"imu", 1, "imu_raw", imu_records, 2, 0, 0, 0};
  SourceSnapshot gnss{"gnss", 2, "gnss_raw", gnss_records, 0, 1, 3, 1};
  return {imu, gnss};
}

TEST(StatusSocket, EachClientGetsOneJsonObjectThenTheConnectionCloses) {
  TempDir dir("fw_status");
  const std::string path = dir / "status.sock";
  StatusReport report;
  report.Sample(MonoTime{10 * kNsPerSecond}, Sources(0, 0));
  report.Sample(MonoTime{11 * kNsPerSecond}, Sources(2460, 10));
  std::atomic<int> renders{0};
  auto server = StatusSocketServer::Start(path, [&] {
    ++renders;
    return report.Render(MonoTime{11'500'000'000}, SomeStatus(), Sources(3690, 15),
                         {{"run_uuid", "3f2a9c01-0000-4000-8000-000000000000"}});
  });
  ASSERT_TRUE(server.ok()) << server.message();

  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660u);

  for (int client = 0; client < 3; ++client) {
    const std::string text = Query(path);
    ASSERT_FALSE(text.empty());
    EXPECT_EQ(text.back(), '\n');
    EXPECT_EQ(text.find('\n'), text.size() - 1) << "one line";
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    ASSERT_TRUE(j.is_object()) << text;
    EXPECT_EQ(j["daemon"], "dglogd");
    EXPECT_EQ(j["writing"], true);
    EXPECT_EQ(j["error"], "");
    EXPECT_EQ(j["segment"], "/var/lib/dglogd/runs/x/3f2a9c01-000002.dglog");
    EXPECT_EQ(j["disk_free_bytes"], 5ull << 30);
    EXPECT_EQ(j["pps_locked"], true);
    EXPECT_EQ(j["clock_offset_ns"], 1'234'567'890'123'456'789);
    EXPECT_EQ(j["clock_drift_ppb"], -20'000.5);
    EXPECT_EQ(j["rate_interval_s"], 1.0);
    EXPECT_EQ(j["run_uuid"], "3f2a9c01-0000-4000-8000-000000000000");
    ASSERT_EQ(j["sources"].size(), 2u);
    EXPECT_EQ(j["sources"][0]["name"], "imu");
    EXPECT_EQ(j["sources"][0]["records"], 3690);    // live
    EXPECT_EQ(j["sources"][0]["rate_hz"], 2460.0);  // over the last sampled second
    EXPECT_EQ(j["sources"][0]["drops"], 2);
    EXPECT_EQ(j["sources"][1]["rate_hz"], 10.0);
    EXPECT_EQ(j["sources"][1]["checksum_errors"], 3);
    EXPECT_EQ(j["totals"]["drops"], 2);
    EXPECT_EQ(j["totals"]["ring_overflows"], 1);
    EXPECT_EQ(j["totals"]["reconnects"], 1);
  }
  EXPECT_EQ(renders.load(), 3);
  EXPECT_EQ((*server)->clients_served(), 3u);
  (*server)->Stop();
  EXPECT_NE(::access(path.c_str(), F_OK), 0) << "the socket file is removed on stop";
  EXPECT_EQ(Query(path).rfind("<connect failed", 0), 0u);
}

TEST(StatusSocket, RatesAreNullUntilTwoSamples) {
  StatusReport report;
  const auto none = nlohmann::json::parse(report.Render(MonoTime{0}, {}, Sources(5, 1)));
  EXPECT_TRUE(none["rate_interval_s"].is_null());
  EXPECT_TRUE(none["sources"][0]["rate_hz"].is_null());
  report.Sample(MonoTime{0}, Sources(0, 0));
  EXPECT_TRUE(
      nlohmann::json::parse(report.Render(MonoTime{0}, {}, Sources(5, 1)))["sources"][0]["rate_hz"]
          .is_null());
  report.Sample(MonoTime{2 * kNsPerSecond}, Sources(4920, 20));
  const auto two = nlohmann::json::parse(report.Render(MonoTime{0}, {}, Sources(5, 1)));
  EXPECT_EQ(two["sources"][0]["rate_hz"], 2460.0);
  EXPECT_EQ(two["rate_interval_s"], 2.0);
  // A source that appeared after the samples has no rate yet.
  std::vector<SourceSnapshot> more = Sources(5, 1);
  more.push_back({"can", 10, "can_frame", 7, 0, 0, 0, 0});
  const auto three = nlohmann::json::parse(report.Render(MonoTime{0}, {}, more));
  EXPECT_TRUE(three["sources"][2]["rate_hz"].is_null());
}

TEST(StatusSocket, AStaleSocketFileIsReplacedALiveOneAndOtherFilesAreNot) {
  TempDir dir("fw_status_stale");
  const std::string path = dir / "status.sock";
  {  // a socket file nobody listens on, as a killed dglogd leaves it
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);
  }
  auto a = StatusSocketServer::Start(path, [] { return std::string("{\"a\":1}"); });
  ASSERT_TRUE(a.ok()) << a.message();
  EXPECT_EQ(Query(path), "{\"a\":1}\n");

  auto b = StatusSocketServer::Start(path, [] { return std::string("{}"); });
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.message(), path + ": status socket in use (another dglogd running?)");
  EXPECT_EQ(Query(path), "{\"a\":1}\n") << "the first server is untouched";

  const std::string file = dir / "not-a-socket";
  std::ofstream(file) << "keep me";
  auto c = StatusSocketServer::Start(file, [] { return std::string("{}"); });
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.message(), file + ": exists and is not a socket; not replacing it");
  std::ifstream in(file);
  std::string kept;
  std::getline(in, kept);
  EXPECT_EQ(kept, "keep me");

  auto d = StatusSocketServer::Start(std::string(200, 'x'), [] { return std::string("{}"); });
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.message().find("longer than 107 bytes"), std::string::npos) << d.message();
}

TEST(StatusSocket, SurvivesClientsThatHangUpAndARenderThatThrows) {
  TempDir dir("fw_status_rude");
  const std::string path = dir / "status.sock";
  std::atomic<bool> fail{false};
  auto server = StatusSocketServer::Start(path, [&]() -> std::string {
    if (fail) throw std::runtime_error("boom");
    return std::string(100'000, ' ') + "{}";  // more than one socket buffer's worth
  });
  ASSERT_TRUE(server.ok()) << server.message();
  for (int i = 0; i < 5; ++i) {  // connect and hang up at once (the server may get EPIPE)
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);
  }
  EXPECT_EQ(Query(path).size(), 100'003u);  // the whole text and the newline
  fail = true;
  const auto j = nlohmann::json::parse(Query(path));
  EXPECT_EQ(j["error"], "status rendering failed: boom");
}

}  // namespace
}  // namespace dgkit::firmware
