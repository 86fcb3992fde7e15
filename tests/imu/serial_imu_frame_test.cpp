#include "dgkit/common/serial_imu_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include "test_paths.hpp"

namespace dgkit::serial_imu {
namespace {

using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

std::span<const uint8_t> Bytes(std::string_view s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// ---------------------------------------------------------------------------------------------
// Checksums against their published check values (the CRC catalogue's "check" = CRC of the ASCII
// string "123456789").
TEST(SerialImuChecksum, KnownCheckValues) {
  const auto d = Bytes("123456789");
  EXPECT_EQ(Crc16CcittFalse(d), 0x29B1);  // CRC-16/CCITT-FALSE check
  EXPECT_EQ(Crc32(d), 0xCBF43926u);       // CRC-32 (ISO-HDLC, zlib) check
  // Byte sums: '1'..'9' = 0x31..0x39, sum 477 = 0x1DD; xor = 0x31.
  EXPECT_EQ(Sum16(d), 0x01DD);
  EXPECT_EQ(Sum8(d), 0xDD);
  EXPECT_EQ(Xor8(d), 0x31);
  // Empty input gives the initial register (after final xor).
  EXPECT_EQ(Crc16CcittFalse({}), 0xFFFF);
  EXPECT_EQ(Crc32({}), 0u);
  // zlib's crc32 of "The quick brown fox jumps over the lazy dog" is 0x414FA339.
  EXPECT_EQ(Crc32(Bytes("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
}

// ---------------------------------------------------------------------------------------------
// A synthetic layout with every type, for both byte orders and every checksum kind.

struct SynthField {
  const char* name;
  const char* type;
  double scale;
  const char* unit;
  const char* quantity;
  size_t size;
};
// Every type u8..f64 appears at least once.
const std::vector<SynthField> kSynthFields = {
    {"counter", "u8", 1, "count", "counter", 1},
    {"aux_i8", "i8", 0.5, "", "other", 1},
    {"status", "u16", 1, "bits", "status", 2},
    {"temp", "i16", 0.01, "degC", "temperature", 2},
    {"aux_u24", "u24", 2, "", "other", 3},
    {"wx", "i24", 1e-3, "deg/s", "gyro_rate_x", 3},
    {"wy", "i24", 1e-3, "deg/s", "gyro_rate_y", 3},
    {"wz", "i24", 1e-3, "deg/s", "gyro_rate_z", 3},
    {"aux_u32", "u32", 1, "", "other", 4},
    {"ax", "i32", 1e-6, "g", "accel_x", 4},
    {"ay", "i32", 1e-6, "g", "accel_y", 4},
    {"az", "i32", 1e-6, "g", "accel_z", 4},
    {"dthx", "f32", 1, "rad", "delta_angle_x", 4},
    {"dthy", "f32", 1, "rad", "delta_angle_y", 4},
    {"dthz", "f32", 1, "rad", "delta_angle_z", 4},
    {"dvx", "f64", 1, "m/s", "delta_velocity_x", 8},
    {"dvy", "f64", 1, "m/s", "delta_velocity_y", 8},
    {"dvz", "f64", 1, "m/s", "delta_velocity_z", 8},
};
const std::vector<uint8_t> kSynthSync = {0xC0, 0xFF, 0xEE};
// Field bytes start after the sync; the checksum follows the fields.
constexpr size_t kFieldsStart = 3;

size_t ChecksumBytes(const std::string& kind) {
  if (kind == "none") return 0;
  if (kind == "sum8" || kind == "xor8") return 1;
  if (kind == "crc32") return 4;
  return 2;
}

size_t FieldsEnd() {
  size_t o = kFieldsStart;
  for (const auto& f : kSynthFields) o += f.size;
  return o;
}

json SynthLayoutJson(const std::string& kind, const std::string& order) {
  json j;
  j["format"] = "dgkit-serial-imu-layout";
  j["version"] = 1;
  j["name"] = "synthetic-" + kind + "-" + order;
  j["status"] = "synthetic test layout";
  j["sync"] = json::array({0xC0, "0xFF", "0xee"});
  j["byte_order"] = order;
  size_t o = kFieldsStart;
  j["fields"] = json::array();
  for (const auto& f : kSynthFields) {
    json jf = {{"name", f.name}, {"offset", o}, {"type", f.type}, {"quantity", f.quantity}};
    if (f.scale != 1) jf["scale"] = f.scale;
    if (*f.unit) jf["unit"] = f.unit;
    j["fields"].push_back(jf);
    o += f.size;
  }
  const size_t end = o;
  j["frame_length"] = end + ChecksumBytes(kind);
  if (kind == "none") {
    j["checksum"] = {{"kind", "none"}};
  } else {
    // The range includes the sync for CRCs and excludes it for sums, to exercise both.
    const size_t start = (kind.rfind("crc", 0) == 0) ? 0 : kFieldsStart;
    j["checksum"] = {{"kind", kind}, {"start", start}, {"end", end}, {"offset", end}};
  }
  return j;
}

// Test-side encoder, independent of the codec: writes raw values with its own byte handling.
struct RawValues {
  std::vector<int64_t> ints;   // for integer fields
  std::vector<double> floats;  // for f32/f64 fields (the stored value)
};

void PutInt(std::vector<uint8_t>& out, size_t off, uint64_t v, size_t n, bool big) {
  for (size_t i = 0; i < n; ++i) {
    const uint8_t b = static_cast<uint8_t>((v >> (8 * i)) & 0xFF);
    out[off + (big ? n - 1 - i : i)] = b;
  }
}

std::vector<uint8_t> TestEncode(const std::string& kind, bool big, const RawValues& raw) {
  const size_t end = FieldsEnd();
  std::vector<uint8_t> f(end + ChecksumBytes(kind), 0);
  std::copy(kSynthSync.begin(), kSynthSync.end(), f.begin());
  size_t o = kFieldsStart, ii = 0, fi = 0;
  for (const auto& sf : kSynthFields) {
    const std::string t = sf.type;
    if (t == "f32") {
      const float x = static_cast<float>(raw.floats[fi++]);
      uint32_t u;
      std::memcpy(&u, &x, 4);
      PutInt(f, o, u, 4, big);
    } else if (t == "f64") {
      const double x = raw.floats[fi++];
      uint64_t u;
      std::memcpy(&u, &x, 8);
      PutInt(f, o, u, 8, big);
    } else {
      PutInt(f, o, static_cast<uint64_t>(raw.ints[ii++]), sf.size, big);
    }
    o += sf.size;
  }
  if (kind != "none") {
    const size_t start = (kind.rfind("crc", 0) == 0) ? 0 : kFieldsStart;
    const std::span<const uint8_t> covered(f.data() + start, end - start);
    uint64_t c = 0;
    if (kind == "sum8") c = Sum8(covered);
    if (kind == "xor8") c = Xor8(covered);
    if (kind == "sum16") c = Sum16(covered);
    if (kind == "crc16-ccitt") c = Crc16CcittFalse(covered);
    if (kind == "crc32") c = Crc32(covered);
    PutInt(f, end, c, ChecksumBytes(kind), big);
  }
  return f;
}

RawValues RandomRaw(std::mt19937& rng) {
  RawValues r;
  for (const auto& sf : kSynthFields) {
    const std::string t = sf.type;
    if (t == "f32") {
      r.floats.push_back(static_cast<float>(std::uniform_real_distribution<double>(-1, 1)(rng)));
    } else if (t == "f64") {
      r.floats.push_back(std::uniform_real_distribution<double>(-50, 50)(rng));
    } else {
      const int bits = static_cast<int>(8 * sf.size);
      const bool is_signed = t[0] == 'i';
      const int64_t lo = is_signed ? -(int64_t{1} << (bits - 1)) : 0;
      const int64_t hi = is_signed ? (int64_t{1} << (bits - 1)) - 1 : (int64_t{1} << bits) - 1;
      r.ints.push_back(std::uniform_int_distribution<int64_t>(lo, hi)(rng));
    }
  }
  return r;
}

// The expected SI value of each field, computed from the raw values with the unit factors written
// out here (deg/s = π/180 rad/s, g = 9.80665 m/s²).
std::vector<double> ExpectedSi(const RawValues& r) {
  std::vector<double> v;
  size_t ii = 0, fi = 0;
  for (const auto& sf : kSynthFields) {
    const std::string t = sf.type, u = sf.unit;
    double factor = 1;
    if (u == "deg/s") factor = kDeg;
    if (u == "g") factor = 9.80665;
    const double raw = (t[0] == 'f') ? r.floats[fi++] : static_cast<double>(r.ints[ii++]);
    v.push_back(raw * sf.scale * factor);
  }
  return v;
}

const std::vector<std::string> kKinds = {"none", "sum8", "xor8", "sum16", "crc16-ccitt", "crc32"};

class SynthLayoutTest : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {
 protected:
  void SetUp() override {
    kind_ = std::get<0>(GetParam());
    order_ = std::get<1>(GetParam());
    auto l = ParseLayout(SynthLayoutJson(kind_, order_).dump(), "synthetic.json");
    ASSERT_TRUE(l.ok()) << l.message();
    layout_ = *l;
  }
  bool big() const { return order_ == "big"; }
  std::string kind_, order_;
  Layout layout_;
};

TEST_P(SynthLayoutTest, DecodeOfTestEncodedFramesMatchesHandScaledValues) {
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    const RawValues raw = RandomRaw(rng);
    const auto frame = TestEncode(kind_, big(), raw);
    auto s = DecodeFrame(layout_, frame);
    ASSERT_TRUE(s.ok()) << s.message();
    const auto expected = ExpectedSi(raw);
    ASSERT_EQ(s->field_values_si.size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
      EXPECT_DOUBLE_EQ(s->field_values_si[i], expected[i]) << kSynthFields[i].name;
    }
    // Mapped quantities.
    ASSERT_TRUE(s->counter && s->status && s->temperature_degC);
    EXPECT_EQ(*s->counter, raw.ints[0]);
    EXPECT_EQ(*s->status, raw.ints[2]);
    EXPECT_DOUBLE_EQ(*s->temperature_degC, raw.ints[3] * 0.01);
    ASSERT_TRUE(s->rate_sens_rps && s->accel_s_m_s2 && s->dtheta_s_rad && s->dv_sens_mps);
    EXPECT_DOUBLE_EQ(s->rate_sens_rps->y(), raw.ints[6] * 1e-3 * kDeg);
    EXPECT_DOUBLE_EQ(s->accel_s_m_s2->z(), raw.ints[11] * 1e-6 * 9.80665);
    EXPECT_DOUBLE_EQ(s->dtheta_s_rad->x(), raw.floats[0]);
    EXPECT_DOUBLE_EQ(s->dv_sens_mps->z(), raw.floats[5]);
  }
}

TEST_P(SynthLayoutTest, LibraryEncoderEqualsTestEncoder) {
  std::mt19937 rng(8);
  for (int n = 0; n < 200; ++n) {
    const RawValues raw = RandomRaw(rng);
    const auto expected = TestEncode(kind_, big(), raw);
    auto frame = EncodeFrame(layout_, ExpectedSi(raw));
    ASSERT_TRUE(frame.ok()) << frame.message();
    EXPECT_EQ(*frame, expected) << "frame " << n;
  }
}

TEST_P(SynthLayoutTest, FramerGivesTheSameFramesForAnyChunking) {
  std::mt19937 rng(9);
  // A stream: garbage, frames, a frame with a damaged byte, garbage containing a partial sync,
  // more frames, a truncated tail.
  std::vector<uint8_t> stream;
  std::vector<uint64_t> good_offsets;
  auto add_garbage = [&](size_t n) {
    for (size_t i = 0; i < n; ++i) stream.push_back(static_cast<uint8_t>(rng() % 0xC0));
  };
  add_garbage(17);
  for (int n = 0; n < 60; ++n) {
    auto f = TestEncode(kind_, big(), RandomRaw(rng));
    if (n % 10 == 5) {
      if (kind_ == "none") {
        f[1] ^= 0x01;  // without a checksum only a broken sync rejects a frame
      } else {
        f[kFieldsStart + (rng() % (FieldsEnd() - kFieldsStart))] ^= 0x40;
      }
    } else {
      good_offsets.push_back(stream.size());
    }
    stream.insert(stream.end(), f.begin(), f.end());
    if (n % 7 == 3) {
      stream.push_back(0xC0);
      stream.push_back(0xFF);  // a partial sync followed by garbage
      add_garbage(5);
    }
  }
  const size_t tail = 9;
  const auto last = TestEncode(kind_, big(), RandomRaw(rng));
  stream.insert(stream.end(), last.begin(), last.begin() + tail);

  struct Run {
    std::vector<std::vector<uint8_t>> frames;
    std::vector<uint64_t> offsets;
    FramerCounters counters;
  };
  auto run = [&](const std::vector<size_t>& chunks) {
    Framer framer(layout_);
    Run r;
    size_t pos = 0;
    size_t c = 0;
    while (pos < stream.size()) {
      const size_t len = std::min(chunks[c++ % chunks.size()], stream.size() - pos);
      framer.Push(std::span<const uint8_t>(stream).subspan(pos, len), [&](const FrameView& fv) {
        r.frames.emplace_back(fv.bytes.begin(), fv.bytes.end());
        r.offsets.push_back(fv.stream_offset);
      });
      pos += len;
    }
    framer.Finish();
    r.counters = framer.counters();
    return r;
  };

  const Run whole = run({stream.size()});
  EXPECT_EQ(whole.offsets, good_offsets);
  for (size_t i = 0; i < whole.frames.size(); ++i) {
    const auto expect = std::vector<uint8_t>(
        stream.begin() + good_offsets[i], stream.begin() + good_offsets[i] + layout_.frame_length);
    EXPECT_EQ(whole.frames[i], expect);
  }
  const auto& k = whole.counters;
  EXPECT_EQ(k.frames, good_offsets.size());
  EXPECT_EQ(k.checksum_errors, kind_ == "none" ? 0u : 6u);
  EXPECT_TRUE(k.truncated_tail);
  EXPECT_EQ(k.truncated_tail_bytes, tail);
  EXPECT_EQ(k.bytes, stream.size());
  EXPECT_EQ(k.frames * layout_.frame_length + k.garbage_bytes + k.truncated_tail_bytes, k.bytes);

  std::vector<size_t> random_chunks;
  for (int i = 0; i < 97; ++i) random_chunks.push_back(1 + rng() % 50);
  for (const auto& chunks : {std::vector<size_t>{1}, std::vector<size_t>{2, 3},
                             std::vector<size_t>{layout_.frame_length - 1}, random_chunks}) {
    const Run r = run(chunks);
    EXPECT_EQ(r.frames, whole.frames);
    EXPECT_EQ(r.offsets, whole.offsets);
    EXPECT_EQ(r.counters.garbage_bytes, k.garbage_bytes);
    EXPECT_EQ(r.counters.checksum_errors, k.checksum_errors);
    EXPECT_EQ(r.counters.truncated_tail_bytes, k.truncated_tail_bytes);
  }
}

TEST_P(SynthLayoutTest, EverySingleByteCorruptionLosesOnlyItsFrame) {
  std::mt19937 rng(10);
  std::vector<std::vector<uint8_t>> frames;
  for (int i = 0; i < 3; ++i) frames.push_back(TestEncode(kind_, big(), RandomRaw(rng)));
  const size_t L = layout_.frame_length;
  for (size_t pos = 0; pos < L; ++pos) {
    std::vector<uint8_t> stream;
    for (const auto& f : frames) stream.insert(stream.end(), f.begin(), f.end());
    stream[L + pos] ^= static_cast<uint8_t>(1 + rng() % 255);  // damage the middle frame
    Framer framer(layout_);
    std::vector<uint64_t> offsets;
    framer.Push(stream, [&](const FrameView& fv) { offsets.push_back(fv.stream_offset); });
    framer.Finish();
    const auto& k = framer.counters();
    EXPECT_FALSE(k.truncated_tail);
    if (kind_ == "none" && pos >= kSynthSync.size()) {
      // Without a checksum, damage outside the sync cannot be seen: the frame passes.
      EXPECT_EQ(offsets, (std::vector<uint64_t>{0, L, 2 * L})) << "damaged byte " << pos;
      EXPECT_TRUE(DecodeFrame(layout_, std::span<const uint8_t>(stream).subspan(L, L)).ok());
      continue;
    }
    EXPECT_EQ(offsets, (std::vector<uint64_t>{0, 2 * L})) << "damaged byte " << pos;
    EXPECT_EQ(k.garbage_bytes, L) << "damaged byte " << pos;
    // The decoder rejects the damaged frame by itself too, naming a byte offset.
    auto d = DecodeFrame(layout_, std::span<const uint8_t>(stream).subspan(L, L));
    ASSERT_FALSE(d.ok()) << "damaged byte " << pos;
    EXPECT_NE(d.message().find("byte "), std::string::npos) << d.message();
  }
}

TEST_P(SynthLayoutTest, ResyncFindsAFrameStartingInsideARejectedOne) {
  std::mt19937 rng(11);
  const auto good = TestEncode(kind_, big(), RandomRaw(rng));
  // A sync and 5 bytes of a lost frame, then a good frame: the framer first takes the false frame
  // (which overlaps the good one), rejects it, and must find the good one after its sync.
  std::vector<uint8_t> stream = kSynthSync;
  for (int i = 0; i < 5; ++i) stream.push_back(static_cast<uint8_t>(i + 1));
  stream.insert(stream.end(), good.begin(), good.end());
  Framer framer(layout_);
  std::vector<uint64_t> offsets;
  framer.Push(stream, [&](const FrameView& fv) { offsets.push_back(fv.stream_offset); });
  framer.Finish();
  if (kind_ == "none") {
    // Nothing can reject the false frame: its bytes are taken as one frame and the rest is tail.
    EXPECT_EQ(offsets, (std::vector<uint64_t>{0}));
  } else {
    EXPECT_EQ(offsets, (std::vector<uint64_t>{8}));
    EXPECT_EQ(framer.counters().checksum_errors, 1u);
    EXPECT_EQ(framer.counters().garbage_bytes, 8u);
  }
}

INSTANTIATE_TEST_SUITE_P(AllKindsBothOrders, SynthLayoutTest,
                         ::testing::Combine(::testing::ValuesIn(kKinds),
                                            ::testing::Values("little", "big")),
                         [](const auto& info) {
                           std::string n = std::get<0>(info.param) + "_" + std::get<1>(info.param);
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

TEST_P(SynthLayoutTest, HostileBytesKeepTheAccountingExact) {
  // Random streams rich in sync bytes: no crash, every emitted frame decodes, and every byte is
  // accounted for exactly once.
  std::mt19937 rng(13);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<uint8_t> stream(1 + rng() % 5000);
    for (auto& b : stream) {
      const unsigned r = rng() % 8;
      b = r < 3 ? kSynthSync[r] : static_cast<uint8_t>(rng());
    }
    Framer framer(layout_);
    size_t pos = 0;
    while (pos < stream.size()) {
      const size_t len = std::min<size_t>(1 + rng() % 100, stream.size() - pos);
      framer.Push(std::span<const uint8_t>(stream).subspan(pos, len), [&](const FrameView& fv) {
        ASSERT_EQ(fv.bytes.size(), layout_.frame_length);
        EXPECT_TRUE(std::equal(fv.bytes.begin(), fv.bytes.end(),
                               stream.begin() + static_cast<std::ptrdiff_t>(fv.stream_offset)));
        auto d = DecodeFrame(layout_, fv.bytes);
        // A random f32/f64 may be NaN/Inf; DecodeFrame must then say so, never return it.
        if (!d.ok()) {
          EXPECT_NE(d.message().find("not a finite number"), std::string::npos);
        }
      });
      pos += len;
    }
    framer.Finish();
    const auto& k = framer.counters();
    EXPECT_EQ(k.bytes, stream.size());
    EXPECT_EQ(k.frames * layout_.frame_length + k.garbage_bytes + k.truncated_tail_bytes, k.bytes);
  }
}

TEST(SerialImuEncode, RoundsAndSaturates) {
  auto l = ParseLayout(SynthLayoutJson("crc32", "little").dump(), "synthetic.json");
  ASSERT_TRUE(l.ok()) << l.message();
  std::vector<double> v(l->fields.size(), 0.0);
  v[l->FieldIndex("aux_i8")] = 1e9;                     // saturates at 127 × 0.5
  v[l->FieldIndex("temp")] = -1e9;                      // saturates at -32768 × 0.01
  v[l->FieldIndex("wx")] = 1.2345e-3 * kDeg;            // 1.2345 LSB → 1
  v[l->FieldIndex("wy")] = -2.5e-3 * kDeg * 1.0000001;  // just beyond -2.5 LSB → -3
  v[l->FieldIndex("counter")] = std::nan("");           // NaN → 0
  v[l->FieldIndex("aux_u24")] = -5;                     // unsigned saturates at 0
  auto f = EncodeFrame(*l, v);
  ASSERT_TRUE(f.ok());
  auto s = DecodeFrame(*l, *f);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_DOUBLE_EQ(s->field_values_si[l->FieldIndex("aux_i8")], 63.5);
  EXPECT_DOUBLE_EQ(*s->temperature_degC, -327.68);
  EXPECT_DOUBLE_EQ(s->rate_sens_rps->x(), 1e-3 * kDeg);
  EXPECT_DOUBLE_EQ(s->rate_sens_rps->y(), -3e-3 * kDeg);
  EXPECT_EQ(*s->counter, 0u);
  EXPECT_DOUBLE_EQ(s->field_values_si[l->FieldIndex("aux_u24")], 0.0);
  EXPECT_FALSE(EncodeFrame(*l, std::vector<double>(3)).ok());
}

TEST(SerialImuDecode, RejectsWrongLengthSyncAndNonFiniteFloats) {
  auto l = ParseLayout(SynthLayoutJson("none", "big").dump(), "synthetic.json");
  ASSERT_TRUE(l.ok());
  std::vector<double> v(l->fields.size(), 0.0);
  auto f = *EncodeFrame(*l, v);
  EXPECT_FALSE(DecodeFrame(*l, std::span<const uint8_t>(f).first(f.size() - 1)).ok());
  auto bad_sync = f;
  bad_sync[2] = 0;
  auto d = DecodeFrame(*l, bad_sync);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.message().find("byte 2: sync mismatch"), std::string::npos) << d.message();
  auto nan_frame = f;
  const size_t off = l->fields[l->FieldIndex("dvx")].offset;
  for (size_t i = 0; i < 8; ++i) nan_frame[off + i] = 0xFF;  // a NaN f64
  d = DecodeFrame(*l, nan_frame);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.message().find("byte " + std::to_string(off) + ": field \"dvx\" is not a finite"),
            std::string::npos)
      << d.message();
}

// ---------------------------------------------------------------------------------------------
// The shipped MMQ-G layout.

const std::filesystem::path kMmqPath =
    std::filesystem::path(DGKIT_SOURCE_DIR) / "common/layouts/mmq-g.assumed.json";

TEST(MmqgAssumedLayout, LoadsAndIsMarkedAssumed) {
  auto l = LoadLayout(kMmqPath);
  ASSERT_TRUE(l.ok()) << l.message();
  EXPECT_EQ(l->status.rfind("ASSUMED", 0), 0u) << l->status;
  EXPECT_NE(l->status.find("vendor ICD"), std::string::npos);
  EXPECT_EQ(l->frame_length, 34u);
  EXPECT_EQ(l->checksum.kind, ChecksumKind::kSum16);
}

TEST(MmqgAssumedLayout, SimulatorRoundTrip) {
  auto l = LoadLayout(kMmqPath);
  ASSERT_TRUE(l.ok()) << l.message();
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<uint8_t> stream;
  std::vector<SerialImuSample> truth;
  for (int n = 0; n < 500; ++n) {
    SerialImuSample s;
    s.counter = static_cast<uint32_t>(n & 0xFFFF);
    s.status = 0;
    s.temperature_degC = 20 + 10 * u(rng);
    s.dtheta_s_rad = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1e-3;
    s.dv_sens_mps = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.1;
    auto f = EncodeFrame(*l, FieldValuesFromSample(*l, s));
    ASSERT_TRUE(f.ok()) << f.message();
    stream.insert(stream.end(), f->begin(), f->end());
    truth.push_back(s);
  }
  Framer framer(*l);
  size_t k = 0;
  framer.Push(stream, [&](const FrameView& fv) {
    auto d = DecodeFrame(*l, fv.bytes);
    ASSERT_TRUE(d.ok()) << d.message();
    ASSERT_LT(k, truth.size());
    const auto& t = truth[k++];
    EXPECT_EQ(d->counter, t.counter);
    EXPECT_NEAR(*d->temperature_degC, *t.temperature_degC, 0.005 + 1e-12);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR((*d->dtheta_s_rad)[i], (*t.dtheta_s_rad)[i], 0.5e-9 * (1 + 1e-6));
      EXPECT_NEAR((*d->dv_sens_mps)[i], (*t.dv_sens_mps)[i], 0.5e-7 * (1 + 1e-6));
    }
    EXPECT_FALSE(d->rate_sens_rps.has_value());
  });
  EXPECT_EQ(k, truth.size());
  EXPECT_EQ(framer.counters().garbage_bytes, 0u);
}

// ---------------------------------------------------------------------------------------------
// Bad layouts: each validation rule gives its one-line message with the key path.

json MmqJson() {
  std::ifstream in(kMmqPath);
  return json::parse(in);
}

struct BadCase {
  std::string what;
  std::function<void(json&)> mutate;
  std::string message;  // after "bad.json: "
};

TEST(SerialImuLayoutValidation, EveryRuleNamesItsKeyPath) {
  const std::vector<BadCase> cases = {
      {"unknown root key", [](json& j) { j["frame_lenght"] = 3; }, "frame_lenght: unknown key"},
      {"format", [](json& j) { j["format"] = "x"; },
       "format: expected \"dgkit-serial-imu-layout\", got \"x\""},
      {"version", [](json& j) { j["version"] = 2; }, "version: unsupported version 2"},
      {"missing status", [](json& j) { j.erase("status"); }, "status: missing"},
      {"name type", [](json& j) { j["name"] = 5; }, "name: expected a string"},
      {"frame_length negative", [](json& j) { j["frame_length"] = -1; },
       "frame_length: expected an integer in 0..4096"},
      {"frame_length float", [](json& j) { j["frame_length"] = 3.5; },
       "frame_length: expected an integer"},
      {"sync empty", [](json& j) { j["sync"] = json::array(); },
       "sync: expected 1 to 4 bytes, got 0"},
      {"sync long",
       [](json& j) {
         j["sync"] = {1, 2, 3, 4, 5};
       },
       "sync: expected 1 to 4 bytes, got 5"},
      {"sync byte", [](json& j) { j["sync"][1] = 256; }, "sync[1]: expected a byte 0..255"},
      {"sync hex", [](json& j) { j["sync"][0] = "0x1FF"; },
       "sync[0]: expected a byte as \"0xNN\", got \"0x1FF\""},
      {"sync type", [](json& j) { j["sync"][0] = true; },
       "sync[0]: expected a byte (0..255 or \"0xNN\")"},
      {"byte_order", [](json& j) { j["byte_order"] = "middle"; },
       "byte_order: expected \"little\" or \"big\", got \"middle\""},
      {"fields type", [](json& j) { j["fields"] = 1; }, "fields: expected an array"},
      {"no fields", [](json& j) { j["fields"] = json::array(); }, "fields: no fields"},
      {"field not object", [](json& j) { j["fields"][2] = 1; }, "fields[2]: expected an object"},
      {"field unknown key", [](json& j) { j["fields"][3]["scal"] = 1; },
       "fields[3].scal: unknown key"},
      {"scale type", [](json& j) { j["fields"][3]["scale"] = "1e-9"; },
       "fields[3].scale: expected a number"},
      {"scale zero", [](json& j) { j["fields"][3]["scale"] = 0; },
       "fields[3].scale: must be finite and non-zero"},
      {"type", [](json& j) { j["fields"][1]["type"] = "i12"; },
       "fields[1].type: unknown type \"i12\" (u8 i8 u16 i16 u24 i24 u32 i32 f32 f64)"},
      {"quantity", [](json& j) { j["fields"][1]["quantity"] = "angle_x"; },
       "fields[1].quantity: unknown quantity \"angle_x\" (gyro_rate_x|y|z, delta_angle_x|y|z, "
       "accel_x|y|z, delta_velocity_x|y|z, temperature, counter, status, other)"},
      {"missing name", [](json& j) { j["fields"][0].erase("name"); }, "fields[0].name: missing"},
      {"empty name", [](json& j) { j["fields"][0]["name"] = ""; },
       "fields[0].name: must not be empty"},
      {"duplicate name", [](json& j) { j["fields"][2]["name"] = "dtheta_x"; },
       "fields[2].name: duplicate name \"dtheta_x\" (also fields[1])"},
      {"offset beyond frame", [](json& j) { j["fields"][8]["offset"] = 33; },
       "fields[8].offset: field bytes 33..34 exceed the frame length 34"},
      {"offset on sync", [](json& j) { j["fields"][0]["offset"] = 1; },
       "fields[0].offset: field bytes 1..2 overlap the sync bytes 0..1"},
      {"offset on checksum", [](json& j) { j["fields"][8]["offset"] = 31; },
       "fields[8].offset: field bytes 31..32 overlap the checksum bytes 32..33"},
      {"fields overlap", [](json& j) { j["fields"][2]["offset"] = 6; },
       "fields[2].offset: field bytes 6..9 overlap fields[1] \"dtheta_x\""},
      {"unit missing", [](json& j) { j["fields"][1].erase("unit"); },
       "fields[1].unit: required for delta_angle_x (rad, deg, urad, arcsec)"},
      {"unit wrong", [](json& j) { j["fields"][4]["unit"] = "rad"; },
       "fields[4].unit: \"rad\" is not a unit of delta_velocity_x (m/s, mm/s, ft/s)"},
      {"counter signed", [](json& j) { j["fields"][0]["type"] = "i16"; },
       "fields[0].type: a counter must be an unsigned integer type (u8 u16 u24 u32)"},
      {"status scale", [](json& j) { j["fields"][8]["scale"] = 2; },
       "fields[8].scale: a status must have scale 1"},
      {"quantity twice", [](json& j) { j["fields"][2]["quantity"] = "delta_angle_x"; },
       "fields[2].quantity: \"delta_angle_x\" is already mapped by fields[1]"},
      {"vector incomplete", [](json& j) { j["fields"][3]["quantity"] = "other"; },
       "fields: quantity delta_angle is incomplete: missing delta_angle_z"},
      {"checksum missing", [](json& j) { j.erase("checksum"); }, "checksum: missing"},
      {"checksum kind", [](json& j) { j["checksum"]["kind"] = "md5"; },
       "checksum.kind: unknown kind \"md5\" (none sum8 xor8 sum16 crc16-ccitt crc32)"},
      {"checksum none extra", [](json& j) { j["checksum"]["kind"] = "none"; },
       "checksum.start: not allowed with kind \"none\""},
      {"checksum unknown key", [](json& j) { j["checksum"]["at"] = 3; },
       "checksum.at: unknown key"},
      {"checksum start missing", [](json& j) { j["checksum"].erase("start"); },
       "checksum.start: missing"},
      {"checksum range", [](json& j) { j["checksum"]["end"] = 2; },
       "checksum.end: must be greater than checksum.start"},
      {"checksum end", [](json& j) { j["checksum"]["end"] = 35; },
       "checksum.end: range end 35 exceeds the frame length 34"},
      {"checksum offset beyond", [](json& j) { j["checksum"]["offset"] = 33; },
       "checksum.offset: checksum bytes 33..34 exceed the frame length 34"},
      {"checksum inside range", [](json& j) { j["checksum"]["end"] = 34; },
       "checksum.offset: checksum bytes 32..33 lie inside the range they cover [2, 34)"},
      {"checksum on sync",
       [](json& j) {
         j["checksum"]["offset"] = 0;
         j["checksum"]["start"] = 2;
       },
       "checksum.offset: checksum bytes 0..1 overlap the sync bytes 0..1"},
      {"checksum byte order", [](json& j) { j["checksum"]["byte_order"] = "le"; },
       "checksum.byte_order: expected \"little\" or \"big\", got \"le\""},
      {"root not object", [](json& j) { j = json::array({1}); }, "(root): expected an object"},
  };
  for (const BadCase& c : cases) {
    json j = MmqJson();
    c.mutate(j);
    auto l = ParseLayout(j.dump(), "bad.json");
    ASSERT_FALSE(l.ok()) << c.what;
    EXPECT_EQ(l.message(), "bad.json: " + c.message) << c.what;
  }
  // The unmodified file parses, so each failure above is due to its own mutation.
  EXPECT_TRUE(ParseLayout(MmqJson().dump(), "ok.json").ok());
}

TEST(SerialImuLayoutValidation, InvalidJsonNamesTheByte) {
  auto l = ParseLayout("{\"format\": \"dgkit-serial-imu-layout\",, }", "broken.json");
  ASSERT_FALSE(l.ok());
  // The second comma is the 38th character (1-based, as nlohmann counts).
  EXPECT_EQ(l.message().rfind("broken.json: invalid JSON at byte 38: parse error at line 1", 0), 0u)
      << l.message();
  EXPECT_EQ(l.message().find('\n'), std::string::npos);
  EXPECT_FALSE(ParseLayout("", "empty.json").ok());
  // A number too large for a double is a different nlohmann exception (found by the fuzzer).
  auto big = ParseLayout("{\"frame_length\": 222e2222}", "big.json");
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.message(), "big.json: invalid JSON: number overflow parsing '222e2222'");
}

TEST(SerialImuLayoutValidation, FilesNameThemselves) {
  const auto dir = std::filesystem::path(DGKIT_BINARY_DIR) / "imu_layout_test";
  std::filesystem::create_directories(dir);
  // The brief's example: the shipped layout with a string where a number belongs.
  json j = MmqJson();
  j["fields"][3]["scale"] = "x";
  const auto bad = dir / "mmq-g.assumed.json";
  std::ofstream(bad) << j.dump(2);
  auto l = LoadLayout(bad);
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.message(), "mmq-g.assumed.json: fields[3].scale: expected a number");

  auto missing = LoadLayout(dir / "nope.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.message(), (dir / "nope.json").string() + ": cannot open layout file");
  auto d = LoadLayout(dir);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.message(), dir.string() + ": is a directory, expected a layout file");
}

TEST(SerialImuLayoutValidation, ProgrammaticLayoutsAreValidatedToo) {
  auto l = LoadLayout(kMmqPath);
  ASSERT_TRUE(l.ok());
  Layout bad = *l;
  bad.file = "code";
  bad.fields[1].unit_to_si = 2.0;
  EXPECT_EQ(Validate(bad).message(),
            "code: fields[1].unit: unit_to_si does not match the unit \"rad\"");
  bad = *l;
  bad.file = "code";
  bad.sync.clear();
  EXPECT_EQ(Validate(bad).message(), "code: sync: expected 1 to 4 bytes");
}

}  // namespace
}  // namespace dgkit::serial_imu
