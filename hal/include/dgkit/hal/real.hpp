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

}  // namespace dgkit::hal

struct spi_ioc_transfer;  // <linux/spi/spidev.h>

namespace dgkit::hal {

// spidev (e.g. /dev/spidev0.0) in SPI mode 3 (CPOL=1, CPHA=1, the ADIS16488's), 8-bit words sent
// MSB first so that each 16-bit frame is two bytes on the wire, one chip-select cycle per frame.
class SpidevBus final : public SpiBus {
 public:
  static Result<std::unique_ptr<SpidevBus>> Open(const std::string& path, uint32_t max_speed_hz);
  ~SpidevBus() override;
  Status Transfer16(std::span<const uint16_t> tx, std::span<uint16_t> rx,
                    const SpiWordTiming& timing) override;
  const char* name() const override { return path_.c_str(); }

 private:
  SpidevBus(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  std::string path_;
  int fd_;
};

// The spidev transfer list for 16-bit frames: one transfer of 2 bytes per frame, CS released
// and `stall_us` waited after each. spidev's cs_change on a message's last transfer means "keep
// CS asserted", so it is set on every transfer but the last. Exposed for tests; the byte
// buffers hold big-endian frames and must outlive the ioctl.
void BuildSpidevTransfers(std::span<const uint8_t> tx_bytes, std::span<uint8_t> rx_bytes,
                          const SpiWordTiming& timing, std::span<spi_ioc_transfer> out);
// The ioctl request of a message of n transfers: SPI_IOC_MESSAGE(n) without the macro's
// variable-length array type, which clang rejects for a run-time n.
unsigned long SpiIocMessageRequest(size_t n);

// GPIO input lines through libgpiod 1.6 (v1 uAPI): each line requested for its edges, events
// read in batches as soon as the fd is readable (the v1 kernel queue holds 16 events per line
// and drops the newest when full, silently: drain promptly). Kernel timestamps are
// CLOCK_MONOTONIC on Linux >= 5.7.
struct GpioLineConfig {
  uint16_t id = 0;       // the id logged with each event
  unsigned offset = 0;   // line offset on the chip
  bool rising = true;    // request rising edges
  bool falling = false;  // request falling edges
  bool active_low = false;
};
class GpiodEdgeEvents final : public EdgeEvents {
 public:
  // chip: a name ("gpiochip0"), a path, a number or a label (gpiod_chip_open_lookup).
  static Result<std::unique_ptr<GpiodEdgeEvents>> Open(const std::string& chip,
                                                       std::span<const GpioLineConfig> lines,
                                                       const std::string& consumer);
  ~GpiodEdgeEvents() override;
  Result<size_t> Wait(std::span<EdgeEvent> out, int64_t timeout_ns) override;
  const char* name() const override { return chip_name_.c_str(); }

 private:
  struct Impl;
  explicit GpiodEdgeEvents(std::unique_ptr<Impl> impl, std::string chip_name);
  std::unique_ptr<Impl> impl_;
  std::string chip_name_;
};

// SocketCAN raw socket (classic and FD frames). The kernel stamps received frames with
// SO_TIMESTAMPNS, which is CLOCK_REALTIME; each stamp is mapped to MonoTime with the
// realtime-minus-monotonic offset read right after the receive (docs: a clock step between the
// two reads would show as a jump of that size).
class SocketCanBus final : public CanBus {
 public:
  static Result<std::unique_ptr<SocketCanBus>> Open(const std::string& interface);
  ~SocketCanBus() override;
  Result<bool> Read(CanFrame* frame, int64_t timeout_ns) override;
  Status Write(const CanFrame& frame) override;
  const char* name() const override { return interface_.c_str(); }

 private:
  SocketCanBus(std::string interface, int fd) : interface_(std::move(interface)), fd_(fd) {}
  std::string interface_;
  int fd_;
};

}  // namespace dgkit::hal
