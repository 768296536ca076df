// The fixed sparsity pattern, its scatter map and the zero-copy view.
#include <gtest/gtest.h>

#include <utility>

#include <Eigen/SparseCore>
#include <cstring>
#include <limits>
#include <optional>
#include <random>

#include "demo_scene.hpp"
#include "para/fe/node_pair_mass.hpp"
#include "para/fe/structural_model.hpp"
#include "para/sparse/sparsity.hpp"
#include "problem_registry.hpp"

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

/// M on the pattern of its own nonzeros, as the model holds it.
PatternMatrix compact(const PatternMatrix& full, SparsityPattern& pattern) {
  pattern = SparsityPattern::nonzeros_of(full);
  PatternMatrix M(pattern);
  for (int c = 0; c < pattern.n(); ++c)
    for (int k = pattern.col_ptr()[c]; k < pattern.col_ptr()[c + 1]; ++k)
      M.values()[k] = full.coeff(pattern.row_idx()[k], c);
  return M;
}

bool same_bits(const Vec& a, const Vec& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

TEST(NodePairMass, ItsProductIsThePerDofProductBitForBit) {
  // Consistent membrane mass with lumped or consistent cables, and the lumped (diagonal) mass;
  // nodes with one, two or three components constrained, one of them displaced. x: random with exact zeros of
  // both signs and subnormals; all −0 (every sum of ±0 products, which must stay −0 free: it starts at +0);
  // all −denorm_min (every product underflows to −0); then a NaN, which must reach the same entries. The
  // model's own instance and one built here from the compact M.
  struct Variant {
    bool lumped, lumped_cables;
  };
  for (const Variant var : {Variant{false, true}, Variant{false, false}, Variant{true, true}}) {
    SCOPED_TRACE(testing::Message() << "lumped " << var.lumped << ", lumped cables " << var.lumped_cables);
    Scene scene = demo_scene({.cells = 4});
    scene.lumped_mass = var.lumped;
    scene.lumped_cable_mass = var.lumped_cables;
    scene.fixed.assign(scene.nodes.size(), {false, false, false});
    scene.fixed[0] = {true, true, true};
    scene.fixed[3] = {false, true, false};
    scene.fixed[7] = {true, false, true};
    scene.fixed[12] = {false, false, true};
    scene.prescribed.push_back({3, 1, 0.01, -1});  // a support displaced (its M_fp stays apart)
    const StructuralModel model(scene);
    ASSERT_NE(model.node_pair_mass(), nullptr);
    PatternMatrix full(model.pattern());
    model.mass(full);
    SparsityPattern pattern;
    const PatternMatrix M = compact(full, pattern);
    const DofMap dofs(static_cast<int>(scene.nodes.size()), scene.fixed);
    const std::optional<NodePairMass> built = NodePairMass::from(M, dofs);
    ASSERT_TRUE(built.has_value());
    const int n = model.n_dofs();
    std::mt19937 gen(11);
    std::normal_distribution<double> nd;
    Vec random(n);
    for (int i = 0; i < n; ++i) random[i] = nd(gen);
    for (int i = 0; i < n; i += 7) random[i] = i % 2 ? -0.0 : 0.0;
    for (int i = 3; i < n; i += 11) random[i] = (i % 2 ? -1.0 : 1.0) * 4e-320;
    const Vec minus_zero = Vec::Constant(n, -0.0);
    const Vec minus_tiny = Vec::Constant(n, -std::numeric_limits<double>::denorm_min());
    for (const Vec* x : std::initializer_list<const Vec*>{&random, &minus_zero, &minus_tiny}) {
      Vec per_dof, per_pair, per_pair_model;
      M.multiply_symmetric(*x, per_dof);
      built->multiply(*x, per_pair);
      model.node_pair_mass()->multiply(*x, per_pair_model);
      EXPECT_TRUE(same_bits(per_pair, per_dof)) << (per_pair - per_dof).norm();
      EXPECT_TRUE(same_bits(per_pair_model, per_dof)) << (per_pair_model - per_dof).norm();
    }
    Vec per_dof, per_pair;
    M.multiply_symmetric(random, per_dof);
    EXPECT_GT(per_dof.norm(), 0.0);
    M.multiply_symmetric(minus_zero, per_dof);
    EXPECT_FALSE(std::signbit(per_dof[1])) << "a sum from +0 is never −0";
    Vec x = random;
    x[5] = std::numeric_limits<double>::quiet_NaN();
    M.multiply_symmetric(x, per_dof);
    model.node_pair_mass()->multiply(x, per_pair);
    for (int i = 0; i < n; ++i)
      ASSERT_EQ(std::isnan(per_pair[i]), std::isnan(per_dof[i])) << model.dof_name(i);
    EXPECT_TRUE(std::isnan(per_dof[5]));
  }
}

TEST(NodePairMass, TheParachuteProblemsTakeIt) {
  // The cross, parafoil and ring-slot masses are m ⊗ I₃: a mass the set-up refused would fall
  // back to the per-DOF product silently, at half as much again.
  for (const char* problem : {"cross", "parafoil", "ringslot"}) {
    SCOPED_TRACE(problem);
    const auto p = problems().make(problem, ParamSet{{"smoke", "true"}});
    const auto model = p->make_model();
    const auto& structural = dynamic_cast<const StructuralModel&>(*model);
    EXPECT_NE(structural.node_pair_mass(), nullptr);
  }
}

TEST(NodePairMass, RefusesAMassThatIsNotMTimesTheIdentity) {
  // Two nodes, every component free: m = [[2, 1], [1, 3]] ⊗ I₃ is taken; a coupling of x to y
  // (within a node, or across the pair), an m_IJ that differs in z, or a pair coupled in x and y
  // but not in z is refused.
  const DofMap dofs(2, {});
  const SparsityPattern dense = SparsityPattern::from_elements(6, {{0, 1, 2, 3, 4, 5}});
  const double m[2][2] = {{2, 1}, {1, 3}};
  auto kron = [&] {
    PatternMatrix A(dense);
    for (int I = 0; I < 2; ++I)
      for (int J = 0; J < 2; ++J)
        for (int c = 0; c < 3; ++c) A.values()[dense.slot(3 * I + c, 3 * J + c)] = m[I][J];
    return A;
  };
  auto set_pair = [&](PatternMatrix& A, int i, int j, double value) {
    A.values()[dense.slot(i, j)] = value;
    A.values()[dense.slot(j, i)] = value;
  };
  SparsityPattern p;
  {
    const PatternMatrix M = compact(kron(), p);
    const auto nodal = NodePairMass::from(M, dofs);
    ASSERT_TRUE(nodal.has_value());
    EXPECT_EQ(nodal->pairs(), 4);
    const Vec x = (Vec(6) << 1.0, -2.0, 0.5, 3.0, 0.25, -1.0).finished();
    Vec y;
    nodal->multiply(x, y);
    const Vec expected = (Vec(6) << 2 * 1.0 + 3.0, 2 * -2.0 + 0.25, 2 * 0.5 - 1.0, 1.0 + 3 * 3.0,
                          -2.0 + 3 * 0.25, 0.5 + 3 * -1.0)
                             .finished();
    EXPECT_TRUE(same_bits(y, expected)) << y.transpose();
  }
  {
    PatternMatrix A = kron();
    set_pair(A, 0, 1, 0.5);  // x of node 0 with its own y
    EXPECT_FALSE(NodePairMass::from(compact(A, p), dofs).has_value());
  }
  {
    PatternMatrix A = kron();
    // x of node 0 with y of node 1 and y of node 0 with x of node 1, in place of x–x and y–y, by
    // the same m_01: every order, count and value would pass, the components do not.
    set_pair(A, 0, 3, 0.0);
    set_pair(A, 1, 4, 0.0);
    set_pair(A, 0, 4, 1.0);
    set_pair(A, 1, 3, 1.0);
    EXPECT_FALSE(NodePairMass::from(compact(A, p), dofs).has_value());
  }
  {
    PatternMatrix A = kron();
    set_pair(A, 2, 5, 1.5);  // m_01 in z differs from x and y
    EXPECT_FALSE(NodePairMass::from(compact(A, p), dofs).has_value());
  }
  {
    PatternMatrix A = kron();
    set_pair(A, 2, 5, 0.0);  // nodes 0 and 1 coupled in x and y only
    EXPECT_FALSE(NodePairMass::from(compact(A, p), dofs).has_value());
  }
  {  // the same pair with z of node 1 constrained: nothing left to couple in z, taken
    const DofMap partial(2, {{false, false, false}, {false, false, true}});
    PatternMatrix A = kron();
    set_pair(A, 2, 5, 0.0);
    const SparsityPattern dense5 = SparsityPattern::from_elements(5, {{0, 1, 2, 3, 4}});
    PatternMatrix B(dense5);
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) B.values()[dense5.slot(i, j)] = A.coeff(i, j);
    SparsityPattern q;
    const auto nodal = NodePairMass::from(compact(B, q), partial);
    ASSERT_TRUE(nodal.has_value());
    const PatternMatrix C = compact(B, q);
    const Vec x = (Vec(5) << 1.0, -2.0, 0.5, 3.0, 0.25).finished();
    Vec per_dof, per_node;
    C.multiply_symmetric(x, per_dof);
    nodal->multiply(x, per_node);
    EXPECT_TRUE(same_bits(per_node, per_dof)) << per_node.transpose() << " vs " << per_dof.transpose();
  }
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
