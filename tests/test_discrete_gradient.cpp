// The discrete gradients of the energy-conserving step (#16; para/fe/membrane.hpp and cable.hpp):
// for the membrane (tri3, quad4; St Venant–Kirchhoff and the tension-field law) and the
// tension-only cable, between two configurations a and b:
//  * the discrete energy balance R·(x_b − x_a) = Π(x_b) − Π(x_a) to round-off, across the slack /
//    taut / wrinkled boundaries (where a midpoint force gains or loses energy: shown beside it);
//  * consistency: as x_b → x_a the discrete gradient tends to the internal force at x_a;
//  * St Venant–Kirchhoff (quadratic in e, quartic in x): the trapezoidal force misses the
//    balance over a finite step, the discrete gradient (Simo–Tarnow's n((e_a + e_b)/2)) keeps it;
//  * linear and angular momentum: Σ R_N = 0 and Σ x_m,N × R_N = 0;
//  * the Jacobian ∂R/∂x_b against central differences, every entry (pattern completeness).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "para/fe/cable.hpp"
#include "para/fe/material.hpp"
#include "para/fe/membrane.hpp"

namespace para {
namespace {

std::mt19937 rng(20261222);

double uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

template <int NN>
std::array<Vec3, NN> reference_element() {
  if constexpr (NN == 3)
    return {Vec3(0, 0, 0), Vec3(1.0, 0.1, 0), Vec3(0.2, 0.9, 0)};
  else
    return {Vec3(0, 0, 0), Vec3(1.0, 0, 0), Vec3(1.1, 0.9, 0), Vec3(-0.1, 1.0, 0)};
}

/// The reference element stretched by (sx, sy), sheared and moved out of plane a little, then
/// rotated: a state whose strains are set by (sx, sy) (> 1 taut, < 1 slack, mixed wrinkled).
template <int NN>
std::array<Vec3, NN> deformed(const std::array<Vec3, NN>& Y, double sx, double sy, double wobble) {
  const Eigen::AngleAxisd rot(uniform(0, M_PI), Vec3(uniform(-1, 1), uniform(-1, 1), 1).normalized());
  std::array<Vec3, NN> x;
  for (int N = 0; N < NN; ++N) {
    Vec3 p(sx * Y[N][0] + 0.05 * Y[N][1], sy * Y[N][1], wobble * uniform(-1, 1));
    x[N] = rot * p + Vec3(0.3, -0.2, 0.1);
  }
  return x;
}

template <int NN>
Eigen::Matrix<double, 3 * NN, 1> flat(const std::array<Vec3, NN>& x) {
  Eigen::Matrix<double, 3 * NN, 1> v;
  for (int N = 0; N < NN; ++N) v.template segment<3>(3 * N) = x[N];
  return v;
}

struct Law {
  std::string name;
  const MembraneMaterial* material;
};

const StVenantKirchhoff svk(1e9, 0.3, 1e-4);
const TensionFieldMembrane tension_field(1e9, 0.3, 1e-4);

/// Pairs of stretch states (a, b); b is drawn 30 % of the way towards the second stretches (and
/// moved), which with the tension-field law takes the element from taut to slack, taut to
/// wrinkled, wrinkled to slack and within the wrinkled state (counted below).
const std::vector<std::array<double, 4>> stretch_pairs = {{1.02, 1.01, 1.03, 1.02},
                                                          {1.02, 1.01, 1.03, 0.97},
                                                          {1.02, 0.97, 0.98, 0.96},
                                                          {0.97, 0.98, 1.02, 1.03},
                                                          {1.01, 0.995, 0.99, 1.015}};

template <int NN>
void check_membrane(const Law& law) {
  const auto Y = reference_element<NN>();
  const auto g = MembraneGeometry<NN>::make(Y, "test element");
  int state_changes = 0;
  for (const auto& st : stretch_pairs) {
    for (int trial = 0; trial < 4; ++trial) {
      const std::string what = law.name + " NN=" + std::to_string(NN) + " stretches " +
                               std::to_string(st[0]) + "," + std::to_string(st[1]) + " -> " +
                               std::to_string(st[2]) + "," + std::to_string(st[3]);
      const auto xa = deformed<NN>(Y, st[0], st[1], 0.02);
      // b: the same rotation is not needed (the energy is invariant); a nearby state of the
      // other stretches, as a step would reach.
      std::array<Vec3, NN> xb;
      {
        const auto t = deformed<NN>(Y, st[2], st[3], 0.02);
        for (int N = 0; N < NN; ++N) xb[N] = xa[N] + 0.3 * (t[N] - xa[N]) + Vec3(0.01, 0.02, -0.01);
      }
      if (membrane_stress_state<NN>(g, *law.material, xa).law_state !=
          membrane_stress_state<NN>(g, *law.material, xb).law_state)
        ++state_changes;
      MembraneVec<NN> R, Ra, Rb;
      MembraneMat<NN> K;
      const double dPi = membrane_discrete_gradient<NN>(g, *law.material, xa, xb, R, &K);
      const double Pa = membrane_internal<NN>(g, *law.material, xa, Ra, nullptr);
      const double Pb = membrane_internal<NN>(g, *law.material, xb, Rb, nullptr);
      const MembraneVec<NN> dx = flat<NN>(xb) - flat<NN>(xa);  // not auto: an Eigen expression of temporaries
      // The discrete energy balance, to round-off of the energies.
      const double scale = std::max({std::abs(Pa), std::abs(Pb), 1e-12});
      EXPECT_NEAR(dPi, Pb - Pa, 1e-12 * scale) << what;
      EXPECT_NEAR(R.dot(dx), Pb - Pa, 1e-10 * scale) << what;
      // Momentum: Σ R_N = 0, Σ x_m × R_N = 0.
      Vec3 sum = Vec3::Zero(), moment = Vec3::Zero();
      for (int N = 0; N < NN; ++N) {
        const Vec3 RN = R.template segment<3>(3 * N);
        sum += RN;
        moment += (0.5 * (xa[N] + xb[N])).cross(RN);
      }
      const double fscale = R.cwiseAbs().maxCoeff() + 1e-30;
      EXPECT_LT(sum.norm(), 1e-11 * fscale) << what;
      EXPECT_LT(moment.norm(), 1e-11 * fscale) << what;
      // The Jacobian ∂R/∂x_b, every entry, by central differences.
      MembraneMat<NN> Kfd;
      for (int j = 0; j < 3 * NN; ++j) {
        const double h = 1e-7;
        auto xp = xb, xm = xb;
        xp[j / 3][j % 3] += h;
        xm[j / 3][j % 3] -= h;
        MembraneVec<NN> Rp, Rm;
        membrane_discrete_gradient<NN>(g, *law.material, xa, xp, Rp, nullptr);
        membrane_discrete_gradient<NN>(g, *law.material, xa, xm, Rm, nullptr);
        Kfd.col(j) = (Rp - Rm) / (2 * h);
      }
      const double kscale = Kfd.cwiseAbs().maxCoeff();
      EXPECT_LT((K - Kfd).cwiseAbs().maxCoeff(), 1e-5 * kscale) << what << "\nK =\n"
                                                                << K << "\nFD =\n"
                                                                << Kfd;
    }
  }
  // The tension-field law's steps cross its taut / wrinkled / slack boundaries.
  if (law.material == &tension_field) {
    EXPECT_GE(state_changes, 8) << "NN=" << NN;
  }
}

TEST(DiscreteGradient, MembraneKeepsTheEnergyBalanceAndMomentumWithAnExactJacobian) {
  for (const Law& law : {Law{"svk", &svk}, Law{"tension_field", &tension_field}}) {
    check_membrane<3>(law);
    check_membrane<4>(law);
  }
}

TEST(DiscreteGradient, MembraneTendsToTheInternalForceAndIsSimoTarnowForSvk) {
  const auto Y = reference_element<3>();
  const auto g = MembraneGeometry<3>::make(Y, "test element");
  const auto xa = deformed<3>(Y, 1.03, 1.01, 0.05);
  MembraneVec<3> Ra, R;
  membrane_internal<3>(g, svk, xa, Ra, nullptr);
  std::array<Vec3, 3> xb = xa;
  for (double eps : {1e-3, 1e-5}) {
    for (int N = 0; N < 3; ++N) xb[N] = xa[N] + eps * Vec3(N + 1.0, -1.0, 0.5 * N);
    membrane_discrete_gradient<3>(g, tension_field, xa, xb, R, nullptr);
    MembraneVec<3> Rt;
    membrane_internal<3>(g, tension_field, xa, Rt, nullptr);
    EXPECT_LT((R - Rt).cwiseAbs().maxCoeff(), 50 * eps * Rt.cwiseAbs().maxCoeff()) << "eps " << eps;
  }
  // St Venant–Kirchhoff: the energy is quadratic in e but quartic in x; the trapezoidal force
  // (R_a + R_b)/2 does not keep its balance over a finite step, the discrete gradient does.
  for (int N = 0; N < 3; ++N) xb[N] = xa[N] + Vec3(0.02 * N, -0.01, 0.015 * N);
  membrane_discrete_gradient<3>(g, svk, xa, xb, R, nullptr);
  MembraneVec<3> Rb;
  membrane_internal<3>(g, svk, xb, Rb, nullptr);
  const double Pa = membrane_energy<3>(g, svk, xa), Pb = membrane_energy<3>(g, svk, xb);
  Eigen::Matrix<double, 9, 1> dx;
  for (int N = 0; N < 3; ++N) dx.segment<3>(3 * N) = xb[N] - xa[N];
  EXPECT_NEAR(R.dot(dx), Pb - Pa, 1e-12 * std::abs(Pb - Pa) + 1e-14 * Pa);
  EXPECT_GT(std::abs(0.5 * (Ra + Rb).dot(dx) - (Pb - Pa)), 1e-6 * std::abs(Pb - Pa));
}

TEST(DiscreteGradient, CableKeepsTheBalanceAcrossTheSlackTautSwitch) {
  const double EA = 1e5, L0 = 1.0;
  struct Case {
    double la, lb;  // lengths at a and b
  };
  for (const Case c :
       {Case{1.01, 1.02}, Case{0.98, 1.02}, Case{1.02, 0.97}, Case{0.95, 0.97}, Case{1.001, 1.001}}) {
    for (bool tension_only : {true, false}) {
      const std::string what =
          "l " + std::to_string(c.la) + " -> " + std::to_string(c.lb) + (tension_only ? " cable" : " bar");
      const Vec3 dir_a = Vec3(1, 0.2, -0.3).normalized(), dir_b = Vec3(0.9, 0.35, -0.2).normalized();
      const Vec3 x1a(0.1, 0.2, 0.3), x1b(0.12, 0.18, 0.33);
      const Vec3 x2a = x1a + c.la * dir_a, x2b = x1b + c.lb * dir_b;
      CableVec R, Ra, Rb;
      CableMat K;
      const double dPi = cable_discrete_gradient(x1a, x2a, x1b, x2b, EA, L0, R, &K, tension_only);
      const double Pa = cable_internal(x1a, x2a, EA, L0, Ra, nullptr, tension_only).energy;
      const double Pb = cable_internal(x1b, x2b, EA, L0, Rb, nullptr, tension_only).energy;
      CableVec dx;
      dx << x1b - x1a, x2b - x2a;
      EXPECT_NEAR(dPi, Pb - Pa, 1e-12 * std::max(Pa, Pb) + 1e-300) << what;
      EXPECT_NEAR(R.dot(dx), Pb - Pa, 1e-10 * std::max({Pa, Pb, 1e-12})) << what;
      // Where the cable switches between slack and taut, the trapezoidal force misses it.
      const bool switches = tension_only && (c.la < L0) != (c.lb < L0);
      if (switches) {
        EXPECT_GT(std::abs(0.5 * (Ra + Rb).dot(dx) - (Pb - Pa)), 1e-3 * std::max(Pa, Pb)) << what;
      }
      // Momentum: equal and opposite, along the mean chord.
      const Vec3 f = R.tail<3>();
      EXPECT_LT((R.head<3>() + f).norm(), 1e-14 * (f.norm() + 1));
      const Vec3 dm = 0.5 * ((x2a - x1a) + (x2b - x1b));
      EXPECT_LT(dm.cross(f).norm(), 1e-12 * (f.norm() * dm.norm() + 1e-300)) << what;
      // ∂R/∂x_b by central differences, every entry.
      CableMat Kfd;
      for (int j = 0; j < 6; ++j) {
        const double h = 1e-7;
        Vec3 p1 = x1b, p2 = x2b, m1 = x1b, m2 = x2b;
        (j < 3 ? p1 : p2)[j % 3] += h;
        (j < 3 ? m1 : m2)[j % 3] -= h;
        CableVec Rp, Rm;
        cable_discrete_gradient(x1a, x2a, p1, p2, EA, L0, Rp, nullptr, tension_only);
        cable_discrete_gradient(x1a, x2a, m1, m2, EA, L0, Rm, nullptr, tension_only);
        Kfd.col(j) = (Rp - Rm) / (2 * h);
      }
      const double kscale = Kfd.cwiseAbs().maxCoeff() + 1e-300;
      if (Kfd.cwiseAbs().maxCoeff() > 0 || K.cwiseAbs().maxCoeff() > 0) {
        EXPECT_LT((K - Kfd).cwiseAbs().maxCoeff(), 1e-5 * kscale) << what << "\nK =\n"
                                                                  << K << "\nFD =\n"
                                                                  << Kfd;
      }
    }
  }
  // As b → a the discrete gradient is the internal force at a.
  const Vec3 x1(0, 0, 0), x2(1.02, 0.1, 0);
  CableVec R, Ra;
  cable_internal(x1, x2, EA, L0, Ra, nullptr);
  cable_discrete_gradient(x1, x2, x1, x2, EA, L0, R, nullptr);
  EXPECT_LT((R - Ra).cwiseAbs().maxCoeff(), 1e-12 * Ra.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace para
