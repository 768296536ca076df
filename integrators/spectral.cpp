#include "spectral.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "para/params.hpp"
#include "register.hpp"

namespace para::spectral {

LinearModel sdof(double omega, double xi) {
  MatX M(1, 1), C(1, 1), K(1, 1);
  M << 1.0;
  C << 2 * xi * omega;
  K << omega * omega;
  return LinearModel(M, C, K);
}

Eigen::Matrix3d measured_amplification(Integrator& integ, const Model& model, double h) {
  State s;
  s.u = Vec::Ones(1);
  s.v = Vec::Zero(1);
  s.a = Vec::Zero(1);
  if (integ.init(model, s) != Status::Ok)
    throw MeasurementError(std::string(integ.name()) + ": init failed: " + integ.init_note());
  Eigen::Matrix3d A;
  for (int j = 0; j < 3; ++j) {
    s.t = 0;
    s.u[0] = j == 0 ? 1.0 : 0.0;
    s.v[0] = j == 1 ? 1.0 / h : 0.0;
    s.a[0] = j == 2 ? 1.0 / (h * h) : 0.0;
    const StepResult r = integ.step(s, h);
    if (r.status != Status::Ok)
      throw MeasurementError(std::string(integ.name()) + ": step of h = " + format_param(h) +
                             " from unit state " + std::to_string(j) + " returned " +
                             std::string(to_string(r.status)) + ": " + r.note);
    A(0, j) = s.u[0];
    A(1, j) = h * s.v[0];
    A(2, j) = h * h * s.a[0];
  }
  return A;
}

std::vector<cd> eigenvalues(const Eigen::Matrix3d& A) {
  Eigen::EigenSolver<Eigen::Matrix3d> es(A, false);
  std::vector<cd> ev(3);
  for (int i = 0; i < 3; ++i) ev[i] = es.eigenvalues()[i];
  return ev;
}

Eigen::Vector3d invariants(const Eigen::Matrix3d& A) {
  const double minors = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0) + A(0, 0) * A(2, 2) - A(0, 2) * A(2, 0) +
                        A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1);
  return {A.trace(), minors, A.determinant()};
}

std::vector<cd> Poly::roots() const {
  Eigen::Matrix3d comp;
  comp << -c2 / c3, -c1 / c3, -c0 / c3, 1, 0, 0, 0, 1, 0;
  return eigenvalues(comp);
}

Poly gen_alpha_poly(double O, double xi, double am, double af, double g, double b) {
  const double O2 = O * O;
  const double c3 = 2 * (O2 * af * b - O2 * b + 2 * O * af * g * xi - 2 * O * g * xi + am - 1);
  const double c2 = -6 * O2 * af * b + 2 * O2 * af * g + O2 * af + 4 * O2 * b - 2 * O2 * g - O2 -
                    12 * O * af * g * xi + 4 * O * af * xi + 8 * O * g * xi - 4 * O * xi - 6 * am + 4;
  const double c1 = 6 * O2 * af * b - 4 * O2 * af * g - 2 * O2 * b + 2 * O2 * g - O2 + 12 * O * af * g * xi -
                    8 * O * af * xi - 4 * O * g * xi + 4 * O * xi + 6 * am - 2;
  const double c0 =
      -2 * O2 * af * b + 2 * O2 * af * g - O2 * af - 4 * O * af * g * xi + 4 * O * af * xi - 2 * am;
  return {c3, c2, c1, c0};
}

Poly gen_alpha_poly_infinity(double af, double g, double b) {
  return {2 * (af * b - b), -6 * af * b + 2 * af * g + af + 4 * b - 2 * g - 1,
          6 * af * b - 4 * af * g - 2 * b + 2 * g - 1, -2 * af * b + 2 * af * g - af};
}

Poly central_difference_poly(double O, double xi) {
  return {1.0, O * O + 2 * xi * O - 2, 1 - 2 * xi * O, 0.0};
}

Props props(const std::vector<cd>& ev, double O) {
  Props p;
  p.xi_bar = p.pe = std::nan("");
  const cd* best = nullptr;
  for (const cd& l : ev) {
    p.rho = std::max(p.rho, std::abs(l));
    if (l.imag() > 1e-14 && (!best || std::abs(l) > std::abs(*best))) best = &l;
  }
  if (best) {
    const double theta = std::arg(*best);
    p.xi_bar = -std::log(std::abs(*best)) / theta;
    p.pe = O / theta - 1;
  }
  return p;
}

Poly ClosedForm::poly(double O, double xi) const {
  if (family == Family::CentralDifference) return central_difference_poly(O, xi);
  return gen_alpha_poly(O, xi, alpha_m, alpha_f, gamma, beta);
}

namespace {

/// describe()[key] as a number; std::logic_error if missing or not one.
double described_number(const ParamSet& d, const std::string& key) {
  const auto it = d.find(key);
  if (it == d.end()) throw std::logic_error("closed_form: describe() has no '" + key + "'");
  const std::string& text = it->second;
  double x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(x))
    throw std::logic_error("closed_form: describe()['" + key + "'] = '" + text + "' is not a number");
  return x;
}

}  // namespace

std::optional<ClosedForm> closed_form(const ParamSet& description) {
  const auto it = description.find("integrator");
  if (it == description.end()) return std::nullopt;
  const std::string& name = it->second;
  ClosedForm f;
  if (name == "central_difference") {
    f.family = ClosedForm::Family::CentralDifference;
    return f;
  }
  if (name != "newmark" && name != "generalized_alpha" && name != "hht") return std::nullopt;
  f.family = ClosedForm::Family::GeneralizedAlpha;
  f.gamma = described_number(description, "gamma");
  f.beta = described_number(description, "beta");
  if (name != "newmark") {
    f.alpha_m = described_number(description, "alpha_m");
    f.alpha_f = described_number(description, "alpha_f");
  }
  return f;
}

ParamSet measurement_params(const std::string& name, const ParamSet& given) {
  const std::vector<ParamSpec>& specs = integrators().specs(name);
  ParamSet p = given;
  const int policy = find_spec(specs, "dt_policy");
  if (policy < 0) return p;
  for (const auto& [key, value] : given)
    if (find_spec(specs, key) == policy) return p;
  p["dt_policy"] = "free";
  return p;
}

Spectrum measure_spectrum(const std::string& name, const ParamSet& given, double xi,
                          const std::vector<double>& omegas) {
  if (!std::isfinite(xi) || xi < 0)
    throw InputError("xi = " + format_param(xi) + ": expected a finite damping ratio >= 0");
  for (double O : omegas)
    if (!std::isfinite(O) || O <= 0)
      throw InputError("omega_h = " + format_param(O) + ": expected a finite Omega = omega*h > 0");
  Spectrum out;
  out.integrator = integrators().canonical(name);
  out.xi = xi;
  const ParamSet params = measurement_params(name, given);
  const LinearModel model = sdof(1.0, xi);
  std::optional<ClosedForm> form;
  auto point = [&](double O) {
    auto integ = integrators().make(name, params);
    Point pt;
    pt.omega_h = O;
    pt.measured = props(eigenvalues(measured_amplification(*integ, model, O)), O);
    if (out.description.empty()) {
      out.description = integ->describe();
      form = closed_form(out.description);
    }
    if (form) pt.closed_form = props(form->poly(O, xi).roots(), O);
    return pt;
  };
  for (double O : omegas) out.rows.push_back(point(O));
  out.rho_inf = point(kOmegaInfinity);
  return out;
}

}  // namespace para::spectral
