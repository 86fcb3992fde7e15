// Issue 14 (soak): `dglogd --replay --faults FILE` on dgsim's smoke flight. Every fault of the
// schedule shows in the log (notes, clock_sync flags, status counters, the header's metadata), and
// nothing is lost outside the faults' windows: the records are those of an undisturbed replay of
// the same input, except the u-blox frames inside the unplug window (and the reconfiguration after
// it) and the PPS edges of the loss window. Also the schedule file's bad input, and SIGHUP.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/firmware/replay_faults.hpp"

namespace dgkit {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

using testing::Dglogd;
using testing::Dgsim;

std::string Root() {
  static const std::string root = [] {
    const fs::path p =
        fs::temp_directory_path() / ("dgkit_replay_faults_" + std::to_string(getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p.string();
  }();
  return root;
}

struct Rec {
  log::RecordType type;
  uint16_t source;
  int64_t capture;
  std::vector<uint8_t> payload;
  auto operator<=>(const Rec&) const = default;
};

struct ReadBack {
  std::vector<Rec> data;  // data records (sources != 0)
  std::vector<std::string> notes;
  std::vector<nlohmann::json> clock_sync;
  std::optional<log::StatusRecord> last_status;
  nlohmann::json metadata;
  int64_t start_mono_ns = 0;
};

ReadBack Read(const std::string& dir) {
  ReadBack rb;
  auto r = log::LogReader::Open({dir});
  EXPECT_TRUE(r.ok()) << r.status().message();
  if (!r.ok()) return rb;
  rb.metadata = nlohmann::json::parse(r->header().metadata_json);
  log::Record rec;
  while (r->Next(&rec)) {
    if (rec.type == log::RecordType::kStatus) {
      rb.last_status = *log::StatusRecord::Decode(rec.payload);
    } else if (rec.type == log::RecordType::kNote) {
      rb.notes.emplace_back(rec.payload.begin(), rec.payload.end());
    } else if (rec.type == log::RecordType::kClockSync) {
      auto c = log::ClockSync::Decode(rec.payload);
      if (c.ok()) rb.clock_sync.push_back({{"flags", c->flags}, {"capture", rec.capture.ns}});
    } else if (rec.source != log::kLoggerSource) {
      rb.data.push_back({rec.type, rec.source, rec.capture.ns,
                         std::vector<uint8_t>(rec.payload.begin(), rec.payload.end())});
    }
  }
  EXPECT_TRUE(r->damage().empty());
  return rb;
}

bool AnyNoteHas(const ReadBack& rb, const std::string& s) {
  for (const auto& n : rb.notes) {
    if (n.find(s) != std::string::npos) return true;
  }
  return false;
}

class ReplayFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim_ = new std::string(Root() + "/sim");
    if (Dgsim().empty())
      GTEST_SKIP() << "no dgsim: set DGKIT_DGSIM_EXECUTABLE (payload-only build)";
    auto r = RunCommand(Dgsim(), {"--preset", "smoke", "--seed", "5", "--out", *sim_});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto p = RunCommand(Dglogd(), {"--replay", *sim_, "--out", Root() + "/reference"});
    ASSERT_EQ(p.exit_code, 0) << p.err;
    reference_ = new ReadBack(Read(Root() + "/reference"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(Root());
    delete sim_;
    delete reference_;
  }
  static std::string Write(const std::string& name, const std::string& text) {
    const std::string path = Root() + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  static std::string* sim_;
  static ReadBack* reference_;
};
std::string* ReplayFaults::sim_ = nullptr;
ReadBack* ReplayFaults::reference_ = nullptr;

TEST_F(ReplayFaults, EveryFaultIsInTheLogAndNothingIsLostOutsideTheirWindows) {
  const std::string faults = Write("faults.toml", R"(# a schedule
[[fault]]
kind = "gnss_unplug"
at_s = 20.0
duration_s = 5.0

[[fault]]
kind = "gnss_garbage"
at_s = 40.0
bytes = 4096
seed = 7

[[fault]]
kind = "pps_lost"
at_s = 50.0
duration_s = 30.0

[[fault]]
kind = "disk_low"
at_s = 90.0
duration_s = 10.0
free_mb = 300

[[fault]]
kind = "gnss_unplug"
at_s = 110.0
duration_s = 3.0
)");
  auto p =
      RunCommand(Dglogd(), {"--replay", *sim_, "--out", Root() + "/faulted", "--faults", faults});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const ReadBack got = Read(Root() + "/faulted");

  // The schedule is in the header, with the absolute windows.
  const nlohmann::json& f = got.metadata["replay"]["faults"];
  ASSERT_EQ(f.size(), 5u);
  const int64_t unplug_from = f[0]["from_mono_ns"], unplug_to = f[0]["to_mono_ns"];
  const int64_t pps_from = f[2]["from_mono_ns"], pps_to = f[2]["to_mono_ns"];
  EXPECT_EQ(unplug_to - unplug_from, 5'000'000'000);
  EXPECT_EQ(f[2]["pps_edges_removed"], 30u);  // 1 Hz PPS, rising edges

  // Each fault is visible: notes, the reconnect counter, the clock's holdover flag.
  EXPECT_TRUE(AnyNoteHas(got, "device lost"));
  EXPECT_TRUE(AnyNoteHas(got, "reconnected after a gap of 5.000 s"));
  EXPECT_TRUE(AnyNoteHas(got, "reconnected after a gap of 3.000 s"));  // the second unplug
  EXPECT_TRUE(AnyNoteHas(got, "4096 bytes outside UBX frames"));
  EXPECT_TRUE(AnyNoteHas(got, "disk nearly full: 300 MiB free"));
  EXPECT_TRUE(AnyNoteHas(got, "disk space back to"));
  EXPECT_FALSE(AnyNoteHas(got, "sequence gap"));  // a PPS loss is not a loss of edges
  ASSERT_TRUE(got.last_status.has_value());
  uint32_t reconnects = 0;
  for (const auto& s : got.last_status->sources) reconnects += s.reconnects;
  EXPECT_EQ(reconnects, 2u);
  bool holdover = false;
  for (const auto& c : got.clock_sync) {
    const int64_t t = c["capture"];
    if (t >= pps_from && t < pps_to && (c["flags"].get<uint32_t>() & log::kClockPpsLost)) {
      holdover = true;
    }
  }
  EXPECT_TRUE(holdover);

  // Nothing lost outside the windows. The u-blox stream is re-configured after the reconnect
  // (at most 1 s of answers), so its window is [unplug_from, unplug_to + 1 s).
  const int64_t unplug2_from = f[4]["from_mono_ns"], unplug2_to = f[4]["to_mono_ns"];
  const auto outside = [&](const Rec& r) {
    if (r.type == log::RecordType::kGnssRaw) {
      return (r.capture < unplug_from || r.capture >= unplug_to + 1'000'000'000) &&
             (r.capture < unplug2_from || r.capture >= unplug2_to + 1'000'000'000);
    }
    if (r.type == log::RecordType::kGpioEvent && r.source == 3) {  // the PPS line
      return r.capture < pps_from || r.capture >= pps_to;
    }
    return true;
  };
  // PPS edges after the loss window carry per-line sequence numbers lower by the edges removed
  // (the line had no edges, as on a kernel): they are compared by time and edge.
  const auto key = [](Rec r) {
    if (r.type == log::RecordType::kGpioEvent && r.source == 3) {
      auto g = log::GpioEvent::Decode(r.payload);
      EXPECT_TRUE(g.ok());
      g->line_seqno = 0;
      r.payload = g->Encode();
    }
    return r;
  };
  std::multiset<Rec> want, have;
  for (const Rec& r : reference_->data) {
    if (outside(r)) want.insert(key(r));
  }
  for (const Rec& r : got.data) {
    if (outside(r)) have.insert(key(r));
  }
  size_t missing = 0;
  for (const Rec& r : want) {
    if (have.count(r) == 0) {
      if (++missing <= 8) {
        ADD_FAILURE() << "missing: type " << static_cast<int>(r.type) << " source " << r.source
                      << " at " << (r.capture - unplug_from) * 1e-9 << " s after the unplug, "
                      << r.payload.size() << " bytes";
      }
    }
  }
  EXPECT_EQ(missing, 0u) << "records of the undisturbed replay missing outside the windows";
  EXPECT_GT(want.size(), 25'000u);
  // The garbage burst sits between frames: every u-blox frame outside the unplug window is there
  // (the count of the IMU and the trigger lines is the same, asserted above).
}

TEST_F(ReplayFaults, SighupIsNotedAndLoggingGoesOn) {
  const std::string out = Root() + "/hup";
  const pid_t pid = fork();
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    // Through the cross build's emulator, if any (cli_runner.hpp TargetCommand).
    std::vector<std::string> command = testing::TargetCommand(Dglogd());
    for (const char* a : {"--replay", sim_->c_str(), "--out", out.c_str(), "--speed", "40"})
      command.emplace_back(a);
    std::vector<char*> argv;
    for (auto& a : command) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  // The replay of 142 s at 40x takes ~3.5 s; two hang-ups inside it.
  usleep(1'200'000);
  ASSERT_EQ(kill(pid, SIGHUP), 0);
  usleep(600'000);
  ASSERT_EQ(kill(pid, SIGHUP), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "dglogd was killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const ReadBack got = Read(out);
  size_t hups = 0;
  for (const auto& n : got.notes) hups += n.rfind("SIGHUP:", 0) == 0;
  EXPECT_EQ(hups, 2u);
  EXPECT_EQ(got.data.size(), reference_->data.size());  // nothing lost
}

TEST_F(ReplayFaults, BadSchedulesAreRefusedWithFileAndLine) {
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"[[fault]]\nkind = \"meteor\"\nat_s = 1\n",
       ":1: key 'kind': 'meteor' is not one of gnss_unplug, gnss_garbage, pps_lost, disk_low"},
      {"[[fault]]\nkind = \"pps_lost\"\nat_s = 1\n", ":1: key 'duration_s' is missing"},
      {"[[fault]]\nkind = \"gnss_garbage\"\nat_s = 1\nbytes = 10\nduration_s = 3\n",
       ":5:14: key 'duration_s' is not a key of a gnss_garbage fault"},
      {"[[fault]]\nkind = \"disk_low\"\nat_s = -4\nduration_s = 1\nfree_mb = 1\n",
       ":3:8: key 'at_s': must be a number in ["},
      {"faults = 3\n", ":1:10: unknown key 'faults' (expected [[fault]] tables)"},
      {"[[fault]\n", ":1:"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string path = Write("bad" + std::to_string(k++) + ".toml", c.text);
    auto p =
        RunCommand(Dglogd(), {"--replay", *sim_, "--out", Root() + "/never", "--faults", path});
    EXPECT_EQ(p.exit_code, 1) << c.text;
    EXPECT_NE(p.err.find("dglogd: " + path + c.message), std::string::npos) << p.err;
    EXPECT_EQ(std::count(p.err.begin(), p.err.end(), '\n'), 1) << p.err;
    EXPECT_FALSE(fs::exists(Root() + "/never"));
  }
}

TEST(GarbageBytes, AreDeterministicAndSpreadOverAllByteValues) {
  const auto a = firmware::GarbageBytes(65536, 7), b = firmware::GarbageBytes(65536, 7);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, firmware::GarbageBytes(65536, 8));
  std::array<int, 256> hist{};
  for (uint8_t x : a) ++hist[x];
  for (int h : hist) {
    EXPECT_GT(h, 256 - 5 * 16);  // mean 256, σ 16
    EXPECT_LT(h, 256 + 5 * 16);
  }
}

}  // namespace
}  // namespace dgkit
