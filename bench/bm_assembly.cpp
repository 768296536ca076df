// Residual and Jacobian assembly: per element type and for an assembled model of a few
// thousand elements. Counters: elements, DOFs, nonzeros, ns per element.
#include <benchmark/benchmark.h>

#include "demo_scene.hpp"
#include "para/fe/cable.hpp"
#include "para/fe/membrane.hpp"
#include "para/fe/node_pair_mass.hpp"
#include "para/fe/structural_model.hpp"
#include "problem_registry.hpp"

namespace para {
namespace {

template <int NN>
std::array<Vec3, NN> element_nodes() {
  if constexpr (NN == 3)
    return {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0.03, 0.09, 0)};
  else
    return {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0.12, 0.1, 0), Vec3(-0.01, 0.09, 0)};
}

template <int NN>
void BM_MembraneInternal(benchmark::State& st) {
  const auto Y = element_nodes<NN>();
  const auto g = MembraneGeometry<NN>::make(Y, "bench");
  const StVenantKirchhoff mat(0.207e9, 0.3, 3.048e-5);
  auto x = Y;
  for (auto& p : x) p = 1.01 * p + Vec3(0, 0, 0.001 * p.x());
  MembraneVec<NN> R;
  MembraneMat<NN> K;
  const bool with_K = st.range(0) != 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(membrane_internal<NN>(g, mat, x, R, with_K ? &K : nullptr));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_MembraneInternal<3>)->Arg(0)->Arg(1)->ArgName("tangent");
BENCHMARK(BM_MembraneInternal<4>)->Arg(0)->Arg(1)->ArgName("tangent");

/// Cost of the tension-field law against St Venant–Kirchhoff (docs/formulation.md §2.1), per
/// element with the tangent: range(0) = law (0 SVK, 1 tension field), range(1) = the element's
/// state (0 taut: stretched 1 % both ways; 1 wrinkled: 1 % along x, −2 % along y; 2 slack: −1 %).
template <int NN>
void BM_MembraneLaw(benchmark::State& st) {
  const auto Y = element_nodes<NN>();
  const auto g = MembraneGeometry<NN>::make(Y, "bench");
  const StVenantKirchhoff svk(0.207e9, 0.3, 3.048e-5);
  const TensionFieldMembrane tf(0.207e9, 0.3, 3.048e-5);
  const MembraneMaterial& mat = st.range(0) == 0 ? static_cast<const MembraneMaterial&>(svk) : tf;
  const double stretch[3][2] = {{1.01, 1.01}, {1.01, 0.98}, {0.99, 0.99}};
  const auto& s = stretch[st.range(1)];
  auto x = Y;
  for (auto& p : x) p = Vec3(s[0] * p.x(), s[1] * p.y(), 0.001 * p.x());
  MembraneVec<NN> R;
  MembraneMat<NN> K;
  for (auto _ : st) {
    benchmark::DoNotOptimize(membrane_internal<NN>(g, mat, x, R, &K));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_MembraneLaw<3>)->ArgsProduct({{0, 1}, {0, 1, 2}})->ArgNames({"law", "state"});
BENCHMARK(BM_MembraneLaw<4>)->ArgsProduct({{0, 1}, {0, 1, 2}})->ArgNames({"law", "state"});

void BM_CableInternal(benchmark::State& st) {
  CableVec R;
  CableMat K;
  const bool with_K = st.range(0) != 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(
        cable_internal(Vec3(0, 0, 0), Vec3(0.1, 0.01, 0.001), 1923.0, 0.099, R, with_K ? &K : nullptr));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_CableInternal)->Arg(0)->Arg(1)->ArgName("tangent");

void BM_MembranePressure(benchmark::State& st) {
  const auto Y = element_nodes<3>();
  const auto g = MembraneGeometry<3>::make(Y, "bench");
  MembraneVec<3> F;
  MembraneMat<3> Kp;
  for (auto _ : st) {
    membrane_pressure<3>(g, 50.0, Y, F, &Kp);
    benchmark::DoNotOptimize(F.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MembranePressure);

enum class What { Residual, Jacobian, Both };

/// Whole-model assembly on the demo scene; state.range(0) = cells per side, state.range(1) = 1 for
/// the membranes' pairs in two lanes (the default), 0 for every element in the scalar kernels.
template <What what>
void BM_ModelAssembly(benchmark::State& st) {
  StructuralModel model(demo_scene({.cells = static_cast<int>(st.range(0)), .lambda = 0.0}));
  model.set_membrane_lanes(st.range(1) != 0);
  const int n = model.n_dofs();
  Vec u = Vec::Zero(n), v = Vec::Constant(n, 0.1), a = Vec::Zero(n), r(n);
  for (int i = 0; i < n; ++i) u[i] = 1e-3 * std::sin(0.37 * i);
  PatternMatrix J(model.pattern());
  const JacobianCoeffs c{1.0, 200.0, 4e4};
  for (auto _ : st) {
    if constexpr (what == What::Residual) benchmark::DoNotOptimize(model.residual(0.4, u, v, a, r));
    if constexpr (what == What::Jacobian) benchmark::DoNotOptimize(model.jacobian(0.4, u, v, a, c, J));
    if constexpr (what == What::Both)
      benchmark::DoNotOptimize(model.residual_and_jacobian(0.4, u, v, a, c, r, J));
    benchmark::ClobberMemory();
  }
  const double elements = static_cast<double>(model.scene().membranes.size() + model.scene().cables.size());
  st.counters["elements"] = elements;
  st.counters["dofs"] = n;
  st.counters["nnz"] = model.pattern().nnz();
  st.counters["ns_per_element"] = benchmark::Counter(
      elements, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ModelAssembly<What::Residual>)
    ->ArgsProduct({{8, 40}, {0, 1}})
    ->ArgNames({"cells", "lanes"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ModelAssembly<What::Jacobian>)
    ->ArgsProduct({{8, 40}, {0, 1}})
    ->ArgNames({"cells", "lanes"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ModelAssembly<What::Both>)
    ->ArgsProduct({{8, 40}, {0, 1}})
    ->ArgNames({"cells", "lanes"})
    ->Unit(benchmark::kMicrosecond);

/// Terms a scene lacks cost nothing: the same structure with pressure, air and damping removed
/// (state.range(1) = 0) against the full demo (1). Compare with BM_ModelAssembly at equal cells.
void BM_AbsentTerms(benchmark::State& st) {
  Scene s = demo_scene({.cells = static_cast<int>(st.range(0))});
  const bool full = st.range(1) != 0;
  if (!full) {
    s.pressure_groups.clear();
    s.air.density = 0;
    s.damping = {};
  }
  const StructuralModel model(s);
  const int n = model.n_dofs();
  Vec u = Vec::Zero(n), v = Vec::Constant(n, 0.1), a = Vec::Zero(n), r(n);
  PatternMatrix J(model.pattern());
  for (auto _ : st) {
    benchmark::DoNotOptimize(model.residual_and_jacobian(0.4, u, v, a, {1.0, 200.0, 4e4}, r, J));
    benchmark::ClobberMemory();
  }
  st.counters["pressure"] = model.terms().pressure;
  st.counters["drag"] = model.terms().drag;
}
BENCHMARK(BM_AbsentTerms)
    ->ArgsProduct({{40}, {0, 1}})
    ->ArgNames({"cells", "full"})
    ->Unit(benchmark::kMicrosecond);

/// A cable-only scene against the bare cable loop (issue: the model's residual ≤ 1.1× the loop).
/// A K × K net of nodes 0.1 m apart joined by cables along its rows and columns (2K(K−1) cables,
/// the tape property of the demo), its four corners fixed, under gravity, stretched 1 % with a
/// sagging, swinging state. BM_CableNetResidual: StructuralModel::residual (inertia M a with the cable
/// mass lumped half to each node, the scenes' default; gravity, the cable forces); BM_CableNetBareLoop: the
/// same state's cable forces alone, gathered from u and scattered into r by a plain loop over the cables,
/// plus r = M a − M g with M on the pattern of its own nonzeros, entry by entry when M is diagonal (what any
/// code must do; see docs/performance.md), the positions X + u either per node with a branch per
/// component (positions:0, the plain loop) or as the model forms them, a flat add per run of free
/// components (positions:1, DofMap::scatter_onto: the least a code that forms the positions can do).
/// Counter ns_per_cable.
struct CableNet {
  Scene scene;
  explicit CableNet(int K) {
    for (int i = 0; i < K; ++i)
      for (int j = 0; j < K; ++j) scene.nodes.push_back(Vec3(0.1 * i, 0.1 * j, 0.0));
    scene.fixed.assign(scene.nodes.size(), {false, false, false});
    for (int c : {0, K - 1, K * (K - 1), K * K - 1}) scene.fixed[c] = {true, true, true};
    scene.cable_properties.push_back({"tape", 1923.0, 2.9e-3, 0.0, 0.0});
    for (int i = 0; i < K; ++i)
      for (int j = 0; j < K; ++j) {
        const int a = i * K + j;
        if (j + 1 < K) scene.cables.push_back({{a, a + 1}, 0, 0.099, -1});
        if (i + 1 < K) scene.cables.push_back({{a, a + K}, 0, 0.099, -1});
      }
    scene.gravity = Vec3(0, 0, -9.81);
  }
};

struct CableNetState {
  Vec u, v, a;
  explicit CableNetState(const StructuralModel& m) {
    const int n = m.n_dofs();
    u.resize(n), v.resize(n), a.resize(n);
    for (int i = 0; i < n; ++i) {
      u[i] = 1e-3 * std::sin(0.37 * i);
      v[i] = 0.1 * std::cos(0.11 * i);
      a[i] = std::sin(0.05 * i);
    }
  }
};

/// The model's mass as compact CSC, its nonzeros only (as any code would store it).
struct CompactMass {
  SparsityPattern pattern;
  PatternMatrix M;
  explicit CompactMass(const StructuralModel& model) {
    PatternMatrix full(model.pattern());
    model.mass(full);
    pattern = SparsityPattern::nonzeros_of(full);
    M = PatternMatrix(pattern);
    for (int c = 0; c < pattern.n(); ++c)
      for (int k = pattern.col_ptr()[c]; k < pattern.col_ptr()[c + 1]; ++k)
        M.values()[k] = full.coeff(pattern.row_idx()[k], c);
  }
  CompactMass(const CompactMass&) = delete;  // M points at pattern
  CompactMass& operator=(const CompactMass&) = delete;
};

void BM_CableNetResidual(benchmark::State& st) {
  const CableNet net(static_cast<int>(st.range(0)));
  const StructuralModel model(net.scene);
  const CableNetState x(model);
  Vec r(model.n_dofs());
  for (auto _ : st) {
    benchmark::DoNotOptimize(model.residual(0.0, x.u, x.v, x.a, r));
    benchmark::ClobberMemory();
  }
  st.counters["ns_per_cable"] =
      benchmark::Counter(static_cast<double>(net.scene.cables.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_CableNetBareLoop(benchmark::State& st) {
  const CableNet net(static_cast<int>(st.range(0)));
  const StructuralModel model(net.scene);
  const CableNetState x(model);
  const int n = model.n_dofs();
  // Node → DOF map and the mass as compact CSC (its nonzeros), built once.
  std::vector<std::array<int, 3>> dof(net.scene.nodes.size());
  int next = 0;
  for (std::size_t k = 0; k < dof.size(); ++k)
    for (int c = 0; c < 3; ++c) dof[k][c] = net.scene.fixed[k][c] ? -1 : next++;
  if (next != n) throw std::runtime_error("bench: DOF numbering differs from the model's");
  const CompactMass compact(model);
  const SparsityPattern& mass_pattern = compact.pattern;
  const PatternMatrix& M = compact.M;
  Vec r(n), gravity(n), g_acc(n);  // gravity = M g, as every code forms it once
  for (std::size_t k = 0; k < dof.size(); ++k)
    for (int c = 0; c < 3; ++c)
      if (dof[k][c] >= 0) g_acc[dof[k][c]] = net.scene.gravity[c];
  M.multiply(g_acc, gravity);
  const bool diagonal = mass_pattern.nnz() == n;  // only the diagonal (always in the pattern)
  Vec mass_diagonal(n);
  if (diagonal)
    for (int c = 0; c < n; ++c) mass_diagonal[c] = M.values()[mass_pattern.col_ptr()[c]];
  const bool flat_positions = st.range(1) != 0;
  const DofMap dof_map(static_cast<int>(net.scene.nodes.size()), net.scene.fixed);
  const auto n_nodes = static_cast<Eigen::Index>(net.scene.nodes.size());
  Eigen::Matrix3Xd pos(3, n_nodes), reference(3, n_nodes);
  for (std::size_t k = 0; k < net.scene.nodes.size(); ++k)
    reference.col(static_cast<Eigen::Index>(k)) = net.scene.nodes[k];
  CableVec R;
  for (auto _ : st) {
    if (flat_positions)
      dof_map.scatter_onto(reference, x.u, pos);
    else
      for (std::size_t k = 0; k < net.scene.nodes.size(); ++k) {
        auto p = pos.col(static_cast<Eigen::Index>(k));
        p = net.scene.nodes[k];
        for (int c = 0; c < 3; ++c)
          if (dof[k][c] >= 0) p[c] += x.u[dof[k][c]];
      }
    if (diagonal)
      r = mass_diagonal.cwiseProduct(x.a);  // a lumped mass: M a entry by entry
    else
      M.multiply_symmetric(x.a, r);  // the mass is symmetric: its rows are its columns
    r -= gravity;
    for (const auto& cab : net.scene.cables) {
      // EA and L0 read per cable, as any code reads them (constants would fold the divisions).
      cable_internal(pos.col(cab.nodes[0]), pos.col(cab.nodes[1]),
                     net.scene.cable_properties[cab.property].axial_stiffness, cab.cut_length, R, nullptr);
      for (int e = 0; e < 2; ++e)
        for (int c = 0; c < 3; ++c)
          if (const int d = dof[cab.nodes[e]][c]; d >= 0) r[d] += R[3 * e + c];
    }
    benchmark::DoNotOptimize(r.data());
    benchmark::ClobberMemory();
  }
  st.counters["ns_per_cable"] =
      benchmark::Counter(static_cast<double>(net.scene.cables.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  st.counters["mass_nnz"] = static_cast<double>(mass_pattern.nnz());
}
BENCHMARK(BM_CableNetResidual)->Arg(60)->ArgName("K")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CableNetBareLoop)
    ->ArgsProduct({{60}, {0, 1}})
    ->ArgNames({"K", "positions"})
    ->Unit(benchmark::kMicrosecond);

/// M x alone, per DOF (PatternMatrix::multiply_symmetric on M's own pattern) against per pair of
/// nodes (NodePairMass, M = m ⊗ I₃; the same bits; a diagonal M entry by entry): range(0) = scene (0: the
/// demo canopy at 40 cells, consistent membrane mass; 1: the 60 × 60 cable net, a diagonal mass; 2: the
/// default ring-slot), range(1) = form (0 per DOF, 1 per pair of nodes).
void BM_MassProduct(benchmark::State& st) {
  std::unique_ptr<Model> owner;
  if (st.range(0) == 2) owner = problems().make("ringslot", {})->make_model();
  const Scene scene = st.range(0) == 0   ? demo_scene({.cells = 40})
                      : st.range(0) == 1 ? CableNet(60).scene
                                         : dynamic_cast<const StructuralModel&>(*owner).scene();
  const StructuralModel model(scene);
  const int n = model.n_dofs();
  const CompactMass compact(model);
  const SparsityPattern& pattern = compact.pattern;
  const PatternMatrix& M = compact.M;
  const DofMap dofs(static_cast<int>(scene.nodes.size()), scene.fixed);
  const std::optional<NodePairMass> nodal = NodePairMass::from(M, dofs);
  if (!nodal) throw std::runtime_error("bench: the mass is not m ⊗ I3");
  Vec x(n), y(n);
  for (int i = 0; i < n; ++i) x[i] = std::sin(0.05 * i);
  const bool per_node = st.range(1) != 0;
  for (auto _ : st) {
    if (per_node)
      nodal->multiply(x, y);
    else
      M.multiply_symmetric(x, y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  st.counters["mass_nnz"] = static_cast<double>(pattern.nnz());
  st.counters["node_pairs"] = nodal->pairs();
}
BENCHMARK(BM_MassProduct)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->ArgNames({"scene", "per_node"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace para
