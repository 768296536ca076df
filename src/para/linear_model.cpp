#include "para/linear_model.hpp"

#include <cmath>
#include <string>

namespace para {

namespace {

std::vector<LinearModel::Triplet> dense_triplets(const MatX& A, const char* what, int n) {
  if (A.size() == 0) return {};
  if (A.rows() != n || A.cols() != n)
    throw InputError(std::string("linear model: ") + what + " is " + std::to_string(A.rows()) + " x " +
                     std::to_string(A.cols()) + ", expected " + std::to_string(n) + " x " +
                     std::to_string(n));
  std::vector<LinearModel::Triplet> t;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (A(i, j) != 0.0) t.emplace_back(i, j, A(i, j));
  return t;
}

}  // namespace

LinearModel::LinearModel(const MatX& M, const MatX& C, const MatX& K, Load f) : load_(std::move(f)) {
  const int n = static_cast<int>(M.rows());
  build(n, dense_triplets(M, "M", n), dense_triplets(C, "C", n), dense_triplets(K, "K", n));
}

LinearModel::LinearModel(int n, const std::vector<Triplet>& M, const std::vector<Triplet>& C,
                         const std::vector<Triplet>& K, Load f)
    : load_(std::move(f)) {
  build(n, M, C, K);
}

LinearModel LinearModel::rayleigh(const MatX& M, const MatX& K, double eta, double lambda, Load f) {
  if (!(std::isfinite(eta) && eta >= 0)) throw InputError("linear model: Rayleigh eta must be >= 0");
  if (!(std::isfinite(lambda) && lambda >= 0)) throw InputError("linear model: Rayleigh lambda must be >= 0");
  return LinearModel(M, MatX(eta * M + lambda * K), K, std::move(f));
}

void LinearModel::build(int n, const std::vector<Triplet>& M, const std::vector<Triplet>& C,
                        const std::vector<Triplet>& K) {
  if (n <= 0) throw InputError("linear model: needs at least one DOF");
  std::vector<ElementDofs> entries;
  auto check = [&](const std::vector<Triplet>& list, const char* what) {
    for (const auto& t : list) {
      if (t.row() < 0 || t.row() >= n || t.col() < 0 || t.col() >= n)
        throw InputError(std::string("linear model: ") + what + " entry (" + std::to_string(t.row()) + ", " +
                         std::to_string(t.col()) + ") outside " + std::to_string(n) + " x " +
                         std::to_string(n));
      if (!std::isfinite(t.value()))
        throw InputError(std::string("linear model: ") + what + " entry (" + std::to_string(t.row()) + ", " +
                         std::to_string(t.col()) + ") is not finite");
      entries.push_back({t.row(), t.col()});
    }
  };
  check(M, "M");
  check(C, "C");
  check(K, "K");
  // A 2-DOF "element" {i, j} puts (i, j), (j, i), (i, i), (j, j) into the pattern: the pattern is
  // structurally symmetric, as the symmetric and KLU solvers expect.
  pattern_ = SparsityPattern::from_elements(n, entries);
  M_ = PatternMatrix(pattern_);
  C_ = PatternMatrix(pattern_);
  K_ = PatternMatrix(pattern_);
  auto fill = [&](PatternMatrix& A, const std::vector<Triplet>& list) {
    for (const auto& t : list) A.values()[pattern_.slot(t.row(), t.col())] += t.value();
  };
  fill(M_, M);
  fill(C_, C);
  fill(K_, K);
  damped_ = !C.empty();
  Vec ones = Vec::Ones(n);
  M_.multiply(ones, lumped_);
  for (int i = 0; i < n; ++i)
    if (!(lumped_[i] > 0))
      throw InputError("linear model: DOF " + std::to_string(i) + " has lumped mass " +
                       std::to_string(lumped_[i]) + " (must be > 0)");
  work_ = Vec::Zero(n);
}

void LinearModel::mass(PatternMatrix& M) const {
  std::copy(M_.values().begin(), M_.values().end(), M.values().begin());
}

Status LinearModel::residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const {
  const int n = n_dofs();
  r.setZero(n);
  const auto cp = pattern_.col_ptr();
  const auto ri = pattern_.row_idx();
  const auto m = M_.values(), c = C_.values(), k = K_.values();
  for (int j = 0; j < n; ++j)
    for (int s = cp[j]; s < cp[j + 1]; ++s) r[ri[s]] += m[s] * a[j] + c[s] * v[j] + k[s] * u[j];
  if (load_) {
    work_.setZero();
    load_(t, work_);
    r -= work_;
  }
  return r.allFinite() ? Status::Ok : Status::Recoverable;
}

Status LinearModel::jacobian(double, const Vec&, const Vec&, const Vec&, JacobianCoeffs c,
                             PatternMatrix& J) const {
  auto out = J.values();
  const auto m = M_.values(), d = C_.values(), k = K_.values();
  for (std::size_t s = 0; s < out.size(); ++s) out[s] = c.c_u * k[s] + c.c_v * d[s] + c.c_a * m[s];
  return Status::Ok;
}

void LinearModel::energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const {
  const int n = n_dofs();
  M_.multiply(v, e.f_damp);  // M v, reused below
  e.kinetic = 0.5 * v.dot(e.f_damp);
  K_.multiply(u, e.f_drag);  // K u, reused below
  e.strain_membrane = 0.5 * u.dot(e.f_drag);
  e.strain_cable = 0;
  C_.multiply(v, e.f_damp);
  e.f_drag.setZero(n);
  e.f_ext.setZero(n);
  if (load_) load_(t, e.f_ext);
  e.cut_length.resize(0);
  e.dPi_dL0.resize(0);
}

}  // namespace para
