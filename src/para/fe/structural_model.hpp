#pragma once
/// The cable–membrane model of docs/formulation.md §§1–7 assembled from a Scene:
///   r = M a + R(u, v) + η(t) M v − F_drag(u, v) − ψ_g(t) F_p(u) − F_g − F_nodal(t),
/// with R the elastic force plus, for λ > 0, the Kelvin–Voigt damping force (each element's law at
/// its strain advanced by λ times the strain rate, §6: cable_internal_damped,
/// membrane_internal_damped). J = c_u ∂r/∂u + c_v ∂r/∂v + c_a M, exact: it includes the
/// follower-pressure load stiffness, the cable-drag dependence on the cable's direction and
/// length, and both derivatives of the damping force. Terms a scene lacks cost (next to) nothing:
/// no pressure groups, no pressure kernel (a face's pressure is taken in its element's pass, an
/// element in a second group in a face loop of its own); no air, no drag; λ = 0, the undamped
/// element kernels.
/// Prescribed motions of fixed components (Scene::prescribed) enter through the positions and
/// velocities of their nodes, and through the mass coupling η M_fp v_p of the damping (their
/// acceleration is 0 between breakpoints: a piecewise-linear motion's velocity jumps there, and
/// that impulse is not applied); their work on the structure, Σ ∂Π/∂u_p Δu_p, is reported as
/// EnergyParts::support_force / support_displacement.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "para/fe/dof_map.hpp"
#include "para/fe/membrane.hpp"
#include "para/fe/membrane_lanes.hpp"
#include "para/fe/node_pair_mass.hpp"
#include "para/fe/scene.hpp"
#include "para/model.hpp"

namespace para {

/// Whether `name` can name a cable group: non-empty letters, digits, '_', '-', '.' (not "." or
/// ".."), so that it is usable as an HDF5 group name.
bool valid_group_name(const std::string& name);

class StructuralModel final : public Model {
 public:
  /// Validates the scene; throws InputError naming the element, node or parameter at fault.
  explicit StructuralModel(Scene scene);
  /// Pinned in memory: its matrices refer to its own pattern (hold it by pointer to move it).
  StructuralModel(const StructuralModel&) = delete;
  StructuralModel& operator=(const StructuralModel&) = delete;

  int n_dofs() const override { return dofs_.n_dofs(); }
  const SparsityPattern& pattern() const override { return pattern_; }
  void mass(PatternMatrix& M) const override;
  void lumped_mass(Vec& m) const override { m = lumped_; }
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override;
  Status jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                  PatternMatrix& J) const override;
  Status residual_and_jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c, Vec& r,
                               PatternMatrix& J) const override;
  /// r(t, u, 0, 0) with gravity, nodal loads and pressure scaled by load_factor (and their
  /// follower-pressure load stiffness with them); J = c_u ∂/∂u + c_a M. Any finite load_factor.
  Status static_residual(double t, double load_factor, const Vec& u, JacobianCoeffs c, Vec& g,
                         PatternMatrix* J) const override;
  void energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override;
  /// One element pass for r and the configuration parts (with Kelvin–Voigt damping, λ > 0, the
  /// damping force λ K v needs the element pass at the ledger's velocity: r alone then).
  Status residual_with_energy(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r,
                              EnergyParts& e) const override;
  /// True unless λ > 0.
  bool residual_fills_energy() const override { return !(scene_.damping.lambda > 0); }
  /// KE and η M v from the stored M, the drag of the cables and point masses (no membrane
  /// pass); with λ > 0 energy_parts() whole.
  void velocity_energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override;
  /// The discrete-gradient step of Model::discrete_step (docs/energy-momentum.md §2): R̄ from
  /// membrane_discrete_gradient and cable_discrete_gradient between the nodal positions x_a, x_b
  /// of the step's ends (prescribed components at t_a and t_b) at the cut lengths of t_m; every
  /// other term at x_m = (x_a + x_b)/2, with the supports' velocity (x_p,b − x_p,a)/h; the
  /// Kelvin–Voigt force as R_damp of the damped kernels at (x_m, v). J exact (∂R̄/∂x_b, ½ the
  /// load and drag stiffness, ½ ∂R_damp/∂x). works.act = Σ_cables [Π(x_b, L0_b) − Π(x_b, L0_m)
  /// + Π(x_a, L0_m) − Π(x_a, L0_a)] + Σ R̄·Δx at the prescribed components.
  Status discrete_step(const DiscreteStep& step, const Vec& u_b, const Vec& v, const Vec& a, JacobianCoeffs c,
                       Vec* r, PatternMatrix* J, StepWorks* works) const override;
  /// Element pairs of the two-lane passes (membrane_lanes.hpp): triangles, quadrilaterals.
  std::array<int, 2> membrane_lane_pairs() const {
    return {static_cast<int>(tri_.lane_pairs.size()), static_cast<int>(quad_.lane_pairs.size())};
  }
  /// Whether the membranes' passes take their pairs in two lanes (default) or every element alone
  /// in the scalar kernels: the same bits either way in the portable build (the bitwise tests compare
  /// the two; benchmarks measure both).
  void set_membrane_lanes(bool on) { membrane_lanes_ = on; }
  /// Pairs evaluated in the lanes since construction: by the residual's pass, by the tangent's.
  std::array<long long, 2> lane_pair_passes() const { return lane_pair_passes_; }
  /// "node N x|y|z" (N: the scene's node index).
  std::string dof_name(int dof) const override;
  std::vector<double> schedule_breakpoints() const override;

  /// Which terms the scene has: the kernels skip the absent ones (no pressure loop without
  /// pressure groups, no velocity scatter without drag or stiffness damping).
  struct Terms {
    bool pressure = false;           ///< follower pressure (nonsymmetric load stiffness)
    bool drag = false;               ///< velocity-dependent drag
    bool mass_damping = false;       ///< η(t) M
    bool stiffness_damping = false;  ///< λ K(u)
    bool cut_length_schedule = false;
  };
  const Terms& terms() const { return terms_; }

  const Scene& scene() const { return scene_; }
  const DofMap& dofs() const { return dofs_; }
  int n_nodes() const { return static_cast<int>(scene_.nodes.size()); }
  /// Current nodal positions x = Y + D(u) at time t (3 × n_nodes; prescribed components at
  /// their displacement at t).
  void positions(double t, const Vec& u, Eigen::Matrix3Xd& x) const;
  /// Nodal displacements and velocities at time t (3 × n_nodes each, either may be null):
  /// the free components from u and v, the constrained ones their prescribed motion.
  void nodal_motion(double t, const Vec& u, const Vec& v, Eigen::Matrix3Xd* U, Eigen::Matrix3Xd* V) const;
  /// Largest principal Green strain over all membrane quadrature points and cables.
  double max_green_strain(double t, const Vec& u) const;
  /// Σ of all mass (membranes, cables, point masses), kg.
  double total_mass() const { return total_mass_; }
  /// M per pair of nodes, which M x uses when M is m ⊗ I₃ exactly (null otherwise).
  const NodePairMass* node_pair_mass() const { return pair_mass_ ? &*pair_mass_ : nullptr; }
  /// Cut length of every cable element at time t.
  void cut_lengths(double t, Vec& L0) const;
  /// True axial force of every cable element, in scene order (docs/formulation.md §4):
  ///   N = S l / L0 = EA ε l / L0 with ε = (l² − L0²)/(2 L0²) and L0 = L0(t); 0 while slack.
  /// Allocates nothing once `force` has the number of cables.
  void cable_axial_forces(double t, const Vec& u, Vec& force) const;
  /// Principal stresses and strains of every membrane element, in scene order (`out` is resized
  /// to the number of membranes; nothing is allocated once it has that size).
  void membrane_stress_states(double t, const Vec& u, std::vector<MembraneStressState>& out) const;
  /// Reference (cut-pattern) area of every membrane element, in scene order (m²).
  const std::vector<double>& membrane_reference_areas() const { return membrane_area_; }
  /// Support reactions: the force the supports exert on each node (3 × n_nodes, N), nonzero
  /// only in constrained components. At a constrained component it is the full residual
  ///   M a + R(u) + (η M + λ K) v − F_drag − ψ F_p − F_g − F_nodal
  /// of docs/formulation.md §7 evaluated there (the row the DofMap removes), so that at rest the
  /// reactions balance the applied loads. Only elements touching a constrained node are visited.
  void support_reactions(double t, const Vec& u, const Vec& v, const Vec& a,
                         Eigen::Matrix3Xd& reaction) const;

 private:
  template <int NN>
  struct MembraneSet {
    std::vector<MembraneGeometry<NN>> geometry;
    std::vector<std::array<int, NN>> nodes;
    std::vector<std::array<int, 3 * NN>> dofs;
    std::vector<const MembraneMaterial*> material;
    std::vector<int> scene_index;
    /// Per element: the pressure group whose load it takes in the element pass (with its own
    /// force and tangent: one gather, one scatter), or −1. An element in more than one group takes
    /// the others' in the pass over separate_faces_.
    std::vector<int> pressure_group;
    ScatterMap scatter;
    /// Consecutive elements e, e + 1 of one law kind (St Venant–Kirchhoff or the tension field)
    /// paired for the residual and the tangent in two SIMD lanes (membrane_lanes.hpp): lane_pair[e] indexes
    /// lane_pairs for the first of a pair, else −1.
    MembraneLaneRule<NN> lane_rule;
    std::vector<MembraneLanePair<NN>> lane_pairs;
    std::vector<int> lane_pair;
  };
  struct PressureFace {
    int corners;  ///< 3 or 4
    int local;    ///< index within its MembraneSet
    int group;
  };
  /// A discrete-gradient step's ends (discrete_step): positions in dg_xa_, dg_xb_.
  struct DiscreteGradient {
    double c_b = 0;          ///< coefficient of ∂R̄/∂u_b in J
    double dissipation = 0;  ///< α of the energy-decaying variant (DiscreteStep::dissipation)
    bool works = false;      ///< accumulate w_act (cut lengths, moving supports)
    double t_a = 0, t_b = 0;
    mutable double w_act = 0;
  };
  struct Outputs {
    const DiscreteGradient* dg = nullptr;  ///< elastic forces as discrete gradients (x_ is x_m)
    Vec* r = nullptr;
    const JacobianCoeffs* c = nullptr;
    PatternMatrix* J = nullptr;
    EnergyParts* e = nullptr;
    double load_factor = 1.0;  ///< scales gravity, nodal loads and pressure (static continuation)
  };

  void validate_and_build();
  Status assemble(double t, const Vec& u, const Vec& v, const Vec& a, const Outputs& out) const;
  /// Pairs consecutive elements of `set` for the two-lane passes (both St Venant–Kirchhoff or both the
  /// tension field).
  template <int NN>
  void pair_lanes(MembraneSet<NN>& set);
  template <int NN>
  Status assemble_membranes(const MembraneSet<NN>& set, const Vec& v, const Outputs& out) const;
  template <int NN>
  void add_membrane_reactions(const MembraneSet<NN>& set, const std::vector<int>& elements, double eta,
                              Eigen::Matrix3Xd& f) const;
  /// L0(t) of cable c: its cut length times its schedule's value (schedule_values_ current).
  double cut_length_now(const CableElement& c) const {
    return c.cut_length * (c.schedule >= 0 ? schedule_values_[c.schedule] : 1.0);
  }
  /// y = M x: per pair of nodes if M is m ⊗ I₃, else per DOF (the same bits either way).
  void mass_product(const Vec& x, Vec& y) const;
  /// e.kinetic = ½ vᵀ M v and e.f_damp = η (M v + M_fp v_p of moving supports), vel_ and
  /// prescribed_velocity_ current.
  void mass_energy_parts(const Vec& v, double eta, EnergyParts& e) const;
  /// The drag force of cable k (docs/formulation.md §5; applied half to each node) at x_ and
  /// vel_, with ∂F/∂w and ∂F/∂d if non-null; false if the cable has collapsed (|d| ≤ 1e-12 L0:
  /// its direction is undefined).
  bool cable_drag_force(std::size_t k, double L0, Vec3& F, Mat3* dF_dw, Mat3* dF_dd) const;
  /// The drag force of point mass k at vel_, with ∂F/∂v if non-null.
  Vec3 point_mass_drag_force(std::size_t k, Mat3* dF_dv) const;
  template <int NN>
  void assemble_pressure_face(const MembraneSet<NN>& set, int local, double p, const Outputs& out) const;
  /// prescribed_ and prescribed_velocity_ at time t (only the moving components change).
  void update_prescribed(double t) const;
  /// ∂Π/∂u_p at the moving components (elastic element forces, x_ current), in Scene::prescribed order.
  void support_elastic_forces(const Vec& cut_length, Vec& force) const;

  Scene scene_;
  DofMap dofs_;
  SparsityPattern pattern_;
  MembraneSet<3> tri_;
  MembraneSet<4> quad_;
  std::vector<StVenantKirchhoff> own_materials_;  ///< default laws, one per property
  std::vector<const MembraneMaterial*> property_material_;
  std::vector<PressureFace> pressure_faces_;
  std::vector<PressureFace> separate_faces_;  ///< the faces not taken in their element's pass
  std::vector<std::array<int, 6>> cable_dofs_;
  ScatterMap cable_scatter_, mass_scatter_;
  std::vector<std::array<int, 3>> mass_dofs_;
  std::vector<int> diagonal_slots_;
  /// M (consistent, or lumped on the diagonal) on its own pattern: its nonzero entries only (the
  /// same-component couplings, a third of the stiffness pattern for a consistent mass; the
  /// diagonal for a lumped one), so that M a and the c_a M of J cost what M has. mass_slots_[k]
  /// is entry k's slot in pattern_ (docs/performance.md, "Bookkeeping").
  SparsityPattern mass_pattern_;
  PatternMatrix mass_;
  std::vector<int> mass_slots_;
  /// The same M per pair of nodes (m ⊗ I₃), when it is that exactly: M x by mass_product().
  std::optional<NodePairMass> pair_mass_;
  Vec lumped_;         ///< row sums of the consistent mass (free DOFs)
  Vec gravity_force_;  ///< F_g on the free DOFs
  double total_mass_ = 0;
  Terms terms_;
  /// A consistent-mass entry coupling a free DOF to a moving prescribed component.
  struct SupportMass {
    int row;     ///< free DOF
    int moving;  ///< index into Scene::prescribed
    double m;    ///< kg
  };
  std::vector<SupportMass> support_mass_;
  std::vector<int> moving_tri_, moving_quad_, moving_cables_;  ///< elements on a moving node
  Eigen::Matrix3Xd reference_;                                 ///< the scene's nodes, X (m)
  mutable std::array<long long, 2> lane_pair_passes_{};        ///< lane_pair_passes
  bool membrane_lanes_ = true;                                 ///< set_membrane_lanes
  mutable Eigen::Matrix3Xd prescribed_;           ///< displacement of constrained components at the last t
  mutable Eigen::Matrix3Xd prescribed_velocity_;  ///< their velocity
  std::vector<double> membrane_area_;             ///< reference area per scene membrane
  std::vector<char> constrained_node_;            ///< per node: any component constrained
  /// Elements (set-local), cables, point masses, nodal loads and pressure faces on a constrained node.
  std::vector<int> reaction_tri_, reaction_quad_, reaction_cables_, reaction_masses_, reaction_loads_,
      reaction_faces_;

  // Work buffers (sized at set-up; a model serves one caller at a time).
  mutable Eigen::Matrix3Xd x_, vel_, acc_;
  mutable Vec work_, schedule_values_, pressure_values_, at_rest_;
  mutable Eigen::Matrix3Xd dg_xa_, dg_xb_, dg_support_a_, dg_support_velocity_;  ///< discrete_step
  mutable Vec dg_um_;
  mutable EnergyParts dg_parts_;
};

}  // namespace para
