// The spidev, libgpiod and SocketCAN backends. What can run without hardware runs always; tests
// that need a device skip with the reason when it is absent (DGKIT_TEST_SPIDEV=/dev/spidevB.C,
// DGKIT_TEST_GPIOCHIP=gpiochipN with DGKIT_TEST_GPIO_LINE=offset looped back,
// DGKIT_TEST_CAN=vcan0).
#include <linux/spi/spidev.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "dgkit/hal/real.hpp"

namespace dgkit::hal {
namespace {

const char* Env(const char* name) {
  const char* v = std::getenv(name);
  return (v && *v) ? v : nullptr;
}

TEST(Spidev, MessageRequestIsTheKernelMacrosValue) {
  EXPECT_EQ(SpiIocMessageRequest(1), static_cast<unsigned long>(SPI_IOC_MESSAGE(1)));
  EXPECT_EQ(SpiIocMessageRequest(29), static_cast<unsigned long>(SPI_IOC_MESSAGE(29)));
  EXPECT_EQ(SpiIocMessageRequest(64), static_cast<unsigned long>(SPI_IOC_MESSAGE(64)));
}

TEST(Spidev, TransfersAreOneCsCyclePerFrameWithTheStall) {
  uint8_t tx[6] = {0x7E, 0x00, 0x00, 0x00, 0x00, 0x00}, rx[6] = {};
  spi_ioc_transfer t[3];
  SpiWordTiming timing;
  timing.speed_hz = 1'000'000;
  timing.stall_us = 9;
  BuildSpidevTransfers(tx, rx, timing, t);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(t[i].len, 2u);
    EXPECT_EQ(t[i].tx_buf, reinterpret_cast<uintptr_t>(tx + 2 * i));
    EXPECT_EQ(t[i].rx_buf, reinterpret_cast<uintptr_t>(rx + 2 * i));
    EXPECT_EQ(t[i].speed_hz, 1'000'000u);
    EXPECT_EQ(t[i].delay_usecs, 9);
    EXPECT_EQ(t[i].bits_per_word, 8);
  }
  // CS released between frames; not "kept asserted" after the last one.
  EXPECT_EQ(t[0].cs_change, 1);
  EXPECT_EQ(t[1].cs_change, 1);
  EXPECT_EQ(t[2].cs_change, 0);
}

TEST(Spidev, MissingDeviceNamesThePath) {
  auto bus = SpidevBus::Open("/dev/spidev-dgkit-absent", 2'000'000);
  ASSERT_FALSE(bus.ok());
  EXPECT_EQ(bus.message().rfind("/dev/spidev-dgkit-absent: open:", 0), 0u) << bus.message();
}

TEST(Spidev, ReadsProdIdFromARealAdis16488) {
  const char* dev = Env("DGKIT_TEST_SPIDEV");
  if (!dev) GTEST_SKIP() << "no SPI device: set DGKIT_TEST_SPIDEV=/dev/spidevB.C with an ADIS16488";
  auto bus = SpidevBus::Open(dev, 1'000'000);
  ASSERT_TRUE(bus.ok()) << bus.message();
  // Page 0, then READ(PROD_ID=0x7E) and a dummy frame that clocks the answer out.
  const uint16_t tx[3] = {0x8000, 0x7E00, 0x0000};
  uint16_t rx[3] = {};
  ASSERT_TRUE((*bus)->Transfer16(tx, rx, {}).ok());
  EXPECT_EQ(rx[2], 0x4068);
}

TEST(Gpiod, MissingChipNamesIt) {
  const GpioLineConfig line{};
  auto ev = GpiodEdgeEvents::Open("gpiochip-dgkit-absent", {&line, 1}, "dgkit-test");
  ASSERT_FALSE(ev.ok());
  EXPECT_EQ(ev.message().rfind("gpiochip-dgkit-absent: open GPIO chip", 0), 0u) << ev.message();
}

TEST(Gpiod, TimestampsBothEdgesOfAGpioSimLine) {
  const char* chip = Env("DGKIT_TEST_GPIOCHIP");
  const char* offset = Env("DGKIT_TEST_GPIO_LINE");
  const char* pull = Env("DGKIT_TEST_GPIO_PULL");  // gpio-sim: .../sim_gpioN/pull
  if (!chip || !offset || !pull) {
    GTEST_SKIP() << "no simulated GPIO line: set DGKIT_TEST_GPIOCHIP, DGKIT_TEST_GPIO_LINE and "
                    "DGKIT_TEST_GPIO_PULL (gpio-sim's sim_gpioN/pull file; see docs/hal.md)";
  }
  GpioLineConfig line;
  line.id = 7;
  line.offset = static_cast<unsigned>(std::atoi(offset));
  line.rising = line.falling = true;
  auto ev = GpiodEdgeEvents::Open(chip, {&line, 1}, "dgkit-test");
  ASSERT_TRUE(ev.ok()) << ev.message();
  const MonoTime before = MonotonicNow();
  for (const char* level : {"pull-up", "pull-down"}) {
    FILE* f = std::fopen(pull, "w");
    ASSERT_NE(f, nullptr) << pull;
    std::fputs(level, f);
    std::fclose(f);
  }
  EdgeEvent out[16];
  size_t got = 0;
  for (int i = 0; i < 10 && got < 2; ++i) {
    auto n = (*ev)->Wait({out + got, 16 - got}, 100'000'000);
    ASSERT_TRUE(n.ok()) << n.message();
    got += *n;
  }
  ASSERT_EQ(got, 2u);
  EXPECT_EQ(out[0].edge, Edge::kRising);
  EXPECT_EQ(out[1].edge, Edge::kFalling);
  EXPECT_EQ(out[0].line, 7);
  EXPECT_EQ(out[1].sequence, out[0].sequence + 1);
  EXPECT_GE(out[0].kernel_time, before);
  EXPECT_GE(out[1].kernel_time, out[0].kernel_time);
}

TEST(SocketCan, MissingInterfaceNamesIt) {
  auto bus = SocketCanBus::Open("dgkitcan9");
  ASSERT_FALSE(bus.ok());
  EXPECT_EQ(bus.message().rfind("dgkitcan9: ", 0), 0u) << bus.message();
}

TEST(SocketCan, LoopsAFrameBackWithAMonotonicTimestamp) {
  const char* ifname = Env("DGKIT_TEST_CAN");
  if (!ifname) {
    const int fd = socket(PF_CAN, SOCK_RAW, 1);
    if (fd < 0) GTEST_SKIP() << "this kernel has no SocketCAN (socket(PF_CAN) failed)";
    close(fd);
    GTEST_SKIP() << "no CAN interface: set DGKIT_TEST_CAN=vcan0 (ip link add dev vcan0 type vcan)";
  }
  auto rx = SocketCanBus::Open(ifname);
  auto tx = SocketCanBus::Open(ifname);
  ASSERT_TRUE(rx.ok()) << rx.message();
  ASSERT_TRUE(tx.ok()) << tx.message();
  CanFrame f;
  f.id = 0x123;
  f.len = 4;
  f.data[0] = 0xDE;
  const MonoTime before = MonotonicNow();
  ASSERT_TRUE((*tx)->Write(f).ok());
  CanFrame got;
  auto r = (*rx)->Read(&got, 1'000'000'000);
  ASSERT_TRUE(r.ok() && *r);
  EXPECT_EQ(got.id, 0x123u);
  EXPECT_EQ(got.data[0], 0xDE);
  EXPECT_GE(got.receive_time.ns, before.ns - 1'000'000);
  EXPECT_LE(got.receive_time.ns, MonotonicNow().ns + 1'000'000);
  EXPECT_EQ(got.queue_drops, 0u);  // SO_RXQ_OVFL: nothing dropped on an idle vcan
}

}  // namespace
}  // namespace dgkit::hal
