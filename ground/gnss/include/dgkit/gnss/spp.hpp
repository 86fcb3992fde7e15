// Single point positioning from GPS L1 code (docs/gnss.md, "Single point positioning"): weighted
// least squares of position and receiver clock per epoch, a chi-square test of the weighted
// residuals with RAIM-style exclusion of the worst satellites, and the velocity and clock drift
// from Doppler.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dgkit/common/error.hpp"
#include "dgkit/common/progress.hpp"
#include "dgkit/gnss/models.hpp"
#include "dgkit/gnss/nav_store.hpp"
#include "dgkit/gnss/obs.hpp"

namespace dgkit::gnss {

// RTKLIB's solution quality codes, which the .pos files carry.
enum class SolutionQuality : uint8_t {
  kNone = 0,
  kFix = 1,
  kFloat = 2,
  kSbas = 3,
  kDgps = 4,
  kSingle = 5,
  kPpp = 6
};

struct SppOptions : MeasurementModelOptions {
  int max_iterations = 10;
  bool raim = true;  // exclude satellites until the chi-square test passes
  int raim_max_exclusions = 2;
  double max_gdop = 30.0;
  bool velocity = true;            // Doppler velocity when Doppler is present
  double doppler_sigma_mps = 0.1;  // range-rate noise at zenith (elevation-scaled like code)
};

// One satellite's part in a solution.
struct SatResidual {
  SatId sat;
  AzEl azel;
  double residual_m = 0;  // observed - predicted code after the final iteration
  double sigma_m = 0;
  bool used = false;           // in the final solution
  bool raim_excluded = false;  // removed by the chi-square test
};

struct PvtSolution {
  GpsTime t_tag;  // receiver time tag of the epoch
  GpsTime t;      // the epoch in GPS time: t_tag - receiver clock offset (as RTKLIB reports it)
  SolutionQuality quality = SolutionQuality::kNone;
  Eigen::Vector3d r_e_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_r_e_m2 = Eigen::Matrix3d::Zero();
  double clock_bias_m = 0;  // c * receiver clock offset
  bool has_velocity = false;
  Eigen::Vector3d v_e_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_v_e = Eigen::Matrix3d::Zero();
  double clock_drift_mps = 0;
  int num_sats = 0;
  double gdop = 0, pdop = 0;
  double chi2 = 0;              // sum of squared weighted residuals
  int dof = 0;                  // number of satellites - 4
  double age_s = 0, ratio = 0;  // differential age and AR ratio (0 for single point)
  std::vector<SatResidual> sats;
};

// Why an epoch has no solution (counted by SolveSinglePointAll).
struct SppRunStats {
  uint64_t epochs = 0;
  uint64_t solutions = 0;
  uint64_t too_few_satellites = 0;  // fewer than 4 usable after mask, health, ephemeris
  uint64_t not_converged = 0;
  uint64_t chi2_rejected = 0;  // the test failed even after RAIM exclusions
  uint64_t gdop_rejected = 0;
  uint64_t raim_exclusions = 0;  // satellites excluded in solutions that passed
  uint64_t no_ephemeris = 0;     // satellite-epochs without an ephemeris
  uint64_t unhealthy = 0;        // satellite-epochs with a non-zero health word
};

// One epoch. `r_prior` (an ECEF position, e.g. the previous solution) starts the iteration;
// otherwise it starts at the Earth's centre. Errors name the reason (too few satellites, chi-square
// test failed, ...).
Result<PvtSolution> SolveSinglePoint(const ObsEpoch& epoch, const NavStore& nav,
                                     const SppOptions& options,
                                     const Eigen::Vector3d* r_prior = nullptr,
                                     SppRunStats* stats = nullptr);
// Every epoch, each started from the previous solution; epochs without a solution are left out.
// `progress` (optional) is called with the epochs done and the total.
std::vector<PvtSolution> SolveSinglePointAll(const ObsData& obs, const NavStore& nav,
                                             const SppOptions& options,
                                             SppRunStats* stats = nullptr,
                                             const ProgressFn& progress = {});
// A rough receiver position for a RINEX header: the median of the solutions of up to 50 epochs
// spread over the data; nullopt when none solves.
std::optional<Eigen::Vector3d> ApproximatePosition(const ObsData& obs, const NavStore& nav,
                                                   const SppOptions& options);

// Upper 0.1 % point of the chi-square distribution with `dof` degrees of freedom.
double ChiSquare999(int dof);

}  // namespace dgkit::gnss
