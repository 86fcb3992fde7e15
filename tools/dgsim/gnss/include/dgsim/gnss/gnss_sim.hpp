// dgsim GNSS module - the public entry point (docs/dgsim.md §11).
//
// SimulateGnss() takes the antenna trajectory as a callback (GPS time -> ECEF position,
// velocity and boresight of the antenna phase centre) and a GnssSimConfig, and returns:
//   - the rover receiver's UBX byte stream: u-blox 6 (RXM-RAW + RXM-SFRB) or u-blox M8
//     (RXM-RAWX + RXM-SFRBX), plus NAV-PVT, TIM-TP and TIM-TM2, frame by frame with the GPS time
//     at which the receiver emits each frame;
//   - a static base station's RINEX 3.04 observation and navigation files;
//   - truth: per-epoch receiver clock, true measurement time, tracked satellites, PPS edges.
// Real broadcast ephemerides (a RINEX nav file, e.g. GEONET 2005-04-02) are time-shifted to the
// scenario epoch (ComputeNavTimeShift / ShiftNav); every random process derives from one seed.
#pragma once

#include "dgsim/gnss/lnav.hpp"
#include "dgsim/gnss/nav.hpp"
#include "dgsim/gnss/outputs.hpp"
#include "dgsim/gnss/receiver.hpp"

#include <dgkit/common/error.hpp>

#include <string>
#include <vector>

namespace dgsim::gnss {

enum class UbloxGeneration { kUblox6, kUbloxM8 };

// Defaults of a u-blox L1 receiver on an aircraft (low multipath) and of a geodetic base
// receiver on the ground (steered clock, more multipath).
ReceiverConfig DefaultRoverReceiver();
ReceiverConfig DefaultBaseReceiver();

struct GnssSimConfig {
  std::string nav_path;  // RINEX 2/3 navigation file with the real ephemerides
  GpsTime start, end;    // scenario span, GPS time
  uint64_t seed = 1;
  // Which instant of the real ephemerides is seen at `start`: seconds after
  // NavSourceReference() of the file (the geometry of that moment of the original date).
  double source_offset_s = 0;
  UbloxGeneration receiver = UbloxGeneration::kUblox6;
  ReceiverConfig rover = DefaultRoverReceiver();
  double nav_pvt_rate_hz = 1.0;  // 0 = no NAV-PVT; otherwise a divisor of rover.rate_hz
  double pvt_sigma_h_m = 1.0, pvt_sigma_v_m = 1.8, pvt_sigma_vel_mps = 0.05;
  bool tim_tp = true;
  double pps_quantization_s = 21e-9;  // the TIM-TP qErr range is +-half of it
  std::vector<GpsTime> event_times;   // true rising edges on EXTINT0 (TIM-TM2)
  double event_pulse_width_s = 1e-3;
  double event_sigma_s = 1e-8;
  bool simulate_base = true;
  Eigen::Vector3d base_r_e_m = Eigen::Vector3d::Zero();  // antenna phase centre of the base
  ReceiverConfig base = DefaultBaseReceiver();
  AtmosphereConfig atmosphere;  // humidity and ionosphere scale, for rover and base
  bool keep_epochs = true;      // keep the rover's SimEpochs (truth) in the result
};

struct UbxOut {
  GpsTime t_emit;  // when the receiver sends it (GPS time)
  uint8_t cls = 0, id = 0;
  std::vector<uint8_t> frame;  // a complete UBX frame
};

struct GnssSimStats {
  int rover_epochs = 0, base_epochs = 0;
  int rover_observations = 0;
  int slips = 0;          // loss-of-lock flags raised after the first lock of a satellite
  int outage_epochs = 0;  // epochs with fewer than 4 satellites
  int subframes = 0;
};

struct GnssSimResult {
  NavTimeShift shift;
  NavData nav;  // shifted and quantized: the truth orbits and clocks
  std::vector<UbxOut> rover_frames;
  std::string base_obs_rinex;
  std::string base_nav_rinex;
  std::vector<SimEpoch> rover_epochs;  // if keep_epochs
  std::vector<GpsTime> pps_edges;      // true PPS edges (nominal second + qErr)
  std::vector<GpsTime> pps_seconds;    // the whole second each edge (and its TIM-TP) stands for
  GnssSimStats stats;
  // All rover frames concatenated (the u-blox byte stream).
  std::vector<uint8_t> RoverStream() const;
};

// The earliest toe of the file rounded up to the whole hour (GEONET 30400920.05n:
// 2005-04-02 00:00:00 GPST): the origin of GnssSimConfig::source_offset_s.
GpsTime NavSourceReference(const NavData& nav);

// Runs the simulation. Errors (unreadable nav file, no ephemeris at the scenario epoch, bad
// configuration) come back as a one-line Status naming the file or the setting.
Result<GnssSimResult> SimulateGnss(const GnssSimConfig& config, const AntennaTrajectory& rover);

// Writes bytes or text to a file (one-line error naming the file).
Status WriteFile(const std::string& path, const std::string& text);
Status WriteFile(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace dgsim::gnss
