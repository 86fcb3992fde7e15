// Throughput of the log path (docs/performance.md, "Log writer"): LogWriter appending realistic
// records into files under /tmp (40-byte IMU payloads, 1 KB UBX frames, and the payload's mix),
// with the default policy (fdatasync every 200 ms of capture time, capture times following
// CLOCK_MONOTONIC); CRC-32C on both paths; the reader.
// Bytes counted are file bytes (records with their 24 bytes of framing).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "dgkit/common/crc32c.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/log_writer.hpp"

namespace {

using namespace dgkit::log;

dgkit::MonoTime Now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return dgkit::MonoTime{static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec};
}

std::string BenchDir(const char* name) {
  return "/tmp/dgkit-log-bench-" + std::to_string(getpid()) + "-" + name;
}

// Appends records of the given payload sizes (cycled) for the benchmark's iterations. Finished
// segments (64 MiB) are deleted outside the timed region so the disk use stays bounded.
void RunWriter(benchmark::State& state, const std::vector<size_t>& sizes, bool sync) {
  const std::string dir = BenchDir("w");
  std::filesystem::remove_all(dir);
  WriterOptions o;
  o.directory = dir;
  o.metadata_json = R"({"host":"bench"})";
  o.max_segment_bytes = 64ull << 20;
  o.sync = sync;
  auto writer = LogWriter::Open(o);
  if (!writer.ok()) {
    state.SkipWithError(writer.message().c_str());
    return;
  }
  std::vector<std::vector<uint8_t>> payloads;
  std::mt19937_64 rng(1);
  for (size_t n : sizes) {
    std::vector<uint8_t> p(n);
    for (auto& b : p) b = static_cast<uint8_t>(rng());
    payloads.push_back(std::move(p));
  }
  uint64_t bytes = 0;
  size_t k = 0;
  uint64_t n = 0;
  dgkit::MonoTime now = Now();
  uint32_t segment = writer->segment_index();
  std::string previous = writer->segment_path();
  for (auto _ : state) {
    const auto& p = payloads[k];
    if (++k == payloads.size()) k = 0;
    // Capture times follow the real clock (so the 200 ms sync interval is real time), read
    // every 16 records: in dglogd the drivers take them, not the writer thread.
    if ((n++ & 15) == 0) now = Now();
    dgkit::Status s = writer->Append(RecordType::kImuRaw, 0, 1, now, p);
    if (!s.ok()) [[unlikely]] {
      state.SkipWithError(s.message().c_str());
      break;
    }
    bytes += p.size() + kRecordOverheadBytes;
    if (writer->segment_index() != segment) [[unlikely]] {
      state.PauseTiming();
      std::filesystem::remove(previous);
      segment = writer->segment_index();
      previous = writer->segment_path();
      state.ResumeTiming();
    }
  }
  if (dgkit::Status s = writer->Close(); !s.ok()) state.SkipWithError(s.message().c_str());
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
  state.counters["syncs"] = static_cast<double>(writer->counters().syncs);
  state.counters["writes"] = static_cast<double>(writer->counters().writes);
  std::filesystem::remove_all(dir);
}

void BM_WriterImu40(benchmark::State& state) {
  RunWriter(state, {40}, true);
}
void BM_WriterUbx1k(benchmark::State& state) {
  RunWriter(state, {1024}, true);
}
// The byte mix of a payload second: 2000 IMU samples, ~10 UBX frames of 40..2000 bytes.
void BM_WriterMixed(benchmark::State& state) {
  std::vector<size_t> sizes(200, 40);
  sizes[50] = 1024;
  sizes[150] = 100;
  RunWriter(state, sizes, true);
}
void BM_WriterImu40NoSync(benchmark::State& state) {
  RunWriter(state, {40}, false);
}
void BM_WriterUbx1kNoSync(benchmark::State& state) {
  RunWriter(state, {1024}, false);
}

BENCHMARK(BM_WriterImu40)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_WriterUbx1k)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_WriterMixed)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_WriterImu40NoSync)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_WriterUbx1kNoSync)->MinTime(2.0)->UseRealTime();

void RunCrc(benchmark::State& state, uint32_t (*fn)(const uint8_t*, size_t, uint32_t)) {
  std::vector<uint8_t> buf(static_cast<size_t>(state.range(0)));
  std::mt19937_64 rng(2);
  for (auto& b : buf) b = static_cast<uint8_t>(rng());
  uint32_t crc = 0;
  for (auto _ : state) {
    crc = fn(buf.data(), buf.size(), crc);
    benchmark::DoNotOptimize(crc);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}
void BM_Crc32cPortable(benchmark::State& state) {
  RunCrc(state, &dgkit::Crc32cPortable);
}
void BM_Crc32cHardware(benchmark::State& state) {
  if (!dgkit::Crc32cHardwareAvailable()) {
    state.SkipWithError("no SSE4.2");
    return;
  }
  RunCrc(state, &dgkit::Crc32cHardware);
}
BENCHMARK(BM_Crc32cPortable)->Arg(64)->Arg(1024)->Arg(65536);
BENCHMARK(BM_Crc32cHardware)->Arg(64)->Arg(1024)->Arg(65536);

// Reader over a 64 MiB segment of the mixed sizes, from the file (page cache warm) and from
// memory.
const std::string& ReaderSegment() {
  static const std::string path = [] {
    const std::string dir = BenchDir("r");
    std::filesystem::remove_all(dir);
    WriterOptions o;
    o.directory = dir;
    o.sync = false;
    auto w = LogWriter::Open(o);
    std::vector<uint8_t> imu(40, 0x11), ubx(1024, 0x22);
    int64_t t = 0;
    while (w->segment_bytes() < (64u << 20)) {
      for (int i = 0; i < 199; ++i)
        (void)w->Append(RecordType::kImuRaw, 0, 1, dgkit::MonoTime{++t}, imu);
      (void)w->Append(RecordType::kGnssRaw, 0, 2, dgkit::MonoTime{++t}, ubx);
    }
    std::string p = w->segment_path();
    (void)w->Close();
    return p;
  }();
  return path;
}

void BM_ReaderFile(benchmark::State& state) {
  const std::string& path = ReaderSegment();
  uint64_t bytes = 0;
  for (auto _ : state) {
    auto reader = LogReader::Open({path});
    Record r;
    while (reader->Next(&r)) bytes += r.size();
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
}
void BM_ReaderMemory(benchmark::State& state) {
  const std::string& path = ReaderSegment();
  std::vector<uint8_t> data(std::filesystem::file_size(path));
  FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr || std::fread(data.data(), 1, data.size(), f) != data.size()) {
    state.SkipWithError("cannot read the segment");
    if (f) std::fclose(f);
    return;
  }
  std::fclose(f);
  uint64_t bytes = 0;
  for (auto _ : state) {
    auto reader = SegmentReader::FromBuffer(data);
    Record r;
    while (reader->Next(&r)) bytes += r.size();
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
}
// The parts of one IMU append: the capture clock read, and the record encoding alone.
void BM_CaptureClock(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(Now());
}
void BM_EncodeRecordImu40(benchmark::State& state) {
  std::vector<uint8_t> payload(40, 0x33), out(64);
  int64_t t = 0;
  for (auto _ : state) {
    EncodeRecord(RecordType::kImuRaw, 0, 1, dgkit::MonoTime{++t}, payload, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * 64);
}
BENCHMARK(BM_CaptureClock);
BENCHMARK(BM_EncodeRecordImu40);

BENCHMARK(BM_ReaderFile)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReaderMemory)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove_all(BenchDir("r"));
  return 0;
}
