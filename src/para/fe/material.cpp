#include "para/fe/material.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "para/status.hpp"

namespace para {

namespace {
std::string fmt(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}
}  // namespace

StVenantKirchhoff::StVenantKirchhoff(double E, double nu, double h, std::string_view where)
    : E_(E), nu_(nu), h_(h), lambda_h_(h * E * nu / (1.0 - nu * nu)), mu_h_(h * E / (2.0 * (1.0 + nu))) {
  const std::string w(where);
  if (!std::isfinite(E) || E <= 0)
    throw InputError(w + ": Young's modulus E must be > 0 (got " + fmt(E) + ")");
  if (!std::isfinite(nu) || nu <= -1.0 || nu >= 0.5)
    throw InputError(w + ": Poisson's ratio nu must lie in (-1, 0.5) (got " + fmt(nu) + ")");
  if (!std::isfinite(h) || h <= 0) throw InputError(w + ": thickness h must be > 0 (got " + fmt(h) + ")");
}

void StVenantKirchhoff::fill_tangent(const Mat2& Ac, Mat3& D) const {
  // C^{αβλμ} in Voigt pairs I = (αβ) ∈ {11, 22, 12}; strains carry 2γ12, so D_IJ = C^{I J}. With
  // a = A^11, b = A^12, c = A^22 its six distinct entries are
  //   D11 = (λ+2μ) a², D22 = (λ+2μ) c², D13 = (λ+2μ) ab, D23 = (λ+2μ) bc,
  //   D12 = λ ac + 2μ b², D33 = λ b² + μ (ac + b²)   (λ, μ: the thickness-integrated moduli).
  const double a = Ac(0, 0), b = Ac(0, 1), c = Ac(1, 1);
  const double l2m = lambda_h_ + 2 * mu_h_, b2 = b * b, ac = a * c;
  D(0, 0) = l2m * (a * a);
  D(1, 1) = l2m * (c * c);
  D(0, 2) = D(2, 0) = l2m * (a * b);
  D(1, 2) = D(2, 1) = l2m * (b * c);
  D(0, 1) = D(1, 0) = lambda_h_ * ac + 2 * mu_h_ * b2;
  D(2, 2) = lambda_h_ * b2 + mu_h_ * (ac + b2);
}

double StVenantKirchhoff::evaluate(const Mat2& Ac, const Vec3& e, Vec3& n, Mat3& D) const {
  fill_tangent(Ac, D);
  n.noalias() = D * e;
  return 0.5 * n.dot(e);
}

double StVenantKirchhoff::stress(const Mat2& Ac, const Vec3& e, Vec3& n) const {
  Mat3 D;  // the law's n is D e (D: 20 operations, D e: 15, fewer than n formed without D)
  return StVenantKirchhoff::evaluate(Ac, e, n, D);
}

void principal_green_strains(const Mat2& Ac, const Vec3& e, double& E1, double& E2) {
  // Mixed components γ^α_β = A^αλ γ_λβ; r = ½(E1 − E2) = √(¼(Γ11 − Γ22)² + Γ12 Γ21), which has
  // no cancellation between ¼ I1² and I2 when the two strains are close.
  const double g11 = e[0], g22 = e[1], g12 = 0.5 * e[2];
  const double m11 = Ac(0, 0) * g11 + Ac(0, 1) * g12, m12 = Ac(0, 0) * g12 + Ac(0, 1) * g22;
  const double m21 = Ac(1, 0) * g11 + Ac(1, 1) * g12, m22 = Ac(1, 0) * g12 + Ac(1, 1) * g22;
  const double half_diff = 0.5 * (m11 - m22);
  const double r = std::sqrt(std::max(0.0, half_diff * half_diff + m12 * m21));
  const double mean = 0.5 * (m11 + m22);
  E1 = mean + r;
  E2 = mean - r;
}

TensionFieldMembrane::TensionFieldMembrane(double E, double nu, double h, double rho, std::string_view where)
    : svk_(E, nu, h, where), rho_(rho) {
  if (!std::isfinite(rho) || rho < 0 || rho >= 1)
    throw InputError(std::string(where) + ": residual stiffness must lie in [0, 1) (got " + fmt(rho) + ")");
}

TensionFieldMembrane::State TensionFieldMembrane::state(const Mat2& Ac, const Vec3& e) const {
  double E1, E2;
  principal_green_strains(Ac, e, E1, E2);
  if (E1 <= 0) return State::slack;
  if (E2 + svk_.poisson_ratio() * E1 > 0) return State::taut;
  return State::wrinkled;
}

double TensionFieldMembrane::evaluate(const Mat2& Ac, const Vec3& e, Vec3& n, Mat3& D) const {
  return respond(Ac, e, n, &D);
}

double TensionFieldMembrane::stress(const Mat2& Ac, const Vec3& e, Vec3& n) const {
  return respond(Ac, e, n, nullptr);
}

double TensionFieldMembrane::respond(const Mat2& Ac, const Vec3& e, Vec3& n, Mat3* D) const {
  double E1, E2;
  principal_green_strains(Ac, e, E1, E2);
  const double nu = svk_.poisson_ratio();
  if (E1 > 0 && E2 + nu * E1 > 0) return D ? svk_.evaluate(Ac, e, n, *D) : svk_.stress(Ac, e, n);  // taut
  double W = 0;
  if (E1 > 0) {
    // Wrinkled: W = ½ hE E1², E1 = ½ I1 + r, r² = ¼ I1² − I2 (Voigt e = [γ11, γ22, 2γ12]):
    //   ∂I1/∂e = a = [A^11, A^22, A^12],  I2 = det(A^αβ) (γ11 γ22 − γ12²),
    //   ∂(r²)/∂e = q = ½ I1 a − det(A^αβ) [γ22, γ11, −γ12],  ∂E1/∂e = ½ a + q/(2r),
    //   ∂²E1/∂e² = (½ a aᵀ − det(A^αβ) H)/(2r) − q qᵀ/(4r³),  H = ∂²(γ11γ22 − γ12²)/∂e².
    const double hE = svk_.youngs_modulus() * svk_.thickness();
    const double r = 0.5 * (E1 - E2), I1 = E1 + E2, detA = Ac.determinant();
    const Vec3 a(Ac(0, 0), Ac(1, 1), Ac(0, 1));
    const Vec3 q = 0.5 * I1 * a - detA * Vec3(e[1], e[0], -0.5 * e[2]);
    const Vec3 dE1 = 0.5 * a + q / (2 * r);
    W = 0.5 * hE * E1 * E1;
    n = hE * E1 * dE1;
    if (D) {
      Mat3 H;
      H << 0, 1, 0, 1, 0, 0, 0, 0, -0.5;
      const Mat3 d2E1 = (0.5 * a * a.transpose() - detA * H) / (2 * r) - q * q.transpose() / (4 * r * r * r);
      *D = hE * (dE1 * dE1.transpose() + E1 * d2E1);
    }
  } else {
    n.setZero();
    if (D) D->setZero();
  }
  if (rho_ > 0) {
    // W_ρ = (1 − ρ) W + ρ W_SVK and its derivatives.
    Vec3 n_svk;
    Mat3 D_svk;
    const double W_svk = D ? svk_.evaluate(Ac, e, n_svk, D_svk) : svk_.stress(Ac, e, n_svk);
    W = (1 - rho_) * W + rho_ * W_svk;
    n = (1 - rho_) * n + rho_ * n_svk;
    if (D) *D = (1 - rho_) * *D + rho_ * D_svk;
  }
  return W;
}

const std::vector<std::string_view>& membrane_law_names() {
  static const std::vector<std::string_view> names{"svk", "tension_field"};
  return names;
}

std::shared_ptr<const MembraneMaterial> make_membrane_law(std::string_view law, double E, double nu, double h,
                                                          double residual_stiffness, std::string_view where) {
  if (law == "svk") {
    if (residual_stiffness != 0)
      throw InputError(std::string(where) +
                       ": a residual stiffness applies to the tension_field law only (got " +
                       fmt(residual_stiffness) + " with svk)");
    return std::make_shared<StVenantKirchhoff>(E, nu, h, where);
  }
  if (law == "tension_field")
    return std::make_shared<TensionFieldMembrane>(E, nu, h, residual_stiffness, where);
  throw InputError(std::string(where) + ": unknown membrane law '" + std::string(law) +
                   "' (expected svk or tension_field)");
}

}  // namespace para
