// Simulated backends of the HAL (docs/hal.md, "Simulation and replay"): a virtual clock and
// device emulators fed with pre-recorded or simulated event streams, so that dglogd's unchanged
// drivers and pipeline run faster than real time (hardware-in-the-loop replay).
//
// Time model: every thread that takes part (the device threads and the writer) is a
// *participant* of the VirtualClock. Virtual time stands still while any participant runs, and
// jumps to the earliest wake-up time once all of them wait in SleepUntil(). Sim devices know the
// times of their future events, so every blocking call becomes SleepUntil(min(next event,
// timeout)). Nothing is lost to scheduling: a replay gives the same records on any machine.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "dgkit/common/adis16488.hpp"
#include "dgkit/hal/interfaces.hpp"

namespace dgkit::hal {

class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(MonoTime start) : now_(start) {}
  MonoTime Now() override;
  // Blocks the calling participant until virtual time >= t (returns at once if it already is,
  // or after Stop()).
  void SleepUntil(MonoTime t) override;
  // Participants are counted, not tied to threads: add each before it can first wait (e.g. from
  // the thread that starts it), remove it when it ends (which may let time advance).
  void AddParticipant() override;
  void RemoveParticipant() override;
  // Wakes every waiter; later SleepUntil calls return at once. For shutdown.
  void Stop();
  bool stopped() const;
  int participants() const;

 private:
  void AdvanceLocked();
  mutable std::mutex mu_;
  MonoTime now_;
  int participants_ = 0;
  // Wake time -> the waiter's own condition variable: an advance wakes only the threads due.
  std::multimap<int64_t, std::condition_variable*> waiting_;
  int blocked_ = 0;
  bool stopped_ = false;
};

// GPIO edges at known times: Wait returns each event once virtual time has reached its kernel
// time, with exactly that timestamp. Events must be sorted by time.
class SimEdgeEvents final : public EdgeEvents {
 public:
  SimEdgeEvents(VirtualClock* clock, std::vector<EdgeEvent> events, std::string name);
  Result<size_t> Wait(std::span<EdgeEvent> out, int64_t timeout_ns) override;
  const char* name() const override { return name_.c_str(); }
  bool exhausted() const override { return next_ >= events_.size(); }

 private:
  VirtualClock* clock_;
  std::vector<EdgeEvent> events_;
  size_t next_ = 0;
  std::string name_;
};

// A byte stream whose bytes arrive at known times; what the driver writes goes to `on_write`
// (a device emulator), which may schedule answers with Inject().
class SimByteStream final : public ByteStream {
 public:
  struct Chunk {
    MonoTime arrival;
    std::vector<uint8_t> bytes;
  };
  SimByteStream(VirtualClock* clock, std::vector<Chunk> chunks, std::string name);
  Result<size_t> Read(std::span<uint8_t> buffer, int64_t timeout_ns, MonoTime* capture) override;
  Status Write(std::span<const uint8_t> data) override;
  Status SetBaud(uint32_t baud) override;
  Status Reopen() override;
  const char* name() const override { return name_.c_str(); }

  // The device side: bytes that arrive at `arrival` (merged in time order with the stream).
  void Inject(MonoTime arrival, std::vector<uint8_t> bytes);
  void set_on_write(std::function<void(std::span<const uint8_t>, MonoTime)> fn) {
    on_write_ = std::move(fn);
  }
  // Simulates an unplug from `from` until `to`: reads fail in between, Reopen fails until `to`.
  // May be called for several windows (a soak's schedule); overlapping windows merge.
  void Unplug(MonoTime from, MonoTime to);
  bool exhausted() const override;
  uint32_t baud() const { return baud_; }

 private:
  VirtualClock* clock_;
  std::multimap<int64_t, std::vector<uint8_t>> pending_;  // arrival -> bytes
  size_t partial_ = 0;                                    // bytes of pending_.begin() already read
  std::function<void(std::span<const uint8_t>, MonoTime)> on_write_;
  std::string name_;
  uint32_t baud_ = 9600;
  bool open_ = true;
  // The unplug window containing `t`, or null; the start of the next window after `t` or
  // INT64_MAX.
  const std::pair<int64_t, int64_t>* UnpluggedAt(int64_t t) const;
  int64_t NextUnplugAfter(int64_t t) const;
  std::vector<std::pair<int64_t, int64_t>> unplugs_;  // [from, to), sorted, disjoint
};

// ADIS16488 register-level emulator behind SpiBus: paging, pipelined 16-bit reads (the answer
// to frame k comes out during frame k+1), byte writes, PROD_ID 0x4068, DEC_RATE, FNCTIO_CTRL,
// GLOB_CMD software reset, identification registers, and the output registers of the sample
// latched at the latest data-ready edge <= the virtual time of the transfer.
struct Adis16488Identity {
  uint16_t serial_number = 0x1234;
  uint16_t firmware_revision = 0x0106;  // BCD 1.06
  uint16_t firmware_dm = 0x0512;
  uint16_t firmware_year = 0x2016;
};
class Adis16488Emulator final : public SpiBus {
 public:
  struct Sample {
    MonoTime data_ready;             // the DR edge at which these outputs become visible
    adis16488::SampleWords words{};  // in kSampleRegisters order
  };
  using Identity = Adis16488Identity;
  Adis16488Emulator(VirtualClock* clock, std::vector<Sample> samples, Identity identity = {});
  Status Transfer16(std::span<const uint16_t> tx, std::span<uint16_t> rx,
                    const SpiWordTiming& timing) override;
  const char* name() const override { return "adis16488-emulator"; }

  uint16_t dec_rate() const { return Reg(3, 0x0C); }
  uint16_t fnctio_ctrl() const { return Reg(3, 0x06); }
  uint8_t page() const { return page_; }
  uint64_t frames() const { return frames_; }
  uint64_t resets() const { return resets_; }

 private:
  uint16_t Reg(uint8_t page, uint8_t address) const;
  uint16_t ReadRegister(uint8_t address, MonoTime now);
  void WriteByte(uint8_t address, uint8_t value);
  void Reset();
  VirtualClock* clock_;
  std::vector<Sample> samples_;
  Identity identity_;
  std::map<uint16_t, uint16_t> regs_;  // (page << 8 | address) -> value, even addresses
  uint8_t page_ = 0;
  uint16_t pipeline_ = 0;  // the answer clocked out during the next frame
  // Page-0 address / 2 -> index into kSampleRegisters (-1: not a sample register).
  std::array<int8_t, 64> sample_index_{};
  size_t cursor_ = 0;  // samples_[cursor_ - 1] is the latest visible sample (0: none yet)
  uint64_t frames_ = 0;
  uint64_t resets_ = 0;
};

}  // namespace dgkit::hal
