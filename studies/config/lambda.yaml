# λ (stiffness-proportional damping: the Kelvin–Voigt strain-rate stress of docs/formulation.md §6,
# ξ = λω/2 about a static state): λ ∈ {0, 1e-5, 1e-4, 1e-3} s with each problem's default
# integrator at its default step: QoI deviation from λ = 0, Newton iterations per step (exact J),
# cost; and central difference's critical step, which λ lowers, from its power iteration at t0
# (a one-step run): ω_max, ξ_max = λ ω_max / 2 and Δt_crit = (2/ω_max)(√(1 + ξ²) − ξ), against the
# λ = 0 value.
study: lambda
title: "λ: stiffness-proportional damping"
problems: [cross, parafoil, ringslot]
integrators: {cross: [genalpha_0, cd_estimate], parafoil: [newmark_0.6, cd_estimate], ringslot: [newmark_0.6, cd_estimate]}
baseline: lambda_0
cpu_limits:
  quick: {cross: 20, parafoil: 20, ringslot: 20}
  full: {cross: 120, parafoil: 120, ringslot: 120}
newton_limits:  # the CPU limits at the problems' iteration costs (problems.yaml)
  quick: {cross: 15000, parafoil: 6000, ringslot: 2000}
  full: {cross: 9000, parafoil: 50000, ringslot: 5000}
variants:
  cross:
    lambda_0: {set: {lambda: 0.0}}
    lambda_1e-5: {set: {lambda: 1.0e-5}}
    lambda_1e-4: {set: {lambda: 1.0e-4}}
    lambda_1e-3: {set: {lambda: 1.0e-3}}
  parafoil:
    lambda_0: {set: {lambda: 0.0}}
    lambda_1e-5: {set: {lambda: 1.0e-5}}
    lambda_1e-4: {set: {lambda: 1.0e-4}}
    lambda_1e-3: {set: {lambda: 1.0e-3}}
  ringslot:
    lambda_0: {set: {lambda: 0.0}}
    lambda_1e-5: {set: {lambda: 1.0e-5}}
    lambda_1e-4: {set: {lambda: 1.0e-4}}
    lambda_1e-3: {set: {lambda: 1.0e-3}}
