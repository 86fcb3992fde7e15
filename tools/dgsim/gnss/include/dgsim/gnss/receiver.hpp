// dgsim GNSS: the simulated L1 C/A receiver - what it tracks and what it measures.
//
// Observation equations (metres; b = receiver clock bias, receiver minus GPS time; dts the
// satellite L1 clock = LNAV clock incl. relativistic term minus TGD):
//   P   = rho + c (b - dts) + I + T + MP_code + e_code
//   L   = (rho + c (b - dts) - I + T + MP_phase + e_phase) / lambda + N       (cycles)
//   D   = -(d rho/dt + c (b' - dts')) / lambda + e_doppler                    (Hz)
// rho is the geometric range from the satellite at its true transmission time (iterated, with
// the atmospheric delays) to the antenna at the true reception time, in the ECEF frame of the
// reception time (Earth rotation during the travel, "Sagnac"). The receiver measures at its own
// clock epochs T_k (integer ms, e.g. x.999 s for the u-blox 6): the true reception time is
// t = T_k - b. I: Klobuchar, T: Saastamoinen with Black & Eisner mapping. Noise sigmas scale with
// 1/sqrt(C/N0); multipath is a first-order Gauss-Markov process per satellite, scaled by
// elevation. Orbits and clocks are the broadcast ones (plus an optional constant per-satellite
// range bias that stands for broadcast orbit/clock error and is common to all receivers).
#pragma once

#include "dgsim/gnss/models.hpp"
#include "dgsim/gnss/nav.hpp"

#include <Eigen/Core>

#include <functional>
#include <map>
#include <vector>

namespace dgsim::gnss {

// The antenna phase centre at a GPS time.
struct AntennaState {
  Eigen::Vector3d r_e_m = Eigen::Vector3d::Zero();    // ECEF position
  Eigen::Vector3d v_e_mps = Eigen::Vector3d::Zero();  // ECEF velocity
  // Antenna boresight (unit, ECEF). Zero = along the local ellipsoid normal (level antenna).
  // On an aircraft it is -z of the body (FRD) frame: its tilt from the vertical is the bank
  // (and pitch) that drives body masking, cycle slips and outages.
  Eigen::Vector3d up_e = Eigen::Vector3d::Zero();
};
using AntennaTrajectory = std::function<AntennaState(GpsTime)>;

struct ReceiverClockConfig {
  double initial_bias_s = -0.9e-3;    // receiver minus GPS time at the first epoch
  double initial_drift = 5e-8;        // s/s (TCXO frequency offset; 15 m/s)
  double drift_random_walk = 1e-10;   // s/s per sqrt(s)
  double bias_random_walk_s = 2e-11;  // s per sqrt(s) (white frequency noise)
  // Epoch tags are integer milliseconds of receiver time, offset from the whole second by this
  // (u-blox 6 real data: x.999 s).
  double tag_offset_s = -1e-3;
  // When |bias - tag_offset| exceeds 1 ms the receiver steps its clock by 1 ms (code and phase
  // step together, as a millisecond clock reset).
  bool millisecond_resets = true;
};

struct ReceiverSignalConfig {
  double elevation_mask_deg = 5.0;  // tracking mask above the local horizon
  double cn0_zenith_dbhz = 49.0;    // C/N0 at zenith, boresight
  double cn0_horizon_dbhz = 33.0;   // C/N0 at 0 deg elevation
  // C/N0 = horizon + (zenith - horizon) sqrt(sin a), a = elevation above the antenna plane (the
  // antenna pattern: a tilted antenna loses gain toward the low wing); below `body_mask_deg`
  // above the antenna plane the airframe blocks the signal.
  double body_mask_deg = 5.0;
  double cn0_noise_db = 0.3;  // white scintillation of the reported C/N0
  double min_track_cn0_dbhz = 28.0;
};

struct ReceiverNoiseConfig {
  double code_sigma_m_at_45dbhz = 0.30;
  double code_correlation_s = 0.5;  // carrier-aided DLL: Gauss-Markov time constant
  double phase_sigma_cyc_at_45dbhz = 0.006;
  double doppler_sigma_hz_at_45dbhz = 0.04;
  double multipath_code_sigma_m = 0.20;  // at 15 deg elevation; scales with cos^2 el / cos^2 15
  double multipath_phase_sigma_m = 0.002;
  double multipath_correlation_s = 60.0;
};

struct SlipOutageConfig {
  double random_slip_rate_per_s = 2e-5;  // per tracked satellite
  double turn_tilt_deg = 30.0;           // tilt above which sharp-turn slips can occur
  double turn_slip_prob_per_s = 0.2;     // per satellite, while tilt > turn_tilt_deg
  double outage_tilt_deg = 45.0;         // tilt above which only `outage_max_sats` remain
  int outage_max_sats = 3;
  double reacquire_s = 2.0;  // time a lost satellite needs to be tracked again
  int max_slip_cycles = 20;
};

// The atmosphere the signals cross (common to all receivers of a scenario).
struct AtmosphereConfig {
  // Relative humidity of the standard atmosphere. The wet delay falls with height (~1.4 cm
  // zenith from the ground to 300 m at 0.7); RTKLIB's relative mode models only the
  // hydrostatic part, so this difference shows in its RTK heights (docs/dgsim.md §11).
  double relative_humidity = 0.7;
  double iono_scale = 1.0;  // true ionosphere = scale x Klobuchar
};

struct ReceiverConfig {
  double rate_hz = 5.0;
  ReceiverClockConfig clock;
  ReceiverSignalConfig signal;
  ReceiverNoiseConfig noise;
  SlipOutageConfig slips;
  uint64_t receiver_id = 0;     // separates the noise streams of different receivers
  AtmosphereConfig atmosphere;  // set by SimulateGnss from GnssSimConfig::atmosphere
  // Constant range bias per satellite standing for broadcast orbit + clock error; drawn from the
  // scenario seed only, so it is common to all receivers (it cancels in differences).
  double broadcast_range_error_sigma_m = 0.5;
};

// One satellite's measurement at an epoch.
struct SimObservation {
  int prn = 0;
  double pseudorange_m = 0;
  double carrier_cycles = 0;
  double doppler_hz = 0;
  double cn0_dbhz = 0;
  bool loss_of_lock = false;  // a slip or a new lock since the previous epoch
  double lock_time_s = 0;     // continuous carrier lock
  // Truth, for tests and for truth files.
  double range_m = 0, iono_m = 0, tropo_m = 0, sat_clock_m = 0, el_rad = 0, az_rad = 0;
};

struct SimEpoch {
  GpsTime tag;     // receiver time tag (what RXM-RAW/RINEX carry)
  GpsTime t_true;  // true GPS time of the measurement
  double clock_bias_s = 0, clock_drift = 0;
  double tilt_rad = 0;  // antenna boresight from the vertical
  bool outage = false;  // partial outage active
  AntennaState antenna;
  std::vector<SimObservation> obs;  // by PRN
};

class ReceiverSimulator {
 public:
  // `nav` must outlive the simulator. The seed gives every random process of this receiver.
  ReceiverSimulator(const NavData* nav, ReceiverConfig config, uint64_t seed);
  // Simulates the next epoch (tags advance by 1/rate from the first tag >= start).
  SimEpoch Next(const AntennaTrajectory& trajectory);
  // Sets the first epoch: the first receiver tag at or after `start`.
  void Start(GpsTime start);
  const ReceiverConfig& config() const { return config_; }

 private:
  struct SatTrack {
    bool tracking = false;
    double reacquire_at_s = -1e300;  // seconds since start
    double ambiguity_cycles = 0;
    double lock_time_s = 0;
    bool new_lock = true;
    double code_gm = 0, mp_code = 0, mp_phase = 0;
    Rng rng{0};
  };
  SatTrack& Track(int prn);

  const NavData* nav_;
  ReceiverConfig config_;
  uint64_t seed_;
  Rng clock_rng_;
  std::map<int, SatTrack> tracks_;
  std::map<int, double> sat_bias_m_;
  int64_t interval_ns_ = 200'000'000;
  GpsTime next_tag_;
  GpsTime start_;
  bool started_ = false;
  double bias_s_ = 0, drift_ = 0;
  double prev_time_s_ = 0;
};

// The signal path from a satellite to a receiver antenna at true reception time t_rx: transmit
// time iterated with the geometric range and the atmospheric delays, satellite position and
// velocity rotated into the ECEF frame of t_rx (Earth rotation during the travel).
struct SignalGeometry {
  double range_m = 0;         // geometric range
  double iono_m = 0;          // Klobuchar L1 group delay (phase advance has the opposite sign)
  double tropo_m = 0;         // Saastamoinen slant delay
  double sat_clock_m = 0;     // c * (LNAV clock incl. relativistic term - TGD) at transmit time
  double sat_clock_rate = 0;  // s/s
  double range_rate_mps = 0;  // d range / dt (LOS projection of the relative velocity)
  AzEl azel;
  Eigen::Vector3d los_e = Eigen::Vector3d::Zero();  // unit vector antenna -> satellite
  GpsTime t_tx;
};
SignalGeometry ComputeSignalGeometry(const NavHeader& header, const LnavEphemeris& eph,
                                     GpsTime t_rx, const Eigen::Vector3d& r_rx_e_m,
                                     const Eigen::Vector3d& v_rx_e_mps,
                                     const AtmosphereConfig& atmosphere = {});

// Common broadcast-error range bias of a satellite (same for every receiver of a seed).
double SatelliteRangeBiasM(uint64_t seed, int prn, double sigma_m);

// The PRNs present in the ephemerides.
std::vector<int> NavPrns(const NavData& nav);

}  // namespace dgsim::gnss
