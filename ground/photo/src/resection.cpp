// Space resection and multi-ray intersection (docs/photo.md §3).
#include "dgkit/photo/resection.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <Eigen/SVD>

#include "costs.hpp"

namespace dgkit::photo {

namespace {

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1.0;
    R = U * svd.matrixV().transpose();
  }
  return R;
}

// Closed-form start: R_m_c (object to camera) and C from rays m_i (c frame) to points X_i.
bool ClosedForm(const std::vector<Eigen::Vector3d>& m, const std::vector<Eigen::Vector3d>& X,
                Eigen::Matrix3d* R_m_c, Eigen::Vector3d* C, std::string* why) {
  const int n = static_cast<int>(X.size());
  Eigen::Vector3d O = Eigen::Vector3d::Zero();
  for (const auto& x : X) O += x;
  O /= n;
  Eigen::MatrixXd D(n, 3);
  for (int i = 0; i < n; ++i) D.row(i) = (X[i] - O).transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> sd(D, Eigen::ComputeFullV);
  const Eigen::Vector3d s = sd.singularValues();
  if (!(s(1) > 1e-6 * s(0)) || !(s(0) > 0)) {
    *why = "the object points are collinear";
    return false;
  }
  const double scale = s(0) / std::sqrt(static_cast<double>(n));
  const bool planar = n < 6 || s(2) < 0.05 * s(0);
  if (planar) {
    const Eigen::Vector3d a = sd.matrixV().col(0), b = sd.matrixV().col(1), nn = a.cross(b);
    Eigen::MatrixXd A(2 * n, 9);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p((X[i] - O).dot(a) / scale, (X[i] - O).dot(b) / scale, 1.0);
      A.row(2 * i) << 0, 0, 0, -m[i].z() * p.transpose(), m[i].y() * p.transpose();
      A.row(2 * i + 1) << m[i].z() * p.transpose(), 0, 0, 0, -m[i].x() * p.transpose();
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> sv(A, Eigen::ComputeFullV);
    const Eigen::VectorXd h = sv.matrixV().col(8);
    Eigen::Matrix3d H;
    H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
    H.col(0) /= scale;
    H.col(1) /= scale;
    double lambda = 2.0 / (H.col(0).norm() + H.col(1).norm());
    double front = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p((X[i] - O).dot(a), (X[i] - O).dot(b), 1.0);
      front += (H * p).dot(m[i]);
    }
    if (front < 0) lambda = -lambda;
    Eigen::Matrix3d M;
    M.col(0) = lambda * H.col(0);
    M.col(1) = lambda * H.col(1);
    M.col(2) = M.col(0).cross(M.col(1));
    const Eigen::Matrix3d Rr = NearestRotation(M);
    Eigen::Matrix3d B;
    B.col(0) = a;
    B.col(1) = b;
    B.col(2) = nn;
    *R_m_c = Rr * B.transpose();
    const Eigen::Vector3d t = lambda * H.col(2);
    *C = O - R_m_c->transpose() * t;
  } else {
    Eigen::MatrixXd A(2 * n, 12);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector4d p;
      p << (X[i] - O) / scale, 1.0;
      A.row(2 * i) << Eigen::RowVector4d::Zero(), -m[i].z() * p.transpose(),
          m[i].y() * p.transpose();
      A.row(2 * i + 1) << m[i].z() * p.transpose(), Eigen::RowVector4d::Zero(),
          -m[i].x() * p.transpose();
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> sv(A, Eigen::ComputeFullV);
    const Eigen::VectorXd h = sv.matrixV().col(11);
    Eigen::Matrix<double, 3, 4> P;
    P << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8), h(9), h(10), h(11);
    double front = 0;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector4d p;
      p << (X[i] - O) / scale, 1.0;
      front += (P * p).dot(m[i]);
    }
    if (front < 0) P = -P;
    const Eigen::Matrix3d M = P.leftCols<3>();
    if (M.determinant() <= 0) {
      *why = "the DLT start is degenerate (points and rays inconsistent)";
      return false;
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> ms(M);
    const double k = ms.singularValues().mean();
    *R_m_c = NearestRotation(M);
    *C = O - R_m_c->transpose() * (scale / k) * P.col(3);
  }
  if (!C->allFinite() || !R_m_c->allFinite()) {
    *why = "the closed-form start is not finite";
    return false;
  }
  return true;
}

void FillEop(const Eigen::Matrix3d& R_c_m, const Eigen::Vector3d& C, double* eop) {
  const rot::OmegaPhiKappa opk = rot::OpkFromMatrix(R_c_m);
  eop[0] = opk.omega_rad;
  eop[1] = opk.phi_rad;
  eop[2] = opk.kappa_rad;
  eop[3] = C.x();
  eop[4] = C.y();
  eop[5] = C.z();
}

ceres::Solver::Options SmallOptions() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = 100;
  o.function_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  o.gradient_tolerance = 1e-14;
  o.num_threads = 1;
  return o;
}

}  // namespace

Result<ResectionResult> Resect(const Camera& cam, const std::vector<Ray2d3d>& pts) {
  const int n = static_cast<int>(pts.size());
  if (n < 4)
    return Status::Error("resection needs at least 4 known points, got " + std::to_string(n));
  std::vector<Eigen::Vector3d> m, X;
  for (const auto& p : pts) {
    m.push_back(cam.RayCamera(cam.PixelToMm(p.colrow_px)));
    X.push_back(p.X_m);
  }
  Eigen::Matrix3d R_m_c;
  Eigen::Vector3d C;
  std::string why;
  if (!ClosedForm(m, X, &R_m_c, &C, &why)) return Status::Error("resection: " + why);
  double eop[6];
  FillEop(R_m_c.transpose(), C, eop);
  auto params = cam.Params();
  std::vector<bool> inlier(n, true);
  double sum2 = 0;
  for (int pass = 0; pass < 2; ++pass) {
    int inliers = 0;
    for (int i = 0; i < n; ++i) inliers += inlier[i];
    if (inliers < 4) return Status::Error("resection: fewer than 4 points agree with the start");
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    for (int i = 0; i < n; ++i) {
      if (!inlier[i]) continue;
      const Eigen::Vector2d mm = cam.PixelToMm(pts[i].colrow_px);
      problem.AddResidualBlock(detail::ResectionCost::Create(
                                   params.data(), mm.x(), mm.y(), pts[i].sigma_px * cam.pixel_x_mm,
                                   pts[i].sigma_px * cam.pixel_y_mm, X[i].data()),
                               pass == 0 ? new ceres::HuberLoss(3.0) : nullptr, eop);
    }
    ceres::Solver::Summary sum;
    ceres::Solve(SmallOptions(), &problem, &sum);
    if (!sum.IsSolutionUsable()) return Status::Error("resection: no convergence");
    if (pass == 1) {
      int used = 0;
      for (int i = 0; i < n; ++i) used += inlier[i];
      if (used < 4) return Status::Error("resection: fewer than 4 points agree");
      ceres::Covariance::Options co;
      co.algorithm_type = ceres::DENSE_SVD;
      co.null_space_rank = 0;
      co.min_reciprocal_condition_number = 1e-14;
      ceres::Covariance cov(co);
      std::vector<std::pair<const double*, const double*>> blocks = {{eop, eop}};
      if (!cov.Compute(blocks, &problem))
        return Status::Error("resection: singular geometry (the normal matrix is rank deficient)");
      ResectionResult r;
      cov.GetCovarianceBlock(eop, eop, r.cov.data());
      r.redundancy = 2 * used - 6;
      sum2 = 2.0 * sum.final_cost;
      r.sigma0 = r.redundancy > 0 ? std::sqrt(sum2 / r.redundancy) : 0.0;
      double px2 = 0;
      for (int i = 0; i < n; ++i) {
        if (!inlier[i]) continue;
        const Eigen::Vector3d X_c = rot::MatrixFromOpk({eop[0], eop[1], eop[2]}).transpose() *
                                    (X[i] - Eigen::Vector3d(eop[3], eop[4], eop[5]));
        auto proj = cam.ProjectCamera(X_c);
        if (proj) px2 += (cam.MmToPixel(*proj) - pts[i].colrow_px).squaredNorm();
      }
      r.rms_px = std::sqrt(px2 / (2.0 * used));
      r.eop.C_m = Eigen::Vector3d(eop[3], eop[4], eop[5]);
      r.eop.opk = {eop[0], eop[1], eop[2]};
      // Covariance Ceres reports is for unit weight; the caller scales by sigma0^2 if wanted.
      return r;
    }
    // Inliers for the plain pass: within 5 sigma.
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d mm = cam.PixelToMm(pts[i].colrow_px);
      double res[2];
      detail::ImageCost c{mm.x(), mm.y(), 1.0 / (pts[i].sigma_px * cam.pixel_x_mm),
                          1.0 / (pts[i].sigma_px * cam.pixel_y_mm)};
      inlier[i] = c(eop, X[i].data(), params.data(), res) && std::hypot(res[0], res[1]) < 5.0;
    }
  }
  return Status::Error("resection: internal error");
}

Result<ResectionResult> ResectRobust(const Camera& cam, const std::vector<Ray2d3d>& pts,
                                     double threshold_px, std::vector<bool>* inliers) {
  const int n = static_cast<int>(pts.size());
  if (n < 8) {
    if (inliers) inliers->assign(n, true);
    return Resect(cam, pts);
  }
  std::vector<Eigen::Vector3d> m(n), X(n);
  for (int i = 0; i < n; ++i) {
    m[i] = cam.RayCamera(cam.PixelToMm(pts[i].colrow_px));
    X[i] = pts[i].X_m;
  }
  const double px_mm = std::sqrt(cam.pixel_x_mm * cam.pixel_y_mm);
  const double thr_mm = threshold_px * px_mm;
  // A closed-form start from 6 points is only approximate (noise, and relief in the homography
  // of a nearly flat scene): the hypotheses are scored with a loose threshold, the best one's
  // consensus is refined by Resect (robust least squares) and the final consensus taken with
  // `threshold_px` around the refined orientation.
  const double loose_mm = std::max(10.0 * threshold_px, 30.0) * px_mm;
  // Residual in the ideal image plane (mm) of point i for the orientation (R_m_c, C).
  auto residual_mm = [&](const Eigen::Matrix3d& R_m_c, const Eigen::Vector3d& C, int i) {
    const Eigen::Vector3d x = R_m_c * (X[i] - C);
    if (!(x.z() < 0)) return 1e30;
    const double u = -cam.c_mm * x.x() / x.z() + cam.c_mm * m[i].x() / m[i].z();
    const double v = -cam.c_mm * x.y() / x.z() + cam.c_mm * m[i].y() / m[i].z();
    return std::hypot(u, v);
  };
  std::mt19937 rng(12345u + static_cast<unsigned>(n));
  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = i;
  std::vector<bool> best(n, false);
  int best_count = 0;
  const int kSample = 6;
  int max_iter = 300;
  // Hypothesis -1: the closed form on all points (often good when the outliers are few).
  for (int it = -1; it < max_iter; ++it) {
    std::vector<Eigen::Vector3d> ms, Xs;
    if (it < 0) {
      ms = m;
      Xs = X;
    } else {
      for (int k = 0; k < kSample; ++k) std::swap(idx[k], idx[k + rng() % (n - k)]);
      for (int k = 0; k < kSample; ++k) {
        ms.push_back(m[idx[k]]);
        Xs.push_back(X[idx[k]]);
      }
    }
    Eigen::Matrix3d R_m_c;
    Eigen::Vector3d C;
    std::string why;
    if (!ClosedForm(ms, Xs, &R_m_c, &C, &why)) continue;
    std::vector<bool> in(n);
    int count = 0;
    for (int i = 0; i < n; ++i) {
      in[i] = residual_mm(R_m_c, C, i) < loose_mm;
      count += in[i];
    }
    if (count > best_count) {
      best_count = count;
      best = in;
      // Adaptive number of samples for 99.9 % confidence of one clean sample.
      const double w = static_cast<double>(count) / n;
      const double p_clean = std::pow(w, kSample);
      if (p_clean > 1.0 - 1e-9) break;
      const int need = static_cast<int>(std::ceil(std::log(1e-3) / std::log(1.0 - p_clean)));
      max_iter = std::min(max_iter, std::max(it + 1, need));
    }
  }
  if (best_count < std::max(6, n / 2))
    return Status::Error("resection: no consensus (" + std::to_string(best_count) + " of " +
                         std::to_string(n) + " points agree with any 6-point start)");
  std::vector<Ray2d3d> sub;
  for (int i = 0; i < n; ++i)
    if (best[i]) sub.push_back(pts[i]);
  auto r = Resect(cam, sub);
  if (!r.ok()) return r;
  // The final consensus around the refined orientation, and the orientation from it.
  std::vector<bool> in(n, false);
  int count = 0;
  {
    const Eigen::Matrix3d R_m_c = rot::MatrixFromOpk(r->eop.opk).transpose();
    for (int i = 0; i < n; ++i) count += in[i] = residual_mm(R_m_c, r->eop.C_m, i) < thr_mm;
  }
  if (count < std::max(6, n / 2))
    return Status::Error("resection: no consensus (" + std::to_string(count) + " of " +
                         std::to_string(n) + " points within " + std::to_string(threshold_px) +
                         " px of the refined start)");
  sub.clear();
  for (int i = 0; i < n; ++i)
    if (in[i]) sub.push_back(pts[i]);
  r = Resect(cam, sub);
  if (!r.ok()) return r;
  if (inliers) {
    const Eigen::Matrix3d R_m_c = rot::MatrixFromOpk(r->eop.opk).transpose();
    inliers->assign(n, false);
    for (int i = 0; i < n; ++i) (*inliers)[i] = residual_mm(R_m_c, r->eop.C_m, i) < thr_mm;
  }
  return r;
}

Result<IntersectionResult> Intersect(const Camera& cam, const std::vector<IntersectionRay>& rays) {
  const int n = static_cast<int>(rays.size());
  if (n < 2) return Status::Error("intersection needs at least 2 rays, got " + std::to_string(n));
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> dirs;
  for (const auto& r : rays) {
    const Eigen::Vector3d d =
        rot::MatrixFromOpk(r.eop.opk) * cam.RayCamera(cam.PixelToMm(r.colrow_px));
    dirs.push_back(d);
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += P;
    b += P * r.eop.C_m;
  }
  double max_angle = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      max_angle = std::max(max_angle, std::acos(std::clamp(dirs[i].dot(dirs[j]), -1.0, 1.0)));
  IntersectionResult out;
  out.max_angle_deg = rot::RadToDeg(max_angle);
  if (out.max_angle_deg < 0.5)
    return Status::Error("intersection: singular geometry (rays within " +
                         std::to_string(out.max_angle_deg) + " deg of parallel)");
  Eigen::Vector3d X = A.ldlt().solve(b);
  auto params = cam.Params();
  std::vector<std::array<double, 6>> eops(n);
  ceres::Problem problem;
  for (int i = 0; i < n; ++i) {
    const auto& r = rays[i];
    eops[i] = {r.eop.opk.omega_rad, r.eop.opk.phi_rad, r.eop.opk.kappa_rad,
               r.eop.C_m.x(),       r.eop.C_m.y(),     r.eop.C_m.z()};
    if ((rot::MatrixFromOpk(r.eop.opk).transpose() * (X - r.eop.C_m)).z() >= 0)
      return Status::Error("intersection: the point is behind image " + r.eop.image_id);
    const Eigen::Vector2d mm = cam.PixelToMm(r.colrow_px);
    problem.AddResidualBlock(detail::ImageCost::Create(mm.x(), mm.y(), r.sigma_px * cam.pixel_x_mm,
                                                       r.sigma_px * cam.pixel_y_mm),
                             nullptr, eops[i].data(), X.data(), params.data());
    problem.SetParameterBlockConstant(eops[i].data());
  }
  problem.SetParameterBlockConstant(params.data());
  ceres::Solver::Summary sum;
  ceres::Solve(SmallOptions(), &problem, &sum);
  if (!sum.IsSolutionUsable() || !X.allFinite())
    return Status::Error("intersection: no convergence");
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = 0;
  co.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{X.data(), X.data()}};
  if (!cov.Compute(blocks, &problem))
    return Status::Error("intersection: singular geometry (rank-deficient normal matrix)");
  cov.GetCovarianceBlock(X.data(), X.data(), out.cov.data());
  out.X_m = X;
  double px2 = 0;
  for (int i = 0; i < n; ++i) {
    const auto proj =
        cam.ProjectCamera(rot::MatrixFromOpk(rays[i].eop.opk).transpose() * (X - rays[i].eop.C_m));
    if (proj) px2 += (cam.MmToPixel(*proj) - rays[i].colrow_px).squaredNorm();
  }
  out.rms_px = std::sqrt(px2 / (2.0 * n));
  return out;
}

}  // namespace dgkit::photo
