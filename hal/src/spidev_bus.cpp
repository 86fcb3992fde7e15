#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "dgkit/hal/real.hpp"

namespace dgkit::hal {
namespace {

// Transfers per ioctl: SPI_IOC_MESSAGE's size field limits a message to 511 transfers; 64 keeps
// the kernel's copy small.
constexpr size_t kTransfersPerMessage = 64;

Status Errno(const std::string& path, const char* what) {
  return Status::Error(path + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

unsigned long SpiIocMessageRequest(size_t n) {
  return _IOC(_IOC_WRITE, SPI_IOC_MAGIC, 0, SPI_MSGSIZE(n));
}

void BuildSpidevTransfers(std::span<const uint8_t> tx_bytes, std::span<uint8_t> rx_bytes,
                          const SpiWordTiming& timing, std::span<spi_ioc_transfer> out) {
  const size_t frames = out.size();
  for (size_t i = 0; i < frames; ++i) {
    spi_ioc_transfer& t = out[i];
    std::memset(&t, 0, sizeof t);
    t.tx_buf = reinterpret_cast<uintptr_t>(tx_bytes.data() + 2 * i);
    t.rx_buf = reinterpret_cast<uintptr_t>(rx_bytes.data() + 2 * i);
    t.len = 2;
    t.speed_hz = timing.speed_hz;
    t.bits_per_word = 8;
    t.delay_usecs = timing.stall_us;
    // Release CS after each frame; on the message's last transfer the flag would mean the
    // opposite (keep CS asserted), and the end of the message releases CS anyway.
    t.cs_change = (timing.cs_change_between_words && i + 1 < frames) ? 1 : 0;
  }
}

Result<std::unique_ptr<SpidevBus>> SpidevBus::Open(const std::string& path, uint32_t max_speed_hz) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return Errno(path, "open");
  uint8_t mode = SPI_MODE_3;
  uint8_t bits = 8;
  if (ioctl(fd, SPI_IOC_WR_MODE, &mode) < 0 || ioctl(fd, SPI_IOC_WR_BITS_PER_WORD, &bits) < 0 ||
      ioctl(fd, SPI_IOC_WR_MAX_SPEED_HZ, &max_speed_hz) < 0) {
    const Status st = Errno(path, "configure SPI mode 3");
    ::close(fd);
    return st;
  }
  return std::unique_ptr<SpidevBus>(new SpidevBus(path, fd));
}

SpidevBus::~SpidevBus() {
  ::close(fd_);
}

Status SpidevBus::Transfer16(std::span<const uint16_t> tx, std::span<uint16_t> rx,
                             const SpiWordTiming& timing) {
  if (tx.size() != rx.size()) return Status::Error(path_ + ": tx and rx lengths differ");
  uint8_t tx_bytes[2 * kTransfersPerMessage];
  uint8_t rx_bytes[2 * kTransfersPerMessage];
  spi_ioc_transfer transfers[kTransfersPerMessage];
  for (size_t begin = 0; begin < tx.size(); begin += kTransfersPerMessage) {
    const size_t n = std::min(kTransfersPerMessage, tx.size() - begin);
    for (size_t i = 0; i < n; ++i) {
      tx_bytes[2 * i] = static_cast<uint8_t>(tx[begin + i] >> 8);
      tx_bytes[2 * i + 1] = static_cast<uint8_t>(tx[begin + i]);
    }
    BuildSpidevTransfers({tx_bytes, 2 * n}, {rx_bytes, 2 * n}, timing, {transfers, n});
    if (ioctl(fd_, SpiIocMessageRequest(n), transfers) < 0) return Errno(path_, "SPI_IOC_MESSAGE");
    for (size_t i = 0; i < n; ++i) {
      rx[begin + i] = static_cast<uint16_t>((rx_bytes[2 * i] << 8) | rx_bytes[2 * i + 1]);
    }
  }
  return Status::Ok();
}

}  // namespace dgkit::hal
