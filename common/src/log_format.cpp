#include "dgkit/common/log_format.hpp"

#include <sys/random.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/crc32c.hpp"

namespace dgkit::log {

using bytes::LoadLE;
using bytes::StoreLE;

namespace {

constexpr const char* kTypeNames[] = {nullptr,     "imu_raw",    "gnss_raw", "gpio_event",
                                      "can_frame", "clock_sync", "status",   "note"};
constexpr int kLastKnownType = 7;

std::string SizeError(std::string_view type, size_t got, std::string_view need) {
  return std::string(type) + ": payload of " + std::to_string(got) + " bytes, " + std::string(need);
}

template <typename T>
std::vector<uint8_t> EncodeToVector(const T& value) {
  std::vector<uint8_t> out(value.encoded_size());
  if (value.Encode(out) != out.size()) out.clear();
  return out;
}

// Depth of nesting of a JSON text, counting brackets outside strings; stops counting once
// `limit` is exceeded. Used before parsing so a hostile "[[[[..." cannot exhaust the stack of a
// recursive consumer.
bool JsonDepthWithin(std::string_view text, int limit, size_t* where) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) {
        *where = i;
        return false;
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

}  // namespace

// ---- Types ----

std::string RecordTypeName(RecordType type) {
  const int n = static_cast<int>(type);
  if (n >= 1 && n <= kLastKnownType) return kTypeNames[n];
  return "type_" + std::to_string(n);
}

std::optional<RecordType> RecordTypeFromName(std::string_view name) {
  for (int n = 1; n <= kLastKnownType; ++n) {
    if (name == kTypeNames[n]) return static_cast<RecordType>(n);
  }
  if (name.starts_with("type_")) {
    unsigned value = 0;
    const char* first = name.data() + 5;
    const char* last = name.data() + name.size();
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec == std::errc() && ptr == last && first != last && value <= 255) {
      return static_cast<RecordType>(value);
    }
  }
  return std::nullopt;
}

bool IsKnownRecordType(RecordType type) {
  const int n = static_cast<int>(type);
  return n >= 1 && n <= kLastKnownType;
}

// ---- UUID and names ----

Result<RunUuid> NewRunUuid() {
  RunUuid uuid{};
  size_t got = 0;
  while (got < uuid.size()) {
    const ssize_t n = getrandom(uuid.data() + got, uuid.size() - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::Error(std::string("getrandom: ") + std::strerror(errno));
    }
    got += static_cast<size_t>(n);
  }
  uuid[6] = static_cast<uint8_t>((uuid[6] & 0x0F) | 0x40);  // version 4
  uuid[8] = static_cast<uint8_t>((uuid[8] & 0x3F) | 0x80);  // RFC 4122 variant
  return uuid;
}

std::string FormatUuid(const RunUuid& uuid) {
  std::string hex = bytes::ToHex(uuid);
  return hex.substr(0, 8) + "-" + hex.substr(8, 4) + "-" + hex.substr(12, 4) + "-" +
         hex.substr(16, 4) + "-" + hex.substr(20, 12);
}

std::string SegmentFileName(const RunUuid& uuid, uint32_t segment_index) {
  char index[16];
  std::snprintf(index, sizeof index, "%06u", static_cast<unsigned>(segment_index));
  return bytes::ToHex(std::span<const uint8_t>(uuid.data(), 4)) + "-" + index +
         std::string(kSegmentExtension);
}

std::optional<uint32_t> SegmentIndexFromFileName(std::string_view file_name) {
  const size_t slash = file_name.rfind('/');
  if (slash != std::string_view::npos) file_name.remove_prefix(slash + 1);
  if (!file_name.ends_with(kSegmentExtension)) return std::nullopt;
  file_name.remove_suffix(kSegmentExtension.size());
  if (file_name.size() < 8 + 1 + 6 || file_name[8] != '-') return std::nullopt;
  for (size_t i = 0; i < 8; ++i) {
    const char c = file_name[i];
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return std::nullopt;
  }
  std::string_view digits = file_name.substr(9);
  uint32_t index = 0;
  auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
  if (ec != std::errc() || ptr != digits.data() + digits.size()) return std::nullopt;
  return index;
}

// ---- Header ----

Result<std::vector<uint8_t>> EncodeSegmentHeader(const SegmentHeader& header) {
  const size_t m = header.metadata_json.size();
  if (m < kMinMetadataBytes || m > kMaxMetadataBytes) {
    return Status::Error("metadata JSON of " + std::to_string(m) + " bytes, must be " +
                         std::to_string(kMinMetadataBytes) + ".." +
                         std::to_string(kMaxMetadataBytes));
  }
  std::vector<uint8_t> out(header.encoded_size());
  uint8_t* p = out.data();
  std::memcpy(p, kMagic.data(), kMagic.size());
  StoreLE<uint16_t>(p + 8, header.format_version);
  StoreLE<uint16_t>(p + 10, header.header_flags);
  StoreLE<uint32_t>(p + 12, header.segment_index);
  std::memcpy(p + 16, header.run_uuid.data(), 16);
  StoreLE<int64_t>(p + 32, header.start_mono.ns);
  StoreLE<int64_t>(p + 40, header.start_wall_ns);
  StoreLE<uint32_t>(p + 48, static_cast<uint32_t>(m));
  std::memcpy(p + kHeaderFixedBytes, header.metadata_json.data(), m);
  StoreLE<uint32_t>(p + kHeaderFixedBytes + m, Crc32c(p, kHeaderFixedBytes + m));
  return out;
}

HeaderDecode DecodeSegmentHeader(std::span<const uint8_t> data) {
  HeaderDecode r;
  const auto error = [&r](std::string reason) {
    r.kind = HeaderDecode::Kind::kError;
    r.error = std::move(reason);
    return r;
  };
  // Check the magic as far as we have it, so a short non-log is "bad magic", not "need more".
  const size_t have_magic = std::min(data.size(), kMagic.size());
  if (std::memcmp(data.data(), kMagic.data(), have_magic) != 0) {
    return error("not a dgkit log (bad magic)");
  }
  if (data.size() < kHeaderFixedBytes) {
    r.kind = HeaderDecode::Kind::kNeedMore;
    r.needed = kHeaderFixedBytes;
    return r;
  }
  const uint8_t* p = data.data();
  const uint16_t version = LoadLE<uint16_t>(p + 8);
  if (version != kFormatVersion) {
    return error("unsupported format version " + std::to_string(version) + " (this reader reads " +
                 std::to_string(kFormatVersion) + ")");
  }
  const uint32_t m = LoadLE<uint32_t>(p + 48);
  if (m < kMinMetadataBytes || m > kMaxMetadataBytes) {
    return error("header metadata length " + std::to_string(m) + " out of range [" +
                 std::to_string(kMinMetadataBytes) + ", " + std::to_string(kMaxMetadataBytes) +
                 "]");
  }
  const size_t total = kHeaderFixedBytes + m + kHeaderCrcBytes;
  if (data.size() < total) {
    r.kind = HeaderDecode::Kind::kNeedMore;
    r.needed = total;
    return r;
  }
  const uint32_t stored = LoadLE<uint32_t>(p + kHeaderFixedBytes + m);
  const uint32_t computed = Crc32c(p, kHeaderFixedBytes + m);
  if (stored != computed) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "header CRC mismatch (stored 0x%08x, computed 0x%08x)", stored,
                  computed);
    return error(buf);
  }
  SegmentHeader& h = r.header;
  h.format_version = version;
  h.header_flags = LoadLE<uint16_t>(p + 10);
  h.segment_index = LoadLE<uint32_t>(p + 12);
  std::memcpy(h.run_uuid.data(), p + 16, 16);
  h.start_mono = MonoTime{LoadLE<int64_t>(p + 32)};
  h.start_wall_ns = LoadLE<int64_t>(p + 40);
  h.metadata_json.assign(reinterpret_cast<const char*>(p + kHeaderFixedBytes), m);
  r.kind = HeaderDecode::Kind::kOk;
  r.needed = total;
  return r;
}

Result<nlohmann::json> ParseMetadata(std::string_view metadata_json) {
  size_t where = 0;
  if (!JsonDepthWithin(metadata_json, kMaxMetadataDepth, &where)) {
    return Status::Error("metadata JSON nested deeper than " + std::to_string(kMaxMetadataDepth) +
                         " at byte " + std::to_string(where));
  }
  try {
    nlohmann::json j = nlohmann::json::parse(metadata_json);
    if (!j.is_object()) return Status::Error("metadata JSON is not an object");
    return j;
  } catch (const nlohmann::json::parse_error& e) {
    return Status::Error("metadata JSON invalid at byte " + std::to_string(e.byte) + ": " +
                         e.what());
  } catch (const nlohmann::json::exception& e) {  // a number too large: out_of_range
    return Status::Error(std::string("metadata JSON invalid: ") + e.what());
  }
}

// ---- Record framing ----

uint16_t RecordHeaderCheck(const uint8_t* record_header) {
  return static_cast<uint16_t>(Crc32c(record_header, kHeaderCheckedBytes) & 0xFFFFu);
}

size_t EncodeRecord(RecordType type, uint8_t flags, uint16_t source, MonoTime capture,
                    std::span<const uint8_t> payload, uint8_t* out) {
  const size_t n = payload.size();
  StoreLE<uint32_t>(out, kSyncWord);
  out[4] = static_cast<uint8_t>(type);
  out[5] = flags;
  StoreLE<uint16_t>(out + 6, source);
  StoreLE<uint16_t>(out + 8, static_cast<uint16_t>(n));
  StoreLE<int64_t>(out + 10, capture.ns);
  // One CRC pass: the header check is the low half of the CRC of the first 18 bytes, and the
  // record CRC continues from there.
  const uint32_t crc_head = Crc32c(out, kHeaderCheckedBytes);
  StoreLE<uint16_t>(out + 18, static_cast<uint16_t>(crc_head & 0xFFFFu));
  if (n > 0) std::memcpy(out + kRecordHeaderBytes, payload.data(), n);
  const uint32_t crc =
      Crc32c(out + kHeaderCheckedBytes, kRecordHeaderBytes - kHeaderCheckedBytes + n, crc_head);
  StoreLE<uint32_t>(out + kRecordHeaderBytes + n, crc);
  return n + kRecordOverheadBytes;
}

std::vector<uint8_t> EncodeRecord(RecordType type, uint8_t flags, uint16_t source, MonoTime capture,
                                  std::span<const uint8_t> payload) {
  if (payload.size() > kMaxPayloadBytes) return {};
  std::vector<uint8_t> out(payload.size() + kRecordOverheadBytes);
  EncodeRecord(type, flags, source, capture, payload, out.data());
  return out;
}

// ---- UTF-8 ----

bool IsValidUtf8(std::string_view text, size_t* bad_offset) {
  const auto* s = reinterpret_cast<const uint8_t*>(text.data());
  const size_t n = text.size();
  size_t i = 0;
  while (i < n) {
    const uint8_t c = s[i];
    size_t len = 0;
    uint32_t cp = 0;
    uint32_t min = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1Fu, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0Fu, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07u, min = 0x10000;
    } else {
      if (bad_offset) *bad_offset = i;
      return false;
    }
    if (i + len > n) {
      if (bad_offset) *bad_offset = i;
      return false;
    }
    for (size_t k = 1; k < len; ++k) {
      if ((s[i + k] & 0xC0) != 0x80) {
        if (bad_offset) *bad_offset = i;
        return false;
      }
      cp = (cp << 6) | (s[i + k] & 0x3Fu);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      if (bad_offset) *bad_offset = i;
      return false;
    }
    i += len;
  }
  return true;
}

// ---- imu_raw ----

size_t ImuRaw::Encode(std::span<uint8_t> out) const {
  if (out.size() < encoded_size() || encoded_size() > kMaxPayloadBytes) return 0;
  if (encoding == ImuEncoding::kRegisterWords && data.size() % 2 != 0) return 0;
  StoreLE<uint16_t>(out.data(), device_id);
  out[2] = static_cast<uint8_t>(encoding);
  out[3] = 0;
  if (!data.empty()) std::memcpy(out.data() + 4, data.data(), data.size());
  return encoded_size();
}
std::vector<uint8_t> ImuRaw::Encode() const {
  return EncodeToVector(*this);
}

Result<ImuRaw> ImuRaw::Decode(std::span<const uint8_t> payload) {
  if (payload.size() < 4) return Status::Error(SizeError("imu_raw", payload.size(), "need >= 4"));
  ImuRaw v;
  v.device_id = LoadLE<uint16_t>(payload.data());
  const uint8_t enc = payload[2];
  if (enc > 1) return Status::Error("imu_raw: unknown encoding " + std::to_string(enc));
  v.encoding = static_cast<ImuEncoding>(enc);
  v.data = payload.subspan(4);
  if (v.encoding == ImuEncoding::kRegisterWords && v.data.size() % 2 != 0) {
    return Status::Error("imu_raw: odd number of bytes (" + std::to_string(v.data.size()) +
                         ") for 16-bit register words");
  }
  return v;
}

nlohmann::json ImuRaw::ToJson() const {
  nlohmann::json j;
  j["device_id"] = device_id;
  if (encoding == ImuEncoding::kRegisterWords) {
    j["encoding"] = "words";
    nlohmann::json words = nlohmann::json::array();
    for (size_t i = 0; i < word_count(); ++i) words.push_back(word(i));
    j["words"] = std::move(words);
  } else {
    j["encoding"] = "frame";
    j["frame_hex"] = bytes::ToHex(data);
  }
  return j;
}

// ---- gnss_raw ----

size_t GnssRaw::Encode(std::span<uint8_t> out) const {
  if (out.size() < frame.size() || frame.size() > kMaxPayloadBytes) return 0;
  if (!frame.empty()) std::memcpy(out.data(), frame.data(), frame.size());
  return frame.size();
}
std::vector<uint8_t> GnssRaw::Encode() const {
  if (frame.size() > kMaxPayloadBytes) return {};
  return std::vector<uint8_t>(frame.begin(), frame.end());
}

Result<GnssRaw> GnssRaw::Decode(std::span<const uint8_t> payload) {
  GnssRaw v;
  v.frame = payload;
  return v;
}

nlohmann::json GnssRaw::ToJson() const {
  nlohmann::json j;
  if (frame.size() >= 6 && frame[0] == 0xB5 && frame[1] == 0x62) {
    j["ubx_class"] = frame[2];
    j["ubx_id"] = frame[3];
    j["ubx_length"] = LoadLE<uint16_t>(frame.data() + 4);
  }
  j["frame_hex"] = bytes::ToHex(frame);
  return j;
}

// ---- gpio_event ----

size_t GpioEvent::Encode(std::span<uint8_t> out) const {
  if (out.size() < kSize) return 0;
  if (edge != Edge::kRising && edge != Edge::kFalling) return 0;
  uint8_t* p = out.data();
  StoreLE<uint16_t>(p, line);
  p[2] = static_cast<uint8_t>(edge);
  p[3] = 0;
  StoreLE<int64_t>(p + 4, kernel_time.ns);
  StoreLE<uint32_t>(p + 12, seqno);
  StoreLE<uint32_t>(p + 16, line_seqno);
  return kSize;
}
std::vector<uint8_t> GpioEvent::Encode() const {
  return EncodeToVector(*this);
}

Result<GpioEvent> GpioEvent::Decode(std::span<const uint8_t> payload) {
  if (payload.size() < kSize) {
    return Status::Error(SizeError("gpio_event", payload.size(), "need >= 20"));
  }
  const uint8_t* p = payload.data();
  GpioEvent v;
  v.line = LoadLE<uint16_t>(p);
  if (p[2] != 1 && p[2] != 2) return Status::Error("gpio_event: bad edge " + std::to_string(p[2]));
  v.edge = static_cast<Edge>(p[2]);
  v.kernel_time = MonoTime{LoadLE<int64_t>(p + 4)};
  v.seqno = LoadLE<uint32_t>(p + 12);
  v.line_seqno = LoadLE<uint32_t>(p + 16);
  return v;
}

nlohmann::json GpioEvent::ToJson() const {
  return nlohmann::json{{"line", line},
                        {"edge", edge == Edge::kRising ? "rising" : "falling"},
                        {"kernel_ns", kernel_time.ns},
                        {"seqno", seqno},
                        {"line_seqno", line_seqno}};
}

// ---- can_frame ----

namespace {
bool CanLengthValid(size_t len, bool fd) {
  if (!fd) return len <= 8;
  if (len <= 8) return true;
  return len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}
const char* RxClockName(RxClock c) {
  switch (c) {
    case RxClock::kNone:
      return "none";
    case RxClock::kMono:
      return "mono";
    case RxClock::kWall:
      return "wall";
    case RxClock::kHardware:
      return "hardware";
  }
  return "unknown";
}
}  // namespace

size_t CanFrame::Encode(std::span<uint8_t> out) const {
  if (out.size() < encoded_size() || !CanLengthValid(data.size(), is_fd()) || dlc > 15 ||
      static_cast<uint8_t>(rx_clock) > 3) {
    return 0;
  }
  uint8_t* p = out.data();
  StoreLE<uint32_t>(p, can_id);
  StoreLE<uint16_t>(p + 4, interface);
  p[6] = static_cast<uint8_t>(data.size());
  p[7] = dlc;
  p[8] = fd_flags;
  p[9] = static_cast<uint8_t>(rx_clock);
  p[10] = p[11] = 0;
  StoreLE<int64_t>(p + 12, rx_timestamp_ns);
  if (!data.empty()) std::memcpy(p + kFixedSize, data.data(), data.size());
  return encoded_size();
}
std::vector<uint8_t> CanFrame::Encode() const {
  return EncodeToVector(*this);
}

Result<CanFrame> CanFrame::Decode(std::span<const uint8_t> payload) {
  if (payload.size() < kFixedSize) {
    return Status::Error(SizeError("can_frame", payload.size(), "need >= 20"));
  }
  const uint8_t* p = payload.data();
  CanFrame v;
  v.can_id = LoadLE<uint32_t>(p);
  v.interface = LoadLE<uint16_t>(p + 4);
  const size_t len = p[6];
  v.dlc = p[7];
  v.fd_flags = p[8];
  if (p[9] > 3) return Status::Error("can_frame: unknown rx clock " + std::to_string(p[9]));
  v.rx_clock = static_cast<RxClock>(p[9]);
  v.rx_timestamp_ns = LoadLE<int64_t>(p + 12);
  if (payload.size() != kFixedSize + len) {
    return Status::Error(SizeError(
        "can_frame", payload.size(),
        "expected " + std::to_string(kFixedSize + len) + " for len " + std::to_string(len)));
  }
  if (!CanLengthValid(len, v.is_fd())) {
    return Status::Error("can_frame: len " + std::to_string(len) + " invalid for " +
                         (v.is_fd() ? "CAN FD" : "classic CAN"));
  }
  if (v.dlc > 15) return Status::Error("can_frame: DLC " + std::to_string(v.dlc) + " > 15");
  v.data = payload.subspan(kFixedSize, len);
  return v;
}

nlohmann::json CanFrame::ToJson() const {
  return nlohmann::json{{"interface", interface},
                        {"id", identifier()},
                        {"eff", (can_id & kCanEffFlag) != 0},
                        {"rtr", (can_id & kCanRtrFlag) != 0},
                        {"err", (can_id & kCanErrFlag) != 0},
                        {"fd", is_fd()},
                        {"brs", (fd_flags & kCanFdBrs) != 0},
                        {"esi", (fd_flags & kCanFdEsi) != 0},
                        {"len", data.size()},
                        {"dlc", dlc},
                        {"rx_clock", RxClockName(rx_clock)},
                        {"rx_ns", rx_timestamp_ns},
                        {"data_hex", bytes::ToHex(data)}};
}

// ---- clock_sync ----

size_t ClockSync::Encode(std::span<uint8_t> out) const {
  if (out.size() < kSize) return 0;
  uint8_t* p = out.data();
  StoreLE<int64_t>(p, pps_mono.ns);
  StoreLE<int64_t>(p + 8, gps_second.ns);
  StoreLE<int64_t>(p + 16, offset_ns);
  StoreLE<double>(p + 24, drift_ppb);
  StoreLE<int64_t>(p + 32, residual_ns);
  StoreLE<uint32_t>(p + 40, flags);
  return kSize;
}
std::vector<uint8_t> ClockSync::Encode() const {
  return EncodeToVector(*this);
}

Result<ClockSync> ClockSync::Decode(std::span<const uint8_t> payload) {
  if (payload.size() < kSize) {
    return Status::Error(SizeError("clock_sync", payload.size(), "need >= 44"));
  }
  const uint8_t* p = payload.data();
  ClockSync v;
  v.pps_mono = MonoTime{LoadLE<int64_t>(p)};
  v.gps_second = GpsTime{LoadLE<int64_t>(p + 8)};
  v.offset_ns = LoadLE<int64_t>(p + 16);
  v.drift_ppb = LoadLE<double>(p + 24);
  v.residual_ns = LoadLE<int64_t>(p + 32);
  v.flags = LoadLE<uint32_t>(p + 40);
  return v;
}

nlohmann::json ClockSync::ToJson() const {
  nlohmann::json flag_names = nlohmann::json::array();
  if (flags & kClockHoldover) flag_names.push_back("holdover");
  if (flags & kClockPpsLost) flag_names.push_back("pps_lost");
  if (flags & kClockTimeInvalid) flag_names.push_back("time_invalid");
  if (flags & kClockOutlier) flag_names.push_back("outlier");
  if (flags & kClockStep) flag_names.push_back("step");
  nlohmann::json j{{"pps_mono_ns", pps_mono.ns},
                   {"gps_ns", gps_second.ns},
                   {"offset_ns", offset_ns},
                   {"residual_ns", residual_ns},
                   {"flags", std::move(flag_names)}};
  // JSON has no NaN or infinity: render a non-finite drift as null rather than a lie.
  if (std::isfinite(drift_ppb)) {
    j["drift_ppb"] = drift_ppb;
  } else {
    j["drift_ppb"] = nullptr;
  }
  return j;
}

// ---- status ----

size_t StatusRecord::Encode(std::span<uint8_t> out) const {
  const size_t n = encoded_size();
  if (out.size() < n || n > kMaxPayloadBytes || sources.size() > 0xFFFF ||
      extra_json.size() > 0xFFFF) {
    return 0;
  }
  uint8_t* p = out.data();
  StoreLE<uint64_t>(p, bytes_written);
  StoreLE<uint64_t>(p + 8, disk_free_bytes);
  StoreLE<uint16_t>(p + 16, static_cast<uint16_t>(sources.size()));
  StoreLE<uint16_t>(p + 18, static_cast<uint16_t>(extra_json.size()));
  p += kFixedSize;
  for (const SourceCounters& s : sources) {
    StoreLE<uint16_t>(p, s.source);
    StoreLE<uint16_t>(p + 2, 0);
    StoreLE<uint32_t>(p + 4, s.drops);
    StoreLE<uint32_t>(p + 8, s.ring_overflows);
    StoreLE<uint32_t>(p + 12, s.checksum_errors);
    StoreLE<uint32_t>(p + 16, s.reconnects);
    StoreLE<uint64_t>(p + 20, s.records);
    p += SourceCounters::kSize;
  }
  if (!extra_json.empty()) std::memcpy(p, extra_json.data(), extra_json.size());
  return n;
}
std::vector<uint8_t> StatusRecord::Encode() const {
  return EncodeToVector(*this);
}

Result<StatusRecord> StatusRecord::Decode(std::span<const uint8_t> payload) {
  if (payload.size() < kFixedSize) {
    return Status::Error(SizeError("status", payload.size(), "need >= 20"));
  }
  const uint8_t* p = payload.data();
  const size_t s = LoadLE<uint16_t>(p + 16);
  const size_t j = LoadLE<uint16_t>(p + 18);
  const size_t expected = kFixedSize + SourceCounters::kSize * s + j;
  if (payload.size() != expected) {
    return Status::Error(SizeError("status", payload.size(),
                                   "expected " + std::to_string(expected) + " for " +
                                       std::to_string(s) + " sources and " + std::to_string(j) +
                                       " bytes of JSON"));
  }
  StatusRecord v;
  v.bytes_written = LoadLE<uint64_t>(p);
  v.disk_free_bytes = LoadLE<uint64_t>(p + 8);
  v.sources.resize(s);
  const uint8_t* q = p + kFixedSize;
  for (SourceCounters& c : v.sources) {
    c.source = LoadLE<uint16_t>(q);
    c.drops = LoadLE<uint32_t>(q + 4);
    c.ring_overflows = LoadLE<uint32_t>(q + 8);
    c.checksum_errors = LoadLE<uint32_t>(q + 12);
    c.reconnects = LoadLE<uint32_t>(q + 16);
    c.records = LoadLE<uint64_t>(q + 20);
    q += SourceCounters::kSize;
  }
  v.extra_json.assign(reinterpret_cast<const char*>(q), j);
  size_t bad = 0;
  if (!IsValidUtf8(v.extra_json, &bad)) {
    return Status::Error("status: extra JSON text is not UTF-8 at byte " + std::to_string(bad));
  }
  return v;
}

nlohmann::json StatusRecord::ToJson() const {
  nlohmann::json j{{"bytes_written", bytes_written}, {"disk_free_bytes", disk_free_bytes}};
  nlohmann::json list = nlohmann::json::array();
  for (const SourceCounters& s : sources) {
    list.push_back({{"source", s.source},
                    {"drops", s.drops},
                    {"ring_overflows", s.ring_overflows},
                    {"checksum_errors", s.checksum_errors},
                    {"reconnects", s.reconnects},
                    {"records", s.records}});
  }
  j["sources"] = std::move(list);
  if (!extra_json.empty()) {
    size_t where = 0;
    bool parsed = false;
    if (JsonDepthWithin(extra_json, kMaxMetadataDepth, &where)) {
      nlohmann::json extra = nlohmann::json::parse(extra_json, nullptr, false);
      if (!extra.is_discarded()) {
        j["extra"] = std::move(extra);
        parsed = true;
      }
    }
    if (!parsed) j["extra_text"] = extra_json;  // valid UTF-8 (checked by Decode)
  }
  return j;
}

// ---- note ----

size_t Note::Encode(std::span<uint8_t> out) const {
  if (out.size() < text.size() || text.size() > kMaxPayloadBytes || !IsValidUtf8(text)) return 0;
  if (!text.empty()) std::memcpy(out.data(), text.data(), text.size());
  return text.size();
}
std::vector<uint8_t> Note::Encode() const {
  if (text.size() > kMaxPayloadBytes || !IsValidUtf8(text)) return {};
  return std::vector<uint8_t>(text.begin(), text.end());
}

Result<Note> Note::Decode(std::span<const uint8_t> payload) {
  Note v;
  v.text = std::string_view(reinterpret_cast<const char*>(payload.data()), payload.size());
  size_t bad = 0;
  if (!IsValidUtf8(v.text, &bad)) {
    return Status::Error("note: text is not UTF-8 at byte " + std::to_string(bad));
  }
  return v;
}

nlohmann::json Note::ToJson() const {
  return nlohmann::json{{"text", text}};
}

// ---- any ----

namespace {
template <typename T>
Result<nlohmann::json> DecodeToJson(std::span<const uint8_t> payload) {
  auto v = T::Decode(payload);
  if (!v.ok()) return v.status();
  return v->ToJson();
}
}  // namespace

Result<nlohmann::json> PayloadToJson(RecordType type, std::span<const uint8_t> payload) {
  switch (type) {
    case RecordType::kImuRaw:
      return DecodeToJson<ImuRaw>(payload);
    case RecordType::kGnssRaw:
      return DecodeToJson<GnssRaw>(payload);
    case RecordType::kGpioEvent:
      return DecodeToJson<GpioEvent>(payload);
    case RecordType::kCanFrame:
      return DecodeToJson<CanFrame>(payload);
    case RecordType::kClockSync:
      return DecodeToJson<ClockSync>(payload);
    case RecordType::kStatus:
      return DecodeToJson<StatusRecord>(payload);
    case RecordType::kNote:
      return DecodeToJson<Note>(payload);
  }
  return nlohmann::json{{"payload_hex", bytes::ToHex(payload)}};
}

}  // namespace dgkit::log
