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

// Notices a byte stream that went quiet: a pulled UART cable or a receiver without power gives
// no read error, only silence. Armed by the first data; Quiet() is true once per silence, when
// it has lasted `timeout_ns`; Data() returns how long a noticed silence lasted (0 if none).
// Disarm() after a loss that is noted otherwise (an unplug); the next data re-arms it.
class SilenceWatch {
 public:
  explicit SilenceWatch(int64_t timeout_ns) : timeout_ns_(timeout_ns) {}
  bool Quiet(MonoTime now) {
    if (!armed_ || silent_ || timeout_ns_ <= 0 || now - last_ < timeout_ns_) return false;
    silent_ = true;
    return true;
  }
  int64_t Data(MonoTime now) {
    const int64_t gap = silent_ ? now - last_ : 0;
    armed_ = true;
    silent_ = false;
    last_ = now;
    return gap;
  }
  void Disarm() { armed_ = silent_ = false; }
  bool silent() const { return silent_; }

 private:
  int64_t timeout_ns_;
  bool armed_ = false, silent_ = false;
  MonoTime last_;
};

}  // namespace dgkit::firmware
