// Reading dgkit logs (docs/log-format.md, section 8): one segment (file or memory buffer), or a
// whole run given as directories and/or segment files, streamed record by record in order.
//
// Offers:
//   - Record: a view of one verified record (type, flags, source, capture time, payload,
//     segment index, byte offset). The payload span is valid until the next Next() call.
//   - SegmentReader: checks the header, verifies every record CRC, resynchronizes after damage
//     (reporting each damaged range [begin, end) with path and reason) and stops cleanly at a
//     torn tail (reported separately). Memory is bounded (a fixed window plus the metadata),
//     whatever the input.
//   - LogReader: the segments of one run (same run UUID) ordered by segment index as one
//     stream; missing segment indices are reported.
// Opening errors are one line "<path>: <reason>".
//
// Typical use (what `dgkit dump` needs):
//   auto reader = LogReader::Open({"/data/run1"});
//   if (!reader.ok()) { std::cerr << reader.message() << "\n"; return 1; }
//   Record r;
//   while (reader->Next(&r)) {
//     auto json = PayloadToJson(r.type, r.payload);   // log_format.hpp
//     ...                                             // r.segment_index, r.offset locate it
//   }
//   for (const Damage& d : reader->damage()) ...      // path, [begin, end), reason
//   for (const TornTail& t : reader->torn_tails()) ...
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dgkit/common/error.hpp"
#include "dgkit/common/log_format.hpp"
#include "dgkit/common/time.hpp"

namespace dgkit::log {

struct Record {
  RecordType type{};
  uint8_t flags = 0;
  uint16_t source = 0;
  MonoTime capture;
  std::span<const uint8_t> payload;  // valid until the next Next()
  uint32_t segment_index = 0;
  uint64_t offset = 0;  // file offset of the record's first byte (its sync word)
  // Bytes of the whole record in the file (payload + 24).
  uint64_t size() const { return payload.size() + kRecordOverheadBytes; }
};

// A damaged byte range [begin, end) of one file.
struct Damage {
  std::string path;
  uint64_t begin = 0;
  uint64_t end = 0;
  std::string reason;  // of the first failure in the range: "bad sync", "record CRC mismatch", ...
};

// A segment that ends inside a record (normal after a crash or power cut).
struct TornTail {
  std::string path;
  uint64_t offset = 0;  // where the incomplete record starts
  uint64_t bytes = 0;   // how many of its bytes are present
};

struct ReaderOptions {
  // When the header is damaged (CRC mismatch, bad version, bad metadata length) but the magic is
  // there, read the records anyway: header() then has header_valid() == false and the bytes
  // before the first good record are reported as damage.
  bool salvage_damaged_header = false;
};

class SegmentReader {
 public:
  // Opens a segment file. Errors: missing/unreadable file, empty file, truncated header, bad
  // magic, unsupported version, bad metadata length, header CRC mismatch.
  static Result<SegmentReader> Open(const std::string& path, const ReaderOptions& options = {});
  // Reads from memory; `data` must outlive the reader. `name` is used as the path in messages.
  static Result<SegmentReader> FromBuffer(std::span<const uint8_t> data,
                                          std::string name = "<memory>",
                                          const ReaderOptions& options = {});

  SegmentReader(SegmentReader&&) noexcept;
  SegmentReader& operator=(SegmentReader&&) noexcept;
  ~SegmentReader();

  const std::string& path() const;
  const SegmentHeader& header() const;
  // False only for a salvaged segment whose header was damaged.
  bool header_valid() const;

  // The next valid record, or false at the end of the segment (clean end, torn tail or end of
  // damage). A read error of the file (EIO) ends the segment and is reported by read_error().
  bool Next(Record* record);

  // Damaged ranges found so far, in file order, disjoint.
  const std::vector<Damage>& damage() const;
  // Set once Next() has returned false at an incomplete last record.
  const std::optional<TornTail>& torn_tail() const;
  std::optional<uint64_t> torn_tail_offset() const;
  // A failed read(2) of the file (not set for damage or torn tails).
  const std::optional<std::string>& read_error() const;
  // Bytes of the segment consumed so far (== file size once Next() returned false).
  uint64_t position() const;

 private:
  struct Impl;
  explicit SegmentReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// What LogReader::Open found for one segment file.
struct SegmentInfo {
  std::string path;
  uint32_t segment_index = 0;
  bool header_valid = true;
};

class LogReader {
 public:
  // Each path is a run directory (all its *.dglog files) or a segment file. All segments must
  // share one run UUID and have distinct indices. Errors: as SegmentReader::Open, plus
  // "<dir>: no .dglog segments", mixed runs, duplicate indices.
  static Result<LogReader> Open(const std::vector<std::string>& paths,
                                const ReaderOptions& options = {});

  LogReader(LogReader&&) noexcept;
  LogReader& operator=(LogReader&&) noexcept;
  ~LogReader();

  // The first segment's header (lowest index): run UUID, metadata, start times.
  const SegmentHeader& header() const;
  // The segments in reading order.
  const std::vector<SegmentInfo>& segments() const;
  // Segment indices absent between the lowest and the highest present.
  const std::vector<uint32_t>& missing_segments() const;

  // The next record of the run, or false at the end of the last segment. Fails over segment
  // opening errors only through read_errors() (a segment that vanished or became unreadable).
  bool Next(Record* record);

  // Collected from each segment when it is finished (all of them once Next() returned false).
  const std::vector<Damage>& damage() const;
  const std::vector<TornTail>& torn_tails() const;
  const std::vector<std::string>& read_errors() const;

 private:
  struct Impl;
  explicit LogReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgkit::log
