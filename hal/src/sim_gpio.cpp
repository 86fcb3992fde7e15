#include "dgkit/hal/sim_gpio.hpp"

#include <algorithm>

namespace dgkit::hal {

// ---- SimGpioLine ----

SimGpioLine::SimGpioLine(VirtualClock* clock, std::vector<EdgeEvent> edges, std::string name,
                         SimGpioLineOptions options)
    : clock_(clock), edges_(std::move(edges)), name_(std::move(name)), options_(options) {
  if (options_.queue_depth == 0) options_.queue_depth = 1;
}

void SimGpioLine::FillLocked(MonoTime now) {
  while (next_ < edges_.size() && edges_[next_].kernel_time <= now) {
    EdgeEvent e = edges_[next_++];
    e.sequence = ++kernel_count_;  // replaced by the reader's count when read, for kReader
    if (fifo_.size() >= options_.queue_depth) {
      if (options_.overflow == SimGpioLineOptions::Overflow::kDropNewest) {
        dropped_.push_back(e);
        continue;
      }
      dropped_.push_back(fifo_.front());
      fifo_.pop_front();
    }
    fifo_.push_back(e);
    max_queued_ = std::max(max_queued_, fifo_.size());
  }
}

Result<size_t> SimGpioLine::Wait(std::span<EdgeEvent> out, int64_t timeout_ns) {
  std::unique_lock<std::mutex> lock(mu_);
  const MonoTime now = clock_->Now();
  FillLocked(now);
  if (fifo_.empty()) {
    MonoTime wake = now + timeout_ns;
    if (next_ < edges_.size() && edges_[next_].kernel_time <= wake) {
      wake = edges_[next_].kernel_time + options_.wake_latency_ns;
    }
    lock.unlock();  // the clock may run other participants meanwhile
    clock_->SleepUntil(wake);
    lock.lock();
    FillLocked(clock_->Now());
  }
  size_t n = 0;
  while (n < out.size() && !fifo_.empty()) {
    out[n] = fifo_.front();
    fifo_.pop_front();
    ++reader_count_;
    if (options_.sequence == SimGpioLineOptions::Sequence::kReader) out[n].sequence = reader_count_;
    ++n;
  }
  return n;
}

bool SimGpioLine::exhausted() const {
  std::lock_guard<std::mutex> lock(mu_);
  return next_ >= edges_.size() && fifo_.empty();
}

std::vector<EdgeEvent> SimGpioLine::dropped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return dropped_;
}

size_t SimGpioLine::max_queued() const {
  std::lock_guard<std::mutex> lock(mu_);
  return max_queued_;
}

// ---- SimGpioOutput ----

Status SimGpioOutput::Set(bool high) {
  int64_t stall = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (clock_->Now().ns >= stall_at_) {
      stall = stall_ns_;
      stall_at_ = INT64_MAX;
    }
  }
  if (stall > 0) clock_->SleepUntil(clock_->Now() + stall);
  std::lock_guard<std::mutex> lock(mu_);
  const MonoTime now = clock_->Now();
  if (now.ns >= fail_from_ && now.ns < fail_to_) {
    return Status::Error(name_ + ": set value: Input/output error (simulated)");
  }
  level_ = high;
  changes_.push_back({now, high});
  return Status::Ok();
}

void SimGpioOutput::StallOnce(MonoTime at, int64_t duration_ns) {
  std::lock_guard<std::mutex> lock(mu_);
  stall_at_ = at.ns;
  stall_ns_ = duration_ns;
}

void SimGpioOutput::FailBetween(MonoTime from, MonoTime to) {
  std::lock_guard<std::mutex> lock(mu_);
  fail_from_ = from.ns;
  fail_to_ = to.ns;
}

std::vector<SimGpioOutput::Change> SimGpioOutput::changes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return changes_;
}

bool SimGpioOutput::level() const {
  std::lock_guard<std::mutex> lock(mu_);
  return level_;
}

}  // namespace dgkit::hal
