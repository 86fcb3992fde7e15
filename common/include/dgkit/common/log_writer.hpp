// Writing dgkit logs (docs/log-format.md, section 7): buffered, append-only segment files of one
// run, with a sync policy on capture time, rotation by size and by time, and a failed state on
// any I/O error that leaves the files written so far valid.
//
// Offers LogWriter with a hot-path Append (no allocation, no system call unless the buffer is
// full or a sync is due), Tick (periodic sync when idle), Sync, Close and counters().
// Not thread-safe: one writer thread owns it (the daemon's design).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "dgkit/common/error.hpp"
#include "dgkit/common/log_format.hpp"
#include "dgkit/common/time.hpp"

namespace dgkit::log {

struct WriterOptions {
  std::string directory;             // the run directory; created (one level) if missing
  std::string metadata_json = "{}";  // one JSON object, <= 1 MiB, repeated in every segment
  std::optional<RunUuid> run_uuid;   // default: NewRunUuid()
  uint32_t first_segment_index = 0;
  // Start MonoTime of the first segment; default: CLOCK_MONOTONIC when Open is called.
  std::optional<MonoTime> start_mono;
  size_t buffer_bytes = 1u << 20;  // at least kMinBufferBytes
  uint64_t max_segment_bytes = 256ull << 20;
  int64_t max_segment_duration_ns = 0;     // 0 = no rotation by time
  int64_t sync_interval_ns = 200'000'000;  // of capture time (see Tick)
  bool sync = true;  // false: never fdatasync (replay, benchmarks of the CPU path)
};

struct WriterCounters {
  uint64_t records = 0;        // appended
  uint64_t payload_bytes = 0;  // appended payload bytes
  uint64_t bytes_written = 0;  // bytes handed to write(2) successfully, headers included
  uint64_t segments = 0;       // segment files created
  uint64_t syncs = 0;          // fdatasync calls that succeeded
  uint64_t writes = 0;         // write(2) calls
};

class LogWriter {
 public:
  static constexpr size_t kMinBufferBytes = 128u << 10;

  // Creates the run directory if needed and the first segment (header written and synced).
  static Result<LogWriter> Open(WriterOptions options);

  LogWriter(LogWriter&&) noexcept;
  LogWriter& operator=(LogWriter&&) noexcept;
  // Closes (flush + sync) if still open; errors are lost then: call Close() to see them.
  ~LogWriter();

  // Appends one record. May write the buffer (when full), sync (when due) or rotate (when the
  // segment is full or old enough). payload.size() must be <= kMaxPayloadBytes.
  Status Append(RecordType type, uint8_t flags, uint16_t source, MonoTime capture,
                std::span<const uint8_t> payload);
  // Syncs if now >= last sync + sync_interval and something is unsynced. Call it when idle.
  Status Tick(MonoTime now);
  // Writes the buffer to the file (no fdatasync).
  Status Flush();
  // Writes the buffer and fdatasyncs the segment.
  Status Sync();
  // Flush, sync and close the segment; the writer is then closed (Append fails).
  Status Close();

  bool failed() const;
  // The error that failed the writer (ok when not failed).
  const Status& error() const;
  const WriterCounters& counters() const;
  const RunUuid& run_uuid() const;
  uint32_t segment_index() const;           // of the current segment
  const std::string& segment_path() const;  // of the current segment
  uint64_t segment_bytes() const;           // of the current segment, buffered bytes included

 private:
  struct Impl;
  explicit LogWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgkit::log
