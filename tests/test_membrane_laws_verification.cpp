// The membrane laws on the membrane verification problems (docs/problems.md): the pressurised
// square cushion converges under mesh refinement with the tension-field law and does not with
// St Venant–Kirchhoff; on the taut Hencky membrane both laws give Hencky's answer and the
// tension-field run ends taut everywhere (there the two laws are one function).
#include <gtest/gtest.h>

#include <map>

#include "para/fe/jacobian_check.hpp"
#include "para/fe/structural_model.hpp"
#include "para/fe/structural_outputs.hpp"
#include "para/run.hpp"
#include "problem_registry.hpp"
#include "register.hpp"  // integrators()

namespace para {
namespace {

struct Settled {
  double centre_deflection = 0;
  std::array<double, 3> area_fractions{};  ///< taut, wrinkled, slack
  long steps = 0, newton = 0;
};

/// Runs `problem` with `params` to its t_end with its default integrator (or `integrator`) at
/// its suggested step; the centre node (0) is the first probe of both problems.
Settled settle(const std::string& problem, const ParamSet& params, const std::string& integrator,
               const ParamSet& iparams) {
  auto p = problems().make(problem, params);
  auto model = p->make_model();
  const auto& sm = dynamic_cast<const StructuralModel&>(*model);
  State s = p->initial_state(*model);
  auto integ = integrators().make(integrator, iparams);
  EXPECT_EQ(integ->init(*model, s), Status::Ok);
  const TimeSpan span = p->time_span();
  RunControl c;
  c.t_end = span.t_end;
  c.dt = span.dt;
  c.output_every = span.output_every;
  const RunSummary sum = run(*model, *integ, s, c, nullptr);
  EXPECT_EQ(sum.status, Status::Ok) << sum.reason;
  Settled out;
  out.centre_deflection = s.u[sm.dofs().dof(p->probes()[0].node, 2)];
  StructuralOutputs outputs(sm);
  outputs.evaluate_membranes(s);
  out.area_fractions = outputs.area_fractions();
  out.steps = sum.steps;
  out.newton = sum.totals.newton_iters;
  return out;
}

Settled cushion(int cells, const std::string& law) {
  return settle("cushion", {{"cells", std::to_string(cells)}, {"membrane_law", law}}, "generalized_alpha",
                {{"rho_inf", "0"}});
}

TEST(MembraneLaws, CushionConvergesUnderRefinementWithTheTensionField) {
  // 4, 8 and 12 cells on the quarter sheet (h, h/2, h/3). A second-order sequence has
  // (w12 − w8)/(w8 − w4) = (1/4 − 1/9)/(1 − 1/4) = 0.185; the refinement study of
  // docs/problems.md (4 … 32 cells) found 0.17 and the 12-, 16- and 32-cell answers within
  // 0.1 % of each other: here the ratio must stay below ½ and the last change below 0.3 %.
  const double w4 = cushion(4, "tension_field").centre_deflection;
  const double w8 = cushion(8, "tension_field").centre_deflection;
  const Settled s12 = cushion(12, "tension_field");
  const double w12 = s12.centre_deflection;
  EXPECT_GT(w4, 0);
  EXPECT_LT(std::abs(w12 - w8), 0.5 * std::abs(w8 - w4)) << w4 << " " << w8 << " " << w12;
  EXPECT_LT(std::abs(w12 - w8), 3e-3 * w12) << w8 << " " << w12;
  // The seam region wrinkles: some of the sheet is wrinkled (uniaxial), none of it compressed
  // both ways in equilibrium under pressure (slack).
  EXPECT_GT(s12.area_fractions[1], 0.05);
  EXPECT_GT(s12.area_fractions[0], 0.05);
  EXPECT_NEAR(s12.area_fractions[0] + s12.area_fractions[1] + s12.area_fractions[2], 1.0, 1e-12);
}

TEST(MembraneLaws, CushionWithStVenantKirchhoffMovesWithTheMesh) {
  // The same two finer meshes with SVK: the compressed fabric along the seam wrinkles at the
  // mesh scale and the centre deflection moves by several per cent (the study: 2.6 % from 8 to
  // 12 cells, non-monotone beyond), ten times the tension field's 0.3 % bound above.
  const Settled s8 = cushion(8, "svk"), s12 = cushion(12, "svk");
  const double w8 = s8.centre_deflection, w12 = s12.centre_deflection;
  EXPECT_GT(std::abs(w12 - w8), 1e-2 * std::abs(w12)) << w8 << " " << w12;
  // SVK carries compression: the elements flagged "wrinkled" (σ2 < 0) cover much of the sheet.
  EXPECT_GT(s12.area_fractions[1], 0.3);
}

TEST(MembraneLaws, HenckyIsTheSameWithEitherLaw) {
  // The inflated clamped membrane is taut everywhere (σ_θ = ν σ_r > 0 at the clamped edge):
  // the tension-field law is St Venant–Kirchhoff there. Both runs (coarse mesh, trapezoidal
  // rule as in test_verification_problems.cpp) settle to the same deflection, within a twentieth
  // of the problem's tolerance against Hencky's series, and the tension-field run ends all taut.
  const ParamSet coarse{{"rings", "6"}};
  ParamSet tf = coarse;
  tf["membrane_law"] = "tension_field";
  const Settled a = settle("hencky", coarse, "newmark", {}), b = settle("hencky", tf, "newmark", {});
  const Reference ref = problems().make("hencky", coarse)->references()[0];
  EXPECT_NEAR(a.centre_deflection, ref.value, ref.tolerance * ref.value);
  EXPECT_NEAR(b.centre_deflection, ref.value, ref.tolerance * ref.value);
  EXPECT_NEAR(b.centre_deflection, a.centre_deflection, 0.05 * ref.tolerance * ref.value);
  EXPECT_EQ(b.area_fractions[0], 1.0);
}

TEST(MembraneLaws, ProblemsTakeTheLawAsAParameter) {
  // The cross canopy's fabric is a tension field by default (its wrinkling study), the others' SVK.
  const std::map<std::string, std::string> default_law = {{"cross", "tension_field"},
                                                          {"parafoil", "svk"},
                                                          {"ringslot", "svk"},
                                                          {"hencky", "svk"},
                                                          {"cushion", "svk"}};
  for (const auto& [name, law] : default_law) {
    EXPECT_EQ(problems().make(name, {})->describe().at("membrane_law"), law) << name;
    EXPECT_NO_THROW(problems().make(name, {{"membrane_law", "tension_field"}})) << name;
    EXPECT_NO_THROW(problems().make(name, {{"membrane_law", "svk"}})) << name;
    EXPECT_THROW(problems().make(name, {{"membrane_law", "hookean"}}), InputError) << name;
    EXPECT_THROW(problems().make(name, {{"membrane_law", "svk"}, {"membrane_residual_stiffness", "0.01"}}),
                 InputError)
        << name;
  }
  {  // and the default reaches the cross's model
    auto m = problems().make("cross", {{"smoke", "true"}})->make_model();
    const auto& sm = dynamic_cast<const StructuralModel&>(*m);
    ASSERT_FALSE(sm.scene().membrane_properties.empty());
    for (const auto& mp : sm.scene().membrane_properties) {
      ASSERT_TRUE(mp.material);
      EXPECT_EQ(mp.material->name(), "tension_field") << mp.name;
    }
  }
  // The law reaches the model: the tension field carries no stress in the flat, unstrained
  // cushion under a small compression, SVK does.
  for (const char* law : {"svk", "tension_field"}) {
    auto p = problems().make("cushion", {{"cells", "2"}, {"membrane_law", law}});
    auto m = p->make_model();
    const auto& sm = dynamic_cast<const StructuralModel&>(*m);
    Eigen::Matrix3Xd x(3, sm.n_nodes());
    for (int N = 0; N < sm.n_nodes(); ++N) x.col(N) = 0.99 * sm.scene().nodes[N];
    const Vec u = verify::displacement_for(sm, x), zero = Vec::Zero(sm.n_dofs());
    Vec r(sm.n_dofs());
    sm.residual(0, u, zero, zero, r);
    // Pressure acts on the flat sheet in both; compare the in-plane (x) components only.
    double in_plane = 0;
    for (int N = 0; N < sm.n_nodes(); ++N)
      if (const int d = sm.dofs().dof(N, 0); d >= 0) in_plane = std::max(in_plane, std::abs(r[d]));
    if (std::string(law) == "svk")
      EXPECT_GT(in_plane, 1.0);
    else
      EXPECT_EQ(in_plane, 0.0);
  }
}

}  // namespace
}  // namespace para
