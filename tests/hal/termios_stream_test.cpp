// The termios backend, for real, on a pseudo-terminal pair (design guide, "Tests").
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "dgkit/hal/real.hpp"

namespace dgkit::hal {
namespace {

struct Pty {
  int master = -1, slave = -1;
  std::string slave_path;
  Pty() {
    char name[256] = {};
    if (openpty(&master, &slave, name, nullptr, nullptr) == 0) slave_path = name;
  }
  ~Pty() {
    if (slave >= 0) close(slave);
    if (master >= 0) close(master);
  }
};

std::vector<uint8_t> ReadAll(ByteStream& s, size_t want) {
  std::vector<uint8_t> got;
  uint8_t buf[512];
  for (int i = 0; i < 100 && got.size() < want; ++i) {
    MonoTime t;
    Result<size_t> n = s.Read(buf, 20'000'000, &t);
    if (!n.ok()) break;
    got.insert(got.end(), buf, buf + *n);
  }
  return got;
}

TEST(TermiosStream, MovesBytesBothWaysInRawMode) {
  Pty pty;
  ASSERT_FALSE(pty.slave_path.empty());
  auto s = TermiosStream::Open(pty.slave_path, 115200);
  ASSERT_TRUE(s.ok()) << s.message();
  // Raw mode: every byte value passes unchanged, including CR, LF, XON/XOFF and ^C.
  std::vector<uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[i] = static_cast<uint8_t>(i);
  ASSERT_EQ(write(pty.master, all.data(), all.size()), 256);
  const MonoTime before = MonotonicNow();
  EXPECT_EQ(ReadAll(**s, 256), all);
  const uint8_t ubx[] = {0xB5, 0x62, 0x06, 0x00, 0x00, 0x00, 0x06, 0x18};
  ASSERT_TRUE((*s)->Write(ubx).ok());
  uint8_t back[8] = {};
  pollfd pfd{pty.master, POLLIN, 0};
  ASSERT_EQ(poll(&pfd, 1, 1000), 1);
  ASSERT_EQ(read(pty.master, back, 8), 8);
  EXPECT_EQ(std::vector<uint8_t>(back, back + 8), std::vector<uint8_t>(ubx, ubx + 8));
  EXPECT_GE(MonotonicNow(), before);
}

TEST(TermiosStream, TimesOutWithZeroBytes) {
  Pty pty;
  auto s = TermiosStream::Open(pty.slave_path, 9600);
  ASSERT_TRUE(s.ok()) << s.message();
  uint8_t buf[16];
  MonoTime capture;
  const MonoTime t0 = MonotonicNow();
  Result<size_t> n = (*s)->Read(buf, 30'000'000, &capture);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);
  EXPECT_GE(capture - t0, 29'000'000);  // waited about the timeout
}

TEST(TermiosStream, BaudSwitchingAndValidation) {
  Pty pty;
  auto s = TermiosStream::Open(pty.slave_path, 9600);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE((*s)->SetBaud(460800).ok());
  const Status bad = (*s)->SetBaud(12345);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("unsupported baud rate 12345"), std::string::npos);
  auto refused = TermiosStream::Open(pty.slave_path, 1234);
  EXPECT_FALSE(refused.ok());
}

TEST(TermiosStream, HangUpIsAnErrorAndReopenFailsWhileAbsent) {
  auto* pty = new Pty;
  const std::string path = pty->slave_path;
  auto s = TermiosStream::Open(path, 115200);
  ASSERT_TRUE(s.ok());
  close(pty->slave);
  pty->slave = -1;
  delete pty;  // closes the master: the device is gone
  uint8_t buf[16];
  MonoTime t;
  Result<size_t> n = (*s)->Read(buf, 100'000'000, &t);
  EXPECT_FALSE(n.ok());
  EXPECT_FALSE((*s)->is_open());
  const Status again = (*s)->Reopen();
  EXPECT_FALSE(again.ok());
  EXPECT_NE(again.message().find(path), std::string::npos) << again.message();
}

TEST(TermiosStream, MissingDeviceNamesThePath) {
  auto s = TermiosStream::Open("/dev/does-not-exist-dgkit", 115200);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().rfind("/dev/does-not-exist-dgkit: open: ", 0), 0u) << s.message();
}

}  // namespace
}  // namespace dgkit::hal
