// One more sparse LU code, for bench/bm_problem_solvers.cpp only: SuperLU (supernodal,
// left-looking, partial pivoting with a diagonal threshold). It is not a run's solver: it is
// measured against KLU, UMFPACK and MUMPS on the problems' Jacobians (docs/performance.md §2), so
// it lives with the benchmarks.
#pragma once

#include <slu_ddefs.h>

#include <span>
#include <string>
#include <vector>

#include "para/sparse/sparsity.hpp"
#include "para/types.hpp"

namespace para::bench {

/// SuperLU 5 on a fixed pattern: the column ordering once (get_perm_c), then per factorization
/// the column permutation applied (sp_preorder) and dgstrf. fact = SamePattern pivots anew (as
/// UMFPACK's numeric factorization); SamePattern_SameRowPerm keeps the first factorization's row
/// order (as KLU's refactor) and L's and U's storage (SuperLU's own rule: SamePattern needs them
/// freed and allocates them anew, SamePattern_SameRowPerm writes into them).
class SuperLu {
 public:
  SuperLu(const SparsityPattern& p, colperm_t ordering, fact_t refactor, double pivot_threshold)
      : n_(p.n()),
        col_ptr_(p.col_ptr().begin(), p.col_ptr().end()),
        row_idx_(p.row_idx().begin(), p.row_idx().end()),
        values_(p.nnz(), 0.0),
        perm_c_(n_),
        perm_r_(n_),
        etree_(n_),
        refactor_(refactor) {
    set_default_options(&options_);
    options_.ColPerm = ordering;
    options_.Equil = NO;
    options_.DiagPivotThresh = pivot_threshold;
    options_.PrintStat = NO;
    StatInit(&stat_);
    dCreate_CompCol_Matrix(&A_, n_, n_, p.nnz(), values_.data(), row_idx_.data(), col_ptr_.data(), SLU_NC,
                           SLU_D, SLU_GE);
    get_perm_c(ordering, &A_, perm_c_.data());
  }
  SuperLu(const SuperLu&) = delete;
  SuperLu& operator=(const SuperLu&) = delete;
  ~SuperLu() {
    release_factors();
    Destroy_SuperMatrix_Store(&A_);
    StatFree(&stat_);
  }

  /// Factors values (the pattern's order); false with a message when SuperLU reports info ≠ 0.
  bool factor(std::span<const double> values, std::string& error) {
    std::copy(values.begin(), values.end(), values_.begin());
    options_.Fact = factored_once_ ? refactor_ : DOFACT;
    if (options_.Fact != SamePattern_SameRowPerm) release_factors();
    SuperMatrix AC;
    sp_preorder(&options_, &A_, perm_c_.data(), etree_.data(), &AC);
    int info = 0;
    stat_.ops[FACT] = 0;
    dgstrf(&options_, &AC, sp_ienv(2), sp_ienv(1), etree_.data(), nullptr, 0, perm_c_.data(), perm_r_.data(),
           &L_, &U_, &glu_, &stat_, &info);
    Destroy_CompCol_Permuted(&AC);
    // 1 ≤ info ≤ n: U singular, L and U formed; info > n: its memory ran out, and what L and U
    // point to may be freed already: abandoned (a leak, on a failure that ends the benchmark),
    // and the next factorization starts afresh.
    allocated_ = info >= 0 && info <= n_;
    if (info > n_) factored_once_ = false;
    ok_ = info == 0;
    factored_once_ = factored_once_ || ok_;
    if (info != 0) error = "SuperLU dgstrf: info = " + std::to_string(info);
    return ok_;
  }

  /// x = A⁻¹ b on the last factors.
  bool solve(const Vec& b, Vec& x) {
    if (!ok_) return false;
    x = b;
    SuperMatrix B;
    dCreate_Dense_Matrix(&B, n_, 1, x.data(), n_, SLU_DN, SLU_D, SLU_GE);
    int info = 0;
    dgstrs(NOTRANS, &L_, &U_, perm_c_.data(), perm_r_.data(), &B, &stat_, &info);
    Destroy_SuperMatrix_Store(&B);
    return info == 0;
  }

  /// The last factorization's flops (SuperLU's count).
  double flops() const { return stat_.ops[FACT]; }

  /// Entries of L + U of the last factorization.
  double lu_nnz() const {
    if (!ok_) return 0;
    const auto* l = static_cast<const SCformat*>(L_.Store);
    const auto* u = static_cast<const NCformat*>(U_.Store);
    return static_cast<double>(l->nnz) + u->nnz - n_;
  }

 private:
  void release_factors() {
    if (!allocated_) return;
    Destroy_SuperNode_Matrix(&L_);
    Destroy_CompCol_Matrix(&U_);
    allocated_ = ok_ = false;
  }

  int n_;
  std::vector<int> col_ptr_, row_idx_;
  std::vector<double> values_;
  std::vector<int> perm_c_, perm_r_, etree_;
  fact_t refactor_;
  superlu_options_t options_{};
  SuperLUStat_t stat_{};
  GlobalLU_t glu_{};
  SuperMatrix A_{}, L_{}, U_{};
  bool allocated_ = false, ok_ = false, factored_once_ = false;
};

}  // namespace para::bench
