// dglogd's data path (design guide, "Firmware shape"): device threads emit fixed-size records
// into one SPSC ring each (no lock, no allocation), and one writer thread drains the rings in
// capture-time order into the current log segment, writes a status record every second, runs
// the live time sync on the PPS edges and GNSS frames it passes, and guards the disk.
//
// Nothing is lost silently: a full ring counts a ring overflow for its source, a payload too
// large for its slot counts a drop, and a failed or full disk stops writing with the error kept
// for the status socket while the rings go on being drained and counted.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "dgkit/common/error.hpp"
#include "dgkit/common/log_format.hpp"
#include "dgkit/common/log_writer.hpp"
#include "dgkit/firmware/spsc_ring.hpp"
#include "dgkit/firmware/time_sync.hpp"
#include "dgkit/hal/interfaces.hpp"

namespace dgkit::firmware {

inline constexpr size_t kSmallPayloadBytes = 256;   // IMU samples, GPIO edges, CAN frames
inline constexpr size_t kLargePayloadBytes = 8200;  // one UBX frame (payload <= 8192 + 8)

// Per-source counters, written by the device thread (drops, checksum errors, reconnects) and by
// the channel (records, overflows), read by the writer for status records.
struct SourceStats {
  std::atomic<uint64_t> records{0};
  std::atomic<uint32_t> drops{0};
  std::atomic<uint32_t> ring_overflows{0};
  std::atomic<uint32_t> checksum_errors{0};
  std::atomic<uint32_t> reconnects{0};
};

// What a driver emits into. One channel per source; one producing thread per channel.
class Channel {
 public:
  virtual ~Channel() = default;
  // Copies the record into the ring. False when it was lost (ring full, or larger than the
  // channel's slots); the loss is counted.
  virtual bool Emit(log::RecordType type, uint8_t flags, MonoTime capture,
                    std::span<const uint8_t> payload) = 0;
  virtual uint16_t source() const = 0;
  SourceStats& stats() { return stats_; }
  // The producer has ended (its driver returned) at `when`; it emits nothing after this. Once
  // every channel is closed and drained, the writer closes the log by itself (end of a replay).
  void Close(MonoTime when) { closed_at_ns_.store(when.ns, std::memory_order_release); }
  int64_t closed_at_ns() const { return closed_at_ns_.load(std::memory_order_acquire); }

 private:
  SourceStats stats_;
  std::atomic<int64_t> closed_at_ns_{INT64_MAX};
};

struct PipelineOptions {
  log::WriterOptions writer;
  int64_t status_interval_ns = 1'000'000'000;
  // How long the writer sleeps when every ring is empty. Real time: short, for latency.
  // Replay: long, so that virtual time moves in few steps (the rings hold that long).
  int64_t writer_idle_ns = 2'000'000;
  uint64_t min_free_bytes = 200ull << 20;  // stop writing below this (0: never check)
  // Below this (and above min_free_bytes) a note says the disk is nearly full, once per fall
  // below it; writing goes on (0: no warning).
  uint64_t warn_free_bytes = 1ull << 30;
  // The free bytes of the log directory; empty: statvfs. Replay fault injection replaces it.
  std::function<uint64_t(const std::string& dir)> free_bytes;
  // Incremented by the daemon's signal thread on SIGHUP; the writer writes a note for each
  // (dglogd does not reload its configuration: docs/dglogd.md, "Signals"). Null: none.
  const std::atomic<uint32_t>* hup_count = nullptr;
  // Sources whose records feed the live time sync (0 = none).
  uint16_t pps_source = 0;
  uint16_t gnss_source = 0;
  // Replay on a virtual clock: write only records captured strictly before the writer's current
  // time (every producer has emitted those, since virtual time stands still while one runs), so
  // that a replay gives the same record stream on every run and machine. Real time: off.
  bool capture_watermark = false;
};

// What the status socket shows.
struct PipelineStatus {
  bool writing = false;
  std::string error;  // why writing stopped, empty while fine
  uint64_t records_written = 0;
  uint64_t bytes_written = 0;
  uint64_t records_dropped_after_stop = 0;
  uint64_t disk_free_bytes = 0;
  bool pps_locked = false;
  int64_t clock_offset_ns = 0;
  double clock_drift_ppb = 0;
  std::string segment_path;
  MonoTime heartbeat;  // the clock's time at the writer loop's last pass (the watchdog's sign)
};

class Pipeline {
 public:
  static Result<std::unique_ptr<Pipeline>> Create(PipelineOptions options, hal::Clock* clock);
  ~Pipeline();

  // Before Start(): one channel per source. `large` slots for UBX frames.
  Channel* AddChannel(uint16_t source, bool large, size_t ring_slots);
  // Starts the writer thread (a participant of the clock).
  void Start();
  // Producers are done (or asked to stop): drain every ring, write a last status record, close
  // the segment (flush + fdatasync), join the writer. Returns the first writer error, if any.
  Status StopAndJoin();
  // A note record captured at `capture`, written by the writer thread among the other records
  // (thread-safe, not for hot paths).
  void Note(MonoTime capture, const std::string& text);

  PipelineStatus status() const;
  const log::RunUuid& run_uuid() const;
  std::string run_directory() const { return options_.writer.directory; }

 private:
  Pipeline(PipelineOptions options, hal::Clock* clock, log::LogWriter writer);
  void WriterLoop();
  // The oldest front record of all rings captured before `limit_ns`; false when there is none.
  bool WriteOne(int64_t limit_ns);
  void TakeNotes();
  bool AllClosed(MonoTime now) const;  // moves queued notes into pending_notes_, in capture order
 public:
  struct Ring;  // a channel with its ring (pipeline.cpp)

 private:
  void WriteRecord(log::RecordType type, uint8_t flags, uint16_t source, MonoTime capture,
                   std::span<const uint8_t> payload);
  void WriteStatus(MonoTime now);
  void FeedTimeSync(log::RecordType type, uint16_t source, MonoTime capture,
                    std::span<const uint8_t> payload);
  void CheckDisk();
  void NoteHangups();  // a note per SIGHUP counted in options_.hup_count since the last call

  PipelineOptions options_;
  hal::Clock* clock_;
  log::LogWriter writer_;
  std::vector<std::unique_ptr<Ring>> rings_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool failed_ = false;
  Status first_error_;
  LiveTimeSync time_sync_;
  MonoTime last_status_;
  bool have_status_time_ = false;
  uint64_t dropped_after_stop_ = 0;
  uint64_t disk_free_ = 0;
  bool disk_warned_ = false;
  uint32_t hups_seen_ = 0;
  mutable std::mutex status_mu_;
  PipelineStatus status_;
  std::mutex notes_mu_;
  std::vector<std::pair<MonoTime, std::string>> notes_;         // queued by Note()
  std::deque<std::pair<MonoTime, std::string>> pending_notes_;  // the writer's, sorted
  std::vector<uint64_t> written_per_ring_;  // records written, per ring (the status records)
};

}  // namespace dgkit::firmware
