// The sd_notify protocol (firmware/sd_notify.hpp) against a real datagram socket standing in for
// systemd's notification socket, by path and abstract name, with the sender's credentials checked
// as systemd checks them for NotifyAccess=main.
#include "dgkit/firmware/sd_notify.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

#include "fwdrivers/fwdrivers_test_util.hpp"

namespace dgkit::firmware {
namespace {

using testing::TempDir;

// A SOCK_DGRAM socket bound like systemd's (SO_PASSCRED on).
class FakeSystemd {
 public:
  // `name` is a path, or "@name" for an abstract socket.
  explicit FakeSystemd(const std::string& name) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, name.data(), name.size());
    socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    if (name[0] == '@') addr.sun_path[0] = '\0';
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), len), 0) << std::strerror(errno);
    const int on = 1;
    EXPECT_EQ(::setsockopt(fd_, SOL_SOCKET, SO_PASSCRED, &on, sizeof on), 0);
  }
  ~FakeSystemd() { ::close(fd_); }

  // The next datagram and its sender's pid ("" after 2 s).
  std::string Receive(pid_t* pid = nullptr) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) return "";
    char buf[4096];
    iovec iov{buf, sizeof buf};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(ucred))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, 0);
    if (n < 0) return "";
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_CREDENTIALS && pid) {
        ucred cred;
        std::memcpy(&cred, CMSG_DATA(c), sizeof cred);
        *pid = cred.pid;
      }
    }
    return std::string(buf, static_cast<size_t>(n));
  }

 private:
  int fd_ = -1;
};

TEST(SdNotify, ReadyWatchdogStatusStoppingOnAPathSocket) {
  TempDir dir("fw_notify");
  const std::string path = dir / "notify";
  FakeSystemd systemd(path);
  auto n = SdNotifier::Create(path);
  ASSERT_TRUE(n.ok()) << n.message();
  EXPECT_TRUE(n->enabled());
  ASSERT_TRUE(n->Ready("logging to /var/lib/dglogd/runs").ok());
  pid_t sender = 0;
  EXPECT_EQ(systemd.Receive(&sender), "READY=1\nSTATUS=logging to /var/lib/dglogd/runs");
  EXPECT_EQ(sender, ::getpid());  // what NotifyAccess=main checks
  ASSERT_TRUE(n->Watchdog().ok());
  EXPECT_EQ(systemd.Receive(), "WATCHDOG=1");
  ASSERT_TRUE(n->SetStatus("disk full\nREADY=1").ok());
  EXPECT_EQ(systemd.Receive(), "STATUS=disk full READY=1");  // one line, no smuggled assignment
  ASSERT_TRUE(n->Stopping().ok());
  EXPECT_EQ(systemd.Receive(), "STOPPING=1");
}

TEST(SdNotify, AbstractSocketNamedWithAt) {
  const std::string name = "@dgkit-sd-notify-test-" + std::to_string(::getpid());
  FakeSystemd systemd(name);
  auto n = SdNotifier::Create(name);
  ASSERT_TRUE(n.ok()) << n.message();
  ASSERT_TRUE(n->Ready().ok());
  EXPECT_EQ(systemd.Receive(), "READY=1");
}

TEST(SdNotify, FromEnvironment) {
  TempDir dir("fw_notify_env");
  const std::string path = dir / "notify";
  FakeSystemd systemd(path);
  ASSERT_EQ(::setenv("NOTIFY_SOCKET", path.c_str(), 1), 0);
  ASSERT_EQ(::setenv("WATCHDOG_USEC", "10000000", 1), 0);
  ASSERT_EQ(::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1), 0);
  auto n = SdNotifier::FromEnvironment();
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  ASSERT_TRUE(n.ok()) << n.message();
  ASSERT_TRUE(n->watchdog_ns().has_value());
  EXPECT_EQ(*n->watchdog_ns(), 10 * kNsPerSecond);
  ASSERT_TRUE(n->Watchdog().ok());
  EXPECT_EQ(systemd.Receive(), "WATCHDOG=1");
}

TEST(SdNotify, WithoutNotifySocketEveryCallIsANoOp) {
  auto n = SdNotifier::Create("");
  ASSERT_TRUE(n.ok());
  EXPECT_FALSE(n->enabled());
  EXPECT_TRUE(n->Ready().ok());
  EXPECT_TRUE(n->Watchdog().ok());
  EXPECT_FALSE(n->watchdog_ns().has_value());
}

TEST(SdNotify, WatchdogUsecParsingAndOwnership) {
  auto ok = ParseWatchdogUsec("2500000");
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, 2'500'000'000);
  for (const char* bad : {"", "0", "-5", "10s", " 100", "1e6", "9999999999999999999"}) {
    auto r = ParseWatchdogUsec(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.message(),
              "WATCHDOG_USEC='" + std::string(bad) + "': not a positive number of microseconds");
  }
  // The watchdog belongs to another process (a forked helper): not ours to ping.
  auto other = SdNotifier::Create("", "10000000", "1");
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(other->watchdog_ns().has_value());
  auto mine = SdNotifier::Create("", "10000000", std::to_string(::getpid()).c_str());
  ASSERT_TRUE(mine.ok());
  EXPECT_EQ(mine->watchdog_ns(), 10 * kNsPerSecond);
  auto no_pid = SdNotifier::Create("", "10000000", nullptr);
  ASSERT_TRUE(no_pid.ok());
  EXPECT_EQ(no_pid->watchdog_ns(), 10 * kNsPerSecond);
  auto garbage = SdNotifier::Create("", "ten", nullptr);
  ASSERT_FALSE(garbage.ok());
}

TEST(SdNotify, BadSocketNamesAndAMissingSocketAreErrorsNamingThem) {
  auto rel = SdNotifier::Create("run/notify");
  ASSERT_FALSE(rel.ok());
  EXPECT_EQ(rel.message(),
            "NOTIFY_SOCKET='run/notify': neither an absolute path nor an abstract '@' name");
  auto longer = SdNotifier::Create("/" + std::string(120, 'a'));
  ASSERT_FALSE(longer.ok());
  TempDir dir("fw_notify_missing");
  auto gone = SdNotifier::Create(dir / "nobody");
  ASSERT_TRUE(gone.ok());
  const Status st = gone->Ready();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message(), "sd_notify: send to " + (dir / "nobody") + ": No such file or directory");
}

}  // namespace
}  // namespace dgkit::firmware
