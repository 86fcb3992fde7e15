// System calibration from a calibration flight (docs/calib.md §4-6): lever arm r_b_cam, boresight
// R_bore and exposure delay Δt from the POS (interpolated, taken into the m frame by
// pos::MapFrame), the camera events (image_events.hpp) and the EOPs of the calibration images
// (photo, m frame, with their covariance). Three estimators:
//   traditional  the paper's eqs. 4-5 at t_trigger (Δt = 0): per-image values, mean and spread;
//   paper        the paper's eqs. 10-11: linear least squares, 8 unknowns (r, quaternion, Δt),
//                first order in Δt (r + v_b·Δt, q + ½Δt·[0, ω_b]⊗q);
//   rigorous     Ceres nonlinear least squares, the POS interpolated exactly at t_trigger + Δt,
//                boresight on SO(3) as a local rotation vector, weights from the EOP covariance,
//                the POS covariance and the exposure jitter, Huber loss then outlier rejection,
//                the full 7 × 7 covariance, the observability check, the hot-shoe comparison.
// The summary (JSON, text table) is built here; `dgkit calibrate` only parses options.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dgkit/calib/calibration_file.hpp"
#include "dgkit/calib/image_events.hpp"
#include "dgkit/common/error.hpp"
#include "dgkit/common/rotation.hpp"
#include "dgkit/pos/map_frame.hpp"
#include "dgkit/pos/trajectory.hpp"

namespace dgkit::calib {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix7d = Eigen::Matrix<double, 7, 7>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// One EOP of a calibration image with its covariance, order [ω φ κ (rad), X Y Z (m)] as `dgkit
// ba` writes it (its JSON `eops[].covariance`), or diagonal from the CSV's sd columns.
struct CalibrationEop {
  std::string image_id;
  Eigen::Vector3d C_m = Eigen::Vector3d::Zero();
  rot::OmegaPhiKappa opk;  // R_c_m = Rx(ω)·Ry(φ)·Rz(κ)
  Matrix6d cov = Matrix6d::Zero();
  bool full_covariance = false;  // from the JSON (else the sd columns)
  int line = 0;
};

// Reads the EOP CSV (photo::ReadEopsCsv) with its sd_* columns; with ba_json (`dgkit ba --json`)
// non-empty, the full 6 × 6 covariance of every image from its `eops[].covariance` (an image of
// the CSV missing from the JSON is an error). Without either σ: an error naming the file.
Result<std::vector<CalibrationEop>> ReadCalibrationEops(const std::string& eops_csv,
                                                        const std::string& ba_json);

// The nominal mounting (the payload file's [camera]): the start values, and priors when
// `use_prior` (σ per axis).
struct NominalMounting {
  Eigen::Vector3d r_b_cam_m = Eigen::Vector3d::Zero();
  rot::OmegaPhiKappa boresight;
  double r_b_cam_sigma_m = 0.05;
  double boresight_sigma_rad = rot::DegToRad(5.0);
  bool use_prior = true;
};

struct CalibrationInput {
  std::string flight;  // free text for the outputs (a log directory)
  std::string pos_file, events_file, eops_file;
  const pos::Trajectory* pos = nullptr;
  pos::MapFrame frame;
  std::vector<ImageEvent> events;
  std::vector<CalibrationEop> eops;
  NominalMounting nominal;
};

struct CalibrationOptions {
  bool traditional = true, paper = true, rigorous = true;
  double huber_k = 4.0;          // Huber at this norm of the whitened 6-vector of one image
  double outlier_chi2 = 22.458;  // χ²(6) at 99.9 %: an image whose whitened norm² exceeds it
  int max_outlier_passes = 5;    // re-solve without the flagged images until the flags settle
  // σ of the per-image exposure delay (jitter). Unset: the spread of the hot-shoe delays when
  // there are at least 3, else 0.
  std::optional<double> exposure_jitter_s;
  std::optional<double> hotshoe_latency_s;  // hot-shoe edge after mid-exposure; unset: unknown
  // Correlation times of the POS errors between images (exp(-|Δt|/τ); 0: independent): position
  // and velocity in n, attitude in b (docs/calib.md §4.3).
  double pos_correlation_s = 60;
  // Roll and pitch (about the body x, y axes): a tilt from the accelerometer-bias residual,
  // constant in b over a flight. Heading (about body z): corrected by the GNSS through the
  // horizontal accelerations of turns and gusts, it wanders with a correlation time of seconds
  // to tens of seconds — 15 s is the integral time of the POS heading error against dgsim's truth
  // on calibration seeds 1-10 (autocorrelation 0.61 / 0.29 / 0.10 at 10 / 20 / 30 s; docs/calib.md
  // §4.3), so its mean over a flight is much smaller than its σ, unlike the tilt's.
  double att_correlation_s = 3600;
  double heading_correlation_s = 15;
  // Correlation time of the EOP errors between images (the bundle gives no cross-image
  // covariance); 0: independent. 30 s: from the per-strip means of the BA errors of dgsim seeds
  // 1-4 (docs/calib.md §4.3).
  double eop_correlation_s = 30;
  // A weak prior Δt ~ N(0, σ²) keeps a degenerate flight solvable; it pulls Δt by
  // Δt·σ_data²/σ² (1e-9 s for σ_data = 1 ms).
  double dt_prior_sigma_s = 10.0;
  // The observability warning fires when the flight alone (priors left out) determines Δt
  // worse than this (σ from the data-only normal matrix with the same error model as the
  // estimate: sandwich, σ0). One ground speed leaves Δt and the along-track lever arm to the
  // spread of the speeds; a second speed separates them (docs/calib.md §4.3).
  double required_dt_sigma_s = 1e-3;
  int min_images = 3;
};

struct MethodEstimate {
  bool computed = false;
  std::string method;
  double dt_s = 0, sd_dt_s = 0;
  bool dt_estimated = false;
  Eigen::Vector3d r_b_cam_m = Eigen::Vector3d::Zero(), sd_r_b_cam_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d boresight_rad = Eigen::Vector3d::Zero();  // ω φ κ
  Eigen::Vector3d sd_boresight_rad = Eigen::Vector3d::Zero();
  Matrix7d covariance = Matrix7d::Zero();  // [r (m), ω φ κ (rad), Δt (s)]
  Matrix7d correlation = Matrix7d::Zero();
  double sigma0 = 0;
  int iterations = 0;
  int images_used = 0;
  std::vector<std::string> outliers;
};

enum MethodIndex { kTraditional = 0, kPaper = 1, kRigorous = 2 };

struct PerImage {
  std::string image_id;
  GpsTime t_trigger;
  // Per method: the image's own lever arm and boresight (method's Δt applied), and its residual
  // [lever arm − estimate (m) ×3, boresight − estimate (rad) ×3].
  std::array<Eigen::Vector3d, 3> lever_arm_b_m{};
  std::array<Eigen::Vector3d, 3> boresight_rad{};
  std::array<Vector6d, 3> residual{};
  double rigorous_chi2 = 0;  // whitened norm² of the rigorous residual
  bool outlier = false;
};

struct LeftOutImage {
  std::string image_id, reason;
};

struct Observability {
  bool warning = false;
  std::string message;
  double corr_dt_along_track = 0;      // of Δt with the lever arm along the mean v_b, data only
  double condition_number = 0;         // of the data-only normal matrix scaled to a unit diagonal
  double mean_speed_mps = 0;           // mean along-track ground speed over the images used
  double speed_spread_mps = 0;         // sd of the along-track speed over the images used
  double sd_dt_data_s = 0;             // σ(Δt) from the flight alone (no priors)
  double required_sd_dt_s = 0;         // CalibrationOptions::required_dt_sigma_s
  double variance_inflation = 1;       // 1 / (1 − corr²): of Δt and the along-track lever arm
  double speed_spread_needed_mps = 0;  // the along-track speed spread that would reach it
};

struct HotshoeCheck {
  int count = 0;
  bool latency_known = false;
  double latency_s = 0;
  double mean_delay_s = 0, sd_delay_s = 0, sd_mean_s = 0;
  double estimate_minus_mean_s = 0;  // rigorous Δt − mean hot-shoe delay
  double z = 0;                      // that difference over its σ
  std::vector<std::pair<std::string, double>>
      per_image;  // image_id, t_hotshoe − t_trigger − latency
};

struct CalibrationRun {
  std::string flight;
  int events = 0, eops = 0, used = 0;
  std::vector<LeftOutImage> left_out;
  std::array<MethodEstimate, 3> methods;
  std::vector<PerImage> per_image;
  Observability observability;
  HotshoeCheck hotshoe;
  double exposure_jitter_s = 0;
  std::string jitter_source;  // "option", "hotshoe", "none"
  std::vector<std::string> warnings;
};

// Runs the chosen methods. Errors (one line): EOPs of images not in the events (naming them),
// triggers outside the POS span (naming them), fewer than min_images usable images, a
// singular geometry.
Result<CalibrationRun> Calibrate(const CalibrationInput& input, const CalibrationOptions& options);

const char* MethodName(int method);
// The estimate of one method as a calibration file (docs/calib.md §1).
SystemCalibration ToSystemCalibration(const CalibrationRun& run, int method);
// calibrate.json (docs/calib.md §5) and the paper's Table 1 as text.
std::string CalibrationJson(const CalibrationRun& run, int indent = 1);
std::string CalibrationTable(const CalibrationRun& run);

}  // namespace dgkit::calib
