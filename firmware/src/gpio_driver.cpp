#include "dgkit/firmware/gpio_driver.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <cstring>

namespace dgkit::firmware {
namespace {

constexpr int64_t kNoteEveryNs = kNsPerSecond;

const char* EdgeSelectName(EdgeSelect e) {
  switch (e) {
    case EdgeSelect::kRising:
      return "rising";
    case EdgeSelect::kFalling:
      return "falling";
    case EdgeSelect::kBoth:
      return "both";
  }
  return "?";
}

// Rare-event notes, the first at once and then at most one a second with what accumulated
// (a sustained fault must not flood the log with notes).
class NoteLimiter {
 public:
  // Counts one occurrence; true when a note is due now (then call Take()).
  bool Count(MonoTime now, uint64_t amount) {
    pending_ += amount;
    ++events_;
    if (have_last_ && now - last_ < kNoteEveryNs) return false;
    have_last_ = true;
    last_ = now;
    return true;
  }
  bool pending() const { return events_ > 0; }
  // (occurrences, amount) since the last note.
  std::pair<uint64_t, uint64_t> Take() {
    const std::pair<uint64_t, uint64_t> r{events_, pending_};
    events_ = pending_ = 0;
    return r;
  }

 private:
  bool have_last_ = false;
  MonoTime last_;
  uint64_t events_ = 0, pending_ = 0;
};

}  // namespace

const char* GpioRoleName(GpioRole role) {
  switch (role) {
    case GpioRole::kPps:
      return "pps";
    case GpioRole::kTrigger:
      return "trigger";
    case GpioRole::kHotshoe:
      return "hotshoe";
    case GpioRole::kOther:
      return "other";
  }
  return "other";
}

Status SetRealtimePriority(int priority) {
  if (priority == 0) return Status::Ok();
  if (priority < sched_get_priority_min(SCHED_FIFO) ||
      priority > sched_get_priority_max(SCHED_FIFO)) {
    return Status::Error("realtime priority " + std::to_string(priority) + " outside 1..99");
  }
  sched_param param{};
  param.sched_priority = priority;
  if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); rc != 0) {
    return Status::Error("SCHED_FIFO priority " + std::to_string(priority) + ": " +
                         std::strerror(rc) + " (LimitRTPRIO= in the unit)");
  }
  return Status::Ok();
}

// ---- GpioInputDriver ----

GpioInputDriverOptions GpioInputOptionsFromConfig(const GpioConfig& c, uint16_t line_id) {
  GpioInputDriverOptions o;
  o.name = c.name;
  o.role = c.role;
  o.source = c.source;
  o.line_id = line_id;
  o.chip = c.chip;
  o.line_offset = c.line;
  o.edge = c.edge;
  o.active_low = c.active_low;
  return o;
}

GpioInputDriver::GpioInputDriver(GpioInputDriverOptions options, hal::EdgeEvents* events)
    : options_(std::move(options)), events_(events) {}

Status GpioInputDriver::Configure(hal::Clock*) {
  if (!events_) return Status::Error(options_.name + ": no GPIO line");
  if (options_.wait_timeout_ns <= 0) {
    return Status::Error(options_.name + ": wait timeout must be positive");
  }
  return Status::Ok();
}

nlohmann::json GpioInputDriver::Metadata() const {
  return {{"source", options_.source},
          {"type", "gpio_event"},
          {"name", options_.name},
          {"model", "gpio-input"},
          {"role", GpioRoleName(options_.role)},
          {"device", events_ ? events_->name() : ""},
          {"chip", options_.chip},
          {"line_offset", options_.line_offset},
          {"line_id", options_.line_id},
          {"edge", EdgeSelectName(options_.edge)},
          {"active_low", options_.active_low},
          {"line_seqno", options_.kernel_sequence ? "kernel" : "reader"},
          {"kernel_queue_depth", options_.kernel_queue_depth},
          {"realtime_priority", options_.realtime_priority}};
}

void GpioInputDriver::Run(DriverContext& ctx) {
  // Larger than the kernel FIFO, so one wait takes everything queued.
  std::array<hal::EdgeEvent, 64> events;
  std::array<uint8_t, log::GpioEvent::kSize> payload{};
  SourceStats& stats = ctx.out->stats();
  uint64_t last_seq = 0;  // sequences start at 1 (kernel line_seqno, the reader's count)
  bool discontinuity = false;
  NoteLimiter gap_notes, full_notes;
  const std::string& nm = options_.name;
  if (Status st = SetRealtimePriority(options_.realtime_priority); !st.ok()) {
    ctx.note(ctx.clock->Now(), nm + ": running without realtime priority: " + st.message());
  }
  while (!ctx.stopping()) {
    Result<size_t> n = events_->Wait(events, options_.wait_timeout_ns);
    if (!n.ok()) {
      // A failed GPIO read is not cured by waiting: note it and give this line up.
      ++counters_.wait_errors;
      ctx.note(ctx.clock->Now(),
               nm + ": GPIO line failed, no more edges logged: " + n.status().message());
      break;
    }
    if (*n == 0) {
      if (events_->exhausted()) break;  // replay: the simulated line has ended
      continue;
    }
    ++counters_.batches;
    counters_.max_batch = std::max<uint64_t>(counters_.max_batch, *n);
    for (size_t i = 0; i < *n; ++i) {
      const hal::EdgeEvent& e = events[i];
      if (e.sequence != 0) {
        if (e.sequence != last_seq + 1) {
          ++counters_.seq_gaps;
          discontinuity = true;
          // Missing edges where the count went forward; a step back is a restart (reopen).
          const uint64_t missing = e.sequence > last_seq ? e.sequence - last_seq - 1 : 0;
          counters_.lost += missing;
          stats.drops.fetch_add(static_cast<uint32_t>(missing), std::memory_order_relaxed);
          if (gap_notes.Count(e.kernel_time, missing)) {
            const auto [times, edges] = gap_notes.Take();
            ctx.note(e.kernel_time, nm + ": edge sequence gap (" + std::to_string(times) +
                                        " gaps, " + std::to_string(edges) +
                                        " edges missing), last " + std::to_string(last_seq) +
                                        " then " + std::to_string(e.sequence));
          }
        }
        last_seq = e.sequence;
      }
      log::GpioEvent rec;
      rec.line = e.line;
      rec.edge = e.edge;
      rec.kernel_time = e.kernel_time;
      rec.seqno = 0;  // the uAPI v2 chip-wide number: no backend provides it
      rec.line_seqno = static_cast<uint32_t>(e.sequence);
      rec.Encode(payload);
      ctx.out->Emit(log::RecordType::kGpioEvent, discontinuity ? log::kFlagDiscontinuity : 0,
                    e.kernel_time, payload);
      discontinuity = false;
      ++counters_.edges;
    }
    // uAPI v1: a full FIFO drops the newest edges without a trace. The ones read are intact;
    // the loss, if any, lies between the last of them and the next edge read.
    if (!options_.kernel_sequence && options_.kernel_queue_depth > 0 &&
        *n >= options_.kernel_queue_depth) {
      ++counters_.queue_full;
      discontinuity = true;
      const MonoTime t = events[*n - 1].kernel_time;
      if (full_notes.Count(t, 1)) {
        const auto [times, unused] = full_notes.Take();
        (void)unused;
        ctx.note(t, nm + ": kernel event queue found full (" +
                        std::to_string(options_.kernel_queue_depth) + " events, " +
                        std::to_string(times) +
                        " times since the last note): edges after these may be lost "
                        "(uAPI v1 does not say how many)");
      }
    }
    if (events_->exhausted()) break;
  }
  const MonoTime now = ctx.clock->Now();
  if (gap_notes.pending()) {
    const auto [times, edges] = gap_notes.Take();
    ctx.note(now, nm + ": edge sequence gaps not yet noted: " + std::to_string(times) + " gaps, " +
                      std::to_string(edges) + " edges missing");
  }
  if (full_notes.pending()) {
    ctx.note(now, nm + ": kernel event queue found full " +
                      std::to_string(full_notes.Take().first) + " more times since the last note");
  }
}

// ---- TriggerOutputDriver ----

TriggerOutputDriverOptions TriggerOutputOptionsFromConfig(const TriggerOutputConfig& c,
                                                          uint16_t line_id) {
  TriggerOutputDriverOptions o;
  o.source = c.source;
  o.line_id = line_id;
  o.chip = c.chip;
  o.line_offset = c.line;
  o.interval_ns = c.interval_ms * 1'000'000;
  o.pulse_ns = c.pulse_ms * 1'000'000;
  o.start_delay_ns = o.interval_ns;
  return o;
}

TriggerOutputDriver::TriggerOutputDriver(TriggerOutputDriverOptions options,
                                         hal::GpioOutput* output)
    : options_(std::move(options)), output_(output) {}

Status TriggerOutputDriver::Configure(hal::Clock*) {
  const std::string& nm = options_.name;
  if (!output_) return Status::Error(nm + ": no GPIO output line");
  if (options_.interval_ns <= 0 || options_.pulse_ns <= 0 ||
      options_.pulse_ns >= options_.interval_ns) {
    return Status::Error(nm + ": need 0 < pulse (" + std::to_string(options_.pulse_ns) +
                         " ns) < interval (" + std::to_string(options_.interval_ns) + " ns)");
  }
  if (options_.start_delay_ns < 0 || options_.stop_poll_ns <= 0) {
    return Status::Error(nm + ": start delay must be >= 0 and stop poll > 0");
  }
  if (Status st = output_->Set(false); !st.ok()) {
    return Status::Error(nm + ": drive " + output_->name() + " inactive: " + st.message());
  }
  return Status::Ok();
}

nlohmann::json TriggerOutputDriver::Metadata() const {
  return {{"source", options_.source},     {"type", "gpio_event"},
          {"name", options_.name},         {"model", "trigger-output"},
          {"role", "trigger_output"},      {"device", output_ ? output_->name() : ""},
          {"chip", options_.chip},         {"line_offset", options_.line_offset},
          {"line_id", options_.line_id},   {"interval_ns", options_.interval_ns},
          {"pulse_ns", options_.pulse_ns}, {"late_threshold_ns", options_.late_threshold_ns},
          {"line_seqno", "pulse"},         {"realtime_priority", options_.realtime_priority}};
}

void TriggerOutputDriver::Run(DriverContext& ctx) {
  hal::Clock* clock = ctx.clock;
  SourceStats& stats = ctx.out->stats();
  std::array<uint8_t, log::GpioEvent::kSize> payload{};
  NoteLimiter late_notes, skip_notes, error_notes;
  const std::string& nm = options_.name;
  bool discontinuity = false;
  if (Status st = SetRealtimePriority(options_.realtime_priority); !st.ok()) {
    ctx.note(clock->Now(), nm + ": running without realtime priority: " + st.message());
  }

  // Sleeps until t, in pieces, so that a stop request is seen within stop_poll_ns. False when
  // asked to stop first.
  auto sleep_until = [&](MonoTime t) {
    while (!ctx.stopping()) {
      const MonoTime now = clock->Now();
      if (now >= t) return true;
      clock->SleepUntil(std::min(t, now + options_.stop_poll_ns));
    }
    return false;
  };
  // Sets the line and logs the edge at the midpoint of the clock reads around the call.
  auto set = [&](bool high, uint64_t pulse_index, MonoTime* at) {
    const MonoTime before = clock->Now();
    const Status st = output_->Set(high);
    const MonoTime after = clock->Now();
    *at = before + (after - before) / 2;
    if (!st.ok()) {
      ++counters_.set_errors;
      if (error_notes.Count(after, 1)) {
        ctx.note(after, nm + ": " + st.message() + " (" + std::to_string(error_notes.Take().first) +
                            " failures since the last note)");
      }
      return false;
    }
    log::GpioEvent rec;
    rec.line = options_.line_id;
    rec.edge = high ? log::Edge::kRising : log::Edge::kFalling;
    rec.kernel_time = *at;
    rec.line_seqno = static_cast<uint32_t>(pulse_index);
    rec.Encode(payload);
    ctx.out->Emit(log::RecordType::kGpioEvent, discontinuity ? log::kFlagDiscontinuity : 0, *at,
                  payload);
    discontinuity = false;
    return true;
  };

  const MonoTime first = clock->Now() + options_.start_delay_ns;
  uint64_t slot = 0;  // the index of the next pulse in the schedule
  bool high = false;
  while (!ctx.stopping()) {
    if (options_.max_pulses != 0 && slot >= options_.max_pulses) break;
    MonoTime due = first + static_cast<int64_t>(slot) * options_.interval_ns;
    if (due >= options_.end) break;
    if (!sleep_until(due)) break;
    // Slots that went by entirely (the thread was held up for more than an interval) are not
    // fired late in a burst: they are skipped, counted as drops and flagged.
    const MonoTime now = clock->Now();
    if (now - due >= options_.interval_ns) {
      const uint64_t skip = static_cast<uint64_t>((now - due) / options_.interval_ns);
      counters_.skipped += skip;
      stats.drops.fetch_add(static_cast<uint32_t>(skip), std::memory_order_relaxed);
      discontinuity = true;
      if (skip_notes.Count(now, skip)) {
        const auto [times, pulses] = skip_notes.Take();
        ctx.note(now, nm + ": " + std::to_string(pulses) + " trigger pulses skipped (" +
                          std::to_string(times) + " times since the last note), the thread was " +
                          std::to_string((now - due) / 1000) + " us late");
      }
      slot += skip;
      if (options_.max_pulses != 0 && slot >= options_.max_pulses) break;
      due = first + static_cast<int64_t>(slot) * options_.interval_ns;
      if (due >= options_.end) break;
      continue;
    }
    MonoTime rise;
    const bool fired = set(true, slot + 1, &rise);
    high = true;
    if (fired) {
      ++counters_.pulses;
      const int64_t late_ns = rise - due;
      counters_.max_late_ns = std::max(counters_.max_late_ns, late_ns);
      if (late_ns > options_.late_threshold_ns) {
        ++counters_.late;
        if (late_notes.Count(rise, 1)) {
          ctx.note(rise, nm + ": trigger pulse " + std::to_string(slot + 1) + " started " +
                             std::to_string(late_ns / 1000) + " us late (" +
                             std::to_string(late_notes.Take().first) +
                             " late pulses since the last note)");
        }
      }
    } else {
      stats.drops.fetch_add(1, std::memory_order_relaxed);
      discontinuity = true;
    }
    // The pulse keeps its width even when it started late; a stop ends it at once.
    sleep_until(rise + options_.pulse_ns);
    MonoTime fall;
    if (set(false, slot + 1, &fall) || !fired) high = false;
    ++slot;
  }
  if (high) {
    MonoTime fall;
    set(false, slot + 1, &fall);
  }
  const MonoTime now = clock->Now();
  if (late_notes.pending()) {
    ctx.note(now, nm + ": " + std::to_string(late_notes.Take().first) +
                      " late trigger pulses since the last note");
  }
  if (skip_notes.pending()) {
    const auto [times, pulses] = skip_notes.Take();
    ctx.note(now, nm + ": " + std::to_string(pulses) + " trigger pulses skipped (" +
                      std::to_string(times) + " times) since the last note");
  }
  if (error_notes.pending()) {
    ctx.note(now, nm + ": " + std::to_string(error_notes.Take().first) +
                      " failed line sets since the last note");
  }
}

// ---- CanDriver ----

CanDriverOptions CanOptionsFromConfig(const CanConfig& c) {
  CanDriverOptions o;
  o.source = c.source;
  o.interface = c.interface;
  return o;
}

uint8_t CanDlcFromLength(uint8_t len) {
  static constexpr uint8_t kFdLengths[] = {12, 16, 20, 24, 32, 48, 64};
  if (len <= 8) return len;
  for (uint8_t i = 0; i < sizeof kFdLengths; ++i) {
    if (len <= kFdLengths[i]) return static_cast<uint8_t>(9 + i);
  }
  return 15;
}

CanDriver::CanDriver(CanDriverOptions options, hal::CanBus* bus, std::function<bool()> exhausted)
    : options_(std::move(options)), bus_(bus), exhausted_(std::move(exhausted)) {}

Status CanDriver::Configure(hal::Clock*) {
  if (!bus_) return Status::Error(options_.name + ": no CAN interface");
  if (options_.read_timeout_ns <= 0 || options_.error_backoff_ns <= 0) {
    return Status::Error(options_.name + ": read timeout and error backoff must be positive");
  }
  return Status::Ok();
}

nlohmann::json CanDriver::Metadata() const {
  return {{"source", options_.source},
          {"type", "can_frame"},
          {"name", options_.name},
          {"model", "socketcan"},
          {"device", bus_ ? bus_->name() : ""},
          {"interface", options_.interface},
          {"interface_index", options_.interface_index},
          {"rx_clock", "mono"}};
}

void CanDriver::Run(DriverContext& ctx) {
  hal::CanFrame frame;
  std::array<uint8_t, log::CanFrame::kFixedSize + 64> payload{};
  SourceStats& stats = ctx.out->stats();
  NoteLimiter error_notes, invalid_notes, queue_notes;
  bool discontinuity = false, failing = false;
  uint32_t queue_drops_seen = 0;  // the kernel's cumulative count at the last frame
  const std::string& nm = options_.name;
  while (!ctx.stopping()) {
    Result<bool> got = bus_->Read(&frame, options_.read_timeout_ns);
    if (!got.ok()) {
      // Interface down or bus-off: keep trying; frames meanwhile are lost (the kernel does not
      // say how many), so the next one is flagged.
      ++counters_.read_errors;
      discontinuity = true;
      const MonoTime now = ctx.clock->Now();
      if (error_notes.Count(now, 1)) {
        ctx.note(now, nm + ": read failed (" + std::to_string(error_notes.Take().first) +
                          " failures since the last note), retrying: " + got.message());
      }
      failing = true;
      ctx.clock->SleepUntil(now + options_.error_backoff_ns);
      continue;
    }
    if (!*got) {
      if (exhausted_ ? exhausted_() : bus_->exhausted()) break;
      continue;
    }
    if (failing) {
      ctx.note(frame.receive_time, nm + ": receiving again");
      failing = false;
    }
    if (frame.queue_drops != queue_drops_seen) {
      // Lost in the kernel before this frame (the reader fell behind the bus).
      const uint32_t lost = frame.queue_drops - queue_drops_seen;  // modulo 2^32
      queue_drops_seen = frame.queue_drops;
      counters_.queue_drops += lost;
      stats.drops.fetch_add(lost, std::memory_order_relaxed);
      discontinuity = true;
      if (queue_notes.Count(frame.receive_time, lost)) {
        const auto [events, frames] = queue_notes.Take();
        ctx.note(frame.receive_time, nm + ": " + std::to_string(frames) +
                                         " frames dropped by the kernel's receive queue (" +
                                         std::to_string(events) + " times since the last note)");
      }
    }
    const bool fd = (frame.flags & 1) != 0;
    log::CanFrame rec;
    rec.can_id = frame.id;
    rec.interface = options_.interface_index;
    rec.dlc = CanDlcFromLength(frame.len);
    rec.fd_flags = fd ? log::kCanFdFdf : 0;
    rec.rx_clock = log::RxClock::kMono;
    rec.rx_timestamp_ns = frame.receive_time.ns;
    rec.data = {frame.data, std::min<size_t>(frame.len, sizeof frame.data)};
    const size_t len = rec.Encode(payload);
    if (len == 0) {
      ++counters_.invalid;
      stats.drops.fetch_add(1, std::memory_order_relaxed);
      discontinuity = true;
      if (invalid_notes.Count(frame.receive_time, 1)) {
        ctx.note(frame.receive_time, nm + ": frame id " + std::to_string(frame.id) + " with " +
                                         std::to_string(frame.len) + " data bytes (" +
                                         (fd ? "FD" : "classic") + ") cannot be logged (" +
                                         std::to_string(invalid_notes.Take().first) +
                                         " since the last note)");
      }
      continue;
    }
    ctx.out->Emit(log::RecordType::kCanFrame, discontinuity ? log::kFlagDiscontinuity : 0,
                  frame.receive_time, {payload.data(), len});
    discontinuity = false;
    ++counters_.frames;
  }
}

}  // namespace dgkit::firmware
