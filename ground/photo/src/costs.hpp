// Internal: Ceres cost functors of ground/photo (image residuals, priors).
#pragma once

#include <ceres/ceres.h>

#include "model_t.hpp"

namespace dgkit::photo::detail {

// Image residual in units of the measurement sigma, along (x, y) of the image (mm, y up):
// [(measured − projected)_x / (σ·px_x), (…)_y / (σ·px_y)]. Blocks: eop[6], point[3], camera[10].
struct ImageCost {
  double x_mm, y_mm, inv_sx, inv_sy;
  template <typename T>
  bool operator()(const T* eop, const T* X, const T* cam, T* r) const {
    T X_c[3];
    ObjectToCamera(eop, X, X_c);
    if (!ImageResidualMm(cam, X_c, x_mm, y_mm, r)) return false;
    r[0] *= T(inv_sx);
    r[1] *= T(inv_sy);
    return true;
  }
  static ceres::CostFunction* Create(double x_mm, double y_mm, double sigma_x_mm,
                                     double sigma_y_mm) {
    return new ceres::AutoDiffCostFunction<ImageCost, 2, 6, 3, 10>(
        new ImageCost{x_mm, y_mm, 1.0 / sigma_x_mm, 1.0 / sigma_y_mm});
  }
};

// The same residual for a fixed camera: the corrected measurement u = xb + d(xb) and the inverse
// Jacobian of the correction at the measurement are constants, so only the collinearity is
// differentiated (blocks eop[6], point[3]; 9 derivatives instead of 19).
struct FixedCameraImageCost {
  double u[2];
  double A[4];  // J⁻¹ scaled by 1/σ per row (row-major)
  double c_mm;
  template <typename T>
  bool operator()(const T* eop, const T* X, T* r) const {
    T X_c[3];
    ObjectToCamera(eop, X, X_c);
    if (!(X_c[2] < T(0.0))) return false;
    const T fx = T(u[0]) + T(c_mm) * X_c[0] / X_c[2];  // u − (−c X/Z)
    const T fy = T(u[1]) + T(c_mm) * X_c[1] / X_c[2];
    r[0] = T(A[0]) * fx + T(A[1]) * fy;
    r[1] = T(A[2]) * fx + T(A[3]) * fy;
    return true;
  }
  // corrected_space: the residual left in the corrected image space (not mapped through J⁻¹),
  // u − x_ideal divided by σ — the space DBAT minimises in.
  static FixedCameraImageCost Make(const double* cam, double x_mm, double y_mm, double sigma_x_mm,
                                   double sigma_y_mm, bool corrected_space = false) {
    FixedCameraImageCost f;
    const double xb = x_mm - cam[1], yb = y_mm - cam[2];
    double d[2], J[4];
    AustralisCorrection(cam, xb, yb, d, J);
    f.u[0] = xb + d[0];
    f.u[1] = yb + d[1];
    const double det = J[0] * J[3] - J[1] * J[2];
    f.A[0] = J[3] / det / sigma_x_mm;
    f.A[1] = -J[1] / det / sigma_x_mm;
    f.A[2] = -J[2] / det / sigma_y_mm;
    f.A[3] = J[0] / det / sigma_y_mm;
    f.c_mm = cam[0];
    if (corrected_space) {
      f.A[0] = 1.0 / sigma_x_mm;
      f.A[1] = f.A[2] = 0.0;
      f.A[3] = 1.0 / sigma_y_mm;
    }
    return f;
  }
  static ceres::CostFunction* Create(const double* cam, double x_mm, double y_mm, double sigma_x_mm,
                                     double sigma_y_mm, bool corrected_space = false) {
    return new ceres::AutoDiffCostFunction<FixedCameraImageCost, 2, 6, 3>(
        new FixedCameraImageCost(Make(cam, x_mm, y_mm, sigma_x_mm, sigma_y_mm, corrected_space)));
  }
};

// Resection: the same residual with the object point a constant (block eop[6] only, 6 derivatives).
struct ResectionCost {
  FixedCameraImageCost f;
  double X[3];
  template <typename T>
  bool operator()(const T* eop, T* r) const {
    const T Xt[3] = {T(X[0]), T(X[1]), T(X[2])};
    return f(eop, Xt, r);
  }
  static ceres::CostFunction* Create(const double* cam, double x_mm, double y_mm, double sigma_x_mm,
                                     double sigma_y_mm, const double* X) {
    return new ceres::AutoDiffCostFunction<ResectionCost, 2, 6>(new ResectionCost{
        FixedCameraImageCost::Make(cam, x_mm, y_mm, sigma_x_mm, sigma_y_mm), {X[0], X[1], X[2]}});
  }
};

// A control point's survey as two residual blocks of 2 rows, [(x−x0)/σx, (y−y0)/σy] and
// [(z−z0)/σz, 0]: every residual block on a point then has 2 rows, so Ceres detects the fixed
// structure <2, 3, 6> of the Schur eliminator (its specialised, faster code) instead of the
// dynamic one. The cost is the same as one 3-row block.
struct PointPrior2 {
  double x0[2], inv_sigma[2];
  int index[2];  // coordinates of the point; index[1] < 0: the second row is 0
  template <typename T>
  bool operator()(const T* X, T* r) const {
    r[0] = (X[index[0]] - T(x0[0])) * T(inv_sigma[0]);
    r[1] = index[1] < 0 ? T(0.0) : (X[index[1]] - T(x0[1])) * T(inv_sigma[1]);
    return true;
  }
  static void Add(ceres::Problem* p, const double* x0, const double* sigma, double* X) {
    p->AddResidualBlock(new ceres::AutoDiffCostFunction<PointPrior2, 2, 3>(new PointPrior2{
                            {x0[0], x0[1]}, {1.0 / sigma[0], 1.0 / sigma[1]}, {0, 1}}),
                        nullptr, X);
    p->AddResidualBlock(new ceres::AutoDiffCostFunction<PointPrior2, 2, 3>(
                            new PointPrior2{{x0[2], 0.0}, {1.0 / sigma[2], 0.0}, {2, -1}}),
                        nullptr, X);
  }
};

// (x − x0)/σ for a block of N values.
template <int N>
struct PriorCost {
  double x0[N], inv_sigma[N];
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (x[i] - T(x0[i])) * T(inv_sigma[i]);
    return true;
  }
  static ceres::CostFunction* Create(const double* x0, const double* sigma) {
    auto* c = new PriorCost<N>;
    for (int i = 0; i < N; ++i) {
      c->x0[i] = x0[i];
      c->inv_sigma[i] = 1.0 / sigma[i];
    }
    return new ceres::AutoDiffCostFunction<PriorCost<N>, N, N>(c);
  }
};

}  // namespace dgkit::photo::detail
