#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "dgkit/hal/real.hpp"

namespace dgkit::hal {
namespace {

Status Errno(const std::string& name, const char* what) {
  return Status::Error(name + ": " + what + ": " + std::strerror(errno));
}

int64_t RealtimeMinusMonotonicNs() {
  timespec r{}, m{};
  clock_gettime(CLOCK_REALTIME, &r);
  clock_gettime(CLOCK_MONOTONIC, &m);
  return (static_cast<int64_t>(r.tv_sec) - m.tv_sec) * kNsPerSecond + (r.tv_nsec - m.tv_nsec);
}

}  // namespace

Result<std::unique_ptr<SocketCanBus>> SocketCanBus::Open(const std::string& interface) {
  if (interface.size() >= IFNAMSIZ) return Status::Error(interface + ": interface name too long");
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return Errno(interface, "socket(PF_CAN)");
  auto fail = [&](const char* what) {
    const Status st = Errno(interface, what);
    ::close(fd);
    return st;
  };
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return fail("no such CAN interface");
  const int on = 1;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
    return fail("enable CAN FD frames");
  }
  if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) {
    return fail("SO_TIMESTAMPNS");
  }
  // The receive queue's drop counter with every frame: a reader too slow for the bus loses
  // frames in the kernel, and this is the only place that says how many.
  if (setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    return fail("SO_RXQ_OVFL");
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail("bind");
  return std::unique_ptr<SocketCanBus>(new SocketCanBus(interface, fd));
}

SocketCanBus::~SocketCanBus() {
  ::close(fd_);
}

Result<bool> SocketCanBus::Read(CanFrame* frame, int64_t timeout_ns) {
  pollfd pfd{fd_, POLLIN, 0};
  int rc;
  do {
    rc = ::poll(&pfd, 1, static_cast<int>((timeout_ns + 999'999) / 1'000'000));
  } while (rc < 0 && errno == EINTR);
  if (rc < 0) return Errno(interface_, "poll");
  if (rc == 0) return false;
  canfd_frame raw{};
  iovec iov{&raw, sizeof raw};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, 0);
  if (n < 0) return Errno(interface_, "recvmsg");
  const int64_t offset = RealtimeMinusMonotonicNs();
  if (n != CAN_MTU && n != CANFD_MTU) {
    return Status::Error(interface_ + ": unexpected frame size " + std::to_string(n));
  }
  frame->id = raw.can_id;
  frame->flags = (n == CANFD_MTU) ? 1 : 0;
  frame->len = raw.len;
  std::memcpy(frame->data, raw.data, std::min<size_t>(raw.len, sizeof frame->data));
  frame->receive_time = MonotonicNow();
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts;
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      frame->receive_time =
          MonoTime{static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec - offset};
    } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&frame->queue_drops, CMSG_DATA(c), sizeof frame->queue_drops);
    }
  }
  return true;
}

Status SocketCanBus::Write(const CanFrame& frame) {
  canfd_frame raw{};
  raw.can_id = frame.id;
  raw.len = frame.len;
  std::memcpy(raw.data, frame.data, std::min<size_t>(frame.len, sizeof raw.data));
  const size_t size = (frame.flags & 1) ? CANFD_MTU : CAN_MTU;
  if ((frame.flags & 1) == 0 && frame.len > 8) {
    return Status::Error(interface_ + ": classic CAN frame longer than 8 bytes");
  }
  if (::write(fd_, &raw, size) != static_cast<ssize_t>(size)) return Errno(interface_, "write");
  return Status::Ok();
}

}  // namespace dgkit::hal
