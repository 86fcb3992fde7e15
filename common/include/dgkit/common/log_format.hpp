// The dgkit log format v1 (docs/log-format.md): constants, the segment header, record types and
// the typed payloads with their byte encoding, decoding and JSON rendering.
//
// Offers:
//   - format constants (magic, sync word, sizes, limits) and RecordType with its names;
//   - SegmentHeader with EncodeSegmentHeader / DecodeSegmentHeader, segment file naming;
//   - one struct per record type (ImuRaw, GnssRaw, GpioEvent, CanFrame, ClockSync, StatusRecord,
//     Note), each with Encode (into a caller's buffer: no allocation), Decode (views into the
//     payload where possible) and ToJson;
//   - PayloadToJson(type, payload) for any record, hex for unknown types.
// Framing of records (sync word, header check, CRC) is in log_writer / log_reader; the helpers
// EncodeRecord / the layout constants here are shared by both.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/common/time.hpp"

namespace dgkit::log {

// ---- Constants (docs/log-format.md, sections 4, 5, 10) ----

inline constexpr std::array<uint8_t, 8> kMagic = {0x89, 'D', 'G', 'L', 0x0D, 0x0A, 0x1A, 0x0A};
inline constexpr uint16_t kFormatVersion = 1;
// Fixed part of the segment header before the metadata JSON; the header is
// kHeaderFixedBytes + metadata length + 4 (CRC).
inline constexpr size_t kHeaderFixedBytes = 52;
inline constexpr size_t kHeaderCrcBytes = 4;
inline constexpr uint32_t kMaxMetadataBytes = 1u << 20;  // 1 MiB
inline constexpr uint32_t kMinMetadataBytes = 2;         // "{}"
inline constexpr int kMaxMetadataDepth = 128;

// Sync word as a u32 (little-endian on disk: E7 4C D9 A5).
inline constexpr uint32_t kSyncWord = 0xA5D94CE7u;
inline constexpr std::array<uint8_t, 4> kSyncBytes = {0xE7, 0x4C, 0xD9, 0xA5};
// Record header: sync(4) type(1) flags(1) source(2) length(2) capture(8) header_check(2).
inline constexpr size_t kRecordHeaderBytes = 20;
inline constexpr size_t kRecordCrcBytes = 4;
inline constexpr size_t kRecordOverheadBytes = kRecordHeaderBytes + kRecordCrcBytes;  // 24
inline constexpr size_t kMaxPayloadBytes = 65535;
inline constexpr size_t kMaxRecordBytes = kMaxPayloadBytes + kRecordOverheadBytes;  // 65559
// Bytes of the record header covered by the header check (everything before it).
inline constexpr size_t kHeaderCheckedBytes = 18;

// Record flags (bit 0 = least significant). Other bits are reserved (written 0).
inline constexpr uint8_t kFlagDiscontinuity = 0x01;  // the source lost data just before this

// Source id of the logger itself (status, note, clock_sync written by the daemon).
inline constexpr uint16_t kLoggerSource = 0;

inline constexpr std::string_view kSegmentExtension = ".dglog";

// ---- Record types (section 6) ----

enum class RecordType : uint8_t {
  kImuRaw = 1,
  kGnssRaw = 2,
  kGpioEvent = 3,
  kCanFrame = 4,
  kClockSync = 5,
  kStatus = 6,
  kNote = 7,
};

// "imu_raw", "gnss_raw", "gpio_event", "can_frame", "clock_sync", "status", "note";
// "type_<n>" for an unknown type number.
std::string RecordTypeName(RecordType type);
// The type of a name as above (also accepts "type_<n>"); nullopt when unknown.
std::optional<RecordType> RecordTypeFromName(std::string_view name);
// True for the types this version defines (1..7).
bool IsKnownRecordType(RecordType type);

// ---- Run UUID and segment naming (section 3) ----

using RunUuid = std::array<uint8_t, 16>;

// 16 random bytes from getrandom(2) with the RFC 4122 version-4 and variant bits set.
Result<RunUuid> NewRunUuid();
// "xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx", lower case.
std::string FormatUuid(const RunUuid& uuid);
// The segment file name (no directory): "<uuid8>-<index, 6+ digits>.dglog".
std::string SegmentFileName(const RunUuid& uuid, uint32_t segment_index);
// The index of a file name of that form (the directory part is ignored); nullopt otherwise.
std::optional<uint32_t> SegmentIndexFromFileName(std::string_view file_name);

// ---- Segment header (section 4) ----

struct SegmentHeader {
  uint16_t format_version = kFormatVersion;
  uint16_t header_flags = 0;
  uint32_t segment_index = 0;
  RunUuid run_uuid{};
  MonoTime start_mono;
  int64_t start_wall_ns = 0;  // CLOCK_REALTIME ns since 1970-01-01 UTC
  std::string metadata_json;  // one JSON object

  // Bytes the header occupies in the file (records start there).
  size_t encoded_size() const { return kHeaderFixedBytes + metadata_json.size() + kHeaderCrcBytes; }
};

// The header's bytes, CRC included. Fails when the metadata length is outside
// [kMinMetadataBytes, kMaxMetadataBytes].
Result<std::vector<uint8_t>> EncodeSegmentHeader(const SegmentHeader& header);

// Outcome of decoding a header from the first bytes of a file.
struct HeaderDecode {
  enum class Kind { kOk, kNeedMore, kError };
  Kind kind = Kind::kError;
  size_t needed = 0;     // kNeedMore: total bytes needed to go on; kOk: the header's size
  std::string error;     // kError: the reason, without the path ("bad magic", ...)
  SegmentHeader header;  // kOk
};
// Decodes the header at the start of `data` (the file's first bytes). With fewer bytes than
// the header needs returns kNeedMore and how many; never reads past data.
HeaderDecode DecodeSegmentHeader(std::span<const uint8_t> data);

// Parses the metadata of a header as JSON (depth-limited, no exceptions); an error names the
// byte offset of the problem inside the metadata.
Result<nlohmann::json> ParseMetadata(std::string_view metadata_json);

// ---- Record framing helpers (section 5) ----

// Writes one complete record (header, payload, CRC) into out, which must hold
// payload.size() + kRecordOverheadBytes bytes; payload.size() must be <= kMaxPayloadBytes.
// Returns the bytes written. No allocation (the writer's hot path uses it).
size_t EncodeRecord(RecordType type, uint8_t flags, uint16_t source, MonoTime capture,
                    std::span<const uint8_t> payload, uint8_t* out);
// Convenience for tests and tools.
std::vector<uint8_t> EncodeRecord(RecordType type, uint8_t flags, uint16_t source, MonoTime capture,
                                  std::span<const uint8_t> payload);
// The header check of a record header: low 16 bits of CRC-32C of its first 18 bytes.
uint16_t RecordHeaderCheck(const uint8_t* record_header);

// ---- Typed payloads (section 6) ----
// Each: kType; encoded_size(); Encode(out) writes encoded_size() bytes into out (which must
// be that large) and returns the count, or 0 when the value cannot be encoded (too long,
// inconsistent); Encode() returns a vector (empty on failure); Decode(payload) checks the
// layout and returns views into `payload` where the type carries bytes (valid as long as the
// payload is); ToJson() renders as in the spec. Decode errors are one line without the
// location (the caller knows the file and offset).

enum class ImuEncoding : uint8_t { kRegisterWords = 0, kFrameBytes = 1 };

struct ImuRaw {
  static constexpr RecordType kType = RecordType::kImuRaw;
  uint16_t device_id = 0;
  ImuEncoding encoding = ImuEncoding::kRegisterWords;
  // kRegisterWords: 2 bytes per u16 word, little-endian; kFrameBytes: the frame as received.
  std::span<const uint8_t> data;

  size_t word_count() const { return data.size() / 2; }
  uint16_t word(size_t i) const {
    return static_cast<uint16_t>(data[2 * i] | (data[2 * i + 1] << 8));
  }
  size_t encoded_size() const { return 4 + data.size(); }
  size_t Encode(std::span<uint8_t> out) const;
  std::vector<uint8_t> Encode() const;
  static Result<ImuRaw> Decode(std::span<const uint8_t> payload);
  nlohmann::json ToJson() const;
};

struct GnssRaw {
  static constexpr RecordType kType = RecordType::kGnssRaw;
  std::span<const uint8_t> frame;  // one UBX frame, B5 62 ... checksum

  size_t encoded_size() const { return frame.size(); }
  size_t Encode(std::span<uint8_t> out) const;
  std::vector<uint8_t> Encode() const;
  static Result<GnssRaw> Decode(std::span<const uint8_t> payload);
  nlohmann::json ToJson() const;
};

enum class Edge : uint8_t { kRising = 1, kFalling = 2 };

struct GpioEvent {
  static constexpr RecordType kType = RecordType::kGpioEvent;
  static constexpr size_t kSize = 20;
  uint16_t line = 0;
  Edge edge = Edge::kRising;
  MonoTime kernel_time;     // the edge time from the kernel
  uint32_t seqno = 0;       // kernel sequence number (0 = unavailable)
  uint32_t line_seqno = 0;  // kernel per-line sequence number (0 = unavailable)

  size_t encoded_size() const { return kSize; }
  size_t Encode(std::span<uint8_t> out) const;
  std::vector<uint8_t> Encode() const;
  static Result<GpioEvent> Decode(std::span<const uint8_t> payload);
  nlohmann::json ToJson() const;
  bool operator==(const GpioEvent&) const = default;
};

// Linux can_id flag bits and canfd_frame flags (linux/can.h).
inline constexpr uint32_t kCanEffFlag = 0x80000000u;
inline constexpr uint32_t kCanRtrFlag = 0x40000000u;
inline constexpr uint32_t kCanErrFlag = 0x20000000u;
inline constexpr uint32_t kCanEffMask = 0x1FFFFFFFu;
inline constexpr uint32_t kCanSffMask = 0x000007FFu;
inline constexpr uint8_t kCanFdBrs = 0x01;
inline constexpr uint8_t kCanFdEsi = 0x02;
inline constexpr uint8_t kCanFdFdf = 0x04;

enum class RxClock : uint8_t { kNone = 0, kMono = 1, kWall = 2, kHardware = 3 };

struct CanFrame {
  static constexpr RecordType kType = RecordType::kCanFrame;
  static constexpr size_t kFixedSize = 20;
  uint32_t can_id = 0;  // with kCanEffFlag / kCanRtrFlag / kCanErrFlag as in Linux
  uint16_t interface = 0;
  uint8_t dlc = 0;       // DLC code as on the wire (0..15)
  uint8_t fd_flags = 0;  // kCanFdBrs | kCanFdEsi | kCanFdFdf
  RxClock rx_clock = RxClock::kNone;
  int64_t rx_timestamp_ns = 0;    // in rx_clock
  std::span<const uint8_t> data;  // len = data.size(): <= 8, or <= 64 with kCanFdFdf

  bool is_fd() const { return (fd_flags & kCanFdFdf) != 0; }
  uint32_t identifier() const {
    return can_id & ((can_id & kCanEffFlag) ? kCanEffMask : kCanSffMask);
  }
  size_t encoded_size() const { return kFixedSize + data.size(); }
  size_t Encode(std::span<uint8_t> out) const;
  std::vector<uint8_t> Encode() const;
  static Result<CanFrame> Decode(std::span<const uint8_t> payload);
  nlohmann::json ToJson() const;
};

// clock_sync flag bits.
inline constexpr uint32_t kClockHoldover = 1u << 0;
inline constexpr uint32_t kClockPpsLost = 1u << 1;
inline constexpr uint32_t kClockTimeInvalid = 1u << 2;
inline constexpr uint32_t kClockOutlier = 1u << 3;
inline constexpr uint32_t kClockStep = 1u << 4;

struct ClockSync {
  static constexpr RecordType kType = RecordType::kClockSync;
  static constexpr size_t kSize = 44;
  MonoTime pps_mono;        // the PPS edge
  GpsTime gps_second;       // GPS time of that second
  int64_t offset_ns = 0;    // estimated GpsTime - MonoTime at the edge
  double drift_ppb = 0.0;   // logger clock drift, ns per s; positive = logger clock fast
  int64_t residual_ns = 0;  // measured - predicted edge time
  uint32_t flags = 0;       // kClock*

  size_t encoded_size() const { return kSize; }
  size_t Encode(std::span<uint8_t> out) const;
  std::vector<uint8_t> Encode() const;
  static Result<ClockSync> Decode(std::span<const uint8_t> payload);
  nlohmann::json ToJson() const;
  bool operator==(const ClockSync&) const = default;
};

struct SourceCounters {
  static constexpr size_t kSize = 28;
  uint16_t source = 0;
  uint32_t drops = 0;            // lost before the ring (FIFO overrun, missed data-ready, ...)
  uint32_t ring_overflows = 0;   // lost because the writer fell behind
  uint32_t checksum_errors = 0;  // device frames that failed their own checksum
  uint32_t reconnects = 0;
  uint64_t records = 0;  // records captured
  bool operator==(const SourceCounters&) const = default;
};

// Counters are cumulative since the start of the run.
struct StatusRecord {
  static constexpr RecordType kType = RecordType::kStatus;
  static constexpr size_t kFixedSize = 20;
  uint64_t bytes_written = 0;
  uint64_t disk_free_bytes = 0;
  std::vector<SourceCounters> sources;
  std::string extra_json;  // free-form JSON object text, may be empty

  size_t encoded_size() const {
    return kFixedSize + SourceCounters::kSize * sources.size() + extra_json.size();
  }
  size_t Encode(std::span<uint8_t> out) const;
  std::vector<uint8_t> Encode() const;
  static Result<StatusRecord> Decode(std::span<const uint8_t> payload);
  nlohmann::json ToJson() const;
  bool operator==(const StatusRecord&) const = default;
};

struct Note {
  static constexpr RecordType kType = RecordType::kNote;
  std::string_view text;  // UTF-8

  size_t encoded_size() const { return text.size(); }
  size_t Encode(std::span<uint8_t> out) const;
  std::vector<uint8_t> Encode() const;
  static Result<Note> Decode(std::span<const uint8_t> payload);
  nlohmann::json ToJson() const;
};

// JSON of any record's payload: the type's ToJson, or {"payload_hex": ...} for an unknown type.
// A payload that does not decode gives an error naming the type and the reason.
Result<nlohmann::json> PayloadToJson(RecordType type, std::span<const uint8_t> payload);

// True when text is well-formed UTF-8 (no overlongs, no surrogates, <= U+10FFFF); on failure
// *bad_offset (if given) is the offset of the first bad byte.
bool IsValidUtf8(std::string_view text, size_t* bad_offset = nullptr);

}  // namespace dgkit::log
