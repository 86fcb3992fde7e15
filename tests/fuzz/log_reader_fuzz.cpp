// libFuzzer target for the log reader (docs/log-format.md, section 11). Each input is read
// (1) as raw bytes and (2) as a recipe for a well-formed log (records with correct CRCs, then a
// few byte flips and a cut, all chosen by the input), so the fuzzer reaches valid records, the
// payload decoders and recovery. Invariants are checked with __builtin_trap() so that any
// violation is a crash the fuzzer reports.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "dgkit/common/crc32c.hpp"
#include "dgkit/common/log_format.hpp"
#include "dgkit/common/log_reader.hpp"

namespace {

using namespace dgkit::log;

#define FUZZ_CHECK(cond)           \
  do {                             \
    if (!(cond)) __builtin_trap(); \
  } while (0)

void CheckReader(std::span<const uint8_t> data) {
  for (bool salvage : {false, true}) {
    auto reader =
        SegmentReader::FromBuffer(data, "fuzz", ReaderOptions{.salvage_damaged_header = salvage});
    if (!reader.ok()) {
      FUZZ_CHECK(reader.message().rfind("fuzz: ", 0) == 0);
      FUZZ_CHECK(reader.message().find('\n') == std::string::npos);
      continue;
    }
    if (reader->header_valid()) (void)ParseMetadata(reader->header().metadata_json);
    std::vector<std::pair<uint64_t, uint64_t>> records;
    Record r;
    uint64_t last_end = 0;
    while (reader->Next(&r)) {
      const uint64_t end = r.offset + r.size();
      FUZZ_CHECK(end <= data.size());
      FUZZ_CHECK(r.offset >= last_end);
      FUZZ_CHECK(r.payload.data() == data.data() + r.offset + kRecordHeaderBytes);
      const uint8_t* p = data.data() + r.offset;
      FUZZ_CHECK(std::memcmp(p, kSyncBytes.data(), 4) == 0);
      uint32_t stored;
      std::memcpy(&stored, p + r.size() - 4, 4);
      FUZZ_CHECK(dgkit::Crc32cPortable(p, r.size() - 4) == stored);
      auto json = PayloadToJson(r.type, r.payload);
      if (json.ok()) (void)json->dump();  // throws on invalid UTF-8: a decoder bug
      records.push_back({r.offset, end});
      last_end = end;
    }
    // Damage ranges: ordered, disjoint, inside the input, never overlapping a record.
    uint64_t prev = 0;
    size_t k = 0;
    for (const Damage& d : reader->damage()) {
      FUZZ_CHECK(d.begin < d.end && d.begin >= prev && d.end <= data.size());
      while (k < records.size() && records[k].second <= d.begin) ++k;
      FUZZ_CHECK(k == records.size() || records[k].first >= d.end);
      prev = d.end;
    }
    if (reader->torn_tail()) {
      FUZZ_CHECK(reader->torn_tail()->offset >= last_end);
      FUZZ_CHECK(reader->torn_tail()->offset + reader->torn_tail()->bytes == data.size());
      FUZZ_CHECK(reader->torn_tail()->offset >= prev);
    } else {
      FUZZ_CHECK(reader->position() == data.size());
    }
  }
}

std::vector<uint8_t> BuildLog(FuzzedDataProvider& in) {
  SegmentHeader h;
  h.segment_index = in.ConsumeIntegral<uint32_t>();
  h.metadata_json = in.ConsumeBool() ? "{}" : R"({"host":"fuzz","sources":[]})";
  std::vector<uint8_t> out = *EncodeSegmentHeader(h);
  const int n = in.ConsumeIntegralInRange<int>(0, 40);
  for (int i = 0; i < n && in.remaining_bytes() > 0; ++i) {
    const auto type = static_cast<RecordType>(in.ConsumeIntegralInRange<int>(0, 9));
    const uint8_t flags = in.ConsumeIntegral<uint8_t>();
    const uint16_t source = in.ConsumeIntegral<uint16_t>();
    const int64_t capture = in.ConsumeIntegral<int64_t>();
    const size_t len = in.ConsumeIntegralInRange<size_t>(0, 3000);
    std::vector<uint8_t> payload = in.ConsumeBytes<uint8_t>(len);
    const size_t at = out.size();
    out.resize(at + payload.size() + kRecordOverheadBytes);
    EncodeRecord(type, flags, source, dgkit::MonoTime{capture}, payload, out.data() + at);
  }
  const int flips = in.ConsumeIntegralInRange<int>(0, 4);
  for (int i = 0; i < flips && !out.empty(); ++i) {
    const size_t at = in.ConsumeIntegralInRange<size_t>(0, out.size() - 1);
    out[at] ^= in.ConsumeIntegral<uint8_t>();
  }
  if (in.ConsumeBool()) out.resize(in.ConsumeIntegralInRange<size_t>(0, out.size()));
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  CheckReader(std::span<const uint8_t>(data, size));
  FuzzedDataProvider in(data, size);
  const std::vector<uint8_t> built = BuildLog(in);
  CheckReader(built);
  return 0;
}
