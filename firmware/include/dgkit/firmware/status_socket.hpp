// dglogd's status socket (docs/dglogd.md, "Status socket"): a UNIX-domain stream socket (by
// default /run/dglogd/status.sock); every client that connects gets one JSON object, one line,
// then the connection closes. `socat - UNIX-CONNECT:/run/dglogd/status.sock | jq` shows it.
//
// StatusSocketServer is the transport: a thread that accepts clients and writes what a callback
// returns. StatusReport is the content: pipeline status plus per-source counters, with rates over
// the last complete sampling interval (Sample() once a second, e.g. beside the watchdog ping).
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/common/time.hpp"
#include "dgkit/firmware/pipeline.hpp"

namespace dgkit::firmware {

struct StatusSocketOptions {
  mode_t mode = 0660;                        // of the socket file (group: the operators)
  int64_t write_timeout_ns = 1'000'000'000;  // a client that does not read is dropped
};

class StatusSocketServer {
 public:
  // The JSON text to send (one object). Runs on the server thread, once per client; it must not
  // throw (an exception is caught and answered with {"error": ...}).
  using Render = std::function<std::string()>;

  // Binds `path` and starts the thread. A stale socket file at `path` (nobody accepts on it) is
  // replaced; a live one (another dglogd) or a file of another kind is an error naming the path.
  static Result<std::unique_ptr<StatusSocketServer>> Start(const std::string& path, Render render,
                                                           StatusSocketOptions options = {});
  ~StatusSocketServer();  // Stop()
  StatusSocketServer(const StatusSocketServer&) = delete;
  StatusSocketServer& operator=(const StatusSocketServer&) = delete;

  // Stops accepting, joins the thread, removes the socket file. Idempotent.
  void Stop();
  const std::string& path() const { return path_; }
  uint64_t clients_served() const { return served_.load(std::memory_order_relaxed); }
  uint64_t client_errors() const { return client_errors_.load(std::memory_order_relaxed); }

 private:
  StatusSocketServer(std::string path, int listen_fd, int wake_fd, Render render,
                     StatusSocketOptions options);
  void Loop();
  void Serve(int client_fd);
  std::string path_;
  int listen_fd_;
  int wake_fd_;  // eventfd: Stop() wakes the thread
  Render render_;
  StatusSocketOptions options_;
  std::thread thread_;
  std::atomic<uint64_t> served_{0}, client_errors_{0};
  bool stopped_ = false;
};

// The counters of one source as the status shows them.
struct SourceSnapshot {
  std::string name;  // the config name ("imu", "gnss", "pps", ...)
  uint16_t source = 0;
  std::string type;  // record type name ("imu_raw", ...)
  uint64_t records = 0;
  uint32_t drops = 0;
  uint32_t ring_overflows = 0;
  uint32_t checksum_errors = 0;
  uint32_t reconnects = 0;
};
// Reads a channel's counters (relaxed atomics: each is exact, the set is not one instant).
SourceSnapshot SnapshotOf(std::string name, uint16_t source, std::string type,
                          const SourceStats& stats);

// The status object (thread-safe). Rates: records per second between the last two Sample()
// calls; null until two samples exist.
class StatusReport {
 public:
  void Sample(MonoTime now, std::vector<SourceSnapshot> sources);
  // The object for `pipeline` and the live counters `sources` (plus `extra` members, e.g.
  // {"config": ..., "run_uuid": ...}), as JSON text of one line.
  std::string Render(MonoTime now, const PipelineStatus& pipeline,
                     std::span<const SourceSnapshot> sources,
                     const nlohmann::json& extra = nlohmann::json::object()) const;

 private:
  struct SampleSet {
    MonoTime time;
    std::vector<SourceSnapshot> sources;
  };
  mutable std::mutex mu_;
  std::optional<SampleSet> previous_, latest_;
};

}  // namespace dgkit::firmware
