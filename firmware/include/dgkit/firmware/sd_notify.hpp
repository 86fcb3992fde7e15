// The systemd notification protocol, written out (docs/dglogd.md, "systemd and udev"): one
// datagram of newline-separated VAR=value lines to the AF_UNIX socket named by $NOTIFY_SOCKET
// (a path, or an abstract name written with a leading '@'). dglogd sends READY=1 once its drivers
// run, WATCHDOG=1 at half of $WATCHDOG_USEC while the writer makes progress, STATUS=... lines for
// `systemctl status`, and STOPPING=1 on SIGTERM. Without $NOTIFY_SOCKET (not started by systemd
// with Type=notify) every call is a successful no-op.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "dgkit/common/error.hpp"

namespace dgkit::firmware {

class SdNotifier {
 public:
  // From $NOTIFY_SOCKET, $WATCHDOG_USEC and $WATCHDOG_PID of this process.
  static Result<SdNotifier> FromEnvironment();
  // For tests and explicit use: `socket` as $NOTIFY_SOCKET would hold it ("" = disabled),
  // `watchdog_usec` / `watchdog_pid` as those variables would (nullptr = unset).
  static Result<SdNotifier> Create(std::string_view socket, const char* watchdog_usec = nullptr,
                                   const char* watchdog_pid = nullptr);

  bool enabled() const { return !socket_.empty(); }
  // The watchdog period systemd expects pings within (WatchdogSec=), when it applies to this
  // process; dglogd pings every half of it.
  std::optional<int64_t> watchdog_ns() const { return watchdog_ns_; }

  // One datagram with `state` (e.g. "READY=1\nSTATUS=logging"). No-op when disabled.
  Status Notify(std::string_view state) const;
  Status Ready(std::string_view status = {}) const;
  Status Watchdog() const { return Notify("WATCHDOG=1"); }
  Status SetStatus(std::string_view status) const;
  Status Stopping() const { return Notify("STOPPING=1"); }

 private:
  std::string socket_;  // as given; '@' = abstract
  std::optional<int64_t> watchdog_ns_;
};

// $WATCHDOG_USEC as nanoseconds: a positive decimal integer (systemd writes e.g. "10000000");
// anything else is an error naming the variable and the value.
Result<int64_t> ParseWatchdogUsec(std::string_view text);

}  // namespace dgkit::firmware
