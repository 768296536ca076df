// The energy–momentum scheme's element and model work (docs/energy-momentum.md): the membrane's
// discrete gradient (St Venant–Kirchhoff: the midpoint stress; the tension-field law: the stress
// averaged along the strain segment, per state pair) against the internal force at one state, and
// Model::discrete_step on the demo scene against the residual and Jacobian of the Newmark family.
#include <benchmark/benchmark.h>

#include <cmath>

#include "demo_scene.hpp"
#include "para/fe/material.hpp"
#include "para/fe/membrane.hpp"
#include "para/fe/structural_model.hpp"

namespace para {
namespace {

const std::array<Vec3, 3> kY = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0.03, 0.09, 0)};

std::array<Vec3, 3> stretched(double sx, double sy) {
  std::array<Vec3, 3> x;
  for (int N = 0; N < 3; ++N) x[N] = Vec3(sx * kY[N][0] + 0.02 * kY[N][1], sy * kY[N][1], 0.001 * kY[N][0]);
  return x;
}

/// range(0): 0 SVK, 1 tension field; range(1): the step's strains 0 taut → taut, 1 wrinkled →
/// wrinkled, 2 taut → wrinkled (a state change within the step); range(2): 1 with the tangent.
void BM_MembraneDiscreteGradient(benchmark::State& st) {
  const auto g = MembraneGeometry<3>::make(kY, "bench");
  const StVenantKirchhoff svk(0.207e9, 0.3, 3.048e-5);
  const TensionFieldMembrane tf(0.207e9, 0.3, 3.048e-5);
  const MembraneMaterial& mat = st.range(0) == 0 ? static_cast<const MembraneMaterial&>(svk) : tf;
  const double pairs[3][4] = {
      {1.010, 1.008, 1.0102, 1.0081}, {1.010, 0.990, 1.0102, 0.9899}, {1.010, 1.0005, 1.0102, 0.9995}};
  const auto* p = pairs[st.range(1)];
  const auto xa = stretched(p[0], p[1]), xb = stretched(p[2], p[3]);
  MembraneVec<3> R;
  MembraneMat<3> K;
  const bool with_K = st.range(2) != 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(membrane_discrete_gradient<3>(g, mat, xa, xb, R, with_K ? &K : nullptr));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_MembraneDiscreteGradient)
    ->ArgsProduct({{0, 1}, {0, 1, 2}, {0, 1}})
    ->ArgNames({"law", "states", "tangent"});

/// The internal force at one state, for comparison (same element, law and tangent flag).
void BM_MembraneInternalTri(benchmark::State& st) {
  const auto g = MembraneGeometry<3>::make(kY, "bench");
  const StVenantKirchhoff svk(0.207e9, 0.3, 3.048e-5);
  const TensionFieldMembrane tf(0.207e9, 0.3, 3.048e-5);
  const MembraneMaterial& mat = st.range(0) == 0 ? static_cast<const MembraneMaterial&>(svk) : tf;
  const auto x = stretched(1.010, 0.990);
  MembraneVec<3> R;
  MembraneMat<3> K;
  const bool with_K = st.range(1) != 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(membrane_internal<3>(g, mat, x, R, with_K ? &K : nullptr));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_MembraneInternalTri)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"law", "tangent"});

/// One Newton iteration's assembly (residual and Jacobian) on the demo scene (range(0) cells per
/// side, range(1) 0 SVK / 1 tension field): range(2) 0 the Newmark family's residual_and_jacobian,
/// 1 the energy–momentum scheme's discrete_step.
void BM_StepAssembly(benchmark::State& st) {
  Scene s = demo_scene({.cells = static_cast<int>(st.range(0)), .lambda = 0.0});
  if (st.range(1) != 0) {
    auto& f = s.membrane_properties[0];
    f.material = std::make_shared<TensionFieldMembrane>(f.youngs_modulus, f.poisson_ratio, f.thickness);
  }
  const StructuralModel model(std::move(s));
  const int n = model.n_dofs();
  Vec ua = Vec::Zero(n), ub(n), v = Vec::Constant(n, 0.1), a = Vec::Zero(n), r(n);
  for (int i = 0; i < n; ++i) {
    ua[i] = 1e-3 * std::sin(0.37 * i);
    ub[i] = ua[i] + 2e-4 * std::cos(0.91 * i);
  }
  PatternMatrix J(model.pattern());
  const JacobianCoeffs c{1.0, 200.0, 4e4};
  const DiscreteStep step{0.4, 5e-3, &ua};
  for (auto _ : st) {
    if (st.range(2) == 0)
      benchmark::DoNotOptimize(model.residual_and_jacobian(0.4, ub, v, a, c, r, J));
    else
      benchmark::DoNotOptimize(model.discrete_step(step, ub, v, a, c, &r, &J, nullptr));
    benchmark::ClobberMemory();
  }
  st.counters["dofs"] = n;
}
BENCHMARK(BM_StepAssembly)
    ->ArgsProduct({{8, 40}, {0, 1}, {0, 1}})
    ->ArgNames({"cells", "law", "scheme"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace para
