#include "dgkit/firmware/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace dgkit::firmware {
namespace {

struct Slot {
  uint64_t seq;
  uint8_t bytes[48];
};

TEST(SpscRing, FifoAndFullIsCounted) {
  SpscRing<Slot> ring(5);
  EXPECT_EQ(ring.capacity(), 8u);
  for (uint64_t i = 0; i < 8; ++i) EXPECT_TRUE(ring.TryPush({i, {}}));
  EXPECT_FALSE(ring.TryPush({99, {}}));
  EXPECT_EQ(ring.overflows(), 1u);
  Slot s;
  for (uint64_t i = 0; i < 8; ++i) {
    ASSERT_TRUE(ring.TryPop(&s));
    EXPECT_EQ(s.seq, i);
  }
  EXPECT_FALSE(ring.TryPop(&s));
  EXPECT_EQ(ring.Front(), nullptr);
}

// Two threads, millions of elements: every element arrives once, in order, or was counted as
// an overflow.
TEST(SpscRing, ConcurrentProducerAndConsumerLoseNothingUncounted) {
  SpscRing<Slot> ring(1024);
  constexpr uint64_t kCount = 2'000'000;
  uint64_t pushed = 0;
  std::thread producer([&] {
    for (uint64_t i = 0; i < kCount; ++i) {
      Slot s{i, {}};
      s.bytes[0] = static_cast<uint8_t>(i);
      s.bytes[47] = static_cast<uint8_t>(i >> 8);
      if (ring.TryPush(s)) ++pushed;
    }
  });
  uint64_t received = 0, last = 0;
  bool ordered = true, intact = true;
  Slot s;
  for (;;) {
    if (ring.TryPop(&s)) {
      if (received > 0 && s.seq <= last) ordered = false;
      if (s.bytes[0] != static_cast<uint8_t>(s.seq) ||
          s.bytes[47] != static_cast<uint8_t>(s.seq >> 8)) {
        intact = false;
      }
      last = s.seq;
      ++received;
    } else if (received + ring.overflows() == kCount) {
      break;
    }
  }
  producer.join();
  EXPECT_TRUE(ordered);
  EXPECT_TRUE(intact);
  EXPECT_EQ(received, pushed);
  EXPECT_EQ(received + ring.overflows(), kCount);
}

}  // namespace
}  // namespace dgkit::firmware
