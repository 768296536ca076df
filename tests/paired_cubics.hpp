#pragma once
// A small nonlinear system whose pattern object can be assigned another structure of the same size
// in place: what a solver's rebinding by SparsityPattern::identity must notice.
#include <gtest/gtest.h>

#include <array>

#include "para/solve/nonlinear_solver.hpp"
#include "para/sparse/sparsity.hpp"

namespace para::test {

/// Four cubic springs to ground coupled in pairs, g_i = x_i³ + x_i + k (x_i − x_p(i)) − b_i, on
/// the pattern of the pairs {0, 1}, {2, 3} or (after recouple()) {0, 2}, {1, 3}: two structures of
/// the same size, 8 entries each. recouple() assigns the new structure to the same pattern object.
class PairedCubics final : public NonlinearSystem {
 public:
  PairedCubics() : pattern_(SparsityPattern::from_elements(4, {{0, 1}, {2, 3}})), root_(4), b_(4) {
    root_ << 0.8, -0.4, 1.3, 0.5;
    rebuild_b();
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  Status eval(const Vec& x, Vec& g) override {
    g.resize(4);
    raw(x, g);
    g -= b_;
    return Status::Ok;
  }
  Status eval_jacobian(const Vec& x, PatternMatrix& J) override {
    J.set_zero();
    for (int i = 0; i < 4; ++i) {
      J.values()[pattern_.slot(i, i)] = 3 * x[i] * x[i] + 1 + k_;
      J.values()[pattern_.slot(i, partner_[i])] = -k_;
    }
    return Status::Ok;
  }
  void recouple() {
    const SparsityPattern recoupled = SparsityPattern::from_elements(4, {{0, 2}, {1, 3}});
    pattern_ = recoupled;  // a copy assignment: the arrays keep their buffers
    partner_ = {2, 3, 0, 1};
    rebuild_b();
  }
  const Vec& root() const { return root_; }

 private:
  void raw(const Vec& x, Vec& g) const {
    for (int i = 0; i < 4; ++i) g[i] = x[i] * x[i] * x[i] + x[i] + k_ * (x[i] - x[partner_[i]]);
  }
  void rebuild_b() { raw(root_, b_); }
  SparsityPattern pattern_;
  std::array<int, 4> partner_{1, 0, 3, 2};
  double k_ = 5.0;
  Vec root_, b_;
};

/// Solves the system, recouples it in place and solves again: `solver` must notice the new
/// structure and reach the new root (to `tol`, ∞-norm). Returns the second solve's report.
inline SolveReport solve_before_and_after_recoupling(NonlinearSolver& solver, double tol) {
  PairedCubics sys;
  Vec x = Vec::Zero(4);
  EXPECT_EQ(solver.solve(sys, x).status, Status::Ok);
  EXPECT_LT((x - sys.root()).lpNorm<Eigen::Infinity>(), tol);
  const int* buffer = sys.pattern().row_idx().data();
  sys.recouple();
  EXPECT_EQ(sys.pattern().row_idx().data(), buffer) << "the buffers were to be kept";
  x.setZero();
  const SolveReport r = solver.solve(sys, x);
  EXPECT_EQ(r.status, Status::Ok) << r.note;
  EXPECT_LT((x - sys.root()).lpNorm<Eigen::Infinity>(), tol);
  return r;
}

}  // namespace para::test
