#pragma once
/// What engineers read off a run (docs/run-file.md): cable tensions and the tension series of
/// named cable groups, membrane principal stresses, strains and taut / wrinkled / slack states
/// with the canopy area fractions, and the support reactions. Evaluated at outputs and
/// snapshots only; the buffers are sized once, so an evaluation allocates nothing.
#include <array>
#include <string>
#include <vector>

#include "para/fe/structural_model.hpp"
#include "para/state.hpp"

namespace para {

/// The lines of a cable group: maximal chains of the group's elements whose interior nodes
/// belong to exactly two cable elements of the scene (of any group) and to no membrane or point
/// mass. Each line is given by its two end elements {first, last} (equal for a one-element
/// line), the one with the smaller scene index first; closed chains (rings) have no ends and
/// are left out. Lines are ordered by their first end element.
std::vector<std::array<int, 2>> cable_line_ends(const Scene& scene, const CableGroup& group);

/// Membrane state flag from the principal Cauchy stresses σ1 ≥ σ2 (N/m):
///   taut: σ2 > 0;  wrinkled: σ1 > 0 ≥ σ2;  slack: both ≤ 0,
/// "≤ 0" meaning ≤ 1e-9 (|σ1| + |σ2|) so that rounding in a uniaxial state (σ2 = 0) counts as 0.
enum class MembraneState : int { taut = 0, wrinkled = 1, slack = 2 };
/// An element whose law classifies its own state (MembraneMaterial::state_code, the tension
/// field) takes that state instead, from its quadrature points (MembraneStressState::law_state):
/// the element-mean stress of a quadrilateral wrinkled in slightly different directions at its
/// four points would otherwise look biaxial.
MembraneState membrane_state(double sigma1, double sigma2);

class StructuralOutputs {
 public:
  struct Group {
    std::string name;
    std::vector<int> cables;
    bool is_line = true;
    std::vector<std::array<int, 2>> line_ends;  ///< per line, see cable_line_ends (empty unless is_line)
    double max_tension = 0;                     ///< largest element tension now (N)
    std::vector<double> end_tension;            ///< 2 per line: the tensions of its end elements (N)
    double peak_tension = 0, peak_time = 0;     ///< largest max_tension over the evaluations so far
  };

  /// `model` must outlive this.
  explicit StructuralOutputs(const StructuralModel& model);

  /// Cable tensions and group series at state s (every output).
  void evaluate_cables(const State& s);
  /// Membrane stresses, strains, states and area fractions at state s.
  void evaluate_membranes(const State& s);
  /// Support reactions and their sum at state s.
  void evaluate_reactions(const State& s);

  const Vec& cable_tension() const { return tension_; }
  const std::vector<Group>& groups() const { return groups_; }
  const std::vector<MembraneStressState>& membranes() const { return membranes_; }
  const std::vector<int>& membrane_states() const { return states_; }
  /// Fraction of the canopy's reference area that is taut, wrinkled, slack (sums to 1; all 0
  /// without membranes).
  const std::array<double, 3>& area_fractions() const { return fractions_; }
  /// Nodes with a constrained component, ascending.
  const std::vector<int>& support_nodes() const { return support_nodes_; }
  /// Reaction of every support node (3 × support_nodes().size(), N), zero in free components.
  const Eigen::Matrix3Xd& reactions() const { return reactions_; }
  /// Σ of all reactions (N).
  const Vec3& reaction_sum() const { return reaction_sum_; }

 private:
  const StructuralModel& model_;
  Vec tension_;
  std::vector<Group> groups_;
  std::vector<MembraneStressState> membranes_;
  std::vector<int> states_;
  std::array<double, 3> fractions_{0, 0, 0};
  std::vector<int> support_nodes_;
  Eigen::Matrix3Xd all_reactions_, reactions_;
  Vec3 reaction_sum_ = Vec3::Zero();
};

}  // namespace para
