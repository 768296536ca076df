# The integrators the studies compare. Each entry: the parabench integrator and its parameters,
# how its accuracy is varied ("dt": the step, halved level by level; "rtol": IDA's tolerance),
# and the order theory gives for its global error (null: not a fixed-order scheme).
# Central difference runs at min(dt, safety * dt_crit): where dt_crit is below the level's step,
# the level's step is the critical one (see the tables' dt column).
# newton_scale multiplies a problem's Newton-iteration limit (problems.yaml) for an integrator
# whose iterations cost less (a number, or {problem: scale, default: scale}): IDA's reuse its
# Jacobian (a residual and a solve, no factorization), measured 2 to 6 times cheaper than an
# in-house iteration on the cross (6.6 against 13-18 ms) and the parafoil (0.9 against 1.6-3.5
# ms), but not on the ring-slot (16-37 ms against 13-29 ms: at rtol 1e-2 its runs reached the
# 450 s CPU backstop with twice the problem's limit), which keeps the problem's. IDA's limit is
# checked between output intervals (its run-loop steps), so a run may overshoot it by one
# interval's iterations.
integrators:
  newmark_0.5:
    integrator: newmark
    params: {gamma: 0.5}
    label: "Newmark γ = 0.5 (trapezoidal)"
    vary: dt
    order: 2
  newmark_0.6:
    integrator: newmark
    params: {gamma: 0.6}
    label: "Newmark γ = 0.6"
    vary: dt
    order: 1
  newmark_0.55:
    integrator: newmark
    params: {gamma: 0.55}
    label: "Newmark γ = 0.55"
    vary: dt
    order: 1
  newmark_0.7:
    integrator: newmark
    params: {gamma: 0.7}
    label: "Newmark γ = 0.7"
    vary: dt
    order: 1
  newmark_0.8:
    integrator: newmark
    params: {gamma: 0.8}
    label: "Newmark γ = 0.8"
    vary: dt
    order: 1
  newmark_1.0:
    integrator: newmark
    params: {gamma: 1.0}
    label: "Newmark γ = 1.0"
    vary: dt
    order: 1
  genalpha_0:
    integrator: generalized_alpha
    params: {rho_inf: 0}
    label: "generalized-α ρ∞ = 0"
    vary: dt
    order: 2
  genalpha_0.5:
    integrator: generalized_alpha
    params: {rho_inf: 0.5}
    label: "generalized-α ρ∞ = 0.5"
    vary: dt
    order: 2
  genalpha_0.8:
    integrator: generalized_alpha
    params: {rho_inf: 0.8}
    label: "generalized-α ρ∞ = 0.8"
    vary: dt
    order: 2
  genalpha_0.25:
    integrator: generalized_alpha
    params: {rho_inf: 0.25}
    label: "generalized-α ρ∞ = 0.25"
    vary: dt
    order: 2
  genalpha_1:
    integrator: generalized_alpha
    params: {rho_inf: 1}
    label: "generalized-α ρ∞ = 1"
    vary: dt
    order: 2
  hht_0.8:
    integrator: hht
    params: {rho_inf: 0.8}
    label: "HHT ρ∞ = 0.8"
    vary: dt
    order: 2
  energy_momentum:
    integrator: energy_momentum
    params: {}
    label: "energy–momentum (discrete gradient)"
    vary: dt
    order: 2
  central:
    integrator: central_difference
    params: {safety: 0.9, dt_policy: cap}
    label: "central difference (0.9 Δt_crit cap)"
    vary: dt
    order: 2
  ida_o2:
    integrator: ida
    params: {max_order: 2}
    newton_scale: {default: 2, ringslot: 1}
    label: "IDA, max order 2"
    vary: rtol
    order: null
  ida_o5:
    integrator: ida
    params: {max_order: 5}
    newton_scale: {default: 2, ringslot: 1}
    label: "IDA, max order 5"
    vary: rtol
    order: null
  # Adaptive steps (docs/adaptive-steps.md): the error per unit step at IDA's relative
  # tolerances, with atol = rtol (absolute tolerances on the motion's scale, 1 m and 1 m/s: the
  # parachutes start at rest, u = v = 0, where IDA's atol_u = 1e-8 m would demand the first step's
  # velocity error to 1e-8 m/s and stopped the cross and the parafoil at t = 0 below min_dt), the
  # problem's dt0 the largest step. Their "order" is the slope of the error against rtol: 1 where
  # the global error follows the tolerance.
  genalpha_0_adaptive:
    integrator: generalized_alpha
    params: {rho_inf: 0}
    args: ["--adaptive"]
    atol_equals_rtol: true
    label: "generalized-α ρ∞ = 0, adaptive"
    vary: rtol
    order: null
  genalpha_0.5_adaptive:
    integrator: generalized_alpha
    params: {rho_inf: 0.5}
    args: ["--adaptive"]
    atol_equals_rtol: true
    label: "generalized-α ρ∞ = 0.5, adaptive"
    vary: rtol
    order: null
  cd_estimate:
    integrator: central_difference
    params: {dt_policy: free}
    args: ["--max-steps", "1"]  # one step: its init's power iteration gives dt_crit, omega_max, xi_max
    label: "central difference: Δt_crit estimate at t0"
    vary: dt
    order: null
