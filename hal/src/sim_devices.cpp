#include <algorithm>

#include "dgkit/hal/sim.hpp"

namespace dgkit::hal {

// ---- SimEdgeEvents ----

SimEdgeEvents::SimEdgeEvents(VirtualClock* clock, std::vector<EdgeEvent> events, std::string name)
    : clock_(clock), events_(std::move(events)), name_(std::move(name)) {}

Result<size_t> SimEdgeEvents::Wait(std::span<EdgeEvent> out, int64_t timeout_ns) {
  MonoTime wake = clock_->Now() + timeout_ns;
  if (next_ < events_.size()) wake = std::min(wake, events_[next_].kernel_time);
  clock_->SleepUntil(wake);
  const MonoTime now = clock_->Now();
  size_t n = 0;
  while (next_ < events_.size() && n < out.size() && events_[next_].kernel_time <= now) {
    out[n++] = events_[next_++];
  }
  return n;
}

// ---- SimByteStream ----

SimByteStream::SimByteStream(VirtualClock* clock, std::vector<Chunk> chunks, std::string name)
    : clock_(clock), name_(std::move(name)) {
  for (Chunk& c : chunks) pending_.emplace(c.arrival.ns, std::move(c.bytes));
}

void SimByteStream::Inject(MonoTime arrival, std::vector<uint8_t> bytes) {
  pending_.emplace(arrival.ns, std::move(bytes));
}

void SimByteStream::Unplug(MonoTime from, MonoTime to) {
  if (to.ns <= from.ns) return;
  unplugs_.emplace_back(from.ns, to.ns);
  std::sort(unplugs_.begin(), unplugs_.end());
  std::vector<std::pair<int64_t, int64_t>> merged;
  for (const auto& w : unplugs_) {
    if (!merged.empty() && w.first <= merged.back().second) {
      merged.back().second = std::max(merged.back().second, w.second);
    } else {
      merged.push_back(w);
    }
  }
  unplugs_ = std::move(merged);
}

const std::pair<int64_t, int64_t>* SimByteStream::UnpluggedAt(int64_t t) const {
  auto it = std::upper_bound(unplugs_.begin(), unplugs_.end(), t,
                             [](int64_t v, const auto& w) { return v < w.first; });
  if (it == unplugs_.begin()) return nullptr;
  --it;
  return t < it->second ? &*it : nullptr;
}

int64_t SimByteStream::NextUnplugAfter(int64_t t) const {
  auto it = std::upper_bound(unplugs_.begin(), unplugs_.end(), t,
                             [](int64_t v, const auto& w) { return v < w.first; });
  return it == unplugs_.end() ? INT64_MAX : it->first;
}

bool SimByteStream::exhausted() const {
  return pending_.empty();
}

Result<size_t> SimByteStream::Read(std::span<uint8_t> buffer, int64_t timeout_ns,
                                   MonoTime* capture) {
  if (!open_) return Status::Error(name_ + ": device not open");
  MonoTime wake = clock_->Now() + timeout_ns;
  if (!pending_.empty()) wake = std::min(wake, MonoTime{pending_.begin()->first});
  if (const int64_t next = NextUnplugAfter(clock_->Now().ns); next != INT64_MAX)
    wake = std::min(wake, MonoTime{next});
  clock_->SleepUntil(wake);
  const MonoTime now = clock_->Now();
  *capture = now;
  if (const auto* w = UnpluggedAt(now.ns)) {
    // The device vanished: what it would have sent meanwhile is lost, as on a real unplug.
    const int64_t until = w->second;
    while (!pending_.empty() && pending_.begin()->first < until) pending_.erase(pending_.begin());
    partial_ = 0;
    open_ = false;
    return Status::Error(name_ + ": hang-up");
  }
  size_t n = 0;
  while (n < buffer.size() && !pending_.empty() && pending_.begin()->first <= now.ns) {
    const std::vector<uint8_t>& chunk = pending_.begin()->second;
    const size_t take = std::min(buffer.size() - n, chunk.size() - partial_);
    std::copy_n(chunk.begin() + static_cast<ptrdiff_t>(partial_), take,
                buffer.begin() + static_cast<ptrdiff_t>(n));
    n += take;
    partial_ += take;
    if (partial_ == chunk.size()) {
      pending_.erase(pending_.begin());
      partial_ = 0;
    }
  }
  return n;
}

Status SimByteStream::Write(std::span<const uint8_t> data) {
  if (!open_) return Status::Error(name_ + ": device not open");
  if (on_write_) on_write_(data, clock_->Now());
  return Status::Ok();
}

Status SimByteStream::SetBaud(uint32_t baud) {
  if (!IsSupportedBaud(baud)) {
    return Status::Error(name_ + ": unsupported baud rate " + std::to_string(baud));
  }
  baud_ = baud;
  return Status::Ok();
}

Status SimByteStream::Reopen() {
  if (UnpluggedAt(clock_->Now().ns) != nullptr)
    return Status::Error(name_ + ": open: no such device");
  open_ = true;
  return Status::Ok();
}

// ---- Adis16488Emulator ----

namespace {
constexpr uint16_t Key(uint8_t page, uint8_t address) {
  return static_cast<uint16_t>((page << 8) | (address & 0xFE));
}
}  // namespace

Adis16488Emulator::Adis16488Emulator(VirtualClock* clock, std::vector<Sample> samples,
                                     Identity identity)
    : clock_(clock), samples_(std::move(samples)), identity_(identity) {
  sample_index_.fill(-1);
  for (size_t i = 0; i < adis16488::kSampleWordCount; ++i) {
    sample_index_[adis16488::kSampleRegisters[i].address >> 1] = static_cast<int8_t>(i);
  }
  Reset();
  resets_ = 0;
}

void Adis16488Emulator::Reset() {
  regs_.clear();
  page_ = 0;
  pipeline_ = 0;
  ++resets_;
  namespace reg = adis16488::reg;
  // Factory default: data ready on DIO2, enabled ([ref §1.7]; the polarity bit is ASSUMED 1).
  regs_[Key(reg::kFnctioCtrl.page, reg::kFnctioCtrl.address)] = 0x000D;
  regs_[Key(reg::kFirmRev.page, reg::kFirmRev.address)] = identity_.firmware_revision;
  regs_[Key(reg::kFirmDm.page, reg::kFirmDm.address)] = identity_.firmware_dm;
  regs_[Key(reg::kFirmY.page, reg::kFirmY.address)] = identity_.firmware_year;
  regs_[Key(reg::kSerialNum.page, reg::kSerialNum.address)] = identity_.serial_number;
}

uint16_t Adis16488Emulator::Reg(uint8_t page, uint8_t address) const {
  const auto it = regs_.find(Key(page, address));
  return it == regs_.end() ? 0 : it->second;
}

uint16_t Adis16488Emulator::ReadRegister(uint8_t address, MonoTime now) {
  if ((address & 0xFE) == adis16488::reg::kPageIdAddress) return page_;
  if (page_ == 0) {
    if ((address & 0xFE) == adis16488::reg::kProdId.address) return adis16488::kProdIdValue;
    const int8_t index = sample_index_[(address & 0x7F) >> 1];
    if (index >= 0) {
      // The outputs of the latest data-ready edge at or before now. Time only moves forward, so
      // a cursor finds it in O(1) per read (a binary search when it has jumped far).
      if (cursor_ > 0 && samples_[cursor_ - 1].data_ready > now) cursor_ = 0;  // never in replay
      if (cursor_ + 8 < samples_.size() && samples_[cursor_ + 8].data_ready <= now) {
        cursor_ = static_cast<size_t>(
            std::upper_bound(samples_.begin() + static_cast<ptrdiff_t>(cursor_), samples_.end(),
                             now, [](MonoTime t, const Sample& s) { return t < s.data_ready; }) -
            samples_.begin());
      }
      while (cursor_ < samples_.size() && samples_[cursor_].data_ready <= now) ++cursor_;
      if (cursor_ > 0) return samples_[cursor_ - 1].words[static_cast<size_t>(index)];
    }
  }
  return Reg(page_, address);
}

void Adis16488Emulator::WriteByte(uint8_t address, uint8_t value) {
  if (address == adis16488::reg::kPageIdAddress) {
    page_ = value;
    return;
  }
  uint16_t& r = regs_[Key(page_, address)];
  r = (address & 1) ? static_cast<uint16_t>((r & 0x00FF) | (value << 8))
                    : static_cast<uint16_t>((r & 0xFF00) | value);
  if (page_ == adis16488::reg::kGlobCmd.page && address == adis16488::reg::kGlobCmd.address &&
      (value & adis16488::kGlobCmdSoftwareReset)) {
    Reset();
  }
}

Status Adis16488Emulator::Transfer16(std::span<const uint16_t> tx, std::span<uint16_t> rx,
                                     const SpiWordTiming&) {
  if (tx.size() != rx.size()) return Status::Error("adis16488-emulator: tx and rx lengths differ");
  const MonoTime now = clock_->Now();  // a transfer takes no virtual time
  for (size_t i = 0; i < tx.size(); ++i) {
    ++frames_;
    rx[i] = pipeline_;
    const uint16_t w = tx[i];
    const uint8_t address = static_cast<uint8_t>((w >> 8) & 0x7F);
    if (w & 0x8000) {
      WriteByte(address, static_cast<uint8_t>(w & 0xFF));
      pipeline_ = 0;  // what MISO carries after a write is not specified; the driver never uses it
    } else {
      pipeline_ = ReadRegister(address, now);
    }
  }
  return Status::Ok();
}

}  // namespace dgkit::hal
