#include "para/solve/preconditioned_gmres.hpp"

#include <cmath>
#include <string>

namespace para {

void PreconditionedGmres::reserve(int n, int max_iters) {
  if (static_cast<int>(v_.size()) < max_iters + 1) v_.resize(max_iters + 1);
  if (static_cast<int>(z_.size()) < max_iters) z_.resize(max_iters);
  for (auto& v : v_)
    if (v.size() != n) v.setZero(n);
  for (auto& z : z_)
    if (z.size() != n) z.setZero(n);
  if (h_.rows() < max_iters + 1 || h_.cols() < max_iters) h_.setZero(max_iters + 1, max_iters);
  if (cs_.size() < max_iters) {
    cs_.setZero(max_iters);
    sn_.setZero(max_iters);
    y_.setZero(max_iters);
  }
  if (gamma_.size() < max_iters + 1) gamma_.setZero(max_iters + 1);
  if (w_.size() != n) w_.setZero(n);
}

PreconditionedGmres::Result PreconditionedGmres::solve(const PatternMatrix& A, LinearSolver& M, const Vec& b,
                                                       Vec& x, double rel_tol, int max_iters) {
  Result res;
  if (max_iters < 1) {
    res.error = "GMRES: max_iters = " + std::to_string(max_iters) + " < 1";
    return res;
  }
  const int n = static_cast<int>(b.size());
  reserve(n, max_iters);
  x.setZero(n);
  const double beta = b.norm();
  if (!std::isfinite(beta)) {
    res.error = "GMRES: non-finite right-hand side";
    return res;
  }
  if (beta == 0) {
    res.converged = true;
    res.relative_residual = 0;
    return res;
  }
  v_[0] = b / beta;
  gamma_.setZero();
  gamma_(0) = beta;
  int k = 0;  // Krylov vectors in the solution
  for (int j = 0; j < max_iters; ++j) {
    if (M.solve(v_[j], z_[j]) != Status::Ok) {
      res.error = "GMRES: preconditioner solve failed: " + M.last_error();
      return res;
    }
    A.multiply(z_[j], w_);
    // Arnoldi, modified Gram–Schmidt: h_ij = (w, v_i), w ← w − h_ij v_i.
    for (int i = 0; i <= j; ++i) {
      h_(i, j) = w_.dot(v_[i]);
      w_.noalias() -= h_(i, j) * v_[i];
    }
    const double h_next = w_.norm();
    // The earlier rotations on the new column, then the one that zeroes h_{j+1,j}.
    for (int i = 0; i < j; ++i) {
      const double t = cs_(i) * h_(i, j) + sn_(i) * h_(i + 1, j);
      h_(i + 1, j) = -sn_(i) * h_(i, j) + cs_(i) * h_(i + 1, j);
      h_(i, j) = t;
    }
    const double r = std::hypot(h_(j, j), h_next);
    if (!std::isfinite(r) || r == 0) {
      res.error = "GMRES: breakdown (a singular or non-finite Hessenberg column)";
      return res;
    }
    cs_(j) = h_(j, j) / r;
    sn_(j) = h_next / r;
    h_(j, j) = r;
    gamma_(j + 1) = -sn_(j) * gamma_(j);
    gamma_(j) = cs_(j) * gamma_(j);
    k = j + 1;
    res.iterations = k;
    res.relative_residual = std::abs(gamma_(j + 1)) / beta;
    if (res.relative_residual <= rel_tol || h_next == 0) break;  // converged, or A M⁻¹'s invariant subspace
    v_[j + 1] = w_ / h_next;
  }
  // y = R⁻¹ γ (R: the rotated k×k Hessenberg), x = Z y.
  for (int i = k - 1; i >= 0; --i) {
    double s = gamma_(i);
    for (int l = i + 1; l < k; ++l) s -= h_(i, l) * y_(l);
    y_(i) = s / h_(i, i);
  }
  for (int i = 0; i < k; ++i) x.noalias() += y_(i) * z_[i];
  res.converged = res.relative_residual <= rel_tol && x.allFinite();
  if (!x.allFinite()) res.error = "GMRES: non-finite solution";
  return res;
}

}  // namespace para
