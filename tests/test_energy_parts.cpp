// The energy ledger from an explicit step's own force pass: Model::residual_with_energy (the
// configuration parts from the residual's element pass) completed by velocity_energy_parts (the
// parts at another velocity) must be energy_parts() bit for bit, and the residual residual()'s,
// on a scene with every term the parts carry: both membrane shapes, pressure, gravity, a nodal
// load on a schedule, tension-only cables with drag, a cable whose cut length follows a
// schedule, a point mass with drag, a moving support and a time-dependent η(t) (and, separately,
// Kelvin–Voigt damping λ > 0, where the velocity parts need the element pass). A central-
// difference run keeps the same ledger whether its model offers the one-pass path or not, and
// with it evaluates the whole energy parts once (at the start).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <tuple>

#include "central_difference.hpp"
#include "delegating_model.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/scene_file.hpp"
#include "para/run.hpp"
#include "register.hpp"

namespace para {
namespace {

std::string scene_text(double lambda) {
  return R"({
  "nodes": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0], [0.5, 0.5, -1.5], [1.5, 0.5, -1.5]],
  "membrane_properties": {"fabric": {"E": 2.0e6, "nu": 0.3, "thickness": 1e-3, "density": 500}},
  "cable_properties": {
    "line": {"EA": 2000, "linear_density": 0.01, "diameter": 0.003, "drag_coefficient": 1.1},
    "bare": {"EA": 500, "linear_density": 0.02}
  },
  "membranes": [
    {"nodes": [0, 1, 2, 3], "property": "fabric"},
    {"nodes": [1, 4, 5], "property": "fabric"},
    {"nodes": [1, 5, 2], "property": "fabric"}
  ],
  "cables": [
    {"nodes": [0, 6], "property": "line", "cut_length": "distance"},
    {"nodes": [2, 6], "property": "line", "cut_length": {"factor": 0.98}, "schedule": "reel"},
    {"nodes": [4, 7], "property": "line", "cut_length": "distance"},
    {"nodes": [5, 7], "property": "bare", "cut_length": 1.2},
    {"nodes": [6, 7], "property": "bare", "cut_length": "distance"}
  ],
  "point_masses": [{"node": 6, "mass": 2, "drag_area": 0.3}, {"node": 7, "mass": 1}],
  "pressure_groups": [{"elements": [0, 1, 2], "pressure": 40, "factor": "ramp"}],
  "nodal_loads": [{"node": 7, "force": [0.5, 0, -1], "schedule": "ramp"}],
  "gravity": [0, 0, -9.81],
  "schedules": {
    "ramp": {"times": [0, 0.3, 1], "values": [0.2, 1, 1]},
    "reel": {"times": [0, 1], "values": [1, 1.05]},
    "pull": {"times": [0, 1], "values": [0, 1]}
  },
  "air": {"density": 1.222, "wind": [1, 0.5, 0]},
  "damping": {"eta": {"times": [0, 1], "values": [3, 0.5]}, "lambda": )" +
         std::to_string(lambda) + R"(},
  "fixed": [{"node": 3}, {"node": 0, "components": "xyz", "displacement": [0.05, 0, 0.02], "schedule": "pull"}],
  "time": {"t_end": 0.05, "dt": 1e-4}
})";
}

Vec wobble(int n, double scale, double phase) {
  Vec x(n);
  for (int i = 0; i < n; ++i) x[i] = scale * std::sin(0.37 * i + phase) * (1 + 0.3 * std::cos(1.3 * i));
  return x;
}

void expect_same(const EnergyParts& a, const EnergyParts& b) {
  EXPECT_EQ(a.kinetic, b.kinetic);
  EXPECT_EQ(a.strain_membrane, b.strain_membrane);
  EXPECT_EQ(a.strain_cable, b.strain_cable);
  EXPECT_EQ(a.f_ext, b.f_ext);
  EXPECT_EQ(a.f_drag, b.f_drag);
  EXPECT_EQ(a.f_damp, b.f_damp);
  EXPECT_EQ(a.cut_length, b.cut_length);
  EXPECT_EQ(a.dPi_dL0, b.dPi_dL0);
  EXPECT_EQ(a.support_displacement, b.support_displacement);
  EXPECT_EQ(a.support_force, b.support_force);
}

class OnePassEnergy : public ::testing::TestWithParam<double> {};

TEST_P(OnePassEnergy, TheResidualsPassAndTheVelocityPartsAreTheWholeEnergyParts) {
  const SceneFile f = parse_scene_file(scene_text(GetParam()), "energy_parts.json");
  const StructuralModel model(f.scene);
  const int n = model.n_dofs();
  const double t = 0.41;  // between the schedules' breakpoints: every schedule away from 1
  const Vec u = wobble(n, 0.03, 0.2), v_step = wobble(n, 2.0, 1.1), v_ledger = wobble(n, 1.5, 2.3);
  const Vec a = wobble(n, 5.0, 0.7);

  EnergyParts whole, one_pass;
  model.energy_parts(t, u, v_ledger, whole);
  Vec r_plain(n), r_one_pass(n);
  ASSERT_EQ(model.residual(t, u, v_step, a, r_plain), Status::Ok);
  ASSERT_EQ(model.residual_with_energy(t, u, v_step, a, r_one_pass, one_pass), Status::Ok);
  model.velocity_energy_parts(t, u, v_ledger, one_pass);

  EXPECT_EQ(r_one_pass, r_plain);
  expect_same(one_pass, whole);
  // The scene exercises what it claims: drag, damping, a moving cut length and support.
  EXPECT_GT(whole.f_drag.norm(), 0);
  EXPECT_GT(whole.f_damp.norm(), 0);
  EXPECT_GT(whole.kinetic, 0);
  EXPECT_GT(whole.strain_membrane, 0);
  EXPECT_GT(whole.strain_cable, 0);
  ASSERT_EQ(whole.support_displacement.size(), 2);  // the moving components: x and z of node 0
  EXPECT_GT(whole.support_force.norm(), 0);
  EXPECT_GT(whole.dPi_dL0.cwiseAbs().maxCoeff(), 0);

  // The velocity parts replace whatever the residual's pass left at its own velocity.
  model.velocity_energy_parts(t, u, v_step, one_pass);
  EnergyParts at_step_velocity;
  model.energy_parts(t, u, v_step, at_step_velocity);
  expect_same(one_pass, at_step_velocity);
}

INSTANTIATE_TEST_SUITE_P(MassDampingAndKelvinVoigt, OnePassEnergy, ::testing::Values(0.0, 2e-3));

/// The same model, counting the ledger's passes; with `one_pass` false it hides the one-pass
/// path (Model's defaults: the step offers no parts, the ledger evaluates energy_parts() itself).
class CountingModel final : public test::DelegatingModel {
 public:
  CountingModel(const Model& inner, bool one_pass) : DelegatingModel(inner), one_pass_(one_pass) {}
  void energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override {
    ++whole_passes;
    inner_.energy_parts(t, u, v, e);
  }
  Status residual_with_energy(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r,
                              EnergyParts& e) const override {
    return one_pass_ ? inner_.residual_with_energy(t, u, v, a, r, e)
                     : Model::residual_with_energy(t, u, v, a, r, e);
  }
  bool residual_fills_energy() const override { return one_pass_ && inner_.residual_fills_energy(); }
  void velocity_energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override {
    ++velocity_passes;
    if (one_pass_)
      inner_.velocity_energy_parts(t, u, v, e);
    else
      Model::velocity_energy_parts(t, u, v, e);
  }
  mutable long whole_passes = 0, velocity_passes = 0;

 private:
  bool one_pass_;
};

/// Records the ledger at every output: KE, SE, W_ext, W_drag, W_damp, W_act, energy error.
struct LedgerLog final : RunObserver {
  std::vector<std::array<double, 7>> rows;
  void output(const State&, const StepResult&, const StepStats&, const EnergyLedger& e) override {
    rows.push_back({e.kinetic(), e.strain(), e.w_ext(), e.w_drag(), e.w_damp(), e.w_act(), e.energy_error()});
  }
};

RunControl run_control(double t_end, double dt, double output_every) {
  RunControl c;
  c.t_end = t_end;
  c.dt = dt;
  c.output_every = output_every;
  return c;
}

/// A run of `integ` from `s` on `m`, its ledger logged at every output; expects it to succeed.
RunSummary run_logged(const Model& m, Integrator& integ, State s, const RunControl& c, LedgerLog& log) {
  EXPECT_EQ(integ.init(m, s), Status::Ok);
  const RunSummary sum = run(m, integ, s, c, &log);
  EXPECT_EQ(sum.status, Status::Ok) << sum.reason;
  return sum;
}

TEST(OnePassEnergyCables, TheForcesOnlyCableLoopGivesTheGeneralLoopsResidual) {
  // No air, no damping: residual() takes the forces-only cable loop, residual_with_energy() and
  // residual_and_jacobian() the general one. Taut and slack cables, bars in tension and in
  // compression, a cut length on a schedule, fixed and free nodes.
  const SceneFile f = parse_scene_file(R"({
  "nodes": [[0, 0, 0], [1, 0, 0], [2, 0.1, 0], [1, 1, 0.2], [0, 1, -0.1], [2, 1, 0]],
  "cable_properties": {
    "line": {"EA": 2000, "linear_density": 0.01},
    "bar": {"EA": 800, "linear_density": 0.02, "tension_only": false}
  },
  "cables": [
    {"nodes": [0, 1], "property": "line", "cut_length": {"factor": 0.97}},
    {"nodes": [1, 2], "property": "line", "cut_length": {"factor": 1.05}},
    {"nodes": [1, 3], "property": "line", "cut_length": {"factor": 0.99}, "schedule": "reel"},
    {"nodes": [3, 4], "property": "bar", "cut_length": {"factor": 1.04}},
    {"nodes": [2, 5], "property": "bar", "cut_length": {"factor": 0.97}},
    {"nodes": [4, 0], "property": "line", "cut_length": {"factor": 1.1}}
  ],
  "point_masses": [{"node": 3, "mass": 0.5}],
  "schedules": {"reel": {"times": [0, 1], "values": [1, 0.95]}},
  "gravity": [0, 0, -9.81],
  "fixed": [{"node": 0}, {"node": 5, "components": "xz"}],
  "time": {"t_end": 1, "dt": 1e-3}
})",
                                       "cables.json");
  const StructuralModel model(f.scene);
  const int n = model.n_dofs();
  const Vec u = wobble(n, 1e-3, 0.4), v = wobble(n, 1.0, 1.7), a = wobble(n, 3.0, 0.9);
  Vec r_fast(n), r_general(n), r_with_J(n);
  EnergyParts e;
  PatternMatrix J(model.pattern());
  for (const double t : {0.0, 0.37, 1.0}) {
    ASSERT_EQ(model.residual(t, u, v, a, r_fast), Status::Ok);
    ASSERT_EQ(model.residual_with_energy(t, u, v, a, r_general, e), Status::Ok);
    ASSERT_EQ(model.residual_and_jacobian(t, u, v, a, {1, 0, 0, true}, r_with_J, J), Status::Ok);
    EXPECT_EQ(r_fast, r_general) << "t = " << t;
    EXPECT_EQ(r_fast, r_with_J) << "t = " << t;
    // What the scene claims: slack cables (no force, ∂Π/∂L0 = 0) and force-carrying ones.
    int slack = 0;
    for (Eigen::Index k = 0; k < e.dPi_dL0.size(); ++k) slack += e.dPi_dL0[k] == 0;
    EXPECT_GE(slack, 1) << "t = " << t;
    EXPECT_LE(slack, 3) << "t = " << t;
  }
}

TEST_P(OnePassEnergy, ACentralDifferenceRunKeepsTheSameLedgerWithOnePass) {
  const SceneFile f = parse_scene_file(scene_text(GetParam()), "energy_parts.json");
  const StructuralModel model(f.scene);
  const CountingModel one_pass(model, true), whole_pass(model, false);
  const RunControl c = run_control(0.02, 2e-5, 1e-3);
  auto run_with = [&](const Model& m, LedgerLog& log) {
    CentralDifference cd({.safety = 0.9, .dt_policy = CentralDifference::DtPolicy::cap});
    return run_logged(m, cd, initial_state(f, model.dofs()), c, log);
  };
  LedgerLog one, two;
  const RunSummary a = run_with(one_pass, one), b = run_with(whole_pass, two);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_GT(a.steps, 100);
  // One pass: the ledger asks for the whole energy parts at the start only; with λ > 0 the
  // model's residual does not fill them, and the ledger makes its whole pass every step.
  const bool kelvin_voigt = GetParam() > 0;
  EXPECT_EQ(one_pass.velocity_passes, kelvin_voigt ? 0 : a.steps);
  EXPECT_EQ(one_pass.whole_passes, kelvin_voigt ? 1 + a.steps : 1);
  EXPECT_EQ(whole_pass.velocity_passes, 0);
  EXPECT_EQ(whole_pass.whole_passes, 1 + b.steps);
  EXPECT_EQ(a.max_energy_error, b.max_energy_error);
  EXPECT_EQ(one.rows, two.rows);
  ASSERT_EQ(one.rows.size(), 21u);
  EXPECT_NE(one.rows.back()[3], 0);  // the drag (with the wind) did work: the velocity pass has it
}

/// An implicit run keeps the same ledger with the one-pass path. Where r is at t_{n+1}, u_{n+1}
/// and v_{n+1} (α_f = 0: Newmark, generalized-α at ρ∞ = 0), a step whose accepted iterate was a
/// residual evaluation hands the ledger that evaluation's parts whole (no pass of its own, no
/// velocity pass): every step with this Newton, which ends on the residual of the iterate it
/// accepts, but not the steps that increment_estimate accepts on an estimate whose residual is
/// not evaluated. Generalized-α at ρ∞ = 0.5 (r at t_{n+1−α_f}) and Kelvin–Voigt damping (the
/// residual does not fill the parts) make the ledger's pass every step.
struct ImplicitCase {
  const char* label;
  const char* scheme;
  ParamSet params;
  enum class Offered { every_step, some_steps, none } offered;
};

class OnePassEnergyImplicit : public ::testing::TestWithParam<std::tuple<double, ImplicitCase>> {};

TEST_P(OnePassEnergyImplicit, KeepsTheSameLedgerAndTakesThePartsOnlyAtTheNewState) {
  const auto& [lambda, cs] = GetParam();
  const SceneFile f = parse_scene_file(scene_text(lambda), "energy_parts.json");
  const StructuralModel model(f.scene);
  const CountingModel one_pass(model, true), whole_pass(model, false);
  const RunControl c = run_control(0.05, 1e-3, 5e-3);
  auto run_with = [&](const Model& m, LedgerLog& log) {
    return run_logged(m, *integrators().make(cs.scheme, cs.params), initial_state(f, model.dofs()), c, log);
  };
  LedgerLog one, two;
  const RunSummary a = run_with(one_pass, one), b = run_with(whole_pass, two);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.totals.newton_iters, b.totals.newton_iters);
  EXPECT_EQ(a.max_energy_error, b.max_energy_error);
  EXPECT_EQ(one.rows, two.rows);
  ASSERT_EQ(one.rows.size(), 11u);
  EXPECT_EQ(whole_pass.velocity_passes, 0);
  EXPECT_EQ(one_pass.velocity_passes, 0);  // the parts a step offers are whole
  // The whole model makes its pass at every step (and a fixed number besides: the ledger's
  // start, the step's force scale); the one-pass model skips it at the steps that offer parts.
  const long saved = whole_pass.whole_passes - one_pass.whole_passes;
  const auto offered = lambda > 0 ? ImplicitCase::Offered::none : cs.offered;
  switch (offered) {
    case ImplicitCase::Offered::every_step:
      EXPECT_EQ(saved, a.steps);
      break;
    case ImplicitCase::Offered::some_steps:
      EXPECT_GT(saved, 0);
      EXPECT_LT(saved, a.steps);
      break;
    case ImplicitCase::Offered::none:
      EXPECT_EQ(saved, 0);
      break;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Schemes, OnePassEnergyImplicit,
    ::testing::Combine(
        ::testing::Values(0.0, 2e-3),
        ::testing::Values(
            ImplicitCase{"newmark", "newmark", {{"gamma", "0.6"}}, ImplicitCase::Offered::every_step},
            ImplicitCase{"newmark_increment_estimate",
                         "newmark",
                         {{"gamma", "0.6"}, {"increment_estimate", "true"}},
                         ImplicitCase::Offered::some_steps},
            ImplicitCase{
                "genalpha_rho0", "generalized_alpha", {{"rho_inf", "0"}}, ImplicitCase::Offered::every_step},
            ImplicitCase{
                "genalpha_rho05", "generalized_alpha", {{"rho_inf", "0.5"}}, ImplicitCase::Offered::none})),
    [](const auto& info) {
      return std::string(std::get<1>(info.param).label) +
             (std::get<0>(info.param) > 0 ? "_kelvin_voigt" : "");
    });

TEST(OnePassEnergyNewmark, OffersThePartsOfTheAcceptedIterateOnly) {
  const SceneFile f = parse_scene_file(scene_text(0.0), "energy_parts.json");
  const StructuralModel model(f.scene);
  auto integ = integrators().make("newmark", {{"gamma", "0.6"}});
  State s = initial_state(f, model.dofs());
  ASSERT_EQ(integ->init(model, s), Status::Ok);
  ASSERT_EQ(integ->step(s, 1e-3).status, Status::Ok);
  EXPECT_EQ(integ->step_energy_parts(s.t), nullptr) << "not asked for";
  integ->want_energy_parts(true);
  for (int k = 0; k < 20; ++k) {  // Newton ends on the residual of the iterate it accepts
    SCOPED_TRACE("step " + std::to_string(k));
    ASSERT_EQ(integ->step(s, 1e-3).status, Status::Ok);
    const EnergyParts* parts = integ->step_energy_parts(s.t);
    ASSERT_NE(parts, nullptr);
    EXPECT_TRUE(integ->step_energy_parts_whole());  // r at v_{n+1} itself
    EnergyParts whole;
    model.energy_parts(s.t, s.u, s.v, whole);
    expect_same(*parts, whole);
    EXPECT_EQ(integ->step_energy_parts(std::nextafter(s.t, 1.0)), nullptr);
  }
  // Not after a step that failed (a step of negative size is refused before any evaluation).
  EXPECT_NE(integ->step(s, -1e-3).status, Status::Ok);
  EXPECT_EQ(integ->step_energy_parts(s.t), nullptr);
  EXPECT_FALSE(integ->step_energy_parts_whole());
}

TEST(OnePassEnergyCentralDifference, OffersThePartsOnlyAtTheTimeOfTheStateItReached) {
  const SceneFile f = parse_scene_file(scene_text(0.0), "energy_parts.json");
  const StructuralModel model(f.scene);
  CentralDifference cd({.safety = 0.9, .dt_policy = CentralDifference::DtPolicy::error});
  State s = initial_state(f, model.dofs());
  ASSERT_EQ(cd.init(model, s), Status::Ok);
  EXPECT_EQ(cd.step_energy_parts(s.t), nullptr) << "before any step";
  ASSERT_EQ(cd.step(s, 0.5 * cd.stable_step()).status, Status::Ok);
  EXPECT_EQ(cd.step_energy_parts(s.t), nullptr) << "not asked for";
  cd.want_energy_parts(true);
  ASSERT_EQ(cd.step(s, 0.5 * cd.stable_step()).status, Status::Ok);
  const EnergyParts* parts = cd.step_energy_parts(s.t);
  ASSERT_NE(parts, nullptr);
  EnergyParts whole;
  model.energy_parts(s.t, s.u, s.v, whole);
  EXPECT_EQ(parts->strain_membrane, whole.strain_membrane);
  EXPECT_EQ(parts->f_ext, whole.f_ext);
  // A run loop that snaps the time onto an output by an ulp gets none (and evaluates them).
  EXPECT_EQ(cd.step_energy_parts(std::nextafter(s.t, 1.0)), nullptr);
  // Nor after a step that failed (here: a step above the stability limit, refused).
  EXPECT_NE(cd.step(s, 10 * cd.stable_step()).status, Status::Ok);
  EXPECT_EQ(cd.step_energy_parts(s.t), nullptr);
}

}  // namespace
}  // namespace para
