# Energy error: the energy ledger of every integrator at its default step (level 1: dt0, IDA at
# its middle tolerance): the largest balance error, the numerical dissipation over the window
# (the work the scheme removes), the time where the error peaks; energy-vs-time figures.
study: energy_error
title: "Energy error"
problems: [sdof, pendulum, cross, parafoil, ringslot]
integrators: [newmark_0.5, newmark_0.6, genalpha_0, genalpha_0.5, genalpha_0.8, hht_0.8, energy_momentum, central, ida_o2, ida_o5, genalpha_0_adaptive, genalpha_0.5_adaptive]
level: 1
