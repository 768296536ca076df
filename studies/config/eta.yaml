# η (mass-proportional damping): the peak of each problem's η(t) ramp over a decade either side
# of its default, and the ramp length halved and doubled, each run with the problem's default
# integrator at its default step on a window that reaches past the end of the ramp where the
# schedule allows it: opening / inflation time, peak line tension, the payload's speed at the end
# and, in the full tier, its mean over the window's last 5 s (speed_mean_over): after the ramp it
# must not depend on η, so the full windows run on to a steady descent (the cross 20 s; the
# parafoil 30 s, past the trim of its lines over 5–20 s), whether the run completes, and its
# cost. Deviations are relative to the problem's default η ("eta_x1").
# Defaults: cross η = 300 1/s held 1 s, ramped to 0 over 2 s; parafoil η = 500 → 0.01 1/s
# geometrically over 5 s; ring-slot η = 0.05 1/s held 3 s, to 0 at 4 s (its window ends long
# before: the ramp is not varied there and the speed is read at the window's end).
# Quick tier: the smoke meshes, and the cross and parafoil ramps shortened (common) so that the
# short window reaches past them.
study: eta
title: "η: mass-proportional damping ramp"
problems: [cross, parafoil, ringslot]
integrators: {cross: genalpha_0, parafoil: newmark_0.6, ringslot: newmark_0.6}
baseline: eta_x1
windows:
  quick: {cross: 1.0, parafoil: 0.5, ringslot: 0.05}
  full: {cross: 20, parafoil: 30, ringslot: 0.1}
speed_mean_over:
  full: {cross: 5.0, parafoil: 5.0}
cpu_limits:
  quick: {cross: 20, parafoil: 20, ringslot: 20}
  full: {cross: 300, parafoil: 300, ringslot: 120}
newton_limits:  # the CPU limits at the problems' iteration costs (problems.yaml)
  quick: {cross: 15000, parafoil: 6000, ringslot: 2000}
  full: {cross: 20000, parafoil: 100000, ringslot: 5000}
common:
  quick:
    cross: {eta_hold: 0.3, eta_ramp: 0.4}
    parafoil: {eta_ramp: 0.3}
variants:
  cross:
    eta_x0.1: {set: {eta: 30}}
    eta_x0.3: {set: {eta: 100}}
    eta_x1: {set: {eta: 300}}
    eta_x3: {set: {eta: 1000}}
    eta_x10: {set: {eta: 3000}}
    ramp_x0.5: {set: {eta_ramp: 1.0}, tiers: {quick: {set: {eta_ramp: 0.2}}}}
    ramp_x2: {set: {eta_ramp: 4.0}, tiers: {quick: {set: {eta_ramp: 0.6}, t_end: 1.0}}}
  parafoil:
    eta_x0.1: {set: {eta: 50}}
    eta_x0.3: {set: {eta: 150}}
    eta_x1: {set: {eta: 500}}
    eta_x3: {set: {eta: 1500}}
    eta_x10: {set: {eta: 5000}}
    ramp_x0.5: {set: {eta_ramp: 2.5}, tiers: {quick: {set: {eta_ramp: 0.15}}}}
    ramp_x2: {set: {eta_ramp: 10.0}, tiers: {quick: {set: {eta_ramp: 0.45}, t_end: 0.5}}}
  ringslot:
    eta_x0.1: {set: {eta: 0.005}}
    eta_x0.3: {set: {eta: 0.015}}
    eta_x1: {set: {eta: 0.05}}
    eta_x3: {set: {eta: 0.15}}
    eta_x10: {set: {eta: 0.5}}
