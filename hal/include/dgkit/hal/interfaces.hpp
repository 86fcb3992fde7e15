// The hardware abstraction of dglogd (design guide, "Firmware shape"; issue 4).
//
// Drivers and the pipeline see only these interfaces, so the same daemon runs on real devices
// (termios, spidev, libgpiod, SocketCAN, libusb) and on the simulated HAL (a virtual clock with
// device emulators fed by dgsim streams or a recorded log). Every capture time is MonoTime, the
// logger's CLOCK_MONOTONIC (or the virtual clock standing in for it).
//
// Calls return Status/Result with a message naming the device; none throws.
#pragma once

#include <cstdint>
#include <span>

#include "dgkit/common/error.hpp"
#include "dgkit/common/log_format.hpp"
#include "dgkit/common/time.hpp"

namespace dgkit::hal {

// MonoTime now, and sleeping until a MonoTime. The real clock is CLOCK_MONOTONIC; the simulated
// one advances only when every source waits, which lets replay run faster than real time.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual MonoTime Now() = 0;
  virtual void SleepUntil(MonoTime t) = 0;
  // A thread that will wait on this clock announces itself before it starts, and leaves when
  // it ends. The real clock ignores this; the virtual clock advances time only when every
  // participant waits (hal/sim.hpp).
  virtual void AddParticipant() {}
  virtual void RemoveParticipant() {}
};

// A serial or USB byte stream (u-blox, MMQ-G).
class ByteStream {
 public:
  virtual ~ByteStream() = default;
  // Reads what is available, waiting at most timeout_ns for the first byte. Returns the number
  // of bytes (0 on timeout) and sets *capture to the time the read returned. An error means the
  // device is gone (unplugged, closed): the caller counts it and calls Reopen().
  virtual Result<size_t> Read(std::span<uint8_t> buffer, int64_t timeout_ns, MonoTime* capture) = 0;
  virtual Status Write(std::span<const uint8_t> data) = 0;
  // Changes the line speed (ignored by USB CDC devices, which have none).
  virtual Status SetBaud(uint32_t baud) = 0;
  // Closes and opens the device again; fails while the device is absent.
  virtual Status Reopen() = 0;
  virtual const char* name() const = 0;
  // True when no byte will ever come again: a replayed stream that has ended. Real devices: never.
  virtual bool exhausted() const { return false; }
};

// True when `baud` is one of the standard serial speeds dgkit supports (9600 .. 921600).
bool IsSupportedBaud(uint32_t baud);

// One full-duplex transfer of 16-bit words, each word its own chip-select cycle when
// cs_change_between_words is set (the ADIS16488 framing), with a stall after each word.
struct SpiWordTiming {
  uint32_t speed_hz = 2'000'000;
  uint16_t stall_us = 10;  // CS high between words
  bool cs_change_between_words = true;
};

class SpiBus {
 public:
  virtual ~SpiBus() = default;
  // tx and rx have the same length; rx[i] is what the device clocked out during tx[i].
  virtual Status Transfer16(std::span<const uint16_t> tx, std::span<uint16_t> rx,
                            const SpiWordTiming& timing) = 0;
  virtual const char* name() const = 0;
};

// The log format's edge values (one definition: common/log_format.hpp).
using Edge = log::Edge;

struct EdgeEvent {
  uint16_t line = 0;  // the configured line's id (not necessarily the chip offset)
  Edge edge = Edge::kRising;
  MonoTime kernel_time;   // the kernel's timestamp of the edge (CLOCK_MONOTONIC for gpiod v1)
  uint64_t sequence = 0;  // per-line count of edges seen by this process (gaps = kernel drops
                          // where the kernel tells; the v1 uAPI does not, see docs)
};

// GPIO input edges (PPS, DR, camera trigger, hot-shoe).
class EdgeEvents {
 public:
  virtual ~EdgeEvents() = default;
  // Waits at most timeout_ns, then returns every queued event (up to out.size()), oldest first.
  virtual Result<size_t> Wait(std::span<EdgeEvent> out, int64_t timeout_ns) = 0;
  virtual const char* name() const = 0;
  // True when no event will ever come again: a replayed source that has ended. Real lines: never.
  virtual bool exhausted() const { return false; }
};

class GpioOutput {
 public:
  virtual ~GpioOutput() = default;
  virtual Status Set(bool high) = 0;
  virtual const char* name() const = 0;
};

struct CanFrame {
  uint32_t id = 0;    // with the SocketCAN flags: bit 31 EFF, bit 30 RTR, bit 29 ERR
  uint8_t len = 0;    // 0..8 (classic) or 0..64 (FD)
  uint8_t flags = 0;  // bit 0: CAN FD frame
  uint8_t data[64] = {};
  MonoTime receive_time;  // kernel receive timestamp
  // Frames the kernel dropped from this socket's receive queue since it was opened, as of this
  // frame (SocketCAN SO_RXQ_OVFL; cumulative, wraps at 2^32); 0 when the backend cannot tell.
  uint32_t queue_drops = 0;
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Returns true with a frame, false on timeout.
  virtual Result<bool> Read(CanFrame* frame, int64_t timeout_ns) = 0;
  virtual Status Write(const CanFrame& frame) = 0;
  virtual const char* name() const = 0;
  // True when no frame will ever come again: a replayed bus that has ended. Real buses: never.
  virtual bool exhausted() const { return false; }
};

}  // namespace dgkit::hal
