// One run of the logger (docs/dglogd.md, "Run"): the same code on the payload (real HAL, real
// clock) and in replay (simulated HAL, virtual clock).
//
//   1. Configure() every driver. The first failure ends the run before any file is created.
//   2. Open the log with the metadata (host, versions, the whole config, every source's entry).
//   3. One thread per driver (a participant of the clock) + the pipeline's writer thread.
//   4. Until `stop` is set (SIGTERM/SIGINT) or, in replay, every driver has returned because its
//      simulated source is exhausted. Then the pipeline drains every ring and closes the log.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/firmware/driver.hpp"
#include "dgkit/firmware/pipeline.hpp"

namespace dgkit::firmware {

struct LoggerRun {
  std::vector<std::unique_ptr<Driver>> drivers;
  PipelineOptions pipeline;  // writer.metadata_json is built by RunLogger
  nlohmann::json metadata;   // host, firmware, config ...; "sources" is added by RunLogger
};

struct RunResult {
  Status writer;          // the first writer error (ok when the log closed cleanly)
  PipelineStatus status;  // at the end
  std::string run_directory;
  // The drivers, handed back after their threads ended (their counters stay readable).
  std::vector<std::unique_ptr<Driver>> drivers;
};

// `on_started` runs once the pipeline and the drivers' threads are running (status socket,
// sd_notify READY=1); it gets the pipeline and the channels in driver order.
using OnStarted = std::function<void(Pipeline&, const std::vector<Channel*>&)>;

Result<RunResult> RunLogger(LoggerRun run, hal::Clock* clock, const std::atomic<bool>& stop,
                            const OnStarted& on_started = {});

}  // namespace dgkit::firmware
