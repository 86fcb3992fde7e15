#include "dgkit/firmware/sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace dgkit::firmware {

Result<int64_t> ParseWatchdogUsec(std::string_view text) {
  const std::string shown = "WATCHDOG_USEC='" + std::string(text) + "'";
  if (text.empty() || text.size() > 15) {
    return Status::Error(shown + ": not a positive number of microseconds");
  }
  int64_t usec = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return Status::Error(shown + ": not a positive number of microseconds");
    usec = usec * 10 + (c - '0');
  }
  if (usec <= 0) return Status::Error(shown + ": not a positive number of microseconds");
  return usec * 1000;
}

Result<SdNotifier> SdNotifier::FromEnvironment() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  return Create(socket ? socket : "", std::getenv("WATCHDOG_USEC"), std::getenv("WATCHDOG_PID"));
}

Result<SdNotifier> SdNotifier::Create(std::string_view socket, const char* watchdog_usec,
                                      const char* watchdog_pid) {
  SdNotifier n;
  if (!socket.empty()) {
    if (socket[0] != '/' && socket[0] != '@') {
      return Status::Error("NOTIFY_SOCKET='" + std::string(socket) +
                           "': neither an absolute path nor an abstract '@' name");
    }
    if (socket.size() >= sizeof(sockaddr_un{}.sun_path)) {
      return Status::Error("NOTIFY_SOCKET='" + std::string(socket) + "': longer than " +
                           std::to_string(sizeof(sockaddr_un{}.sun_path) - 1) + " bytes");
    }
    n.socket_ = std::string(socket);
  }
  if (watchdog_usec) {
    // The watchdog is this process's only if WATCHDOG_PID, when set, names it.
    bool ours = true;
    if (watchdog_pid && *watchdog_pid) {
      ours = std::string_view(watchdog_pid) == std::to_string(::getpid());
    }
    if (ours) {
      Result<int64_t> ns = ParseWatchdogUsec(watchdog_usec);
      if (!ns.ok()) return ns.status();
      n.watchdog_ns_ = *ns;
    }
  }
  return n;
}

Status SdNotifier::Notify(std::string_view state) const {
  if (socket_.empty()) return Status::Ok();
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, socket_.data(), socket_.size());
  socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + socket_.size());
  if (socket_[0] == '@') {
    addr.sun_path[0] = '\0';  // abstract: the name is the bytes after the NUL, not terminated
  } else {
    len += 1;  // the path's terminating NUL
  }
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Status::Error("sd_notify: socket: " + std::string(std::strerror(errno)));
  ssize_t n;
  do {
    // Never block the daemon on its supervisor: a full queue is an error, not a wait.
    n = ::sendto(fd, state.data(), state.size(), MSG_NOSIGNAL | MSG_DONTWAIT,
                 reinterpret_cast<const sockaddr*>(&addr), len);
  } while (n < 0 && errno == EINTR);
  const int err = errno;
  ::close(fd);
  if (n < 0) {
    return Status::Error("sd_notify: send to " + socket_ + ": " + std::strerror(err));
  }
  if (static_cast<size_t>(n) != state.size()) {
    return Status::Error("sd_notify: send to " + socket_ + ": short datagram");
  }
  return Status::Ok();
}

namespace {
// One line: a newline would start another assignment.
std::string OneLine(std::string_view text) {
  std::string line(text);
  for (char& c : line) {
    if (c == '\n') c = ' ';
  }
  return line;
}
}  // namespace

Status SdNotifier::Ready(std::string_view status) const {
  if (status.empty()) return Notify("READY=1");
  return Notify("READY=1\nSTATUS=" + OneLine(status));
}

Status SdNotifier::SetStatus(std::string_view status) const {
  return Notify("STATUS=" + OneLine(status));
}

}  // namespace dgkit::firmware
