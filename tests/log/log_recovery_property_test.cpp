// Recovery properties of the reader (issue 2, must-show 2; docs/log-format.md section 8), on an
// in-memory log of 10,000 mixed records with fixed seeds:
//   - cut at every offset of the last 4 KiB and at 1,000 random offsets elsewhere: exactly the
//     records completed before the cut, and a torn tail at the cut record's start when the cut
//     is inside a record;
//   - 1,000 single-byte corruptions: only the record holding that byte is lost, and one damage
//     range, exactly that record, is reported;
//   - random garbage, sync-word floods with hostile lengths, hostile header lengths: no crash,
//     no hang, and the reader's allocations stay bounded (measured by a counting operator new);
//   - and, with the same counter, that Append and Next allocate nothing per record.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <vector>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/crc32c.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/log_writer.hpp"
#include "log/log_test_util.hpp"

// ---- Allocation accounting (whole test binary) ----
namespace {
std::atomic<int64_t> g_live_bytes{0};
std::atomic<int64_t> g_peak_bytes{0};
std::atomic<int64_t> g_largest_block{0};
std::atomic<int64_t> g_alloc_count{0};

void* CountedAlloc(size_t n) {
  void* p = std::malloc(n + 16);
  if (p == nullptr) throw std::bad_alloc();
  *static_cast<size_t*>(p) = n;
  g_alloc_count.fetch_add(1);
  const int64_t live = g_live_bytes.fetch_add(static_cast<int64_t>(n)) + static_cast<int64_t>(n);
  int64_t peak = g_peak_bytes.load();
  while (live > peak && !g_peak_bytes.compare_exchange_weak(peak, live)) {
  }
  int64_t largest = g_largest_block.load();
  while (static_cast<int64_t>(n) > largest &&
         !g_largest_block.compare_exchange_weak(largest, static_cast<int64_t>(n))) {
  }
  return static_cast<char*>(p) + 16;
}
void CountedFree(void* q) {
  if (q == nullptr) return;
  void* p = static_cast<char*>(q) - 16;
  g_live_bytes.fetch_sub(static_cast<int64_t>(*static_cast<size_t*>(p)));
  std::free(p);
}
}  // namespace

void* operator new(size_t n) {
  return CountedAlloc(n);
}
void* operator new[](size_t n) {
  return CountedAlloc(n);
}
void operator delete(void* p) noexcept {
  CountedFree(p);
}
void operator delete[](void* p) noexcept {
  CountedFree(p);
}
void operator delete(void* p, size_t) noexcept {
  CountedFree(p);
}
void operator delete[](void* p, size_t) noexcept {
  CountedFree(p);
}

namespace dgkit::log {
namespace {

struct Expected {
  uint64_t offset;
  uint64_t size;  // whole record
  RecordType type;
  uint8_t flags;
  uint16_t source;
  MonoTime capture;
};

struct TestLog {
  std::vector<uint8_t> bytes;
  size_t header_size = 0;
  std::vector<Expected> records;
};

// A log of `count` records of random types (the 7 defined and an unknown one), flags, sources
// and payloads; sizes mostly small like IMU samples, some UBX-sized, up to 2000 bytes.
TestLog BuildLog(uint64_t seed, size_t count) {
  std::mt19937_64 rng(seed);
  TestLog log;
  SegmentHeader h;
  h.segment_index = 3;
  for (auto& b : h.run_uuid) b = static_cast<uint8_t>(rng());
  h.start_mono = MonoTime{1'000'000'000};
  h.metadata_json = R"({"host":"property-test","sources":[{"source":1,"model":"ADIS16488"}]})";
  log.bytes = *EncodeSegmentHeader(h);
  log.header_size = log.bytes.size();
  int64_t t = h.start_mono.ns;
  std::vector<uint8_t> payload;
  for (size_t i = 0; i < count; ++i) {
    const int kind = static_cast<int>(rng() % 100);
    size_t n;
    if (kind < 70) {
      n = rng() % 65;
    } else if (kind < 95) {
      n = 64 + rng() % 1037;
    } else {
      n = 1100 + rng() % 901;
    }
    const int t8 = static_cast<int>(rng() % 8);
    const RecordType type =
        t8 == 7 ? static_cast<RecordType>(200) : static_cast<RecordType>(t8 + 1);
    const uint8_t flags = static_cast<uint8_t>(rng() % 4 == 0 ? kFlagDiscontinuity : 0);
    const uint16_t source = static_cast<uint16_t>(rng());
    t += static_cast<int64_t>(rng() % 1'000'000);
    payload.resize(n);
    for (auto& b : payload) b = static_cast<uint8_t>(rng());
    const size_t at = log.bytes.size();
    log.bytes.resize(at + n + kRecordOverheadBytes);
    EncodeRecord(type, flags, source, MonoTime{t}, payload, log.bytes.data() + at);
    log.records.push_back({at, n + kRecordOverheadBytes, type, flags, source, MonoTime{t}});
  }
  return log;
}

// Drains `reader` and checks that it yields exactly the records `want` of `log` (by index), in
// order, with the original bytes. Plain comparisons in the loop (this runs ~10^8 times), a
// gtest failure with the details on the first mismatch.
void ExpectRecords(SegmentReader& reader, const TestLog& log, const std::vector<size_t>& want,
                   const char* what, uint64_t where) {
  Record r;
  size_t k = 0;
  while (reader.Next(&r)) {
    if (k >= want.size()) {
      ADD_FAILURE() << what << " " << where << ": extra record at " << r.offset;
      return;
    }
    const Expected& e = log.records[want[k]];
    const bool same =
        r.offset == e.offset && r.size() == e.size && r.type == e.type && r.flags == e.flags &&
        r.source == e.source && r.capture == e.capture && r.segment_index == 3u &&
        std::memcmp(r.payload.data(), log.bytes.data() + e.offset + kRecordHeaderBytes,
                    r.payload.size()) == 0;
    if (!same) {
      ADD_FAILURE() << what << " " << where << ": record " << k << " at offset " << r.offset
                    << " (size " << r.size() << ") differs from record " << want[k] << " at offset "
                    << e.offset << " (size " << e.size << ")";
      return;
    }
    ++k;
  }
  EXPECT_EQ(k, want.size()) << what << " " << where << ": records missing";
}

class LogRecovery : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { log_ = new TestLog(BuildLog(20260526, 10'000)); }
  static void TearDownTestSuite() {
    delete log_;
    log_ = nullptr;
  }
  static TestLog* log_;
};
TestLog* LogRecovery::log_ = nullptr;

TEST_F(LogRecovery, IntactLogReadsBack) {
  const TestLog& log = *log_;
  ASSERT_GE(log.records.size(), 10'000u);
  auto reader = SegmentReader::FromBuffer(log.bytes);
  ASSERT_TRUE(reader.ok()) << reader.message();
  std::vector<size_t> all(log.records.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  ExpectRecords(*reader, log, all, "intact", 0);
  EXPECT_TRUE(reader->damage().empty());
  EXPECT_FALSE(reader->torn_tail().has_value());
  EXPECT_EQ(reader->position(), log.bytes.size());
}

// The records that end at or before `cut`, and the start of the record the cut is inside.
void CheckCut(const TestLog& log, uint64_t cut) {
  const std::span<const uint8_t> prefix(log.bytes.data(), cut);
  auto reader = SegmentReader::FromBuffer(prefix, "cut");
  if (cut < log.header_size) {
    ASSERT_FALSE(reader.ok()) << "cut " << cut;
    if (cut == 0) {
      EXPECT_EQ(reader.message(), "cut: empty file");
    } else {
      EXPECT_EQ(reader.message().rfind("cut: truncated header (", 0), 0u) << reader.message();
    }
    return;
  }
  ASSERT_TRUE(reader.ok()) << "cut " << cut << ": " << reader.message();
  // First record that does not end before the cut.
  const auto it =
      std::partition_point(log.records.begin(), log.records.end(),
                           [cut](const Expected& e) { return e.offset + e.size <= cut; });
  const size_t complete = static_cast<size_t>(it - log.records.begin());
  std::vector<size_t> want(complete);
  for (size_t i = 0; i < complete; ++i) want[i] = i;
  ExpectRecords(*reader, log, want, "cut", cut);
  EXPECT_TRUE(reader->damage().empty())
      << "cut " << cut << ": damage at " << reader->damage()[0].begin;
  const bool inside = it != log.records.end() && it->offset < cut;
  if (inside) {
    ASSERT_TRUE(reader->torn_tail().has_value()) << "cut " << cut;
    EXPECT_EQ(reader->torn_tail()->offset, it->offset) << "cut " << cut;
    EXPECT_EQ(reader->torn_tail()->bytes, cut - it->offset);
    EXPECT_EQ(reader->torn_tail()->path, "cut");
  } else {
    EXPECT_FALSE(reader->torn_tail().has_value()) << "cut " << cut << " at a record boundary";
  }
}

TEST_F(LogRecovery, CutAtEveryOffsetOfTheLast4KiB) {
  const TestLog& log = *log_;
  const uint64_t size = log.bytes.size();
  for (uint64_t cut = size - 4096; cut <= size; ++cut) {
    CheckCut(log, cut);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST_F(LogRecovery, CutAtRandomOffsetsElsewhere) {
  const TestLog& log = *log_;
  std::mt19937_64 rng(4242);
  const uint64_t limit = log.bytes.size() - 4096;
  std::vector<uint64_t> cuts = {
      0, 1, 7, 8, 51, 52, log.header_size - 1, log.header_size, log.header_size + 1};
  while (cuts.size() < 1000 + 9) cuts.push_back(rng() % limit);
  for (uint64_t cut : cuts) {
    CheckCut(log, cut);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST_F(LogRecovery, SingleByteCorruptionLosesOnlyThatRecord) {
  TestLog& log = *log_;
  std::mt19937_64 rng(777);
  const uint64_t area = log.bytes.size() - log.header_size;
  size_t in_sync = 0, in_header = 0, in_payload = 0, in_crc = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const uint64_t at = log.header_size + rng() % area;
    const uint8_t mask = static_cast<uint8_t>(1 + rng() % 255);  // never the identity
    const auto it =
        std::partition_point(log.records.begin(), log.records.end(),
                             [at](const Expected& e) { return e.offset + e.size <= at; });
    ASSERT_NE(it, log.records.end());
    const size_t hit = static_cast<size_t>(it - log.records.begin());
    const uint64_t rel = at - it->offset;
    (rel < 4                    ? in_sync
     : rel < kRecordHeaderBytes ? in_header
     : rel < it->size - 4       ? in_payload
                                : in_crc)++;
    log.bytes[at] ^= mask;
    auto reader = SegmentReader::FromBuffer(log.bytes, "flip");
    ASSERT_TRUE(reader.ok());
    std::vector<size_t> want;
    want.reserve(log.records.size() - 1);
    for (size_t i = 0; i < log.records.size(); ++i) {
      if (i != hit) want.push_back(i);
    }
    ExpectRecords(*reader, log, want, "flip at", at);
    log.bytes[at] ^= mask;  // restore before any assertion can return
    ASSERT_EQ(reader->damage().size(), 1u) << "flip at " << at;
    const Damage& d = reader->damage()[0];
    EXPECT_EQ(d.path, "flip");
    EXPECT_EQ(d.begin, it->offset) << "flip at " << at;
    EXPECT_EQ(d.end, it->offset + it->size) << "flip at " << at;
    EXPECT_LE(d.begin, at);
    EXPECT_GT(d.end, at);
    EXPECT_FALSE(reader->torn_tail().has_value()) << "flip at " << at;
    if (::testing::Test::HasFailure()) return;
  }
  // The draw reached every part of a record.
  EXPECT_GT(in_sync, 0u);
  EXPECT_GT(in_header, 0u);
  EXPECT_GT(in_payload, 0u);
  EXPECT_GT(in_crc, 0u);
}

// Directed, exhaustive: every byte of the first and of the last three records of a small log,
// with three masks each. The last records are where a damaged length could pass for a torn
// tail; the header check must make it damage.
TEST(LogRecoveryDirected, EveryByteOfTheEdgeRecords) {
  TestLog log = BuildLog(31337, 200);
  std::vector<size_t> targets = {0, log.records.size() - 3, log.records.size() - 2,
                                 log.records.size() - 1};
  for (size_t hit : targets) {
    const Expected& e = log.records[hit];
    for (uint64_t at = e.offset; at < e.offset + e.size; ++at) {
      for (uint8_t mask : {uint8_t{0x01}, uint8_t{0x80}, uint8_t{0xFF}}) {
        log.bytes[at] ^= mask;
        auto reader = SegmentReader::FromBuffer(log.bytes, "edge");
        ASSERT_TRUE(reader.ok());
        std::vector<size_t> want;
        for (size_t i = 0; i < log.records.size(); ++i) {
          if (i != hit) want.push_back(i);
        }
        ExpectRecords(*reader, log, want, "edge flip at", at);
        log.bytes[at] ^= mask;
        ASSERT_EQ(reader->damage().size(), 1u) << "flip at " << at;
        EXPECT_EQ(reader->damage()[0].begin, e.offset) << "flip at " << at;
        EXPECT_EQ(reader->damage()[0].end, e.offset + e.size) << "flip at " << at;
        ASSERT_FALSE(reader->torn_tail().has_value()) << "flip at " << at << " mask " << int(mask);
      }
    }
  }
}

TEST(LogRecoveryDirected, LengthOfLastRecordPointingPastTheEnd) {
  TestLog log = BuildLog(8, 50);
  const Expected& last = log.records.back();
  log.bytes[last.offset + 9] ^= 0x80;  // payload length + 32768: past the end of the input
  auto reader = SegmentReader::FromBuffer(log.bytes, "len");
  ASSERT_TRUE(reader.ok());
  Record r;
  size_t n = 0;
  while (reader->Next(&r)) ++n;
  EXPECT_EQ(n, 49u);
  EXPECT_FALSE(reader->torn_tail().has_value()) << "a damaged length is not a torn tail";
  ASSERT_EQ(reader->damage().size(), 1u);
  EXPECT_EQ(reader->damage()[0].reason, "header check mismatch");
  EXPECT_EQ(reader->damage()[0].end, log.bytes.size());
}

// A damaged length whose header check still passes (a 2^-16 accident, forced here): the record
// CRC fails, and the reader must resynchronize from the next byte, not jump by the damaged
// length over the records that follow.
TEST(LogRecoveryDirected, DamagedLengthWithPassingHeaderCheckIsNotTrusted) {
  TestLog log = BuildLog(9, 100);
  const size_t hit = 40;
  uint8_t* h = log.bytes.data() + log.records[hit].offset;
  const uint16_t n = bytes::LoadLE<uint16_t>(h + 8);
  bytes::StoreLE<uint16_t>(h + 8, static_cast<uint16_t>(n + 3000));  // reaches over records
  bytes::StoreLE<uint16_t>(h + 18, RecordHeaderCheck(h));
  auto reader = SegmentReader::FromBuffer(log.bytes, "len");
  ASSERT_TRUE(reader.ok());
  std::vector<size_t> want;
  for (size_t i = 0; i < log.records.size(); ++i) {
    if (i != hit) want.push_back(i);
  }
  ExpectRecords(*reader, log, want, "damaged length", 0);
  ASSERT_EQ(reader->damage().size(), 1u);
  EXPECT_EQ(reader->damage()[0].reason, "record CRC mismatch");
  EXPECT_EQ(reader->damage()[0].end, log.records[hit + 1].offset);
}

TEST_F(LogRecovery, GarbageBetweenRecordsIsSkippedAndReported) {
  const TestLog& log = *log_;
  std::mt19937_64 rng(99);
  // Insert 0..300 random bytes (with sync words sprinkled in) after 50 random records.
  std::vector<uint8_t> bytes(log.bytes.begin(), log.bytes.begin() + log.header_size);
  std::vector<std::pair<uint64_t, uint64_t>> garbage;
  std::vector<uint64_t> new_offsets;
  std::vector<size_t> after;
  for (int i = 0; i < 50; ++i) after.push_back(rng() % log.records.size());
  std::sort(after.begin(), after.end());
  after.erase(std::unique(after.begin(), after.end()), after.end());
  size_t g = 0;
  for (size_t i = 0; i < log.records.size(); ++i) {
    const Expected& e = log.records[i];
    new_offsets.push_back(bytes.size());
    bytes.insert(bytes.end(), log.bytes.begin() + e.offset, log.bytes.begin() + e.offset + e.size);
    if (g < after.size() && after[g] == i) {
      ++g;
      const uint64_t begin = bytes.size();
      const size_t n = 1 + rng() % 300;
      for (size_t k = 0; k < n; ++k) {
        if (rng() % 40 == 0 && k + 4 <= n) {
          bytes.insert(bytes.end(), kSyncBytes.begin(), kSyncBytes.end());
          k += 3;
        } else {
          bytes.push_back(static_cast<uint8_t>(rng()));
        }
      }
      garbage.push_back({begin, bytes.size()});
    }
  }
  auto reader = SegmentReader::FromBuffer(bytes, "garbage");
  ASSERT_TRUE(reader.ok());
  Record r;
  size_t k = 0;
  while (reader->Next(&r)) {
    ASSERT_LT(k, new_offsets.size());
    ASSERT_EQ(r.offset, new_offsets[k]);
    ++k;
  }
  EXPECT_EQ(k, log.records.size());
  ASSERT_EQ(reader->damage().size(), garbage.size());
  for (size_t i = 0; i < garbage.size(); ++i) {
    EXPECT_EQ(reader->damage()[i].begin, garbage[i].first);
    EXPECT_EQ(reader->damage()[i].end, garbage[i].second);
  }
}

// ---- Hostile input: never crash, hang, or allocate without bound ----

// Valid header, then whatever body.
std::vector<uint8_t> WithHeader(const std::vector<uint8_t>& body) {
  SegmentHeader h;
  h.metadata_json = "{}";
  std::vector<uint8_t> out = *EncodeSegmentHeader(h);
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

struct Drained {
  size_t records = 0;
  int64_t peak_extra_bytes = 0;
  int64_t largest_block = 0;
};

// Opens and drains a buffer, measuring the reader's allocations beyond what was live before.
Drained Drain(std::span<const uint8_t> data) {
  Drained d;
  const int64_t base = g_live_bytes.load();
  g_peak_bytes.store(base);
  g_largest_block.store(0);
  {
    auto reader = SegmentReader::FromBuffer(data, "hostile");
    if (reader.ok()) {
      Record r;
      while (reader->Next(&r)) {
        ++d.records;
        EXPECT_LE(r.offset + r.size(), data.size());
      }
      uint64_t last_end = 0;
      for (const Damage& dm : reader->damage()) {
        EXPECT_LT(dm.begin, dm.end);
        EXPECT_GE(dm.begin, last_end);
        EXPECT_LE(dm.end, data.size());
        last_end = dm.end;
      }
    }
  }
  d.peak_extra_bytes = g_peak_bytes.load() - base;
  d.largest_block = g_largest_block.load();
  return d;
}

TEST(LogHostileInput, RandomGarbage) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 300; ++i) {
    const size_t n = rng() % 20000;
    auto body = testing::RandomBytes(rng, n);
    // Raw garbage (fails at the magic) and garbage behind a good header.
    Drained raw = Drain(body);
    EXPECT_EQ(raw.records, 0u);
    Drained framed = Drain(WithHeader(body));
    EXPECT_LT(framed.peak_extra_bytes, 64 << 10) << "garbage of " << n << " bytes";
  }
}

TEST(LogHostileInput, SyncFloodWithHostileLengths) {
  // Back-to-back record headers with valid header checks that all claim 65535-byte payloads:
  // the worst case for resynchronization (each candidate costs a CRC of up to 64 KiB). Must
  // finish and yield nothing.
  std::vector<uint8_t> body;
  for (int i = 0; i < 10000; ++i) {
    uint8_t h[kRecordHeaderBytes];
    bytes::StoreLE<uint32_t>(h, kSyncWord);
    h[4] = 1;
    h[5] = 0;
    bytes::StoreLE<uint16_t>(h + 6, 1);
    bytes::StoreLE<uint16_t>(h + 8, 0xFFFF);
    bytes::StoreLE<int64_t>(h + 10, i);
    bytes::StoreLE<uint16_t>(h + 18, RecordHeaderCheck(h));
    body.insert(body.end(), h, h + sizeof h);
  }
  const auto data = WithHeader(body);
  Drained d = Drain(data);
  EXPECT_EQ(d.records, 0u);
  EXPECT_LT(d.peak_extra_bytes, 64 << 10);
  // The last candidates reach past the end: that is a torn tail, the rest is damage.
  auto reader = SegmentReader::FromBuffer(data);
  Record r;
  while (reader->Next(&r)) {
  }
  ASSERT_TRUE(reader->torn_tail().has_value());
  ASSERT_EQ(reader->damage().size(), 1u);
  EXPECT_EQ(reader->damage()[0].end, reader->torn_tail()->offset);
}

TEST(LogHostileInput, HostileHeaderLengths) {
  SegmentHeader h;
  h.metadata_json = "{}";
  const std::vector<uint8_t> good = *EncodeSegmentHeader(h);
  for (uint32_t m : {0u, 1u, kMaxMetadataBytes + 1, 0x7FFFFFFFu, 0xFFFFFFFFu, kMaxMetadataBytes}) {
    std::vector<uint8_t> bad = good;
    bytes::StoreLE<uint32_t>(bad.data() + 48, m);
    Drained d = Drain(bad);
    EXPECT_EQ(d.records, 0u);
    EXPECT_LT(d.peak_extra_bytes, 64 << 10) << "metadata length " << m;
    auto reader = SegmentReader::FromBuffer(bad, "h");
    ASSERT_FALSE(reader.ok());
    if (m == kMaxMetadataBytes) {
      EXPECT_EQ(reader.message(), "h: truncated header (58 bytes, need 1048632)");
    } else {
      EXPECT_NE(reader.message().find("out of range"), std::string::npos) << reader.message();
    }
  }
  // The same through a file: the window grows at most to the largest legal header.
  testing::TempDir dir;
  std::vector<uint8_t> bad = good;
  bytes::StoreLE<uint32_t>(bad.data() + 48, kMaxMetadataBytes);
  testing::WriteFile(dir / "h.dglog", bad);
  const int64_t base = g_live_bytes.load();
  g_peak_bytes.store(base);
  {
    auto reader = SegmentReader::Open(dir / "h.dglog");
    EXPECT_FALSE(reader.ok());
  }
  EXPECT_LT(g_peak_bytes.load() - base, int64_t{kMaxMetadataBytes} + (300 << 10));
}

TEST(LogHostileInput, MutatedValidLogsNeverBreakInvariants) {
  // Many small logs, each hit by several random byte changes and a random cut.
  std::mt19937_64 rng(5);
  for (int i = 0; i < 300; ++i) {
    TestLog log = BuildLog(1000 + i, 20);
    for (int k = 0; k < 1 + static_cast<int>(rng() % 8); ++k) {
      log.bytes[rng() % log.bytes.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
    }
    const size_t cut = rng() % (log.bytes.size() + 1);
    Drained d = Drain(std::span<const uint8_t>(log.bytes.data(), cut));
    EXPECT_LE(d.records, 20u);
    EXPECT_LT(d.peak_extra_bytes, 64 << 10);
  }
}

// The hot paths allocate nothing per record: LogWriter::Append (buffer fills and syncs
// included) and SegmentReader::Next over an intact log.
TEST(LogHotPath, AppendAndNextDoNotAllocate) {
  testing::TempDir dir;
  WriterOptions o;
  o.directory = dir.path();
  o.start_mono = MonoTime{0};
  o.buffer_bytes = LogWriter::kMinBufferBytes;
  auto w = LogWriter::Open(o);
  ASSERT_TRUE(w.ok());
  std::vector<uint8_t> imu(40, 1), ubx(1024, 2);
  const int64_t before = g_alloc_count.load();
  for (int i = 0; i < 20000; ++i) {
    const auto& p = (i % 100 == 0) ? ubx : imu;
    // 0.5 ms apart: 10 s of capture time, so about 50 syncs and many buffer fills.
    ASSERT_TRUE(w->Append(RecordType::kImuRaw, 0, 1, MonoTime{int64_t{i} * 500'000}, p).ok());
  }
  EXPECT_EQ(g_alloc_count.load() - before, 0);
  EXPECT_GT(w->counters().syncs, 40u);
  EXPECT_GT(w->counters().writes, 5u);
  ASSERT_TRUE(w->Close().ok());

  const TestLog log = BuildLog(3, 5000);
  auto reader = SegmentReader::FromBuffer(log.bytes);
  ASSERT_TRUE(reader.ok());
  auto file_reader = SegmentReader::Open(testing::Segments(dir.path())[0]);
  ASSERT_TRUE(file_reader.ok());
  Record r;
  size_t n = 0, m = 0;
  const int64_t before_read = g_alloc_count.load();
  while (reader->Next(&r)) ++n;
  while (file_reader->Next(&r)) ++m;
  EXPECT_EQ(g_alloc_count.load() - before_read, 0);
  EXPECT_EQ(n, 5000u);
  EXPECT_EQ(m, 20000u);
}

}  // namespace
}  // namespace dgkit::log
