#include "dgkit/firmware/pipeline.hpp"

#include <sys/statvfs.h>

#include <algorithm>
#include <cstring>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/common/ubx_messages.hpp"

namespace dgkit::firmware {

// The record at a ring's front, as the writer sees it (valid until Pop()).
struct FrontView {
  int64_t capture_ns = 0;
  log::RecordType type{};
  uint8_t flags = 0;
  uint16_t source = 0;
  std::span<const uint8_t> payload;
};

struct Pipeline::Ring : Channel {
  virtual bool Front(FrontView* view) = 0;
  virtual void Pop() = 0;
};

namespace {

template <size_t N>
struct Slot {
  int64_t capture_ns;
  log::RecordType type;
  uint8_t flags;
  uint16_t length;
  uint8_t payload[N];
};

template <size_t N>
class RingOf final : public Pipeline::Ring {
 public:
  RingOf(uint16_t source, size_t slots) : source_(source), ring_(slots) {}

  bool Emit(log::RecordType type, uint8_t flags, MonoTime capture,
            std::span<const uint8_t> payload) override {
    if (payload.size() > N) {
      stats().drops.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    Slot<N>* s = ring_.PrepareSlot();
    if (!s) {
      stats().ring_overflows.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    s->capture_ns = capture.ns;
    s->type = type;
    s->flags = flags;
    s->length = static_cast<uint16_t>(payload.size());
    std::memcpy(s->payload, payload.data(), payload.size());
    ring_.Commit();
    stats().records.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  uint16_t source() const override { return source_; }

  bool Front(FrontView* v) override {
    const Slot<N>* s = ring_.Front();
    if (!s) return false;
    v->capture_ns = s->capture_ns;
    v->type = s->type;
    v->flags = s->flags;
    v->source = source_;
    v->payload = {s->payload, s->length};
    return true;
  }
  void Pop() override { ring_.Pop(); }

 private:
  uint16_t source_;
  SpscRing<Slot<N>> ring_;
};

uint64_t FreeBytes(const std::string& dir) {
  struct statvfs v {};
  if (statvfs(dir.c_str(), &v) != 0) return 0;
  return static_cast<uint64_t>(v.f_bavail) * v.f_frsize;
}

}  // namespace

Result<std::unique_ptr<Pipeline>> Pipeline::Create(PipelineOptions options, hal::Clock* clock) {
  if (!options.writer.start_mono) options.writer.start_mono = clock->Now();
  Result<log::LogWriter> w = log::LogWriter::Open(options.writer);
  if (!w.ok()) return w.status();
  return std::unique_ptr<Pipeline>(new Pipeline(std::move(options), clock, std::move(*w)));
}

Pipeline::Pipeline(PipelineOptions options, hal::Clock* clock, log::LogWriter writer)
    : options_(std::move(options)), clock_(clock), writer_(std::move(writer)) {
  status_.writing = true;
  status_.segment_path = writer_.segment_path();
}

Pipeline::~Pipeline() {
  if (thread_.joinable()) (void)StopAndJoin();
}

Channel* Pipeline::AddChannel(uint16_t source, bool large, size_t ring_slots) {
  if (large) {
    rings_.push_back(std::make_unique<RingOf<kLargePayloadBytes>>(source, ring_slots));
  } else {
    rings_.push_back(std::make_unique<RingOf<kSmallPayloadBytes>>(source, ring_slots));
  }
  written_per_ring_.push_back(0);
  return rings_.back().get();
}

const log::RunUuid& Pipeline::run_uuid() const {
  return writer_.run_uuid();
}

void Pipeline::Start() {
  clock_->AddParticipant();
  thread_ = std::thread([this] {
    WriterLoop();
    clock_->RemoveParticipant();
  });
}

Status Pipeline::StopAndJoin() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  return first_error_;
}

void Pipeline::Note(MonoTime capture, const std::string& text) {
  std::lock_guard<std::mutex> lock(notes_mu_);
  notes_.emplace_back(capture, text);
}

void Pipeline::TakeNotes() {
  std::lock_guard<std::mutex> lock(notes_mu_);
  for (auto& n : notes_) {
    auto at = std::upper_bound(pending_notes_.begin(), pending_notes_.end(), n.first,
                               [](MonoTime t, const auto& e) { return t.ns < e.first.ns; });
    pending_notes_.insert(at, std::move(n));
  }
  notes_.clear();
}

PipelineStatus Pipeline::status() const {
  std::lock_guard<std::mutex> lock(status_mu_);
  return status_;
}

void Pipeline::WriteRecord(log::RecordType type, uint8_t flags, uint16_t source, MonoTime capture,
                           std::span<const uint8_t> payload) {
  // Data records that cannot be written are counted; the logger's own (status, clock_sync,
  // note) are not data.
  const uint64_t data = source != log::kLoggerSource ? 1 : 0;
  if (failed_) {
    dropped_after_stop_ += data;
    return;
  }
  const Status st = writer_.Append(type, flags, source, capture, payload);
  if (!st.ok()) {
    // Full disk, EFBIG, EIO: stop writing, keep the process up, keep counting.
    failed_ = true;
    first_error_ = st;
    dropped_after_stop_ += data;
  }
}

void Pipeline::FeedTimeSync(log::RecordType type, uint16_t source, MonoTime capture,
                            std::span<const uint8_t> payload) {
  if (type == log::RecordType::kGpioEvent && source == options_.pps_source && source != 0) {
    Result<log::GpioEvent> e = log::GpioEvent::Decode(payload);
    if (!e.ok() || e->edge != log::Edge::kRising) return;
    const log::ClockSync cs = time_sync_.OnPps(e->kernel_time);
    WriteRecord(log::RecordType::kClockSync, 0, log::kLoggerSource, capture, cs.Encode());
    return;
  }
  if (type != log::RecordType::kGnssRaw || source != options_.gnss_source || source == 0) return;
  if (payload.size() < ubx::kOverheadBytes) return;
  const uint8_t cls = payload[2], id = payload[3];
  const auto body = payload.subspan(ubx::kHeaderBytes, payload.size() - ubx::kOverheadBytes);
  // The epoch time only: the full decoders of RXM-RAW(X) build vectors, not needed here.
  if (cls == 0x0D && id == 0x01) {  // TIM-TP: the time of the next pulse
    if (auto tp = ubx::DecodeTimTp(body); tp.ok() && (tp->flags & 0x01) == 0) {  // GNSS time base
      time_sync_.OnTimePulseLabel(FromWeekTow(tp->week, int64_t{tp->tow_ms} * 1'000'000), capture);
    }
  } else if (cls == 0x01 && id == 0x20) {  // NAV-TIMEGPS, towValid and weekValid
    if (auto t = ubx::DecodeNavTimeGps(body); t.ok() && (t->valid & 0x03) == 0x03) {
      time_sync_.OnFixTime(FromWeekTow(t->week, int64_t{t->itow_ms} * 1'000'000 + t->ftow_ns),
                           capture);
    }
  } else if (cls == 0x02 && id == 0x10 && body.size() >= 8) {  // RXM-RAW: iTOW I4, week I2
    time_sync_.OnFixTime(FromWeekTow(bytes::LoadLE<int16_t>(body.data() + 4),
                                     int64_t{bytes::LoadLE<int32_t>(body.data())} * 1'000'000),
                         capture);
  } else if (cls == 0x02 && id == 0x15 && body.size() >= 16) {  // RXM-RAWX: rcvTow R8, week U2
    time_sync_.OnFixTime(FromWeekTowSeconds(bytes::LoadLE<uint16_t>(body.data() + 8),
                                            bytes::LoadLE<double>(body.data())),
                         capture);
  }
}

bool Pipeline::WriteOne(int64_t limit_ns) {
  Ring* best = nullptr;
  size_t best_index = 0;
  FrontView best_view, view;
  for (size_t i = 0; i < rings_.size(); ++i) {
    // Ties go to the ring added first: the same order on every run.
    if (rings_[i]->Front(&view) && (!best || view.capture_ns < best_view.capture_ns)) {
      best = rings_[i].get();
      best_index = i;
      best_view = view;
    }
  }
  // A note goes before the records captured after it.
  if (!pending_notes_.empty() && pending_notes_.front().first.ns < limit_ns &&
      (!best || pending_notes_.front().first.ns <= best_view.capture_ns)) {
    log::Note note;
    note.text = pending_notes_.front().second;
    WriteRecord(log::RecordType::kNote, 0, log::kLoggerSource, pending_notes_.front().first,
                note.Encode());
    pending_notes_.pop_front();
    return true;
  }
  if (!best || best_view.capture_ns >= limit_ns) return false;
  ++written_per_ring_[best_index];
  WriteRecord(best_view.type, best_view.flags, best_view.source, MonoTime{best_view.capture_ns},
              best_view.payload);
  FeedTimeSync(best_view.type, best_view.source, MonoTime{best_view.capture_ns}, best_view.payload);
  best->Pop();
  return true;
}

bool Pipeline::AllClosed(MonoTime now) const {
  for (const auto& r : rings_) {
    const int64_t at = r->closed_at_ns();
    // Replay: a channel closed at a time before now has certainly closed on every run.
    if (at == INT64_MAX || (options_.capture_watermark && at >= now.ns)) return false;
  }
  return true;
}

void Pipeline::WriteStatus(MonoTime now) {
  log::StatusRecord s;
  s.bytes_written = writer_.counters().bytes_written;
  s.disk_free_bytes = disk_free_;
  for (size_t i = 0; i < rings_.size(); ++i) {
    const auto& r = rings_[i];
    log::SourceCounters c;
    c.source = r->source();
    const SourceStats& st = r->stats();
    c.records = written_per_ring_[i];  // written, not emitted: deterministic in replay
    c.drops = st.drops.load(std::memory_order_relaxed);
    c.ring_overflows = st.ring_overflows.load(std::memory_order_relaxed);
    c.checksum_errors = st.checksum_errors.load(std::memory_order_relaxed);
    c.reconnects = st.reconnects.load(std::memory_order_relaxed);
    s.sources.push_back(c);
  }
  if (failed_) s.extra_json = nlohmann::json{{"error", first_error_.message()}}.dump();
  WriteRecord(log::RecordType::kStatus, 0, log::kLoggerSource, now, s.Encode());
}

void Pipeline::NoteHangups() {
  if (options_.hup_count == nullptr) return;
  const uint32_t hups = options_.hup_count->load(std::memory_order_acquire);
  for (; hups_seen_ != hups; ++hups_seen_) {
    Note(clock_->Now(),
         "SIGHUP: dglogd does not reload its configuration; restart it "
         "to apply a new one (logging goes on unchanged)");
  }
}

void Pipeline::CheckDisk() {
  if (options_.min_free_bytes == 0 && options_.warn_free_bytes == 0) return;
  const std::string& dir = options_.writer.directory;
  disk_free_ = options_.free_bytes ? options_.free_bytes(dir) : FreeBytes(dir);
  if (options_.warn_free_bytes != 0) {
    if (!disk_warned_ && disk_free_ < options_.warn_free_bytes) {
      disk_warned_ = true;
      Note(clock_->Now(), dir + ": disk nearly full: " + std::to_string(disk_free_ >> 20) +
                              " MiB free, below the " +
                              std::to_string(options_.warn_free_bytes >> 20) +
                              " MiB warning level");
    } else if (disk_warned_ && disk_free_ >= options_.warn_free_bytes) {
      disk_warned_ = false;
      Note(clock_->Now(),
           dir + ": disk space back to " + std::to_string(disk_free_ >> 20) + " MiB free");
    }
  }
  if (options_.min_free_bytes == 0) return;
  if (!failed_ && disk_free_ < options_.min_free_bytes) {
    (void)writer_.Sync();
    failed_ = true;
    first_error_ = Status::Error(options_.writer.directory + ": free disk space " +
                                 std::to_string(disk_free_ >> 20) + " MiB is below the " +
                                 std::to_string(options_.min_free_bytes >> 20) +
                                 " MiB guard: writing stopped");
  }
}

void Pipeline::WriterLoop() {
  NoteHangups();
  CheckDisk();
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_acquire);
    const MonoTime now = clock_->Now();
    const int64_t limit = (options_.capture_watermark && !stopping) ? now.ns : INT64_MAX;
    // Drain what is there (bounded batch so that status and notes keep their cadence).
    TakeNotes();
    int n = 0;
    while (n < 4096 && WriteOne(limit)) ++n;
    if (!have_status_time_ || now - last_status_ >= options_.status_interval_ns) {
      NoteHangups();  // at the status cadence: a SIGHUP is in the log within a second
      CheckDisk();
      WriteStatus(now);
      last_status_ = now;
      have_status_time_ = true;
    }
    if (const auto hold = time_sync_.OnTick(now)) {
      WriteRecord(log::RecordType::kClockSync, 0, log::kLoggerSource, now, hold->Encode());
    }
    if (!failed_) {
      if (Status st = writer_.Tick(now); !st.ok()) {
        failed_ = true;
        first_error_ = st;
      }
    }
    {
      std::lock_guard<std::mutex> lock(status_mu_);
      status_.writing = !failed_;
      status_.error = failed_ ? first_error_.message() : "";
      status_.records_written = writer_.counters().records;
      status_.bytes_written = writer_.counters().bytes_written;
      status_.records_dropped_after_stop = dropped_after_stop_;
      status_.disk_free_bytes = disk_free_;
      status_.pps_locked = time_sync_.locked();
      if (const auto gps = time_sync_.ToGps(now)) status_.clock_offset_ns = gps->ns - now.ns;
      status_.clock_drift_ppb = time_sync_.drift_ppb();
      status_.segment_path = writer_.segment_path();
      status_.heartbeat = now;
    }
    if (n == 0 && (stopping || AllClosed(now))) break;  // producers done, every ring empty
    if (n == 0) clock_->SleepUntil(now + options_.writer_idle_ns);
  }
  TakeNotes();
  while (WriteOne(INT64_MAX)) {
  }
  WriteStatus(clock_->Now());
  if (!failed_) {
    if (Status st = writer_.Close(); !st.ok()) first_error_ = st;
  } else {
    (void)writer_.Close();  // what was written stays valid; the error is already kept
  }
}

}  // namespace dgkit::firmware
