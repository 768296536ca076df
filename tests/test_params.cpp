// Parameter plumbing through integrators().make(...), the path the command line uses
// (`parabench --integrator newmark --alpha 0.6` → make("newmark", {{"alpha", "0.6"}})): aliases,
// derived defaults, conflicts, ranges, unknown keys and bad values, and that the resolved values
// are echoed by describe() AND actually used by the integrator (checked against the closed-form
// high-frequency spectral radius of the resolved parameters, not against the parameter text).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Eigenvalues>

#include "para/linear_model.hpp"
#include "para/params.hpp"
#include "register.hpp"

namespace para {
namespace {

/// The message of the InputError thrown by make(name, given); fails the test if none is thrown.
std::string error_of(const std::string& name, const ParamSet& given) {
  try {
    integrators().make(name, given);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << name;
  return {};
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// Spectral radius of the step on u'' + u = 0 at Ω = h = 1e6 (the three unit states (u, hv, h²a)).
double rho_high(Integrator& integ) {
  MatX one = MatX::Ones(1, 1);
  const LinearModel m(one, MatX(), one);
  const double h = 1e6;
  State s{0.0, Vec::Ones(1), Vec::Zero(1), Vec::Zero(1)};
  EXPECT_EQ(integ.init(m, s), Status::Ok);
  Eigen::Matrix3d A;
  for (int j = 0; j < 3; ++j) {
    s = {0.0, Vec::Constant(1, j == 0), Vec::Constant(1, (j == 1) / h), Vec::Constant(1, (j == 2) / (h * h))};
    EXPECT_EQ(integ.step(s, h).status, Status::Ok);
    A.col(j) << s.u[0], h * s.v[0], h * h * s.a[0];
  }
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

TEST(Params, AlphaIsNewmarkGammaWithTheDefaultBeta) {
  const ResolvedParams r = integrators().resolve("newmark", {{"alpha", "0.6"}});
  EXPECT_DOUBLE_EQ(r.real("gamma"), 0.6);
  EXPECT_NEAR(r.real("beta"), 0.3025, 1e-15);  // ¼(½ + 0.6)²
  EXPECT_TRUE(r.given("gamma"));
  EXPECT_EQ(r.given_as("gamma"), "alpha");
  EXPECT_FALSE(r.given("beta"));
  auto integ = integrators().make("newmark", {{"alpha", "0.6"}});
  const ParamSet d = integ->describe();
  EXPECT_EQ(d.at("integrator"), "newmark");
  EXPECT_EQ(d.at("gamma"), "0.6");
  EXPECT_EQ(d.at("beta"), "0.3025");
  EXPECT_EQ(d.at("order"), "1");
  EXPECT_EQ(d.at("stability"), "unconditional (linear)");
  EXPECT_TRUE(contains(d.at("beta_from"), "default"));
  // Applied, not just echoed: ρ∞ = (3 − 2γ)/(1 + 2γ) = 0.8182 for γ = 0.6 with that β.
  EXPECT_NEAR(rho_high(*integ), (3 - 2 * 0.6) / (1 + 2 * 0.6), 1e-9);
}

TEST(Params, GammaAloneGivesTheDefaultBetaAndNothingGivenIsTrapezoidal) {
  EXPECT_NEAR(integrators().resolve("newmark", {{"gamma", "0.7"}}).real("beta"), 0.36, 1e-15);
  const ResolvedParams r = integrators().resolve("newmark", {});
  EXPECT_EQ(r.real("gamma"), 0.5);
  EXPECT_EQ(r.real("beta"), 0.25);
  auto integ = integrators().make("newmark", {});
  EXPECT_EQ(integ->describe().at("order"), "2");
  EXPECT_NEAR(rho_high(*integ), 1.0, 1e-9);
}

TEST(Params, BothGivenAreUsedAsGiven) {
  auto integ = integrators().make("newmark", {{"gamma", "0.6"}, {"beta", "0.3"}});
  const ParamSet d = integ->describe();
  EXPECT_EQ(d.at("gamma"), "0.6");
  EXPECT_EQ(d.at("beta"), "0.3");
  EXPECT_EQ(d.at("beta_from"), "given");
  // Closed form for Newmark at Ω → ∞: roots of βλ² + (γ + ½ − 2β)λ + (½ − γ + β) = 0.
  const double b = 0.3, g = 0.6, B = g + 0.5 - 2 * b, C = 0.5 - g + b;
  const double disc = B * B - 4 * b * C;
  ASSERT_GE(disc, 0);
  const double rho =
      std::max(std::abs((-B + std::sqrt(disc)) / (2 * b)), std::abs((-B - std::sqrt(disc)) / (2 * b)));
  EXPECT_NEAR(rho_high(*integ), rho, 1e-9);
  // β given below 2β ≥ γ: allowed, and reported as conditionally stable (Ω < 1/√(γ/2 − β)).
  const ParamSet c = integrators().make("newmark", {{"gamma", "0.6"}, {"beta", "0.25"}})->describe();
  EXPECT_TRUE(contains(c.at("stability"), "conditional")) << c.at("stability");
  EXPECT_TRUE(contains(c.at("stability"), format_param(1 / std::sqrt(0.3 - 0.25)))) << c.at("stability");
}

TEST(Params, AliasAndNameTogetherIsAnError) {
  const std::string e = error_of("newmark", {{"alpha", "0.6"}, {"gamma", "0.6"}});
  EXPECT_TRUE(contains(e, "newmark")) << e;
  EXPECT_TRUE(contains(e, "alpha")) << e;
  EXPECT_TRUE(contains(e, "gamma")) << e;
  // '-' and '_' are the same character in keys, so this is a double mention too.
  const std::string f = error_of("generalized_alpha", {{"rho-inf", "0.5"}, {"rho_inf", "0.6"}});
  EXPECT_TRUE(contains(f, "rho_inf")) << f;
  EXPECT_EQ(integrators().resolve("generalized_alpha", {{"rho-inf", "0.5"}}).real("rho_inf"), 0.5);
}

TEST(Params, OutOfRangeIsAnErrorNeverAClamp) {
  for (const auto& [name, given, key] : std::vector<std::tuple<std::string, ParamSet, std::string>>{
           {"newmark", {{"alpha", "0.4"}}, "gamma"},
           {"newmark", {{"gamma", "1.2"}}, "gamma"},
           {"newmark", {{"gamma", "0.5"}, {"beta", "0"}}, "beta"},
           {"newmark", {{"beta", "-0.1"}}, "beta"},
           {"generalized_alpha", {{"rho_inf", "1.01"}}, "rho_inf"},
           {"generalized_alpha", {{"rho_inf", "-0.01"}}, "rho_inf"},
           {"hht", {{"rho_inf", "0.4"}}, "rho_inf"},
           {"central_difference", {{"safety", "1.5"}}, "safety"},
           {"newmark", {{"max_iters", "1"}}, "max_iters"},
           {"newmark", {{"residual_tol", "0"}}, "residual_tol"},
       }) {
    const std::string e = error_of(name, given);
    EXPECT_TRUE(contains(e, "out of range")) << e;
    EXPECT_TRUE(contains(e, key)) << e;
    EXPECT_TRUE(contains(e, name)) << e;
  }
  // The message shows the given text and the alias used.
  const std::string e = error_of("newmark", {{"alpha", "0.4"}});
  EXPECT_TRUE(contains(e, "'alpha'")) << e;
  EXPECT_TRUE(contains(e, "0.4")) << e;
  EXPECT_TRUE(contains(e, "[0.5, 1]")) << e;
}

TEST(Params, UnknownKeyIsAnError) {
  const std::string e = error_of("newmark", {{"gama", "0.6"}});
  EXPECT_TRUE(contains(e, "unknown parameter 'gama'")) << e;
  EXPECT_TRUE(contains(e, "newmark")) << e;
  EXPECT_TRUE(contains(e, "gamma")) << e;  // lists the known ones
  // alpha means nothing to generalized-α (its "alpha"s are not user parameters).
  EXPECT_TRUE(contains(error_of("generalized_alpha", {{"alpha", "0.6"}}), "unknown parameter 'alpha'"));
  const std::string n = error_of("newmark2", {});
  EXPECT_TRUE(contains(n, "unknown integrator 'newmark2'")) << n;
  EXPECT_TRUE(contains(n, "central_difference")) << n;
}

TEST(Params, NonNumericOrNonFiniteValueIsAnError) {
  for (const std::string bad : {"abc", "0.6x", "", "nan", "inf", "-inf", "1e400", "0,6"}) {
    const std::string e = error_of("newmark", {{"gamma", bad}});
    EXPECT_TRUE(contains(e, "gamma")) << "'" << bad << "': " << e;
    EXPECT_TRUE(contains(e, "newmark")) << e;
  }
  EXPECT_TRUE(contains(error_of("newmark", {{"max_iters", "2.5"}}), "not an integer"));
  EXPECT_TRUE(contains(error_of("newmark", {{"line_search", "maybe"}}), "line_search"));
  const std::string ls = error_of("newmark", {{"linear_solver", "lu"}});
  EXPECT_TRUE(contains(ls, "linear_solver")) << ls;
  EXPECT_TRUE(contains(ls, "klu")) << ls;  // lists the choices
  // Well-formed variants are accepted.
  EXPECT_EQ(integrators().resolve("newmark", {{"gamma", "+0.6"}}).real("gamma"), 0.6);
  EXPECT_EQ(integrators().resolve("newmark", {{"gamma", "6e-1"}}).real("gamma"), 0.6);
  EXPECT_TRUE(integrators().resolve("newmark", {{"line_search", "yes"}}).boolean("line_search"));
}

TEST(Params, DescribeEchoesResolvedSolverAndNewtonSettings) {
  auto integ = integrators().make("hht", {{"rho_inf", "0.6"},
                                          {"linear_solver", "iterative"},
                                          {"max_iters", "40"},
                                          {"residual_tol", "1e-9"},
                                          {"line_search", "true"}});
  const ParamSet d = integ->describe();
  EXPECT_EQ(d.at("integrator"), "hht");
  EXPECT_EQ(d.at("rho_inf"), "0.6");
  const double af = (1 - 0.6) / (1 + 0.6);
  EXPECT_EQ(d.at("alpha_f"), format_param(af));
  EXPECT_EQ(d.at("alpha_m"), "0");
  EXPECT_EQ(d.at("gamma"), format_param(0.5 + af));
  EXPECT_EQ(d.at("beta"), format_param(0.25 * (1 + af) * (1 + af)));
  EXPECT_EQ(d.at("linear_solver"), "iterative");
  EXPECT_EQ(d.at("max_iters"), "40");
  EXPECT_EQ(d.at("residual_tol"), "1e-09");
  EXPECT_EQ(d.at("increment_tol"), "1e-10");
  EXPECT_EQ(d.at("line_search"), "true");
  EXPECT_EQ(d.at("load_stiffness"), "true");
  // The symmetric solver drops the load stiffness, and says so.
  const ParamSet sym = integrators().make("generalized_alpha", {{"linear_solver", "symmetric"}})->describe();
  EXPECT_EQ(sym.at("linear_solver"), "symmetric");
  EXPECT_TRUE(contains(sym.at("load_stiffness"), "false")) << sym.at("load_stiffness");
  // Generalized-α in the CH convention.
  const ParamSet ga = integrators().make("generalized_alpha", {{"rho_inf", "0.5"}})->describe();
  EXPECT_EQ(ga.at("alpha_m"), "0");
  EXPECT_EQ(ga.at("alpha_f"), format_param(1.0 / 3.0));
  EXPECT_EQ(ga.at("gamma"), format_param(0.5 + 1.0 / 3.0));
  // Central difference.
  const ParamSet cd = integrators().make("central_difference", {{"safety", "0.8"}})->describe();
  EXPECT_EQ(cd.at("safety"), "0.8");
  EXPECT_EQ(cd.at("order"), "2");
}

TEST(Params, HelpListsEveryIntegratorAndAlias) {
  const std::string h = integrators().help();
  for (const auto& n : {"newmark", "generalized_alpha", "hht", "central_difference"})
    EXPECT_TRUE(contains(h, n)) << n;
  EXPECT_TRUE(contains(h, "--gamma (alias --alpha)")) << h;
  EXPECT_TRUE(contains(h, "(1/2 + gamma)^2 / 4")) << h;
  EXPECT_TRUE(contains(h, "{auto, klu, umfpack, mumps, symmetric, iterative}")) << h;
}

TEST(Params, RegistryRejectsInconsistentSpecs) {
  Registry<int> r("thing");
  r.add(
      "a", {ParamSpec::real("x", 0.5, 0, 1, "")},
      [](const ResolvedParams& p) { return std::make_unique<int>(static_cast<int>(10 * p.real("x"))); }, "");
  EXPECT_EQ(*r.make("a", {{"x", "0.3"}}), 3);
  EXPECT_THROW(r.add("a", {}, nullptr, ""), std::logic_error);  // duplicate name
  EXPECT_THROW(r.add("b", {ParamSpec::real("x", 2, 0, 1, "")}, nullptr, ""),
               std::logic_error);  // default outside
  EXPECT_THROW(r.add("c", {ParamSpec::real("x", 0, 0, 1, ""), ParamSpec::real("y", 0, 0, 1, "").alias("x")},
                     nullptr, ""),
               std::logic_error);  // alias clashes with a name
  // A derived default outside the range is an input error, not a clamp.
  Registry<int> d("thing");
  d.add(
      "a",
      {ParamSpec::real("g", 0.5, 0, 10, ""),
       ParamSpec::real("b", 0.5, 0, 1, "")
           .derived_default([](const ResolvedParams& p) { return p.real("g") / 2; }, "g/2")},
      [](const ResolvedParams&) { return std::make_unique<int>(0); }, "");
  EXPECT_NO_THROW(d.make("a", {{"g", "2"}}));
  EXPECT_THROW(d.make("a", {{"g", "3"}}), InputError);
  EXPECT_NO_THROW(d.make("a", {{"g", "3"}, {"b", "0.2"}}));
}

TEST(Params, LinearIsAnAliasOfLinearSolver) {
  EXPECT_EQ(integrators().make("newmark", {{"linear", "symmetric"}})->describe().at("linear_solver"),
            "symmetric");
  EXPECT_THROW(integrators().make("newmark", {{"linear", "klu"}, {"linear_solver", "klu"}}), InputError);
}

}  // namespace
}  // namespace para

namespace para {
namespace {

TEST(Params, TimesInMessagesCarryNoAccumulatedRoundOff) {
  double t = 0;
  for (int k = 0; k < 26; ++k) t += 0.0001;  // 0.0026000000000000003 or so: not exactly 0.0026
  EXPECT_NE(t, 0.0026);
  EXPECT_EQ(format_time(t), "0.0026");
  EXPECT_EQ(format_time(100.0), "100");
  EXPECT_EQ(format_time(1.25e-7), "1.25e-07");
  EXPECT_EQ(format_param(0.1), "0.1");  // parameters keep their digits
}

}  // namespace
}  // namespace para
