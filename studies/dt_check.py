#!/usr/bin/python3
"""Time-step check of a problem's default: runs it at its default step and at half of it and
compares the probes.

    /usr/bin/python3 studies/dt_check.py --problem parafoil [--t-end 60] [--times 20,40,60]
        [--factor 0.5] [--parabench build/src/app/parabench] [--runs studies/out/dt_check]
        [--set NAME=VALUE ...]

Both runs use the problem's default integrator and parameters (plus --set); the second has
--dt = factor x the first run's step (read from its run file, /run attrs run.dt). For every probe
it prints the position and velocity of both runs at the given times (nearest output) and their
differences, and the largest velocity difference over the common outputs. A default step is
converged for a quantity when halving it changes that quantity by less than what is reported.
Exits non-zero if a run fails. Uses Debian's python3-numpy and python3-h5py.
"""
import argparse
import os
import subprocess
import sys

import h5py
import numpy as np


def run(parabench, problem, out, extra):
    log = out[:-3] + ".log"
    with open(log, "w") as lf:
        code = subprocess.call([parabench, "--problem", problem, "--out", out, "--force", "--quiet"] + extra, stdout=lf,
                               stderr=subprocess.STDOUT)
    if code != 0:
        sys.exit("dt_check.py: parabench --problem %s %s failed (exit %d); see %s" % (problem, " ".join(extra), code,
                                                                                        log))
    with h5py.File(out, "r") as f:
        attrs = dict(f["/run"].attrs)
        probes = {n: (f["/probes"][n]["t"][...], f["/probes"][n]["x"][...], f["/probes"][n]["v"][...])
                  for n in f["/probes"]}
    return float(attrs["run.dt"]), probes


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", required=True)
    ap.add_argument("--t-end", type=float)
    ap.add_argument("--times", default="")
    ap.add_argument("--factor", type=float, default=0.5)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--parabench", default=os.path.join(root, "build", "src", "app", "parabench"))
    ap.add_argument("--runs", default=os.path.join(root, "studies", "out", "dt_check"))
    a = ap.parse_args()
    if not 0 < a.factor < 1:
        sys.exit("dt_check.py: --factor must be in (0, 1), got %g" % a.factor)
    if not os.access(a.parabench, os.X_OK):
        sys.exit("dt_check.py: %s is not an executable (run scripts/setup.sh first)" % a.parabench)
    os.makedirs(a.runs, exist_ok=True)
    extra = ["--snapshot-every", "0"]
    for s in a.set:
        extra += ["--set", s]
    if a.t_end is not None:
        extra += ["--t-end", repr(a.t_end)]
    dt, coarse = run(a.parabench, a.problem, os.path.join(a.runs, a.problem + "_dt.h5"), extra)
    dt2 = a.factor * dt
    _, fine = run(a.parabench, a.problem, os.path.join(a.runs, a.problem + "_dt_fine.h5"),
                  extra + ["--dt", repr(dt2)])
    print("%s: dt = %g s against %g s" % (a.problem, dt, dt2))
    for name, (t, x, v) in coarse.items():
        tf, xf, vf = fine[name]
        times = [float(s) for s in a.times.split(",") if s] or [float(t[len(t) // 2]), float(t[-1])]
        for tt in times:
            i, j = int(np.argmin(np.abs(t - tt))), int(np.argmin(np.abs(tf - tt)))
            print("  %-8s t = %7.3f s  x %s / %s (|dx| %.3g m)  v %s / %s (|dv| %.3g m/s)" % (
                name, t[i], np.round(x[i], 4), np.round(xf[j], 4), np.linalg.norm(x[i] - xf[j]),
                np.round(v[i], 4), np.round(vf[j], 4), np.linalg.norm(v[i] - vf[j])))
        n = min(len(t), len(tf))
        common = np.abs(t[:n] - tf[:n]) < 1e-9
        if common.any():
            dv = np.linalg.norm(v[:n][common] - vf[:n][common], axis=1)
            k = int(np.argmax(dv))
            print("  %-8s largest |dv| over the outputs: %.3g m/s at t = %.3f s" % (name, dv[k], t[:n][common][k]))


if __name__ == "__main__":
    main()
