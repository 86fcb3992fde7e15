#include "dgkit/firmware/ublox_driver.hpp"

#include <algorithm>
#include <cstdio>

#include "dgkit/common/ubx_messages.hpp"

namespace dgkit::firmware {

namespace {

constexpr size_t kMaxHeldFrames = 1024;
constexpr size_t kReadBufferBytes = 4096;
constexpr int kTimeoutRetries = 3;  // a lost ACK: up to 3 more tries
constexpr int kNakRetries = 1;      // a NAK: one more try

// CFG-MSGOUT-UBX_TIM_TP_UART1 / _USB (ZED-F9P interface description; the UART1 / USB keys of a
// message are 1 and 3 above its I2C key, as for every key in common's ubx::cfg_key).
constexpr uint32_t kMsgoutUbxTimTpUart1 = 0x2091017E;
constexpr uint32_t kMsgoutUbxTimTpUart2 = 0x2091017F;
constexpr uint32_t kMsgoutUbxTimTpUsb = 0x20910180;

std::string Seconds(int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", static_cast<double>(ns) * 1e-9);
  return buf;
}

const char* ModelName(GnssModel m) {
  switch (m) {
    case GnssModel::kUblox6:
      return "ublox6";
    case GnssModel::kUblox8:
      return "ublox8";
    case GnssModel::kUblox9:
      return "ublox9";
  }
  return "?";
}

const char* PortName(GnssPort p) {
  switch (p) {
    case GnssPort::kUart1:
      return "UART1";
    case GnssPort::kUart2:
      return "UART2";
    case GnssPort::kUsb:
      return "USB";
  }
  return "?";
}

bool IsAck(const ubx::Frame& f) {
  return f.cls == ubx::kAckAck.cls && (f.id == ubx::kAckAck.id || f.id == ubx::kAckNak.id) &&
         f.payload.size() == 2;
}

}  // namespace

UbloxDriverOptions UbloxDriverOptionsFromConfig(const GnssConfig& c) {
  UbloxDriverOptions o;
  o.source = c.source;
  o.model = c.model;
  o.port = c.port;
  o.initial_baud = static_cast<uint32_t>(c.initial_baud);
  o.baud = static_cast<uint32_t>(c.baud);
  o.rate_hz = static_cast<uint32_t>(c.rate_hz);
  o.configure = c.configure;
  o.ack_timeout_ns = c.ack_timeout_ms * 1'000'000;
  return o;
}

UbloxDriver::UbloxDriver(UbloxDriverOptions options, hal::ByteStream* stream)
    : options_(options), stream_(stream), read_buf_(kReadBufferBytes) {}

std::string UbloxDriver::Device() const {
  return name() + " (" + stream_->name() + ")";
}

Status UbloxDriver::SetLineBaud(uint32_t baud) {
  if (options_.port == GnssPort::kUsb || baud == line_baud_) return Status::Ok();
  if (Status st = stream_->SetBaud(baud); !st.ok()) return st;
  line_baud_ = baud;
  return Status::Ok();
}

std::vector<UbloxDriver::Command> UbloxDriver::Commands() const {
  std::vector<Command> cmds;
  const bool usb = options_.port == GnssPort::kUsb;
  const uint8_t port_id = static_cast<uint8_t>(options_.port);
  const uint16_t rate_ms = static_cast<uint16_t>(1000 / std::max<uint32_t>(1, options_.rate_hz));
  auto cfg_msg = [&](ubx::MsgId m, bool optional) {
    Command c{"CFG-MSG " + ubx::MessageName(m.cls, m.id),
              ubx::EncodeCfgMsg(m.cls, m.id, 1),
              ubx::kCfgMsg.cls,
              ubx::kCfgMsg.id,
              0,
              optional};
    cmds.push_back(std::move(c));
  };
  if (options_.model != GnssModel::kUblox9) {
    Command prt;
    prt.cls = ubx::kCfgPrt.cls;
    prt.id = ubx::kCfgPrt.id;
    if (usb) {
      prt.what = "CFG-PRT USB";
      prt.frame = ubx::EncodeCfgPrtUsb(ubx::kProtoUbx | ubx::kProtoNmea, ubx::kProtoUbx);
    } else {
      prt.what =
          std::string("CFG-PRT ") + PortName(options_.port) + " " + std::to_string(options_.baud);
      prt.frame = ubx::EncodeCfgPrtUart(port_id, options_.baud, ubx::kProtoUbx | ubx::kProtoNmea,
                                        ubx::kProtoUbx);
      prt.switch_baud = options_.baud;
    }
    cmds.push_back(std::move(prt));
    cmds.push_back({"CFG-RATE " + std::to_string(rate_ms) + " ms",
                    ubx::EncodeCfgRate(rate_ms, 1, 1), ubx::kCfgRate.cls, ubx::kCfgRate.id, 0,
                    false});
    const bool m6 = options_.model == GnssModel::kUblox6;
    cfg_msg(m6 ? ubx::kRxmRaw : ubx::kRxmRawx, false);
    cfg_msg(m6 ? ubx::kRxmSfrb : ubx::kRxmSfrbx, false);
    cfg_msg(ubx::kNavPvt, m6);  // NAV-PVT came with u-blox 7
    cfg_msg(ubx::kTimTp, false);
    cfg_msg(ubx::kTimTm2, false);
    return cmds;
  }
  // u-blox 9: the configuration database through CFG-VALSET (RAM layer).
  namespace k = ubx::cfg_key;
  // The keys of the port the host is on (docs/ubx.md, "u-blox 9 configuration keys").
  struct PortKeys {
    uint32_t rawx, sfrbx, nav_pvt, tim_tp, tim_tm2;
  };
  const bool uart2 = options_.port == GnssPort::kUart2;
  const PortKeys keys =
      usb     ? PortKeys{k::kMsgoutUbxRxmRawxUsb, k::kMsgoutUbxRxmSfrbxUsb, k::kMsgoutUbxNavPvtUsb,
                     kMsgoutUbxTimTpUsb, k::kMsgoutUbxTimTm2Usb}
      : uart2 ? PortKeys{k::kMsgoutUbxRxmRawxUart2, k::kMsgoutUbxRxmSfrbxUart2,
                         k::kMsgoutUbxNavPvtUart2, kMsgoutUbxTimTpUart2, k::kMsgoutUbxTimTm2Uart2}
              : PortKeys{k::kMsgoutUbxRxmRawxUart1, k::kMsgoutUbxRxmSfrbxUart1,
                         k::kMsgoutUbxNavPvtUart1, kMsgoutUbxTimTpUart1, k::kMsgoutUbxTimTm2Uart1};
  std::vector<ubx::CfgItem> port;
  if (usb) {
    port = {{k::kUsbOutprotUbx, 1}, {k::kUsbOutprotNmea, 0}};
  } else if (uart2) {
    port = {{k::kUart2Baudrate, options_.baud},
            {k::kUart2InprotUbx, 1},
            {k::kUart2OutprotUbx, 1},
            {k::kUart2OutprotNmea, 0}};
  } else {
    port = {{k::kUart1Baudrate, options_.baud},
            {k::kUart1InprotUbx, 1},
            {k::kUart1OutprotUbx, 1},
            {k::kUart1OutprotNmea, 0}};
  }
  auto valset = [&](std::string what, const std::vector<ubx::CfgItem>& items, uint32_t baud) {
    Result<std::vector<uint8_t>> f = ubx::EncodeCfgValset(ubx::kLayerRam, items);
    cmds.push_back({std::move(what), f.ok() ? *f : std::vector<uint8_t>{}, ubx::kCfgValset.cls,
                    ubx::kCfgValset.id, baud, false});
  };
  valset(usb ? std::string("CFG-VALSET USB port")
             : std::string("CFG-VALSET ") + PortName(options_.port) + " port " +
                   std::to_string(options_.baud),
         port, usb ? 0 : options_.baud);
  const std::vector<ubx::CfgItem> rate = {
      {k::kRateMeas, rate_ms}, {k::kRateNav, 1},  {k::kRateTimeref, 1}, {keys.rawx, 1},
      {keys.sfrbx, 1},         {keys.nav_pvt, 1}, {keys.tim_tp, 1},     {keys.tim_tm2, 1}};
  valset("CFG-VALSET rate " + std::to_string(rate_ms) +
             " ms, RXM-RAWX RXM-SFRBX NAV-PVT TIM-TP TIM-TM2",
         rate, 0);
  return cmds;
}

Status UbloxDriver::Configure(hal::Clock* clock) {
  clock_ = clock;  // the caller is a participant of it (run.hpp): waits advance virtual time
  const bool configure = options_.configure;
  line_baud_ = 0;
  Status st = SetLineBaud(configure ? options_.initial_baud : options_.baud);
  if (!st.ok()) st = Status::Error(Device() + ": " + st.message());
  if (st.ok() && configure) {
    st = RunConfiguration(Phase::kConfigure, nullptr);
  } else if (st.ok()) {
    // Touch nothing: only ask who it is; silence is recorded, not fatal.
    if (Status mv = PollMonVer(Phase::kConfigure, nullptr, 0); !mv.ok()) {
      mon_ver_error_ = mv.message();
    }
  }
  if (lost_during_wait_) {
    // A device that vanishes while being configured is a configuration failure; Run starts
    // from a reopen if it is called anyway.
    connected_ = false;
  }
  configured_ = st.ok() && configure;
  return st;
}

Status UbloxDriver::RunConfiguration(Phase phase, DriverContext* ctx) {
  enabled_.clear();
  refused_.clear();
  std::vector<Command> cmds = Commands();
  for (size_t i = 0; i < cmds.size(); ++i) {
    if (cmds[i].frame.empty()) return Status::Error(Device() + ": " + cmds[i].what + ": encoding");
    if (Status st = Transact(cmds[i], phase, ctx); !st.ok()) return st;
    if (i == 0) {
      // Identify the receiver right after the port is set up (at its final speed).
      if (Status st = PollMonVer(phase, ctx, kTimeoutRetries); !st.ok()) return st;
    }
  }
  return Status::Ok();
}

template <typename Match>
UbloxDriver::Wait UbloxDriver::WaitFor(Match&& match, MonoTime deadline, Phase phase,
                                       DriverContext* ctx) {
  for (;;) {
    ubx::Frame f;
    while (framer_.Next(&f)) {
      const Wait w = match(f);
      if (w != Wait::kTimeout) {
        AccountFramer(ctx);
        return w;
      }
      if (IsAck(f)) continue;  // an answer to something else (a late ACK of a retried message)
      Deliver(f, phase, ctx);
    }
    AccountFramer(ctx);
    const MonoTime now = clock_->Now();
    if (now >= deadline) return Wait::kTimeout;
    MonoTime capture;
    Result<size_t> n =
        stream_->Read(read_buf_, std::min(deadline - now, options_.read_timeout_ns), &capture);
    if (!n.ok()) {
      lost_during_wait_ = true;
      lost_reason_ = n.status().message();
      lost_at_ = capture;
      return Wait::kLost;
    }
    if (*n == 0) continue;
    last_capture_ = capture;
    framer_.Push({read_buf_.data(), *n});
  }
}

Status UbloxDriver::Transact(const Command& cmd, Phase phase, DriverContext* ctx) {
  const std::string where = Device() + ": " + cmd.what + ": ";
  // The speeds the receiver may be at: the line's now, the target (it switched but its ACK was
  // lost, or it kept the setting of an earlier run), the power-on one (it was power-cycled).
  std::vector<uint32_t> speeds;
  for (uint32_t b : {line_baud_, cmd.switch_baud, options_.initial_baud}) {
    if (b != 0 && std::find(speeds.begin(), speeds.end(), b) == speeds.end()) speeds.push_back(b);
  }
  int timeouts = 0, naks = 0;
  for (int attempt = 1;; ++attempt) {
    if (cmd.switch_baud != 0) {
      // Each ACK timeout moves on to the next candidate speed.
      const uint32_t speed = speeds[static_cast<size_t>(timeouts) % speeds.size()];
      if (Status st = SetLineBaud(speed); !st.ok()) return Status::Error(where + st.message());
    }
    if (Status st = stream_->Write(cmd.frame); !st.ok()) {
      lost_during_wait_ = true;
      lost_reason_ = st.message();
      lost_at_ = clock_->Now();
      return Status::Error(where + st.message());
    }
    const MonoTime deadline = clock_->Now() + options_.ack_timeout_ns;
    const Wait w = WaitFor(
        [&](const ubx::Frame& f) {
          if (!IsAck(f) || f.payload[0] != cmd.cls || f.payload[1] != cmd.id) {
            return Wait::kTimeout;  // not ours
          }
          return f.id == ubx::kAckAck.id ? Wait::kAck : Wait::kNak;
        },
        deadline, phase, ctx);
    switch (w) {
      case Wait::kAck:
        if (cmd.switch_baud != 0) {
          if (Status st = SetLineBaud(cmd.switch_baud); !st.ok()) {
            return Status::Error(where + st.message());
          }
        }
        enabled_.push_back(cmd.what);
        return Status::Ok();
      case Wait::kNak:
        ++counters_.naks;
        if (++naks > kNakRetries) {
          if (cmd.optional) {
            refused_.push_back(cmd.what);
            return Status::Ok();
          }
          return Status::Error(where + "NAK after " + std::to_string(attempt) + " tries");
        }
        break;
      case Wait::kTimeout:
        ++counters_.ack_timeouts;
        if (++timeouts > kTimeoutRetries) {
          return Status::Error(where + "no ACK after " + std::to_string(attempt) + " tries (" +
                               std::to_string(options_.ack_timeout_ns / 1'000'000) + " ms each)");
        }
        break;
      case Wait::kLost:
      case Wait::kAnswer:
        return Status::Error(where + lost_reason_);
    }
  }
}

Status UbloxDriver::PollMonVer(Phase phase, DriverContext* ctx, int max_timeouts) {
  const std::string where = Device() + ": MON-VER: ";
  Result<std::vector<uint8_t>> poll = ubx::EncodeFrame(ubx::kMonVer.cls, ubx::kMonVer.id, {});
  for (int attempt = 1;; ++attempt) {
    if (Status st = stream_->Write(*poll); !st.ok()) return Status::Error(where + st.message());
    ubx::MonVer ver;
    const Wait w = WaitFor(
        [&](const ubx::Frame& f) {
          if (f.cls != ubx::kMonVer.cls || f.id != ubx::kMonVer.id) return Wait::kTimeout;
          Result<ubx::MonVer> d = ubx::DecodeMonVer(f.payload);
          if (!d.ok()) return Wait::kTimeout;  // a malformed answer counts as none
          ver = std::move(*d);
          return Wait::kAnswer;
        },
        clock_->Now() + options_.ack_timeout_ns, phase, ctx);
    if (w == Wait::kAnswer) {
      sw_version_ = ver.sw_version;
      hw_version_ = ver.hw_version;
      extensions_ = ver.extensions;
      mon_ver_error_.clear();
      return Status::Ok();
    }
    if (w == Wait::kLost) return Status::Error(where + lost_reason_);
    ++counters_.ack_timeouts;
    if (attempt > max_timeouts) {
      return Status::Error(where + "no answer after " + std::to_string(attempt) + " tries (" +
                           std::to_string(options_.ack_timeout_ns / 1'000'000) + " ms each)");
    }
  }
}

void UbloxDriver::Deliver(const ubx::Frame& f, Phase phase, DriverContext* ctx) {
  if (phase == Phase::kConfigure) {
    if (held_.size() < kMaxHeldFrames) {
      held_.push_back({last_capture_, std::vector<uint8_t>(f.bytes.begin(), f.bytes.end())});
    } else {
      ++counters_.held_dropped;
    }
    return;
  }
  const uint8_t flags = discontinuity_ ? log::kFlagDiscontinuity : 0;
  ctx->out->Emit(log::RecordType::kGnssRaw, flags, last_capture_, f.bytes);
  discontinuity_ = false;
  ++counters_.frames;
  counters_.frame_bytes += f.bytes.size();
}

void UbloxDriver::AccountFramer(DriverContext* ctx) {
  const ubx::FramerStats& s = framer_.stats();
  const uint64_t bad = s.checksum_errors - framer_checksum_seen_;
  const uint64_t oversize = s.oversize_lengths - framer_oversize_seen_;
  counters_.garbage_bytes += s.garbage_bytes - framer_garbage_seen_;
  framer_checksum_seen_ = s.checksum_errors;
  framer_garbage_seen_ = s.garbage_bytes;
  framer_oversize_seen_ = s.oversize_lengths;
  if (bad == 0 && oversize == 0) return;
  counters_.checksum_errors += bad;
  // A damaged frame is lost data: the next record says so.
  discontinuity_ = true;
  if (ctx) {
    ctx->out->stats().checksum_errors.fetch_add(static_cast<uint32_t>(bad),
                                                std::memory_order_relaxed);
  } else {
    pending_checksum_errors_ += bad;
  }
}

void UbloxDriver::OnLost(DriverContext& ctx, MonoTime at, const std::string& why) {
  ++counters_.read_errors;
  connected_ = false;
  lost_at_ = at;
  lost_reason_ = why;
  next_reopen_ = at;  // try at once, then every reconnect_interval
  ctx.note(at, Device() + ": device lost: " + why);
}

void UbloxDriver::TryReconnect(DriverContext& ctx) {
  if (clock_->Now() < next_reopen_) clock_->SleepUntil(next_reopen_);
  if (ctx.stopping()) return;
  const MonoTime now = clock_->Now();
  if (Status st = stream_->Reopen(); !st.ok()) {
    ++counters_.reopen_failures;
    next_reopen_ = now + options_.reconnect_interval_ns;
    return;
  }
  connected_ = true;
  ++counters_.reconnects;
  ctx.out->stats().reconnects.fetch_add(1, std::memory_order_relaxed);
  counters_.last_gap_ns = now - lost_at_;
  // Bytes of a frame cut by the unplug must not join the bytes after it.
  framer_ = ubx::Framer();
  framer_checksum_seen_ = framer_garbage_seen_ = framer_oversize_seen_ = 0;
  discontinuity_ = true;
  line_baud_ = 0;
  const uint32_t baud =
      (options_.configure && !configured_) ? options_.initial_baud : options_.baud;
  Status baud_st = SetLineBaud(baud);
  ctx.note(now, Device() + ": reconnected after a gap of " + Seconds(counters_.last_gap_ns) +
                    " s (lost at " + Seconds(lost_at_.ns) + " s: " + lost_reason_ +
                    "); reconnect " + std::to_string(counters_.reconnects) +
                    (baud_st.ok() ? "" : "; restoring the baud failed: " + baud_st.message()));
  if (options_.configure && options_.reconfigure_after_reconnect) {
    lost_during_wait_ = false;
    Status st = RunConfiguration(Phase::kRun, &ctx);
    if (st.ok()) {
      configured_ = true;
      ctx.note(clock_->Now(), Device() + ": configuration restored after reconnect");
    } else {
      ++counters_.reconfigure_failures;
      ctx.note(clock_->Now(), "reconfiguring after reconnect failed: " + st.message());
      if (lost_during_wait_) OnLost(ctx, lost_at_, lost_reason_);
    }
  }
}

void UbloxDriver::MaybeNoteGarbage(DriverContext& ctx, MonoTime now, bool final) {
  const uint64_t fresh = counters_.garbage_bytes - garbage_noted_;
  if (fresh == 0) return;
  if (!final && now - last_garbage_note_ < options_.garbage_note_interval_ns) return;
  ctx.note(now, Device() + ": " + std::to_string(fresh) +
                    " bytes outside UBX frames since the last note (total " +
                    std::to_string(counters_.garbage_bytes) + ")");
  garbage_noted_ = counters_.garbage_bytes;
  last_garbage_note_ = now;
}

void UbloxDriver::Run(DriverContext& ctx) {
  clock_ = ctx.clock;
  SourceStats& stats = ctx.out->stats();
  last_garbage_note_ = clock_->Now();
  // What came in while configuring.
  if (pending_checksum_errors_ != 0) {
    stats.checksum_errors.fetch_add(static_cast<uint32_t>(pending_checksum_errors_),
                                    std::memory_order_relaxed);
    pending_checksum_errors_ = 0;
  }
  if (counters_.held_dropped != 0) {
    stats.drops.fetch_add(static_cast<uint32_t>(counters_.held_dropped), std::memory_order_relaxed);
  }
  counters_.held_frames = held_.size();
  for (size_t i = 0; i < held_.size(); ++i) {
    const bool flag = i + 1 == held_.size() && counters_.held_dropped != 0;
    ctx.out->Emit(log::RecordType::kGnssRaw, flag ? log::kFlagDiscontinuity : 0, held_[i].capture,
                  held_[i].frame);
    ++counters_.frames;
    counters_.frame_bytes += held_[i].frame.size();
  }
  held_.clear();
  held_.shrink_to_fit();
  if (!connected_) OnLost(ctx, lost_at_, lost_reason_);

  SilenceWatch silence(options_.silence_timeout_ns);
  while (!ctx.stopping()) {
    if (!connected_) {
      silence.Disarm();                 // the loss is noted already
      if (stream_->exhausted()) break;  // replay: nothing will ever come again
      TryReconnect(ctx);
      continue;
    }
    // Frames left in the framer by a configuration exchange, then new bytes.
    ubx::Frame f;
    while (framer_.Next(&f)) Deliver(f, Phase::kRun, &ctx);
    MonoTime capture;
    Result<size_t> n = stream_->Read(read_buf_, options_.read_timeout_ns, &capture);
    if (!n.ok()) {
      OnLost(ctx, capture, n.status().message());
      continue;
    }
    if (*n == 0) {
      MaybeNoteGarbage(ctx, capture, false);
      if (stream_->exhausted()) break;
      if (const MonoTime now = clock_->Now(); silence.Quiet(now)) {
        ++counters_.silences;
        ctx.note(now, Device() + ": no data for " + Seconds(options_.silence_timeout_ns) +
                          " s (cable, power or receiver?)");
      }
      continue;
    }
    if (const int64_t quiet_ns = silence.Data(capture); quiet_ns > 0) {
      ctx.note(capture, Device() + ": data again after " + Seconds(quiet_ns) + " s of silence");
      discontinuity_ = true;
    }
    last_capture_ = capture;
    framer_.Push({read_buf_.data(), *n});
    while (framer_.Next(&f)) Deliver(f, Phase::kRun, &ctx);
    AccountFramer(&ctx);
    MaybeNoteGarbage(ctx, capture, false);
  }
  MaybeNoteGarbage(ctx, clock_->Now(), true);
}

nlohmann::json UbloxDriver::Metadata() const {
  nlohmann::json j = {{"source", options_.source},
                      {"type", "gnss_raw"},
                      {"name", name()},
                      {"model", ModelName(options_.model)},
                      {"device", stream_->name()},
                      {"port", PortName(options_.port)},
                      {"baud", options_.baud},
                      {"rate_hz", options_.rate_hz},
                      {"configured", configured_},
                      {"record_layout", "ubx-frame"},
                      {"sw_version", sw_version_},
                      {"hw_version", hw_version_},
                      {"extensions", extensions_}};
  if (!options_.configure) j["baud_assumed"] = true;
  if (!mon_ver_error_.empty()) j["mon_ver_error"] = mon_ver_error_;
  j["configuration"] = {{"acked", enabled_},
                        {"refused_optional", refused_},
                        {"ack_timeouts", counters_.ack_timeouts},
                        {"naks", counters_.naks}};
  return j;
}

}  // namespace dgkit::firmware
