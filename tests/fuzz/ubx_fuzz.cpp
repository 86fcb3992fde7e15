// libFuzzer target: the UBX framer and every decoder on arbitrary bytes. Checks, besides "no
// crash, no UB": every byte is accounted for exactly once, and chunking (driven by the input's
// first byte) does not change the frames or the counters.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "dgkit/common/ubx.hpp"
#include "dgkit/common/ubx_messages.hpp"

namespace {

struct Run {
  std::vector<uint64_t> offsets;
  dgkit::ubx::FramerStats stats;
  std::optional<dgkit::ubx::TruncatedTail> tail;
};

Run Frame(std::span<const uint8_t> data, size_t chunk) {
  Run r;
  dgkit::ubx::Framer framer;
  auto on = [&](const dgkit::ubx::Frame& f) {
    r.offsets.push_back(f.offset);
    // Every decoder must cope with whatever payload the frame carries.
    (void)dgkit::ubx::UbxToJson(f.cls, f.id, f.payload).dump();
  };
  for (size_t pos = 0; pos < data.size(); pos += chunk) {
    framer.Push(data.subspan(pos, std::min(chunk, data.size() - pos)), on);
  }
  framer.Finish(on);
  r.stats = framer.stats();
  r.tail = framer.truncated_tail();
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t chunk = 1 + data[0] % 64;
  const std::span<const uint8_t> input(data + 1, size - 1);
  const Run whole = Frame(input, input.size() + 1);
  const Run chunked = Frame(input, chunk);
  const uint64_t tail = whole.tail ? whole.tail->bytes_present : 0;
  if (whole.stats.bytes_in != whole.stats.frame_bytes + whole.stats.garbage_bytes + tail) {
    std::abort();
  }
  if (!(whole.offsets == chunked.offsets) || !(whole.stats == chunked.stats) ||
      whole.tail != chunked.tail) {
    std::abort();
  }
  return 0;
}
