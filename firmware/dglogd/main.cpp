// dglogd: the onboard logger daemon (docs/dglogd.md).
//   dglogd --config FILE                                   log from the real devices
//   dglogd --replay DGSIM_DIR|LOG_DIR --out LOG_DIR [--speed max|N]   simulated HAL
//   dglogd --check-config FILE                             validate, touch no device
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <thread>

#include "dgkit/firmware/config.hpp"
#include "dgkit/firmware/devices.hpp"
#include "dgkit/firmware/replay.hpp"
#include "dgkit/firmware/replay_faults.hpp"
#include "dgkit/firmware/run.hpp"
#include "dgkit/firmware/sd_notify.hpp"
#include "dgkit/firmware/status_socket.hpp"
#include "dgkit/hal/real.hpp"
#include "dgkit/hal/sim.hpp"

namespace {

namespace fw = dgkit::firmware;

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitUsage = 2;

void Usage(FILE* to) {
  std::fputs(
      "usage: dglogd --config FILE          log from the devices the configuration names\n"
      "       dglogd --replay DIR --out LOG_DIR [--speed max|N [--progress FILE]] [--faults FILE]\n"
      "                                     replay a dgsim output or a log on the simulated HAL\n"
      "                                     (--faults: device faults on a schedule, "
      "docs/dglogd.md)\n"
      "       dglogd --check-config FILE    validate a configuration without touching devices\n"
      "       dglogd --version\n",
      to);
}

std::atomic<bool> g_stop{false};
std::atomic<uint32_t> g_hups{0};

// SIGTERM/SIGINT/SIGHUP are blocked in every thread and taken by this one. SIGTERM and SIGINT set
// the stop flag; SIGHUP (whose default action would kill the daemon) is counted, and the writer
// notes each one in the log: dglogd does not reload its configuration (docs/dglogd.md, "Signals").
void StartSignalThread() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    for (;;) {
      int sig = 0;
      if (sigwait(&set, &sig) != 0) continue;
      if (sig == SIGHUP) {
        g_hups.fetch_add(1, std::memory_order_acq_rel);
        continue;
      }
      g_stop.store(true, std::memory_order_release);
      return;
    }
  }).detach();
}

fw::PipelineOptions PipelineFromConfig(const fw::DaemonConfig& c, const std::string& run_dir) {
  fw::PipelineOptions o;
  o.writer.directory = run_dir;
  o.writer.sync_interval_ns = c.logger.sync_interval_ms * 1'000'000;
  o.writer.max_segment_bytes = static_cast<uint64_t>(c.logger.segment_max_mb) << 20;
  o.writer.max_segment_duration_ns = c.logger.segment_max_s * 1'000'000'000;
  o.min_free_bytes = static_cast<uint64_t>(c.logger.min_free_mb) << 20;
  o.warn_free_bytes = static_cast<uint64_t>(c.logger.warn_free_mb) << 20;
  o.hup_count = &g_hups;
  for (const fw::GpioConfig& g : c.gpio) {
    if (g.role == fw::GpioRole::kPps) o.pps_source = g.source;
  }
  if (c.gnss) o.gnss_source = c.gnss->source;
  return o;
}

nlohmann::json BaseMetadata(const fw::DaemonConfig& c) {
  nlohmann::json m;
  m["host"] = c.logger.host;
  m["firmware"] = std::string("dglogd ") + DGKIT_VERSION;
  m["config_path"] = c.path;
  m["config"] = nlohmann::json::parse(c.resolved_json);
  return m;
}

std::string RunDirectoryName() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "run-%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

int Finish(const dgkit::Result<fw::RunResult>& r, const char* what) {
  if (!r.ok()) {
    std::fprintf(stderr, "dglogd: %s\n", r.status().message().c_str());
    return kExitBadInput;
  }
  const fw::PipelineStatus& s = r->status;
  std::fprintf(stderr, "dglogd: %s: %llu records, %llu bytes into %s\n", what,
               static_cast<unsigned long long>(s.records_written),
               static_cast<unsigned long long>(s.bytes_written), r->run_directory.c_str());
  if (!r->writer.ok()) {
    std::fprintf(stderr, "dglogd: writing stopped: %s (%llu records not written)\n",
                 r->writer.message().c_str(),
                 static_cast<unsigned long long>(s.records_dropped_after_stop));
    return kExitBadInput;
  }
  return kExitOk;
}

int RunConfig(const std::string& path) {
  StartSignalThread();  // first: a SIGHUP while the config loads must not kill the daemon
  auto config = fw::LoadConfig(path);
  if (!config.ok()) {
    std::fprintf(stderr, "dglogd: %s\n", config.message().c_str());
    return kExitBadInput;
  }
  auto devices = fw::OpenRealDevices(*config);
  if (!devices.ok()) {
    std::fprintf(stderr, "dglogd: %s\n", devices.status().message().c_str());
    return kExitBadInput;
  }
  auto drivers = fw::BuildDrivers(*config, *devices);
  if (!drivers.ok()) {
    std::fprintf(stderr, "dglogd: %s\n", drivers.status().message().c_str());
    return kExitBadInput;
  }
  std::error_code ec;
  std::filesystem::create_directories(config->logger.output_dir, ec);
  if (ec) {
    std::fprintf(stderr, "dglogd: %s: cannot create the output directory: %s\n",
                 config->logger.output_dir.c_str(), ec.message().c_str());
    return kExitBadInput;
  }
  auto notifier = fw::SdNotifier::FromEnvironment();
  if (!notifier.ok()) {
    std::fprintf(stderr, "dglogd: %s\n", notifier.status().message().c_str());
    return kExitBadInput;
  }
  dgkit::hal::MonotonicClock clock;
  fw::LoggerRun run;
  std::vector<std::pair<std::string, std::string>> names;  // per driver: name, record type
  for (const auto& d : *drivers) {
    names.emplace_back(d->name(), dgkit::log::RecordTypeName(d->record_type()));
  }
  run.drivers = std::move(*drivers);
  run.pipeline = PipelineFromConfig(*config, config->logger.output_dir + "/" + RunDirectoryName());
  run.metadata = BaseMetadata(*config);

  // Once running: the status socket, READY=1, and the watchdog pinged while the writer loops.
  std::unique_ptr<fw::StatusSocketServer> status_server;
  fw::StatusReport report;
  std::thread watchdog;
  std::atomic<bool> watchdog_stop{false};
  auto on_started = [&](fw::Pipeline& p, const std::vector<fw::Channel*>& channels) {
    auto snapshot = [channels, &names] {
      std::vector<fw::SourceSnapshot> v;
      for (size_t i = 0; i < channels.size(); ++i) {
        v.push_back(fw::SnapshotOf(names[i].first, channels[i]->source(), names[i].second,
                                   channels[i]->stats()));
      }
      return v;
    };
    if (!config->logger.status_socket.empty()) {
      auto server = fw::StatusSocketServer::Start(
          config->logger.status_socket, [&p, &clock, &report, snapshot, &config] {
            const dgkit::MonoTime now = clock.Now();
            const std::vector<fw::SourceSnapshot> sources = snapshot();
            report.Sample(now, sources);
            return report.Render(
                now, p.status(), sources,
                {{"config_path", config->path}, {"run_directory", p.run_directory()}});
          });
      if (server.ok()) {
        status_server = std::move(*server);
      } else {
        // Logging matters more than the socket: say so on stderr and in the log, go on.
        std::fprintf(stderr, "dglogd: status socket: %s\n", server.status().message().c_str());
        p.Note(clock.Now(), "status socket: " + server.status().message());
      }
    }
    (void)notifier->Ready("logging into " + p.run_directory());
    if (const auto period = notifier->watchdog_ns()) {
      watchdog = std::thread([&p, &clock, &notifier, &watchdog_stop, period = *period] {
        while (!watchdog_stop.load()) {
          // Ping only while the writer thread is alive (it updates its heartbeat every pass).
          if (clock.Now() - p.status().heartbeat < period / 2) (void)notifier->Watchdog();
          std::this_thread::sleep_for(std::chrono::nanoseconds(period / 4));
        }
      });
    }
  };
  auto result = fw::RunLogger(std::move(run), &clock, g_stop, on_started);
  (void)notifier->Stopping();
  watchdog_stop.store(true);
  if (watchdog.joinable()) watchdog.join();
  status_server.reset();
  return Finish(result, "stopped");
}

int RunReplay(const std::string& in_dir, const std::string& out_dir, double speed,
              const std::string& progress_path, const std::string& faults_path) {
  const auto wall0 = std::chrono::steady_clock::now();
  StartSignalThread();  // first: a SIGHUP while the input loads must not kill the replay
  std::vector<fw::ReplayFault> faults;
  if (!faults_path.empty()) {
    auto f = fw::LoadReplayFaults(faults_path);
    if (!f.ok()) {
      std::fprintf(stderr, "dglogd: %s\n", f.status().message().c_str());
      return kExitBadInput;
    }
    faults = std::move(*f);
  }
  auto input = fw::LoadReplayInput(in_dir);
  if (!input.ok()) {
    std::fprintf(stderr, "dglogd: %s\n", input.status().message().c_str());
    return kExitBadInput;
  }
  const dgkit::MonoTime fault_origin = fw::ReplayFaultOrigin(*input);
  const std::vector<uint64_t> pps_removed = fw::ApplyInputFaults(faults, &*input);
  const fw::DaemonConfig config = fw::ReplayConfig(*input, out_dir);
  dgkit::hal::VirtualClock clock(input->start);
  const dgkit::MonoTime start = input->start, end = input->end;
  auto devices = fw::MakeReplayDevices(*input, &clock, config);
  if (!devices.ok()) {
    std::fprintf(stderr, "dglogd: %s\n", devices.status().message().c_str());
    return kExitBadInput;
  }
  // Faults on the simulated devices (docs/dglogd.md, "Replay faults").
  nlohmann::json fault_meta = nlohmann::json::array();
  struct DiskLow {
    int64_t from_ns, to_ns;
    uint64_t free_bytes;
  };
  std::vector<DiskLow> disk_low;  // each window with its own free space
  auto* gnss = dynamic_cast<dgkit::hal::SimByteStream*>(devices->gnss);
  for (size_t i = 0; i < faults.size(); ++i) {
    const fw::ReplayFault& f = faults[i];
    const bool on_gnss = f.kind == fw::ReplayFault::Kind::kGnssUnplug ||
                         f.kind == fw::ReplayFault::Kind::kGnssGarbage;
    if (on_gnss && gnss == nullptr) {
      std::fprintf(stderr, "dglogd: %s:%d: %s: the input has no u-blox stream\n",
                   faults_path.c_str(), f.line, fw::ReplayFaultName(f.kind));
      return kExitBadInput;
    }
    nlohmann::json j = {{"kind", fw::ReplayFaultName(f.kind)},
                        {"from_mono_ns", f.from(fault_origin).ns}};
    switch (f.kind) {
      case fw::ReplayFault::Kind::kGnssUnplug:
        gnss->Unplug(f.from(fault_origin), f.to(fault_origin));
        j["to_mono_ns"] = f.to(fault_origin).ns;
        break;
      case fw::ReplayFault::Kind::kGnssGarbage:
        gnss->Inject(f.from(fault_origin), fw::GarbageBytes(f.bytes, f.seed));
        j["bytes"] = f.bytes;
        break;
      case fw::ReplayFault::Kind::kPpsLost:
        j["to_mono_ns"] = f.to(fault_origin).ns;
        j["pps_edges_removed"] = pps_removed[i];
        break;
      case fw::ReplayFault::Kind::kDiskLow:
        disk_low.push_back({f.from(fault_origin).ns, f.to(fault_origin).ns, f.free_mb << 20});
        j["to_mono_ns"] = f.to(fault_origin).ns;
        j["free_mb"] = f.free_mb;
        break;
    }
    fault_meta.push_back(std::move(j));
  }
  auto drivers = fw::BuildDrivers(config, *devices);
  if (!drivers.ok()) {
    std::fprintf(stderr, "dglogd: %s\n", drivers.status().message().c_str());
    return kExitBadInput;
  }
  fw::LoggerRun run;
  run.drivers = std::move(*drivers);
  run.pipeline = PipelineFromConfig(config, out_dir);
  run.pipeline.writer.start_mono = start;
  run.pipeline.capture_watermark = true;  // the same record stream on every run
  // Max speed: few steps of virtual time. Paced: as in flight, so that what a kill loses is
  // bounded by the sync interval and not by the writer's sleep.
  run.pipeline.writer_idle_ns = speed > 0 ? 2'000'000 : 50'000'000;
  // No fdatasync in replay: it guards against power cuts, which a replay does not model, and its
  // latency would stall virtual time. The buffer is still written out every sync interval, so a
  // killed replay loses at most that much (tests/firmware/faults_test.cpp).
  run.pipeline.writer.sync = false;
  run.metadata = BaseMetadata(config);
  run.metadata["replay"] = {{"from", in_dir}, {"origin", input->origin}};
  if (!faults.empty()) {
    run.metadata["replay"]["faults"] = fault_meta;
    run.metadata["replay"]["faults_file"] = faults_path;
  }
  if (!disk_low.empty()) {
    // The free space the log directory reports: statvfs, or the fault's figure in its window.
    run.pipeline.free_bytes = [&clock, disk_low](const std::string& dir) {
      const int64_t now = clock.Now().ns;
      for (const DiskLow& w : disk_low) {
        if (now >= w.from_ns && now < w.to_ns) return w.free_bytes;
      }
      struct statvfs v {};
      if (statvfs(dir.c_str(), &v) != 0) return uint64_t{0};
      return static_cast<uint64_t>(v.f_bavail) * v.f_frsize;
    };
  }

  // --progress FILE (paced only): the virtual time, 8 bytes little-endian ns, for fault tests.
  int progress_fd = -1;
  if (!progress_path.empty()) {
    progress_fd = ::open(progress_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (progress_fd < 0) {
      std::fprintf(stderr, "dglogd: %s: cannot create: %s\n", progress_path.c_str(),
                   std::strerror(errno));
      return kExitBadInput;
    }
  }
  // --speed N: a participant that holds virtual time to N x the wall clock.
  std::thread pacer;
  std::atomic<bool> paced_done{false};
  if (speed > 0) {
    clock.AddParticipant();
    pacer = std::thread([&] {
      const auto w0 = std::chrono::steady_clock::now();
      for (dgkit::MonoTime t = start; t <= end && !g_stop.load() && !paced_done.load();
           t = t + 10'000'000) {
        clock.SleepUntil(t);
        // Virtual time is t until this thread sleeps on the clock again: it lies in
        // [progress, progress + 10 ms] whenever the process is looked at (fault tests).
        if (progress_fd >= 0) (void)::pwrite(progress_fd, &t.ns, sizeof t.ns, 0);
        const auto due = w0 + std::chrono::nanoseconds(
                                  static_cast<int64_t>(static_cast<double>((t - start)) / speed));
        std::this_thread::sleep_until(due);
      }
      clock.RemoveParticipant();
    });
  }
  auto result = fw::RunLogger(std::move(run), &clock, g_stop);
  paced_done.store(true);
  if (pacer.joinable()) pacer.join();
  if (progress_fd >= 0) ::close(progress_fd);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double span_s = static_cast<double>(end - start) * 1e-9;
  if (g_stop.load()) {
    std::fprintf(stderr, "dglogd: replay of %s stopped by a signal after %.2f s\n", in_dir.c_str(),
                 wall_s);
  } else {
    std::fprintf(stderr, "dglogd: replayed %.1f s of %s in %.2f s (%.0fx real time)\n", span_s,
                 in_dir.c_str(), wall_s, wall_s > 0 ? span_s / wall_s : 0.0);
  }
  return Finish(result, "replay");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
    Usage(stdout);
    return kExitOk;
  }
  if (args.size() == 1 && args[0] == "--version") {
    std::printf("dglogd %s\n", DGKIT_VERSION);
    return kExitOk;
  }
  if (args.size() == 2 && args[0] == "--check-config") {
    auto config = fw::LoadConfig(args[1]);
    if (!config.ok()) {
      std::fprintf(stderr, "dglogd: %s\n", config.message().c_str());
      return kExitBadInput;
    }
    std::printf("%s: ok\n", args[1].c_str());
    return kExitOk;
  }
  if (args.size() == 2 && args[0] == "--config") return RunConfig(args[1]);
  if (!args.empty() && args[0] == "--replay") {
    std::string in, out, progress, faults;
    double speed = 0;  // max
    bool ok = args.size() >= 2;
    if (ok) in = args[1];
    for (size_t i = 2; ok && i < args.size(); i += 2) {
      if (i + 1 >= args.size()) {
        ok = false;
      } else if (args[i] == "--out") {
        out = args[i + 1];
      } else if (args[i] == "--progress") {
        progress = args[i + 1];
      } else if (args[i] == "--faults") {
        faults = args[i + 1];
      } else if (args[i] == "--speed") {
        if (args[i + 1] != "max") {
          char* endp = nullptr;
          speed = std::strtod(args[i + 1].c_str(), &endp);
          if (*endp != '\0' || !(speed > 0) || !std::isfinite(speed)) {
            std::fprintf(stderr, "dglogd: --speed: '%s' is not 'max' or a positive number\n",
                         args[i + 1].c_str());
            return kExitUsage;
          }
        }
      } else {
        ok = false;
      }
    }
    if (ok && !out.empty() && (progress.empty() || speed > 0)) {
      return RunReplay(in, out, speed, progress, faults);
    }
    std::fputs("dglogd: --replay needs DIR and --out LOG_DIR\n", stderr);
    Usage(stderr);
    return kExitUsage;
  }
  std::fputs("dglogd: unknown or missing arguments\n", stderr);
  Usage(stderr);
  return kExitUsage;
}
