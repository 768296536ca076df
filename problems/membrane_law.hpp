#pragma once
/// The membrane law of a problem's fabric, chosen per run (docs/formulation.md §2.1):
///   --set membrane_law=svk|tension_field [--set membrane_residual_stiffness=ρ]
/// St Venant–Kirchhoff is every problem's default; "tension_field" is the wrinkling law.
#include <string>
#include <vector>

#include "para/cli/params.hpp"
#include "para/scene.hpp"

namespace para {

struct MembraneLawChoice {
  std::string law = "svk";
  double residual_stiffness = 0;  ///< ρ of the tension-field law (0 with svk)
};

/// The parameter specs `membrane_law` (svk | tension_field, default svk) and
/// `membrane_residual_stiffness` (ρ ∈ [0, 1), default 0; tension_field only).
std::vector<ParamSpec> membrane_law_params();
/// `specs` followed by membrane_law_params().
std::vector<ParamSpec> with_membrane_law(std::vector<ParamSpec> specs);

/// The choice from resolved parameters that include membrane_law_params(); throws InputError
/// naming the problem if a residual stiffness is given with svk.
MembraneLawChoice membrane_law_choice(const ResolvedParams& p);

/// Gives every membrane property of `s` the chosen law, with the property's own E, ν and h
/// (svk: leaves the property's default law in place).
void apply_membrane_law(const MembraneLawChoice& choice, Scene& s);

}  // namespace para
