#include "para/fe/material.hpp"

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
    : E_(E), nu_(nu), h_(h) {
  const std::string w(where);
  if (!std::isfinite(E) || E <= 0)
    throw InputError(w + ": Young's modulus E must be > 0 (got " + fmt(E) + ")");
  if (!std::isfinite(nu) || nu <= -1.0 || nu >= 0.5)
    throw InputError(w + ": Poisson's ratio nu must lie in (-1, 0.5) (got " + fmt(nu) + ")");
  if (!std::isfinite(h) || h <= 0) throw InputError(w + ": thickness h must be > 0 (got " + fmt(h) + ")");
}

Mat3 StVenantKirchhoff::tangent(const Mat2& Ac) const {
  // C^{αβλμ} in Voigt pairs I=(αβ) ∈ {11, 22, 12}; strains carry 2γ12, so D_IJ = C^{I J}.
  const double lam = h_ * E_ * nu_ / (1.0 - nu_ * nu_);
  const double mu = h_ * E_ / (2.0 * (1.0 + nu_));
  const int ia[3] = {0, 1, 0}, ib[3] = {0, 1, 1};
  Mat3 D;
  for (int I = 0; I < 3; ++I)
    for (int J = 0; J < 3; ++J) {
      const int a = ia[I], b = ib[I], l = ia[J], m = ib[J];
      D(I, J) = lam * Ac(a, b) * Ac(l, m) + mu * (Ac(a, l) * Ac(b, m) + Ac(a, m) * Ac(b, l));
    }
  return D;
}

double StVenantKirchhoff::evaluate(const Mat2& Ac, const Vec3& e, Vec3& n, Mat3& D) const {
  D = tangent(Ac);
  n = D * e;
  return 0.5 * n.dot(e);
}

}  // namespace para
