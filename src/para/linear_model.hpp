#pragma once
/// A linear model with constant matrices and a prescribed load (verification of integrators):
///   r(t, u, v, a) = M a + C v + K u − f(t),   J = c_u K + c_v C + c_a M.
/// M, C, K live on one fixed pattern (the union of their entries plus the diagonal). The energy
/// parts are KE = ½ vᵀ M v, SE = ½ uᵀ K u (reported as `strain_membrane`), F_ext = f(t),
/// C v as the damping force, no drag and no cables. Nothing is left out of J.
/// Used for the SDOF and multi-DOF closed-form tests and the "sdof" verification problem.
#include <functional>
#include <vector>

#include <Eigen/SparseCore>

#include "para/model.hpp"

namespace para {

class LinearModel final : public Model {
 public:
  /// f(t) written into `f` (already sized n; the callee must not resize it).
  using Load = std::function<void(double t, Vec& f)>;
  using Triplet = Eigen::Triplet<double, int>;

  /// Dense M, C, K (n × n; C may be empty for no damping). Entries that are exactly zero in all
  /// three matrices are left out of the pattern. Throws InputError on a size mismatch, a
  /// non-finite entry or a non-positive lumped mass.
  LinearModel(const MatX& M, const MatX& C, const MatX& K, Load f = {});
  /// Triplets (duplicates are summed) on an n × n pattern.
  LinearModel(int n, const std::vector<Triplet>& M, const std::vector<Triplet>& C,
              const std::vector<Triplet>& K, Load f = {});
  /// Rayleigh damping C = η M + λ K (docs/formulation.md §6) from dense M and K.
  static LinearModel rayleigh(const MatX& M, const MatX& K, double eta, double lambda, Load f = {});
  /// M_, C_ and K_ point at pattern_: a copy or a move would leave them pointing at the source's.
  /// Returned by value as prvalues only (guaranteed elision).
  LinearModel(const LinearModel&) = delete;
  LinearModel& operator=(const LinearModel&) = delete;

  int n_dofs() const override { return pattern_.n(); }
  const SparsityPattern& pattern() const override { return pattern_; }
  void mass(PatternMatrix& M) const override;
  void lumped_mass(Vec& m) const override { m = lumped_; }
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override;
  Status jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                  PatternMatrix& J) const override;
  void energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override;
  /// The stored matrices (dense copies; tests and small problems only).
  MatX mass_dense() const { return M_.to_dense(); }
  MatX damping_dense() const { return C_.to_dense(); }
  MatX stiffness_dense() const { return K_.to_dense(); }

 private:
  void build(int n, const std::vector<Triplet>& M, const std::vector<Triplet>& C,
             const std::vector<Triplet>& K);

  SparsityPattern pattern_;
  PatternMatrix M_, C_, K_;
  Vec lumped_;
  Load load_;
  bool damped_ = false;
  mutable Vec work_;  ///< f(t); a model serves one caller at a time
};

}  // namespace para
