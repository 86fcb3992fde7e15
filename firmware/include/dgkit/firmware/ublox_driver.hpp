// u-blox driver of dglogd (docs/dglogd.md, "u-blox driver"): configures the receiver (port baud,
// measurement rate, raw measurement + navigation + timing messages), checking every ACK with
// retries, polls MON-VER for the log header, then logs every UBX frame verbatim as a `gnss_raw`
// record captured at the read that completed it. Survives unplugs: reopens the device every
// reconnect_interval, logs the gap, restores the baud (and the configuration) and flags the next
// record `discontinuity`.
//
// Configuration sequence (configure = true):
//   1. CFG-PRT (u-blox 6/8) or CFG-VALSET port keys (u-blox 9) at initial_baud: UBX output only,
//      the port at `baud`; the line switches once the ACK is in. On an ACK timeout the retry
//      alternates the line between the old and the new speed (the receiver may have switched
//      with its ACK lost, or may already run at `baud` from an earlier start).
//   2. MON-VER poll: software/hardware version and extensions for the metadata.
//   3. CFG-RATE (1000 / rate_hz ms, GPS time) and CFG-MSG rate 1 on this port for RXM-RAW +
//      RXM-SFRB (u-blox 6) or RXM-RAWX + RXM-SFRBX (u-blox 8), NAV-PVT, TIM-TP, TIM-TM2;
//      u-blox 9: one CFG-VALSET with the rate and message-output keys.
// Every message waits for the ACK-ACK/ACK-NAK of its class/id (ack_timeout_ns); a timeout is
// retried up to 3 times, a NAK once; then Configure fails with one line naming the device and
// the message ("gnss (/dev/ttyS1): CFG-MSG RXM-RAWX: NAK after 2 tries"). NAV-PVT on a u-blox 6
// is optional (the message came with u-blox 7): its NAK is recorded in the metadata, not fatal.
//
// Frames that arrive while configuring are kept (up to 1024) and logged first by Run(); the
// answers to the configuration (ACK/NAK of the message waited for, MON-VER) are not logged as
// gnss_raw records: the configuration outcome is in the metadata and in notes.
//
// Waits use the clock passed to Configure() and DriverContext::clock. Configure() waits for
// answers on the clock, so in replay its caller must be a participant of the VirtualClock (as
// RunLogger's thread is while it configures the drivers).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dgkit/common/ubx.hpp"
#include "dgkit/firmware/config.hpp"
#include "dgkit/firmware/driver.hpp"

namespace dgkit::firmware {

struct UbloxDriverOptions {
  uint16_t source = 2;
  GnssModel model = GnssModel::kUblox8;
  GnssPort port = GnssPort::kUart1;
  uint32_t initial_baud = 9600;  // the receiver's speed before CFG-PRT (u-blox power-on default)
  uint32_t baud = 115200;        // the speed it is set to (and the line speed if !configure)
  uint32_t rate_hz = 10;         // measurement rate
  bool configure = true;         // false: touch nothing, only poll MON-VER (not fatal if silent)
  // u-blox: "an ACK is sent as soon as possible but at least within one second".
  int64_t ack_timeout_ns = 1'000'000'000;
  int64_t read_timeout_ns = 50'000'000;         // <= 100 ms: Run sees stop() this soon
  int64_t reconnect_interval_ns = 100'000'000;  // Reopen() retry period while unplugged
  // No byte for this long (after the first) is noted and the next frame flagged: a receiver
  // sends every second at least. 0: not watched.
  int64_t silence_timeout_ns = 2'000'000'000;
  bool reconfigure_after_reconnect = true;  // a replugged receiver may have lost its setup
  int64_t garbage_note_interval_ns = 10'000'000'000;  // at most one garbage note this often
  size_t ring_slots = 1024;  // large slots: > 10 s of a 10 Hz u-blox 8 stream
};

// The driver options of a [gnss] config table.
UbloxDriverOptions UbloxDriverOptionsFromConfig(const GnssConfig& config);

class UbloxDriver final : public Driver {
 public:
  UbloxDriver(UbloxDriverOptions options, hal::ByteStream* stream);

  std::string name() const override { return "gnss"; }
  uint16_t source() const override { return options_.source; }
  log::RecordType record_type() const override { return log::RecordType::kGnssRaw; }
  bool large_records() const override { return true; }
  size_t ring_slots() const override { return options_.ring_slots; }

  Status Configure(hal::Clock* clock) override;
  nlohmann::json Metadata() const override;
  void Run(DriverContext& ctx) override;

  struct Counters {
    uint64_t frames = 0;  // emitted as records (including those held from Configure)
    uint64_t frame_bytes = 0;
    uint64_t garbage_bytes = 0;    // bytes outside good UBX frames (NMEA, noise, damaged frames)
    uint64_t checksum_errors = 0;  // also in SourceStats::checksum_errors
    uint64_t read_errors = 0;      // failed reads (device lost)
    uint64_t reconnects = 0;       // also in SourceStats::reconnects
    uint64_t reopen_failures = 0;  // Reopen() attempts that failed while the device was absent
    uint64_t ack_timeouts = 0;     // configuration retries after a missing ACK
    uint64_t naks = 0;             // ACK-NAKs received
    uint64_t held_frames = 0;      // frames received during Configure() and logged by Run()
    uint64_t held_dropped = 0;     // beyond the hold limit (counted as drops)
    uint64_t reconfigure_failures = 0;
    int64_t last_gap_ns = 0;  // length of the last unplug, loss to reopen
    uint64_t silences = 0;    // times no byte came for silence_timeout_ns (cable, power?)
  };
  const Counters& counters() const { return counters_; }  // after Run() returned

 private:
  enum class Phase { kConfigure, kRun };
  enum class Wait { kAck, kNak, kAnswer, kTimeout, kLost };
  struct Command {
    std::string what;  // "CFG-MSG RXM-RAWX"
    std::vector<uint8_t> frame;
    uint8_t cls = 0, id = 0;
    uint32_t switch_baud = 0;  // set the line to this speed once ACKed (0: no change)
    bool optional = false;     // NAK tolerated (recorded)
  };

  std::string Device() const;  // "gnss (/dev/ttyS1)"
  std::vector<Command> Commands() const;
  Status RunConfiguration(Phase phase, DriverContext* ctx);
  Status Transact(const Command& cmd, Phase phase, DriverContext* ctx);
  Status PollMonVer(Phase phase, DriverContext* ctx, int max_timeouts);
  // Reads and frames until a frame `match` accepts (returns kAck/kNak/kAnswer for it) or the
  // deadline; other frames are delivered (held or emitted).
  template <typename Match>
  Wait WaitFor(Match&& match, MonoTime deadline, Phase phase, DriverContext* ctx);
  void Deliver(const ubx::Frame& f, Phase phase, DriverContext* ctx);
  void AccountFramer(DriverContext* ctx);
  Status SetLineBaud(uint32_t baud);
  void OnLost(DriverContext& ctx, MonoTime at, const std::string& why);
  void TryReconnect(DriverContext& ctx);
  void MaybeNoteGarbage(DriverContext& ctx, MonoTime now, bool final);

  UbloxDriverOptions options_;
  hal::ByteStream* stream_;
  hal::Clock* clock_ = nullptr;
  ubx::Framer framer_;
  uint64_t framer_checksum_seen_ = 0, framer_garbage_seen_ = 0, framer_oversize_seen_ = 0;
  uint64_t pending_checksum_errors_ = 0;  // from Configure, added to the stats by Run
  std::vector<uint8_t> read_buf_;
  MonoTime last_capture_;
  uint32_t line_baud_ = 0;
  bool connected_ = true;
  bool lost_during_wait_ = false;
  std::string lost_reason_;
  MonoTime lost_at_;
  MonoTime next_reopen_;
  bool discontinuity_ = false;
  struct Held {
    MonoTime capture;
    std::vector<uint8_t> frame;
  };
  std::vector<Held> held_;
  // Identification and configuration outcome, for the metadata.
  bool configured_ = false;
  std::string sw_version_, hw_version_;
  std::vector<std::string> extensions_;
  std::string mon_ver_error_;
  std::vector<std::string> enabled_, refused_;
  MonoTime last_garbage_note_;
  uint64_t garbage_noted_ = 0;
  Counters counters_;
};

}  // namespace dgkit::firmware
