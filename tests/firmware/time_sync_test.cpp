// Live PPS <-> GNSS-second pairing and logger clock estimation against a simulated logger
// clock with known offset, drift and edge jitter.
#include "dgkit/firmware/time_sync.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace dgkit::firmware {
namespace {

constexpr int64_t kGpsStart = 1481LL * kNsPerWeek + 100 * kNsPerSecond;  // a whole second
constexpr int64_t kMonoStart = 2'000'000'000'000;                        // logger uptime ~33 min
constexpr double kDriftPpm = 20.0;                                       // logger clock fast

// The logger's MonoTime at a GPS instant.
int64_t MonoAt(int64_t gps_ns) {
  const double d = static_cast<double>(gps_ns - kGpsStart);
  return kMonoStart + static_cast<int64_t>(std::llround(d * (1.0 + kDriftPpm * 1e-6)));
}

struct Flight {
  std::mt19937_64 rng{42};
  std::normal_distribution<double> jitter_ns{0.0, 1'000.0};  // 1 us PPS edge jitter
  LiveTimeSync sync;
  std::vector<log::ClockSync> records;

  // Runs `seconds` seconds: fixes at `fix_hz` arriving `latency_ms` after their epoch, with
  // time tags offset by `tag_offset_ns` (u-blox 6: -1 ms), and a PPS at each whole second.
  void Run(int first_second, int seconds, int fix_hz, int latency_ms, int64_t tag_offset_ns,
           int64_t mono_step_ns = 0, int skip_pps_from = -1, int skip_pps_to = -1) {
    for (int s = first_second; s < first_second + seconds; ++s) {
      const int64_t sec_gps = kGpsStart + s * kNsPerSecond;
      if (s < skip_pps_from || s >= skip_pps_to) {
        const int64_t edge = MonoAt(sec_gps) + mono_step_ns + std::llround(jitter_ns(rng));
        records.push_back(sync.OnPps(MonoTime{edge}));
      } else if (auto hold = sync.OnTick(MonoTime{MonoAt(sec_gps) + mono_step_ns})) {
        records.push_back(*hold);
      }
      for (int k = 0; k < fix_hz; ++k) {
        const int64_t epoch = sec_gps + k * (kNsPerSecond / fix_hz);
        sync.OnFixTime(GpsTime{epoch + tag_offset_ns},
                       MonoTime{MonoAt(epoch + latency_ms * 1'000'000) + mono_step_ns});
      }
    }
  }
};

TEST(LiveTimeSync, PairsEachPulseWithItsSecondAndEstimatesDrift) {
  Flight f;
  f.Run(0, 120, 10, 80, 0);
  ASSERT_EQ(f.records.size(), 120u);
  // The first pulse comes before any fix: it cannot be paired.
  EXPECT_EQ(f.records[0].flags, log::kClockTimeInvalid);
  for (size_t i = 1; i < f.records.size(); ++i) {
    const log::ClockSync& r = f.records[i];
    ASSERT_EQ(r.flags, 0u) << i;
    EXPECT_EQ(r.gps_second.ns, kGpsStart + static_cast<int64_t>(i) * kNsPerSecond) << i;
    if (i > 10) {
      EXPECT_LT(std::llabs(r.residual_ns), 6'000) << i;
    }
  }
  EXPECT_TRUE(f.sync.locked());
  EXPECT_NEAR(f.sync.drift_ppb(), kDriftPpm * 1000, 50.0);
  // Mapping a logger time back to GPS time: within a few microseconds of the truth.
  const int64_t gps = kGpsStart + 119 * kNsPerSecond + 300'000'000;
  EXPECT_LT(std::llabs(f.sync.ToGps(MonoTime{MonoAt(gps)})->ns - gps), 3'000);
}

TEST(LiveTimeSync, Ublox6TagsAtX999LabelTheRightSecond) {
  Flight f;
  f.Run(0, 30, 1, 150, -1'000'000);  // 1 Hz RXM-RAW tagged 1 ms early
  for (size_t i = 1; i < f.records.size(); ++i) {
    ASSERT_EQ(f.records[i].flags, 0u) << i;
    EXPECT_EQ(f.records[i].gps_second.ns, kGpsStart + static_cast<int64_t>(i) * kNsPerSecond);
  }
}

TEST(LiveTimeSync, TimTpLabelTakesPrecedenceAndStaleInformationIsRejected) {
  LiveTimeSync sync;
  const int64_t second = kGpsStart + 5 * kNsPerSecond;
  // A fix that would label the pulse one second wrong, and a TIM-TP that labels it right.
  sync.OnFixTime(GpsTime{second + 100'000'000}, MonoTime{MonoAt(second - 900'000'000)});
  sync.OnTimePulseLabel(GpsTime{second}, MonoTime{MonoAt(second - 500'000'000)});
  EXPECT_EQ(sync.OnPps(MonoTime{MonoAt(second)}).gps_second.ns, second);
  // Two seconds later with no new information: the fix is too old to label anything.
  const log::ClockSync stale = sync.OnPps(MonoTime{MonoAt(second + 2 * kNsPerSecond)});
  EXPECT_EQ(stale.flags, log::kClockTimeInvalid);
}

TEST(LiveTimeSync, AnOutlierEdgeIsFlaggedAndNotUsed) {
  Flight f;
  f.Run(0, 20, 5, 60, 0);
  const double drift_before = f.sync.drift_ppb();
  // One edge 5 ms late (a missed interrupt), then normal again.
  const int64_t sec = kGpsStart + 20 * kNsPerSecond;
  f.sync.OnFixTime(GpsTime{sec - 200'000'000}, MonoTime{MonoAt(sec - 150'000'000)});
  const log::ClockSync late = f.sync.OnPps(MonoTime{MonoAt(sec) + 5'000'000});
  EXPECT_EQ(late.flags, log::kClockOutlier);
  EXPECT_NEAR(static_cast<double>(late.residual_ns), 5e6, 1e4);
  f.Run(21, 10, 5, 60, 0);
  EXPECT_EQ(f.records.back().flags, 0u);
  EXPECT_NEAR(f.sync.drift_ppb(), drift_before, 100.0);
}

TEST(LiveTimeSync, PpsLossGivesOneHoldoverRecordThenRelocks) {
  Flight f;
  f.Run(0, 30, 10, 80, 0, 0, 10, 15);  // no PPS for seconds 10..14
  int holdovers = 0;
  for (const log::ClockSync& r : f.records) {
    if (r.flags & log::kClockHoldover) {
      ++holdovers;
      EXPECT_TRUE(r.flags & log::kClockPpsLost);
    }
  }
  EXPECT_EQ(holdovers, 1);
  EXPECT_EQ(f.records.back().flags, 0u);
  EXPECT_EQ(f.records.back().gps_second.ns, kGpsStart + 29 * kNsPerSecond);
  EXPECT_TRUE(f.sync.locked());
}

TEST(LiveTimeSync, APersistentClockStepRestartsTheFit) {
  Flight f;
  f.Run(0, 20, 10, 80, 0);
  f.Run(20, 20, 10, 80, 0, 50'000'000);  // the logger clock jumps 50 ms and stays
  int outliers = 0, steps = 0;
  for (size_t i = 20; i < f.records.size(); ++i) {
    outliers += (f.records[i].flags & log::kClockOutlier) ? 1 : 0;
    steps += (f.records[i].flags & log::kClockStep) ? 1 : 0;
  }
  EXPECT_EQ(outliers, 2);  // max_outliers_in_row - 1 flagged, the third restarts
  EXPECT_EQ(steps, 1);
  EXPECT_EQ(f.records.back().flags, 0u);
  const int64_t gps = kGpsStart + 39 * kNsPerSecond;
  EXPECT_LT(std::llabs(f.sync.ToGps(MonoTime{MonoAt(gps) + 50'000'000})->ns - gps), 5'000);
}

}  // namespace
}  // namespace dgkit::firmware
