// The u-blox driver's hot path allocates nothing per frame (docs/dglogd.md, "u-blox driver"):
// a counting operator new on the driver's thread, Run over 200 and over 2000 frames, the same
// count of allocations.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "dgkit/firmware/ublox_driver.hpp"
#include "dgkit/hal/ublox_emulator.hpp"
#include "ublox/ublox_test_util.hpp"

namespace {
thread_local uint64_t t_allocations = 0;
void* Counted(size_t n) {
  ++t_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(size_t n) {
  return Counted(n);
}
void* operator new[](size_t n) {
  return Counted(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, size_t) noexcept {
  std::free(p);
}

namespace dgkit::firmware {
namespace {

class CountingChannel final : public Channel {
 public:
  bool Emit(log::RecordType, uint8_t, MonoTime, std::span<const uint8_t> payload) override {
    ++records;
    bytes += payload.size();
    return true;
  }
  uint16_t source() const override { return 2; }
  uint64_t records = 0, bytes = 0;
};

// Allocations made by Run() (on this thread) over `frames` frames.
uint64_t RunAllocations(int frames, uint64_t* records) {
  const MonoTime start{1'000'000'000};
  hal::VirtualClock clock(start);
  hal::SimUbloxDevice dev(&clock);
  dev.Play(
      hal::RecordingSource(ublox_testing::FrameStream(frames, start + 500'000'000, 10'000'000)));
  UbloxDriver driver(UbloxDriverOptions{}, dev.stream());
  clock.AddParticipant();  // the only one: the virtual clock jumps without waking anybody
  EXPECT_TRUE(driver.Configure(&clock).ok());
  CountingChannel ch;
  std::atomic<bool> stop{false};
  DriverContext ctx;
  ctx.out = &ch;
  ctx.clock = &clock;
  ctx.stop = &stop;
  ctx.note = [](MonoTime, const std::string&) {};
  const uint64_t before = t_allocations;
  driver.Run(ctx);
  const uint64_t n = t_allocations - before;
  clock.RemoveParticipant();
  *records = ch.records;
  return n;
}

TEST(UbloxDriverAlloc, RunAllocatesNothingPerFrame) {
  uint64_t small_records = 0, large_records = 0;
  const uint64_t small = RunAllocations(200, &small_records);
  const uint64_t large = RunAllocations(2000, &large_records);
  EXPECT_EQ(small_records, 200u);
  EXPECT_EQ(large_records, 2000u);
  std::printf("allocations in Run: %llu for 200 frames, %llu for 2000 frames\n",
              static_cast<unsigned long long>(small), static_cast<unsigned long long>(large));
  EXPECT_EQ(large, small);
}

}  // namespace
}  // namespace dgkit::firmware
