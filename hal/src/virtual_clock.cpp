#include "dgkit/hal/sim.hpp"

namespace dgkit::hal {

MonoTime VirtualClock::Now() {
  std::lock_guard<std::mutex> lock(mu_);
  return now_;
}

bool VirtualClock::stopped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stopped_;
}

int VirtualClock::participants() const {
  std::lock_guard<std::mutex> lock(mu_);
  return participants_;
}

void VirtualClock::AdvanceLocked() {
  if (stopped_ || participants_ == 0 || blocked_ < participants_ || waiting_.empty()) return;
  // Everyone waits. If the earliest wake-up is already due its owner is about to run; else jump.
  const int64_t earliest = waiting_.begin()->first;
  if (earliest > now_.ns) now_ = MonoTime{earliest};
  // Wake the waiters that are due (all of them at this instant), nobody else.
  for (auto it = waiting_.begin(); it != waiting_.end() && it->first <= now_.ns; ++it) {
    it->second->notify_one();
  }
}

void VirtualClock::SleepUntil(MonoTime t) {
  std::unique_lock<std::mutex> lock(mu_);
  if (stopped_ || t <= now_) return;
  // Fast path: everyone else already waits and nobody wants to wake before t, so time can jump
  // straight to t without waking (or switching to) any other thread. Strictly earlier: a
  // waiter due at t itself must be woken by the slow path.
  if (blocked_ + 1 == participants_ && (waiting_.empty() || t.ns < waiting_.begin()->first)) {
    now_ = t;
    return;
  }
  std::condition_variable cv;
  auto it = waiting_.emplace(t.ns, &cv);
  ++blocked_;
  AdvanceLocked();
  cv.wait(lock, [&] { return stopped_ || now_ >= t; });
  waiting_.erase(it);
  --blocked_;
}

void VirtualClock::AddParticipant() {
  std::lock_guard<std::mutex> lock(mu_);
  ++participants_;
}

void VirtualClock::RemoveParticipant() {
  std::lock_guard<std::mutex> lock(mu_);
  --participants_;
  AdvanceLocked();
}

void VirtualClock::Stop() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = true;
  for (auto& [t, cv] : waiting_) cv->notify_one();
}

}  // namespace dgkit::hal
