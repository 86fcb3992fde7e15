#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "dgkit/hal/real.hpp"
#include "termios_speed.hpp"

namespace dgkit::hal {
namespace {

using internal::SpeedConstant;

Status Errno(const std::string& path, const char* what) {
  return Status::Error(path + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

bool IsSupportedBaud(uint32_t baud) {
  return SpeedConstant(baud) != B0;
}

Result<std::unique_ptr<TermiosStream>> TermiosStream::Open(const std::string& path, uint32_t baud) {
  if (!IsSupportedBaud(baud)) {
    return Status::Error(path + ": unsupported baud rate " + std::to_string(baud));
  }
  std::unique_ptr<TermiosStream> s(new TermiosStream(path, baud));
  if (Status st = s->OpenDevice(); !st.ok()) return st;
  return s;
}

TermiosStream::~TermiosStream() {
  Close();
}

void TermiosStream::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status TermiosStream::OpenDevice() {
  Close();
  fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return Errno(path_, "open");
  if (Status st = SetBaud(baud_); !st.ok()) {
    Close();
    return st;
  }
  return Status::Ok();
}

Status TermiosStream::SetBaud(uint32_t baud) {
  const speed_t speed = SpeedConstant(baud);
  if (speed == B0) return Status::Error(path_ + ": unsupported baud rate " + std::to_string(baud));
  if (fd_ < 0) return Status::Error(path_ + ": not open");
  termios tio{};
  if (tcgetattr(fd_, &tio) != 0) return Errno(path_, "tcgetattr");
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  cfsetispeed(&tio, speed);
  cfsetospeed(&tio, speed);
  if (tcsetattr(fd_, TCSANOW, &tio) != 0) return Errno(path_, "tcsetattr");
  baud_ = baud;
  return Status::Ok();
}

Status TermiosStream::Reopen() {
  return OpenDevice();
}

Result<size_t> TermiosStream::Read(std::span<uint8_t> buffer, int64_t timeout_ns,
                                   MonoTime* capture) {
  if (fd_ < 0) return Status::Error(path_ + ": device not open");
  pollfd pfd{fd_, POLLIN, 0};
  const int timeout_ms = static_cast<int>((timeout_ns + 999'999) / 1'000'000);
  int rc;
  do {
    rc = ::poll(&pfd, 1, timeout_ms);
  } while (rc < 0 && errno == EINTR);
  if (rc < 0) return Errno(path_, "poll");
  if (rc == 0) {
    *capture = MonotonicNow();
    return size_t{0};
  }
  const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
  *capture = MonotonicNow();
  if (n > 0) return static_cast<size_t>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return size_t{0};
  // n == 0 after POLLIN/POLLHUP, or EIO: the other side is gone (unplugged USB, closed pty).
  const Status gone = n < 0 ? Errno(path_, "read") : Status::Error(path_ + ": hang-up");
  Close();
  return gone;
}

Status TermiosStream::Write(std::span<const uint8_t> data) {
  if (fd_ < 0) return Status::Error(path_ + ": device not open");
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) {
      pollfd pfd{fd_, POLLOUT, 0};
      if (::poll(&pfd, 1, 1000) <= 0) return Status::Error(path_ + ": write timed out");
      continue;
    }
    return Errno(path_, "write");
  }
  return Status::Ok();
}

}  // namespace dgkit::hal
