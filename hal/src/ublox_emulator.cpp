// The u-blox receiver emulator: core, measurement stream sources, and the simulated transport
// (docs/hal.md, "u-blox emulator"). The pty transport is in ublox_pty_device.cpp.
#include "dgkit/hal/ublox_emulator.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <iterator>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/ubx_messages.hpp"
#include "ublox_boundary.hpp"

namespace dgkit::hal {

namespace {

constexpr uint8_t kClsCfg = 0x06;
constexpr uint8_t kClsAck = 0x05;
constexpr uint8_t kCfgRst = 0x04;

constexpr uint16_t Key16(uint8_t cls, uint8_t id) {
  return static_cast<uint16_t>(cls << 8 | id);
}

// CFG-VALSET message-output keys (UART1 variant; UART2 = +1, USB = +2, the layout of the
// configuration database for every message: I2C, UART1, UART2, USB, SPI) and their messages.
struct MsgoutKey {
  uint32_t uart1_key;
  uint8_t cls, id;
};
constexpr MsgoutKey kMsgoutKeys[] = {
    {ubx::cfg_key::kMsgoutUbxRxmRawxUart1, 0x02, 0x15},
    {ubx::cfg_key::kMsgoutUbxRxmSfrbxUart1, 0x02, 0x13},
    {ubx::cfg_key::kMsgoutUbxNavPvtUart1, 0x01, 0x07},
    {ubx::cfg_key::kMsgoutUbxTimTm2Uart1, 0x0D, 0x03},
    {0x2091017E, 0x0D, 0x01},  // CFG-MSGOUT-UBX_TIM_TP_UART1 (ZED-F9P interface description)
};

// The port keys of CFG-VALSET, transcribed for the emulator from u-blox F9 HPG 1.32 Interface
// Description UBX-22008968 R01 sections 6.9.31-6.9.38 (independently of the driver's
// common/ubx_messages.hpp, so that a wrong key in either shows up in the tests).
struct PortCfgKeys {
  uint8_t port_id;
  uint32_t baudrate;  // 0: the port has no baud rate (USB)
  uint32_t outprot_ubx, outprot_nmea;
};
constexpr PortCfgKeys kPortCfgKeys[] = {
    {1, 0x40520001, 0x10740001, 0x10740002},  // CFG-UART1-BAUDRATE, CFG-UART1OUTPROT-UBX/NMEA
    {2, 0x40530001, 0x10760001, 0x10760002},  // CFG-UART2-BAUDRATE, CFG-UART2OUTPROT-UBX/NMEA
    {3, 0, 0x10780001, 0x10780002},           // CFG-USBOUTPROT-UBX/NMEA
};

const PortCfgKeys* PortKeysOf(uint8_t port_id) {
  for (const PortCfgKeys& k : kPortCfgKeys) {
    if (k.port_id == port_id) return &k;
  }
  return nullptr;
}

bool IsBaudKey(uint32_t key) {
  for (const PortCfgKeys& k : kPortCfgKeys) {
    if (k.baudrate != 0 && k.baudrate == key) return true;
  }
  return false;
}

bool ReadWholeFile(const std::string& path, std::vector<uint8_t>* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out->assign(std::istreambuf_iterator<char>(in), {});
  return !in.bad();
}

bool ParseInt(std::string_view s, int64_t* v) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

// ---- Measurement streams ----

Result<UbxRecording> LoadUbxRecording(const std::string& ubx_path, const std::string& chunks_csv) {
  UbxRecording rec;
  if (!ReadWholeFile(ubx_path, &rec.bytes)) return Status::Error(ubx_path + ": cannot read");
  std::ifstream in(chunks_csv);
  if (!in) return Status::Error(chunks_csv + ": cannot read");
  std::string line;
  int line_no = 0;
  uint64_t expect_offset = 0;
  int64_t last_t = INT64_MIN;
  auto where = [&] { return chunks_csv + ":" + std::to_string(line_no) + ": "; };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      if (line != "offset,length,mono_ns") {
        return Status::Error(where() + "header must be 'offset,length,mono_ns', found '" + line +
                             "'");
      }
      continue;
    }
    if (line.empty()) continue;
    int64_t v[3];
    std::string_view rest(line);
    for (int k = 0; k < 3; ++k) {
      const size_t comma = k < 2 ? rest.find(',') : rest.size();
      if (comma == std::string_view::npos || !ParseInt(rest.substr(0, comma), &v[k])) {
        static const char* kNames[] = {"offset", "length", "mono_ns"};
        return Status::Error(where() + "field " + kNames[k] + ": expected an integer");
      }
      rest = k < 2 ? rest.substr(comma + 1) : std::string_view{};
    }
    if (v[0] < 0 || static_cast<uint64_t>(v[0]) != expect_offset) {
      return Status::Error(where() + "offset " + std::to_string(v[0]) + ", expected " +
                           std::to_string(expect_offset) + " (chunks must be contiguous)");
    }
    if (v[1] <= 0) return Status::Error(where() + "length must be > 0");
    if (expect_offset + static_cast<uint64_t>(v[1]) > rec.bytes.size()) {
      return Status::Error(where() + "chunk ends at " + std::to_string(expect_offset + v[1]) +
                           ", past the end of " + ubx_path + " (" +
                           std::to_string(rec.bytes.size()) + " bytes)");
    }
    if (v[2] < last_t) {
      return Status::Error(where() + "mono_ns " + std::to_string(v[2]) +
                           " is before the previous " + std::to_string(last_t) +
                           " (times must not decrease)");
    }
    last_t = v[2];
    rec.pieces.push_back({expect_offset, static_cast<uint64_t>(v[1]), MonoTime{v[2]}});
    expect_offset += static_cast<uint64_t>(v[1]);
  }
  if (line_no == 0) return Status::Error(chunks_csv + ": empty (no header)");
  if (expect_offset != rec.bytes.size()) {
    return Status::Error(chunks_csv + ": the chunks cover " + std::to_string(expect_offset) +
                         " of the " + std::to_string(rec.bytes.size()) + " bytes of " + ubx_path);
  }
  return rec;
}

Result<UbxRecording> LoadDgsimUbloxStream(const std::string& dgsim_dir) {
  return LoadUbxRecording(dgsim_dir + "/devices/ublox.ubx",
                          dgsim_dir + "/devices/ublox_chunks.csv");
}

UbxRecording EvenlySpacedRecording(std::vector<uint8_t> bytes, size_t chunk_bytes, MonoTime first,
                                   int64_t period_ns) {
  UbxRecording rec;
  rec.bytes = std::move(bytes);
  chunk_bytes = std::max<size_t>(1, chunk_bytes);
  int64_t k = 0;
  for (uint64_t off = 0; off < rec.bytes.size(); off += chunk_bytes, ++k) {
    rec.pieces.push_back(
        {off, std::min<uint64_t>(chunk_bytes, rec.bytes.size() - off), first + k * period_ns});
  }
  return rec;
}

UbxChunkSource RecordingSource(UbxRecording recording) {
  auto rec = std::make_shared<const UbxRecording>(std::move(recording));
  auto next = std::make_shared<size_t>(0);
  return [rec, next](UbxChunk* chunk) {
    if (*next >= rec->pieces.size()) return false;
    const UbxRecording::Piece& p = rec->pieces[(*next)++];
    chunk->arrival = p.arrival;
    const auto begin = rec->bytes.begin() + static_cast<ptrdiff_t>(p.offset);
    chunk->bytes.assign(begin, begin + static_cast<ptrdiff_t>(p.length));
    return true;
  };
}

UbxChunkSource ChunksSource(std::vector<SimByteStream::Chunk> chunks) {
  auto all = std::make_shared<std::vector<SimByteStream::Chunk>>(std::move(chunks));
  auto next = std::make_shared<size_t>(0);
  return [all, next](UbxChunk* chunk) {
    if (*next >= all->size()) return false;
    SimByteStream::Chunk& c = (*all)[(*next)++];
    chunk->arrival = c.arrival;
    chunk->bytes = std::move(c.bytes);  // played once
    return true;
  };
}

// ---- Options ----

UbloxEmulatorOptions UbloxEmulatorOptions::Ublox6() {
  UbloxEmulatorOptions o;
  o.generation = UbloxGeneration::kUblox6;
  o.sw_version = "6.02 (36023)";
  o.hw_version = "00040007";
  o.extensions = {};
  return o;
}

UbloxEmulatorOptions UbloxEmulatorOptions::UbloxM8() {
  return UbloxEmulatorOptions{};
}

UbloxEmulatorOptions UbloxEmulatorOptions::UbloxF9() {
  UbloxEmulatorOptions o;
  o.generation = UbloxGeneration::kUblox9;
  o.sw_version = "EXT CORE 1.00 (61ce84)";
  o.hw_version = "00190000";
  o.extensions = {"ROM BASE 0x118B2060", "FWVER=HPG 1.13", "PROTVER=27.12", "MOD=ZED-F9P"};
  return o;
}

// ---- The core ----

UbloxEmulator::UbloxEmulator(UbloxEmulatorOptions options) : options_(std::move(options)) {
  config_.baud = options_.initial_baud;
}

void UbloxEmulator::set_output(Output output) {
  std::lock_guard<std::mutex> lock(mu_);
  output_ = std::move(output);
}

uint32_t UbloxEmulator::BaudAt(MonoTime now) {
  std::lock_guard<std::mutex> lock(mu_);
  if (pending_baud_ != 0 && now.ns >= pending_baud_at_) {
    config_.baud = pending_baud_;
    pending_baud_ = 0;
  }
  return config_.baud;
}

bool UbloxEmulator::BaudMismatch(MonoTime now, uint32_t host_baud) {
  if (!options_.ignore_wrong_baud || options_.port_id == ubx::kPortUsb || host_baud == 0) {
    return false;
  }
  return BaudAt(now) != host_baud;
}

void UbloxEmulator::PowerCycle() {
  std::lock_guard<std::mutex> lock(mu_);
  config_ = UbloxEmulatorConfig{};
  config_.baud = options_.initial_baud;
  pending_baud_ = 0;
  framer_ = ubx::Framer();
  framer_checksum_errors_ = framer_garbage_ = 0;
}

void UbloxEmulator::NakNth(uint8_t cls, uint8_t id, int n) {
  std::lock_guard<std::mutex> lock(mu_);
  nak_[Key16(cls, id)].push_back(n);
}

void UbloxEmulator::DropAckNth(uint8_t cls, uint8_t id, int m) {
  std::lock_guard<std::mutex> lock(mu_);
  drop_[Key16(cls, id)].push_back(m);
}

UbloxEmulatorConfig UbloxEmulator::config() const {
  std::lock_guard<std::mutex> lock(mu_);
  return config_;
}

std::vector<UbloxEmulatorEvent> UbloxEmulator::events() const {
  std::lock_guard<std::mutex> lock(mu_);
  return events_;
}

UbloxEmulatorCounters UbloxEmulator::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counters_;
}

void UbloxEmulator::OnHostBytes(std::span<const uint8_t> bytes, MonoTime now, uint32_t host_baud) {
  if (BaudMismatch(now, host_baud)) {
    std::lock_guard<std::mutex> lock(mu_);
    counters_.ignored_bytes += bytes.size();
    return;
  }
  std::lock_guard<std::mutex> lock(mu_);
  framer_.Push(bytes, [&](const ubx::Frame& f) { OnMessage(f, now); });
  const ubx::FramerStats& s = framer_.stats();
  counters_.garbage_bytes += s.garbage_bytes - framer_garbage_;
  counters_.checksum_errors += s.checksum_errors - framer_checksum_errors_;
  framer_garbage_ = s.garbage_bytes;
  framer_checksum_errors_ = s.checksum_errors;
}

void UbloxEmulator::Send(MonoTime arrival, uint8_t cls, uint8_t id,
                         std::span<const uint8_t> payload) {
  Result<std::vector<uint8_t>> frame = ubx::EncodeFrame(cls, id, payload);
  if (frame.ok() && output_) output_(arrival, std::move(*frame));
}

void UbloxEmulator::SendAck(MonoTime arrival, bool ack, uint8_t cls, uint8_t id) {
  const uint8_t payload[2] = {cls, id};
  Send(arrival, kClsAck, ack ? ubx::kAckAck.id : ubx::kAckNak.id, payload);
  ++(ack ? counters_.acks : counters_.naks);
}

void UbloxEmulator::SendMonVer(MonoTime arrival) {
  std::vector<uint8_t> p(40 + 30 * options_.extensions.size(), 0);
  auto put = [&](size_t at, size_t field, const std::string& s) {
    std::copy_n(s.begin(), std::min(s.size(), field - 1), p.begin() + static_cast<ptrdiff_t>(at));
  };
  put(0, 30, options_.sw_version);
  put(30, 10, options_.hw_version);
  for (size_t k = 0; k < options_.extensions.size(); ++k)
    put(40 + 30 * k, 30, options_.extensions[k]);
  Send(arrival, ubx::kMonVer.cls, ubx::kMonVer.id, p);
  ++counters_.polls_answered;
}

void UbloxEmulator::ScheduleBaud(uint32_t baud, MonoTime at) {
  if (pending_baud_ != 0 && at.ns >= pending_baud_at_) config_.baud = pending_baud_;
  pending_baud_ = baud;
  pending_baud_at_ = at.ns;
}

bool UbloxEmulator::Unsupported(uint8_t cls, uint8_t id) const {
  return std::find(options_.unsupported_messages.begin(), options_.unsupported_messages.end(),
                   std::pair<uint8_t, uint8_t>{cls, id}) != options_.unsupported_messages.end();
}

void UbloxEmulator::OnMessage(const ubx::Frame& f, MonoTime now) {
  ++counters_.messages;
  const MonoTime answer_at = now + options_.response_delay_ns;
  UbloxEmulatorEvent ev{
      now, f.cls, f.id, f.payload.size(), UbloxEmulatorEvent::Outcome::kNotAnswered, false};
  if (f.cls == ubx::kMonVer.cls && f.id == ubx::kMonVer.id && f.payload.empty()) {
    SendMonVer(answer_at);
    ev.outcome = UbloxEmulatorEvent::Outcome::kAnswered;
  } else if (f.cls == kClsCfg && f.id != kCfgRst) {
    const int nth = ++received_[Key16(f.cls, f.id)];
    auto listed = [&](const std::map<uint16_t, std::vector<int>>& m) {
      const auto it = m.find(Key16(f.cls, f.id));
      return it != m.end() &&
             std::find(it->second.begin(), it->second.end(), nth) != it->second.end();
    };
    if (listed(nak_)) {
      SendAck(answer_at, false, f.cls, f.id);
      ev.outcome = UbloxEmulatorEvent::Outcome::kNak;
      ev.injected = true;
    } else {
      const bool no_ack = listed(drop_);
      const bool ok = ApplyCfg(f.id, f.payload, answer_at);
      if (!ok) {
        SendAck(answer_at, false, f.cls, f.id);
        ev.outcome = UbloxEmulatorEvent::Outcome::kNak;
      } else if (no_ack) {
        ++counters_.acks_dropped;
        ev.outcome = UbloxEmulatorEvent::Outcome::kAckDropped;
        ev.injected = true;
      } else {
        SendAck(answer_at, true, f.cls, f.id);
        ev.outcome = UbloxEmulatorEvent::Outcome::kAck;
      }
    }
  }
  events_.push_back(ev);
}

bool UbloxEmulator::ApplyCfg(uint8_t id, std::span<const uint8_t> p, MonoTime answer_at) {
  using bytes::LoadLE;
  const uint8_t my_port = options_.port_id;
  switch (id) {
    case 0x00: {            // CFG-PRT
      if (p.size() == 1) {  // poll one port
        if (p[0] > ubx::kPortSpi) return false;
        std::vector<uint8_t> a(20, 0);
        a[0] = p[0];
        if (p[0] == ubx::kPortUart1 || p[0] == ubx::kPortUart2) {
          bytes::StoreLE<uint32_t>(&a[4], ubx::kUartMode8N1);
          bytes::StoreLE<uint32_t>(&a[8], p[0] == my_port ? config_.baud : 9600);
        }
        bytes::StoreLE<uint16_t>(&a[12], config_.in_proto_mask);
        bytes::StoreLE<uint16_t>(&a[14], config_.out_proto_mask);
        Send(answer_at, kClsCfg, 0x00, a);
        ++counters_.polls_answered;
        return true;
      }
      if (p.size() != 20 || p[0] > ubx::kPortSpi) return false;
      const uint8_t port = p[0];
      if (port == ubx::kPortUart1 || port == ubx::kPortUart2) {
        const uint32_t baud = LoadLE<uint32_t>(&p[8]);
        if (!IsSupportedBaud(baud)) return false;
        if (port == my_port && baud != config_.baud) {
          // The ACK still leaves at the old speed; the port switches once it is out. With the
          // ACK dropped (fault), the switch happens all the same.
          ScheduleBaud(baud, answer_at);
        }
      }
      if (port == my_port) {
        config_.in_proto_mask = LoadLE<uint16_t>(&p[12]);
        config_.out_proto_mask = LoadLE<uint16_t>(&p[14]);
      }
      return true;
    }
    case 0x01: {            // CFG-MSG
      if (p.size() == 2) {  // poll: the rate on this port, 3-byte form
        const uint8_t a[3] = {p[0], p[1], config_.message_rate(p[0], p[1])};
        Send(answer_at, kClsCfg, 0x01, a);
        ++counters_.polls_answered;
        return true;
      }
      uint8_t rate;
      if (p.size() == 3) {
        rate = p[2];
      } else if (p.size() == 8) {
        rate = p[2 + std::min<uint8_t>(my_port, 5)];
      } else {
        return false;
      }
      if (rate != 0 && Unsupported(p[0], p[1])) return false;
      config_.msg_rates[Key16(p[0], p[1])] = rate;
      return true;
    }
    case 0x08: {  // CFG-RATE
      if (p.empty()) {
        uint8_t a[6];
        bytes::StoreLE<uint16_t>(&a[0], config_.meas_rate_ms);
        bytes::StoreLE<uint16_t>(&a[2], config_.nav_rate);
        bytes::StoreLE<uint16_t>(&a[4], config_.time_ref);
        Send(answer_at, kClsCfg, 0x08, a);
        ++counters_.polls_answered;
        return true;
      }
      if (p.size() != 6) return false;
      const uint16_t meas = LoadLE<uint16_t>(&p[0]);
      const uint16_t nav = LoadLE<uint16_t>(&p[2]);
      const uint16_t ref = LoadLE<uint16_t>(&p[4]);
      const uint16_t max_ref = options_.generation == UbloxGeneration::kUblox6 ? 1 : 4;
      if (meas < 25 || nav < 1 || nav > 127 || ref > max_ref) return false;
      config_.meas_rate_ms = meas;
      config_.nav_rate = nav;
      config_.time_ref = ref;
      return true;
    }
    case 0x8A: {  // CFG-VALSET (u-blox 9+)
      if (options_.generation < UbloxGeneration::kUblox9) return false;
      if (p.size() < 4 || p[0] > 1 || (p[1] & 0x07) == 0) return false;
      std::vector<std::pair<uint32_t, uint64_t>> items;
      for (size_t at = 4; at < p.size();) {
        if (p.size() - at < 4) return false;
        const uint32_t key = LoadLE<uint32_t>(&p[at]);
        const size_t n = ubx::CfgKeyValueBytes(key);
        if (n == 0 || p.size() - at - 4 < n) return false;
        uint64_t v = 0;
        for (size_t k = 0; k < n; ++k) v |= uint64_t{p[at + 4 + k]} << (8 * k);
        items.emplace_back(key, v);
        at += 4 + n;
      }
      if (items.empty()) return false;
      // All or nothing, as the receiver does: check first, then apply.
      const uint32_t port_offset = my_port == ubx::kPortUart1   ? 0
                                   : my_port == ubx::kPortUart2 ? 1
                                   : my_port == ubx::kPortUsb   ? 2
                                                                : 99;
      for (const auto& [key, v] : items) {
        for (const MsgoutKey& m : kMsgoutKeys) {
          if (key == m.uart1_key + port_offset && v != 0 && Unsupported(m.cls, m.id)) return false;
        }
        if (IsBaudKey(key) && !IsSupportedBaud(static_cast<uint32_t>(v))) return false;
        if (key == ubx::cfg_key::kRateMeas && v < 25) return false;
      }
      for (const auto& [key, v] : items) {
        config_.valset[key] = v;
        if (key == ubx::cfg_key::kRateMeas) config_.meas_rate_ms = static_cast<uint16_t>(v);
        if (key == ubx::cfg_key::kRateNav) config_.nav_rate = static_cast<uint16_t>(v);
        if (key == ubx::cfg_key::kRateTimeref) config_.time_ref = static_cast<uint16_t>(v);
        if (const PortCfgKeys* mine = PortKeysOf(my_port); mine != nullptr) {
          if (key == mine->baudrate && v != config_.baud) {
            ScheduleBaud(static_cast<uint32_t>(v), answer_at);
          }
          const uint16_t bit = key == mine->outprot_ubx    ? ubx::kProtoUbx
                               : key == mine->outprot_nmea ? ubx::kProtoNmea
                                                           : 0;
          if (bit != 0) {
            config_.out_proto_mask = static_cast<uint16_t>(v != 0 ? config_.out_proto_mask | bit
                                                                  : config_.out_proto_mask & ~bit);
          }
        }
        for (const MsgoutKey& m : kMsgoutKeys) {
          if (key == m.uart1_key + port_offset) {
            config_.msg_rates[Key16(m.cls, m.id)] = static_cast<uint8_t>(v);
          }
        }
      }
      return true;
    }
    default:  // other CFG messages are accepted as they are (not modelled)
      return true;
  }
}

// ---- Transport (a): simulated byte stream ----

SimUbloxDevice::SimUbloxDevice(VirtualClock* clock, UbloxEmulatorOptions options, std::string name)
    : clock_(clock), emulator_(std::move(options)), stream_(clock, {}, std::move(name)) {
  stream_.set_on_write([this](std::span<const uint8_t> data, MonoTime now) {
    emulator_.OnHostBytes(data, now, stream_.baud());
  });
  emulator_.set_output([this](MonoTime arrival, std::vector<uint8_t> bytes) {
    stream_.Inject(AtFrameBoundary(arrival), std::move(bytes));
  });
}

void SimUbloxDevice::Play(const UbxChunkSource& source) {
  internal::UbxBoundaryTracker tracker;
  UbxChunk chunk;
  while (source(&chunk)) {
    tracker.Push(chunk.bytes);
    boundaries_.emplace_back(chunk.arrival.ns, tracker.at_boundary());
    stream_.Inject(chunk.arrival, std::move(chunk.bytes));
    chunk.bytes.clear();
  }
}

MonoTime SimUbloxDevice::AtFrameBoundary(MonoTime t) const {
  // The last chunk delivered at or before t (an answer injected at t comes after chunks of
  // equal time). If it leaves a frame half delivered, move to the chunk that completes it.
  for (;;) {
    auto it =
        std::upper_bound(boundaries_.begin(), boundaries_.end(), t.ns,
                         [](int64_t v, const std::pair<int64_t, bool>& b) { return v < b.first; });
    if (it == boundaries_.begin() || std::prev(it)->second) return t;
    auto done = std::find_if(it, boundaries_.end(), [](const auto& b) { return b.second; });
    if (done == boundaries_.end()) return MonoTime{boundaries_.back().first};  // truncated tail
    t = MonoTime{done->first};
  }
}

}  // namespace dgkit::hal
