# The problems the studies run, per tier (quick: smoke meshes and short windows, CI runs it;
# full: the default meshes). For each: the parabench problem and its parameters (--set), the
# window [0, t_end], the output interval every run of the problem shares (a multiple of every
# step, so no step is cut to land on an output), the base step dt0 (levels dt0/2^k), IDA's
# tolerances, the QoIs that enter the tables, the probe whose time series gives the L2 error, and
# the reference: the known answers (verification problems) or a stated finer run (an integrator at
# dt0/level, and its convergence check at dt0/check_level), and the limits of one run: on the
# parachute problems a Newton-iteration limit (newton_limit, parabench --max-newton: a run that
# reaches it enters the tables as "newton_limit", the same on any machine under any load), with
# the CPU-time limit (cpu_limit, s) as a backstop at three times its value; on the verification
# problems, which finish in seconds, the CPU-time limit alone. The Newton limits are the CPU
# limits at the iteration costs measured here (cross 13-18 ms, parafoil 1.6-3.5 ms, ring-slot
# 13-29 ms per iteration on the default meshes; smoke: 1.3, 3.8, 12 ms). The reference runs get
# four times a level's limits. A tier's keys replace the problem's.
problems:
  sdof:
    kind: verification
    description: "linear oscillator, T = 1 s, undamped; QoI at t = 1.125 T, where both the phase and the amplitude error show; steps T/160 to T/1280, where every scheme is in its asymptotic range"
    set: {periods: 1.125}
    run_file: false  # a linear model: no structural mesh to write (the summary holds its QoIs)
    tiers:
      quick: {t_end: 1.125, output_every: 0.025, dt0: 0.00625, cpu_limit: 60}
      full: {t_end: 1.125, output_every: 0.025, dt0: 0.00625, cpu_limit: 300}
    levels: [1, 2, 4, 8]
    rtol: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6, 1.0e-7]
    qois: [u_end, period]
    order_qoi: u_end
    probe: null
    reference: known
  pendulum:
    kind: verification
    description: "60° pendulum on a stiff cable (EA = 1e8 N: the cable's stretch changes T by 2e-7), three periods, steps T/215 to T/1720"
    set: {axial_stiffness: 1.0e8}
    tiers:
      quick: {t_end: 6.4, output_every: 0.01, dt0: 0.01, cpu_limit: 60}
      full: {t_end: 6.4, output_every: 0.01, dt0: 0.01, cpu_limit: 300}
    levels: [1, 2, 4, 8]
    rtol: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6, 1.0e-7]
    qois: [period]
    order_qoi: period
    probe: bob
    reference: known
  cross:
    kind: parachute
    description: "cross canopy, opening from the folded state"
    tiers:
      quick: {set: {smoke: true}, t_end: 1.5, output_every: 0.05, dt0: 0.05, cpu_limit: 8, newton_limit: 6000, rtol: [1.0e-2, 1.0e-3, 1.0e-4],
              reference: {integrator: genalpha_0, level: 16, check_level: 8}}
      full: {set: {}, t_end: 2.0, output_every: 0.05, dt0: 0.05, cpu_limit: 60, newton_limit: 4500,
             reference: {integrator: genalpha_0, level: 16, check_level: 8}}
    levels: [1, 2, 4, 8]
    rtol: [1.0e-2, 1.0e-3, 1.0e-4, 1.0e-5]
    qois: [opening_time, peak_line_tension, descent_speed]
    probe: payload
    reference: {integrator: genalpha_0, level: 32, check_level: 16}
  parafoil:
    kind: parachute
    description: "ram-air parafoil, inflation from the cut pattern"
    tiers:
      quick: {set: {smoke: true}, t_end: 0.5, output_every: 0.02, dt0: 0.005, cpu_limit: 8, newton_limit: 2500, rtol: [1.0e-2, 1.0e-3, 1.0e-4],
              reference: {integrator: newmark_0.6, level: 16, check_level: 8}}
      full: {set: {}, t_end: 1.0, output_every: 0.02, dt0: 0.005, cpu_limit: 60, newton_limit: 25000,
             reference: {integrator: newmark_0.6, level: 16, check_level: 8}}
    levels: [1, 2, 4, 8]
    rtol: [1.0e-2, 1.0e-3, 1.0e-4, 1.0e-5]
    qois: [inflation_time, peak_riser_tension, glide_speed, glide_ratio]
    probe: payload
    reference: {integrator: newmark_0.6, level: 32, check_level: 16}
  ringslot:
    kind: parachute
    description: "ring-slot canopy, inflation from the folded bundle"
    tiers:
      quick: {set: {smoke: true}, t_end: 0.05, output_every: 0.004, dt0: 0.002, cpu_limit: 8, newton_limit: 1000, rtol: [1.0e-2, 1.0e-3, 1.0e-4],
              reference: {integrator: newmark_0.6, level: 16, check_level: 8}}
      # 150 s: the α runs of γ = 0.7 and ρ∞ = 0.5 take 40-60 s CPU (2 000-2 600 iterations) and
      # sat at a 60 s limit; the reference keeps its 240 s (10 000 iterations).
      full: {set: {}, t_end: 0.1, output_every: 0.004, dt0: 0.002, cpu_limit: 150, newton_limit: 6000,
             reference: {integrator: newmark_0.6, level: 16, check_level: 8, cpu_limit: 240, newton_limit: 10000}}
    levels: [1, 2, 4, 8]
    rtol: [1.0e-2, 1.0e-3, 1.0e-4, 1.0e-5]
    qois: [inflation_time, peak_line_tension, path_angle]
    probe: payload
    reference: {integrator: newmark_0.6, level: 32, check_level: 16}
  taut_string:
    kind: verification
    description: "a taut string of 40 cable elements, T = 100 N, mu = 0.01 kg/m, EA = 1e5 N: f1 = 50 Hz, axial waves at 3.2 km/s (stiff)"
    set: {}
    tiers:
      quick: {t_end: 0.04, output_every: 0.0002, dt0: 0.0001, cpu_limit: 60}
      full: {t_end: 0.1, output_every: 0.0002, dt0: 0.0001, cpu_limit: 300}
    levels: [1, 2, 4, 8]
    rtol: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6, 1.0e-7]
    qois: [frequency]
    order_qoi: frequency
    probe: null
    reference: known
