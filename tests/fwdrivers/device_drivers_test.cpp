// The GPIO and CAN drivers on the real backends (libgpiod 1.6, SocketCAN) and the real clock.
// Device tests skip with the reason when the device is absent (docs/hal.md, "Device tests"):
//   GPIO input : DGKIT_TEST_GPIOCHIP, DGKIT_TEST_GPIO_LINE, DGKIT_TEST_GPIO_PULL (gpio-sim's
//                .../sim_gpioN/pull of that line)
//   GPIO output: DGKIT_TEST_GPIOCHIP, DGKIT_TEST_GPIO_OUT_LINE, DGKIT_TEST_GPIO_OUT_VALUE
//                (gpio-sim's .../sim_gpioM/value of that line)
//   CAN        : DGKIT_TEST_CAN=vcan0
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "dgkit/firmware/gpio_driver.hpp"
#include "dgkit/hal/gpiod_output.hpp"
#include "dgkit/hal/real.hpp"
#include "fwdrivers/fwdrivers_test_util.hpp"

namespace dgkit::firmware {
namespace {

using testing::ReadLog;
using testing::RunDrivers;
using testing::TempDir;

const char* Env(const char* name) {
  const char* v = std::getenv(name);
  return (v && *v) ? v : nullptr;
}

TEST(GpiodOutput, MissingChipNamesIt) {
  auto out = hal::GpiodOutput::Open("gpiochip-dgkit-absent", 0, false, "dgkit-test");
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.message().rfind("gpiochip-dgkit-absent: open GPIO chip", 0), 0u) << out.message();
}

TEST(GpiodOutput, DrivesAGpioSimLine) {
  const char* chip = Env("DGKIT_TEST_GPIOCHIP");
  const char* offset = Env("DGKIT_TEST_GPIO_OUT_LINE");
  const char* value = Env("DGKIT_TEST_GPIO_OUT_VALUE");
  if (!chip || !offset || !value) {
    GTEST_SKIP() << "no simulated GPIO output: set DGKIT_TEST_GPIOCHIP, DGKIT_TEST_GPIO_OUT_LINE "
                    "and DGKIT_TEST_GPIO_OUT_VALUE (gpio-sim's sim_gpioN/value; docs/hal.md)";
  }
  auto out =
      hal::GpiodOutput::Open(chip, static_cast<unsigned>(std::atoi(offset)), false, "dgkit-test");
  ASSERT_TRUE(out.ok()) << out.message();
  auto read_value = [&] {
    std::ifstream in(value);
    int v = -1;
    in >> v;
    return v;
  };
  EXPECT_EQ(read_value(), 0);  // requested inactive
  ASSERT_TRUE((*out)->Set(true).ok());
  EXPECT_EQ(read_value(), 1);
  ASSERT_TRUE((*out)->Set(false).ok());
  EXPECT_EQ(read_value(), 0);
}

// A burst of 64 edges through the real kernel path: gpio-sim line, v1 line events, the driver,
// the pipeline, the log.
TEST(GpioInputDriverDevice, BurstOnAGpioSimLineIsLoggedCompletely) {
  const char* chip = Env("DGKIT_TEST_GPIOCHIP");
  const char* offset = Env("DGKIT_TEST_GPIO_LINE");
  const char* pull = Env("DGKIT_TEST_GPIO_PULL");
  if (!chip || !offset || !pull) {
    GTEST_SKIP() << "no simulated GPIO line: set DGKIT_TEST_GPIOCHIP, DGKIT_TEST_GPIO_LINE and "
                    "DGKIT_TEST_GPIO_PULL (gpio-sim's sim_gpioN/pull file; see docs/hal.md)";
  }
  hal::GpioLineConfig line;
  line.id = 4;
  line.offset = static_cast<unsigned>(std::atoi(offset));
  line.rising = true;
  line.falling = false;
  auto events = hal::GpiodEdgeEvents::Open(chip, {&line, 1}, "dgkit-test");
  ASSERT_TRUE(events.ok()) << events.message();
  GpioInputDriverOptions o;
  o.name = "trigger";
  o.role = GpioRole::kTrigger;
  o.source = 4;
  o.line_id = 4;
  GpioInputDriver drv(o, events->get());
  hal::MonotonicClock clock;
  TempDir dir("fw_gpio_dev");
  std::atomic<bool> stop{false};
  const MonoTime before = hal::MonotonicNow();
  RunDrivers(&clock, {&drv}, dir / "run", &stop, [&] {
    for (int k = 0; k < 64; ++k) {
      for (const char* level : {"pull-up", "pull-down"}) {
        FILE* f = std::fopen(pull, "w");
        if (!f) return;
        std::fputs(level, f);
        std::fclose(f);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop = true;
  });
  const MonoTime after = hal::MonotonicNow();
  const auto recs = ReadLog(dir / "run").Of(4, log::RecordType::kGpioEvent);
  // Never silent: an edge the v1 kernel dropped leaves a full-queue count behind.
  if (recs.size() < 64) {
    EXPECT_GT(drv.counters().queue_full, 0u) << recs.size() << " edges";
  }
  EXPECT_EQ(recs.size(), 64u) << "queue_full " << drv.counters().queue_full;
  int64_t last = before.ns;
  for (const auto& r : recs) {
    auto e = log::GpioEvent::Decode(r.payload);
    ASSERT_TRUE(e.ok());
    EXPECT_EQ(r.capture_ns, e->kernel_time.ns);
    EXPECT_GE(e->kernel_time.ns, last);
    EXPECT_LE(e->kernel_time.ns, after.ns);
    last = e->kernel_time.ns;
  }
}

TEST(CanDriverDevice, LogsFramesFromAVcanInterface) {
  const char* ifname = Env("DGKIT_TEST_CAN");
  if (!ifname) {
    const int fd = ::socket(PF_CAN, SOCK_RAW, 1);
    if (fd < 0) GTEST_SKIP() << "this kernel has no SocketCAN (socket(PF_CAN) failed)";
    ::close(fd);
    GTEST_SKIP() << "no CAN interface: set DGKIT_TEST_CAN=vcan0 (ip link add dev vcan0 type vcan)";
  }
  auto rx = hal::SocketCanBus::Open(ifname);
  auto tx = hal::SocketCanBus::Open(ifname);
  ASSERT_TRUE(rx.ok()) << rx.message();
  ASSERT_TRUE(tx.ok()) << tx.message();
  CanDriverOptions o;
  o.source = 10;
  o.interface = ifname;
  CanDriver drv(o, rx->get());
  hal::MonotonicClock clock;
  TempDir dir("fw_can_dev");
  std::atomic<bool> stop{false};
  std::vector<int64_t> sent_after;
  RunDrivers(&clock, {&drv}, dir / "run", &stop, [&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the driver is reading
    for (uint32_t k = 0; k < 100; ++k) {
      hal::CanFrame f;
      f.id = 0x100 + k;
      f.len = 2;
      f.data[0] = static_cast<uint8_t>(k);
      sent_after.push_back(hal::MonotonicNow().ns);
      if (!(*tx)->Write(f).ok()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop = true;
  });
  const auto recs = ReadLog(dir / "run").Of(10, log::RecordType::kCanFrame);
  ASSERT_EQ(recs.size(), 100u);
  for (size_t k = 0; k < recs.size(); ++k) {
    auto c = log::CanFrame::Decode(recs[k].payload);
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(c->can_id, 0x100 + k);
    EXPECT_EQ(recs[k].capture_ns, c->rx_timestamp_ns);
    // SO_TIMESTAMPNS mapped to MonoTime: after the write was started (1 ms for the mapping).
    EXPECT_GE(c->rx_timestamp_ns, sent_after[k] - 1'000'000);
  }
}

}  // namespace
}  // namespace dgkit::firmware
