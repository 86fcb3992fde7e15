// The u-blox emulator on a real pseudo-terminal (docs/hal.md, "u-blox emulator"): a thread on
// the master side, in real time; the driver opens the slave through a symlink that survives
// Unplug()/Replug() (as a udev SYMLINK does for a real receiver).
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>

#include "dgkit/hal/real.hpp"
#include "dgkit/hal/ublox_emulator.hpp"
#include "termios_speed.hpp"
#include "ublox_boundary.hpp"

namespace dgkit::hal {

namespace {

constexpr int kCmdUnplug = 1;
constexpr int kCmdReplug = 2;
constexpr int64_t kMaxPollNs = 50'000'000;

Status Errno(const std::string& what) {
  return Status::Error("ublox pty emulator: " + what + ": " + std::strerror(errno));
}

}  // namespace

struct PtyUbloxDevice::Impl {
  int master = -1, slave = -1;  // the emulator keeps a slave fd open: no hang-up on its side
  int wake[2] = {-1, -1};
  std::atomic<bool> stop{false};
  // Command hand-over (Unplug/Replug run on the emulator thread).
  std::mutex mu;
  std::condition_variable cv;
  int cmd = 0;
  bool cmd_arg = false;
  bool cmd_done = false;
  Status cmd_status;
  PtyUbloxCounters counters;  // under mu
  MonoTime replugged_at;      // under mu
  // The emulator thread's own state.
  UbxChunkSource source;
  double speed = 1.0;
  int64_t t0_ns = 0;
  bool have_a0 = false;
  int64_t a0_ns = 0;
  bool have_chunk = false;
  bool source_end = false;
  UbxChunk chunk;
  int64_t chunk_due_ns = 0;
  std::deque<std::pair<int64_t, std::vector<uint8_t>>> answers;  // due (real ns), bytes
  internal::UbxBoundaryTracker tracker;
};

PtyUbloxDevice::PtyUbloxDevice(UbloxEmulatorOptions options, std::string link_path)
    : emulator_(std::move(options)), link_path_(std::move(link_path)), impl_(new Impl) {
  // Called on the emulator thread only (from OnHostBytes in Loop).
  emulator_.set_output([this](MonoTime arrival, std::vector<uint8_t> bytes) {
    impl_->answers.emplace_back(arrival.ns, std::move(bytes));
  });
}

Result<std::unique_ptr<PtyUbloxDevice>> PtyUbloxDevice::Start(UbloxEmulatorOptions options,
                                                              std::string link_path,
                                                              UbxChunkSource source, double speed,
                                                              int64_t delay_ns) {
  std::unique_ptr<PtyUbloxDevice> d(new PtyUbloxDevice(std::move(options), std::move(link_path)));
  Impl& s = *d->impl_;
  if (::pipe2(s.wake, O_CLOEXEC | O_NONBLOCK) != 0) return Errno("pipe2");
  if (Status st = d->OpenPty(); !st.ok()) return st;
  d->plugged_ = true;
  s.source = std::move(source);
  s.speed = speed > 0 ? speed : 1.0;
  s.t0_ns = MonotonicNow().ns + std::max<int64_t>(0, delay_ns);
  d->thread_ = std::thread([p = d.get()] { p->Loop(); });
  return d;
}

PtyUbloxDevice::~PtyUbloxDevice() {
  if (thread_.joinable()) {
    impl_->stop = true;
    const char c = 'x';
    (void)!::write(impl_->wake[1], &c, 1);
    thread_.join();
  }
  ClosePty();
  for (int fd : impl_->wake) {
    if (fd >= 0) ::close(fd);
  }
}

Status PtyUbloxDevice::OpenPty() {
  Impl& s = *impl_;
  const int m = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (m < 0) return Errno("posix_openpt");
  char name[128] = {};
  if (::grantpt(m) != 0 || ::unlockpt(m) != 0 || ::ptsname_r(m, name, sizeof name) != 0) {
    const Status st = Errno("grantpt/unlockpt/ptsname");
    ::close(m);
    return st;
  }
  ::fcntl(m, F_SETFL, ::fcntl(m, F_GETFL) | O_NONBLOCK);
  ::fcntl(m, F_SETFD, FD_CLOEXEC);
  const int sl = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (sl < 0) {
    const Status st = Errno(std::string("open ") + name);
    ::close(m);
    return st;
  }
  // Raw from the start: a fresh pty echoes and edits lines, which would send our own bytes back.
  termios tio{};
  ::tcgetattr(sl, &tio);
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  const speed_t wanted = internal::SpeedConstant(emulator_.BaudAt(MonotonicNow()));
  const speed_t sp = wanted == B0 ? B9600 : wanted;
  ::cfsetispeed(&tio, sp);
  ::cfsetospeed(&tio, sp);
  ::tcsetattr(sl, TCSANOW, &tio);
  const std::string tmp = link_path_ + ".new";
  ::unlink(tmp.c_str());
  if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), link_path_.c_str()) != 0) {
    const Status st = Errno("link " + link_path_ + " -> " + name);
    ::close(sl);
    ::close(m);
    return st;
  }
  s.master = m;
  s.slave = sl;
  s.tracker.Reset();
  return Status::Ok();
}

void PtyUbloxDevice::ClosePty() {
  Impl& s = *impl_;
  if (s.master >= 0) ::unlink(link_path_.c_str());
  if (s.master >= 0) ::close(s.master);
  if (s.slave >= 0) ::close(s.slave);
  s.master = s.slave = -1;
}

Status PtyUbloxDevice::Command(int cmd, bool arg) {
  Impl& s = *impl_;
  std::unique_lock<std::mutex> lock(s.mu);
  s.cmd = cmd;
  s.cmd_arg = arg;
  s.cmd_done = false;
  const char c = 'c';
  (void)!::write(s.wake[1], &c, 1);
  s.cv.wait(lock, [&] { return s.cmd_done; });
  return s.cmd_status;
}

Status PtyUbloxDevice::Unplug() {
  return Command(kCmdUnplug, false);
}

Status PtyUbloxDevice::Replug(bool power_cycle) {
  return Command(kCmdReplug, power_cycle);
}

MonoTime PtyUbloxDevice::replugged_at() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->replugged_at;
}

PtyUbloxCounters PtyUbloxDevice::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->counters;
}

void PtyUbloxDevice::Loop() {
  Impl& s = *impl_;
  std::vector<uint8_t> buf(4096);
  auto host_baud = [&]() -> uint32_t {
    termios tio{};
    if (s.slave < 0 || ::tcgetattr(s.slave, &tio) != 0) return 0;
    return internal::BaudOfSpeed(::cfgetospeed(&tio));
  };
  // Writes everything or counts the chunk lost (the slave's queue is full: nobody reads).
  auto write_all = [&](std::span<const uint8_t> data) {
    size_t done = 0;
    while (done < data.size()) {
      const ssize_t n = ::write(s.master, data.data() + done, data.size() - done);
      if (n > 0) {
        done += static_cast<size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        return false;
      }
    }
    std::lock_guard<std::mutex> lock(s.mu);
    s.counters.bytes_to_host += done;
    return true;
  };
  auto pull = [&] {
    if (s.have_chunk || s.source_end) return;
    if (!s.source || !s.source(&s.chunk)) {
      s.source_end = true;
      source_done_ = true;
      return;
    }
    if (!s.have_a0) {
      s.have_a0 = true;
      s.a0_ns = s.chunk.arrival.ns;
    }
    s.chunk_due_ns =
        s.t0_ns + static_cast<int64_t>(static_cast<double>(s.chunk.arrival.ns - s.a0_ns) / s.speed);
    s.have_chunk = true;
  };

  while (!s.stop.load()) {
    // Commands from other threads.
    {
      std::unique_lock<std::mutex> lock(s.mu);
      if (s.cmd != 0) {
        const int cmd = s.cmd;
        const bool arg = s.cmd_arg;
        s.cmd = 0;
        lock.unlock();
        Status st = Status::Ok();
        // Taken before the pty appears: a driver polling for it may reopen it before OpenPty
        // returns, and its reconnect must not look earlier than the replug.
        const MonoTime replug_start = MonotonicNow();
        if (cmd == kCmdUnplug && plugged_) {
          ClosePty();
          s.answers.clear();
          plugged_ = false;
        } else if (cmd == kCmdReplug && !plugged_) {
          if (arg) emulator_.PowerCycle();
          st = OpenPty();
          if (st.ok()) plugged_ = true;
        }
        lock.lock();
        if (cmd == kCmdUnplug) ++s.counters.unplugs;
        if (cmd == kCmdReplug && st.ok()) {
          ++s.counters.replugs;
          s.replugged_at = replug_start;
        }
        s.cmd_status = st;
        s.cmd_done = true;
        s.cv.notify_all();
      }
    }

    // Send what is due: answers between frames, source chunks at their times.
    int64_t now = MonotonicNow().ns;
    pull();
    for (;;) {
      const bool answer_ready = plugged_ && !s.answers.empty() && s.answers.front().first <= now &&
                                s.tracker.at_boundary();
      const bool chunk_ready = s.have_chunk && s.chunk_due_ns <= now;
      if (answer_ready && (!chunk_ready || s.answers.front().first <= s.chunk_due_ns)) {
        write_all(s.answers.front().second);
        s.answers.pop_front();
      } else if (chunk_ready) {
        bool sent = false;
        if (plugged_) {
          if (emulator_.BaudMismatch(MonoTime{now}, host_baud())) {
            std::fill(s.chunk.bytes.begin(), s.chunk.bytes.end(), 0);  // noise at a wrong speed
          }
          sent = write_all(s.chunk.bytes);
          s.tracker.Push(s.chunk.bytes);
        }
        {
          std::lock_guard<std::mutex> lock(s.mu);
          ++(sent ? s.counters.chunks_sent : s.counters.chunks_lost);
        }
        s.have_chunk = false;
        pull();
      } else {
        break;
      }
    }

    // Wait for the host, a command, or the next due item.
    int64_t wait_ns = kMaxPollNs;
    if (s.have_chunk) wait_ns = std::min(wait_ns, s.chunk_due_ns - now);
    if (plugged_ && !s.answers.empty() && s.tracker.at_boundary()) {
      wait_ns = std::min(wait_ns, s.answers.front().first - now);
    }
    wait_ns = std::max<int64_t>(wait_ns, 0);
    pollfd fds[2] = {{s.wake[0], POLLIN, 0}, {plugged_ ? s.master : -1, POLLIN, 0}};
    const timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000),
                      static_cast<long>(wait_ns % 1'000'000'000)};
    const int rc = ::ppoll(fds, 2, &ts, nullptr);
    if (rc <= 0) continue;
    if (fds[0].revents & POLLIN) {
      char drain[64];
      while (::read(s.wake[0], drain, sizeof drain) > 0) {
      }
    }
    if (plugged_ && (fds[1].revents & POLLIN)) {
      const ssize_t n = ::read(s.master, buf.data(), buf.size());
      if (n > 0) {
        {
          std::lock_guard<std::mutex> lock(s.mu);
          s.counters.bytes_from_host += static_cast<uint64_t>(n);
        }
        emulator_.OnHostBytes({buf.data(), static_cast<size_t>(n)}, MonotonicNow(), host_baud());
      }
    }
  }
}

}  // namespace dgkit::hal
