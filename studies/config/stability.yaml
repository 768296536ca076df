# Stability stress test: for every integrator on every problem, the largest step Δt = f·dt0 that
# completes the problem's window (status ok: no Newton or cut-back failure, no blow-up), found by
# doubling f from 1 (halving if dt0 fails) and then bisecting the bracket geometrically to
# `resolution`; the failure mode at the smallest failing step. Central difference (dt_policy
# free, so that it may step above its limit) starts at its own Δt_crit estimate, and its trials
# use the shorter window cd_t_end (thousands of explicit steps). A search is bounded above by
# max_factor and by t_end / 8 (at least eight steps in the window). Output only at the end: an
# output interval would cap the step. A trial's limits: newton_limit (parachute problems; the
# CPU limit then a backstop at three times) or cpu_limit, as in problems.yaml.
study: stability
title: "Stability: the largest step that completes the window"
problems: [pendulum, taut_string, cross, parafoil, ringslot]
integrators: [newmark_0.5, newmark_0.6, genalpha_0, genalpha_0.5, genalpha_0.8, hht_0.8, energy_momentum, central]
integrator_params:
  central: {dt_policy: free}
labels:
  central: "central difference (dt_policy free)"
resolution: 0.05
max_factor: 64
min_factor: 0.015625
# The quick tier (CI) checks the workflow end to end: a coarser bisection, a smaller bracket.
quick: {resolution: 0.25, max_factor: 8, min_factor: 0.125}
windows:
  quick:
    pendulum: {t_end: 3.2, cpu_limit: 10}
    taut_string: {t_end: 0.04, cpu_limit: 10}
    cross: {set: {smoke: true}, t_end: 1.0, cd_t_end: 0.05, cpu_limit: 10, newton_limit: 8000}
    parafoil: {set: {smoke: true}, t_end: 0.3, cd_t_end: 0.02, cpu_limit: 10, newton_limit: 3000}
    ringslot: {set: {smoke: true}, t_end: 0.04, cd_t_end: 0.004, cpu_limit: 10, newton_limit: 1000}
  # The parachute windows cover the start of the opening / inflation, where the blow-ups happen
  # (every failure of the Δt-convergence study's full tier happened before t = 0.06 s).
  full:
    pendulum: {t_end: 6.4, cpu_limit: 60}
    taut_string: {t_end: 0.1, cpu_limit: 60}
    cross: {t_end: 0.5, cd_t_end: 0.05, cpu_limit: 40, newton_limit: 3000}
    parafoil: {t_end: 0.5, cd_t_end: 0.05, cpu_limit: 40, newton_limit: 15000}
    ringslot: {t_end: 0.03, cd_t_end: 0.005, cpu_limit: 40, newton_limit: 1600}
