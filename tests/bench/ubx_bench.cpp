// UBX framer and decoder throughput in MB/s of input (docs/performance.md).
// Inputs: the real u-blox 6 capture ubx_20080526.ubx (RXM-RAW/SFRB with NMEA between frames),
// repeated to 16 MiB, and a synthetic stream of 16 MiB of RXM-RAWX frames (32 measurements).
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <random>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/common/ubx_messages.hpp"
#include "test_paths.hpp"

namespace {

constexpr size_t kStreamBytes = 16 << 20;

const std::vector<uint8_t>& RealStream() {
  static const std::vector<uint8_t> stream = [] {
    std::ifstream in(DGKIT_DATA_DIR + "/gnss/rtklib-ubx/ubx_20080526.ubx", std::ios::binary);
    std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), {});
    std::vector<uint8_t> out;
    while (!file.empty() && out.size() < kStreamBytes)
      out.insert(out.end(), file.begin(), file.end());
    return out;
  }();
  return stream;
}

const std::vector<uint8_t>& RawxStream() {
  static const std::vector<uint8_t> stream = [] {
    std::mt19937 rng(1);
    std::vector<uint8_t> out;
    while (out.size() < kStreamBytes) {
      std::vector<uint8_t> p(16 + 32 * 32);
      for (auto& b : p) b = static_cast<uint8_t>(rng());
      p[11] = 32;
      auto f = dgkit::ubx::EncodeFrame(0x02, 0x15, p).value();
      out.insert(out.end(), f.begin(), f.end());
    }
    return out;
  }();
  return stream;
}

// Decodes a frame into its struct (the ground's hot path), not JSON.
size_t Decode(const dgkit::ubx::Frame& f) {
  using namespace dgkit::ubx;
  if (f.cls == kRxmRaw.cls && f.id == kRxmRaw.id) return DecodeRxmRaw(f.payload)->sats.size();
  if (f.cls == kRxmSfrb.cls && f.id == kRxmSfrb.id) return DecodeRxmSfrb(f.payload)->words[0];
  if (f.cls == kRxmRawx.cls && f.id == kRxmRawx.id) return DecodeRxmRawx(f.payload)->meas.size();
  return 0;
}

void Run(benchmark::State& state, const std::vector<uint8_t>& stream, bool decode) {
  if (stream.empty()) {
    state.SkipWithError("input file missing");
    return;
  }
  const size_t chunk = static_cast<size_t>(state.range(0));
  size_t sink = 0;
  for (auto _ : state) {
    dgkit::ubx::Framer framer;
    auto on = [&](const dgkit::ubx::Frame& f) { sink += decode ? Decode(f) : f.payload.size(); };
    for (size_t pos = 0; pos < stream.size(); pos += chunk) {
      framer.Push(
          std::span<const uint8_t>(stream).subspan(pos, std::min(chunk, stream.size() - pos)), on);
    }
    framer.Finish(on);
    benchmark::DoNotOptimize(sink);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * stream.size()));
}

void BM_FrameReal(benchmark::State& s) {
  Run(s, RealStream(), false);
}
void BM_FrameDecodeReal(benchmark::State& s) {
  Run(s, RealStream(), true);
}
void BM_FrameRawx(benchmark::State& s) {
  Run(s, RawxStream(), false);
}
void BM_FrameDecodeRawx(benchmark::State& s) {
  Run(s, RawxStream(), true);
}

}  // namespace

// Chunk sizes: a UART read (64 B) and a file read (64 KiB).
BENCHMARK(BM_FrameReal)->Arg(64)->Arg(65536)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrameDecodeReal)->Arg(64)->Arg(65536)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrameRawx)->Arg(64)->Arg(65536)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrameDecodeRawx)->Arg(64)->Arg(65536)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
