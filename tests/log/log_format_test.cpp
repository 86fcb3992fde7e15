// The byte layout of docs/log-format.md: header, record framing and every payload type, checked
// against bytes written out by hand from the spec and against a bit-by-bit CRC.
#include "dgkit/common/log_format.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace dgkit::log {
namespace {

uint32_t BitwiseCrc32c(const uint8_t* p, size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ ((crc & 1u) ? 0x82F63B78u : 0u);
  }
  return crc ^ 0xFFFFFFFFu;
}

uint64_t Le(const std::vector<uint8_t>& b, size_t off, size_t n) {
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= static_cast<uint64_t>(b[off + i]) << (8 * i);
  return v;
}

std::span<const uint8_t> Bytes(std::string_view s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

TEST(LogFormat, ConstantsAsSpecified) {
  EXPECT_EQ(kMagic, (std::array<uint8_t, 8>{0x89, 0x44, 0x47, 0x4C, 0x0D, 0x0A, 0x1A, 0x0A}));
  EXPECT_EQ(kSyncBytes, (std::array<uint8_t, 4>{0xE7, 0x4C, 0xD9, 0xA5}));
  EXPECT_EQ(kSyncWord, 0xA5D94CE7u);
  EXPECT_EQ(kRecordOverheadBytes, 24u);
  EXPECT_EQ(kMaxRecordBytes, 65559u);
  // The sync word does not overlap itself: no proper prefix equals a suffix.
  for (size_t k = 1; k < 4; ++k) {
    EXPECT_NE(std::memcmp(kSyncBytes.data(), kSyncBytes.data() + 4 - k, k), 0) << k;
  }
  // Not valid UTF-8 (so metadata and notes never contain it).
  EXPECT_FALSE(IsValidUtf8(std::string_view(reinterpret_cast<const char*>(kSyncBytes.data()), 4)));
}

TEST(LogFormat, RecordBytesFieldByField) {
  const std::string_view text = "hi";
  const auto rec = EncodeRecord(RecordType::kNote, kFlagDiscontinuity, 0x1234,
                                MonoTime{0x0102030405060708}, Bytes(text));
  ASSERT_EQ(rec.size(), 2u + 24u);
  EXPECT_EQ(Le(rec, 0, 4), 0xA5D94CE7u);
  EXPECT_EQ(rec[4], 7);  // note
  EXPECT_EQ(rec[5], 0x01);
  EXPECT_EQ(Le(rec, 6, 2), 0x1234u);
  EXPECT_EQ(Le(rec, 8, 2), 2u);
  EXPECT_EQ(Le(rec, 10, 8), 0x0102030405060708u);
  EXPECT_EQ(Le(rec, 18, 2), BitwiseCrc32c(rec.data(), 18) & 0xFFFFu);
  EXPECT_EQ(rec[20], 'h');
  EXPECT_EQ(rec[21], 'i');
  EXPECT_EQ(Le(rec, 22, 4), BitwiseCrc32c(rec.data(), 22));
  EXPECT_EQ(RecordHeaderCheck(rec.data()), BitwiseCrc32c(rec.data(), 18) & 0xFFFFu);
}

std::vector<uint8_t> FromHex(std::string_view hex) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) {
    out.push_back(static_cast<uint8_t>(std::stoi(std::string(hex.substr(i, 2)), nullptr, 16)));
  }
  return out;
}

// docs/log-format.md section 9: bytes computed from the spec by an independent script.
TEST(LogFormat, WorkedExampleFromTheSpec) {
  const auto header_bytes = FromHex(
      "8944474c0d0a1a0a0100000000000000000102030405060708090a0b0c0d0e0f00ca9a3b0000000000c0f35e"
      "e5508018020000007b7dd7a70bf9");
  const auto record_bytes = FromHex("e74cd9a50700000002007bca9a3b0000000085f468692ae9bf0e");
  SegmentHeader h;
  for (int i = 0; i < 16; ++i) h.run_uuid[i] = static_cast<uint8_t>(i);
  h.start_mono = MonoTime{1'000'000'000};
  h.start_wall_ns = 1'765'500'000'000'000'000;
  h.metadata_json = "{}";
  EXPECT_EQ(*EncodeSegmentHeader(h), header_bytes);
  EXPECT_EQ(EncodeRecord(RecordType::kNote, 0, 0, MonoTime{1'000'000'123}, Bytes("hi")),
            record_bytes);
}

TEST(LogFormat, EmptyAndMaximalPayloads) {
  const auto empty = EncodeRecord(RecordType::kNote, 0, 0, MonoTime{-5}, {});
  ASSERT_EQ(empty.size(), 24u);
  EXPECT_EQ(Le(empty, 20, 4), BitwiseCrc32c(empty.data(), 20));
  std::vector<uint8_t> big(kMaxPayloadBytes, 0xAB);
  EXPECT_EQ(EncodeRecord(RecordType::kGnssRaw, 0, 1, MonoTime{1}, big).size(), kMaxRecordBytes);
  big.push_back(0);
  EXPECT_TRUE(EncodeRecord(RecordType::kGnssRaw, 0, 1, MonoTime{1}, big).empty());
}

TEST(LogFormat, HeaderLayoutAndRoundTrip) {
  SegmentHeader h;
  h.segment_index = 0x01020304;
  for (int i = 0; i < 16; ++i) h.run_uuid[i] = static_cast<uint8_t>(0xA0 + i);
  h.start_mono = MonoTime{123456789012345};
  h.start_wall_ns = 1765500000123456789;
  h.metadata_json = R"({"host":"payload-01"})";
  auto bytes = EncodeSegmentHeader(h);
  ASSERT_TRUE(bytes.ok()) << bytes.message();
  const std::vector<uint8_t>& b = *bytes;
  const size_t m = h.metadata_json.size();
  ASSERT_EQ(b.size(), 56 + m);
  EXPECT_EQ(std::memcmp(b.data(), kMagic.data(), 8), 0);
  EXPECT_EQ(Le(b, 8, 2), 1u);
  EXPECT_EQ(Le(b, 10, 2), 0u);
  EXPECT_EQ(Le(b, 12, 4), 0x01020304u);
  EXPECT_EQ(b[16], 0xA0);
  EXPECT_EQ(b[31], 0xAF);
  EXPECT_EQ(Le(b, 32, 8), 123456789012345u);
  EXPECT_EQ(Le(b, 40, 8), 1765500000123456789u);
  EXPECT_EQ(Le(b, 48, 4), m);
  EXPECT_EQ(std::string(b.begin() + 52, b.begin() + 52 + m), h.metadata_json);
  EXPECT_EQ(Le(b, 52 + m, 4), BitwiseCrc32c(b.data(), 52 + m));

  HeaderDecode d = DecodeSegmentHeader(b);
  ASSERT_EQ(d.kind, HeaderDecode::Kind::kOk) << d.error;
  EXPECT_EQ(d.needed, b.size());
  EXPECT_EQ(d.header.segment_index, h.segment_index);
  EXPECT_EQ(d.header.run_uuid, h.run_uuid);
  EXPECT_EQ(d.header.start_mono, h.start_mono);
  EXPECT_EQ(d.header.start_wall_ns, h.start_wall_ns);
  EXPECT_EQ(d.header.metadata_json, h.metadata_json);

  // Every shorter prefix asks for more (or for the same total), never reads past the end.
  for (size_t n = 0; n < b.size(); ++n) {
    HeaderDecode p = DecodeSegmentHeader(std::span<const uint8_t>(b.data(), n));
    ASSERT_EQ(p.kind, HeaderDecode::Kind::kNeedMore) << n;
    EXPECT_GT(p.needed, n);
  }
  // Any flipped bit is caught.
  for (size_t i = 0; i < b.size(); ++i) {
    std::vector<uint8_t> c = b;
    c[i] ^= 0x10;
    EXPECT_NE(DecodeSegmentHeader(c).kind, HeaderDecode::Kind::kOk) << "byte " << i;
  }
}

TEST(LogFormat, HeaderErrors) {
  SegmentHeader h;
  h.metadata_json = "{}";
  auto b = *EncodeSegmentHeader(h);
  {
    auto c = b;
    c[0] = 'X';
    HeaderDecode d = DecodeSegmentHeader(c);
    EXPECT_EQ(d.kind, HeaderDecode::Kind::kError);
    EXPECT_EQ(d.error, "not a dgkit log (bad magic)");
  }
  {
    auto c = b;
    c[8] = 2;
    HeaderDecode d = DecodeSegmentHeader(c);
    EXPECT_EQ(d.error, "unsupported format version 2 (this reader reads 1)");
  }
  {
    auto c = b;
    c[48] = 0xFF, c[49] = 0xFF, c[50] = 0xFF, c[51] = 0x7F;  // hostile metadata length
    HeaderDecode d = DecodeSegmentHeader(c);
    EXPECT_EQ(d.kind, HeaderDecode::Kind::kError);
    EXPECT_NE(d.error.find("metadata length 2147483647 out of range"), std::string::npos);
  }
  {
    auto c = b;
    c[53] ^= 1;
    HeaderDecode d = DecodeSegmentHeader(c);
    EXPECT_NE(d.error.find("header CRC mismatch"), std::string::npos) << d.error;
  }
  h.metadata_json = std::string(kMaxMetadataBytes + 1, ' ');
  EXPECT_FALSE(EncodeSegmentHeader(h).ok());
  h.metadata_json = "";
  EXPECT_FALSE(EncodeSegmentHeader(h).ok());
}

TEST(LogFormat, MetadataParsing) {
  EXPECT_TRUE(ParseMetadata(R"({"a":[1,2,{"b":null}]})").ok());
  auto not_object = ParseMetadata("[1]");
  ASSERT_FALSE(not_object.ok());
  EXPECT_EQ(not_object.message(), "metadata JSON is not an object");
  auto bad = ParseMetadata(R"({"a":})");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("at byte 6"), std::string::npos) << bad.message();
  // The same uncaught out_of_range calib_fuzz found in the report's JSON reader
  // (docs/robustness.md): a number too large for a double.
  auto huge = ParseMetadata(R"({"a":4e444444})");
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.message().rfind("metadata JSON invalid", 0), 0u) << huge.message();
  auto deep = ParseMetadata("{\"a\":" + std::string(100000, '[') + std::string(100000, ']') + "}");
  ASSERT_FALSE(deep.ok());
  EXPECT_NE(deep.message().find("nested deeper than 128"), std::string::npos);
}

TEST(LogFormat, TypeNames) {
  const char* names[] = {"imu_raw",    "gnss_raw", "gpio_event", "can_frame",
                         "clock_sync", "status",   "note"};
  for (int i = 1; i <= 7; ++i) {
    const auto t = static_cast<RecordType>(i);
    EXPECT_EQ(RecordTypeName(t), names[i - 1]);
    EXPECT_EQ(RecordTypeFromName(names[i - 1]), t);
    EXPECT_TRUE(IsKnownRecordType(t));
  }
  EXPECT_EQ(RecordTypeName(static_cast<RecordType>(200)), "type_200");
  EXPECT_EQ(RecordTypeFromName("type_200"), static_cast<RecordType>(200));
  EXPECT_FALSE(RecordTypeFromName("type_256").has_value());
  EXPECT_FALSE(RecordTypeFromName("imu").has_value());
  EXPECT_FALSE(IsKnownRecordType(static_cast<RecordType>(0)));
}

TEST(LogFormat, UuidAndSegmentNames) {
  auto a = NewRunUuid();
  auto b = NewRunUuid();
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(*a, *b);
  EXPECT_EQ((*a)[6] >> 4, 4);       // version 4
  EXPECT_EQ((*a)[8] & 0xC0, 0x80);  // RFC 4122 variant
  RunUuid u{};
  for (int i = 0; i < 16; ++i) u[i] = static_cast<uint8_t>(i * 17);
  EXPECT_EQ(FormatUuid(u), "00112233-4455-6677-8899-aabbccddeeff");
  EXPECT_EQ(SegmentFileName(u, 0), "00112233-000000.dglog");
  EXPECT_EQ(SegmentFileName(u, 1234567), "00112233-1234567.dglog");
  EXPECT_EQ(SegmentIndexFromFileName("/x/y/00112233-000042.dglog"), 42u);
  EXPECT_EQ(SegmentIndexFromFileName("00112233-1234567.dglog"), 1234567u);
  EXPECT_FALSE(SegmentIndexFromFileName("0011223-000042.dglog").has_value());
  EXPECT_FALSE(SegmentIndexFromFileName("00112233-00042.dglog").has_value());
  EXPECT_FALSE(SegmentIndexFromFileName("00112233-000042.log").has_value());
  EXPECT_FALSE(SegmentIndexFromFileName("0011223G-000042.dglog").has_value());
}

TEST(LogFormat, Utf8Validation) {
  EXPECT_TRUE(IsValidUtf8("plain ascii"));
  EXPECT_TRUE(IsValidUtf8("\xC2\xB0 \xE2\x82\xAC \xF0\x9F\x9B\xB0"));  // ° € 🛰
  size_t bad = 99;
  EXPECT_FALSE(IsValidUtf8("ab\xC0\xAF", &bad));  // overlong '/'
  EXPECT_EQ(bad, 2u);
  EXPECT_FALSE(IsValidUtf8("\xED\xA0\x80"));      // surrogate
  EXPECT_FALSE(IsValidUtf8("\xF4\x90\x80\x80"));  // > U+10FFFF
  EXPECT_FALSE(IsValidUtf8("\xE2\x82"));          // truncated
  EXPECT_FALSE(IsValidUtf8("\x80"));
}

TEST(LogPayload, ImuRawWordsAndFrame) {
  const uint8_t words[] = {0x34, 0x12, 0xFF, 0xFF};
  ImuRaw v{.device_id = 3, .encoding = ImuEncoding::kRegisterWords, .data = words};
  const auto p = v.Encode();
  ASSERT_EQ(p, (std::vector<uint8_t>{0x03, 0x00, 0x00, 0x00, 0x34, 0x12, 0xFF, 0xFF}));
  auto d = ImuRaw::Decode(p);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->device_id, 3);
  EXPECT_EQ(d->word_count(), 2u);
  EXPECT_EQ(d->word(0), 0x1234);
  EXPECT_EQ(d->word(1), 0xFFFF);
  EXPECT_EQ(d->ToJson().dump(), R"({"device_id":3,"encoding":"words","words":[4660,65535]})");

  const uint8_t frame[] = {0xAA, 0x55, 0x01};
  ImuRaw f{.device_id = 9, .encoding = ImuEncoding::kFrameBytes, .data = frame};
  const auto fp = f.Encode();  // Decode returns views: keep the bytes alive
  auto fd = ImuRaw::Decode(fp);
  ASSERT_TRUE(fd.ok());
  EXPECT_EQ(fd->ToJson().dump(), R"({"device_id":9,"encoding":"frame","frame_hex":"aa5501"})");

  // Odd word data cannot be encoded nor decoded; unknown encodings are rejected.
  ImuRaw odd{.device_id = 1, .encoding = ImuEncoding::kRegisterWords, .data = frame};
  EXPECT_TRUE(odd.Encode().empty());
  EXPECT_FALSE(ImuRaw::Decode(std::vector<uint8_t>{1, 0, 0, 0, 1}).ok());
  EXPECT_FALSE(ImuRaw::Decode(std::vector<uint8_t>{1, 0, 2, 0}).ok());
  EXPECT_FALSE(ImuRaw::Decode(std::vector<uint8_t>{1, 0, 0}).ok());
}

TEST(LogPayload, GnssRawIsTheFrameVerbatim) {
  const uint8_t ubx[] = {0xB5, 0x62, 0x02, 0x10, 0x02, 0x00, 0xAB, 0xCD, 0x9C, 0x5E};
  GnssRaw v{.frame = ubx};
  const auto p = v.Encode();
  EXPECT_EQ(p, std::vector<uint8_t>(std::begin(ubx), std::end(ubx)));
  auto j = GnssRaw::Decode(p)->ToJson();
  EXPECT_EQ(j["ubx_class"], 2);
  EXPECT_EQ(j["ubx_id"], 0x10);
  EXPECT_EQ(j["ubx_length"], 2);
  EXPECT_EQ(j["frame_hex"], "b56202100200abcd9c5e");
  EXPECT_FALSE(GnssRaw::Decode(std::vector<uint8_t>{0x24, 0x47})->ToJson().contains("ubx_class"));
}

TEST(LogPayload, GpioEventLayout) {
  GpioEvent v{.line = 5,
              .edge = Edge::kFalling,
              .kernel_time = MonoTime{0x1122334455667788},
              .seqno = 0xA1A2A3A4,
              .line_seqno = 7};
  const auto p = v.Encode();
  ASSERT_EQ(p.size(), 20u);
  EXPECT_EQ(Le(p, 0, 2), 5u);
  EXPECT_EQ(p[2], 2);
  EXPECT_EQ(p[3], 0);
  EXPECT_EQ(Le(p, 4, 8), 0x1122334455667788u);
  EXPECT_EQ(Le(p, 12, 4), 0xA1A2A3A4u);
  EXPECT_EQ(Le(p, 16, 4), 7u);
  auto d = GpioEvent::Decode(p);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(*d, v);
  EXPECT_EQ(d->ToJson()["edge"], "falling");
  EXPECT_EQ(d->ToJson()["kernel_ns"], 0x1122334455667788);
  // Longer payloads are accepted (compatible additions), shorter ones and bad edges are not.
  auto longer = p;
  longer.push_back(0xEE);
  EXPECT_TRUE(GpioEvent::Decode(longer).ok());
  EXPECT_FALSE(GpioEvent::Decode(std::span<const uint8_t>(p.data(), 19)).ok());
  auto bad_edge = p;
  bad_edge[2] = 3;
  EXPECT_FALSE(GpioEvent::Decode(bad_edge).ok());
}

TEST(LogPayload, CanFrameClassicAndFd) {
  const uint8_t data8[] = {1, 2, 3, 4, 5, 6, 7, 8};
  CanFrame c{.can_id = 0x123,
             .interface = 1,
             .dlc = 8,
             .fd_flags = 0,
             .rx_clock = RxClock::kWall,
             .rx_timestamp_ns = 42,
             .data = data8};
  const auto p = c.Encode();
  ASSERT_EQ(p.size(), 28u);
  EXPECT_EQ(Le(p, 0, 4), 0x123u);
  EXPECT_EQ(Le(p, 4, 2), 1u);
  EXPECT_EQ(p[6], 8);
  EXPECT_EQ(p[7], 8);
  EXPECT_EQ(p[8], 0);
  EXPECT_EQ(p[9], 2);
  EXPECT_EQ(Le(p, 12, 8), 42u);
  EXPECT_EQ(p[20], 1);
  auto d = CanFrame::Decode(p);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->identifier(), 0x123u);
  EXPECT_EQ(d->ToJson().dump(),
            R"({"brs":false,"data_hex":"0102030405060708","dlc":8,"eff":false,"err":false,)"
            R"("esi":false,"fd":false,"id":291,"interface":1,"len":8,"rtr":false,)"
            R"("rx_clock":"wall","rx_ns":42})");

  std::vector<uint8_t> data64(64);
  for (int i = 0; i < 64; ++i) data64[i] = static_cast<uint8_t>(i);
  CanFrame fd{.can_id = kCanEffFlag | 0x1ABCDEF0,
              .interface = 0,
              .dlc = 15,
              .fd_flags = kCanFdFdf | kCanFdBrs,
              .rx_clock = RxClock::kMono,
              .rx_timestamp_ns = -1,
              .data = data64};
  const auto fdp = fd.Encode();
  auto dfd = CanFrame::Decode(fdp);
  ASSERT_TRUE(dfd.ok()) << dfd.message();
  EXPECT_EQ(dfd->identifier(), 0x1ABCDEF0u);
  EXPECT_TRUE(dfd->is_fd());
  EXPECT_EQ(dfd->data.size(), 64u);
  EXPECT_EQ(dfd->ToJson()["eff"], true);
  EXPECT_EQ(dfd->ToJson()["brs"], true);

  // 12 data bytes without FDF, or 13 with it, are not CAN frames.
  std::vector<uint8_t> d12(12);
  CanFrame bad{.can_id = 1, .data = d12};
  EXPECT_TRUE(bad.Encode().empty());
  auto raw = fd.Encode();
  raw[8] = 0;  // clear FDF: 64 bytes is then invalid
  EXPECT_FALSE(CanFrame::Decode(raw).ok());
  raw = fd.Encode();
  raw.pop_back();  // payload length no longer 20 + len
  EXPECT_FALSE(CanFrame::Decode(raw).ok());
}

TEST(LogPayload, ClockSyncLayout) {
  ClockSync v{.pps_mono = MonoTime{1'000'000'123},
              .gps_second = GpsTime{1'400'000'000'000'000'000},
              .offset_ns = 1'399'999'999'000'000'000,
              .drift_ppb = -12.5,
              .residual_ns = -37,
              .flags = kClockHoldover | kClockOutlier};
  const auto p = v.Encode();
  ASSERT_EQ(p.size(), 44u);
  EXPECT_EQ(Le(p, 0, 8), 1'000'000'123u);
  EXPECT_EQ(Le(p, 24, 8), 0xC029000000000000u);  // -12.5 as IEEE binary64
  EXPECT_EQ(static_cast<int64_t>(Le(p, 32, 8)), -37);
  EXPECT_EQ(Le(p, 40, 4), 9u);
  auto d = ClockSync::Decode(p);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(*d, v);
  EXPECT_EQ(d->ToJson()["flags"], nlohmann::json::parse(R"(["holdover","outlier"])"));
  EXPECT_EQ(d->ToJson()["drift_ppb"], -12.5);
  ClockSync nan = v;
  nan.drift_ppb = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ClockSync::Decode(nan.Encode())->ToJson()["drift_ppb"].is_null());
}

TEST(LogPayload, StatusLayoutAndRoundTrip) {
  StatusRecord s;
  s.bytes_written = 1ull << 40;
  s.disk_free_bytes = 12345;
  s.sources = {{.source = 1,
                .drops = 2,
                .ring_overflows = 3,
                .checksum_errors = 4,
                .reconnects = 5,
                .records = 6},
               {.source = 2,
                .drops = 0,
                .ring_overflows = 0,
                .checksum_errors = 9,
                .reconnects = 1,
                .records = 1ull << 33}};
  s.extra_json = R"({"cpu_temp_c":51.5})";
  const auto p = s.Encode();
  ASSERT_EQ(p.size(), 20u + 2 * 28u + s.extra_json.size());
  EXPECT_EQ(Le(p, 0, 8), 1ull << 40);
  EXPECT_EQ(Le(p, 16, 2), 2u);
  EXPECT_EQ(Le(p, 18, 2), s.extra_json.size());
  EXPECT_EQ(Le(p, 20, 2), 1u);
  EXPECT_EQ(Le(p, 24, 4), 2u);
  EXPECT_EQ(Le(p, 40, 8), 6u);
  EXPECT_EQ(Le(p, 48, 2), 2u);
  auto d = StatusRecord::Decode(p);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(*d, s);
  const auto j = d->ToJson();
  EXPECT_EQ(j["sources"][1]["checksum_errors"], 9);
  EXPECT_EQ(j["extra"]["cpu_temp_c"], 51.5);
  s.extra_json = "not json";
  EXPECT_EQ(StatusRecord::Decode(s.Encode())->ToJson()["extra_text"], "not json");
  auto trunc = p;
  trunc.pop_back();
  EXPECT_FALSE(StatusRecord::Decode(trunc).ok());
}

TEST(LogPayload, NoteIsUtf8) {
  Note n{.text = "exposure \xCE\x94t test"};
  const auto np = n.Encode();
  auto d = Note::Decode(np);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->text, n.text);
  EXPECT_EQ(d->ToJson().dump(), "{\"text\":\"exposure \xCE\x94t test\"}");
  auto bad = Note::Decode(std::vector<uint8_t>{'a', 0xFF});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "note: text is not UTF-8 at byte 1");
  Note invalid{.text = "\xFF"};
  EXPECT_TRUE(invalid.Encode().empty());
}

TEST(LogPayload, PayloadToJsonDispatches) {
  GpioEvent g{.line = 1, .edge = Edge::kRising, .kernel_time = MonoTime{5}};
  auto j = PayloadToJson(RecordType::kGpioEvent, g.Encode());
  ASSERT_TRUE(j.ok());
  EXPECT_EQ((*j)["edge"], "rising");
  auto unknown = PayloadToJson(static_cast<RecordType>(99), std::vector<uint8_t>{0xDE, 0xAD});
  ASSERT_TRUE(unknown.ok());
  EXPECT_EQ((*unknown)["payload_hex"], "dead");
  auto bad = PayloadToJson(RecordType::kClockSync, std::vector<uint8_t>(3));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "clock_sync: payload of 3 bytes, need >= 44");
}

}  // namespace
}  // namespace dgkit::log
