# Δt convergence: every integrator at dt0, dt0/2, dt0/4, dt0/8 (IDA over its tolerance levels) on
# each problem's window; QoI errors against the reference, observed orders fitted, and on the
# verification problems the orders checked against theory (within ±0.1).
study: dt_convergence
title: "Δt convergence"
problems: [sdof, pendulum, cross, parafoil, ringslot]
integrators: [newmark_0.5, newmark_0.6, genalpha_0, genalpha_0.5, genalpha_0.8, hht_0.8, energy_momentum, central, ida_o2, ida_o5, genalpha_0_adaptive, genalpha_0.5_adaptive]
order_tolerance: 0.1
