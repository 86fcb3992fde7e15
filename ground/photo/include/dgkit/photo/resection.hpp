// dgkit::photo space resection and multi-ray intersection (docs/photo.md §3).
//
// Resection: one image from >= 4 known object points. Closed-form start: a plane-to-image
// homography when the points are (nearly) coplanar or fewer than 6, else the 11-parameter DLT; both
// on distortion-corrected rays, then least squares (Ceres, Huber loss at 3 sigma, then plain).
// Intersection: one point from >= 2 oriented images; linear start (the point closest to all rays),
// then least squares; the covariance from the image sigmas (EOPs and camera held fixed).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "dgkit/common/error.hpp"
#include "dgkit/photo/camera.hpp"
#include "dgkit/photo/files.hpp"

namespace dgkit::photo {

struct Ray2d3d {
  Eigen::Vector2d colrow_px;
  double sigma_px = 1.0;
  Eigen::Vector3d X_m;  // resection: the known object point
};

struct ResectionResult {
  Eop eop;
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();  // [ω φ κ X Y Z], rad, m
  double sigma0 = 0;  // a posteriori, unit weight
  double rms_px = 0;  // image residual RMS
  int redundancy = 0;
};

// Errors: fewer than 4 points, a degenerate (collinear) configuration, no convergence.
Result<ResectionResult> Resect(const Camera& cam, const std::vector<Ray2d3d>& pts);

// Resection when some known points may be gross errors (intersected tie points with a mismatched
// ray, or drifted): RANSAC over closed-form starts — the closed form on all points, then random
// 6-point samples (deterministic seed, adaptive count for 99.9 % confidence) — scored with a loose
// threshold (max(30 px, 10 × threshold_px): a 6-point start is only approximate); the best
// consensus refined by Resect; the final consensus = points whose distortion-corrected residual is
// below `threshold_px` around the refined orientation; Resect on it. `inliers` (optional) gets the
// final consensus. Fewer than 8 points: Resect on all of them. Errors: as Resect, or a consensus of
// fewer than max(6, half of the points).
Result<ResectionResult> ResectRobust(const Camera& cam, const std::vector<Ray2d3d>& pts,
                                     double threshold_px, std::vector<bool>* inliers = nullptr);

struct IntersectionRay {
  Eop eop;
  Eigen::Vector2d colrow_px;
  double sigma_px = 1.0;
};

struct IntersectionResult {
  Eigen::Vector3d X_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  // from the image sigmas (a priori, unit weight 1)
  double rms_px = 0;
  double max_angle_deg = 0;  // largest angle between two rays
};

// Errors: fewer than 2 rays, rays (nearly) parallel (largest angle < 0.5°), point behind a camera.
Result<IntersectionResult> Intersect(const Camera& cam, const std::vector<IntersectionRay>& rays);

}  // namespace dgkit::photo
