#include "verification.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_ellint.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "membrane_law.hpp"
#include "para/fe/structural_model.hpp"
#include "para/linear_model.hpp"

namespace para {

namespace closed_form {

double pendulum_period(double L, double g, double theta0) {
  return 4.0 * std::sqrt(L / g) * gsl_sf_ellint_Kcomp(std::sin(0.5 * theta0), GSL_PREC_DOUBLE);
}

Catenary elastic_catenary(double span, double L0, double w, double EA) {
  if (!(L0 > span)) throw InputError("elastic catenary: cut length must exceed the span");
  // f(H) = H L0/EA + (2H/w) asinh(w L0/(2H)) − span is increasing in H; bracket and bisect (Brent).
  struct P {
    double span, L0, w, EA;
  } p{span, L0, w, EA};
  gsl_function F;
  F.function = [](double H, void* v) {
    const P& q = *static_cast<P*>(v);
    return H * q.L0 / q.EA + (2 * H / q.w) * std::asinh(q.w * q.L0 / (2 * H)) - q.span;
  };
  F.params = &p;
  double lo = 1e-12 * w * L0, hi = w * L0;
  while (F.function(hi, &p) < 0) hi *= 2;
  gsl_root_fsolver* s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(s, &F, lo, hi);
  double H = hi;
  for (int it = 0; it < 200; ++it) {
    gsl_root_fsolver_iterate(s);
    H = gsl_root_fsolver_root(s);
    lo = gsl_root_fsolver_x_lower(s), hi = gsl_root_fsolver_x_upper(s);
    if (gsl_root_test_interval(lo, hi, 0, 1e-15) == GSL_SUCCESS) break;
  }
  gsl_root_fsolver_free(s);
  const double r = w * L0 / (2 * H);
  return {H, (H / w) * (std::sqrt(1 + r * r) - 1) + w * L0 * L0 / (8 * EA)};
}

Hencky hencky_membrane(double radius, double thickness, double E, double nu, double pressure) {
  // Föppl membrane, axisymmetric: with ρ = r/a and σ_r = S s(ρ), S = (E q² a²/h²)^{1/3},
  //   s'' + 3 s'/ρ = −1/(8 s²),   (1 − ν) s(1) + s'(1) = 0   (u_r(a) = 0),
  //   dw/dρ = −(a/2) (q a/(E h))^{1/3} ρ / s(ρ).
  // Hencky's series s = Σ b_n ρ^{2n}: b_n = −c_{n−1} / (32 n (n + 1)) with 1/s² = Σ c_k ρ^{2k};
  // b_0 is the root of the boundary condition. 1/s² by series division (s² = Σ d_k ρ^{2k}).
  constexpr int kTerms = 60;
  auto series = [](double b0, std::vector<double>& b) {
    b.assign(kTerms, 0.0);
    b[0] = b0;
    std::vector<double> d(kTerms, 0.0), c(kTerms, 0.0);  // s², 1/s²
    for (int n = 1; n < kTerms; ++n) {
      // c_{n−1} needs d_0..d_{n−1}, which need b_0..b_{n−1}.
      const int k = n - 1;
      d[k] = 0;
      for (int i = 0; i <= k; ++i) d[k] += b[i] * b[k - i];
      c[k] = (k == 0 ? 1.0 : 0.0);
      for (int i = 1; i <= k; ++i) c[k] -= d[i] * c[k - i];
      c[k] /= d[0];
      b[n] = -c[k] / (32.0 * n * (n + 1));
    }
  };
  auto boundary = [&](double b0) {
    std::vector<double> b;
    series(b0, b);
    double s1 = 0, ds1 = 0;
    for (int n = 0; n < kTerms; ++n) s1 += b[n], ds1 += 2 * n * b[n];
    return (1 - nu) * s1 + ds1;
  };
  // The boundary function increases with b0; bracket and bisect.
  double lo = 0.05, hi = 5.0;
  if (!(boundary(lo) < 0 && boundary(hi) > 0)) throw std::logic_error("Hencky series: no root bracketed");
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (boundary(mid) < 0 ? lo : hi) = mid;
  }
  std::vector<double> b;
  series(0.5 * (lo + hi), b);
  // w0 = (a/2) (qa/Eh)^{1/3} ∫₀¹ ρ / s(ρ) dρ, by composite Simpson on 2000 panels.
  auto s_of = [&](double rho) {
    double v = 0, p = 1;
    for (int n = 0; n < kTerms; ++n, p *= rho * rho) v += b[n] * p;
    return v;
  };
  const int N = 2000;
  double integral = 0;
  for (int i = 0; i <= N; ++i) {
    const double rho = static_cast<double>(i) / N;
    const double w = (i == 0 || i == N) ? 1 : (i % 2 ? 4 : 2);
    integral += w * rho / s_of(rho);
  }
  integral /= 3.0 * N;
  const double load = std::cbrt(pressure * radius / (E * thickness));
  Hencky out;
  out.b0 = b[0];
  out.centre_deflection = 0.5 * radius * load * integral;
  out.centre_stress = b[0] * std::cbrt(E * pressure * pressure * radius * radius / (thickness * thickness));
  return out;
}

}  // namespace closed_form

namespace {

constexpr double kG = 9.81;

/// Cut length L0 of a cable of current length l carrying the true tension T:
/// T = EA ε l/L0 with ε = (l² − L0²)/(2 L0²), by Newton from L0 = l (T ≥ 0).
double cut_length_for_tension(double l, double EA, double T) {
  double L0 = l;
  for (int it = 0; it < 100; ++it) {
    const double f = EA * (l * l - L0 * L0) / (2 * L0 * L0) * l / L0 - T;
    const double df = EA * l * (-1.5 * l * l / (L0 * L0 * L0 * L0) + 0.5 / (L0 * L0));
    const double step = f / df;
    L0 -= step;
    if (std::abs(step) < 1e-15 * l) break;
  }
  return L0;
}

/// The undeformed reference state at rest.
State at_rest(const Model& m) {
  State s;
  s.u = Vec::Zero(m.n_dofs());
  s.v = Vec::Zero(m.n_dofs());
  return s;
}

/// One scalar signal y(t) of a verification problem (a DOF's displacement and velocity) recorded
/// at every output, and the QoIs measured from it: its final value, or its period (mean spacing
/// of the upward zero crossings of y − y_rest, by cubic Hermite interpolation, para/qoi.hpp) or
/// frequency (1/period). Each QoI carries the problem's known answer.
class SignalTracker final : public QoiTracker {
 public:
  enum class Measure { Final, Period, Frequency };
  struct Quantity {
    std::string name;
    Measure measure;
    double known;
    std::string unit, definition;
    double scale = 1, offset = 0;  ///< Final: the QoI is scale · (u + offset)
  };
  /// `dof` is the free DOF whose u (and v) is y; `rest` the value of y the oscillation is about.
  SignalTracker(int dof, double rest, std::vector<Quantity> quantities)
      : dof_(dof), rest_(rest), quantities_(std::move(quantities)) {}
  void sample(const State& s) override {
    t_.push_back(s.t);
    y_.push_back(s.u[dof_] - rest_);
    dy_.push_back(s.v[dof_]);
  }
  std::vector<QoiValue> values() const override {
    std::vector<QoiValue> out;
    for (const Quantity& q : quantities_) {
      QoiValue v{q.name, std::numeric_limits<double>::quiet_NaN(), q.unit, q.definition, q.known};
      if (q.measure == Measure::Final) {
        if (!y_.empty()) v.value = q.scale * (y_.back() + rest_ + q.offset);
      } else {
        const double period = mean_period(zero_crossings(t_, y_, dy_, true));
        v.value = q.measure == Measure::Period ? period : 1 / period;
      }
      out.push_back(std::move(v));
    }
    return out;
  }

 private:
  int dof_;
  double rest_;
  std::vector<Quantity> quantities_;
  std::vector<double> t_, y_, dy_;
};

/// The free DOF of component `c` of `node` (throws if it is fixed: a problem's own error).
int free_dof(const Model& model, int node, int c) {
  const int d = dynamic_cast<const StructuralModel&>(model).dofs().dof(node, c);
  if (d < 0) throw std::logic_error("verification QoI on a fixed DOF");
  return d;
}

/// Common base: keeps the resolved parameters for describe().
class VerificationProblem : public Problem {
 public:
  VerificationProblem(std::string name, const ResolvedParams& p)
      : name_(std::move(name)), params_(p.as_param_set()) {}
  std::string_view name() const override { return name_; }
  ParamSet describe() const override {
    ParamSet d = params_;
    d["problem"] = name_;
    return d;
  }

 protected:
  std::string name_;
  ParamSet params_;
};

// --- sdof ------------------------------------------------------------------------------------
class Sdof final : public VerificationProblem {
 public:
  explicit Sdof(const ResolvedParams& p)
      : VerificationProblem("sdof", p),
        m_(p.real("mass")),
        k_(p.real("stiffness")),
        xi_(p.real("damping_ratio")),
        u0_(p.real("u0")),
        v0_(p.real("v0")),
        periods_(p.real("periods")),
        steps_(p.integer("steps_per_period")) {}
  std::unique_ptr<Model> make_model() const override {
    MatX M(1, 1), C(1, 1), K(1, 1);
    M << m_;
    K << k_;
    C << 2 * xi_ * std::sqrt(k_ * m_);
    return std::make_unique<LinearModel>(M, C, K);
  }
  State initial_state(const Model&) const override {
    State s;
    s.u = Vec::Constant(1, u0_);
    s.v = Vec::Constant(1, v0_);
    return s;
  }
  double period() const { return 2 * std::numbers::pi / (omega() * std::sqrt(1 - xi_ * xi_)); }
  double omega() const { return std::sqrt(k_ / m_); }
  TimeSpan time_span() const override {
    return {0.0, periods_ * period(), period() / steps_, period() / steps_, {}};
  }
  std::vector<Probe> probes() const override { return {}; }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model&) const override {
    using Q = SignalTracker::Quantity;
    return std::make_unique<SignalTracker>(
        0, 0.0,
        std::vector<Q>{{"u_end", SignalTracker::Measure::Final, references()[1].value, "m",
                        "displacement at t_end; known: the exact free response"},
                       {"period", SignalTracker::Measure::Period, period(), "s",
                        "mean spacing of upward zero crossings of u; known: 2 pi/(omega sqrt(1 - xi^2))"}});
  }
  std::vector<Reference> references() const override {
    // Free response u(t) = e^{−ξωt}(u0 cos ω_d t + (v0 + ξω u0)/ω_d sin ω_d t).
    const double w = omega(), wd = w * std::sqrt(1 - xi_ * xi_), t = time_span().t_end;
    const double u =
        std::exp(-xi_ * w * t) * (u0_ * std::cos(wd * t) + (v0_ + xi_ * w * u0_) / wd * std::sin(wd * t));
    return {{"period", period(), 1e-3, "s", "2π/(ω√(1−ξ²)), ω = √(k/m)"},
            {"u(t_end)", u, 0.0, "m", "exact free response (compare against the amplitude)"}};
  }

 private:
  double m_, k_, xi_, u0_, v0_, periods_;
  int steps_;
};

// --- terminal velocity -----------------------------------------------------------------------
/// −v_z of the payload at the last output, against the terminal velocity.
class DescentSpeed final : public QoiTracker {
 public:
  DescentSpeed(int dof, double known) : dof_(dof), known_(known) {}
  void sample(const State& s) override { v_ = -s.v[dof_]; }
  std::vector<QoiValue> values() const override {
    return {
        {"descent_speed", v_, "m/s", "-v_z of the payload at t_end; known: sqrt(2mg/(rho C_D S))", known_}};
  }

 private:
  int dof_;
  double known_;
  double v_ = std::numeric_limits<double>::quiet_NaN();
};

class TerminalVelocity final : public VerificationProblem {
 public:
  explicit TerminalVelocity(const ResolvedParams& p)
      : VerificationProblem("terminal_velocity", p),
        m_(p.real("mass")),
        cds_(p.real("drag_area")),
        rho_(p.real("air_density")) {}
  double terminal_velocity() const { return std::sqrt(2 * m_ * kG / (rho_ * cds_)); }
  std::unique_ptr<Model> make_model() const override {
    Scene s;
    s.nodes = {Vec3::Zero()};
    s.point_masses = {{0, m_, cds_}};
    s.gravity = Vec3(0, 0, -kG);
    s.air.density = rho_;
    return std::make_unique<StructuralModel>(std::move(s));
  }
  State initial_state(const Model& m) const override { return at_rest(m); }
  TimeSpan time_span() const override {
    // v(t) = v_t tanh(g t / v_t): after 8 time constants v_t/g it is within 2e-7 of v_t.
    const double tau = terminal_velocity() / kG;
    return {0.0, 8 * tau, tau / 100, tau / 10, {}};
  }
  std::vector<Probe> probes() const override { return {{"payload", 0}}; }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    // The descent speed is −v_z: the tracker's Final measure of the velocity needs y = v, so it
    // samples the displacement's DOF and reports the speed through the velocity below.
    return std::make_unique<DescentSpeed>(free_dof(model, 0, 2), terminal_velocity());
  }
  std::vector<Reference> references() const override {
    return {{"payload vertical velocity at t_end", -terminal_velocity(), 1e-3, "m/s", "−√(2mg/(ρ C_D S))"}};
  }

 private:
  double m_, cds_, rho_;
};

// --- taut string ------------------------------------------------------------------------------
class TautString final : public VerificationProblem {
 public:
  explicit TautString(const ResolvedParams& p)
      : VerificationProblem("taut_string", p),
        L_(p.real("length")),
        T_(p.real("tension")),
        mu_(p.real("linear_density")),
        EA_(p.real("axial_stiffness")),
        n_(p.integer("segments")),
        mode_(p.integer("mode")),
        amp_(p.real("amplitude")) {
    if (!(T_ < 0.1 * EA_))
      throw InputError("problem 'taut_string': tension must be below 0.1 EA (got T = " + format_param(T_) +
                       " N, EA = " + format_param(EA_) + " N)");
  }
  double segment_cut_length() const { return cut_length_for_tension(L_ / n_, EA_, T_); }
  double frequency(int k) const { return k / (2 * L_) * std::sqrt(T_ / mu_); }
  std::unique_ptr<Model> make_model() const override {
    Scene s;
    const double L0 = segment_cut_length();
    for (int i = 0; i <= n_; ++i) s.nodes.emplace_back(L_ * i / n_, 0.0, 0.0);
    // Linear density per unstretched length so that the total mass is μ L.
    s.cable_properties.push_back({"string", EA_, mu_ * (L_ / n_) / L0, 0.0, 0.0});
    for (int i = 0; i < n_; ++i) s.cables.push_back({{i, i + 1}, 0, L0, -1});
    s.fixed.assign(n_ + 1, {false, false, false});
    s.fixed.front() = s.fixed.back() = {true, true, true};
    return std::make_unique<StructuralModel>(std::move(s));
  }
  State initial_state(const Model& model) const override {
    const auto& m = dynamic_cast<const StructuralModel&>(model);
    Eigen::Matrix3Xd D = Eigen::Matrix3Xd::Zero(3, m.n_nodes());
    for (int i = 0; i <= n_; ++i) D(1, i) = amp_ * L_ * std::sin(mode_ * std::numbers::pi * i / n_);
    State s;
    m.dofs().gather(D, s.u);
    s.v = Vec::Zero(m.n_dofs());
    return s;
  }
  TimeSpan time_span() const override {
    const double T1 = 1 / frequency(mode_);
    return {0.0, 5 * T1, T1 / 200, T1 / 100, {}};
  }
  std::vector<Probe> probes() const override { return {{"midspan", n_ / 2}, {"quarter", n_ / 4}}; }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    return std::make_unique<SignalTracker>(
        free_dof(model, n_ / 2, 1), 0.0,
        std::vector<SignalTracker::Quantity>{
            {"frequency", SignalTracker::Measure::Frequency, frequency(mode_), "Hz",
             "1/(mean spacing of upward zero crossings of the midspan's y); known: n/(2L) sqrt(T/mu)"}});
  }
  std::vector<Reference> references() const override {
    return {{"frequency of mode " + std::to_string(mode_), frequency(mode_), 5e-3, "Hz", "n/(2L) √(T/μ)"}};
  }

 private:
  double L_, T_, mu_, EA_;
  int n_, mode_;
  double amp_;
};

// --- pendulum ---------------------------------------------------------------------------------
class Pendulum final : public VerificationProblem {
 public:
  explicit Pendulum(const ResolvedParams& p)
      : VerificationProblem("pendulum", p),
        L_(p.real("length")),
        m_(p.real("mass")),
        EA_(p.real("axial_stiffness")),
        theta_(p.real("angle") * std::numbers::pi / 180) {}
  double period() const { return closed_form::pendulum_period(L_, kG, theta_); }
  std::unique_ptr<Model> make_model() const override {
    Scene s;
    s.nodes = {Vec3::Zero(), Vec3(L_ * std::sin(theta_), 0, -L_ * std::cos(theta_))};
    s.fixed = {{true, true, true}, {false, false, false}};
    s.cable_properties.push_back({"rod", EA_, 0.0, 0.0, 0.0});
    // Cut so that at release the cable already carries m g cos θ₀, the tension of the rigid
    // pendulum at rest there: no radial jolt at the start.
    s.cables.push_back({{0, 1}, 0, cut_length_for_tension(L_, EA_, m_ * kG * std::cos(theta_)), -1});
    s.point_masses.push_back({1, m_, 0.0});
    s.gravity = Vec3(0, 0, -kG);
    return std::make_unique<StructuralModel>(std::move(s));
  }
  State initial_state(const Model& m) const override { return at_rest(m); }
  TimeSpan time_span() const override { return {0.0, 3 * period(), period() / 400, period() / 100, {}}; }
  std::vector<Probe> probes() const override { return {{"bob", 1}}; }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    // The bob's x about the pivot's vertical: it starts at L sin θ₀, so y = u_x + L sin θ₀.
    return std::make_unique<SignalTracker>(
        free_dof(model, 1, 0), -L_ * std::sin(theta_),
        std::vector<SignalTracker::Quantity>{
            {"period", SignalTracker::Measure::Period, period(), "s",
             "mean spacing of upward crossings of the bob through the pivot's vertical; known: 4 sqrt(L/g) "
             "K(sin(theta0/2))"}});
  }
  std::vector<Reference> references() const override {
    // The cable stretches by at most ~3mg/EA; with the default EA (1e6 N) its effect on T is
    // about 2e-5, far below the tolerance. The default release is 60°, where the cable stays
    // taut: released from 90° its tension vanishes at every turning point, and the trapezoidal
    // rule gains energy at each crossing of the slack/taut kink (docs/integrators.md §1.8, §4.2;
    // seen here: the swing energy doubles within three periods at T/400).
    return {{"period", period(), 1e-3, "s", "4 √(L/g) K(sin(θ₀/2)), rigid pendulum"}};
  }

 private:
  double L_, m_, EA_, theta_;
};

// --- elastic catenary -------------------------------------------------------------------------
class Catenary final : public VerificationProblem {
 public:
  explicit Catenary(const ResolvedParams& p)
      : VerificationProblem("catenary", p),
        span_(p.real("span")),
        L0_(p.real("cut_length")),
        n_(p.integer("segments")),
        EA_(p.real("axial_stiffness")),
        rhoA_(p.real("linear_density")),
        eta_(p.real("eta")) {
    if (!(L0_ > span_))
      throw InputError("problem 'catenary': cut_length (" + format_param(L0_) + " m) must exceed span (" +
                       format_param(span_) + " m)");
    if (n_ % 2) throw InputError("problem 'catenary': segments must be even (a node at midspan)");
  }
  closed_form::Catenary answer() const { return closed_form::elastic_catenary(span_, L0_, rhoA_ * kG, EA_); }
  std::unique_ptr<Model> make_model() const override {
    // Reference configuration: the nodes evenly on a circular arc of the cable's length through
    // both supports (slack-free start close to the hanging shape); each segment cut at L0/N.
    Scene s;
    const double half = 0.5 * span_;
    const double theta = arc_half_angle();
    const double R = half / std::sin(theta);
    for (int i = 0; i <= n_; ++i) {
      const double a = -theta + 2 * theta * i / n_;
      s.nodes.emplace_back(half + R * std::sin(a), 0.0, R * (std::cos(theta) - std::cos(a)));
    }
    s.cable_properties.push_back({"cable", EA_, rhoA_, 0.0, 0.0});
    for (int i = 0; i < n_; ++i) s.cables.push_back({{i, i + 1}, 0, L0_ / n_, -1});
    s.fixed.assign(n_ + 1, {false, true, false});  // planar
    s.fixed.front() = s.fixed.back() = {true, true, true};
    s.gravity = Vec3(0, 0, -kG);
    s.damping.eta = TimeFunction(eta_);
    return std::make_unique<StructuralModel>(std::move(s));
  }
  State initial_state(const Model& m) const override { return at_rest(m); }
  TimeSpan time_span() const override { return {0.0, 40.0 / eta_, 0.01, 0.5, {}}; }
  std::vector<Probe> probes() const override { return {{"midspan", n_ / 2}}; }
  /// The sag (midspan, from its DOF) and the horizontal tension H = N dx/l of the first
  /// element at the last sample (the support's horizontal pull; constant along the cable at rest).
  class Tracker final : public QoiTracker {
   public:
    Tracker(const StructuralModel& m, SignalTracker sag, double known_h)
        : m_(m), sag_(std::move(sag)), known_h_(known_h) {}
    void sample(const State& s) override {
      sag_.sample(s);
      t_ = s.t;
      u_ = s.u;
    }
    std::vector<QoiValue> values() const override {
      std::vector<QoiValue> out = sag_.values();
      QoiValue h{"horizontal_tension", std::numeric_limits<double>::quiet_NaN(), "N",
                 "horizontal component of the end element's axial force at t_end; known: Irvine's elastic "
                 "catenary",
                 known_h_};
      if (u_.size() > 0) {
        Vec force;
        Eigen::Matrix3Xd x;
        m_.cable_axial_forces(t_, u_, force);
        m_.positions(t_, u_, x);
        const Vec3 d = x.col(1) - x.col(0);
        h.value = force[0] * std::abs(d.x()) / d.norm();
      }
      out.push_back(std::move(h));
      return out;
    }

   private:
    const StructuralModel& m_;
    SignalTracker sag_;
    double known_h_;
    double t_ = 0;
    Vec u_;
  };
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    // The midspan's sag below the supports (at z = 0): −(z_ref + u_z).
    const auto& sm = dynamic_cast<const StructuralModel&>(model);
    const double z_ref = sm.scene().nodes[n_ / 2].z();
    SignalTracker sag(
        free_dof(model, n_ / 2, 2), 0.0,
        std::vector<SignalTracker::Quantity>{{"sag", SignalTracker::Measure::Final, answer().sag, "m",
                                              "midspan sag below the supports at t_end; known: "
                                              "Irvine's elastic catenary",
                                              -1.0, z_ref}});
    return std::make_unique<Tracker>(sm, std::move(sag), answer().horizontal_tension);
  }
  std::vector<Reference> references() const override {
    const auto c = answer();
    return {{"midspan sag at rest", c.sag, 5e-3, "m", "Irvine's elastic catenary (level supports)"},
            {"horizontal tension", c.horizontal_tension, 5e-3, "N", "Irvine's elastic catenary"}};
  }

 private:
  /// Half angle θ of the circular arc of length L0 through the supports: R·2θ = L0, R sin θ = span/2.
  double arc_half_angle() const {
    const double ratio = span_ / L0_;  // sin θ / θ
    double th = std::sqrt(6 * (1 - ratio));
    for (int it = 0; it < 100; ++it)
      th -= (std::sin(th) / th - ratio) / ((th * std::cos(th) - std::sin(th)) / (th * th));
    return th;
  }
  double span_, L0_;
  int n_;
  double EA_, rhoA_, eta_;
};

// --- Hencky membrane --------------------------------------------------------------------------
class HenckyMembrane final : public VerificationProblem {
 public:
  explicit HenckyMembrane(const ResolvedParams& p)
      : VerificationProblem("hencky", p),
        a_(p.real("radius")),
        q_(p.real("pressure")),
        E_(p.real("youngs_modulus")),
        nu_(p.real("poisson_ratio")),
        h_(p.real("thickness")),
        rho_(p.real("density")),
        eta_(p.real("eta")),
        rings_(p.integer("rings")),
        law_(membrane_law_choice(p)) {
    if (!(load() <= 1e-2))
      throw InputError("problem 'hencky': q a/(E h) = " + format_param(load()) +
                       " is beyond the moderate-rotation range of Föppl-Hencky theory (expected <= 0.01)");
  }
  double load() const { return q_ * a_ / (E_ * h_); }
  closed_form::Hencky answer() const { return closed_form::hencky_membrane(a_, h_, E_, nu_, q_); }
  /// Concentric rings of 6k nodes at radius k a/N, 6(2k − 1) triangles between rings k−1 and k,
  /// counter-clockwise about +z (the pressure side); the outer ring is clamped.
  std::unique_ptr<Model> make_model() const override {
    Scene s;
    s.membrane_properties.push_back({"membrane", E_, nu_, h_, rho_, nullptr});
    apply_membrane_law(law_, s);
    const int N = rings_;
    auto ring_start = [](int k) { return k == 0 ? 0 : 1 + 3 * k * (k - 1); };  // 1 + Σ_{i<k} 6i
    auto node = [&](int k, int j) { return k == 0 ? 0 : ring_start(k) + (j % (6 * k)); };
    s.nodes.emplace_back(0.0, 0.0, 0.0);
    for (int k = 1; k <= N; ++k)
      for (int j = 0; j < 6 * k; ++j) {
        const double th = 2 * std::numbers::pi * j / (6 * k), r = a_ * k / N;
        s.nodes.emplace_back(r * std::cos(th), r * std::sin(th), 0.0);
      }
    for (int k = 1; k <= N; ++k)
      for (int sector = 0; sector < 6; ++sector)
        for (int j = 0; j < k; ++j) {
          const int o = sector * k + j, i = sector * (k - 1) + j;
          s.membranes.push_back({{node(k, o), node(k, o + 1), node(k - 1, i)}, 0});
          if (j < k - 1) s.membranes.push_back({{node(k - 1, i), node(k, o + 1), node(k - 1, i + 1)}, 0});
        }
    PressureGroup g;
    g.name = "pressure";
    for (int e = 0; e < static_cast<int>(s.membranes.size()); ++e) g.membranes.push_back(e);
    g.pressure = q_;
    s.pressure_groups.push_back(std::move(g));
    s.fixed.assign(s.nodes.size(), {false, false, false});
    for (int j = 0; j < 6 * N; ++j) s.fixed[node(N, j)] = {true, true, true};
    s.damping.eta = TimeFunction(eta_);
    return std::make_unique<StructuralModel>(std::move(s));
  }
  State initial_state(const Model& m) const override { return at_rest(m); }
  TimeSpan time_span() const override {
    // Mass damping η settles the membrane in a few 1/η; the response time scale is the
    // fundamental period of the inflated membrane, 2π a / (2.405 √(σ_r(0)/ρ)).
    const double period = 2 * std::numbers::pi * a_ / (2.405 * std::sqrt(answer().centre_stress / rho_));
    return {0.0, 30.0 / eta_, period / 20, 1.0 / eta_, {}};
  }
  std::vector<Probe> probes() const override { return {{"centre", 0}}; }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    return std::make_unique<SignalTracker>(
        free_dof(model, 0, 2), 0.0,
        std::vector<SignalTracker::Quantity>{
            {"centre_deflection", SignalTracker::Measure::Final, answer().centre_deflection, "m",
             "centre vertical displacement at t_end; known: Hencky's series"}});
  }
  std::vector<Reference> references() const override {
    return {{"centre vertical displacement at t_end", answer().centre_deflection, 2e-2, "m",
             "Hencky's series (Föppl membrane, clamped edge)"}};
  }

 private:
  double a_, q_, E_, nu_, h_, rho_, eta_;
  int rings_;
  MembraneLawChoice law_;
};

// --- pressurised square cushion ----------------------------------------------------------------
/// Two square sheets of side a sewn together along their edges and inflated by the pressure q
/// (docs/problems.md). By the mirror symmetry about the seam plane z = 0 and about the planes
/// x = 0 and y = 0 through the centre, one quarter of the upper sheet is modelled: [0, a/2]² cut
/// into cells × cells quadrilaterals, the seam (x = a/2 or y = a/2) held in z = 0 and free in
/// it, the nodes on x = 0 held in x and those on y = 0 in y. The sheets pull the seam inwards
/// and the fabric along it is compressed: with St Venant–Kirchhoff it takes compression and
/// wrinkles at the mesh scale, with the tension-field law it carries uniaxial tension there.
/// No closed form: the centre deflection converges under mesh refinement (tests, docs/problems.md).
class Cushion final : public VerificationProblem {
 public:
  explicit Cushion(const ResolvedParams& p)
      : VerificationProblem("cushion", p),
        a_(p.real("side")),
        q_(p.real("pressure")),
        E_(p.real("youngs_modulus")),
        nu_(p.real("poisson_ratio")),
        h_(p.real("thickness")),
        rho_(p.real("density")),
        eta_(p.real("eta")),
        cells_(p.integer("cells")),
        law_(membrane_law_choice(p)) {}
  int node(int i, int j) const { return j * (cells_ + 1) + i; }
  std::unique_ptr<Model> make_model() const override {
    Scene s;
    s.membrane_properties.push_back({"fabric", E_, nu_, h_, rho_, nullptr});
    apply_membrane_law(law_, s);
    const int n = cells_;
    const double step = 0.5 * a_ / n;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) s.nodes.emplace_back(i * step, j * step, 0.0);
    // Counter-clockwise about +z: the pressure pushes the upper sheet up.
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        s.membranes.push_back({{node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)}, 0});
    PressureGroup g;
    g.name = "pressure";
    for (int e = 0; e < static_cast<int>(s.membranes.size()); ++e) g.membranes.push_back(e);
    g.pressure = q_;
    s.pressure_groups.push_back(std::move(g));
    s.fixed.assign(s.nodes.size(), {false, false, false});
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        auto& f = s.fixed[node(i, j)];
        f[0] = i == 0;            // symmetry plane x = 0
        f[1] = j == 0;            // symmetry plane y = 0
        f[2] = i == n || j == n;  // the seam stays in the mid-plane
      }
    s.damping.eta = TimeFunction(eta_);
    return std::make_unique<StructuralModel>(std::move(s));
  }
  State initial_state(const Model& m) const override { return at_rest(m); }
  /// Response time scale: the period 2a/c of a wave crossing the cushion at c = √(N/ρh) with
  /// the membrane force N ~ q a/2 of a cylinder of radius ~a/2.
  double period() const { return 2 * a_ / std::sqrt(0.5 * q_ * a_ / (rho_ * h_)); }
  TimeSpan time_span() const override {
    // Mass damping η settles every mode by e^{−ηt/2}: 30/η leaves e^{−15} of the transient. The
    // sheet inflates in ~√(2 w0 ρh/q) ≈ 7 ms: period/50 ≈ 0.57 ms resolves it (a step half as
    // long moves the settled centre deflection by less than 1e-8 m).
    return {0.0, 30.0 / eta_, period() / 50, 1.0 / eta_, {}};
  }
  IntegratorChoice default_integrator() const override {
    return {"generalized_alpha",
            {{"rho_inf", "0"}},
            "generalized-alpha with rho_inf = 0: the inflation from the flat sheet is violent, and the "
            "trapezoidal rule keeps the energy that crossing the slack/taut states puts into the "
            "highest modes (at the default step it does not settle)"};
  }
  std::vector<Probe> probes() const override { return {{"centre", 0}, {"seam_middle", node(cells_, 0)}}; }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    return std::make_unique<SignalTracker>(
        free_dof(model, 0, 2), 0.0,
        std::vector<SignalTracker::Quantity>{
            {"centre_deflection", SignalTracker::Measure::Final, std::numeric_limits<double>::quiet_NaN(),
             "m",
             "centre vertical displacement at t_end (no closed form: converges under mesh refinement with "
             "the tension-field law)"}});
  }

 private:
  double a_, q_, E_, nu_, h_, rho_, eta_;
  int cells_;
  MembraneLawChoice law_;
};

}  // namespace

void register_verification_problems(Registry<Problem>& r) {
  using S = ParamSpec;
  const double inf = std::numeric_limits<double>::infinity();
  r.add(
      "sdof",
      {S::real("mass", 1.0, 0, inf, "mass m (kg)").open_min(),
       S::real("stiffness", 4 * std::numbers::pi * std::numbers::pi, 0, inf, "stiffness k (N/m)").open_min(),
       S::real("damping_ratio", 0.0, 0, 1, "viscous damping ratio ξ").open_max(),
       S::real("u0", 0.01, -inf, inf, "initial displacement (m)"),
       S::real("v0", 0.0, -inf, inf, "initial velocity (m/s)"),
       S::real("periods", 10, 0, 1e6, "end time in damped periods").open_min(),
       S::integer("steps_per_period", 100, 2, 1000000, "suggested step: period / this")},
      [](const ResolvedParams& p) { return std::make_unique<Sdof>(p); },
      "linear spring-mass-damper; known period and free response");
  r.add(
      "terminal_velocity",
      {S::real("mass", 10.0, 0, inf, "payload mass (kg)").open_min(),
       S::real("drag_area", 0.5, 0, inf, "C_D S (m^2)").open_min(),
       S::real("air_density", 1.222, 0, inf, "air density (kg/m^3)").open_min()},
      [](const ResolvedParams& p) { return std::make_unique<TerminalVelocity>(p); },
      "a payload falling under gravity and quadratic drag; v_t = sqrt(2mg/(rho C_D S))");
  r.add(
      "taut_string",
      {S::real("length", 1.0, 0, inf, "span L (m)").open_min(),
       S::real("tension", 100.0, 0, inf, "true tension T (N)").open_min(),
       S::real("linear_density", 0.01, 0, inf, "mass per length mu (kg/m)").open_min(),
       S::real("axial_stiffness", 1e5, 0, inf, "EA (N)").open_min(),
       S::integer("segments", 40, 2, 100000, "cable elements"),
       S::integer("mode", 1, 1, 1000, "mode excited by the initial shape"),
       S::real("amplitude", 1e-3, 0, 0.1, "initial amplitude / L").open_min()},
      [](const ResolvedParams& p) { return std::make_unique<TautString>(p); },
      "a chain of cables under tension between fixed ends; f_n = n/(2L) sqrt(T/mu)");
  r.add(
      "pendulum",
      {S::real("length", 1.0, 0, inf, "cable length L (m)").open_min(),
       S::real("mass", 1.0, 0, inf, "bob mass (kg)").open_min(),
       S::real("axial_stiffness", 1e6, 0, inf, "EA of the cable (N); stiff makes it nearly a rigid rod")
           .open_min(),
       S::real("angle", 60.0, 0, 179, "release angle from the vertical (degrees)").open_min()},
      [](const ResolvedParams& p) { return std::make_unique<Pendulum>(p); },
      "a mass on one stiff cable released from rest at 60 deg; T = 4 sqrt(L/g) K(sin(theta0/2))");
  r.add(
      "catenary",
      {S::real("span", 10.0, 0, inf, "distance between the level supports (m)").open_min(),
       S::real("cut_length", 11.0, 0, inf, "unstretched cable length (m)").open_min(),
       S::integer("segments", 40, 2, 100000, "cable elements (even)"),
       S::real("axial_stiffness", 1000.0, 0, inf, "EA (N)").open_min(),
       S::real("linear_density", 0.1, 0, inf, "mass per unstretched length (kg/m)").open_min(),
       S::real("eta", 1.0, 0, inf, "mass damping that settles the cable (1/s)").open_min()},
      [](const ResolvedParams& p) { return std::make_unique<Catenary>(p); },
      "a cable hanging under its own weight, settled by damping; Irvine's elastic-catenary sag");
  r.add(
      "hencky",
      with_membrane_law(
          {S::real("radius", 0.5, 0, inf, "membrane radius a (m)").open_min(),
           S::real("pressure", 3.0, 0, inf, "uniform follower pressure q (Pa)").open_min(),
           S::real("youngs_modulus", 0.207e9, 0, inf, "E (Pa)").open_min(),
           S::real("poisson_ratio", 0.3, 0, 0.5, "nu").open_max(),
           S::real("thickness", 3.048e-5, 0, inf, "h (m)").open_min(),
           S::real("density", 309.3, 0, inf, "rho (kg/m^3)").open_min(),
           S::real("eta", 150.0, 0, inf, "mass damping that settles the membrane (1/s)").open_min(),
           S::integer("rings", 16, 2, 1000, "rings of triangles from the centre to the clamped edge")}),
      [](const ResolvedParams& p) { return std::make_unique<HenckyMembrane>(p); },
      "a clamped circular membrane inflated by uniform pressure; Hencky's centre deflection");
  // The square airbag of Contri & Schrefler (1988), a common wrinkling benchmark: diagonal
  // 1.2 m, E = 588 MPa, nu = 0.4, h = 0.6 mm, q = 5 kPa.
  r.add(
      "cushion",
      with_membrane_law(
          {S::real("side", 1.2 / std::numbers::sqrt2, 0, inf, "side a of each square sheet (m)").open_min(),
           S::real("pressure", 5000.0, 0, inf, "inflation pressure q (Pa)").open_min(),
           S::real("youngs_modulus", 588e6, 0, inf, "E (Pa)").open_min(),
           S::real("poisson_ratio", 0.4, 0, 0.5, "nu").open_max(),
           S::real("thickness", 6e-4, 0, inf, "h (m)").open_min(),
           S::real("density", 1000.0, 0, inf, "rho (kg/m^3)").open_min(),
           S::real("eta", 300.0, 0, inf, "mass damping that settles the cushion (1/s)").open_min(),
           S::integer("cells", 8, 1, 1000, "quadrilaterals along each edge of the modelled quarter sheet")}),
      [](const ResolvedParams& p) { return std::make_unique<Cushion>(p); },
      "two square sheets sewn at their edges, inflated; a wrinkling benchmark (mesh convergence)");
}

}  // namespace para
