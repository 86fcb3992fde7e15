// System calibration: traditional, the paper's method and the rigorous adjustment (docs/calib.md
// §4).
#include "dgkit/calib/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include <ceres/ceres.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "dgkit/common/format_number.hpp"

namespace dgkit::calib {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector7d = Eigen::Matrix<double, 7, 1>;

Matrix3d Exp(const Vector3d& v) {
  const double a = v.norm();
  if (a < 1e-15) return Matrix3d::Identity() + rot::Skew(v);
  return Eigen::AngleAxisd(a, v / a).toRotationMatrix();
}

Vector3d Log(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Vector3d OpkVec(const Matrix3d& R) {
  const auto o = rot::OpkFromMatrix(R);
  return {o.omega_rad, o.phi_rad, o.kappa_rad};
}

double WrapPi(double a) {
  while (a > rot::kPi) a -= 2 * rot::kPi;
  while (a <= -rot::kPi) a += 2 * rot::kPi;
  return a;
}

Vector3d OpkDiff(const Vector3d& a, const Vector3d& b) {
  return {WrapPi(a[0] - b[0]), WrapPi(a[1] - b[1]), WrapPi(a[2] - b[2])};
}

std::string IdList(const std::vector<std::string>& ids) {
  std::string s;
  const size_t shown = std::min<size_t>(ids.size(), 12);
  for (size_t k = 0; k < shown; ++k) s += (k ? ", " : "") + ids[k];
  if (ids.size() > shown) s += ", ... (" + std::to_string(ids.size()) + " in all)";
  return s;
}

// The POS at t0 + dt_s in the m frame. The whole nanoseconds go to pos::Interpolate, the
// fraction of a nanosecond to the position through the velocity (so that Δt is continuous).
struct PosAt {
  Vector3d r_m = Vector3d::Zero(), v_m = Vector3d::Zero();
  Matrix3d R_b_m = Matrix3d::Identity(), R_n_m = Matrix3d::Identity();
  Matrix9d cov = Matrix9d::Zero();
};

Result<PosAt> PosAtTime(const pos::Trajectory& traj, const pos::MapFrame& frame, GpsTime t0,
                        double dt_s) {
  const double ns = dt_s * 1e9;
  const double whole = std::floor(ns);
  auto s = pos::Interpolate(traj, t0 + static_cast<int64_t>(whole));
  if (!s.ok()) return s.status();
  PosAt p;
  p.R_n_m = frame.R_n_m(s->r_e_m);
  p.v_m = p.R_n_m * s->v_n_mps;
  p.r_m = frame.ToMap(s->r_e_m) + p.v_m * ((ns - whole) * 1e-9);
  p.R_b_m = frame.R_b_m(*s);
  p.cov = pos::Unpack(s->cov);
  return p;
}

// Body rate of b with respect to m, in b: R_b_m(t + h) = R_b_m(t)·Exp(w_b h).
Vector3d BodyRate(const pos::Trajectory& traj, const pos::MapFrame& frame, GpsTime t) {
  const double h = 0.02;
  auto a = PosAtTime(traj, frame, t, -h);
  auto b = PosAtTime(traj, frame, t, h);
  if (!a.ok() || !b.ok()) return Vector3d::Zero();
  return Log(a->R_b_m.transpose() * b->R_b_m) / (2 * h);
}

// Right perturbation of R_c_m = Rx(ω)Ry(φ)Rz(κ) by a change of the angles:
// R^T dR = [J d(ω φ κ)]×.
Matrix3d OpkToRightRotation(const rot::OmegaPhiKappa& o) {
  Matrix3d J;
  J.col(0) = (rot::Ry(o.phi_rad) * rot::Rz(o.kappa_rad)).transpose() * Vector3d::UnitX();
  J.col(1) = rot::Rz(o.kappa_rad).transpose() * Vector3d::UnitY();
  J.col(2) = Vector3d::UnitZ();
  return J;
}

struct Image {
  std::string id;
  GpsTime t;
  std::optional<GpsTime> t_hotshoe;
  Vector3d C_m;
  Matrix3d R_c_m;
  Matrix6d cov_eop;  // of [e_pos (m), e_att (rad, right rotation vector in c)]
  PosAt at_trigger;
  Vector3d v_b = Vector3d::Zero(), w_b = Vector3d::Zero();
  // Traditional per-image values.
  Vector3d r_trad = Vector3d::Zero();
  Matrix3d R_c_b_trad = Matrix3d::Identity();
};

// ---------------------------------------------------------------- rigorous model
struct RigorousContext {
  const pos::Trajectory* traj;
  const pos::MapFrame* frame;
  Matrix3d R_mount;
  Matrix3d R_bore_ref;  // R_bore = R_bore_ref · Exp(δ)
};

// Unwhitened 6-residual of one image: [C_obs − C_pred (m), Log(R_predᵀ R_obs) (rad)].
bool RigorousError(const RigorousContext& ctx, const Image& im, const double* x, Vector6d* e) {
  const Vector3d r(x[0], x[1], x[2]);
  const Vector3d d(x[3], x[4], x[5]);
  auto p = PosAtTime(*ctx.traj, *ctx.frame, im.t, x[6]);
  if (!p.ok()) return false;
  const Matrix3d R_c_b = ctx.R_mount * ctx.R_bore_ref * Exp(d);
  const Vector3d C_pred = p->r_m + p->R_b_m * r;
  const Matrix3d R_pred = p->R_b_m * R_c_b;
  e->head<3>() = im.C_m - C_pred;
  e->tail<3>() = Log(R_pred.transpose() * im.R_c_m);
  return true;
}

struct RigorousCost {
  const RigorousContext* ctx;
  const Image* im;
  Matrix6d W;  // L⁻¹ of the observation covariance
  bool operator()(const double* x, double* res) const {
    Vector6d e;
    if (!RigorousError(*ctx, *im, x, &e)) return false;
    Eigen::Map<Vector6d> out(res);
    out = W * e;
    return true;
  }
};

struct PriorCost {
  Vector3d r0;
  Matrix3d R_bore0;
  Matrix3d R_bore_ref;
  double sr, sb, sdt;
  bool use_mounting;
  bool operator()(const double* x, double* res) const {
    if (use_mounting) {
      for (int k = 0; k < 3; ++k) res[k] = (x[k] - r0[k]) / sr;
      const Vector3d d(x[3], x[4], x[5]);
      const Vector3d e = Log(R_bore0.transpose() * R_bore_ref * Exp(d));
      for (int k = 0; k < 3; ++k) res[3 + k] = e[k] / sb;
    } else {
      for (int k = 0; k < 6; ++k) res[k] = 0;
    }
    res[6] = x[6] / sdt;
    return true;
  }
};

// Observation covariance of one image at the current estimate: EOP + POS (propagated) + jitter.
// G maps the POS error [dr_n, dv_n, phi_n] into the residual.
Eigen::Matrix<double, 6, 9> PosToResidual(const PosAt& p, const Vector3d& r,
                                          const Matrix3d& R_c_b) {
  Eigen::Matrix<double, 6, 9> G = Eigen::Matrix<double, 6, 9>::Zero();
  const Matrix3d R_c_m = p.R_b_m * R_c_b;
  G.block<3, 3>(0, 0) = -p.R_n_m;
  G.block<3, 3>(0, 6) = rot::Skew(p.R_b_m * r) * p.R_n_m;
  G.block<3, 3>(3, 6) = -R_c_m.transpose() * p.R_n_m;
  return G;
}

Matrix6d ObservationCov(const Image& im, const PosAt& p, const Vector3d& r, const Matrix3d& R_c_b,
                        const Vector3d& w_b, double jitter_s) {
  const auto G = PosToResidual(p, r, R_c_b);
  Matrix6d S = im.cov_eop + G * p.cov * G.transpose();
  Vector6d g;
  g.head<3>() = p.v_m + p.R_b_m * w_b.cross(r);
  g.tail<3>() = R_c_b.transpose() * w_b;
  S += jitter_s * jitter_s * g * g.transpose();
  return 0.5 * (S + S.transpose());
}

// Converts a covariance over [r, δ (left-local rotation vector of R_bore at R_ref), Δt] into
// [r, ω φ κ, Δt].
Matrix7d ToOpkCovariance(const Matrix7d& P, const Matrix3d& R_ref) {
  Matrix7d T = Matrix7d::Identity();
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Vector3d d = Vector3d::Zero();
    d[k] = h;
    T.block<3, 1>(3, 3 + k) = OpkDiff(OpkVec(R_ref * Exp(d)), OpkVec(R_ref * Exp(-d))) / (2 * h);
  }
  return T * P * T.transpose();
}

void FillSigmas(MethodEstimate* m) {
  const Matrix7d& C = m->covariance;
  for (int k = 0; k < 3; ++k) {
    m->sd_r_b_cam_m[k] = std::sqrt(std::max(0.0, C(k, k)));
    m->sd_boresight_rad[k] = std::sqrt(std::max(0.0, C(3 + k, 3 + k)));
  }
  m->sd_dt_s = std::sqrt(std::max(0.0, C(6, 6)));
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b) {
      const double d = std::sqrt(std::max(0.0, C(a, a)) * std::max(0.0, C(b, b)));
      m->correlation(a, b) = d > 0 ? C(a, b) / d : (a == b ? 1.0 : 0.0);
    }
}

// ---------------------------------------------------------------- traditional
void Traditional(const std::vector<Image>& ims, const Matrix3d& R_mount, CalibrationRun* run) {
  MethodEstimate& m = run->methods[kTraditional];
  m.method = "traditional";
  const int n = static_cast<int>(ims.size());
  Vector3d r = Vector3d::Zero();
  for (const auto& im : ims) r += im.r_trad;
  r /= n;
  // Mean rotation on SO(3) (Karcher mean).
  Matrix3d Rm = R_mount.transpose() * ims[0].R_c_b_trad;
  for (int it = 0; it < 20; ++it) {
    Vector3d acc = Vector3d::Zero();
    for (const auto& im : ims) acc += Log(Rm.transpose() * R_mount.transpose() * im.R_c_b_trad);
    acc /= n;
    Rm = Rm * Exp(acc);
    m.iterations = it + 1;
    if (acc.norm() < 1e-15) break;
  }
  const Vector3d bore = OpkVec(Rm);
  m.r_b_cam_m = r;
  m.boresight_rad = bore;
  m.dt_s = 0;
  m.dt_estimated = false;
  Matrix7d C = Matrix7d::Zero();
  for (size_t i = 0; i < ims.size(); ++i) {
    Vector6d d;
    d.head<3>() = ims[i].r_trad - r;
    d.tail<3>() = OpkDiff(OpkVec(R_mount.transpose() * ims[i].R_c_b_trad), bore);
    C.topLeftCorner<6, 6>() += d * d.transpose();
  }
  if (n > 1) C /= (n - 1);
  m.covariance = C;
  m.images_used = n;
  m.sigma0 = 1;
  m.computed = true;
  FillSigmas(&m);
}

// ---------------------------------------------------------------- paper (eqs. 10-11)
// Left multiplication by the pure quaternion [0, w]: [0, w] ⊗ q = M(w) q, q = [w x y z].
Eigen::Matrix4d PureLeft(const Vector3d& w) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.block<1, 3>(0, 1) = -w.transpose();
  M.block<3, 1>(1, 0) = w;
  M.block<3, 3>(1, 1) = rot::Skew(w);
  return M;
}

Status Paper(const std::vector<Image>& ims, const Matrix3d& R_mount, const CalibrationOptions& opt,
             CalibrationRun* run) {
  MethodEstimate& m = run->methods[kPaper];
  m.method = "paper";
  const int n = static_cast<int>(ims.size());
  // Weights: one σ for the lever-arm observations (the RMS EOP position σ) and one for the
  // quaternion components (half the RMS EOP angle σ), so metres and quaternions mix sensibly.
  double sp2 = 0, sa2 = 0;
  for (const auto& im : ims) {
    sp2 += im.cov_eop.topLeftCorner<3, 3>().trace() / 3;
    sa2 += im.cov_eop.bottomRightCorner<3, 3>().trace() / 3;
  }
  const double sr = std::sqrt(sp2 / n), sq = 0.5 * std::sqrt(sa2 / n);
  if (!(sr > 0) || !(sq > 0)) return Status::Error("paper's method: the EOPs have no σ");
  Eigen::Matrix<double, 8, 1> X;
  X.head<3>() =
      run->methods[kTraditional].computed ? run->methods[kTraditional].r_b_cam_m : ims[0].r_trad;
  X.segment<4>(3) = rot::ToWxyz(Eigen::Quaterniond(ims[0].R_c_b_trad));
  X[7] = 0;
  Eigen::Matrix<double, 8, 8> N;
  double vtpv = 0;
  for (int it = 0; it < 30; ++it) {
    N.setZero();
    Eigen::Matrix<double, 8, 1> b = Eigen::Matrix<double, 8, 1>::Zero();
    vtpv = 0;
    const Eigen::Vector4d q = X.segment<4>(3);
    for (const auto& im : ims) {
      Eigen::Vector4d qi = rot::ToWxyz(Eigen::Quaterniond(im.R_c_b_trad));
      if (qi.dot(q) < 0) qi = -qi;
      Eigen::Matrix<double, 7, 1> L;
      L.head<3>() = im.r_trad;
      L.tail<4>() = qi;
      const Eigen::Matrix4d M = PureLeft(im.w_b);
      Eigen::Matrix<double, 7, 1> f;
      f.head<3>() = X.head<3>() + im.v_b * X[7];
      f.tail<4>() = q + 0.5 * X[7] * M * q;
      Eigen::Matrix<double, 7, 8> A = Eigen::Matrix<double, 7, 8>::Zero();
      A.block<3, 3>(0, 0).setIdentity();
      A.block<3, 1>(0, 7) = im.v_b;
      A.block<4, 4>(3, 3) = Eigen::Matrix4d::Identity() + 0.5 * X[7] * M;
      A.block<4, 1>(3, 7) = 0.5 * M * q;
      Eigen::Matrix<double, 7, 1> w;
      w << 1 / (sr * sr), 1 / (sr * sr), 1 / (sr * sr), 1 / (sq * sq), 1 / (sq * sq), 1 / (sq * sq),
          1 / (sq * sq);
      const Eigen::Matrix<double, 7, 1> l = L - f;
      N += A.transpose() * w.asDiagonal() * A;
      b += A.transpose() * w.asDiagonal() * l;
      vtpv += l.dot(w.asDiagonal() * l);
    }
    // The weak Δt prior (CalibrationOptions::dt_prior_sigma_s).
    const double wp = 1 / (opt.dt_prior_sigma_s * opt.dt_prior_sigma_s);
    N(7, 7) += wp;
    b[7] += -X[7] * wp;
    vtpv += X[7] * X[7] * wp;
    const Eigen::Matrix<double, 8, 1> dx = N.ldlt().solve(b);
    if (!dx.allFinite()) return Status::Error("paper's method: singular normal equations");
    X += dx;
    m.iterations = it + 1;
    if (dx.head<3>().norm() < 1e-10 && dx.segment<4>(3).norm() < 1e-12 && std::abs(dx[7]) < 1e-12)
      break;
  }
  const int redundancy = 7 * n + 1 - 8;
  const double s02 = redundancy > 0 ? vtpv / redundancy : 1.0;
  const Eigen::Matrix<double, 8, 8> Q = N.inverse() * s02;
  Eigen::Vector4d q = X.segment<4>(3);
  const auto bore_of = [&](const Eigen::Vector4d& qq) {
    return OpkVec(R_mount.transpose() * rot::FromWxyz(qq.normalized()).toRotationMatrix());
  };
  Eigen::Matrix<double, 7, 8> T = Eigen::Matrix<double, 7, 8>::Zero();
  T.block<3, 3>(0, 0).setIdentity();
  T(6, 7) = 1;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector4d dq = Eigen::Vector4d::Zero();
    dq[k] = 1e-7;
    T.block<3, 1>(3, 3 + k) = OpkDiff(bore_of(q + dq), bore_of(q - dq)) / 2e-7;
  }
  m.covariance = T * Q * T.transpose();
  m.covariance = 0.5 * (m.covariance + m.covariance.transpose()).eval();
  m.r_b_cam_m = X.head<3>();
  m.boresight_rad = bore_of(q);
  m.dt_s = X[7];
  m.dt_estimated = true;
  m.sigma0 = std::sqrt(std::max(0.0, s02));
  m.images_used = n;
  m.computed = m.covariance.allFinite() && X.allFinite();
  if (!m.computed) return Status::Error("paper's method: no finite solution");
  FillSigmas(&m);
  return Status::Ok();
}

// ---------------------------------------------------------------- rigorous
struct RigorousState {
  Vector7d x = Vector7d::Zero();
  Matrix3d R_ref = Matrix3d::Identity();
};

Status Rigorous(const std::vector<Image>& ims, const CalibrationInput& in,
                const CalibrationOptions& opt, const Matrix3d& R_mount, double jitter_s,
                CalibrationRun* run) {
  MethodEstimate& m = run->methods[kRigorous];
  m.method = "rigorous";
  RigorousContext ctx{in.pos, &in.frame, R_mount, Matrix3d::Identity()};
  // Start: the nominal mounting and Δt = 0 (or the paper's estimate when it exists: it is close).
  Vector3d r = in.nominal.r_b_cam_m;
  Matrix3d R_bore = rot::MatrixFromOpk(in.nominal.boresight);
  double dt = 0;
  if (run->methods[kPaper].computed) {
    r = run->methods[kPaper].r_b_cam_m;
    const Vector3d b = run->methods[kPaper].boresight_rad;
    R_bore = rot::MatrixFromOpk({b[0], b[1], b[2]});
    dt = run->methods[kPaper].dt_s;
  }
  const Matrix3d R_bore0 = rot::MatrixFromOpk(in.nominal.boresight);
  std::vector<bool> outlier(ims.size(), false);
  std::vector<double> chi2(ims.size(), 0);
  std::vector<Matrix6d> W(ims.size(), Matrix6d::Identity());
  std::vector<Matrix6d> Sigma(ims.size(), Matrix6d::Identity());
  int total_iterations = 0;

  const auto refresh_weights = [&]() -> Status {
    for (size_t i = 0; i < ims.size(); ++i) {
      auto p = PosAtTime(*in.pos, in.frame, ims[i].t, dt);
      if (!p.ok()) return Status::Error("image " + ims[i].id + ": " + p.message());
      Sigma[i] = ObservationCov(ims[i], *p, r, R_mount * R_bore, ims[i].w_b, jitter_s);
      Eigen::LLT<Matrix6d> llt(Sigma[i]);
      if (llt.info() != Eigen::Success)
        return Status::Error("image " + ims[i].id +
                             ": the observation covariance (EOP + POS) is not positive definite");
      W[i] = llt.matrixL().solve(Matrix6d::Identity());
    }
    return Status::Ok();
  };

  const auto solve = [&](bool robust) -> Status {
    ctx.R_bore_ref = R_bore;
    double x[7] = {r[0], r[1], r[2], 0, 0, 0, dt};
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    for (size_t i = 0; i < ims.size(); ++i) {
      if (!robust && outlier[i]) continue;
      auto* cost = new ceres::NumericDiffCostFunction<RigorousCost, ceres::CENTRAL, 6, 7>(
          new RigorousCost{&ctx, &ims[i], W[i]});
      problem.AddResidualBlock(cost, robust ? new ceres::HuberLoss(opt.huber_k) : nullptr, x);
    }
    auto* prior = new ceres::NumericDiffCostFunction<PriorCost, ceres::CENTRAL, 7, 7>(
        new PriorCost{in.nominal.r_b_cam_m, R_bore0, R_bore, in.nominal.r_b_cam_sigma_m,
                      in.nominal.boresight_sigma_rad, opt.dt_prior_sigma_s, in.nominal.use_prior});
    problem.AddResidualBlock(prior, nullptr, x);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 100;
    so.function_tolerance = 1e-14;
    so.parameter_tolerance = 1e-14;
    so.gradient_tolerance = 1e-16;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    total_iterations += static_cast<int>(summary.iterations.size());
    if (!summary.IsSolutionUsable())
      return Status::Error("rigorous adjustment failed: " + summary.BriefReport());
    r = Vector3d(x[0], x[1], x[2]);
    R_bore = R_bore * Exp(Vector3d(x[3], x[4], x[5]));
    dt = x[6];
    return Status::Ok();
  };

  const auto update_chi2 = [&]() -> Status {
    ctx.R_bore_ref = R_bore;
    const double x[7] = {r[0], r[1], r[2], 0, 0, 0, dt};
    for (size_t i = 0; i < ims.size(); ++i) {
      Vector6d e;
      if (!RigorousError(ctx, ims[i], x, &e))
        return Status::Error("image " + ims[i].id + ": t_trigger + Δt outside the POS");
      chi2[i] = (W[i] * e).squaredNorm();
    }
    return Status::Ok();
  };

  if (Status s = refresh_weights(); !s) return s;
  if (Status s = solve(true); !s) return s;
  for (int pass = 0; pass < opt.max_outlier_passes; ++pass) {
    if (Status s = refresh_weights(); !s) return s;
    if (Status s = update_chi2(); !s) return s;
    std::vector<bool> flags(ims.size());
    int kept = 0;
    for (size_t i = 0; i < ims.size(); ++i) {
      flags[i] = chi2[i] > opt.outlier_chi2;
      kept += !flags[i];
    }
    if (kept < opt.min_images)
      return Status::Error("rigorous: only " + std::to_string(kept) +
                           " images are not outliers (at least " + std::to_string(opt.min_images) +
                           " are needed)");
    const bool settled = pass > 0 && flags == outlier;
    outlier = flags;
    if (settled) break;
    if (Status s = solve(false); !s) return s;
  }
  if (Status s = refresh_weights(); !s) return s;
  if (Status s = update_chi2(); !s) return s;

  // Jacobian of the whitened residuals (inliers and the prior) at δ = 0, central differences.
  ctx.R_bore_ref = R_bore;
  std::vector<int> used;
  for (size_t i = 0; i < ims.size(); ++i)
    if (!outlier[i]) used.push_back(static_cast<int>(i));
  const int rows = 6 * static_cast<int>(used.size());
  Eigen::MatrixXd J(rows + 7, 7);
  const double step[7] = {1e-4, 1e-4, 1e-4, 1e-6, 1e-6, 1e-6, 1e-5};
  const double x0[7] = {r[0], r[1], r[2], 0, 0, 0, dt};
  PriorCost prior{in.nominal.r_b_cam_m,
                  R_bore0,
                  R_bore,
                  in.nominal.r_b_cam_sigma_m,
                  in.nominal.boresight_sigma_rad,
                  opt.dt_prior_sigma_s,
                  in.nominal.use_prior};
  double sum_chi2 = 0;
  for (int k = 0; k < 7; ++k) {
    double xp[7], xm[7];
    std::copy(x0, x0 + 7, xp);
    std::copy(x0, x0 + 7, xm);
    xp[k] += step[k];
    xm[k] -= step[k];
    for (size_t u = 0; u < used.size(); ++u) {
      const Image& im = ims[used[u]];
      Vector6d ep, em;
      if (!RigorousError(ctx, im, xp, &ep) || !RigorousError(ctx, im, xm, &em))
        return Status::Error("image " + im.id + ": t_trigger + Δt outside the POS");
      J.block<6, 1>(6 * static_cast<int>(u), k) = W[used[u]] * (ep - em) / (2 * step[k]);
    }
    double rp[7], rm[7];
    prior(xp, rp);
    prior(xm, rm);
    for (int q = 0; q < 7; ++q) J(rows + q, k) = (rp[q] - rm[q]) / (2 * step[k]);
  }
  for (int i : used) sum_chi2 += chi2[i];
  {
    double rp[7];
    prior(x0, rp);
    for (double v : rp) sum_chi2 += v * v;
  }
  const Matrix7d Nm = J.transpose() * J;
  Eigen::SelfAdjointEigenSolver<Matrix7d> es(Nm);
  if (es.eigenvalues().minCoeff() <= 0)
    return Status::Error(
        "rigorous: singular normal matrix (the geometry does not determine the "
        "calibration)");
  Matrix7d P = Nm.inverse();
  if (opt.pos_correlation_s > 0 || opt.att_correlation_s > 0 || opt.heading_correlation_s > 0 ||
      opt.eop_correlation_s > 0) {
    // Sandwich covariance: the POS errors of two images correlated by exp(-|t_i - t_j| / τ):
    // position and velocity errors in n (τ = pos_correlation_s), attitude errors in b
    // (roll and pitch: τ = att_correlation_s: a tilt from an accelerometer bias turns with the
    // aircraft, so it does not cancel between opposite headings; it is indistinguishable from the
    // boresight; heading: τ = heading_correlation_s, a wandering error that averages down).
    const Eigen::MatrixXd H = P * J.topRows(rows).transpose();  // 7 × rows
    Eigen::MatrixXd S = Eigen::MatrixXd::Identity(rows, rows);
    std::vector<Eigen::Matrix<double, 6, 9>> G(used.size());
    std::vector<Matrix9d> Pb(used.size());  // [dr_n, dv_n, phi_b]
    std::vector<Matrix9d> T(used.size());   // [dr_n, dv_n, phi_b] -> [dr_n, dv_n, phi_n]
    for (size_t u = 0; u < used.size(); ++u) {
      auto p = PosAtTime(*in.pos, in.frame, ims[used[u]].t, dt);
      if (!p.ok()) return p.status();
      G[u] = PosToResidual(*p, r, R_mount * R_bore);
      T[u].setIdentity();
      T[u].block<3, 3>(6, 6) = p->R_n_m.transpose() * p->R_b_m;  // R_b_n
      Pb[u] = T[u].transpose() * p->cov * T[u];
    }
    for (size_t a = 0; a < used.size(); ++a)
      for (size_t b = 0; b < used.size(); ++b) {
        if (a == b) continue;
        const double dtab = std::abs((ims[used[a]].t - ims[used[b]].t) * 1e-9);
        const double rp = opt.pos_correlation_s > 0 ? std::exp(-dtab / opt.pos_correlation_s) : 0;
        const double ra = opt.att_correlation_s > 0 ? std::exp(-dtab / opt.att_correlation_s) : 0;
        const double rh =
            opt.heading_correlation_s > 0 ? std::exp(-dtab / opt.heading_correlation_s) : 0;
        const double re = opt.eop_correlation_s > 0 ? std::exp(-dtab / opt.eop_correlation_s) : 0;
        if (re >= 1e-6) {
          // EOP errors of neighbouring images of a strip (the bundle's per-image covariance
          // has no cross terms): ρ·½(Σ_a + Σ_b).
          S.block<6, 6>(6 * a, 6 * b) +=
              W[used[a]] * (0.5 * re * (ims[used[a]].cov_eop + ims[used[b]].cov_eop)) *
              W[used[b]].transpose();
        }
        if (rp < 1e-6 && ra < 1e-6 && rh < 1e-6) continue;
        Eigen::Matrix<double, 9, 1> rho;
        rho << rp, rp, rp, rp, rp, rp, ra, ra, rh;
        const Matrix9d avg = 0.5 * (Pb[a] + Pb[b]);
        Matrix9d C = Matrix9d::Zero();
        for (int i = 0; i < 9; ++i)
          for (int j = 0; j < 9; ++j) C(i, j) = std::sqrt(rho[i] * rho[j]) * avg(i, j);
        const Matrix9d Pab = T[a] * C * T[b].transpose();
        S.block<6, 6>(6 * a, 6 * b) +=
            W[used[a]] * G[a] * Pab * G[b].transpose() * W[used[b]].transpose();
      }
    P = H * S * H.transpose() + P * J.bottomRows(7).transpose() * J.bottomRows(7) * P;
  }
  const int redundancy = rows + 7 - 7;
  const double s02 = redundancy > 0 ? sum_chi2 / redundancy : 1.0;
  // The a-priori covariance, inflated by σ0² when σ0 > 1 (unmodelled noise), never shrunk: the
  // weights are full covariances (EOP, POS, jitter), and errors common to all images (POS
  // attitude, the block's EOP errors) do not show in σ0.
  const Matrix7d Pd = P * std::max(1.0, s02);
  m.covariance = ToOpkCovariance(Pd, R_bore);
  m.covariance = 0.5 * (m.covariance + m.covariance.transpose()).eval();
  m.r_b_cam_m = r;
  m.boresight_rad = OpkVec(R_bore);
  m.dt_s = dt;
  m.dt_estimated = true;
  m.sigma0 = std::sqrt(std::max(0.0, s02));
  m.iterations = total_iterations;
  m.images_used = static_cast<int>(used.size());
  for (size_t i = 0; i < ims.size(); ++i)
    if (outlier[i]) m.outliers.push_back(ims[i].id);
  if (!m.covariance.allFinite() || !r.allFinite() || !std::isfinite(dt))
    return Status::Error("rigorous: no finite solution");
  m.computed = true;
  FillSigmas(&m);

  // Per-image values at the estimated exposure time, and the χ².
  for (size_t i = 0; i < ims.size(); ++i) {
    run->per_image[i].rigorous_chi2 = chi2[i];
    run->per_image[i].outlier = outlier[i];
  }

  // Observability: Δt against the lever arm along the mean body velocity.
  Vector3d u = Vector3d::Zero();
  for (int i : used) u += ims[i].v_b;
  Observability& ob = run->observability;
  double mean_speed = 0, var_speed = 0;
  if (u.norm() > 0) {
    u.normalize();
    for (int i : used) mean_speed += u.dot(ims[i].v_b);
    mean_speed /= used.size();
    for (int i : used) var_speed += std::pow(u.dot(ims[i].v_b) - mean_speed, 2);
    if (used.size() > 1) var_speed /= (used.size() - 1);
  }
  ob.speed_spread_mps = std::sqrt(var_speed);
  ob.mean_speed_mps = mean_speed;
  // From the flight's data alone (the priors left out): a prior on the lever arm determines Δt
  // through it but does not make the flight separate them. The normal matrix is scaled to a unit
  // diagonal and regularized by 1e-9 so that an exactly singular geometry gives |corr| → 1.
  const Eigen::MatrixXd Jd = J.topRows(rows);
  Matrix7d Nd = Jd.transpose() * Jd;
  Eigen::Matrix<double, 7, 1> dscale;
  for (int a = 0; a < 7; ++a) dscale[a] = Nd(a, a) > 0 ? 1 / std::sqrt(Nd(a, a)) : 1.0;
  Matrix7d Ns = dscale.asDiagonal() * Nd * dscale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix7d> ec(Ns);
  ob.condition_number =
      ec.eigenvalues().maxCoeff() / std::max(1e-300, std::abs(ec.eigenvalues().minCoeff()));
  Matrix7d Pd_data =
      dscale.asDiagonal() * (Ns + 1e-9 * Matrix7d::Identity()).inverse() * dscale.asDiagonal();
  // Inflated by σ0² when σ0 > 1, as the estimate's covariance. (Not the sandwich of the
  // correlated errors: with the regularized inverse it would shrink an unobservable direction
  // instead of leaving it unbounded.)
  Pd_data *= std::max(1.0, s02);
  const double var_a = u.dot(Pd_data.topLeftCorner<3, 3>() * u);
  const double cov_ad = u.dot(Pd_data.block<3, 1>(0, 6));
  ob.corr_dt_along_track =
      var_a > 0 && Pd_data(6, 6) > 0 ? cov_ad / std::sqrt(var_a * Pd_data(6, 6)) : 0;
  const double rho2 = std::min(ob.corr_dt_along_track * ob.corr_dt_along_track, 1.0 - 1e-12);
  ob.variance_inflation = 1 / (1 - rho2);
  ob.sd_dt_data_s = std::sqrt(std::max(0.0, Pd_data(6, 6)));
  ob.required_sd_dt_s = opt.required_dt_sigma_s;
  // σ(Δt) goes as 1 / (spread of the along-track speeds): the spread that would reach the
  // requirement with this many images and this EOP/POS noise.
  ob.speed_spread_needed_mps =
      ob.sd_dt_data_s > 0 ? ob.speed_spread_mps * ob.sd_dt_data_s / opt.required_dt_sigma_s : 0;
  ob.warning = !(ob.sd_dt_data_s <= opt.required_dt_sigma_s);
  const std::string what =
      "sigma(dt) from the flight alone " + FormatNumber("%.2f", ob.sd_dt_data_s * 1e3) +
      " ms, required " + FormatNumber("%.2f", opt.required_dt_sigma_s * 1e3) +
      " ms; corr(dt, along-track lever arm) " + FormatNumber("%.3f", ob.corr_dt_along_track) +
      ", which inflates both variances " + FormatNumber("%.0f", ob.variance_inflation) +
      "x; along-track speed " + FormatNumber("%.2f", mean_speed) + " +- " +
      FormatNumber("%.2f", ob.speed_spread_mps) + " m/s";
  if (ob.warning) {
    ob.message =
        "the exposure delay and the along-track lever arm cannot be separated by this flight (" +
        what +
        "): fly the calibration lines at two different ground speeds (e.g. each line once at "
        "cruise speed and once ~30 % slower, a spread of the along-track speeds of at least " +
        FormatNumber("%.1f", std::min(ob.speed_spread_needed_mps, 99.0)) +
        " m/s), in opposite headings (the opposite headings separate the boresight and a "
        "constant position error, only the second speed separates dt from the lever arm)";
    run->warnings.push_back(ob.message);
  } else {
    ob.message = "the exposure delay and the along-track lever arm are separated (" + what + ")";
  }
  return Status::Ok();
}

}  // namespace

const char* MethodName(int method) {
  switch (method) {
    case kTraditional:
      return "traditional";
    case kPaper:
      return "paper";
    default:
      return "rigorous";
  }
}

Result<CalibrationRun> Calibrate(const CalibrationInput& in, const CalibrationOptions& opt) {
  if (in.pos == nullptr || in.pos->samples.size() < 2)
    return Status::Error(in.pos_file + ": the POS has fewer than 2 samples");
  CalibrationRun run;
  run.flight = in.flight;
  run.events = static_cast<int>(in.events.size());
  run.eops = static_cast<int>(in.eops.size());
  std::map<std::string, const ImageEvent*> by_id;
  for (const auto& e : in.events) by_id[e.image_id] = &e;
  std::set<std::string> with_eop;
  std::vector<std::string> unknown, outside, dup;
  for (const auto& e : in.eops) {
    if (!with_eop.insert(e.image_id).second) dup.push_back(e.image_id);
    if (!by_id.count(e.image_id)) unknown.push_back(e.image_id);
  }
  if (!dup.empty()) return Status::Error(in.eops_file + ": images with two EOPs: " + IdList(dup));
  if (!unknown.empty())
    return Status::Error(in.eops_file + ": EOPs of images not in the image events " +
                         in.events_file + ": " + IdList(unknown));
  const GpsTime t0 = in.pos->samples.front().t, t1 = in.pos->samples.back().t;
  for (const auto& e : in.eops) {
    const GpsTime t = by_id[e.image_id]->t_trigger;
    if (t < t0 || t > t1)
      outside.push_back(e.image_id + " (" + FormatNumber("%.3f", t.seconds()) + " s)");
  }
  if (!outside.empty())
    return Status::Error(in.events_file + ": triggers outside the POS span " +
                         FormatNumber("%.3f", t0.seconds()) + " .. " +
                         FormatNumber("%.3f", t1.seconds()) + " s of " + in.pos_file + ": images " +
                         IdList(outside));
  for (const auto& e : in.events)
    if (!with_eop.count(e.image_id))
      run.left_out.push_back({e.image_id, "no EOP (not a calibration image)"});

  const Matrix3d R_mount = rot::NadirMountRcb();
  std::vector<Image> ims;
  for (const auto& e : in.eops) {
    const ImageEvent& ev = *by_id[e.image_id];
    Image im;
    im.id = e.image_id;
    im.t = ev.t_trigger;
    im.t_hotshoe = ev.t_hotshoe;
    im.C_m = e.C_m;
    im.R_c_m = rot::MatrixFromOpk(e.opk);
    Matrix6d T = Matrix6d::Zero();
    T.block<3, 3>(0, 3).setIdentity();
    T.block<3, 3>(3, 0) = OpkToRightRotation(e.opk);
    im.cov_eop = T * e.cov * T.transpose();
    auto p = PosAtTime(*in.pos, in.frame, ev.t_trigger, 0);
    if (!p.ok()) return Status::Error("image " + e.image_id + ": " + p.message());
    im.at_trigger = *p;
    im.v_b = p->R_b_m.transpose() * p->v_m;
    im.w_b = BodyRate(*in.pos, in.frame, ev.t_trigger);
    im.r_trad = p->R_b_m.transpose() * (im.C_m - p->r_m);
    im.R_c_b_trad = p->R_b_m.transpose() * im.R_c_m;
    ims.push_back(std::move(im));
  }
  std::sort(ims.begin(), ims.end(), [](const Image& a, const Image& b) { return a.t < b.t; });
  run.used = static_cast<int>(ims.size());
  if (run.used < opt.min_images) {
    std::vector<std::string> ids;
    for (const auto& im : ims) ids.push_back(im.id);
    return Status::Error(in.eops_file + ": only " + std::to_string(run.used) +
                         " calibration images (" + (ids.empty() ? "none" : IdList(ids)) +
                         "); at least " + std::to_string(opt.min_images) + " are needed");
  }
  run.per_image.resize(ims.size());
  for (size_t i = 0; i < ims.size(); ++i) {
    run.per_image[i].image_id = ims[i].id;
    run.per_image[i].t_trigger = ims[i].t;
  }

  // Hot-shoe delays (per image) and the jitter they show.
  HotshoeCheck& hs = run.hotshoe;
  hs.latency_known = opt.hotshoe_latency_s.has_value();
  hs.latency_s = opt.hotshoe_latency_s.value_or(0.0);
  for (const auto& im : ims)
    if (im.t_hotshoe)
      hs.per_image.emplace_back(im.id, (*im.t_hotshoe - im.t) * 1e-9 - hs.latency_s);
  hs.count = static_cast<int>(hs.per_image.size());
  if (hs.count > 0) {
    for (const auto& [id, d] : hs.per_image) hs.mean_delay_s += d;
    hs.mean_delay_s /= hs.count;
    for (const auto& [id, d] : hs.per_image) hs.sd_delay_s += std::pow(d - hs.mean_delay_s, 2);
    hs.sd_delay_s = hs.count > 1 ? std::sqrt(hs.sd_delay_s / (hs.count - 1)) : 0;
    hs.sd_mean_s = hs.sd_delay_s / std::sqrt(static_cast<double>(hs.count));
  }
  if (opt.exposure_jitter_s) {
    run.exposure_jitter_s = *opt.exposure_jitter_s;
    run.jitter_source = "option";
  } else if (hs.count >= 3) {
    run.exposure_jitter_s = hs.sd_delay_s;
    run.jitter_source = "hotshoe";
  } else {
    run.exposure_jitter_s = 0;
    run.jitter_source = "none";
  }

  if (opt.traditional || opt.paper) Traditional(ims, R_mount, &run);
  if (opt.paper || opt.rigorous) {
    if (Status s = Paper(ims, R_mount, opt, &run); !s) {
      if (opt.paper) return s;
      run.methods[kPaper] = MethodEstimate{};
    }
  }
  if (opt.rigorous) {
    if (Status s = Rigorous(ims, in, opt, R_mount, run.exposure_jitter_s, &run); !s) return s;
  }
  // Methods computed only as a start are not reported.
  if (!opt.traditional) run.methods[kTraditional] = MethodEstimate{};
  if (!opt.paper) run.methods[kPaper] = MethodEstimate{};

  // Per-image lever arm and boresight of each method.
  for (size_t i = 0; i < ims.size(); ++i) {
    PerImage& pi = run.per_image[i];
    const Image& im = ims[i];
    for (int k = 0; k < 3; ++k) {
      const MethodEstimate& m = run.methods[k];
      if (!m.computed) continue;
      Vector3d lever;
      Matrix3d R_c_b;
      if (k == kTraditional) {
        lever = im.r_trad;
        R_c_b = im.R_c_b_trad;
      } else if (k == kPaper) {
        lever = im.r_trad - im.v_b * m.dt_s;
        R_c_b = Exp(-im.w_b * m.dt_s) * im.R_c_b_trad;
      } else {
        auto p = PosAtTime(*in.pos, in.frame, im.t, m.dt_s);
        if (!p.ok()) return Status::Error("image " + im.id + ": " + p.message());
        lever = p->R_b_m.transpose() * (im.C_m - p->r_m);
        R_c_b = p->R_b_m.transpose() * im.R_c_m;
      }
      pi.lever_arm_b_m[k] = lever;
      pi.boresight_rad[k] = OpkVec(R_mount.transpose() * R_c_b);
      pi.residual[k].head<3>() = lever - m.r_b_cam_m;
      pi.residual[k].tail<3>() = OpkDiff(pi.boresight_rad[k], m.boresight_rad);
    }
    if (pi.outlier)
      run.left_out.push_back({pi.image_id, "rigorous: outlier (chi2 " +
                                               FormatNumber("%.1f", pi.rigorous_chi2) + " > " +
                                               FormatNumber("%.1f", opt.outlier_chi2) + ")"});
  }
  if (run.methods[kRigorous].computed && hs.count > 0) {
    const MethodEstimate& m = run.methods[kRigorous];
    hs.estimate_minus_mean_s = m.dt_s - hs.mean_delay_s;
    const double s = std::sqrt(m.sd_dt_s * m.sd_dt_s + hs.sd_mean_s * hs.sd_mean_s);
    hs.z = s > 0 ? hs.estimate_minus_mean_s / s : 0;
  }
  return run;
}

SystemCalibration ToSystemCalibration(const CalibrationRun& run, int method) {
  const MethodEstimate& m = run.methods[method];
  SystemCalibration c;
  c.method = MethodName(method);
  c.flight = run.flight;
  c.images_used = m.images_used;
  c.r_b_cam_m = m.r_b_cam_m;
  c.boresight = {m.boresight_rad[0], m.boresight_rad[1], m.boresight_rad[2]};
  c.dt_s = m.dt_s;
  c.dt_estimated = m.dt_estimated;
  c.covariance = m.covariance;
  return c;
}

}  // namespace dgkit::calib
