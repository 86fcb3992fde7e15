#include "dgkit/io/stream_stats.hpp"

#include <gtest/gtest.h>

#include <random>

namespace dgkit::io {
namespace {

TEST(StreamStats, RegularStreamHasItsRateAndNoGaps) {
  StreamStats s;
  const int64_t period = 406'504;  // 2460 Hz in ns
  for (int i = 0; i < 24'600; ++i) s.Add(1'000'000 + i * period);
  const StreamTiming t = s.Finish();
  EXPECT_EQ(t.records, 24'600u);
  EXPECT_NEAR(t.rate_hz(), 1e9 / period, 1e-6);
  EXPECT_NEAR(static_cast<double>(t.median_interval_ns), period, 0.0014 * period);
  EXPECT_TRUE(t.gaps.empty());
  EXPECT_EQ(t.non_increasing, 0u);
}

TEST(StreamStats, FindsEachGapWithItsStartAndLength) {
  StreamStats s(5.0, 0, 10);
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int64_t> jitter(-5'000, 5'000);
  int64_t t = 0;
  std::vector<Gap> planted;
  for (int i = 0; i < 10'000; ++i) {
    int64_t dt = 100'000'000 + jitter(rng);  // 10 Hz
    if (i == 1234 || i == 5678 || i == 9000) {
      dt = (i == 5678 ? 2'000'000'000 : 700'000'000);
      planted.push_back({t, dt});
    }
    t += dt;
    s.Add(t);
  }
  const StreamTiming timing = s.Finish();
  ASSERT_EQ(timing.gaps.size(), 3u);
  EXPECT_EQ(timing.gaps[0].length_ns, 2'000'000'000);  // longest first
  EXPECT_EQ(timing.gaps[0].start_ns, planted[1].start_ns);
  for (const Gap& g : timing.gaps) {
    bool found = false;
    for (const Gap& p : planted) {
      // planted[].start_ns is the time before adding dt, i.e. the previous record's time.
      found |= (p.length_ns == g.length_ns && p.start_ns == g.start_ns);
    }
    EXPECT_TRUE(found) << g.start_ns << " " << g.length_ns;
  }
  EXPECT_FALSE(timing.gaps_truncated);
}

TEST(StreamStats, BoundedGapListSaysItWasTruncated) {
  StreamStats s(5.0, 0, 4);
  int64_t t = 0;
  for (int i = 0; i < 1000; ++i) {
    t += (i % 100 == 50) ? 10'000 + i : 1'000;  // ten gaps, growing
    s.Add(t);
  }
  const StreamTiming timing = s.Finish();
  ASSERT_EQ(timing.gaps.size(), 4u);
  EXPECT_TRUE(timing.gaps_truncated);
  EXPECT_EQ(timing.gaps[0].length_ns, 10'950);
  EXPECT_EQ(timing.gaps[3].length_ns, 10'650);
}

TEST(StreamStats, MinimumGapAppliesToSparseStreams) {
  // 1 Hz PPS with a 1.5 s interval: not a gap with factor 5, a gap with min 1.2 s and factor 1.
  StreamStats loose(5.0, 0, 10), strict(1.0, 1'200'000'000, 10);
  int64_t t = 0;
  for (int i = 0; i < 20; ++i) {
    t += (i == 10) ? 1'500'000'000 : 1'000'000'000;
    loose.Add(t);
    strict.Add(t);
  }
  EXPECT_TRUE(loose.Finish().gaps.empty());
  ASSERT_EQ(strict.Finish().gaps.size(), 1u);
}

TEST(StreamStats, OutOfOrderTimesAreCountedNotGaps) {
  StreamStats s;
  for (int64_t t : {10, 20, 20, 15, 30, 40}) s.Add(t);
  const StreamTiming timing = s.Finish();
  EXPECT_EQ(timing.records, 6u);
  EXPECT_EQ(timing.non_increasing, 2u);
  EXPECT_TRUE(timing.gaps.empty());
}

TEST(StreamStats, EmptyAndSingle) {
  EXPECT_EQ(StreamStats().Finish().records, 0u);
  StreamStats one;
  one.Add(5);
  const StreamTiming t = one.Finish();
  EXPECT_EQ(t.records, 1u);
  EXPECT_EQ(t.rate_hz(), 0.0);
}

}  // namespace
}  // namespace dgkit::io
