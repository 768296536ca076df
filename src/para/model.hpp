#pragma once
/// The physics interface every integrator uses (docs/formulation.md §7):
///   r(t, u, v, a) = M a + R(u) + C(t, u) v − F_drag(u, v) − F_p(t, u) − F_g = 0,
///   J = c_u ∂r/∂u + c_v ∂r/∂v + c_a ∂r/∂a,
/// on one sparsity pattern fixed at set-up, plus the consistent and lumped mass. A Model knows
/// elements, loads and assembly; it knows nothing about time stepping. Implementations list the
/// terms they leave out of J. Models keep work buffers: one Model serves one caller at a time.
#include <string>
#include <vector>

#include "para/sparse/sparsity.hpp"
#include "para/status.hpp"
#include "para/types.hpp"

namespace para {

/// Coefficients of the combined Jacobian J = c_u ∂r/∂u + c_v ∂r/∂v + c_a ∂r/∂a.
struct JacobianCoeffs {
  double c_u = 1.0;
  double c_v = 0.0;
  double c_a = 0.0;
  /// false leaves the (nonsymmetric) follower-pressure load stiffness out of ∂r/∂u: the
  /// paper's symmetric solver, which then iterates on that load. The pattern is unchanged.
  bool load_stiffness = true;
};

/// What the §9 energy ledger needs at one (t, u, v), all on the free DOFs.
struct EnergyParts {
  double kinetic = 0;          ///< ½ vᵀ M v
  double strain_membrane = 0;  ///< Σ Π_membrane
  double strain_cable = 0;     ///< Σ Π_cable
  Vec f_ext;                   ///< pressure + gravity + nodal loads
  Vec f_drag;                  ///< drag force (≤ 0 work)
  Vec f_damp;                  ///< C v (Rayleigh)
  Vec cut_length;              ///< L0(t) per cable element
  Vec dPi_dL0;                 ///< ∂Π/∂L0 per cable element
  Vec support_displacement;    ///< u_p(t) per prescribed motion (moving support component)
  Vec support_force;           ///< ∂Π/∂u_p per prescribed motion (the elements' elastic force there)
  double strain() const { return strain_membrane + strain_cable; }
};

/// One step of a discrete-gradient (energy–momentum) scheme, from (t_a, u_a) to (t_a + h, u_b)
/// (docs/energy-momentum.md §1).
struct DiscreteStep {
  double t_a = 0;
  double h = 0;              ///< > 0
  const Vec* u_a = nullptr;  ///< free DOFs at t_a
  /// α ≥ 0 of the energy-decaying variant: the elastic force gains α (R(u_b) − R(u_a)), a
  /// monotone, moment-free term that removes energy (docs/energy-momentum.md §7); 0: conserving.
  double dissipation = 0;
};

/// The work each force does over one step as a discrete-gradient scheme applies it (J), on the
/// free DOFs: the force at the step's midpoint times Δu = u_b − u_a; `act` is what cut-length
/// schedules and moving supports put into the strain energy. With these the ledger's balance is
/// Δu·r̄ (the step residual, zero to Newton's tolerance) for a discrete gradient.
struct StepWorks {
  double ext = 0;   ///< pressure, gravity and nodal loads
  double drag = 0;  ///< ≤ 0
  double damp = 0;  ///< ≥ 0 (removed by η M v and Kelvin–Voigt damping)
  double act = 0;   ///< cut lengths and moving supports
};

class Model {
 public:
  virtual ~Model() = default;
  virtual int n_dofs() const = 0;
  /// Fixed for the Model's lifetime; shared by M, J and every integrator matrix.
  virtual const SparsityPattern& pattern() const = 0;
  /// Consistent (or, if the model is set up so, lumped) mass M used in r; constant in time.
  virtual void mass(PatternMatrix& M) const = 0;
  /// Row sums of the consistent mass (central difference).
  virtual void lumped_mass(Vec& m) const = 0;
  /// r(t, u, v, a). Recoverable on a non-finite value or a collapsed element.
  virtual Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const = 0;
  /// Writes J's values in one element pass; the pattern is untouched.
  virtual Status jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                          PatternMatrix& J) const = 0;
  /// r and J in one pass (default: the two calls).
  virtual Status residual_and_jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                                       Vec& r, PatternMatrix& J) const {
    const Status s = residual(t, u, v, a, r);
    return s == Status::Ok ? jacobian(t, u, v, a, c, J) : s;
  }
  /// The static residual of a load-stepping continuation (integrators/static_equilibrium.hpp):
  ///   g(u) = r(t, u, 0, 0) with the external loads (gravity, nodal loads, pressure) scaled by
  ///   load_factor, i.e. R(u) − load_factor (F_p(t, u) + F_g + F_nodal(t))
  /// (drag and damping vanish at rest; cut-length schedules are taken at t), and, if J is given,
  /// J = c.c_u ∂g/∂u + c.c_a M (c.c_v is not used). The default evaluates residual() and
  /// jacobian() at v = a = 0 and accepts load_factor = 1 only (Fatal otherwise): models whose
  /// loads cannot be scaled.
  virtual Status static_residual(double t, double load_factor, const Vec& u, JacobianCoeffs c, Vec& g,
                                 PatternMatrix* J) const {
    if (load_factor != 1.0) return Status::Fatal;
    const Vec zero = Vec::Zero(u.size());
    const Status s = residual(t, u, zero, zero, g);
    if (s != Status::Ok || !J) return s;
    c.c_v = 0;
    return jacobian(t, u, zero, zero, c, *J);
  }
  /// The residual of a discrete-gradient step (docs/energy-momentum.md §1):
  ///   r̄ = M a + R̄(u_a, u_b) + F_damp(t_m, u_m, v) − F_drag(u_m, v) − F_p(t_m, u_m) − F_g − F_nodal(t_m),
  /// t_m = t_a + h/2, u_m = (u_a + u_b)/2, with R̄ a discrete gradient of the strain energy,
  /// R̄·(u_b − u_a) = Π(u_b) − Π(u_a) (at the cut lengths of t_m), and v, a the step's velocity
  /// and acceleration as the scheme defines them (the midpoint rule: v = (u_b − u_a)/h).
  ///   J = c.c_u ∂r̄/∂u_b + c.c_v ∂r̄/∂v + c.c_a M   (the midpoint terms give ½ c.c_u ∂/∂u).
  /// r and J are written if non-null; `works` (if non-null) gets the step's StepWorks.
  /// The default is the implicit midpoint rule, R̄ = R(u_m): a discrete gradient for energies
  /// quadratic in u (linear models), not for others; its dissipative term is
  /// α (r(t_m, u_b, 0, 0) − r(t_m, u_a, 0, 0)) (for a linear model α K Δu).
  virtual Status discrete_step(const DiscreteStep& step, const Vec& u_b, const Vec& v, const Vec& a,
                               JacobianCoeffs c, Vec* r, PatternMatrix* J, StepWorks* works) const;
  /// Energy parts at (t, u, v) for the §9 ledger (vectors are resized on first use only).
  virtual void energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const = 0;
  /// r(t, u, v, a) as residual() and, from the same element pass, the energy parts that depend on
  /// the configuration alone (strain energies, f_ext, cut lengths, ∂Π/∂L0, supports) at (t, u)
  /// in `e` (an explicit step's residual is the ledger's next state: one pass instead of two).
  /// velocity_energy_parts(t, u, v', e) then completes e: the pair gives energy_parts(t, u, v', e)
  /// bit for bit. The default leaves e alone (residual_fills_energy() false).
  virtual Status residual_with_energy(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r,
                                      EnergyParts& e) const {
    (void)e;
    return residual(t, u, v, a, r);
  }
  /// Whether residual_with_energy() fills the configuration parts (else a caller leaves the
  /// ledger to evaluate energy_parts() itself).
  virtual bool residual_fills_energy() const { return false; }
  /// Completes `e` (its configuration parts from residual_with_energy at (t, u)) with the parts
  /// at velocity v: KE, f_drag, f_damp. The default evaluates energy_parts(t, u, v, e) whole.
  virtual void velocity_energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const {
    energy_parts(t, u, v, e);
  }
  /// What unknown `dof` is, for messages ("node 12 z"; the default: "DOF 7").
  virtual std::string dof_name(int dof) const { return "DOF " + std::to_string(dof); }
  /// Corners of the model's schedules (pressure, damping, cut lengths): stop times for IDA.
  virtual std::vector<double> schedule_breakpoints() const { return {}; }
};

}  // namespace para
