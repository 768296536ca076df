# α (the paper's Newmark parameter, Newmark's γ, with β = ¼(½ + γ)²) and, for comparison,
# generalized-α over ρ∞: on each problem's window at its default step (level 1: dt0), does the
# run complete, steps and rejected steps, Newton iterations per step, CPU time, the numerical
# dissipation (from the ledger), the QoI deviation from the problem's reference. Beside it, on
# the linear oscillator, the spectral radius, algorithmic damping ratio and period error measured
# by stepping the integrator (parabench_spectral) against their closed forms, at Ω = ω dt0 of
# the sdof level and of the problems' highest frequencies.
study: alpha
title: "α (Newmark γ) and ρ∞: how much numerical damping each problem needs"
problems: [cross, parafoil, ringslot]
integrators: [newmark_0.5, newmark_0.55, newmark_0.6, newmark_0.7, newmark_0.8, newmark_1.0,
              genalpha_0, genalpha_0.25, genalpha_0.5, genalpha_0.8, genalpha_1]
level: 1
# Ω = ω Δt of the spectral table.
omega_h: [0.05, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0]
