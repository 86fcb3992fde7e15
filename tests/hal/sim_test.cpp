// The simulated HAL: virtual time, timed device streams, and the ADIS16488 register emulator
// driven through the real codec's SPI sequences.
#include "dgkit/hal/sim.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

namespace dgkit::hal {
namespace {

TEST(VirtualClock, TimeJumpsOnlyWhenEveryParticipantWaits) {
  VirtualClock clock(MonoTime{1'000});
  std::mutex mu;
  std::vector<std::pair<int, int64_t>> wakes;  // (thread, virtual time at wake-up)
  const int kThreads = 3;
  for (int i = 0; i < kThreads; ++i) clock.AddParticipant();
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int id = 0; id < kThreads; ++id) {
    threads.emplace_back([&, id] {
      // Thread id wakes every (id+1) virtual hours, 10 times.
      for (int k = 1; k <= 10; ++k) {
        const MonoTime t{1'000 + k * (id + 1) * 3'600 * kNsPerSecond};
        clock.SleepUntil(t);
        std::lock_guard<std::mutex> lock(mu);
        wakes.emplace_back(id, clock.Now().ns);
        EXPECT_EQ(clock.Now(), t);  // woken exactly at its time: nobody else ran time past it
      }
      clock.RemoveParticipant();
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(wakes.size(), 30u);
  for (size_t i = 1; i < wakes.size(); ++i) EXPECT_LE(wakes[i - 1].second, wakes[i].second);
  EXPECT_EQ(clock.Now().ns, 1'000 + 30 * 3'600 * kNsPerSecond);  // thread 2's last wake-up
  // 30 virtual hours in well under a real second.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST(VirtualClock, ABusyParticipantHoldsTime) {
  VirtualClock clock(MonoTime{0});
  clock.AddParticipant();  // the sleeper
  clock.AddParticipant();  // this thread, busy
  std::atomic<bool> woke{false};
  std::thread sleeper([&] {
    clock.SleepUntil(MonoTime{kNsPerSecond});
    woke = true;
    clock.RemoveParticipant();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(woke.load());
  EXPECT_EQ(clock.Now().ns, 0);
  clock.RemoveParticipant();  // this thread leaves: time may advance
  sleeper.join();
  EXPECT_TRUE(woke.load());
  EXPECT_EQ(clock.Now().ns, kNsPerSecond);
}

// Two participants due at the same instant: the second to arrive must wake the first, not jump
// time silently past it (a deadlock found in development).
TEST(VirtualClock, EqualWakeUpTimesWakeEveryone) {
  VirtualClock clock(MonoTime{0});
  clock.AddParticipant();
  clock.AddParticipant();
  std::atomic<int> done{0};
  auto worker = [&] {
    clock.SleepUntil(MonoTime{100});
    clock.SleepUntil(MonoTime{200});
    ++done;
    clock.RemoveParticipant();
  };
  std::thread a(worker), b(worker);
  for (int i = 0; i < 200 && done < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const bool finished = done == 2;
  if (!finished) clock.Stop();  // release the threads so that the test can end
  a.join();
  b.join();
  EXPECT_TRUE(finished);
  EXPECT_EQ(clock.Now().ns, 200);
}

TEST(SimEdgeEvents, DeliversEachEdgeAtItsExactKernelTime) {
  VirtualClock clock(MonoTime{0});
  clock.AddParticipant();
  std::vector<EdgeEvent> events;
  for (int i = 0; i < 5; ++i) {
    events.push_back({3, Edge::kRising, MonoTime{(i + 1) * 1'000'000'000LL + 123},
                      static_cast<uint64_t>(i + 1)});
  }
  SimEdgeEvents pps(&clock, events, "sim-pps");
  EdgeEvent out[4];
  std::vector<EdgeEvent> got;
  while (!pps.exhausted()) {
    auto n = pps.Wait(out, 10'000'000'000);
    ASSERT_TRUE(n.ok());
    ASSERT_EQ(*n, 1u);
    EXPECT_EQ(clock.Now(), out[0].kernel_time);
    got.push_back(out[0]);
  }
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[4].kernel_time.ns, 5'000'000'123);
  // Nothing left: a wait times out exactly after its timeout.
  const MonoTime before = clock.Now();
  auto n = pps.Wait(out, 250'000'000);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);
  EXPECT_EQ(clock.Now() - before, 250'000'000);
  clock.RemoveParticipant();
}

TEST(SimByteStream, BytesArriveAtTheirTimesAndWritesReachTheEmulator) {
  VirtualClock clock(MonoTime{0});
  clock.AddParticipant();
  SimByteStream s(&clock, {{MonoTime{100}, {1, 2, 3}}, {MonoTime{200}, {4, 5}}}, "sim-ublox");
  s.set_on_write([&](std::span<const uint8_t> data, MonoTime now) {
    // An ACK 5 ms later, carrying the first written byte.
    s.Inject(now + 5'000'000, {0xAC, data[0]});
  });
  uint8_t buf[16];
  MonoTime capture;
  auto n = s.Read(buf, 1'000'000'000, &capture);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 3u);
  EXPECT_EQ(capture.ns, 100);
  // A small buffer splits a chunk; the rest comes at the same time.
  n = s.Read({buf, 1}, 1'000'000'000, &capture);
  EXPECT_EQ(*n, 1u);
  EXPECT_EQ(buf[0], 4);
  n = s.Read(buf, 1'000'000'000, &capture);
  EXPECT_EQ(*n, 1u);
  EXPECT_EQ(buf[0], 5);
  EXPECT_EQ(capture.ns, 200);
  const uint8_t cmd[] = {0xB5, 0x62};
  ASSERT_TRUE(s.Write(cmd).ok());
  n = s.Read(buf, 1'000'000'000, &capture);
  ASSERT_EQ(*n, 2u);
  EXPECT_EQ(buf[1], 0xB5);
  EXPECT_EQ(capture.ns, 200 + 5'000'000);
  clock.RemoveParticipant();
}

TEST(SimByteStream, UnplugLosesTheBytesMeanwhileAndReopenWorksAfter) {
  VirtualClock clock(MonoTime{0});
  clock.AddParticipant();
  std::vector<SimByteStream::Chunk> chunks;
  for (int i = 0; i < 10; ++i)
    chunks.push_back({MonoTime{(i + 1) * 100'000'000LL}, {static_cast<uint8_t>(i)}});
  SimByteStream s(&clock, chunks, "sim");
  s.Unplug(MonoTime{350'000'000}, MonoTime{650'000'000});
  uint8_t buf[4];
  MonoTime capture;
  std::vector<uint8_t> got;
  int errors = 0;
  while (!s.exhausted() || errors == 0) {
    auto n = s.Read(buf, 1'000'000'000, &capture);
    if (!n.ok()) {
      ++errors;
      while (!s.Reopen().ok()) clock.SleepUntil(clock.Now() + 100'000'000);
      EXPECT_GE(clock.Now().ns, 650'000'000);
      continue;
    }
    got.insert(got.end(), buf, buf + *n);
  }
  EXPECT_EQ(errors, 1);
  EXPECT_EQ(got, (std::vector<uint8_t>{0, 1, 2, 6, 7, 8, 9}));  // 3, 4, 5 sent while unplugged
  clock.RemoveParticipant();
}

adis16488::SampleWords Words(uint16_t seq) {
  adis16488::SampleWords w{};
  for (size_t i = 0; i < w.size(); ++i) w[i] = static_cast<uint16_t>(seq * 100 + i);
  w[adis16488::word::kSeqCnt] = seq;
  return w;
}

std::vector<uint16_t> Transfer(SpiBus& bus, const std::vector<uint16_t>& tx) {
  std::vector<uint16_t> rx(tx.size());
  EXPECT_TRUE(bus.Transfer16(tx, rx, {}).ok());
  return rx;
}

TEST(Adis16488Emulator, IdentifiesItselfThroughTheCodecSequences) {
  VirtualClock clock(MonoTime{0});
  Adis16488Emulator adis(&clock, {});
  adis16488::SpiSequence seq;
  const size_t prod = seq.Read(adis16488::reg::kProdId);
  const size_t serial = seq.Read(adis16488::reg::kSerialNum);
  const size_t firm = seq.Read(adis16488::reg::kFirmRev);
  seq.Page(0);
  const auto rx = Transfer(adis, seq.Tx());
  auto values = seq.Results(rx);
  ASSERT_TRUE(values.ok()) << values.message();
  EXPECT_EQ((*values)[prod], adis16488::kProdIdValue);
  EXPECT_EQ((*values)[serial], 0x1234);
  EXPECT_EQ((*values)[firm], 0x0106);
  EXPECT_EQ(adis.page(), 0);
}

TEST(Adis16488Emulator, DecRateAndDataReadyConfigurationAndReset) {
  VirtualClock clock(MonoTime{0});
  Adis16488Emulator adis(&clock, {});
  Transfer(adis, *adis16488::DecRateWrite(9));
  EXPECT_EQ(adis.dec_rate(), 9);
  Transfer(adis, *adis16488::DataReadyConfigWrite(1, adis16488::DataReadyPolarity::kRising));
  EXPECT_EQ(adis.fnctio_ctrl(),
            *adis16488::FnctioCtrlDataReady(1, adis16488::DataReadyPolarity::kRising));
  EXPECT_EQ(adis.page(), 0);  // the codec's writes return to page 0
  Transfer(adis, adis16488::SoftwareResetWrite());
  EXPECT_EQ(adis.dec_rate(), 0);
  EXPECT_EQ(adis.resets(), 1u);
}

TEST(Adis16488Emulator, SampleReadReturnsTheOutputsOfTheLatestDataReadyEdge) {
  VirtualClock clock(MonoTime{0});
  clock.AddParticipant();
  Adis16488Emulator adis(&clock, {{MonoTime{1'000}, Words(1)}, {MonoTime{2'000}, Words(2)}});
  clock.SleepUntil(MonoTime{1'500});
  auto rx = Transfer(adis, adis16488::SampleReadTx());
  ASSERT_EQ(rx.size(), adis16488::kSampleWordCount + 1);
  auto words = adis16488::PipelinedReadRx(rx, adis16488::kSampleWordCount);
  ASSERT_TRUE(words.ok());
  const auto w1 = Words(1);
  EXPECT_TRUE(std::equal(words->begin(), words->end(), w1.begin()));
  clock.SleepUntil(MonoTime{2'000});
  rx = Transfer(adis, adis16488::SampleReadTx());
  words = adis16488::PipelinedReadRx(rx, adis16488::kSampleWordCount);
  EXPECT_EQ((*words)[adis16488::word::kSeqCnt], 2);
  EXPECT_EQ(adis.frames(), 2 * (adis16488::kSampleWordCount + 1));
  clock.RemoveParticipant();
}

}  // namespace
}  // namespace dgkit::hal
