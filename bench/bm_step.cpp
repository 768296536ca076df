// One step of each integrator on the assembled demo canopy (demo_scene({.cells = 40}): 2400
// membranes, 176 cables, ≈ 5 000 DOFs). The model, the integrator (made through the registry,
// as the command line makes it) and its init() are outside the timed loop. The run steps on
// from the state it reached; every `restart_every` steps the state is reset to the initial one,
// untimed, so the benchmark stays on the first 0.1 s of the demo's inflation.
// Counters (per step): newton_iters, factorizations, residual_evals, linear_iters; for the explicit
// step also flops and x_flop_bound (its time over its kernels' operations at the scalar peak).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "demo_scene.hpp"
#include "flop_bound.hpp"
#include "para/energy_ledger.hpp"
#include "para/fe/cable.hpp"
#include "para/fe/membrane.hpp"
#include "para/fe/membrane_lanes.hpp"
#include "para/fe/structural_model.hpp"
#include "register.hpp"

namespace para {
namespace {

constexpr int cells = 40;

/// Counters flops (the element kernels' operations in one residual pass: flop_bound.hpp),
/// x_flop_bound (the time per iteration over those operations at this machine's scalar peak) and
/// peak_gflops (that peak). With one_pass = 0 the run step makes two element passes, still counted
/// as one: its x_flop_bound is the step's time over one pass's bound.
void count_flop_bound(benchmark::State& st, const Scene& scene) {
  std::size_t tri = 0, quad = 0;
  for (const auto& m : scene.membranes) (m.nodes.size() == 3 ? tri : quad) += 1;
  const double flops = bench::explicit_kernel_flops(tri, quad, scene.cables.size());
  st.counters["flops"] = flops;
  st.counters["peak_gflops"] = 1e-9 * bench::scalar_peak_flops();
  st.counters["x_flop_bound"] =
      benchmark::Counter(flops / bench::scalar_peak_flops(),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
constexpr int restart_every = 100;

void BM_Step(benchmark::State& st, const std::string& integrator, const ParamSet& params, double dt) {
  const StructuralModel model(demo_scene({.cells = cells}));
  const int n = model.n_dofs();
  const State initial{0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  auto integ = integrators().make(integrator, params);
  State s = initial;
  if (integ->init(model, s) != Status::Ok) {
    st.SkipWithError("init failed");
    return;
  }
  const State start = s;  // consistent a₀
  StepStats total;
  long steps = 0, failures = 0, since_restart = 0;
  for (auto _ : st) {
    const StepResult r = integ->step(s, dt);
    total += r.stats;
    ++steps;
    if (r.status != Status::Ok) ++failures;
    if (r.status != Status::Ok || ++since_restart == restart_every) {
      st.PauseTiming();
      s = start;
      since_restart = 0;
      st.ResumeTiming();
    }
  }
  if (failures == steps) {  // a benchmark of nothing but failed steps measures nothing
    st.SkipWithError("every step failed");
    return;
  }
  auto per_step = [&](double x) { return benchmark::Counter(x / static_cast<double>(steps)); };
  st.counters["newton_iters"] = per_step(total.newton_iters);
  st.counters["factorizations"] = per_step(total.factorizations);
  st.counters["residual_evals"] = per_step(total.residual_evals);
  st.counters["linear_iters"] = per_step(total.linear_iters);
  st.counters["failed_steps"] = static_cast<double>(failures);
  st.counters["dofs"] = n;
  st.counters["nnz"] = model.pattern().nnz();
  if (integrator == "central_difference") count_flop_bound(st, model.scene());  // one residual a step
  const ParamSet d = integ->describe();
  std::string label = d.at("integrator") + " dt=" + format_param(dt);
  if (const auto it = d.find("dt_crit"); it != d.end()) label += " dt_crit=" + it->second;
  st.SetLabel(label);
}

/// A central-difference step as a run takes it: the step and the §9 ledger's update, which
/// takes the configuration energy parts from the step's own residual pass (one element pass per
/// step) or, with range(0) = 0, evaluates them in a pass of its own (as before the one-pass path).
/// Counter ns_per_element: per membrane and cable element of the scene.
void BM_ExplicitRunStep(benchmark::State& st) {
  const StructuralModel model(demo_scene({.cells = cells}));
  const int n = model.n_dofs();
  const State initial{0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  auto integ = integrators().make("central_difference", {{"safety", "0.9"}, {"dt_policy", "cap"}});
  State s = initial;
  if (integ->init(model, s) != Status::Ok) {
    st.SkipWithError("init failed");
    return;
  }
  const bool one_pass = st.range(0) != 0;
  integ->want_energy_parts(one_pass);
  const State start = s;
  EnergyLedger ledger;
  ledger.start(model, s);
  long since_restart = 0;
  for (auto _ : st) {
    if (integ->step(s, 1e-3).status != Status::Ok) {
      st.SkipWithError("a step failed");
      return;
    }
    ledger.update(model, s, nullptr, integ->step_energy_parts(s.t));
    if (++since_restart == restart_every) {
      st.PauseTiming();
      s = start;
      ledger.start(model, s);
      since_restart = 0;
      st.ResumeTiming();
    }
  }
  const double elements = static_cast<double>(model.scene().membranes.size() + model.scene().cables.size());
  st.counters["ns_per_element"] = benchmark::Counter(
      elements, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  count_flop_bound(st, model.scene());
}
BENCHMARK(BM_ExplicitRunStep)->Arg(0)->Arg(1)->ArgName("one_pass")->Unit(benchmark::kMicrosecond);

/// Consecutive elements paired for membrane_lanes_residual, their positions packed once.
template <int NN>
std::pair<std::vector<MembraneLanePair<NN>>, std::vector<std::array<std::array<Lanes, 3>, NN>>> lane_pairs(
    const std::vector<MembraneGeometry<NN>>& geometry, const std::vector<std::array<Vec3, NN>>& x,
    const MembraneMaterial& law) {
  std::vector<MembraneLanePair<NN>> pairs;
  std::vector<std::array<std::array<Lanes, 3>, NN>> xl;
  for (std::size_t e = 0; e + 1 < geometry.size(); e += 2) {
    pairs.push_back(*MembraneLanePair<NN>::of(geometry[e], law, geometry[e + 1], law));
    auto& xe = xl.emplace_back();
    for (int N = 0; N < NN; ++N)
      for (int i = 0; i < 3; ++i) xe[N][i] = Lanes{x[e][N][i], x[e + 1][N][i]};
  }
  return {pairs, xl};
}

/// The floor of an explicit step's element work on the same scene: every element's kernel
/// (membrane internal force, follower pressure, cable force) on nodes already gathered, results
/// discarded — no gather, scatter, mass or vector work. BM_ExplicitRunStep's time over this one
/// is the step's overhead over its kernels (docs/performance.md §4). lanes:0 the scalar kernels
/// (membrane_internal, membrane_pressure), lanes:1 the membranes two at a time in SIMD lanes
/// (membrane_lanes_residual, what the model's residual runs; an odd last element scalar).
void BM_ExplicitKernels(benchmark::State& st) {
  const Scene scene = demo_scene({.cells = cells});
  const StVenantKirchhoff fabric(0.207e9, 0.3, 3.048e-5);
  std::vector<MembraneGeometry<3>> tri;
  std::vector<MembraneGeometry<4>> quad;
  std::vector<std::array<Vec3, 3>> x3;
  std::vector<std::array<Vec3, 4>> x4;
  auto stretched = [&](int node) {
    return Vec3(1.001 * scene.nodes[node] + Vec3(0, 0, 1e-3 * scene.nodes[node].x()));
  };
  for (const auto& m : scene.membranes) {
    if (m.nodes.size() == 3) {
      std::array<Vec3, 3> X, x;
      for (int k = 0; k < 3; ++k) X[k] = scene.nodes[m.nodes[k]], x[k] = stretched(m.nodes[k]);
      tri.push_back(MembraneGeometry<3>::make(X, "bench"));
      x3.push_back(x);
    } else {
      std::array<Vec3, 4> X, x;
      for (int k = 0; k < 4; ++k) X[k] = scene.nodes[m.nodes[k]], x[k] = stretched(m.nodes[k]);
      quad.push_back(MembraneGeometry<4>::make(X, "bench"));
      x4.push_back(x);
    }
  }
  std::vector<std::array<Vec3, 2>> xc;
  std::vector<double> EA, L0;
  for (const auto& c : scene.cables) {
    xc.push_back({stretched(c.nodes[0]), stretched(c.nodes[1])});
    EA.push_back(scene.cable_properties[c.property].axial_stiffness);
    L0.push_back(c.cut_length);
  }
  MembraneVec<3> R3, F3;
  MembraneVec<4> R4, F4;
  CableVec Rc;
  const bool lanes = st.range(0) != 0;
  const auto [pairs3, xl3] = lane_pairs<3>(tri, x3, fabric);
  const auto [pairs4, xl4] = lane_pairs<4>(quad, x4, fabric);
  const auto rule3 = MembraneLaneRule<3>::of(tri[0]);
  const auto rule4 = MembraneLaneRule<4>::of(quad[0]);
  const Lanes p = {10.0, 10.0};
  const LaneMask loaded = {-1, -1};
  std::array<Lanes, 9> RL3, FL3;
  std::array<Lanes, 12> RL4, FL4;
  for (auto _ : st) {
    double sum = 0;
    if (lanes) {
      Lanes lane_sum = {0.0, 0.0};
      for (std::size_t k = 0; k < pairs3.size(); ++k) {
        membrane_lanes_residual<3>(rule3, pairs3[k], xl3[k], p, loaded, RL3, FL3);
        benchmark::DoNotOptimize(RL3);  // every entry formed (the kernel is inlined here)
        lane_sum += RL3[0];
      }
      for (std::size_t k = 0; k < pairs4.size(); ++k) {
        membrane_lanes_residual<4>(rule4, pairs4[k], xl4[k], p, loaded, RL4, FL4);
        benchmark::DoNotOptimize(RL4);  // every entry formed (the kernel is inlined here)
        lane_sum += RL4[0];
      }
      sum += lane_sum[0] + lane_sum[1];
      if (tri.size() % 2) {
        sum += membrane_internal<3>(tri.back(), fabric, x3.back(), R3, nullptr);
        membrane_pressure<3>(tri.back(), 10.0, x3.back(), F3, nullptr);
      }
      if (quad.size() % 2) {
        sum += membrane_internal<4>(quad.back(), fabric, x4.back(), R4, nullptr);
        membrane_pressure<4>(quad.back(), 10.0, x4.back(), F4, nullptr);
      }
    }
    for (std::size_t e = 0; e < (lanes ? 0 : tri.size()); ++e) {
      sum += membrane_internal<3>(tri[e], fabric, x3[e], R3, nullptr);
      membrane_pressure<3>(tri[e], 10.0, x3[e], F3, nullptr);
      sum += R3[0] + F3[0];
    }
    for (std::size_t e = 0; e < (lanes ? 0 : quad.size()); ++e) {
      sum += membrane_internal<4>(quad[e], fabric, x4[e], R4, nullptr);
      membrane_pressure<4>(quad[e], 10.0, x4[e], F4, nullptr);
      sum += R4[0] + F4[0];
    }
    for (std::size_t k = 0; k < xc.size(); ++k)
      sum += cable_internal(xc[k][0], xc[k][1], EA[k], L0[k], Rc, nullptr).energy + Rc[0];
    benchmark::DoNotOptimize(sum);
  }
  const double elements = static_cast<double>(scene.membranes.size() + scene.cables.size());
  st.counters["ns_per_element"] = benchmark::Counter(
      elements, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  count_flop_bound(st, scene);
}
BENCHMARK(BM_ExplicitKernels)->Arg(0)->Arg(1)->ArgName("lanes")->Unit(benchmark::kMicrosecond);

struct Registration {
  Registration() {
    const double dt = 1e-3;
    auto add = [](const std::string& name, const std::string& integrator, ParamSet p, double step) {
      benchmark::RegisterBenchmark(
          ("BM_Step/" + name + "/demo" + std::to_string(cells)).c_str(),
          [integrator, p, step](benchmark::State& st) { BM_Step(st, integrator, p, step); })
          ->Unit(benchmark::kMillisecond);
    };
    add("newmark", "newmark", {}, dt);
    add("newmark_alpha0.6", "newmark", {{"alpha", "0.6"}}, dt);
    add("newmark_symmetric", "newmark", {{"linear_solver", "symmetric"}}, dt);
    add("newmark_iterative", "newmark", {{"linear_solver", "iterative"}}, dt);
    add("generalized_alpha", "generalized_alpha", {}, dt);
    add("hht", "hht", {}, dt);
    add("newmark_kinsol", "newmark", {{"nonlinear", "kinsol"}}, dt);
    add("generalized_alpha_kinsol", "generalized_alpha", {{"nonlinear", "kinsol"}}, dt);
    // IDA: one step() call advances by dt with IDA's own internal steps (counted per call).
    add("ida_maxord5", "ida", {}, dt);
    add("ida_maxord2", "ida", {{"max_order", "2"}}, dt);
    // Explicit: dt = 0.9 dt_crit from the power-iteration estimate (the requested 1e-3 is capped:
    // dt_policy = cap; the default, error, refuses a step above the limit).
    add("central_difference", "central_difference", {{"safety", "0.9"}, {"dt_policy", "cap"}}, dt);
  }
} registration;

}  // namespace
}  // namespace para
