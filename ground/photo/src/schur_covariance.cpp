// Covariances through the Schur complement (schur_covariance.hpp).
#include "schur_covariance.hpp"

#include <algorithm>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

namespace dgkit::photo::detail {

bool ComputeSchurCovariance(ceres::Problem* problem, const std::vector<double*>& eops,
                            double* camera, const std::vector<int>& camera_free,
                            const std::vector<double*>& points, int num_threads,
                            SchurCovariance* out, std::string* why) {
  const int n_e = static_cast<int>(eops.size());
  const int n_p = static_cast<int>(points.size());
  const int t_cam = camera ? static_cast<int>(camera_free.size()) : 0;
  const int a_dim = 6 * n_e + t_cam;
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = eops;
  if (camera) eo.parameter_blocks.push_back(camera);
  eo.parameter_blocks.insert(eo.parameter_blocks.end(), points.begin(), points.end());
  eo.apply_loss_function = true;
  eo.num_threads = num_threads;
  ceres::CRSMatrix J;
  if (!problem->Evaluate(eo, nullptr, nullptr, nullptr, &J)) {
    *why = "the Jacobian cannot be evaluated";
    return false;
  }
  // Rows by point; rows without a point (EOP priors) go straight into S.
  std::vector<std::vector<int>> rows_of(n_p);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(a_dim, a_dim);
  for (int r = 0; r < J.num_rows; ++r) {
    int point = -1;
    for (int q = J.rows[r]; q < J.rows[r + 1]; ++q)
      if (J.cols[q] >= a_dim) point = (J.cols[q] - a_dim) / 3;
    if (point >= 0) {
      rows_of[point].push_back(r);
      continue;
    }
    for (int q = J.rows[r]; q < J.rows[r + 1]; ++q)
      for (int s = J.rows[r]; s < J.rows[r + 1]; ++s)
        S(J.cols[q], J.cols[s]) += J.values[q] * J.values[s];
  }
  // Per point: its a-columns, W_j (m x 3), V_j (3 x 3); S += U_j − W_j V_j⁻¹ W_jᵀ.
  struct PointBlock {
    std::vector<int> cols;  // a-columns seen
    Eigen::MatrixXd G;      // V⁻¹ Wᵀ (3 x m)
    Eigen::Matrix3d Vinv;
  };
  std::vector<PointBlock> pb(n_p);
  std::vector<int> local(a_dim, -1);
  for (int j = 0; j < n_p; ++j) {
    auto& b = pb[j];
    for (int r : rows_of[j])
      for (int q = J.rows[r]; q < J.rows[r + 1]; ++q)
        if (J.cols[q] < a_dim && local[J.cols[q]] < 0) {
          local[J.cols[q]] = 0;
          b.cols.push_back(J.cols[q]);
        }
    std::sort(b.cols.begin(), b.cols.end());
    const int m = static_cast<int>(b.cols.size());
    for (int c = 0; c < m; ++c) local[b.cols[c]] = c;
    Eigen::MatrixXd W = Eigen::MatrixXd::Zero(m, 3);
    Eigen::MatrixXd U = Eigen::MatrixXd::Zero(m, m);
    Eigen::Matrix3d V = Eigen::Matrix3d::Zero();
    for (int r : rows_of[j]) {
      // One row: a-part (local columns) and b-part (3 values).
      double bv[3] = {0, 0, 0};
      for (int q = J.rows[r]; q < J.rows[r + 1]; ++q)
        if (J.cols[q] >= a_dim) bv[(J.cols[q] - a_dim) % 3] = J.values[q];
      for (int q = J.rows[r]; q < J.rows[r + 1]; ++q) {
        if (J.cols[q] >= a_dim) continue;
        const int lc = local[J.cols[q]];
        for (int k = 0; k < 3; ++k) W(lc, k) += J.values[q] * bv[k];
        for (int s = J.rows[r]; s < J.rows[r + 1]; ++s)
          if (J.cols[s] < a_dim) U(lc, local[J.cols[s]]) += J.values[q] * J.values[s];
      }
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) V(k, l) += bv[k] * bv[l];
    }
    for (int c : b.cols) local[c] = -1;
    Eigen::LDLT<Eigen::Matrix3d> vl(V);
    if (vl.info() != Eigen::Success ||
        !(vl.vectorD().minCoeff() > 1e-12 * vl.vectorD().maxCoeff())) {
      *why = "a point's normal matrix is singular (its rays are parallel)";
      return false;
    }
    b.Vinv = vl.solve(Eigen::Matrix3d::Identity());
    b.G = b.Vinv * W.transpose();
    const Eigen::MatrixXd R = U - W * b.G;
    for (int c = 0; c < m; ++c)
      for (int d = 0; d < m; ++d) S(b.cols[c], b.cols[d]) += R(c, d);
  }
  Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) {
    *why = "the reduced normal matrix is not positive definite";
    return false;
  }
  const Eigen::MatrixXd C = llt.solve(Eigen::MatrixXd::Identity(a_dim, a_dim));
  if (!C.allFinite() || (C.diagonal().array() <= 0).any()) {
    *why = "the reduced normal matrix is numerically singular";
    return false;
  }
  out->eop.assign(n_e, Eigen::Matrix<double, 6, 6>::Zero());
  for (int i = 0; i < n_e; ++i) out->eop[i] = C.block<6, 6>(6 * i, 6 * i);
  out->camera = Eigen::MatrixXd::Zero(10, 10);
  out->camera_eop.assign(n_e, Eigen::Matrix<double, 10, 6>::Zero());
  for (int q = 0; q < t_cam; ++q) {
    for (int r = 0; r < t_cam; ++r)
      out->camera(camera_free[q], camera_free[r]) = C(6 * n_e + q, 6 * n_e + r);
    for (int i = 0; i < n_e; ++i)
      for (int k = 0; k < 6; ++k) out->camera_eop[i](camera_free[q], k) = C(6 * n_e + q, 6 * i + k);
  }
  out->point.assign(n_p, Eigen::Matrix3d::Zero());
  for (int j = 0; j < n_p; ++j) {
    const auto& b = pb[j];
    const int m = static_cast<int>(b.cols.size());
    Eigen::MatrixXd Cs(m, m);
    for (int c = 0; c < m; ++c)
      for (int d = 0; d < m; ++d) Cs(c, d) = C(b.cols[c], b.cols[d]);
    out->point[j] = b.Vinv + b.G * Cs * b.G.transpose();
  }
  return true;
}

}  // namespace dgkit::photo::detail
