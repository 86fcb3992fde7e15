// dgkit::photo bundle adjustment with Ceres (docs/photo.md §4).
//
// Unknowns: the EOP of every image [ω φ κ X Y Z], every object point (control points with a prior
// from their survey σ, check and tie points free), optionally chosen camera parameters (one
// camera). Observations: image coordinates with their σ, the control points' survey, optional EOP
// priors (POS-aided). Check points enter as free points: their image rays are adjusted like a
// tie's, their surveyed coordinates are kept out and compared afterwards.
// Robust phase (Huber at `huber_k` σ), outliers flagged where |v|/σ > `outlier_k` (2-D norm),
// then plain least squares without them, once (the flags are not revisited; how many the final
// solution would change is reported). σ0, covariances
// (ceres::Covariance, scaled by σ0²), check-point statistics, high correlations.
// Initial values: the given EOPs, else resection of the images with >= 4 control points and
// intersection, growing through the tie points to the other images.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dgkit/common/error.hpp"
#include "dgkit/photo/camera.hpp"
#include "dgkit/photo/files.hpp"

namespace dgkit::photo {

// The linear solver of the Ceres steps: auto = SPARSE_SCHUR (SuiteSparse) above 50 images, else
// DENSE_SCHUR; ITERATIVE_SCHUR with the SCHUR_JACOBI preconditioner on request.
enum class LinearSolver { kAuto, kSparseSchur, kDenseSchur, kIterativeSchur };

struct BundleOptions {
  std::vector<std::string> check_ids;       // control points demoted to check points
  std::vector<CameraParam> self_calibrate;  // camera parameters to estimate
  bool eop_prior = false;                   // initial EOPs are observations with these σ
  double eop_sigma_pos_m = 0.05;
  double eop_sigma_att_rad = 0.001;
  double huber_k = 2.0;    // robust phase: Huber loss at this many σ
  double outlier_k = 3.5;  // flag |v|/σ above this (2-D norm of the normalised residual)
  int max_iterations = 100;
  bool covariance = true;  // compute covariances (EOPs, points, camera)
  // The covariances from the dense inverse of the reduced normal matrix instead of the selected
  // inverse of its sparse factor (the reference the sparse path is tested against; O(images³)).
  bool dense_covariance = false;
  double high_correlation = 0.9;
  int num_threads = 2;
  LinearSolver linear_solver = LinearSolver::kAuto;
  // Image residuals in the corrected image space (xb + d(xb) − x_ideal, not mapped back to the
  // measured space): DBAT's definition, for comparisons with DBAT on cameras with distortion
  // (σ0 differs by the RMS of the correction's Jacobian). Fixed camera only; the reported
  // residuals and the outlier flags stay in the measured space.
  bool residuals_in_corrected_space = false;
};

struct EopResult {
  Eop eop;
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();  // [ω φ κ X Y Z]
  int observations = 0;                                                   // image points used
  double rms_px = 0;
};

struct PointResult {
  ObjectPoint point;  // adjusted coordinates; sigma_m = the a-posteriori sd
  ObjectPoint input;  // as given (surveyed; for ties: the initial intersection)
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  int rays = 0;
};

struct ResidualResult {
  size_t observation = 0;                          // index into the observations given
  Eigen::Vector2d v_px = Eigen::Vector2d::Zero();  // measured − adjusted, (col, row)
  double normalised = 0;                           // |v| / σ
  bool outlier = false;
};

struct CheckPointResult {
  std::string id;
  Eigen::Vector3d d_m = Eigen::Vector3d::Zero();        // adjusted − surveyed
  Eigen::Vector3d sd_pred_m = Eigen::Vector3d::Zero();  // sqrt(cov diagonal + survey σ²)
  int rays = 0;
};

struct Correlation {
  std::string a, b;  // "image 12 phi", "camera c"
  double rho = 0;
};

struct LeftOut {
  std::string what;  // "image 12", "point CHK007"
  std::string why;
};

struct BundleResult {
  Camera camera;
  Eigen::Matrix<double, 10, 10> camera_cov = Eigen::Matrix<double, 10, 10>::Zero();
  std::vector<CameraParam> self_calibrated;
  std::vector<EopResult> eops;
  std::vector<PointResult> points;
  std::vector<ResidualResult> residuals;
  std::vector<CheckPointResult> check_points;
  std::vector<Correlation> high_correlations;
  std::vector<LeftOut> left_out;
  double sigma0 = 0;     // a-posteriori σ of unit weight
  double sigma0_px = 0;  // σ0 × the RMS of the a-priori image σ
  int observations = 0;  // image coordinates + control-point coordinates + EOP-prior values
  int unknowns = 0;
  int redundancy = 0;
  int iterations = 0;
  int outliers = 0;
  int flags_changed_after = 0;       // observations whose flag the final solution would change
  double check_rms_m = 0;            // sqrt(mean |d|²) over check points (3-D)
  double check_rms_predicted_m = 0;  // sqrt(mean (trace cov + Σ survey σ²))
  bool covariance_computed = false;
  std::string solver_report;
  int init_refinements = 0;  // adjustments of the oriented part while the block grew
  double init_s = 0;  // wall time of the initial values (resection, intersection), within solve_s
  double solve_s = 0, covariance_s = 0;  // wall time of the adjustment and of the covariances
  std::string phases;  // per Ceres phase: iterations, wall time, linear solver and Jacobian time
};

// initial: EOPs to start from (required when eop_prior). Errors name the file and line or the
// reason: unknown image ids (with initial EOPs), unknown check ids, a tie point seen in one image,
// too few control points, a singular geometry; images and points that cannot be determined are
// left out and listed in BundleResult::left_out.
Result<BundleResult> BundleAdjust(const Camera& camera,
                                  const std::vector<ImageObservation>& observations,
                                  const std::vector<ObjectPoint>& points,
                                  const std::vector<Eop>* initial, const BundleOptions& options);

}  // namespace dgkit::photo
