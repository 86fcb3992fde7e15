// Issue 4, must-show 3: faults of the logger process, on `dglogd --replay` of dgsim's smoke
// output. kill -9 at 100 random moments of a paced replay: every segment reads back, the records
// are exactly the first records of an undisturbed replay, and what is lost is bounded by the sync
// interval (200 ms of capture time). SIGTERM loses nothing: each source's records are its first
// records in the undisturbed replay. A file size limit (a full disk for
// the writer): writing stops with an error, the process stays up to the end of the replay, and the
// files written so far read back.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include "cli_runner.hpp"
#include "dgkit/common/log_reader.hpp"

namespace dgkit {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

using testing::Dglogd;
using testing::Dgsim;

std::string Root() {
  static const std::string root = [] {
    const fs::path p = fs::temp_directory_path() / ("dgkit_faults_" + std::to_string(getpid()));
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
  bool operator==(const Rec&) const = default;
};

struct ReadBack {
  std::vector<Rec> data;  // every record except status records
  int64_t start_wall_ns = 0;
  int64_t start_mono_ns = 0;
  size_t damage = 0, torn_tails = 0, segments = 0;
  std::string error;
  std::optional<log::StatusRecord> last_status;
};

ReadBack Read(const std::string& dir) {
  ReadBack rb;
  auto r = log::LogReader::Open({dir});
  if (!r.ok()) {
    rb.error = r.status().message();
    return rb;
  }
  rb.start_wall_ns = r->header().start_wall_ns;
  rb.start_mono_ns = r->header().start_mono.ns;
  rb.segments = r->segments().size();
  log::Record rec;
  while (r->Next(&rec)) {
    if (rec.type == log::RecordType::kStatus) {
      rb.last_status = *log::StatusRecord::Decode(rec.payload);
      continue;
    }
    rb.data.push_back({rec.type, rec.source, rec.capture.ns,
                       std::vector<uint8_t>(rec.payload.begin(), rec.payload.end())});
  }
  rb.damage = r->damage().size();
  rb.torn_tails = r->torn_tails().size();
  return rb;
}

pid_t Spawn(const std::vector<std::string>& args, rlim_t fsize_limit = RLIM_INFINITY) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (fsize_limit != RLIM_INFINITY) {
      rlimit rl{fsize_limit, fsize_limit};
      setrlimit(RLIMIT_FSIZE, &rl);
    }
    freopen("/dev/null", "w", stdout);
    freopen((Root() + "/child-stderr-" + std::to_string(getpid())).c_str(), "w", stderr);
    // The program through the cross build's emulator, if any (cli_runner.hpp TargetCommand).
    std::vector<std::string> command = testing::TargetCommand(args[0]);
    command.insert(command.end(), args.begin() + 1, args.end());
    std::vector<char*> argv;
    for (const auto& a : command) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Whether the log directory has a segment yet.
bool HasSegment(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".dglog") return true;
  }
  return false;
}

// Waits (up to 60 s) until the replay of `pid` has begun: its progress file holds a virtual time
// and its log has a segment. False when the daemon ended first or the time ran out.
bool WaitForReplayStart(pid_t pid, const std::string& out, const std::string& progress) {
  for (int i = 0; i < 6000; ++i) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    int64_t progress_ns = 0;
    {
      std::ifstream pf(progress, std::ios::binary);
      pf.read(reinterpret_cast<char*>(&progress_ns), sizeof progress_ns);
    }
    if (progress_ns != 0 && HasSegment(out)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

class Faults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim_ = new std::string(Root() + "/sim");
    if (Dgsim().empty())
      GTEST_SKIP() << "no dgsim: set DGKIT_DGSIM_EXECUTABLE (payload-only build)";
    auto r = RunCommand(Dgsim(), {"--preset", "smoke", "--seed", "3", "--out", *sim_});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string ref = Root() + "/reference";
    auto p = RunCommand(Dglogd(), {"--replay", *sim_, "--out", ref});
    ASSERT_EQ(p.exit_code, 0) << p.err;
    reference_ = new ReadBack(Read(ref));
    ASSERT_GT(reference_->data.size(), 10'000u);
  }
  static void TearDownTestSuite() {
    fs::remove_all(Root());
    delete sim_;
    delete reference_;
  }
  static std::string* sim_;
  static ReadBack* reference_;
};
std::string* Faults::sim_ = nullptr;
ReadBack* Faults::reference_ = nullptr;

// The records of `got` are the first records of the reference, exactly.
void ExpectPrefix(const ReadBack& got, const ReadBack& ref, const std::string& what) {
  ASSERT_LE(got.data.size(), ref.data.size()) << what;
  for (size_t i = 0; i < got.data.size(); ++i) {
    ASSERT_TRUE(got.data[i] == ref.data[i])
        << what << ": record " << i << " of " << got.data.size() << " differs: type "
        << static_cast<int>(got.data[i].type) << " source " << int{got.data[i].source}
        << " capture " << got.data[i].capture << " size " << got.data[i].payload.size()
        << " vs type " << static_cast<int>(ref.data[i].type) << " source "
        << int{ref.data[i].source} << " capture " << ref.data[i].capture << " size "
        << ref.data[i].payload.size();
  }
}

// After a stop (SIGTERM), each source's records are the first records of that source in the
// reference, exactly; the log is in capture order; and up to the earliest last record of any
// source the log is the reference itself. The sources stop at their own moments: a driver blocked
// in a read until after the stop request still emits what it captured, and the drain writes it
// (nothing captured is dropped), so the whole log need not be one prefix of the reference.
void ExpectStoppedConsistently(const ReadBack& got, const ReadBack& ref, const std::string& what) {
  using Stream = std::pair<int, int>;  // record type, source
  auto key = [](const Rec& r) { return Stream{static_cast<int>(r.type), r.source}; };
  std::map<Stream, std::vector<const Rec*>> got_by, ref_by;
  for (const Rec& r : got.data) got_by[key(r)].push_back(&r);
  for (const Rec& r : ref.data) ref_by[key(r)].push_back(&r);
  for (const auto& [k, recs] : got_by) {
    const auto& rr = ref_by[k];
    ASSERT_LE(recs.size(), rr.size()) << what << ": stream " << k.first << "/" << k.second;
    for (size_t i = 0; i < recs.size(); ++i)
      ASSERT_TRUE(*recs[i] == *rr[i])
          << what << ": record " << i << " of stream " << k.first << "/" << k.second << " differs";
  }
  if (got.data.empty()) return;
  // The cut: the earliest last record over the streams that had begun before the log ends (a
  // stream with none in the log puts it before everything).
  int64_t cut = INT64_MAX;
  for (const auto& [k, rr] : ref_by) {
    if (rr.front()->capture > got.data.back().capture) continue;
    const auto it = got_by.find(k);
    cut = std::min(cut, it == got_by.end() ? INT64_MIN : it->second.back()->capture);
  }
  for (size_t i = 1; i < got.data.size(); ++i)
    ASSERT_LE(got.data[i - 1].capture, got.data[i].capture) << what << ": out of order at " << i;
  size_t n = 0;
  while (n < ref.data.size() && ref.data[n].capture <= cut) ++n;
  ASSERT_GE(got.data.size(), n) << what;
  for (size_t i = 0; i < n; ++i)
    ASSERT_TRUE(got.data[i] == ref.data[i]) << what << ": record " << i << " (before the cut)";
}

TEST_F(Faults, KillMinus9At100RandomMomentsLosesAtMostTheSyncInterval) {
  std::mt19937_64 rng(20261214);
  std::uniform_int_distribution<int> delay_ms(150, 900);
  int64_t worst_loss_ns = 0;
  int not_started = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const std::string out =
        Root() + "/kill-" + std::to_string(trial) + "-" + std::to_string(not_started);
    // Paced at 10x: 200 ms of capture time is 20 ms of wall time.
    const std::string progress = out + ".progress";
    const pid_t pid =
        Spawn({Dglogd(), "--replay", *sim_, "--out", out, "--speed", "10", "--progress", progress});
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    // Freeze the process, read how far virtual time had come, then kill it.
    ASSERT_EQ(kill(pid, SIGSTOP), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, WUNTRACED), pid);
    int64_t progress_ns = 0;
    {
      std::ifstream pf(progress, std::ios::binary);
      pf.read(reinterpret_cast<char*>(&progress_ns), sizeof progress_ns);
    }
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "trial " << trial << " ended before the kill";
    // On a loaded machine (or under a sanitizer) the kill can come before the daemon has begun
    // the replay: no progress yet, or no segment opened (the pacer writes its first progress
    // before the writer opens the log, and no driver captures before that). Nothing was
    // captured, so nothing can have been lost. Such a trial is drawn again, a bounded number of
    // times, so that 100 kills land in a running replay.
    if (progress_ns == 0 || !HasSegment(out)) {
      ASSERT_LT(++not_started, 100) << "the daemon did not start its replay within 900 ms";
      --trial;
      continue;
    }
    const ReadBack got = Read(out);
    ASSERT_TRUE(got.error.empty()) << "trial " << trial << ": " << got.error;
    EXPECT_EQ(got.damage, 0u) << "trial " << trial;
    EXPECT_LE(got.torn_tails, 1u) << "trial " << trial;
    ExpectPrefix(got, *reference_, "trial " + std::to_string(trial));
    // Virtual time at the kill lies in [progress, progress + 10 ms] (dglogd's pacer).
    const int64_t reached = progress_ns + 10'000'000;
    // Lost: from the first record of the reference that is not in the log up to the kill.
    const int64_t first_missing = got.data.size() < reference_->data.size()
                                      ? reference_->data[got.data.size()].capture
                                      : reached;
    const int64_t loss = std::max<int64_t>(0, reached - first_missing);
    worst_loss_ns = std::max(worst_loss_ns, loss);
    // The sync interval (200 ms: the buffer is written out when a record is that much newer
    // than the last write), + the writer's 2 ms idle (records still in the rings) + the 10 ms
    // uncertainty of `reached`.
    EXPECT_LE(loss, 212'000'000) << "trial " << trial << ": lost " << loss / 1e6 << " ms";
    fs::remove_all(out);
    fs::remove(progress);
  }
  RecordProperty("worst_loss_ms", std::to_string(worst_loss_ns / 1'000'000));
  std::printf(
      "worst loss over 100 kills: %.1f ms of capture time (%d kills before the replay began, drawn "
      "again)\n",
      worst_loss_ns / 1e6, not_started);
}

TEST_F(Faults, SigtermDrainsEveryRingAndClosesCleanly) {
  for (int trial = 0; trial < 5; ++trial) {
    const std::string out = Root() + "/term-" + std::to_string(trial);
    const std::string progress = out + ".progress";
    const pid_t pid =
        Spawn({Dglogd(), "--replay", *sim_, "--out", out, "--speed", "10", "--progress", progress});
    // The stop comes 100-500 ms into the replay, counted from its start (the input loads first:
    // several times slower under a sanitizer or at load), not from the spawn.
    ASSERT_TRUE(WaitForReplayStart(pid, out, progress)) << "trial " << trial;
    std::this_thread::sleep_for(std::chrono::milliseconds(100 + 100 * trial));
    ASSERT_EQ(kill(pid, SIGTERM), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    const ReadBack got = Read(out);
    ASSERT_TRUE(got.error.empty()) << got.error;
    EXPECT_EQ(got.damage, 0u);
    EXPECT_EQ(got.torn_tails, 0u) << "closed cleanly";
    ExpectStoppedConsistently(got, *reference_, "SIGTERM trial " + std::to_string(trial));
    EXPECT_LT(got.data.size(), reference_->data.size()) << "stopped early";
    // Every record a driver emitted was written: the last status counts as many per source as
    // the log holds, and none was dropped or overflowed.
    ASSERT_TRUE(got.last_status.has_value());
    for (const auto& s : got.last_status->sources) {
      const auto n = std::count_if(got.data.begin(), got.data.end(),
                                   [&](const Rec& r) { return r.source == s.source; });
      EXPECT_EQ(s.records, static_cast<uint64_t>(n)) << "source " << s.source;
      EXPECT_EQ(s.drops, 0u);
      EXPECT_EQ(s.ring_overflows, 0u);
    }
    fs::remove_all(out);
    fs::remove(progress);
  }
}

TEST_F(Faults, FullDiskStopsWritingKeepsTheProcessUpAndTheFilesValid) {
  const std::string out = Root() + "/full";
  const pid_t pid = Spawn({Dglogd(), "--replay", *sim_, "--out", out}, 400'000);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "no SIGXFSZ: the process must not be killed by the limit";
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = testing::ReadWholeFile(Root() + "/child-stderr-" + std::to_string(pid));
  EXPECT_NE(err.find("dglogd: writing stopped: "), std::string::npos) << err;
  EXPECT_NE(err.find("records not written"), std::string::npos) << err;
  // It ran to the end of the replay (it stayed up): the whole flight was replayed.
  EXPECT_NE(err.find("dglogd: replayed "), std::string::npos) << err;
  const ReadBack got = Read(out);
  ASSERT_TRUE(got.error.empty()) << got.error;
  EXPECT_EQ(got.damage, 0u);
  EXPECT_GT(got.data.size(), 1000u);
  ExpectPrefix(got, *reference_, "full disk");
  EXPECT_LT(got.data.size(), reference_->data.size());
}

}  // namespace
}  // namespace dgkit
