// dglogd --replay (docs/dglogd.md, "Replay"): the daemon's drivers and writer on the simulated
// HAL and a virtual clock, fed by a dgsim output directory or by a recorded log.
//
// From a dgsim directory (docs/dgsim.md §9): devices/imu_adis16488.bin (one 28-word sample per DR
// edge) behind the ADIS16488 register emulator, devices/gpio_edges.csv (DR, PPS, trigger, hot-shoe
// edges with their kernel times), devices/ublox.ubx with devices/ublox_chunks.csv (when the arrival
// time of each chunk is known) behind the u-blox emulator, and scenario.toml for DEC_RATE and the
// receiver model.
// From a log directory: imu_raw records become emulator samples at their DR capture times,
// gpio_event records edges, gnss_raw frames chunks arriving at their capture times.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dgkit/common/error.hpp"
#include "dgkit/hal/sim.hpp"

namespace dgkit::firmware {

struct ReplayLine {
  std::string name;  // "pps", "trigger", "hotshoe", ... (the config's gpio name)
  std::string role;  // "pps", "trigger", "hotshoe", "other"
  uint16_t line_id = 0;
  std::vector<hal::EdgeEvent> events;
};

struct ReplayInput {
  std::string path;    // the directory it came from
  std::string origin;  // "dgsim" or "log"
  MonoTime start;      // before the first event
  MonoTime end;        // the last event
  // IMU (ADIS16488)
  bool has_imu = false;
  uint16_t dec_rate = 0;
  hal::Adis16488Identity adis_identity;
  std::vector<hal::EdgeEvent> data_ready;
  std::vector<hal::Adis16488Emulator::Sample> adis_samples;
  // Serial IMU (MMQ-G): its byte stream in arrival chunks, and its frame layout
  bool has_serial_imu = false;
  std::string serial_imu_layout;
  uint32_t serial_imu_baud = 460'800;
  std::vector<hal::SimByteStream::Chunk> serial_imu_chunks;
  // GNSS: the u-blox byte stream in arrival chunks
  bool has_gnss = false;
  std::string gnss_model = "ublox8";  // "ublox6" or "ublox8"
  std::vector<hal::SimByteStream::Chunk> gnss_chunks;
  // GPIO input lines other than DR
  std::vector<ReplayLine> lines;
};

// Errors name the file and the line or byte offset.
Result<ReplayInput> LoadDgsimOutput(const std::string& dir);
Result<ReplayInput> LoadLogForReplay(const std::string& dir);
// Either, by what the directory holds (scenario.toml → dgsim; *.dglog → log).
Result<ReplayInput> LoadReplayInput(const std::string& dir);

}  // namespace dgkit::firmware
