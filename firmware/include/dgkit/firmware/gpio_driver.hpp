// GPIO, trigger-output and CAN drivers of dglogd (docs/dglogd.md, "GPIO, trigger output and CAN
// drivers").
//
// GpioInputDriver: one input line (PPS, camera trigger, hot-shoe feedback, other). It blocks on
// the line's EdgeEvents and drains every queued event at once (the libgpiod v1 kernel FIFO holds
// 16 events and drops the newest when full), logging one `gpio_event` per edge captured at the
// edge's kernel timestamp. Losses are never silent: a step of the sequence numbers other than +1
// counts the missing edges as drops and flags the next record `discontinuity`; with uAPI v1,
// whose kernel drops leave no gap, a batch that filled the whole kernel FIFO means edges after
// it may be lost: it is counted (queue_full), noted in the log and flags the next record.
//
// TriggerOutputDriver: fires the camera every interval_ms with pulse_ms pulses on a GpioOutput,
// scheduled on the clock, and logs both edges of every commanded pulse as `gpio_event` records of
// its own source, stamped with the clock read around the Set call; late and skipped pulses are
// counted (skipped slots as drops).
//
// CanDriver: every frame of a CanBus as one `can_frame` record, captured at the kernel receive
// timestamp.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "dgkit/firmware/config.hpp"
#include "dgkit/firmware/driver.hpp"

namespace dgkit::firmware {

// "pps", "trigger", "hotshoe", "other".
const char* GpioRoleName(GpioRole role);

// Makes the calling thread SCHED_FIFO at `priority` (1..99); 0 does nothing. The error names
// the reason (e.g. no RLIMIT_RTPRIO).
Status SetRealtimePriority(int priority);

// ---- GPIO input ----

struct GpioInputDriverOptions {
  std::string name = "gpio";  // the config's gpio name (messages, metadata)
  GpioRole role = GpioRole::kOther;
  uint16_t source = 0;
  // What the metadata says about the line (the events carry their own line id).
  uint16_t line_id = 0;
  std::string chip;
  int64_t line_offset = -1;
  EdgeSelect edge = EdgeSelect::kRising;
  bool active_low = false;
  // EdgeEvent::sequence is the kernel's per-line number (uAPI v2 line_seqno, SimGpioLine with
  // kKernel): its gaps are kernel drops. False for libgpiod 1.6, whose sequence is the reader's
  // count. Either way the sequence is logged as the record's line_seqno and gaps count as drops.
  bool kernel_sequence = false;
  // The kernel FIFO depth: with !kernel_sequence, a batch of this many events means the FIFO was
  // full when read (0: never assume so).
  size_t kernel_queue_depth = 16;
  // Longest wait for an edge before the thread checks for stop.
  int64_t wait_timeout_ns = 100'000'000;
  // SCHED_FIFO priority of the thread (1..99; 0 = leave it as it is), so that it drains the
  // kernel FIFO ahead of ordinary work. Needs RLIMIT_RTPRIO (the unit's LimitRTPRIO=) or root;
  // a refusal is noted and the thread runs on unchanged.
  int realtime_priority = 0;
};

// The options of a [[gpio]] entry; `line_id` is the id the HAL was opened with.
GpioInputDriverOptions GpioInputOptionsFromConfig(const GpioConfig& config, uint16_t line_id);

class GpioInputDriver final : public Driver {
 public:
  GpioInputDriver(GpioInputDriverOptions options, hal::EdgeEvents* events);

  std::string name() const override { return options_.name; }
  uint16_t source() const override { return options_.source; }
  log::RecordType record_type() const override { return log::RecordType::kGpioEvent; }
  size_t ring_slots() const override { return 4096; }

  Status Configure(hal::Clock* clock) override;
  nlohmann::json Metadata() const override;
  void Run(DriverContext& ctx) override;

  struct Counters {
    uint64_t edges = 0;        // records emitted (accepted or not by the ring)
    uint64_t batches = 0;      // non-empty waits
    uint64_t max_batch = 0;    // most events one wait returned
    uint64_t seq_gaps = 0;     // sequence steps other than +1
    uint64_t lost = 0;         // edges missing by the sequence numbers (added to drops)
    uint64_t queue_full = 0;   // batches that filled the kernel FIFO (possible v1 loss)
    uint64_t wait_errors = 0;  // failed waits (the line is given up after the first)
  };
  const Counters& counters() const { return counters_; }  // after Run() returned

 private:
  GpioInputDriverOptions options_;
  hal::EdgeEvents* events_;
  Counters counters_;
};

// ---- Trigger output ----

struct TriggerOutputDriverOptions {
  std::string name = "trigger_output";
  uint16_t source = 0;
  uint16_t line_id = 0;  // logged with every pulse
  std::string chip;      // metadata
  int64_t line_offset = -1;
  int64_t interval_ns = 500'000'000;
  int64_t pulse_ns = 10'000'000;
  // The first pulse is due this long after Run() starts.
  int64_t start_delay_ns = 500'000'000;
  // A pulse that starts more than this after its slot counts as late.
  int64_t late_threshold_ns = 1'000'000;
  uint64_t max_pulses = 0;             // 0: until stopped
  MonoTime end{INT64_MAX};             // no pulse starts at or after this (replay)
  int64_t stop_poll_ns = 100'000'000;  // sleeps are cut into pieces this long to check stop
  int realtime_priority = 0;           // SCHED_FIFO priority, as GpioInputDriverOptions
};

TriggerOutputDriverOptions TriggerOutputOptionsFromConfig(const TriggerOutputConfig& config,
                                                          uint16_t line_id);

class TriggerOutputDriver final : public Driver {
 public:
  TriggerOutputDriver(TriggerOutputDriverOptions options, hal::GpioOutput* output);

  std::string name() const override { return options_.name; }
  uint16_t source() const override { return options_.source; }
  log::RecordType record_type() const override { return log::RecordType::kGpioEvent; }
  size_t ring_slots() const override { return 1024; }

  // Checks interval and pulse, drives the line inactive.
  Status Configure(hal::Clock* clock) override;
  nlohmann::json Metadata() const override;
  void Run(DriverContext& ctx) override;

  struct Counters {
    uint64_t pulses = 0;      // pulses commanded (rising edge set)
    uint64_t late = 0;        // started more than late_threshold_ns after the slot
    uint64_t skipped = 0;     // slots that passed entirely before the driver got to them
    uint64_t set_errors = 0;  // failed Set calls (a failed rising edge is a lost pulse)
    int64_t max_late_ns = 0;  // the latest start after its slot
  };
  const Counters& counters() const { return counters_; }  // after Run() returned

 private:
  TriggerOutputDriverOptions options_;
  hal::GpioOutput* output_;
  Counters counters_;
};

// ---- CAN ----

struct CanDriverOptions {
  std::string name = "can";
  uint16_t source = 0;
  uint16_t interface_index = 0;  // logged in every record (its name is in the metadata)
  std::string interface;
  int64_t read_timeout_ns = 100'000'000;
  int64_t error_backoff_ns = 100'000'000;  // after a failed read (interface down)
};

CanDriverOptions CanOptionsFromConfig(const CanConfig& config);

// The DLC code of a data length (Linux can_fd_len2dlc: the smallest code that holds it).
uint8_t CanDlcFromLength(uint8_t len);

class CanDriver final : public Driver {
 public:
  // `exhausted` (replay): true once the simulated bus will deliver no more frames. Empty: the
  // bus's own exhausted() (hal::SimCanBus: all frames read; a real bus: never).
  CanDriver(CanDriverOptions options, hal::CanBus* bus, std::function<bool()> exhausted = {});

  std::string name() const override { return options_.name; }
  uint16_t source() const override { return options_.source; }
  log::RecordType record_type() const override { return log::RecordType::kCanFrame; }
  size_t ring_slots() const override { return 8192; }

  Status Configure(hal::Clock* clock) override;
  nlohmann::json Metadata() const override;
  void Run(DriverContext& ctx) override;

  struct Counters {
    uint64_t frames = 0;
    uint64_t read_errors = 0;
    uint64_t invalid = 0;      // frames that cannot be encoded (length beyond 8 / 64): dropped
    uint64_t queue_drops = 0;  // frames the kernel dropped from the socket's receive queue
  };
  const Counters& counters() const { return counters_; }  // after Run() returned

 private:
  CanDriverOptions options_;
  hal::CanBus* bus_;
  std::function<bool()> exhausted_;
  Counters counters_;
};

}  // namespace dgkit::firmware
