// Internal: covariances of a bundle adjustment through the Schur complement (docs/photo.md §4).
// The unknowns split into the "a" part (EOP blocks, optionally the camera block) and the points
// (3-vectors, block-diagonal in the normal matrix N = JᵀJ). With N = [U W; Wᵀ V]:
//   S = U − W V⁻¹ Wᵀ (6·images + camera parameters, sparse: images that share points),
//   C_aa = S⁻¹ on the pattern of S's sparse Cholesky factor (selected inversion), or in full
//   (`dense`, the reference: 16·(6·images)² bytes),
//   C_pp(j) = V_j⁻¹ + V_j⁻¹ W_jᵀ C_aa W_j V_j⁻¹  (only the a-blocks that see point j).
// Unit weight (the residuals are already divided by their σ); the caller scales by σ0².
#pragma once

#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

namespace dgkit::photo::detail {

struct SchurCovariance {
  std::vector<Eigen::Matrix<double, 6, 6>> eop;          // per block of `eops`
  std::vector<Eigen::Matrix3d> point;                    // per block of `points`
  Eigen::MatrixXd camera;                                // ambient 10x10 (0 for fixed parameters)
  std::vector<Eigen::Matrix<double, 10, 6>> camera_eop;  // ambient camera x EOP, per EOP block
};

// `camera` may be null (a fixed camera). `camera_free` = the free ambient indices of the camera
// block in increasing order (its tangent space, as SubsetManifold orders it). False with `why`
// when the reduced normal matrix is not positive definite (no datum, a disconnected block).
bool ComputeSchurCovariance(ceres::Problem* problem, const std::vector<double*>& eops,
                            double* camera, const std::vector<int>& camera_free,
                            const std::vector<double*>& points, int num_threads,
                            SchurCovariance* out, std::string* why, bool dense = false);

}  // namespace dgkit::photo::detail
