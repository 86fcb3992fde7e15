#include <cerrno>
#include <ctime>

#include "dgkit/hal/real.hpp"

namespace dgkit::hal {

MonoTime MonotonicNow() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return MonoTime{static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec};
}

MonoTime MonotonicClock::Now() {
  return MonotonicNow();
}

void MonotonicClock::SleepUntil(MonoTime t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t.ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(t.ns % kNsPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace dgkit::hal
