# Work–precision: CPU time and factorizations against QoI error for every integrator over its
# levels (the Δt-convergence runs), per problem; log–log figures and the cost to reach 1 % and
# 0.1 % error in each QoI.
study: work_precision
title: "Work–precision"
problems: [sdof, pendulum, cross, parafoil, ringslot]
integrators: [newmark_0.5, newmark_0.6, genalpha_0, genalpha_0.5, genalpha_0.8, hht_0.8, energy_momentum, central, ida_o2, ida_o5, genalpha_0_adaptive, genalpha_0.5_adaptive]
targets: [0.01, 0.001]
