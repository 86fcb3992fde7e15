// Covariances through the Schur complement (schur_covariance.hpp).
#include "schur_covariance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace dgkit::photo::detail {

namespace {

// The a-part in blocks: block i < n_e is EOP i (6 columns from 6i), block n_e the camera (t_cam
// columns from 6 n_e).
struct ABlocks {
  int n_e = 0, t_cam = 0;
  int block_of(int col) const { return col < 6 * n_e ? col / 6 : n_e; }
  int start(int b) const { return b < n_e ? 6 * b : 6 * n_e; }
  int size(int b) const { return b < n_e ? 6 : t_cam; }
};

// S as a map of blocks (lower and upper), assembled without a dense a_dim x a_dim matrix.
class BlockSum {
 public:
  explicit BlockSum(ABlocks ab) : ab_(ab) {}
  Eigen::MatrixXd& At(int bi, int bj) {
    const uint64_t key = static_cast<uint64_t>(bi) << 32 | static_cast<uint32_t>(bj);
    auto it = blocks_.find(key);
    if (it == blocks_.end())
      it = blocks_.emplace(key, Eigen::MatrixXd::Zero(ab_.size(bi), ab_.size(bj))).first;
    return it->second;
  }
  void AddEntry(int c, int d, double v) {
    const int bi = ab_.block_of(c), bj = ab_.block_of(d);
    At(bi, bj)(c - ab_.start(bi), d - ab_.start(bj)) += v;
  }
  Eigen::SparseMatrix<double> ToSparse(int a_dim) const {
    std::vector<Eigen::Triplet<double>> t;
    size_t nnz = 0;
    for (const auto& [key, m] : blocks_) nnz += static_cast<size_t>(m.size());
    t.reserve(nnz);
    for (const auto& [key, m] : blocks_) {
      const int bi = static_cast<int>(key >> 32), bj = static_cast<int>(key & 0xffffffffu);
      for (int c = 0; c < m.cols(); ++c)
        for (int r = 0; r < m.rows(); ++r)
          if (m(r, c) != 0) t.emplace_back(ab_.start(bi) + r, ab_.start(bj) + c, m(r, c));
    }
    Eigen::SparseMatrix<double> S(a_dim, a_dim);
    S.setFromTriplets(t.begin(), t.end());
    return S;
  }
  size_t blocks() const { return blocks_.size(); }

 private:
  ABlocks ab_;
  std::unordered_map<uint64_t, Eigen::MatrixXd> blocks_;
};

// The entries of C = S⁻¹ on the pattern of S's Cholesky factor (Takahashi, Fagan, Chen 1973, as
// "selected inversion": Z = (P S Pᵀ)⁻¹ on struct(L), columns from the last to the first:
//   Z_jj = 1/L_jj² − (1/L_jj) Σ_{k>j} L_kj Z_kj,   Z_ij = −(1/L_jj) Σ_{k>j} L_kj Z_ik  (i > j),
// where the sums run over struct(L_:j), which is closed: i, k in it ⇒ Z_ik is on the pattern).
class SelectedInverse {
 public:
  bool Compute(const Eigen::SparseMatrix<double>& S, std::string* why) {
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt;
    llt.compute(S);
    if (llt.info() != Eigen::Success) {
      *why = "the reduced normal matrix is not positive definite";
      return false;
    }
    L_ = llt.matrixL();
    L_.makeCompressed();
    const int n = static_cast<int>(L_.cols());
    perm_.resize(n);
    const auto& P = llt.permutationP();
    for (int i = 0; i < n; ++i) perm_[i] = P.indices()(i);  // S index i -> factor index
    const int* outer = L_.outerIndexPtr();
    const int* inner = L_.innerIndexPtr();
    const double* lv = L_.valuePtr();
    for (int j = 0; j < n; ++j) {
      if (outer[j] == outer[j + 1] || inner[outer[j]] != j) {
        *why = "the factor has no diagonal entry";
        return false;
      }
      if (!std::is_sorted(inner + outer[j], inner + outer[j + 1])) {
        *why = "internal: unsorted factor column";
        return false;
      }
    }
    z_.assign(L_.nonZeros(), 0.0);
    std::vector<double> y;
    for (int j = n - 1; j >= 0; --j) {
      const int b = outer[j], e = outer[j + 1];
      const int r = e - b - 1;  // off-diagonal entries: rows R[0..r) = inner[b+1..e)
      const int* R = inner + b + 1;
      const double* l = lv + b + 1;
      // y = Z_RR l, Z_RR read column by column: for R[u], the rows R[u..r) are all in column R[u]
      // (the pattern is closed), found by one merge walk down that column.
      y.assign(r, 0.0);
      for (int u = 0; u < r; ++u) {
        const int c = R[u];
        int q = outer[c];
        const int qe = outer[c + 1];
        for (int w = u; w < r; ++w) {
          while (q < qe && inner[q] < R[w]) ++q;
          if (q == qe || inner[q] != R[w]) {
            z_[b] = std::numeric_limits<double>::quiet_NaN();  // cannot happen (closed pattern)
            break;
          }
          const double z = z_[q];
          y[w] += z * l[u];
          if (w != u) y[u] += z * l[w];
        }
      }
      const double ljj = lv[b];
      double sum = 0;
      for (int u = 0; u < r; ++u) {
        z_[b + 1 + u] = -y[u] / ljj;
        sum += l[u] * z_[b + 1 + u];
      }
      z_[b] = 1.0 / (ljj * ljj) - sum / ljj;
    }
    return true;
  }
  // C(a, b) of the original ordering; both must be on the pattern (true for entries of S).
  double operator()(int a, int b) const {
    const int i = perm_[a], j = perm_[b];
    return Z(std::max(i, j), std::min(i, j));
  }
  int64_t factor_nonzeros() const { return L_.nonZeros(); }

 private:
  double Z(int i, int j) const {  // i >= j, in struct(L_:j)
    const int* inner = L_.innerIndexPtr();
    const int* b = inner + L_.outerIndexPtr()[j];
    const int* e = inner + L_.outerIndexPtr()[j + 1];
    const int* it = std::lower_bound(b, e, i);
    if (it == e || *it != i) return std::numeric_limits<double>::quiet_NaN();
    return z_[static_cast<size_t>(it - inner)];
  }
  Eigen::SparseMatrix<double> L_;
  std::vector<int> perm_;
  std::vector<double> z_;
};

struct PointBlock {
  std::vector<int> cols;  // a-columns seen
  Eigen::MatrixXd G;      // V⁻¹ Wᵀ (3 x m)
  Eigen::Matrix3d Vinv;
};

// The outputs from the entries C(a, b) of S⁻¹ that they need (on the pattern of S). The points
// take C in a-blocks (an EOP, the camera), each block of a pair of images fetched once.
template <typename Cov>
void Fill(const Cov& C, const ABlocks& ab, const std::vector<int>& camera_free,
          const std::vector<PointBlock>& pb, SchurCovariance* out) {
  const int n_e = ab.n_e, t_cam = ab.t_cam;
  std::unordered_map<uint64_t, Eigen::MatrixXd> cache;
  auto block = [&](int bi, int bj) -> const Eigen::MatrixXd& {
    const uint64_t key = static_cast<uint64_t>(bi) << 32 | static_cast<uint32_t>(bj);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    Eigen::MatrixXd m(ab.size(bi), ab.size(bj));
    for (int r = 0; r < m.rows(); ++r)
      for (int c = 0; c < m.cols(); ++c) m(r, c) = C(ab.start(bi) + r, ab.start(bj) + c);
    return cache.emplace(key, std::move(m)).first->second;
  };
  out->eop.assign(n_e, Eigen::Matrix<double, 6, 6>::Zero());
  for (int i = 0; i < n_e; ++i) out->eop[i] = block(i, i);
  out->camera = Eigen::MatrixXd::Zero(10, 10);
  out->camera_eop.assign(n_e, Eigen::Matrix<double, 10, 6>::Zero());
  if (t_cam > 0) {
    const Eigen::MatrixXd& cc = block(n_e, n_e);
    for (int q = 0; q < t_cam; ++q)
      for (int r = 0; r < t_cam; ++r) out->camera(camera_free[q], camera_free[r]) = cc(q, r);
    for (int i = 0; i < n_e; ++i) {
      const Eigen::MatrixXd& ce = block(n_e, i);
      for (int q = 0; q < t_cam; ++q)
        for (int k = 0; k < 6; ++k) out->camera_eop[i](camera_free[q], k) = ce(q, k);
    }
  }
  out->point.assign(pb.size(), Eigen::Matrix3d::Zero());
  for (size_t j = 0; j < pb.size(); ++j) {
    const auto& b = pb[j];
    const int m = static_cast<int>(b.cols.size());
    std::vector<std::pair<int, int>> runs;  // (block, first local column); columns are sorted
    for (int c = 0; c < m; ++c)
      if (c == 0 || ab.block_of(b.cols[c]) != ab.block_of(b.cols[c - 1]))
        runs.emplace_back(ab.block_of(b.cols[c]), c);
    Eigen::MatrixXd Cs(m, m);
    for (size_t u = 0; u < runs.size(); ++u) {
      const int cu = runs[u].second, nu = (u + 1 < runs.size() ? runs[u + 1].second : m) - cu;
      for (size_t v = 0; v < runs.size(); ++v) {
        const int cv = runs[v].second, nv = (v + 1 < runs.size() ? runs[v + 1].second : m) - cv;
        const Eigen::MatrixXd& blk = block(runs[u].first, runs[v].first);
        for (int c = 0; c < nu; ++c)
          for (int d = 0; d < nv; ++d)
            Cs(cu + c, cv + d) = blk(b.cols[cu + c] - ab.start(runs[u].first),
                                     b.cols[cv + d] - ab.start(runs[v].first));
      }
    }
    out->point[j] = b.Vinv + b.G * Cs * b.G.transpose();
  }
}

}  // namespace

bool ComputeSchurCovariance(ceres::Problem* problem, const std::vector<double*>& eops,
                            double* camera, const std::vector<int>& camera_free,
                            const std::vector<double*>& points, int num_threads,
                            SchurCovariance* out, std::string* why, bool dense) {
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
  const ABlocks ab{n_e, t_cam};
  BlockSum S(ab);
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
        S.AddEntry(J.cols[q], J.cols[s], J.values[q] * J.values[s]);
  }
  // Per point: its a-columns, W_j (m x 3), V_j (3 x 3); S += U_j − W_j V_j⁻¹ W_jᵀ.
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
    // Local columns in runs of one a-block each (the columns are sorted).
    std::vector<std::pair<int, int>> runs;  // (block, first local column)
    for (int c = 0; c < m; ++c)
      if (c == 0 || ab.block_of(b.cols[c]) != ab.block_of(b.cols[c - 1]))
        runs.emplace_back(ab.block_of(b.cols[c]), c);
    for (size_t u = 0; u < runs.size(); ++u) {
      const int cu = runs[u].second, nu = (u + 1 < runs.size() ? runs[u + 1].second : m) - cu;
      for (size_t v = 0; v < runs.size(); ++v) {
        const int cv = runs[v].second, nv = (v + 1 < runs.size() ? runs[v + 1].second : m) - cv;
        Eigen::MatrixXd& blk = S.At(runs[u].first, runs[v].first);
        for (int c = 0; c < nu; ++c)
          for (int d = 0; d < nv; ++d)
            blk(b.cols[cu + c] - ab.start(runs[u].first),
                b.cols[cv + d] - ab.start(runs[v].first)) += R(cu + c, cv + d);
      }
    }
  }
  const Eigen::SparseMatrix<double> S_sparse = S.ToSparse(a_dim);
  if (!dense) {
    SelectedInverse C;
    if (!C.Compute(S_sparse, why)) return false;
    for (int i = 0; i < a_dim; ++i) {
      if (!(C(i, i) > 0) || !std::isfinite(C(i, i))) {
        *why = "the reduced normal matrix is numerically singular";
        return false;
      }
    }
    Fill(C, ab, camera_free, pb, out);
    bool finite = true;
    for (const auto& e : out->eop) finite &= e.allFinite();
    for (const auto& p : out->point) finite &= p.allFinite();
    finite &= out->camera.allFinite();
    if (!finite) {
      *why = "internal: a covariance entry is off the factor's pattern";
      return false;
    }
    return true;
  }
  const Eigen::MatrixXd S_dense = Eigen::MatrixXd(S_sparse);
  Eigen::LLT<Eigen::MatrixXd> llt(S_dense);
  if (llt.info() != Eigen::Success) {
    *why = "the reduced normal matrix is not positive definite";
    return false;
  }
  const Eigen::MatrixXd C = llt.solve(Eigen::MatrixXd::Identity(a_dim, a_dim));
  if (!C.allFinite() || (C.diagonal().array() <= 0).any()) {
    *why = "the reduced normal matrix is numerically singular";
    return false;
  }
  Fill([&C](int a, int b) { return C(a, b); }, ab, camera_free, pb, out);
  return true;
}

}  // namespace dgkit::photo::detail
