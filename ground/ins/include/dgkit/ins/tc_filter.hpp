// Tightly coupled INS/GNSS (docs/ins.md, "Tightly coupled filter"): the loosely coupled filter's
// INS (alignment, mechanization, 36-element error state, RTS smoother) with the rover's raw GPS
// L1 observations double-differenced against a base station (ground/gnss's zero-difference model,
// dd_model.hpp) in place of GNSS positions: DD code and carrier phase rows predicted from the
// INS antenna position (lever arm applied), one float single-difference ambiguity per satellite
// in the filter, cycle slips from the loss-of-lock flags, outages and the INS-predicted phase
// innovation, LAMBDA fixing validated by the ratio test and the bootstrapped success rate and
// held as a constraint. Any number of double differences is an update (works with 2–3
// satellites). The smoother runs over the INS block (the ambiguities are constant parameters).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dgkit/common/error.hpp"
#include "dgkit/common/progress.hpp"
#include "dgkit/gnss/nav_store.hpp"
#include "dgkit/gnss/obs.hpp"
#include "dgkit/gnss/rtk.hpp"
#include "dgkit/ins/lc_filter.hpp"
#include "dgkit/io/imu_series.hpp"

namespace dgkit::ins {

struct TcOptions {
  // The INS part: noise, lever arm, smoothing, output. Its gnss_correlated_sigma_m and
  // gnss_correlation_s describe a position-domain error common to all DDs (carrier multipath
  // with ~1 min correlation); the position-measurement settings (σ floor, scale, χ² gate) are
  // not used.
  LcOptions ins;
  double elevation_mask_rad = 0.2617993877991494;  // 15°, at the rover
  // Zero-difference noise σ² = a² + b²/sin²(el) per receiver (RTKLIB's defaults, as rtk.hpp).
  double phase_sigma_a_m = 0.003;
  double phase_sigma_b_m = 0.003;
  double code_phase_ratio = 100.0;
  // DD code rows also in epochs whose phase rows all have held ambiguities (they add 10⁻⁴ of the
  // phase's weight and half the update's cost).
  bool code_when_fixed = false;
  double amb_init_sigma_cycles = 30.0;
  double amb_process_sigma_cycles = 1e-4;  // per epoch
  double max_outage_s = 1.0;               // a satellite absent longer restarts its ambiguity
  // Slip from the INS prediction: a phase DD innovation of a converged ambiguity (σ below
  // slip_test_max_sigma_cycles) beyond slip_gate_sigma σ and slip_min_m.
  double slip_gate_sigma = 6.0;
  double slip_min_m = 0.05;
  double slip_test_max_sigma_cycles = 1.0;
  // Fixing (gnss::PartialFix, drop the least precise): ratio and bootstrapped success rate of
  // the fixed set, both required for every fix.
  bool fix = true;
  double min_ratio = 3.0;
  double min_fix_success_rate = 0.999;
  int min_lock_epochs = 2;  // an ambiguity is fixed only after this many phase updates
  double hold_sigma_cycles = 0.01;
  double base_time_tolerance_s = 30.0;  // nearest base epoch within this (as rtk.hpp)
  double tropo_rel_humidity = 0.7;
  // The alignment's antenna positions: gnss::SolveRtkAll over the rover epochs up to this long
  // after the first movement faster than 3 m/s.
  double align_after_motion_s = 30.0;
  gnss::RtkOptions align_rtk;
};

struct TcInput {
  const gnss::ObsData* rover = nullptr;
  const gnss::ObsData* base = nullptr;
  Eigen::Vector3d base_r_e_m = Eigen::Vector3d::Zero();  // the base antenna phase centre, ECEF
  const gnss::NavStore* nav = nullptr;
  std::string rover_name, base_name;  // for messages
};

struct TcStats {
  uint64_t rover_epochs = 0;    // processed after the alignment
  uint64_t no_base = 0;         // without a base epoch within the tolerance
  uint64_t dd_epochs = 0;       // with at least one DD row used
  uint64_t phase_epochs = 0;    // with at least one DD phase row
  uint64_t fixed_epochs = 0;    // every DD phase row used had a held (fixed) ambiguity
  uint64_t few_sat_epochs = 0;  // DD updates with fewer than 4 satellites (2–3)
  uint64_t dd_phase_rows = 0, dd_code_rows = 0;
  uint64_t slips_lli = 0, slips_outage = 0, slips_jump = 0;
  uint64_t fixes = 0;            // LAMBDA fixes accepted (each holds one or more ambiguities)
  uint64_t fixes_refused = 0;    // ratio passed, success rate did not
  uint64_t align_solutions = 0;  // RTK solutions used by the alignment
  double clock_abs_max_s = 0;    // largest rover clock offset seen (the time tag correction)
  double fixed_ratio() const {
    return phase_epochs ? static_cast<double>(fixed_epochs) / static_cast<double>(phase_epochs)
                        : 0.0;
  }
};

struct TcResult {
  LcResult ins;  // trajectories and the INS statistics (gnss_used: DD epochs used)
  TcStats tc;
};

// The RTK solutions as LC position measurements: fixed, float and DGPS ones (single point left
// out), in strictly increasing time (a repeated epoch is dropped).
std::vector<GnssFix> GnssFixesFromRtk(const std::vector<gnss::PvtSolution>& solutions);

// Errors name the input: no overlap of rover, base and IMU (a base file from another day), no
// navigation data, no alignment.
Result<TcResult> RunTightlyCoupled(const io::ImuSeries& imu, const TcInput& input,
                                   const TcOptions& options, const ProgressFn& progress = {});

}  // namespace dgkit::ins
