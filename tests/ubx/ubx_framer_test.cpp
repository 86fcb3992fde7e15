// UBX framer: checksum, resync, counters, truncated tail, chunking invariance, hostile input.
#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/ubx.hpp"
#include "ubx/ubx_test_util.hpp"

namespace dgkit::ubx {
namespace {

using testing::Recording;
using testing::RunFramer;

std::vector<uint8_t> MakeFrame(uint8_t cls, uint8_t id, std::vector<uint8_t> payload) {
  return EncodeFrame(cls, id, payload).value();
}

void Append(std::vector<uint8_t>& out, const std::vector<uint8_t>& more) {
  out.insert(out.end(), more.begin(), more.end());
}

std::vector<uint8_t> Text(const std::string& s) {
  return std::vector<uint8_t>(s.begin(), s.end());
}

// Every byte is in a frame, garbage, or the tail.
void ExpectAccounting(const Recording& r) {
  const uint64_t tail = r.tail ? r.tail->bytes_present : 0;
  EXPECT_EQ(r.stats.bytes_in, r.stats.frame_bytes + r.stats.garbage_bytes + tail);
  EXPECT_EQ(r.stats.frames, r.frames.size());
}

// The same recording whatever the chunking.
void ExpectChunkingInvariant(std::span<const uint8_t> data, const Recording& whole) {
  for (size_t chunk : {size_t{1}, size_t{2}, size_t{7}, size_t{64}}) {
    const Recording r = RunFramer(data, chunk);
    EXPECT_EQ(r.frames, whole.frames) << "chunk " << chunk;
    EXPECT_TRUE(r.stats == whole.stats) << "chunk " << chunk;
    EXPECT_EQ(r.tail.has_value(), whole.tail.has_value()) << "chunk " << chunk;
    if (r.tail && whole.tail) {
      EXPECT_TRUE(*r.tail == *whole.tail);
    }
  }
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    const Recording r = RunFramer(data, 0, seed, 50);
    EXPECT_EQ(r.frames, whole.frames) << "seed " << seed;
    EXPECT_TRUE(r.stats == whole.stats) << "seed " << seed;
    EXPECT_EQ(r.tail.has_value(), whole.tail.has_value());
    if (r.tail && whole.tail) {
      EXPECT_TRUE(*r.tail == *whole.tail);
    }
  }
}

TEST(UbxChecksum, FletcherOverClassIdLengthPayload) {
  // a = sum of bytes, b = sum of the running a, both mod 256.
  const std::vector<uint8_t> d{0x0A, 0x04, 0x00, 0x00};
  const Checksum ck = ComputeChecksum(d);
  EXPECT_EQ(ck.a, 0x0E);  // 0x0A + 0x04
  EXPECT_EQ(ck.b, 0x34);  // 0x0A + 0x0E + 0x0E + 0x0E
  std::vector<uint8_t> ones(300, 0xFF);
  const Checksum big = ComputeChecksum(ones);
  uint32_t a = 0, b = 0;
  for (int i = 0; i < 300; ++i) {
    a = (a + 0xFF) % 256;
    b = (b + a) % 256;
  }
  EXPECT_EQ(big.a, a);
  EXPECT_EQ(big.b, b);
}

TEST(UbxNames, KnownAndUnknown) {
  EXPECT_EQ(MessageName(0x02, 0x10), "RXM-RAW");
  EXPECT_EQ(MessageName(0x02, 0x11), "RXM-SFRB");
  EXPECT_EQ(MessageName(0x02, 0x15), "RXM-RAWX");
  EXPECT_EQ(MessageName(0x02, 0x13), "RXM-SFRBX");
  EXPECT_EQ(MessageName(0x01, 0x07), "NAV-PVT");
  EXPECT_EQ(MessageName(0x0D, 0x03), "TIM-TM2");
  EXPECT_EQ(MessageName(0x05, 0x00), "ACK-NAK");
  EXPECT_EQ(MessageName(0x42, 0x9A), "UNKNOWN-0x42-0x9A");
}

TEST(UbxFramer, FramesBetweenNmeaAreFoundWithOffsets) {
  std::vector<uint8_t> s;
  const auto nmea =
      Text("$GPGGA,231120.00,2037.7569,N,08704.0845,W,2,07,,76.92,M,-15.012,M,,*7E\r\n");
  Append(s, nmea);
  const auto f1 = MakeFrame(0x01, 0x20, std::vector<uint8_t>(16, 0x11));
  Append(s, f1);
  Append(s, nmea);
  const auto f2 = MakeFrame(0x05, 0x01, {0x06, 0x01});
  Append(s, f2);
  const Recording r = RunFramer(s, 0);
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.frames[0].offset, nmea.size());
  EXPECT_EQ(r.frames[0].bytes, f1);
  EXPECT_EQ(r.frames[1].offset, 2 * nmea.size() + f1.size());
  EXPECT_EQ(r.frames[1].cls, 0x05);
  EXPECT_EQ(r.frames[1].id, 0x01);
  EXPECT_EQ(r.stats.garbage_bytes, 2 * nmea.size());
  EXPECT_EQ(r.stats.checksum_errors, 0u);
  EXPECT_FALSE(r.tail.has_value());
  ExpectAccounting(r);
  ExpectChunkingInvariant(s, r);
}

TEST(UbxFramer, StartOffsetShiftsFrameOffsets) {
  const auto f = MakeFrame(0x0A, 0x04, {});
  const Recording r = RunFramer(f, 0, 0, 0, 1000);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].offset, 1000u);
}

TEST(UbxFramer, PayloadSpanIsThePayload) {
  Framer framer;
  const auto f = MakeFrame(0x02, 0x11, {1, 2, 3, 4, 5});
  framer.Push(f);
  Frame frame;
  ASSERT_TRUE(framer.Next(&frame));
  EXPECT_EQ(std::vector<uint8_t>(frame.payload.begin(), frame.payload.end()),
            (std::vector<uint8_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(frame.bytes.size(), f.size());
  EXPECT_FALSE(framer.Next(&frame));
}

TEST(UbxFramer, BadChecksumFramesCountedOnceNeighboursKept) {
  std::mt19937 rng(7);
  std::vector<uint8_t> s;
  std::vector<std::vector<uint8_t>> good;
  uint64_t bad_bytes = 0;
  for (int i = 0; i < 200; ++i) {
    std::vector<uint8_t> payload(rng() % 100);
    for (auto& b : payload) b = static_cast<uint8_t>(rng());
    good.push_back(MakeFrame(0x02, static_cast<uint8_t>(i), payload));
    Append(s, good.back());
    // A damaged frame after it: payload without 0xB5 so that nothing inside it resyncs.
    std::vector<uint8_t> bad_payload(rng() % 60);
    for (auto& b : bad_payload) b = static_cast<uint8_t>(rng() % 0xB0);
    auto bad = MakeFrame(0x01, 0x07, bad_payload);
    bad.back() ^= 0x5A;  // CK_B wrong
    bad_bytes += bad.size();
    Append(s, bad);
  }
  const Recording r = RunFramer(s, 0);
  ASSERT_EQ(r.frames.size(), good.size());
  for (size_t i = 0; i < good.size(); ++i) EXPECT_EQ(r.frames[i].bytes, good[i]);
  EXPECT_EQ(r.stats.checksum_errors, 200u);
  EXPECT_EQ(r.stats.garbage_bytes, bad_bytes);
  ExpectAccounting(r);
  ExpectChunkingInvariant(s, r);
}

TEST(UbxFramer, ResumesAfterFailedB5AndFindsFrameInsideDamagedOne) {
  // A damaged candidate whose length covers a good frame: the good frame must still be found.
  const auto inner = MakeFrame(0x05, 0x01, {0x06, 0x08});
  std::vector<uint8_t> s{0xB5, 0x62, 0x01, 0x07, static_cast<uint8_t>(inner.size() + 4), 0x00};
  Append(s, {0x00, 0x00});
  Append(s, inner);
  Append(s, {0x00, 0x00, 0x00, 0x00});  // ... and a wrong checksum ends the fake frame
  const Recording r = RunFramer(s, 0);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].bytes, inner);
  EXPECT_EQ(r.frames[0].offset, 8u);
  EXPECT_EQ(r.stats.checksum_errors, 1u);
  ExpectAccounting(r);
  ExpectChunkingInvariant(s, r);
}

TEST(UbxFramer, HugeLengthFieldIsGarbageNotAStall) {
  std::vector<uint8_t> s{0xB5, 0x62, 0x02, 0x15, 0xFF, 0xFF};  // 65535 > kMaxPayloadBytes
  const auto f = MakeFrame(0x0D, 0x03, std::vector<uint8_t>(28, 0x01));
  Append(s, f);
  const Recording r = RunFramer(s, 0);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].offset, 6u);
  EXPECT_EQ(r.stats.oversize_lengths, 1u);
  EXPECT_EQ(r.stats.garbage_bytes, 6u);
  EXPECT_FALSE(r.tail.has_value());
  ExpectAccounting(r);
  ExpectChunkingInvariant(s, r);
}

TEST(UbxFramer, LengthAtTheLimitIsAccepted) {
  const auto f = MakeFrame(0x02, 0x15, std::vector<uint8_t>(kMaxPayloadBytes, 0x00));
  const Recording r = RunFramer(f, 0);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.stats.oversize_lengths, 0u);
  EXPECT_FALSE(EncodeFrame(0x02, 0x15, std::vector<uint8_t>(kMaxPayloadBytes + 1)).ok());
}

TEST(UbxFramer, FalseSyncWithLongLengthBeforeEndIsGarbage) {
  // B5 62 with length 8000, then good frames totalling far less, then end of input: the false
  // candidate cannot complete, but frames after it do, so it is garbage, not the tail.
  std::vector<uint8_t> s{0xB5, 0x62, 0x02, 0x10, 0x40, 0x1F};
  std::vector<std::vector<uint8_t>> good;
  for (int i = 0; i < 5; ++i) {
    good.push_back(MakeFrame(0x02, 0x11, std::vector<uint8_t>(42, static_cast<uint8_t>(i))));
    Append(s, good.back());
  }
  const Recording r = RunFramer(s, 0);
  ASSERT_EQ(r.frames.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(r.frames[i].bytes, good[i]);
  EXPECT_FALSE(r.tail.has_value());
  EXPECT_EQ(r.stats.garbage_bytes, 6u);
  ExpectAccounting(r);
  ExpectChunkingInvariant(s, r);
}

TEST(UbxFramer, TruncatedTailReportedWithOffset) {
  std::vector<uint8_t> s;
  const auto f1 = MakeFrame(0x02, 0x11, std::vector<uint8_t>(42, 0x22));
  Append(s, f1);
  const auto f2 = MakeFrame(0x02, 0x10, std::vector<uint8_t>(8 + 24 * 3, 0x33));
  s.insert(s.end(), f2.begin(), f2.begin() + 20);
  const Recording r = RunFramer(s, 0);
  ASSERT_EQ(r.frames.size(), 1u);
  ASSERT_TRUE(r.tail.has_value());
  EXPECT_EQ(r.tail->offset, f1.size());
  EXPECT_EQ(r.tail->bytes_present, 20u);
  EXPECT_EQ(r.tail->frame_bytes, f2.size());
  ExpectAccounting(r);
  ExpectChunkingInvariant(s, r);
}

TEST(UbxFramer, LoneSyncAtEndIsATailOfOneByte) {
  std::vector<uint8_t> s = MakeFrame(0x0A, 0x04, {});
  s.push_back(0xB5);
  const Recording r = RunFramer(s, 0);
  ASSERT_TRUE(r.tail.has_value());
  EXPECT_EQ(r.tail->offset, 8u);
  EXPECT_EQ(r.tail->bytes_present, 1u);
  EXPECT_EQ(r.tail->frame_bytes, 0u);
  ExpectAccounting(r);
}

TEST(UbxFramer, B5WithoutSecondSyncIsGarbage) {
  std::vector<uint8_t> s{0xB5, 0x00, 0xB5, 0xB5};
  Append(s, MakeFrame(0x0A, 0x04, {}));
  const Recording r = RunFramer(s, 0);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].offset, 4u);
  EXPECT_EQ(r.stats.garbage_bytes, 4u);
  ExpectChunkingInvariant(s, r);
}

TEST(UbxFramer, NoFramesBeforeFinishWhenIncomplete) {
  Framer framer;
  const auto f = MakeFrame(0x0A, 0x04, {1, 2, 3});
  framer.Push(std::span<const uint8_t>(f).first(f.size() - 1));
  Frame frame;
  EXPECT_FALSE(framer.Next(&frame));
  EXPECT_EQ(framer.stats().garbage_bytes, 0u);  // nothing is decided at a chunk edge
  framer.Push(std::span<const uint8_t>(f).last(1));
  EXPECT_TRUE(framer.Next(&frame));
  framer.Finish();
  EXPECT_FALSE(framer.Next(&frame));
  EXPECT_FALSE(framer.truncated_tail().has_value());
}

TEST(UbxFramer, RandomBytesNoCrashBoundedMemoryExactAccounting) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    std::vector<uint8_t> s(1 << 18);
    for (auto& b : s) b = static_cast<uint8_t>(rng());
    // Make syncs frequent so that length and checksum paths are exercised.
    for (size_t i = 0; i + 1 < s.size(); i += 1 + rng() % 200) {
      s[i] = kSync1;
      s[i + 1] = kSync2;
    }
    const Recording r = RunFramer(s, 0, seed, 4096);
    ExpectAccounting(r);
    // Buffer: at most the largest candidate plus one chunk, plus vector growth slack.
    EXPECT_LE(r.max_capacity, 2 * (kMaxPayloadBytes + kOverheadBytes + 4096)) << "seed " << seed;
    EXPECT_GT(r.stats.garbage_bytes, 0u);
  }
}

TEST(UbxFramer, RandomBytesChunkingInvariant) {
  std::mt19937 rng(99);
  std::vector<uint8_t> s(20000);
  for (auto& b : s) b = static_cast<uint8_t>(rng());
  for (size_t i = 0; i + 5 < s.size(); i += 1 + rng() % 50) {
    s[i] = kSync1;
    s[i + 1] = kSync2;
    s[i + 5] = static_cast<uint8_t>(rng() % 3);  // lengths up to ~700: many incomplete candidates
  }
  // Some good frames in between.
  for (int k = 0; k < 30; ++k) {
    const auto f = MakeFrame(0x02, 0x13, std::vector<uint8_t>(rng() % 64, 0x10));
    s.insert(s.begin() + static_cast<std::ptrdiff_t>(rng() % s.size()), f.begin(), f.end());
  }
  const Recording whole = RunFramer(s, 0);
  ExpectAccounting(whole);
  ExpectChunkingInvariant(s, whole);
}

}  // namespace
}  // namespace dgkit::ubx
