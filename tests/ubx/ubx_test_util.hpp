// Helpers shared by the UBX tests: reading files, running the framer with a chunking policy and
// recording everything it produced, so that different chunkings can be compared.
#pragma once

#include <cstdint>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "dgkit/common/ubx.hpp"

namespace dgkit::ubx::testing {

inline std::optional<std::vector<uint8_t>> ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

// Bytes after gpsd's leading '#' comment lines (test-only twin of the io skipper: a line
// starting with '#' up to and including its '\n', repeated).
inline size_t LeadingCommentLength(std::span<const uint8_t> d) {
  size_t i = 0;
  while (i < d.size() && d[i] == '#') {
    while (i < d.size() && d[i] != '\n') ++i;
    if (i < d.size()) ++i;
  }
  return i;
}

struct RecordedFrame {
  uint8_t cls, id;
  uint64_t offset;
  std::vector<uint8_t> bytes;
  bool operator==(const RecordedFrame&) const = default;
};

struct Recording {
  std::vector<RecordedFrame> frames;
  FramerStats stats;
  std::optional<TruncatedTail> tail;
  size_t max_capacity = 0;
};

// chunk == 0: whole input at once; chunk > 0: fixed chunk size; seed != 0: random chunk sizes
// in [1, max_random_chunk].
inline Recording RunFramer(std::span<const uint8_t> data, size_t chunk, uint32_t seed = 0,
                           size_t max_random_chunk = 4096, uint64_t start_offset = 0) {
  Recording r;
  Framer framer(start_offset);
  auto on = [&](const Frame& f) {
    r.frames.push_back(
        {f.cls, f.id, f.offset, std::vector<uint8_t>(f.bytes.begin(), f.bytes.end())});
  };
  std::mt19937 rng(seed);
  std::uniform_int_distribution<size_t> dist(1, max_random_chunk);
  size_t pos = 0;
  while (pos < data.size()) {
    size_t n = chunk == 0 ? data.size() : chunk;
    if (seed != 0) n = dist(rng);
    n = std::min(n, data.size() - pos);
    framer.Push(data.subspan(pos, n), on);
    r.max_capacity = std::max(r.max_capacity, framer.buffer_capacity());
    pos += n;
  }
  framer.Finish(on);
  r.stats = framer.stats();
  r.tail = framer.truncated_tail();
  return r;
}

}  // namespace dgkit::ubx::testing
