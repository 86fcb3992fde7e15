#include "dgkit/hal/sim_can.hpp"

#include <algorithm>

namespace dgkit::hal {

SimCanBus::SimCanBus(VirtualClock* clock, std::vector<CanFrame> frames, std::string name)
    : clock_(clock), frames_(std::move(frames)), name_(std::move(name)) {}

Result<bool> SimCanBus::Read(CanFrame* frame, int64_t timeout_ns) {
  MonoTime wake = clock_->Now() + timeout_ns;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (next_ < frames_.size()) wake = std::min(wake, frames_[next_].receive_time);
    if (clock_->Now().ns < down_from_) wake = std::min(wake, MonoTime{down_from_});
  }
  clock_->SleepUntil(wake);
  std::lock_guard<std::mutex> lock(mu_);
  const MonoTime now = clock_->Now();
  if (now.ns >= down_from_ && now.ns < down_to_) {
    while (next_ < frames_.size() && frames_[next_].receive_time.ns < down_to_) ++next_;
    return Status::Error(name_ + ": recvmsg: Network is down (simulated)");
  }
  if (next_ < frames_.size() && frames_[next_].receive_time <= now) {
    *frame = frames_[next_++];
    return true;
  }
  return false;
}

Status SimCanBus::Write(const CanFrame& frame) {
  if ((frame.flags & 1) == 0 && frame.len > 8) {
    return Status::Error(name_ + ": classic CAN frame longer than 8 bytes");
  }
  std::lock_guard<std::mutex> lock(mu_);
  written_.push_back({clock_->Now(), frame});
  return Status::Ok();
}

bool SimCanBus::exhausted() const {
  std::lock_guard<std::mutex> lock(mu_);
  return next_ >= frames_.size();
}

void SimCanBus::DownBetween(MonoTime from, MonoTime to) {
  std::lock_guard<std::mutex> lock(mu_);
  down_from_ = from.ns;
  down_to_ = to.ns;
}

std::vector<SimCanBus::Written> SimCanBus::written() const {
  std::lock_guard<std::mutex> lock(mu_);
  return written_;
}

}  // namespace dgkit::hal
