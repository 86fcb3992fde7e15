// A u-blox receiver emulator (docs/hal.md, "u-blox emulator"): what dglogd's u-blox driver talks
// to in replay and in the real-serial tests.
//
// The core (UbloxEmulator) is transport-independent: it takes the bytes the host writes, frames
// them with ubx::Framer, answers every CFG message (CFG-PRT, CFG-MSG, CFG-RATE, CFG-VALSET and
// any other CFG id) with ACK-ACK or ACK-NAK as a receiver does, answers MON-VER polls, applies
// baud changes after the ACK, records the configuration, and can be told to misbehave (NAK the
// n-th message of a class/id, drop the ACK of the m-th, ignore what the host sends at a wrong
// baud). The measurement stream is played from a UbxChunkSource (a dgsim stream, a recorded
// capture cut into timed chunks, or any callback).
//
// Two transports:
//   - SimUbloxDevice: a SimByteStream on the virtual clock (replay): host writes reach the core
//     through the stream's write callback, answers and measurement chunks are Inject()ed.
//   - PtyUbloxDevice: a real pseudo-terminal; the emulator runs on a thread on the master side in
//     real time and the driver opens the slave (through a stable symlink) with TermiosStream.
//     Unplug() closes the master (the driver sees a hang-up), Replug() makes a new one.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "dgkit/common/error.hpp"
#include "dgkit/common/time.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/hal/sim.hpp"

namespace dgkit::hal {

// ---- Measurement streams ----

// Bytes that reach the host at `arrival` (logger clock, the time of the read that returns them).
struct UbxChunk {
  MonoTime arrival;
  std::vector<uint8_t> bytes;
};
// The next chunk in arrival order (times non-decreasing); false at the end of the stream.
using UbxChunkSource = std::function<bool(UbxChunk* chunk)>;

// A byte stream cut into timed pieces: piece k is bytes[offset, offset + length), arriving at
// `arrival`. Pieces are contiguous from offset 0 and cover every byte.
struct UbxRecording {
  struct Piece {
    uint64_t offset = 0;
    uint64_t length = 0;
    MonoTime arrival;
  };
  std::vector<uint8_t> bytes;
  std::vector<Piece> pieces;
};

// A UBX byte file and its chunk CSV (dgsim's devices/ublox.ubx and devices/ublox_chunks.csv):
// header `offset,length,mono_ns`, then one line per chunk; offsets contiguous from 0, lengths > 0,
// times non-decreasing, covering the whole file. Errors name the file and line.
Result<UbxRecording> LoadUbxRecording(const std::string& ubx_path, const std::string& chunks_csv);
// The same for a dgsim output directory: DIR/devices/ublox.ubx + DIR/devices/ublox_chunks.csv.
Result<UbxRecording> LoadDgsimUbloxStream(const std::string& dgsim_dir);
// Any bytes (e.g. a recorded capture) cut into pieces of `chunk_bytes` (the last may be shorter),
// the first arriving at `first`, then one every `period_ns`.
UbxRecording EvenlySpacedRecording(std::vector<uint8_t> bytes, size_t chunk_bytes, MonoTime first,
                                   int64_t period_ns);
// A source playing the recording's pieces in order.
UbxChunkSource RecordingSource(UbxRecording recording);
// A source playing chunks already loaded for a SimByteStream (e.g. dglogd's replay input).
UbxChunkSource ChunksSource(std::vector<SimByteStream::Chunk> chunks);

// ---- The core ----

enum class UbloxGeneration : uint8_t { kUblox6 = 6, kUblox8 = 8, kUblox9 = 9 };

struct UbloxEmulatorOptions {
  UbloxGeneration generation = UbloxGeneration::kUblox8;
  // MON-VER contents (NUL-padded to 30 / 10 / 30 bytes on the wire).
  std::string sw_version = "ROM CORE 3.01 (107888)";
  std::string hw_version = "00080000";
  std::vector<std::string> extensions = {"FWVER=SPG 3.01", "PROTVER=18.00"};
  // The port the host is connected to (CFG-PRT port ids): 1 UART1, 2 UART2, 3 USB. The
  // 3-byte CFG-MSG form and the VALSET message-output keys of this port set the rates.
  uint8_t port_id = 1;
  uint32_t initial_baud = 9600;  // the power-on speed of the UART (u-blox default)
  // Time from the end of a host message to the arrival of the answer at the host.
  int64_t response_delay_ns = 2'000'000;
  // A UART at a different speed than the host's reads noise: what the host sends then is
  // ignored (counted in ignored_bytes), what the emulator answers arrives as zero bytes.
  // Not applied on USB (port 3) or when the transport does not know the host's speed.
  bool ignore_wrong_baud = true;
  // Messages a CFG-MSG (or VALSET output key) may not enable: NAKed (a model without them).
  std::vector<std::pair<uint8_t, uint8_t>> unsupported_messages;

  // The identities of the receivers dgkit meets (sw/hw versions as MON-VER reports them).
  static UbloxEmulatorOptions Ublox6();   // "6.02 (36023)", "00040007", protocol 12-14
  static UbloxEmulatorOptions UbloxM8();  // "ROM CORE 3.01 (107888)", "00080000"
  // u-blox 9 (ZED-F9P): CFG-VALSET; the version strings are examples, not a given firmware's.
  static UbloxEmulatorOptions UbloxF9();
};

// The receiver's configuration as the host's messages left it.
struct UbloxEmulatorConfig {
  uint32_t baud = 9600;
  uint16_t in_proto_mask = 0x0007;   // UBX | NMEA | RTCM2 (power-on)
  uint16_t out_proto_mask = 0x0003;  // UBX | NMEA (power-on)
  uint16_t meas_rate_ms = 1000;
  uint16_t nav_rate = 1;
  uint16_t time_ref = 1;                  // 0 UTC, 1 GPS
  std::map<uint16_t, uint8_t> msg_rates;  // (class << 8 | id) -> rate on the host's port
  std::map<uint32_t, uint64_t> valset;    // every CFG-VALSET key ever set (RAM layer)
  uint8_t message_rate(uint8_t cls, uint8_t id) const {
    const auto it = msg_rates.find(static_cast<uint16_t>(cls << 8 | id));
    return it == msg_rates.end() ? 0 : it->second;
  }
};

// One message the emulator received, and what it did with it.
struct UbloxEmulatorEvent {
  enum class Outcome : uint8_t {
    kAck,          // ACK-ACK sent (after the answer, for a poll of a CFG message)
    kNak,          // ACK-NAK sent (invalid, unsupported, or injected)
    kAckDropped,   // applied, but the ACK was never sent (injected fault)
    kAnswered,     // a poll answered (MON-VER)
    kNotAnswered,  // a message that gets no answer (CFG-RST, polls of unknown messages)
  };
  MonoTime time;
  uint8_t cls = 0, id = 0;
  size_t payload_bytes = 0;
  Outcome outcome = Outcome::kAck;
  bool injected = false;  // the outcome came from fault injection
};

struct UbloxEmulatorCounters {
  uint64_t messages = 0;         // well-formed UBX messages received
  uint64_t acks = 0, naks = 0;   // sent
  uint64_t acks_dropped = 0;     // by fault injection
  uint64_t polls_answered = 0;   // MON-VER and CFG polls
  uint64_t ignored_bytes = 0;    // host bytes received at a wrong baud
  uint64_t garbage_bytes = 0;    // host bytes outside any good frame
  uint64_t checksum_errors = 0;  // host frames with a bad checksum
};

class UbloxEmulator {
 public:
  // Where the emulator's answers go: `bytes` reach the host at `arrival` (the transport delivers
  // them, in call order among equal times).
  using Output = std::function<void(MonoTime arrival, std::vector<uint8_t> bytes)>;

  explicit UbloxEmulator(UbloxEmulatorOptions options = {});
  const UbloxEmulatorOptions& options() const { return options_; }
  void set_output(Output output);

  // The host wrote `bytes` at `now`, its line set to `host_baud` (0: unknown, or USB).
  void OnHostBytes(std::span<const uint8_t> bytes, MonoTime now, uint32_t host_baud);
  // The UART speed at `now` (a baud change takes effect when its ACK has arrived).
  uint32_t BaudAt(MonoTime now);
  // True when the host's line speed does not match the receiver's (bytes become noise).
  bool BaudMismatch(MonoTime now, uint32_t host_baud);
  // Power loss: back to the power-on configuration (baud, rates, protocols); faults are kept.
  void PowerCycle();

  // Fault injection, counted per (class, id) from 1 over the whole life of the emulator: the
  // n-th CFG message of that class/id received (at the right baud, with a good checksum) is
  // NAKed and not applied; the ACK of the m-th is dropped (the message is applied).
  void NakNth(uint8_t cls, uint8_t id, int n);
  void DropAckNth(uint8_t cls, uint8_t id, int m);

  UbloxEmulatorConfig config() const;
  std::vector<UbloxEmulatorEvent> events() const;
  UbloxEmulatorCounters counters() const;

 private:
  void OnMessage(const ubx::Frame& frame, MonoTime now);
  // Validates and applies a CFG message (a poll: sends the answer); false = NAK.
  bool ApplyCfg(uint8_t id, std::span<const uint8_t> payload, MonoTime answer_at);
  void Send(MonoTime arrival, uint8_t cls, uint8_t id, std::span<const uint8_t> payload);
  void SendAck(MonoTime arrival, bool ack, uint8_t cls, uint8_t id);
  void SendMonVer(MonoTime arrival);
  void ScheduleBaud(uint32_t baud, MonoTime at);
  bool Unsupported(uint8_t cls, uint8_t id) const;

  UbloxEmulatorOptions options_;
  mutable std::mutex mu_;
  Output output_;
  ubx::Framer framer_;
  uint64_t framer_checksum_errors_ = 0;
  uint64_t framer_garbage_ = 0;
  UbloxEmulatorConfig config_;
  uint32_t pending_baud_ = 0;
  int64_t pending_baud_at_ = 0;
  std::map<uint16_t, int> received_;          // (cls << 8 | id) -> CFG messages seen
  std::map<uint16_t, std::vector<int>> nak_;  // (cls << 8 | id) -> which to NAK
  std::map<uint16_t, std::vector<int>> drop_;
  std::vector<UbloxEmulatorEvent> events_;
  UbloxEmulatorCounters counters_;
};

// ---- Transport (a): the simulated byte stream (virtual clock) ----

// A SimByteStream with the emulator behind it. The driver gets stream(); its writes reach the
// emulator at the virtual time of the write, with the stream's baud as the host's line speed.
class SimUbloxDevice {
 public:
  SimUbloxDevice(VirtualClock* clock, UbloxEmulatorOptions options = {},
                 std::string name = "ublox-sim");
  SimByteStream* stream() { return &stream_; }
  UbloxEmulator& emulator() { return emulator_; }
  // Schedules every chunk of the source on the stream at its arrival time (all of them now: the
  // stream must know its future bytes to tell when it is exhausted). The source must end. The
  // emulator's answers are placed between the source's UBX frames, never inside one: an answer
  // due while a frame is half delivered arrives with the chunk that completes that frame.
  void Play(const UbxChunkSource& source);
  uint64_t chunks_played() const { return boundaries_.size(); }

 private:
  MonoTime AtFrameBoundary(MonoTime t) const;
  VirtualClock* clock_;
  UbloxEmulator emulator_;
  SimByteStream stream_;
  // Per played chunk: arrival, and whether the stream is between frames after it.
  std::vector<std::pair<int64_t, bool>> boundaries_;
};

// ---- Transport (b): a real pseudo-terminal (real time) ----

struct PtyUbloxCounters {
  uint64_t chunks_sent = 0;
  uint64_t chunks_lost = 0;  // due while unplugged, or refused by a full slave queue
  uint64_t bytes_from_host = 0;
  uint64_t bytes_to_host = 0;
  uint64_t unplugs = 0, replugs = 0;
};

class PtyUbloxDevice {
 public:
  // Creates a pty, makes `link_path` a symlink to its slave (the device node the driver opens;
  // an existing link is replaced) and starts the emulator thread on the master. The source's
  // chunks are sent in real time: chunk k at start + delay_ns + (arrival_k - arrival_0) / speed.
  static Result<std::unique_ptr<PtyUbloxDevice>> Start(UbloxEmulatorOptions options,
                                                       std::string link_path,
                                                       UbxChunkSource source = {},
                                                       double speed = 1.0, int64_t delay_ns = 0);
  ~PtyUbloxDevice();  // stops the thread, closes the pty, removes the link
  PtyUbloxDevice(const PtyUbloxDevice&) = delete;
  PtyUbloxDevice& operator=(const PtyUbloxDevice&) = delete;

  const std::string& path() const { return link_path_; }
  // Unplug: closes the master side (the driver's reads fail with a hang-up) and removes the
  // link (opening it fails) until Replug(). Chunks due meanwhile are lost.
  Status Unplug();
  // A new pty behind the same link. power_cycle: the receiver also lost its configuration
  // (a USB receiver unplugged), else it kept it (a UART cable pulled).
  Status Replug(bool power_cycle = false);
  bool plugged() const { return plugged_.load(); }
  // MonotonicNow() when the last Replug() began to make the link appear (before the pty exists).
  MonoTime replugged_at() const;
  // True once every chunk of the source has been sent (or lost).
  bool source_done() const { return source_done_.load(); }
  UbloxEmulator& emulator() { return emulator_; }
  PtyUbloxCounters counters() const;

 private:
  struct Impl;
  PtyUbloxDevice(UbloxEmulatorOptions options, std::string link_path);
  void Loop();
  Status OpenPty();  // thread or constructor: new master/slave, link
  void ClosePty();   // closes both, removes the link
  Status Command(int cmd, bool arg);

  UbloxEmulator emulator_;
  std::string link_path_;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
  std::atomic<bool> plugged_{false};
  std::atomic<bool> source_done_{false};
};

}  // namespace dgkit::hal
