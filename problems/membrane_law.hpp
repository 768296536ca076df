#pragma once
/// The membrane law of a problem's fabric, chosen per run (docs/formulation.md §2.1):
///   --set membrane_law=svk|tension_field [--set membrane_residual_stiffness=ρ]
/// "tension_field" is the wrinkling law; each problem names its default (the cross canopy:
/// tension_field, docs/studies.md "wrinkling"; the others svk).
#include <string>
#include <vector>

#include "para/fe/scene.hpp"
#include "para/params.hpp"

namespace para {

struct MembraneLawChoice {
  std::string law = "svk";
  double residual_stiffness = 0;  ///< ρ of the tension-field law (0 with svk)
};

/// The parameter specs `membrane_law` (svk | tension_field, default `default_law`) and
/// `membrane_residual_stiffness` (ρ ∈ [0, 1), default 0; tension_field only).
std::vector<ParamSpec> membrane_law_params(const std::string& default_law = "svk");
/// `specs` followed by membrane_law_params(default_law).
std::vector<ParamSpec> with_membrane_law(std::vector<ParamSpec> specs,
                                         const std::string& default_law = "svk");

/// The choice from resolved parameters that include membrane_law_params(); throws InputError
/// naming the problem if a residual stiffness is given with svk.
MembraneLawChoice membrane_law_choice(const ResolvedParams& p);

/// Gives every membrane property of `s` the chosen law, with the property's own E, ν and h
/// (svk: leaves the property's default law in place).
void apply_membrane_law(const MembraneLawChoice& choice, Scene& s);

}  // namespace para
