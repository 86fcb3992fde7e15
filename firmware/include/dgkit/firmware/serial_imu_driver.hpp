// Serial IMU driver of dglogd (docs/dglogd.md, "Serial IMU (MMQ-G)"): a byte stream framed by
// common's table-driven serial frame decoder (a layout file: sync, length, fields, checksum), each
// valid frame logged verbatim as an `imu_raw` record (encoding frame_bytes) captured at the read
// that completed it. The MMQ-G layout shipped is ASSUMED (common/layouts/mmq-g.assumed.json); the
// header records the layout's name, status and the whole layout, so a log stays decodable when
// the vendor ICD corrects it.
//
// Checksum failures count as `checksum_errors`; a read error (unplug) is noted, the device is
// reopened every 100 ms, `reconnects` counted and the next record flagged `discontinuity`. When
// the layout has a counter field, a step other than +1 flags the record (`counter_gaps`) and
// counts the frames skipped as `drops` (`missed_frames`).
#pragma once

#include <memory>
#include <string>

#include "dgkit/common/serial_imu_frame.hpp"
#include "dgkit/firmware/driver.hpp"

namespace dgkit::firmware {

struct SerialImuDriverOptions {
  uint16_t source = 1;
  std::string layout_path;  // JSON layout (docs/imu-codecs.md §2)
  uint32_t baud = 460'800;
  int64_t read_timeout_ns = 50'000'000;
  int64_t reconnect_interval_ns = 100'000'000;
  // No byte for this long (after the first) is noted and the next frame flagged: the IMU sends
  // hundreds of frames a second. 0: not watched.
  int64_t silence_timeout_ns = 500'000'000;
};

class SerialImuDriver final : public Driver {
 public:
  SerialImuDriver(SerialImuDriverOptions options, hal::ByteStream* stream);

  std::string name() const override { return "imu"; }
  uint16_t source() const override { return options_.source; }
  log::RecordType record_type() const override { return log::RecordType::kImuRaw; }
  size_t ring_slots() const override { return 4096; }

  // Loads and validates the layout (the message names the file), sets the line speed.
  Status Configure(hal::Clock* clock) override;
  nlohmann::json Metadata() const override;
  void Run(DriverContext& ctx) override;

  struct Counters {
    uint64_t frames = 0;
    uint64_t checksum_errors = 0;
    uint64_t garbage_bytes = 0;
    uint64_t reconnects = 0;
    uint64_t counter_gaps = 0;   // frame counter steps other than +1 (the next record is flagged)
    uint64_t missed_frames = 0;  // frames those steps skipped (also the source's `drops`)
    uint64_t silences = 0;       // times no byte came for silence_timeout_ns (cable, power?)
  };
  const Counters& counters() const { return counters_; }

 private:
  SerialImuDriverOptions options_;
  hal::ByteStream* stream_;
  serial_imu::Layout layout_;
  std::string layout_json_;
  Counters counters_;
};

}  // namespace dgkit::firmware
