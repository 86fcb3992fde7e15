// A dglogd device driver (docs/dglogd.md, "Drivers"): it owns no device, only HAL interfaces
// (real or simulated: the same driver runs on the payload and in replay), configures its device
// before the log is opened, then runs on a thread of its own, emitting records into its channel
// until asked to stop or, in replay, until its simulated source is exhausted.
//
// Life cycle, driven by dglogd (run.hpp):
//   1. Configure() for every driver: probe, set up, read identification. A failure stops dglogd
//      before any record is written (exit 1 with the driver's message).
//   2. Metadata() of every driver goes into the log header's `sources` list.
//   3. Run(ctx) on one thread per driver; the thread is a participant of the clock.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/common/log_format.hpp"
#include "dgkit/firmware/pipeline.hpp"
#include "dgkit/hal/interfaces.hpp"

namespace dgkit::firmware {

struct DriverContext {
  Channel* out = nullptr;                   // this driver's channel (single producer: Run's thread)
  hal::Clock* clock = nullptr;              // MonotonicClock on the payload, VirtualClock in replay
  const std::atomic<bool>* stop = nullptr;  // set on SIGTERM/SIGINT; Run must return soon after
  // A note for the log (thread-safe, not for the hot path): reconnects, gaps, configuration.
  std::function<void(MonoTime, const std::string&)> note;

  bool stopping() const { return stop->load(std::memory_order_acquire); }
};

class Driver {
 public:
  virtual ~Driver() = default;
  // The config name of the source ("imu", "gnss", "pps", ...), for messages and metadata.
  virtual std::string name() const = 0;
  virtual uint16_t source() const = 0;
  // The record type this driver emits (for the metadata and the status socket).
  virtual log::RecordType record_type() const = 0;
  // Large ring slots (one UBX frame per record, up to 8 KiB) or small ones (<= 256 bytes).
  virtual bool large_records() const { return false; }
  // Ring depth: how many records may wait for the writer (>= a few hundred ms of this source).
  virtual size_t ring_slots() const { return 8192; }

  // Probes and configures the device. The message names the device and what failed.
  virtual Status Configure(hal::Clock* clock) = 0;
  // This source's entry of the header's `sources` list: at least {"source", "type", "name",
  // "model"}; serial number, firmware revision, scale factors where the device reports them.
  virtual nlohmann::json Metadata() const = 0;
  // The thread body.
  virtual void Run(DriverContext& ctx) = 0;
};

}  // namespace dgkit::firmware
