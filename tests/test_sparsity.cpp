// The fixed sparsity pattern, its scatter map and the zero-copy view.
#include <gtest/gtest.h>

#include <utility>

#include <Eigen/SparseCore>
#include <limits>
#include <random>

#include "demo_scene.hpp"
#include "para/fe/structural_model.hpp"
#include "para/sparse/sparsity.hpp"

namespace para {
namespace {

TEST(Sparsity, PatternEqualsTripletUnionOfElementBlocks) {
  const std::vector<ElementDofs> elements = {{0, 1, 2}, {2, 3, -1, 4}, {5, 1}, {4, -1}};
  const auto p = SparsityPattern::from_elements(7, elements);
  std::vector<Eigen::Triplet<double, int>> trip;
  for (int i = 0; i < 7; ++i) trip.emplace_back(i, i, 1.0);
  for (const auto& e : elements)
    for (int r : e)
      for (int c : e)
        if (r >= 0 && c >= 0) trip.emplace_back(r, c, 1.0);
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> ref(7, 7);
  ref.setFromTriplets(trip.begin(), trip.end());
  ref.makeCompressed();
  ASSERT_EQ(p.nnz(), ref.nonZeros());
  for (int c = 0; c <= 7; ++c) EXPECT_EQ(p.col_ptr()[c], ref.outerIndexPtr()[c]);
  for (int k = 0; k < p.nnz(); ++k) EXPECT_EQ(p.row_idx()[k], ref.innerIndexPtr()[k]);
  EXPECT_EQ(p.slot(6, 6), p.nnz() - 1);  // isolated DOF keeps its diagonal
  EXPECT_EQ(p.slot(0, 3), -1);
}

TEST(Sparsity, AnIdentityTravelsWithTheStructureAndEachBuiltPatternHasItsOwn) {
  const SparsityPattern a = SparsityPattern::from_elements(4, {{0, 1}, {2, 3}});
  const SparsityPattern same = SparsityPattern::from_elements(4, {{2, 3}, {0, 1}});
  const SparsityPattern other = SparsityPattern::from_elements(4, {{0, 2}, {1, 3}});
  EXPECT_EQ(a, same);  // equal structures, built apart: equal, with identities of their own
  EXPECT_NE(a.identity(), same.identity());
  EXPECT_NE(a.identity(), other.identity());
  SparsityPattern copy = a;  // a copy carries the identity, an assignment the assigned one's
  EXPECT_EQ(copy.identity(), a.identity());
  copy = other;
  EXPECT_EQ(copy.identity(), other.identity());
  EXPECT_EQ(copy, other);
  // A move (construction or assignment) takes the identity along; the source is left with no
  // structure under an identity no other pattern has.
  SparsityPattern moved_from = other;
  const SparsityPattern moved_to = std::move(moved_from);
  EXPECT_EQ(moved_to.identity(), other.identity());
  EXPECT_EQ(moved_to, other);
  EXPECT_EQ(moved_from.n(), 0);  // NOLINT(bugprone-use-after-move): what a move leaves
  EXPECT_EQ(moved_from.nnz(), 0);
  for (const auto id : {a.identity(), same.identity(), other.identity(), SparsityPattern().identity()})
    EXPECT_NE(moved_from.identity(), id);
  SparsityPattern assigned = a, source = other;
  assigned = std::move(source);
  EXPECT_EQ(assigned.identity(), other.identity());
  EXPECT_EQ(assigned, other);
  EXPECT_EQ(source.nnz(), 0);  // NOLINT(bugprone-use-after-move)
  EXPECT_NE(source.identity(), other.identity());

  PatternMatrix M(a);
  const SparsityPattern nonzeros = SparsityPattern::nonzeros_of(M);
  EXPECT_NE(nonzeros.identity(), a.identity());
  EXPECT_NE(SparsityPattern().identity(), a.identity());
}

TEST(Sparsity, ScatterAddsIntoTheRightSlotsAndSkipsConstrained) {
  const std::vector<ElementDofs> elements = {{0, -1, 1}, {1, 2}};
  const auto p = SparsityPattern::from_elements(3, elements);
  const ScatterMap map(p, elements);
  PatternMatrix A(p);
  Eigen::Matrix3d ke;
  ke << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  A.scatter(map.slots(0), ke);
  Eigen::Matrix2d kb;
  kb << 10, 20, 30, 40;
  A.scatter(map.slots(1), kb, 0.5);
  const MatX d = A.to_dense();
  MatX expect(3, 3);
  expect << 1, 3, 0, 7, 9 + 5, 10, 0, 15, 20;
  EXPECT_EQ((d - expect).norm(), 0.0);
  const MatX via_view = MatX(A.view());
  EXPECT_EQ((via_view - expect).norm(), 0.0);
  Vec x(3), y;
  x << 1, -2, 3;
  A.multiply(x, y);
  EXPECT_NEAR((y - expect * x).norm(), 0.0, 1e-14);
}

TEST(Sparsity, NonzerosOfKeepsTheNonzeroEntriesAndTheDiagonalWithTheirSlots) {
  const std::vector<ElementDofs> elements = {{0, 1, 2}, {2, 3, -1, 4}, {5, 1}, {4, -1}};
  const auto p = SparsityPattern::from_elements(7, elements);
  PatternMatrix A(p);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coin(0, 2);
  for (int k = 0; k < p.nnz(); ++k) A.values()[k] = coin(rng) == 0 ? 0.0 : 1.0 + k;  // a third zero
  A.values()[p.slot(3, 3)] = 0.0;  // a zero diagonal entry stays in the pattern
  std::vector<int> slots;
  const auto q = SparsityPattern::nonzeros_of(A, &slots);
  ASSERT_EQ(q.n(), p.n());
  ASSERT_EQ(static_cast<int>(slots.size()), q.nnz());
  int expected = 0;
  for (int c = 0; c < p.n(); ++c)
    for (int r = 0; r < p.n(); ++r) {
      const double a = A.coeff(r, c);
      const bool kept = a != 0.0 || r == c;
      expected += kept;
      EXPECT_EQ(q.slot(r, c) >= 0, kept) << r << ", " << c;
      if (kept) {
        EXPECT_EQ(slots[q.slot(r, c)], p.slot(r, c)) << r << ", " << c;
      }
    }
  EXPECT_EQ(q.nnz(), expected);
  EXPECT_LT(q.nnz(), p.nnz());
}

TEST(Sparsity, TheModelsMassOnItsOwnPatternIsTheConsistentMass) {
  // The stored M (its nonzeros only) written back into the full pattern equals M assembled there:
  // every membrane and cable couples a DOF only to the same component of the element's nodes.
  const StructuralModel model(demo_scene({.cells = 4}));
  PatternMatrix M(model.pattern());
  model.mass(M);
  const auto& p = model.pattern();
  auto component = [&](int dof) { return model.dof_name(dof).back(); };  // "node 12 y" → 'y'
  int nonzero = 0;
  for (int c = 0; c < p.n(); ++c)
    for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k) {
      const int r = p.row_idx()[k];
      if (M.values()[k] != 0) ++nonzero;
      if (component(r) != component(c)) {
        EXPECT_EQ(M.values()[k], 0.0) << "coupled components at " << r << ", " << c;
      }
    }
  // A rigid translation along x: M 1_x = the nodal (row-sum) masses on the x components, 0 elsewhere.
  Vec ones_x = Vec::Zero(p.n());
  for (int i = 0; i < p.n(); ++i) ones_x[i] = component(i) == 'x' ? 1.0 : 0.0;
  Vec Mx, lumped;
  M.multiply(ones_x, Mx);
  model.lumped_mass(lumped);
  for (int i = 0; i < p.n(); ++i)
    EXPECT_NEAR(Mx[i], component(i) == 'x' ? lumped[i] : 0.0, 1e-12 * lumped.maxCoeff()) << i;
  EXPECT_LT(nonzero, p.nnz() / 2);
}

TEST(Sparsity, TheMassIsExactlySymmetricAndItsRowProductIsTheColumnProductBitForBit) {
  // multiply_symmetric reads column c as row c: exact only for bitwise-symmetric values, which
  // the consistent mass (H Hᵀ summed element by element) and the lumped one both are.
  for (const bool lumped : {false, true}) {
    Scene scene = demo_scene({.cells = 4});
    scene.lumped_mass = lumped;
    const StructuralModel model(scene);
    PatternMatrix M(model.pattern());
    model.mass(M);
    const auto& p = model.pattern();
    for (int c = 0; c < p.n(); ++c)
      for (int k = p.col_ptr()[c]; k < p.col_ptr()[c + 1]; ++k)
        ASSERT_EQ(M.values()[k], M.coeff(c, p.row_idx()[k]))
            << "lumped " << lumped << " at " << model.dof_name(p.row_idx()[k]) << ", " << model.dof_name(c);
    std::mt19937 gen(7);
    std::normal_distribution<double> nd;
    Vec x(p.n());
    for (int i = 0; i < p.n(); ++i) x[i] = nd(gen);
    Vec by_columns, by_rows;
    M.multiply(x, by_columns);
    M.multiply_symmetric(x, by_rows);
    EXPECT_GT(by_columns.norm(), 0.0);
    EXPECT_TRUE(by_rows == by_columns) << "lumped " << lumped << ": " << (by_rows - by_columns).norm();
  }
}

TEST(Sparsity, TheResidualAtZeroAccelerationIsTheResidualLessItsMassProduct) {
  // At a = 0 (the central difference's residual) the model skips M a: r(a = 0) = r(a) − M a to
  // round-off for a random a, whatever r held before (it is written, not added to); η = 0 there.
  Scene scene = demo_scene({.cells = 4});
  scene.damping.eta = TimeFunction(0.0);
  const StructuralModel model(scene);
  const int n = model.n_dofs();
  std::mt19937 gen(3);
  std::normal_distribution<double> nd;
  Vec u(n), v(n), a(n);
  for (int i = 0; i < n; ++i) u[i] = 1e-3 * nd(gen), v[i] = 0.1 * nd(gen), a[i] = nd(gen);
  Vec r_a(n), r_0 = Vec::Constant(n, std::numeric_limits<double>::quiet_NaN()), Ma;
  ASSERT_EQ(model.residual(0.1, u, v, a, r_a), Status::Ok);
  ASSERT_EQ(model.residual(0.1, u, v, Vec::Zero(n), r_0), Status::Ok);
  PatternMatrix M(model.pattern());
  model.mass(M);
  M.multiply(a, Ma);
  ASSERT_TRUE(r_0.allFinite());
  EXPECT_GT(Ma.norm(), 0.0);
  EXPECT_LE((r_0 - (r_a - Ma)).cwiseAbs().maxCoeff(), 1e-12 * r_a.cwiseAbs().maxCoeff());
}

TEST(Sparsity, JacobianStorageNeverMovesOverRepeatedAssembly) {
  const StructuralModel model(demo_scene({.cells = 4}));
  PatternMatrix J(model.pattern());
  const double* data = J.values().data();
  const int nnz = model.pattern().nnz();
  std::mt19937 gen(3);
  std::normal_distribution<double> noise(0.0, 1e-3);
  Vec u(model.n_dofs()), v(model.n_dofs()), a(model.n_dofs()), r(model.n_dofs());
  for (int it = 0; it < 10; ++it) {
    for (int i = 0; i < model.n_dofs(); ++i) u[i] = noise(gen), v[i] = noise(gen), a[i] = noise(gen);
    ASSERT_EQ(model.residual_and_jacobian(0.3, u, v, a, {1.0, 2.0, 3.0}, r, J), Status::Ok);
    EXPECT_EQ(J.values().data(), data);
    EXPECT_EQ(model.pattern().nnz(), nnz);
  }
}

}  // namespace
}  // namespace para
