// ADIS16488 driver of dglogd (docs/dglogd.md, "ADIS16488"): probes PROD_ID, reads the serial
// number and firmware revision for the log header, sets DEC_RATE and the data-ready pin, then reads
// one 28-word sample record per DR edge and logs it as `imu_raw` (register words), captured at the
// DR edge's kernel timestamp.
//
// Losses are counted, never silent: when the thread finds more than one DR edge queued, the older
// samples are gone (the device holds only the latest), and a SEQ_CNT step other than +1 means
// samples were missed; both add to the source's `drops` and flag the next record `discontinuity`.
// Samples with SYS_E_FLAG != 0 are logged as they are (the flags are in the record) and counted.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "dgkit/common/adis16488.hpp"
#include "dgkit/firmware/driver.hpp"

namespace dgkit::firmware {

struct Adis16488DriverOptions {
  uint16_t source = 1;
  uint16_t dec_rate = 0;                          // output rate 2460 / (dec_rate + 1) Hz
  uint8_t dr_pin = 2;                             // DIO1..DIO4
  hal::SpiWordTiming timing{4'000'000, 5, true};  // 29 x 9 us = 261 us: fits 2460 Hz
  // Max. wait for a DR edge before the thread checks for stop (and counts a DR timeout).
  int64_t dr_timeout_ns = 100'000'000;
  // No data-ready edge for this long (after the first) is noted and the next sample flagged.
  // 0: not watched.
  int64_t silence_timeout_ns = 500'000'000;
};

// 29 frames × (16 bits / speed + stall): the time one sample read holds the bus.
int64_t SampleReadDurationNs(const hal::SpiWordTiming& timing);

class Adis16488Driver final : public Driver {
 public:
  Adis16488Driver(Adis16488DriverOptions options, hal::SpiBus* spi, hal::EdgeEvents* data_ready);

  std::string name() const override { return "imu"; }
  uint16_t source() const override { return options_.source; }
  log::RecordType record_type() const override { return log::RecordType::kImuRaw; }
  // Half a second at the full 2460 Hz.
  size_t ring_slots() const override { return 2048; }

  Status Configure(hal::Clock* clock) override;
  nlohmann::json Metadata() const override;
  void Run(DriverContext& ctx) override;

  struct Counters {
    uint64_t samples = 0;
    uint64_t missed_dr = 0;    // DR edges whose sample could not be read in time
    uint64_t seq_gaps = 0;     // SEQ_CNT steps other than +1
    uint64_t error_flags = 0;  // samples with SYS_E_FLAG != 0
    uint64_t spi_errors = 0;   // failed transfers
    uint64_t dr_timeouts = 0;  // waits of dr_timeout_ns without an edge
    uint64_t silences = 0;     // times no edge came for silence_timeout_ns
  };
  const Counters& counters() const { return counters_; }  // after Run() returned

 private:
  // Runs a sequence and returns its read results (configuration only: allocates).
  Result<std::vector<uint16_t>> Exchange(const adis16488::SpiSequence& seq);

  Adis16488DriverOptions options_;
  hal::SpiBus* spi_;
  hal::EdgeEvents* data_ready_;
  uint16_t serial_number_ = 0, firmware_rev_ = 0, firmware_dm_ = 0, firmware_y_ = 0;
  // Hot path buffers, built once.
  std::vector<uint16_t> sample_tx_;
  std::vector<uint16_t> sample_rx_;
  Counters counters_;
};

}  // namespace dgkit::firmware
