// Simulated GPIO for the virtual clock (docs/hal.md, "Simulation and replay"): an input line
// with the kernel's event queue modelled, and an output line that records what was commanded.
//
// SimGpioLine models what sim.hpp's SimEdgeEvents leaves out: the kernel FIFO between the edge
// interrupt and the reader. Edges enter the FIFO at their kernel time; a full FIFO drops the
// newest edge (uAPI v1, what libgpiod 1.6 uses) or the oldest (uAPI v2); the reader thread is
// woken `wake_latency_ns` after the edge it waited for (interrupt-to-thread latency), so a burst
// can overflow the FIFO before the reader drains it. With the default (no latency) every edge is
// read, as with SimEdgeEvents.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "dgkit/hal/interfaces.hpp"
#include "dgkit/hal/sim.hpp"

namespace dgkit::hal {

struct SimGpioLineOptions {
  // The kernel FIFO depth: 16 for uAPI v1 (GPIO_GET_LINEEVENT_IOCTL); v2's default is 16 per line.
  size_t queue_depth = 16;
  // From an edge to the reader thread running (only when it was waiting with an empty FIFO).
  int64_t wake_latency_ns = 0;
  enum class Overflow : uint8_t {
    kDropNewest,  // uAPI v1: kfifo_in fails, the new edge is lost, user space is not told
    kDropOldest,  // uAPI v2: kfifo_skip, the oldest edge is lost, line_seqno shows the gap
  };
  Overflow overflow = Overflow::kDropNewest;
  enum class Sequence : uint8_t {
    kReader,  // EdgeEvent::sequence counts the events read (libgpiod v1: gaps never show)
    kKernel,  // the kernel's per-line count of every edge, dropped ones included (v2 line_seqno)
  };
  Sequence sequence = Sequence::kReader;
};

// An input line on the virtual clock. `edges` must be sorted by kernel_time; their `sequence`
// fields are ignored (the line numbers them as options.sequence says). One reader thread.
class SimGpioLine final : public EdgeEvents {
 public:
  SimGpioLine(VirtualClock* clock, std::vector<EdgeEvent> edges, std::string name,
              SimGpioLineOptions options = {});
  // Returns at once with what the FIFO holds; else sleeps until the next edge plus the wake
  // latency, or the timeout, whichever comes first (an edge before the timeout always wakes).
  Result<size_t> Wait(std::span<EdgeEvent> out, int64_t timeout_ns) override;
  const char* name() const override { return name_.c_str(); }
  bool exhausted() const override;

  // Truth for tests: the edges the kernel FIFO dropped, in the order they were dropped.
  std::vector<EdgeEvent> dropped() const;
  size_t max_queued() const;  // the deepest the FIFO got

 private:
  void FillLocked(MonoTime now);  // moves edges with kernel_time <= now into the FIFO
  VirtualClock* clock_;
  std::vector<EdgeEvent> edges_;
  std::string name_;
  SimGpioLineOptions options_;
  mutable std::mutex mu_;
  size_t next_ = 0;  // next edge of edges_ not yet in the FIFO
  std::deque<EdgeEvent> fifo_;
  std::vector<EdgeEvent> dropped_;
  uint64_t kernel_count_ = 0;  // edges seen by the kernel
  uint64_t reader_count_ = 0;  // edges handed to the reader
  size_t max_queued_ = 0;
};

// An output line on the virtual clock: every Set is recorded with the virtual time it happened.
// Fault injection for tests: a stall (the Set at or after `at` blocks for `duration_ns` of
// virtual time, once, as a slow ioctl or a preempted thread would) and a failure window.
class SimGpioOutput final : public GpioOutput {
 public:
  struct Change {
    MonoTime time;
    bool high = false;
    bool operator==(const Change&) const = default;
  };
  SimGpioOutput(VirtualClock* clock, std::string name) : clock_(clock), name_(std::move(name)) {}
  Status Set(bool high) override;
  const char* name() const override { return name_.c_str(); }

  void StallOnce(MonoTime at, int64_t duration_ns);
  // Set fails (and changes nothing) while from <= now < to.
  void FailBetween(MonoTime from, MonoTime to);

  std::vector<Change> changes() const;
  bool level() const;

 private:
  VirtualClock* clock_;
  std::string name_;
  mutable std::mutex mu_;
  std::vector<Change> changes_;
  bool level_ = false;
  int64_t stall_at_ = INT64_MAX, stall_ns_ = 0;
  int64_t fail_from_ = INT64_MAX, fail_to_ = INT64_MIN;
};

}  // namespace dgkit::hal
