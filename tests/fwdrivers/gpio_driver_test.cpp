// GPIO input, trigger output and CAN drivers (firmware/gpio_driver.hpp) on the virtual clock with
// the simulated HAL (hal/sim_gpio.hpp, hal/sim_can.hpp), through a real Pipeline into a log that
// is read back.
#include "dgkit/firmware/gpio_driver.hpp"

#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <random>
#include <thread>

#include "dgkit/hal/sim_can.hpp"
#include "dgkit/hal/sim_gpio.hpp"
#include "fwdrivers/fwdrivers_test_util.hpp"

namespace dgkit::firmware {
namespace {

using testing::kStartNs;
using testing::ReadBack;
using testing::ReadLog;
using testing::RunDrivers;
using testing::TempDir;

std::vector<hal::EdgeEvent> Edges(uint16_t line, const std::vector<int64_t>& times_ns) {
  std::vector<hal::EdgeEvent> out;
  for (size_t i = 0; i < times_ns.size(); ++i) {
    hal::EdgeEvent e;
    e.line = line;
    e.edge = log::Edge::kRising;
    e.kernel_time = MonoTime{times_ns[i]};
    e.sequence = i + 1;
    out.push_back(e);
  }
  return out;
}

// 64 edges 15.625 us apart: all within 1 ms.
std::vector<int64_t> Burst(int64_t t0_ns, int n = 64, int64_t step_ns = 15'625) {
  std::vector<int64_t> t;
  for (int k = 0; k < n; ++k) t.push_back(t0_ns + k * step_ns);
  return t;
}

log::GpioEvent DecodeGpio(const testing::LoggedRecord& r) {
  auto e = log::GpioEvent::Decode(r.payload);
  EXPECT_TRUE(e.ok()) << e.status().message();
  return e.ok() ? *e : log::GpioEvent{};
}

GpioInputDriverOptions InputOptions(const std::string& name, GpioRole role, uint16_t source,
                                    uint16_t line) {
  GpioInputDriverOptions o;
  o.name = name;
  o.role = role;
  o.source = source;
  o.line_id = line;
  o.chip = "gpiochip0";
  o.line_offset = 17 + line;
  return o;
}

// ---- The simulated kernel queue itself ----

TEST(SimGpioLine, FullQueueDropsTheNewestInV1AndTheOldestInV2) {
  for (auto overflow : {hal::SimGpioLineOptions::Overflow::kDropNewest,
                        hal::SimGpioLineOptions::Overflow::kDropOldest}) {
    hal::VirtualClock clock(MonoTime{0});
    clock.AddParticipant();  // this thread
    hal::SimGpioLineOptions o;
    o.wake_latency_ns = 2'000'000;  // the whole burst arrives before the reader runs
    o.overflow = overflow;
    o.sequence = hal::SimGpioLineOptions::Sequence::kKernel;
    hal::SimGpioLine line(&clock, Edges(1, Burst(1'000'000)), "sim", o);
    std::vector<hal::EdgeEvent> out(64);
    auto n = line.Wait(out, 10'000'000);
    ASSERT_TRUE(n.ok());
    ASSERT_EQ(*n, 16u);
    EXPECT_EQ(clock.Now().ns, 1'000'000 + 2'000'000);  // woken latency after the first edge
    EXPECT_EQ(line.dropped().size(), 48u);
    const bool newest = overflow == hal::SimGpioLineOptions::Overflow::kDropNewest;
    for (size_t i = 0; i < 16; ++i) {
      const uint64_t k = newest ? i : 48 + i;  // which edge of the burst
      EXPECT_EQ(out[i].sequence, k + 1);
      EXPECT_EQ(out[i].kernel_time.ns, 1'000'000 + static_cast<int64_t>(k) * 15'625);
    }
    EXPECT_TRUE(line.exhausted());
  }
}

TEST(SimGpioLine, ReaderSequenceShowsNoGapLikeLibgpiodV1) {
  hal::VirtualClock clock(MonoTime{0});
  clock.AddParticipant();  // this thread
  hal::SimGpioLineOptions o;
  o.wake_latency_ns = 2'000'000;
  hal::SimGpioLine line(&clock, Edges(1, Burst(1'000'000)), "sim", o);
  std::vector<hal::EdgeEvent> out(64);
  auto n = line.Wait(out, 10'000'000);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 16u);
  for (size_t i = 0; i < 16; ++i) EXPECT_EQ(out[i].sequence, i + 1);
}

// ---- GpioInputDriver ----

TEST(GpioInputDriver, EveryEdgeIsLoggedWithExactlyItsKernelTimestamp) {
  TempDir dir("fw_gpio");
  hal::VirtualClock clock(MonoTime{kStartNs});
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<int64_t> jitter(-5'000, 5'000);
  // PPS at 1 Hz with jitter, triggers at 2 Hz, hot-shoe 1.7..2.3 ms after each trigger, 120 s.
  std::vector<int64_t> pps, trig, shoe;
  std::uniform_int_distribution<int64_t> delay(1'700'000, 2'300'000);
  for (int s = 1; s <= 120; ++s) pps.push_back(kStartNs + s * kNsPerSecond + 123 + jitter(rng));
  for (int64_t k = 1; k <= 240; ++k) {
    trig.push_back(kStartNs + k * 500'000'000 + 7'777 + jitter(rng));
    shoe.push_back(trig.back() + delay(rng));
  }
  hal::SimGpioLine pps_line(&clock, Edges(3, pps), "pps");
  hal::SimGpioLine trig_line(&clock, Edges(4, trig), "trigger");
  hal::SimEdgeEvents shoe_line(&clock, Edges(5, shoe), "hotshoe");  // the replay HAL's line
  GpioInputDriver pps_drv(InputOptions("pps", GpioRole::kPps, 3, 3), &pps_line);
  GpioInputDriver trig_drv(InputOptions("trigger", GpioRole::kTrigger, 4, 4), &trig_line);
  GpioInputDriver shoe_drv(InputOptions("hotshoe", GpioRole::kHotshoe, 5, 5), &shoe_line);
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&pps_drv, &trig_drv, &shoe_drv}, dir / "run", &stop);

  const ReadBack rb = ReadLog(dir / "run");
  EXPECT_EQ(rb.damage, 0u);
  const std::vector<std::pair<uint16_t, const std::vector<int64_t>*>> lines = {
      {3, &pps}, {4, &trig}, {5, &shoe}};
  for (const auto& [src, truth] : lines) {
    const auto recs = rb.Of(src, log::RecordType::kGpioEvent);
    ASSERT_EQ(recs.size(), truth->size()) << "source " << src;
    for (size_t i = 0; i < recs.size(); ++i) {
      const log::GpioEvent e = DecodeGpio(recs[i]);
      EXPECT_EQ(recs[i].capture_ns, (*truth)[i]) << "source " << src << " edge " << i;
      EXPECT_EQ(e.kernel_time.ns, (*truth)[i]);
      EXPECT_EQ(e.line, src);
      EXPECT_EQ(e.edge, log::Edge::kRising);
      EXPECT_EQ(e.line_seqno, i + 1);
      EXPECT_EQ(recs[i].flags, 0);
    }
    EXPECT_EQ(rb.Counters(src).records, truth->size());
    EXPECT_EQ(rb.Counters(src).drops, 0u);
    EXPECT_EQ(rb.Counters(src).ring_overflows, 0u);
  }
  // The whole log in capture order, across the three sources.
  for (size_t i = 1; i < rb.records.size(); ++i) {
    EXPECT_LE(rb.records[i - 1].capture_ns, rb.records[i].capture_ns) << i;
  }
  EXPECT_EQ(pps_drv.counters().edges, 120u);
  EXPECT_EQ(trig_drv.counters().queue_full, 0u);
  // The metadata says which line is which.
  ASSERT_TRUE(rb.metadata.contains("sources"));
  EXPECT_EQ(rb.metadata["sources"][1]["role"], "trigger");
  EXPECT_EQ(rb.metadata["sources"][1]["line_offset"], 21);
}

// The must-show burst: 64 trigger edges within 1 ms. A reader woken within 200 us of an edge
// (the FIFO holds 16 edges = 250 us of this burst) drains it completely.
TEST(GpioInputDriver, BurstOf64EdgesIn1msIsCapturedCompletely) {
  for (int64_t latency_ns : {int64_t{0}, int64_t{20'000}, int64_t{100'000}, int64_t{200'000}}) {
    SCOPED_TRACE("wake latency " + std::to_string(latency_ns) + " ns");
    TempDir dir("fw_burst");
    hal::VirtualClock clock(MonoTime{kStartNs});
    const std::vector<int64_t> truth = Burst(kStartNs + 10'000'000);
    hal::SimGpioLineOptions lo;
    lo.wake_latency_ns = latency_ns;  // uAPI v1: 16 deep, drops the newest, no kernel sequence
    hal::SimGpioLine line(&clock, Edges(4, truth), "trigger", lo);
    GpioInputDriver drv(InputOptions("trigger", GpioRole::kTrigger, 4, 4), &line);
    std::atomic<bool> stop{false};
    RunDrivers(&clock, {&drv}, dir / "run", &stop);
    EXPECT_TRUE(line.dropped().empty());
    EXPECT_LT(line.max_queued(), 16u);
    const ReadBack rb = ReadLog(dir / "run");
    const auto recs = rb.Of(4, log::RecordType::kGpioEvent);
    ASSERT_EQ(recs.size(), 64u);
    for (size_t i = 0; i < 64; ++i) {
      EXPECT_EQ(recs[i].capture_ns, truth[i]);
      EXPECT_EQ(DecodeGpio(recs[i]).kernel_time.ns, truth[i]);
      EXPECT_EQ(recs[i].flags, 0);
    }
    EXPECT_EQ(rb.Counters(4).drops, 0u);
    EXPECT_EQ(drv.counters().queue_full, 0u);
    EXPECT_EQ(drv.counters().lost, 0u);
  }
}

// A reader that falls behind (2 ms) on uAPI v1: the kernel keeps the first 16 edges and drops
// the other 48 without a trace. The driver cannot know how many; it must not be silent: the full
// queue is counted, noted in the log, and the next record is flagged.
TEST(GpioInputDriver, V1QueueOverflowIsNotedAndFlaggedNeverSilent) {
  TempDir dir("fw_v1");
  hal::VirtualClock clock(MonoTime{kStartNs});
  std::vector<int64_t> truth = Burst(kStartNs + 10'000'000);
  truth.push_back(kStartNs + 500'000'000);  // the next trigger, half a second later
  hal::SimGpioLineOptions lo;
  lo.wake_latency_ns = 2'000'000;
  hal::SimGpioLine line(&clock, Edges(4, truth), "trigger", lo);
  GpioInputDriver drv(InputOptions("trigger", GpioRole::kTrigger, 4, 4), &line);
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop);

  ASSERT_EQ(line.dropped().size(), 48u);  // the truth: what the kernel lost
  const ReadBack rb = ReadLog(dir / "run");
  const auto recs = rb.Of(4, log::RecordType::kGpioEvent);
  ASSERT_EQ(recs.size(), 17u);
  for (size_t i = 0; i < 16; ++i) {
    EXPECT_EQ(recs[i].capture_ns, truth[i]);
    EXPECT_EQ(recs[i].flags, 0);
  }
  EXPECT_EQ(recs[16].capture_ns, truth[64]);
  EXPECT_EQ(recs[16].flags, log::kFlagDiscontinuity);  // the loss lies just before it
  EXPECT_EQ(drv.counters().queue_full, 1u);
  EXPECT_TRUE(rb.HasNoteContaining("trigger: kernel event queue found full (16 events"));
}

// The same overflow where the kernel numbers its edges (uAPI v2 line_seqno, drops the oldest):
// the gap gives the exact loss, counted as drops in the status records.
TEST(GpioInputDriver, KernelSequenceGapsCountTheExactLoss) {
  TempDir dir("fw_v2");
  hal::VirtualClock clock(MonoTime{kStartNs});
  std::vector<int64_t> truth = Burst(kStartNs + 10'000'000);
  for (int64_t t : Burst(kStartNs + 300'000'000, 40)) truth.push_back(t);  // a second burst of 40
  hal::SimGpioLineOptions lo;
  lo.wake_latency_ns = 2'000'000;
  lo.overflow = hal::SimGpioLineOptions::Overflow::kDropOldest;
  lo.sequence = hal::SimGpioLineOptions::Sequence::kKernel;
  hal::SimGpioLine line(&clock, Edges(4, truth), "trigger", lo);
  GpioInputDriverOptions o = InputOptions("trigger", GpioRole::kTrigger, 4, 4);
  o.kernel_sequence = true;
  GpioInputDriver drv(o, &line);
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop);

  ASSERT_EQ(line.dropped().size(), 48u + 24u);
  const ReadBack rb = ReadLog(dir / "run");
  const auto recs = rb.Of(4, log::RecordType::kGpioEvent);
  ASSERT_EQ(recs.size(), 32u);
  // Kept: edges 49..64 of the first burst and 89..104 overall (the last 16 of the second).
  for (size_t i = 0; i < 32; ++i) {
    const size_t k = i < 16 ? 48 + i : 64 + 24 + (i - 16);
    EXPECT_EQ(DecodeGpio(recs[i]).line_seqno, k + 1);
    EXPECT_EQ(recs[i].capture_ns, truth[k]);
    EXPECT_EQ(recs[i].flags, (i == 0 || i == 16) ? log::kFlagDiscontinuity : 0) << i;
  }
  EXPECT_EQ(drv.counters().lost, 72u);
  EXPECT_EQ(drv.counters().seq_gaps, 2u);
  EXPECT_EQ(rb.Counters(4).drops, 72u);
  EXPECT_TRUE(rb.HasNoteContaining("trigger: edge sequence gap"));
}

TEST(GpioInputDriver, StopsWhenAskedOnARealTimeLineThatNeverEnds) {
  TempDir dir("fw_stop");
  hal::VirtualClock clock(MonoTime{kStartNs});
  hal::SimGpioLine line(&clock, Edges(3, {kStartNs + kNsPerSecond}), "pps");
  // Never exhausted: a wrapper that hides the end, as a real line would.
  struct Endless final : hal::EdgeEvents {
    hal::EdgeEvents* in;
    hal::Clock* clock;
    MonoTime last_return;
    Endless(hal::EdgeEvents* e, hal::Clock* c) : in(e), clock(c) {}
    Result<size_t> Wait(std::span<hal::EdgeEvent> out, int64_t timeout_ns) override {
      Result<size_t> n = in->Wait(out, timeout_ns);
      last_return = clock->Now();
      return n;
    }
    const char* name() const override { return "endless"; }
  } endless(&line, &clock);
  GpioInputDriver drv(InputOptions("pps", GpioRole::kPps, 3, 3), &endless);
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop, [&] {
    clock.SleepUntil(MonoTime{kStartNs + 5 * kNsPerSecond});
    stop = true;
  });
  // The driver returned after the wait that was running when stop was set (100 ms timeout).
  EXPECT_GE(endless.last_return.ns, kStartNs + 5 * kNsPerSecond);
  EXPECT_LE(endless.last_return.ns, kStartNs + 5 * kNsPerSecond + 100'000'000);
  EXPECT_EQ(ReadLog(dir / "run").Of(3, log::RecordType::kGpioEvent).size(), 1u);
}

TEST(GpioInputDriver, RealtimePriorityIsTakenOrTheRefusalNoted) {
  // The thread's own view, as the driver's thread sets it.
  std::thread probe([] {
    const Status st = SetRealtimePriority(1);
    int policy = -1;
    sched_param param{};
    pthread_getschedparam(pthread_self(), &policy, &param);
    if (st.ok()) {
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(param.sched_priority, 1);
    } else {
      EXPECT_EQ(policy, SCHED_OTHER);
      EXPECT_EQ(st.message().rfind("SCHED_FIFO priority 1: ", 0), 0u) << st.message();
    }
  });
  probe.join();
  EXPECT_EQ(SetRealtimePriority(100).message(), "realtime priority 100 outside 1..99");
  EXPECT_TRUE(SetRealtimePriority(0).ok());

  TempDir dir("fw_rt");
  hal::VirtualClock clock(MonoTime{kStartNs});
  struct Probe final : hal::EdgeEvents {
    hal::SimGpioLine line;
    int policy = -1;
    explicit Probe(hal::VirtualClock* c) : line(c, Edges(3, {kStartNs + 1'000'000}), "pps") {}
    Result<size_t> Wait(std::span<hal::EdgeEvent> out, int64_t timeout_ns) override {
      sched_param param{};
      pthread_getschedparam(pthread_self(), &policy, &param);
      return line.Wait(out, timeout_ns);
    }
    const char* name() const override { return "probe"; }
    bool exhausted() const override { return line.exhausted(); }
  } probe_line(&clock);
  GpioInputDriverOptions o = InputOptions("pps", GpioRole::kPps, 3, 3);
  o.realtime_priority = 1;
  GpioInputDriver drv(o, &probe_line);
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop);
  const ReadBack rb = ReadLog(dir / "run");
  const bool refused = rb.HasNoteContaining("pps: running without realtime priority");
  EXPECT_EQ(probe_line.policy, refused ? SCHED_OTHER : SCHED_FIFO);
  EXPECT_EQ(rb.Of(3, log::RecordType::kGpioEvent).size(), 1u);
  EXPECT_EQ(rb.metadata["sources"][0]["realtime_priority"], 1);
}

// ---- TriggerOutputDriver ----

TriggerOutputDriverOptions OutputOptions(int64_t interval_ns, int64_t pulse_ns, uint64_t n) {
  TriggerOutputDriverOptions o;
  o.source = 6;
  o.line_id = 6;
  o.chip = "gpiochip0";
  o.line_offset = 23;
  o.interval_ns = interval_ns;
  o.pulse_ns = pulse_ns;
  o.start_delay_ns = interval_ns;
  o.max_pulses = n;
  return o;
}

TEST(TriggerOutputDriver, PulsesAtTheIntervalAndLogsEachPulse) {
  TempDir dir("fw_trigout");
  hal::VirtualClock clock(MonoTime{kStartNs});
  hal::SimGpioOutput out(&clock, "gpiochip0 line 23");
  TriggerOutputDriver drv(OutputOptions(500'000'000, 10'000'000, 20), &out);
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop);

  const auto changes = out.changes();
  ASSERT_EQ(changes.size(), 1u + 40u);  // Configure drives it low, then 20 pulses
  EXPECT_EQ(changes[0], (hal::SimGpioOutput::Change{MonoTime{kStartNs}, false}));
  const ReadBack rb = ReadLog(dir / "run");
  const auto recs = rb.Of(6, log::RecordType::kGpioEvent);
  ASSERT_EQ(recs.size(), 40u);
  for (int k = 0; k < 20; ++k) {
    const int64_t rise = kStartNs + (k + 1) * int64_t{500'000'000};
    EXPECT_EQ(changes[1 + 2 * k], (hal::SimGpioOutput::Change{MonoTime{rise}, true}));
    EXPECT_EQ(changes[2 + 2 * k], (hal::SimGpioOutput::Change{MonoTime{rise + 10'000'000}, false}));
    const log::GpioEvent r = DecodeGpio(recs[2 * k]), f = DecodeGpio(recs[2 * k + 1]);
    EXPECT_EQ(r.edge, log::Edge::kRising);
    EXPECT_EQ(r.kernel_time.ns, rise);
    EXPECT_EQ(recs[2 * k].capture_ns, rise);
    EXPECT_EQ(r.line, 6);
    EXPECT_EQ(r.line_seqno, static_cast<uint32_t>(k + 1));
    EXPECT_EQ(f.edge, log::Edge::kFalling);
    EXPECT_EQ(f.kernel_time.ns, rise + 10'000'000);
    EXPECT_EQ(f.line_seqno, static_cast<uint32_t>(k + 1));
  }
  EXPECT_EQ(drv.counters().pulses, 20u);
  EXPECT_EQ(drv.counters().late, 0u);
  EXPECT_EQ(drv.counters().skipped, 0u);
  EXPECT_FALSE(out.level());
  EXPECT_EQ(rb.Counters(6).drops, 0u);
}

// A thread held up past the next slot fires late (counted); held up for more than a whole
// interval, the slot that went by is skipped (a drop, flagged and noted), never fired in a burst.
TEST(TriggerOutputDriver, LateAndSkippedPulsesAreCounted) {
  TempDir dir("fw_trigout_late");
  hal::VirtualClock clock(MonoTime{kStartNs});
  hal::SimGpioOutput out(&clock, "gpiochip0 line 23");
  const int64_t iv = 100'000'000, pw = 10'000'000;
  auto due = [&](int k) { return kStartNs + k * iv; };  // slot k (1-based pulse number)
  // The falling Set of pulse 3 blocks 95 ms: pulse 4 starts 5 ms late.
  out.StallOnce(MonoTime{due(3) + pw}, 95'000'000);
  TriggerOutputDriver drv(OutputOptions(iv, pw, 10), &out);
  // Later, the falling Set of pulse 6 blocks 250 ms: slot 7 goes by, pulse 8 is 60 ms late.
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop, [&] {
    clock.SleepUntil(MonoTime{due(5) + 50'000'000});
    out.StallOnce(MonoTime{due(6) + pw}, 250'000'000);
  });

  EXPECT_EQ(drv.counters().late, 2u);
  EXPECT_EQ(drv.counters().skipped, 1u);
  EXPECT_EQ(drv.counters().pulses, 9u);
  EXPECT_EQ(drv.counters().max_late_ns, 60'000'000);
  const ReadBack rb = ReadLog(dir / "run");
  std::vector<uint32_t> seq;
  std::vector<int64_t> rises;
  uint8_t flags_of_8 = 0;
  for (const auto& r : rb.Of(6, log::RecordType::kGpioEvent)) {
    const log::GpioEvent e = DecodeGpio(r);
    if (e.edge != log::Edge::kRising) continue;
    seq.push_back(e.line_seqno);
    rises.push_back(e.kernel_time.ns);
    if (e.line_seqno == 8) flags_of_8 = r.flags;
  }
  EXPECT_EQ(seq, (std::vector<uint32_t>{1, 2, 3, 4, 5, 6, 8, 9, 10}));
  EXPECT_EQ(rises[3], due(4) + 5'000'000);
  EXPECT_EQ(rises[6], due(8) + 60'000'000);
  EXPECT_EQ(rises[7], due(9));  // back on schedule
  EXPECT_EQ(flags_of_8, log::kFlagDiscontinuity);
  EXPECT_EQ(rb.Counters(6).drops, 1u);
  EXPECT_TRUE(rb.HasNoteContaining("trigger_output: 1 trigger pulses skipped"));
  EXPECT_TRUE(rb.HasNoteContaining("trigger_output: trigger pulse 4 started 5000 us late"));
}

TEST(TriggerOutputDriver, StopEndsAPulseAndLeavesTheLineLow) {
  TempDir dir("fw_trigout_stop");
  hal::VirtualClock clock(MonoTime{kStartNs});
  hal::SimGpioOutput out(&clock, "gpiochip0 line 23");
  TriggerOutputDriverOptions o = OutputOptions(1'000'000'000, 500'000'000, 0);
  o.stop_poll_ns = 10'000'000;
  TriggerOutputDriver drv(o, &out);
  std::atomic<bool> stop{false};
  const int64_t stop_at = kStartNs + 3 * kNsPerSecond + 200'000'000;  // inside pulse 3
  RunDrivers(&clock, {&drv}, dir / "run", &stop, [&] {
    clock.SleepUntil(MonoTime{stop_at});
    stop = true;
  });
  EXPECT_EQ(drv.counters().pulses, 3u);
  EXPECT_FALSE(out.level());
  const auto changes = out.changes();
  ASSERT_FALSE(changes.empty());
  EXPECT_FALSE(changes.back().high);
  EXPECT_LE(changes.back().time.ns, stop_at + 10'000'000);
}

TEST(TriggerOutputDriver, RejectsAPulseAsLongAsTheInterval) {
  hal::VirtualClock clock(MonoTime{kStartNs});
  hal::SimGpioOutput out(&clock, "gpiochip0 line 23");
  TriggerOutputDriver drv(OutputOptions(100'000'000, 100'000'000, 1), &out);
  const Status st = drv.Configure(&clock);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("pulse (100000000 ns) < interval (100000000 ns)"), std::string::npos)
      << st.message();
}

TEST(TriggerOutputDriver, OptionsFromConfig) {
  TriggerOutputConfig c;
  c.chip = "gpiochip1";
  c.line = 23;
  c.interval_ms = 500;
  c.pulse_ms = 10;
  c.source = 6;
  const TriggerOutputDriverOptions o = TriggerOutputOptionsFromConfig(c, 9);
  EXPECT_EQ(o.interval_ns, 500'000'000);
  EXPECT_EQ(o.pulse_ns, 10'000'000);
  EXPECT_EQ(o.source, 6);
  EXPECT_EQ(o.line_id, 9);
  EXPECT_EQ(o.line_offset, 23);
}

// ---- CanDriver ----

hal::CanFrame Frame(int64_t t_ns, uint32_t id, uint8_t len, bool fd, uint8_t fill) {
  hal::CanFrame f;
  f.id = id;
  f.len = len;
  f.flags = fd ? 1 : 0;
  for (uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<uint8_t>(fill + i);
  f.receive_time = MonoTime{t_ns};
  return f;
}

TEST(CanDriver, EveryFrameIsLoggedWithItsKernelReceiveTime) {
  TempDir dir("fw_can");
  hal::VirtualClock clock(MonoTime{kStartNs});
  std::vector<hal::CanFrame> frames;
  std::mt19937 rng(7);
  int64_t t = kStartNs + 1'000'000;
  for (int k = 0; k < 600; ++k) {
    switch (k % 6) {
      case 0:
        frames.push_back(Frame(t, 0x123, 8, false, static_cast<uint8_t>(k)));
        break;
      case 1:
        frames.push_back(Frame(t, log::kCanEffFlag | 0x1ABCDEF0, 3, false, 1));
        break;
      case 2:
        frames.push_back(Frame(t, log::kCanRtrFlag | 0x7FF, 0, false, 0));
        break;
      case 3:
        frames.push_back(Frame(t, 0x55, 64, true, static_cast<uint8_t>(k)));
        break;
      case 4:
        frames.push_back(Frame(t, 0x56, 12, true, 9));
        break;
      default:
        frames.push_back(Frame(t, 0x57, 1, false, 2));  // same time as the one before
        continue;
    }
    t += 100'000 + static_cast<int64_t>(rng() % 900'000);
  }
  hal::SimCanBus bus(&clock, frames, "can0");
  CanDriverOptions o;
  o.source = 10;
  o.interface = "can0";
  o.interface_index = 2;
  CanDriver drv(o, &bus, [&bus] { return bus.exhausted(); });
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop);

  const ReadBack rb = ReadLog(dir / "run");
  const auto recs = rb.Of(10, log::RecordType::kCanFrame);
  ASSERT_EQ(recs.size(), frames.size());
  for (size_t i = 0; i < recs.size(); ++i) {
    const hal::CanFrame& f = frames[i];
    auto c = log::CanFrame::Decode(recs[i].payload);
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(recs[i].capture_ns, f.receive_time.ns);
    EXPECT_EQ(c->rx_clock, log::RxClock::kMono);
    EXPECT_EQ(c->rx_timestamp_ns, f.receive_time.ns);
    EXPECT_EQ(c->can_id, f.id);
    EXPECT_EQ(c->interface, 2);
    EXPECT_EQ(c->is_fd(), (f.flags & 1) != 0);
    EXPECT_EQ(c->dlc, f.len == 64 ? 15 : f.len == 12 ? 9 : f.len);
    ASSERT_EQ(c->data.size(), f.len);
    EXPECT_TRUE(std::equal(c->data.begin(), c->data.end(), f.data));
    EXPECT_EQ(recs[i].flags, 0);
  }
  EXPECT_EQ(rb.Counters(10).records, frames.size());
  EXPECT_EQ(rb.Counters(10).drops, 0u);
  EXPECT_EQ(drv.counters().frames, frames.size());
}

TEST(CanDriver, AnInterfaceThatGoesDownIsNotedAndTheNextFrameFlagged) {
  TempDir dir("fw_can_down");
  hal::VirtualClock clock(MonoTime{kStartNs});
  std::vector<hal::CanFrame> frames;
  for (int k = 0; k < 50; ++k)
    frames.push_back(Frame(kStartNs + k * 10'000'000, 0x100, 2, false, 0));
  hal::SimCanBus bus(&clock, frames, "can0");
  bus.DownBetween(MonoTime{kStartNs + 195'000'000}, MonoTime{kStartNs + 305'000'000});
  CanDriverOptions o;
  o.source = 10;
  CanDriver drv(o, &bus, [&bus] { return bus.exhausted(); });
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop);

  const ReadBack rb = ReadLog(dir / "run");
  const auto recs = rb.Of(10, log::RecordType::kCanFrame);
  ASSERT_EQ(recs.size(), 50u - 11u);  // frames 20..30 arrived while it was down
  EXPECT_EQ(recs[19].capture_ns, kStartNs + 19 * 10'000'000);
  EXPECT_EQ(recs[19].flags, 0);
  EXPECT_EQ(recs[20].capture_ns, kStartNs + 31 * 10'000'000);
  EXPECT_EQ(recs[20].flags, log::kFlagDiscontinuity);
  EXPECT_GE(drv.counters().read_errors, 1u);
  EXPECT_TRUE(rb.HasNoteContaining("can: read failed"));
  EXPECT_TRUE(rb.HasNoteContaining("can: receiving again"));
}

// The kernel's receive-queue drop count (SO_RXQ_OVFL) rises between frames: the difference is
// counted as drops, the frame after the loss flagged and the loss noted.
TEST(CanDriver, KernelQueueDropsAreCountedFlaggedAndNoted) {
  TempDir dir("fw_can_qdrops");
  hal::VirtualClock clock(MonoTime{kStartNs});
  std::vector<hal::CanFrame> frames;
  for (int k = 0; k < 40; ++k) {
    hal::CanFrame f = Frame(kStartNs + (k + 1) * 10'000'000, 0x200, 4, false, 0);
    // 7 lost before frame 10, 2 more before frame 30.
    f.queue_drops = k < 10 ? 0u : k < 30 ? 7u : 9u;
    frames.push_back(f);
  }
  hal::SimCanBus bus(&clock, frames, "can0");
  CanDriverOptions o;
  o.source = 10;
  CanDriver drv(o, &bus, [&bus] { return bus.exhausted(); });
  std::atomic<bool> stop{false};
  RunDrivers(&clock, {&drv}, dir / "run", &stop);

  const ReadBack rb = ReadLog(dir / "run");
  const auto recs = rb.Of(10, log::RecordType::kCanFrame);
  ASSERT_EQ(recs.size(), frames.size());  // every frame received is logged
  for (size_t i = 0; i < recs.size(); ++i) {
    const bool after_loss = i == 10 || i == 30;
    EXPECT_EQ(recs[i].flags, after_loss ? log::kFlagDiscontinuity : 0) << i;
  }
  EXPECT_EQ(drv.counters().queue_drops, 9u);
  EXPECT_EQ(rb.Counters(10).drops, 9u);
  EXPECT_EQ(rb.Counters(10).records, frames.size());
  EXPECT_TRUE(rb.HasNoteContaining("can: 7 frames dropped by the kernel's receive queue"));
}

TEST(CanDriver, DlcOfEveryLength) {
  const uint8_t expected[65] = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  9,  9,  9,  10, 10, 10, 10,
                                11, 11, 11, 11, 12, 12, 12, 12, 13, 13, 13, 13, 13, 13, 13, 13, 14,
                                14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 15, 15,
                                15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15};
  for (int len = 0; len <= 64; ++len) {
    EXPECT_EQ(CanDlcFromLength(static_cast<uint8_t>(len)), expected[len]) << len;
  }
}

}  // namespace
}  // namespace dgkit::firmware
