// Real backends of the HAL (Linux). Each opens the device named in the daemon's config.
#pragma once

#include <memory>
#include <string>

#include "dgkit/hal/interfaces.hpp"

namespace dgkit::hal {

// CLOCK_MONOTONIC; SleepUntil uses clock_nanosleep(TIMER_ABSTIME).
class MonotonicClock final : public Clock {
 public:
  MonoTime Now() override;
  void SleepUntil(MonoTime t) override;
};
MonoTime MonotonicNow();

// A serial port or USB CDC-ACM device through termios, in raw mode (8N1, no flow control).
// Read waits with poll(2); a hang-up or EIO marks the device gone until Reopen() succeeds.
class TermiosStream final : public ByteStream {
 public:
  static Result<std::unique_ptr<TermiosStream>> Open(const std::string& path, uint32_t baud);
  ~TermiosStream() override;
  Result<size_t> Read(std::span<uint8_t> buffer, int64_t timeout_ns, MonoTime* capture) override;
  Status Write(std::span<const uint8_t> data) override;
  Status SetBaud(uint32_t baud) override;
  Status Reopen() override;
  const char* name() const override { return path_.c_str(); }
  bool is_open() const { return fd_ >= 0; }

 private:
  TermiosStream(std::string path, uint32_t baud) : path_(std::move(path)), baud_(baud) {}
  Status OpenDevice();
  void Close();
  std::string path_;
  uint32_t baud_;
  int fd_ = -1;
};

// True when `baud` is one of the POSIX/Linux termios speeds dgkit supports (9600 .. 921600).
bool IsSupportedBaud(uint32_t baud);

}  // namespace dgkit::hal
