#include "membrane_law.hpp"

#include "para/fe/material.hpp"

namespace para {

std::vector<ParamSpec> membrane_law_params(const std::string& default_law) {
  using S = ParamSpec;
  return {S::choice("membrane_law", {"svk", "tension_field"}, default_law,
                    "fabric law: St Venant-Kirchhoff, or tension field (wrinkling, no compression)"),
          S::real("membrane_residual_stiffness", 0.0, 0, 1,
                  "tension_field: fraction of the SVK energy kept in compression (regularisation)")
              .open_max()};
}

std::vector<ParamSpec> with_membrane_law(std::vector<ParamSpec> specs, const std::string& default_law) {
  for (auto& s : membrane_law_params(default_law)) specs.push_back(std::move(s));
  return specs;
}

MembraneLawChoice membrane_law_choice(const ResolvedParams& p) {
  MembraneLawChoice c;
  c.law = p.choice("membrane_law");
  c.residual_stiffness = p.real("membrane_residual_stiffness");
  if (c.law != "tension_field" && c.residual_stiffness != 0)
    throw InputError(p.component() + ": membrane_residual_stiffness needs membrane_law=tension_field (got " +
                     format_param(c.residual_stiffness) + " with " + c.law + ")");
  return c;
}

void apply_membrane_law(const MembraneLawChoice& choice, Scene& s) {
  if (choice.law == "svk") return;
  for (auto& p : s.membrane_properties)
    p.material = make_membrane_law(choice.law, p.youngs_modulus, p.poisson_ratio, p.thickness,
                                   choice.residual_stiffness, "membrane property '" + p.name + "'");
}

}  // namespace para
