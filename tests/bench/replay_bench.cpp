// Cost per logged IMU sample in dglogd's replay (issue 4, must-show 5; docs/performance.md):
// the ADIS16488 register emulator behind SpiBus, DR edges on the virtual clock, the driver (29
// pipelined frames per sample), its SPSC ring, the writer thread and the log file under /tmp.
// Process CPU time (all threads) per sample is the figure; the wall time is reported too.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "dgkit/firmware/adis16488_driver.hpp"
#include "dgkit/firmware/run.hpp"
#include "dgkit/hal/sim.hpp"

namespace {

namespace fw = dgkit::firmware;
namespace hal = dgkit::hal;
namespace a = dgkit::adis16488;

void BM_ReplayAdis16488Sample(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int64_t t0 = 1'000'000'000;
  const double period_ns = 1e9 / 2460.0;
  std::vector<hal::Adis16488Emulator::Sample> samples(static_cast<size_t>(n));
  std::vector<hal::EdgeEvent> edges(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    auto& s = samples[static_cast<size_t>(k)];
    s.data_ready = dgkit::MonoTime{t0 + static_cast<int64_t>(k * period_ns)};
    for (size_t w = 0; w < a::kSampleWordCount; ++w) s.words[w] = static_cast<uint16_t>(k + w);
    s.words[a::word::kSeqCnt] = static_cast<uint16_t>(k + 1);
    s.words[a::word::kSysEFlag] = 0;
    edges[static_cast<size_t>(k)].kernel_time = s.data_ready;
  }
  const std::string dir = "/tmp/dgkit_replay_bench_" + std::to_string(getpid());
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    hal::VirtualClock clock(dgkit::MonoTime{t0 - 1'000'000});
    hal::Adis16488Emulator spi(&clock, samples);
    hal::SimEdgeEvents dr(&clock, edges, "dr");
    fw::LoggerRun run;
    run.drivers.push_back(
        std::make_unique<fw::Adis16488Driver>(fw::Adis16488DriverOptions{}, &spi, &dr));
    run.pipeline.writer.directory = dir;
    run.pipeline.writer.sync = false;  // as dglogd --replay --speed max
    run.pipeline.writer.start_mono = clock.Now();
    run.pipeline.capture_watermark = true;
    run.pipeline.writer_idle_ns = 50'000'000;
    run.pipeline.min_free_bytes = 0;
    std::atomic<bool> stop{false};
    state.ResumeTiming();
    auto r = fw::RunLogger(std::move(run), &clock, stop);
    if (!r.ok() || !r->writer.ok() || r->status.records_written < static_cast<uint64_t>(n)) {
      state.SkipWithError("replay failed");
      break;
    }
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["cpu_ns_per_sample"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
// 100 s of the ADIS16488 at 2460 Hz per iteration.
BENCHMARK(BM_ReplayAdis16488Sample)
    ->Arg(246'000)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
