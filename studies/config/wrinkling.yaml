# The α study (alpha.yaml) rerun with the tension-field (wrinkling) membrane law on the problems
# whose compressed fabric wrinkles: the cross canopy and the parafoil, the parafoil also on the
# finer meshes 0.15 m and 0.1 m (the paper's), where St Venant–Kirchhoff fabric develops
# mesh-scale compressive modes. Each case (problem, membrane law, mesh) gets the α table: does the
# run complete at the default step dt0, steps, rejected steps, Newton iterations per step, CPU
# time, numerical dissipation, peak E/E_in, and the QoI deviation from the case's own reference
# (generalized-α ρ∞ = 0 at dt0/8 with the same law and mesh, checked at dt0/4); the case of the
# problem's default law at the default mesh (the cross: tension field; the parafoil: SVK) is the
# alpha study's own runs (as_problem). The closing table sets the laws
# side by side: which integrators open the canopy, the smallest Newmark γ and the largest ρ∞.
study: wrinkling
title: "Tension-field law against St Venant–Kirchhoff: the numerical damping each case needs"
problems: [cross, parafoil]
per_variant_tables: true
integrators: [newmark_0.5, newmark_0.55, newmark_0.6, newmark_0.7, newmark_0.8, newmark_1.0,
              genalpha_0, genalpha_0.25, genalpha_0.5, genalpha_0.8, genalpha_1]
variant_reference:
  cross: {integrator: genalpha_0, level: 8, check_level: 4}
  parafoil: {integrator: genalpha_0, level: 8, check_level: 4}
cpu_limits:
  quick: {cross: 8, parafoil: 8}
  full: {cross: 60, parafoil: 60}
# The Newton-iteration limits: the problems' own (problems.yaml); the finer parafoil meshes' below
# are their CPU limits at 20 ms (0.15 m) and 68 ms (0.1 m) per iteration.
newton_limits:
  quick: {cross: 6000, parafoil: 2500}
  full: {cross: 4500, parafoil: 25000}
variants:
  cross:  # its default law is the tension field
    tension_field: {as_problem: true}
    svk: {set: {membrane_law: svk}}
  parafoil:
    svk: {as_problem: true}
    tension_field: {set: {membrane_law: tension_field}}
    # The finer meshes on a 0.5 s window (inflation ends at about 0.31 s), their references at
    # dt0/4 (0.15 m) and dt0/2 (0.1 m, checked against dt0 itself), and on the 0.1 m mesh a subset
    # of the integrators: these runs are the study's cost.
    svk_0.15m: {set: {membrane_law: svk, mesh_size: 0.15}, t_end: 0.5, only: [full], cpu_limit: 120, newton_limit: 6000,
                reference: {level: 4, check_level: 2}}
    tension_field_0.15m: {set: {membrane_law: tension_field, mesh_size: 0.15}, t_end: 0.5, only: [full],
                          cpu_limit: 120, newton_limit: 6000, reference: {level: 4, check_level: 2}}
    svk_0.1m: {set: {membrane_law: svk, mesh_size: 0.1}, t_end: 0.5, only: [full], cpu_limit: 150, newton_limit: 2200,
               reference: {level: 2, check_level: 1}, integrators: &fine [newmark_0.5, newmark_0.6, newmark_0.7,
               newmark_1.0, genalpha_0, genalpha_0.5, genalpha_0.8]}
    tension_field_0.1m: {set: {membrane_law: tension_field, mesh_size: 0.1}, t_end: 0.5, only: [full],
                         cpu_limit: 150, newton_limit: 2200, reference: {level: 2, check_level: 1}, integrators: *fine}
