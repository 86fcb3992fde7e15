// `dglogd --config` as systemd runs it, on a real pseudo-terminal: the u-blox emulator on the
// master side of a pty, the daemon process on the slave through TermiosStream, $NOTIFY_SOCKET and
// $WATCHDOG_USEC pointing at a datagram socket of the test. The daemon configures the receiver,
// says READY=1, pings the watchdog, answers its status socket with one JSON object, and on
// SIGTERM drains, closes the log (every frame the emulator sent before the stop is in it, in
// order) and says STOPPING=1. A bad config stops it with one line before any device is opened.
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_runner.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/hal/ublox_emulator.hpp"
#include "test_paths.hpp"

namespace dgkit {
namespace {

namespace fs = std::filesystem;

using testing::Dglogd;

int BindDatagram(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  timeval tv{0, 200'000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  return fd;
}

std::string Receive(int fd) {
  char buf[512];
  const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
  return n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
}

std::string QueryStatus(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  std::string out;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
    char buf[4096];
    for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) out.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return out;
}

TEST(DglogdRun, UnderSystemdOnARealSerialLine) {
  const fs::path dir = fs::temp_directory_path() / ("dgkit_dglogd_run_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The real u-blox 6 capture, in 512-byte chunks every 20 ms (about 25 kB/s at 115200 baud).
  const std::string capture_path = DGKIT_DATA_DIR + "/gnss/rtklib-ubx/ubx_20080526.ubx";
  if (!fs::exists(capture_path)) GTEST_SKIP() << "real data missing: " << capture_path;
  const std::string capture = testing::ReadWholeFile(capture_path);
  ASSERT_FALSE(capture.empty());
  std::vector<uint8_t> bytes(capture.begin(), capture.end());
  const hal::UbxRecording rec = hal::EvenlySpacedRecording(bytes, 512, MonoTime{0}, 20'000'000);
  const std::string link = (dir / "ttyGNSS").string();
  // Chunks start 1.5 s after the emulator: after the daemon's configuration.
  auto dev = hal::PtyUbloxDevice::Start(hal::UbloxEmulatorOptions::Ublox6(), link,
                                        hal::RecordingSource(rec), 1.0, 1'500'000'000);
  ASSERT_TRUE(dev.ok()) << dev.status().message();

  const std::string config = (dir / "dglogd.toml").string();
  std::ofstream(config) << "[logger]\noutput_dir = \"" << (dir / "runs").string()
                        << "\"\nstatus_socket = \"" << (dir / "status.sock").string()
                        << "\"\nmin_free_mb = 0\n\n[gnss]\nmodel = \"ublox6\"\ndevice = \"" << link
                        << "\"\nsource = 2\nbaud = 115200\ninitial_baud = 9600\nrate_hz = 1\n";
  const int notify = BindDatagram((dir / "notify").string());
  ASSERT_GE(notify, 0);

  const pid_t pid = fork();
  if (pid == 0) {
    setenv("NOTIFY_SOCKET", (dir / "notify").c_str(), 1);
    setenv("WATCHDOG_USEC", "400000", 1);
    freopen((dir / "stderr").c_str(), "w", stderr);
    // Through the cross build's emulator, if any (cli_runner.hpp TargetCommand).
    std::vector<std::string> command = testing::TargetCommand(Dglogd());
    command.insert(command.end(), {"--config", config});
    std::vector<char*> argv;
    for (auto& a : command) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  // What the daemon tells "systemd", collected as it comes.
  std::mutex mu;
  std::vector<std::string> told;
  std::atomic<bool> listening{true};
  std::thread listener([&] {
    while (listening.load()) {
      std::string m = Receive(notify);
      if (!m.empty()) {
        std::lock_guard<std::mutex> lock(mu);
        told.push_back(std::move(m));
      }
    }
  });
  // Whatever ends the test (an ASSERT returns early), the listener is joined and the daemon
  // reaped: a joinable std::thread destroyed would std::terminate and leave the daemon running.
  bool reaped = false;
  struct Cleanup {
    std::function<void()> f;
    ~Cleanup() { f(); }
  } cleanup{[&] {
    listening.store(false);
    if (listener.joinable()) listener.join();
    if (!reaped) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }};
  auto count = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(mu);
    return std::count_if(told.begin(), told.end(),
                         [&](const std::string& m) { return m.find(what) != std::string::npos; });
  };
  // READY=1 once configured and logging.
  for (int i = 0; i < 100 && count("READY=1") == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (count("READY=1") == 0) {
    FAIL() << "no READY=1: " << testing::ReadWholeFile((dir / "stderr").string());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  const std::string status = QueryStatus((dir / "status.sock").string());
  const auto js = nlohmann::json::parse(status, nullptr, false);
  ASSERT_FALSE(js.is_discarded()) << status;
  EXPECT_EQ(js.dump().find("\"writing\":true") != std::string::npos, true) << status;
  EXPECT_NE(status.find("gnss"), std::string::npos) << status;

  const uint64_t sent = (*dev)->counters().chunks_sent;  // before the stop request
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  reaped = true;
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0) << testing::ReadWholeFile((dir / "stderr").string());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  listening.store(false);
  listener.join();
  ::close(notify);
  EXPECT_EQ(count("STOPPING=1"), 1);
  // The watchdog was pinged (WatchdogSec = 0.4 s: every 0.1 s, over about 3 s of logging).
  EXPECT_GE(count("WATCHDOG=1"), 10);
  dev->reset();

  // The run directory holds a clean log whose frames are the capture's first frames, in order.
  std::vector<std::string> runs;
  for (const auto& e : fs::directory_iterator(dir / "runs")) runs.push_back(e.path().string());
  ASSERT_EQ(runs.size(), 1u);
  auto reader = log::LogReader::Open({runs[0]});
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  std::vector<std::vector<uint8_t>> logged;
  log::Record r;
  while (reader->Next(&r)) {
    if (r.type == log::RecordType::kGnssRaw)
      logged.emplace_back(r.payload.begin(), r.payload.end());
  }
  EXPECT_TRUE(reader->damage().empty());
  EXPECT_TRUE(reader->torn_tails().empty());
  std::vector<std::vector<uint8_t>> frames;
  ubx::Framer framer;
  framer.Push(bytes,
              [&](const ubx::Frame& f) { frames.emplace_back(f.bytes.begin(), f.bytes.end()); });
  ASSERT_GT(logged.size(), 20u) << "chunks sent: " << sent;
  ASSERT_LE(logged.size(), frames.size());
  for (size_t i = 0; i < logged.size(); ++i) ASSERT_EQ(logged[i], frames[i]) << "frame " << i;
  // Every frame of the chunks sent before the stop request was logged, but those of the last two
  // chunks (40 ms: still in the pty when the driver saw the stop).
  size_t complete = 0;
  const uint64_t sent_bytes = std::min<uint64_t>((sent > 2 ? sent - 2 : 0) * 512, bytes.size());
  ubx::Framer upto;
  upto.Push({bytes.data(), sent_bytes}, [&](const ubx::Frame&) { ++complete; });
  EXPECT_GE(logged.size(), complete) << "sent " << sent << " chunks";
  fs::remove_all(dir);
}

TEST(DglogdRun, BadConfigIsOneLineAndExit1BeforeAnyDevice) {
  const fs::path dir = fs::temp_directory_path() / ("dgkit_dglogd_bad_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string config = (dir / "bad.toml").string();
  std::ofstream(config) << "[logger]\noutput_dir = \"/tmp/x\"\nsync_interval = 200\n";
  auto r = testing::RunCommand(Dglogd(), {"--config", config});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "dglogd: " + config + ":3:1: key 'logger.sync_interval': unknown key\n");
  std::ofstream(config) << "[logger]\noutput_dir = \"/tmp/x\"\n[gnss]\nmodel = \"ublox6\"\n"
                           "source = 2\ndevice = \"usb:1546:zz\"\n";
  r = testing::RunCommand(Dglogd(), {"--config", config});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "dglogd: " + config +
                       ":6:10: key 'gnss.device': 'usb:1546:zz' is not "
                       "usb:VVVV[:PPPP|*[:SERIAL]] (hexadecimal USB ids)\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dgkit
