#!/usr/bin/python3
"""Plots of a parabench run file (layout: docs/run-file.md), as PNG.

    studies/plot_run.py RUN.h5 [--out DIR]

Writes into DIR (default: the run file's folder), named after the run file's stem:
  STEM_position.png    position x, y, z of every probe (payload, node_A, ...) against time
  STEM_velocity.png    velocity of every probe against time
  STEM_trajectory.png  x-z and x-y paths of every probe
  STEM_energy.png      the energy ledger KE, SE, W_ext, W_drag, W_damp, W_act, balance, and
                       the relative energy error
  STEM_newton.png      Newton iterations (and factorizations) per output interval
  STEM_tension.png     per cable group (/cables/groups): the largest element tension and, for a
                       line group, the tension at each line's ends (thin), against time
  STEM_membrane_state.png  fractions of the membrane area taut, wrinkled and slack
The last two are written when the run has cable groups or membranes.
Exits non-zero with a message on a missing or unreadable file or a file without the run groups.
Uses Debian's python3-numpy, python3-matplotlib (Agg backend) and python3-h5py.
"""
import argparse
import os
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit("plot_run.py: error: %s (apt-get install python3-numpy python3-h5py python3-matplotlib)" % e)

plt = None  # matplotlib.pyplot, imported once the file has been checked (it is slow to load)


def load_pyplot():
    global plt
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    plt = matplotlib.pyplot

REQUIRED = ["/run", "/probes", "/stats", "/energy"]
LEDGER = ["KE", "SE", "W_ext", "W_drag", "W_damp", "W_act", "balance"]


def fail(message):
    print("plot_run.py: error: " + message, file=sys.stderr)
    sys.exit(1)


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def series(group, name, path):
    if name not in group:
        fail("%s has no dataset %s/%s" % (path, group.name, name))
    return np.asarray(group[name][...])


def title_of(f):
    a = f["/run"].attrs
    parts = []
    for key in ("problem", "integrator"):
        if key in a:
            parts.append("%s %s" % (key, text(a[key])))
    if "status" in a:
        parts.append("status %s" % text(a["status"]))
    return ", ".join(parts)


def probes_of(f, path):
    names = sorted(f["/probes"].keys())
    if not names:
        fail("%s has no probes in /probes" % path)
    out = []
    for name in names:
        g = f["/probes"][name]
        t, x, v = series(g, "t", path), series(g, "x", path), series(g, "v", path)
        if x.ndim != 2 or x.shape[1] != 3 or v.shape != x.shape or t.shape[0] != x.shape[0]:
            fail("%s: /probes/%s has inconsistent shapes t %s, x %s, v %s" % (path, name, t.shape, x.shape, v.shape))
        out.append((name, t, x, v))
    return out


def plot_components(probes, which, unit, title, file):
    fig, axes = plt.subplots(3, len(probes), figsize=(4.5 * len(probes), 7.5), sharex=True, squeeze=False)
    for col, (name, t, x, v) in enumerate(probes):
        data = x if which == "position" else v
        for row, comp in enumerate("xyz"):
            ax = axes[row][col]
            ax.plot(t, data[:, row], lw=1.2)
            ax.set_ylabel("%s %s (%s)" % (which[0], comp, unit) if which == "velocity" else "%s (%s)" % (comp, unit))
            ax.grid(True, alpha=0.3)
            if row == 0:
                ax.set_title(name)
        axes[2][col].set_xlabel("t (s)")
    fig.suptitle("%s: %s" % (which, title))
    fig.tight_layout()
    fig.savefig(file, dpi=100)
    plt.close(fig)


def plot_trajectory(probes, title, file):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.8))
    for name, t, x, v in probes:
        for ax, (i, j, label) in zip(axes, [(0, 2, "x-z"), (0, 1, "x-y")]):
            line, = ax.plot(x[:, i], x[:, j], lw=1.2, label=name)
            ax.plot(x[:1, i], x[:1, j], "o", color=line.get_color(), ms=4)
            ax.set_title(label + " (o: start)")
    for ax, (a, b) in zip(axes, [("x", "z"), ("x", "y")]):
        ax.set_xlabel(a + " (m)")
        ax.set_ylabel(b + " (m)")
        ax.grid(True, alpha=0.3)
        ax.axis("equal")
        ax.legend(fontsize="small")
    fig.suptitle("trajectory: " + title)
    fig.tight_layout()
    fig.savefig(file, dpi=100)
    plt.close(fig)


def plot_energy(f, path, title, file):
    e = f["/energy"]
    t = series(e, "t", path)
    fig, (ax, ax_err) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for name in LEDGER:
        y = series(e, name, path)
        ax.plot(t, y, lw=2.0 if name == "balance" else 1.2, ls="--" if name == "balance" else "-", label=name)
    ax.set_ylabel("energy (J)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", ncol=2)
    err = series(e, "error", path) if "error" in e else np.full_like(t, np.nan)
    finite = np.isfinite(err) & (err > 0)
    if finite.any():
        ax_err.semilogy(t[finite], err[finite], lw=1.2)
    ax_err.set_ylabel("|balance| / scale")
    ax_err.set_xlabel("t (s)")
    ax_err.grid(True, alpha=0.3)
    fig.suptitle("energy ledger: " + title)
    fig.tight_layout()
    fig.savefig(file, dpi=100)
    plt.close(fig)


def plot_newton(f, path, title, file):
    s = f["/stats"]
    t = series(s, "t", path)
    newton = series(s, "newton_iters", path)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.step(t, newton, where="pre", lw=1.2, label="Newton iterations")
    if "factorizations" in s:
        ax.step(t, series(s, "factorizations", path), where="pre", lw=1.0, ls="--", label="factorizations")
    if "rejected" in s:
        rej = series(s, "rejected", path)
        if rej.any():
            ax.step(t, rej, where="pre", lw=1.0, ls=":", label="rejected attempts")
    ax.set_xlabel("t (s), end of the output interval")
    ax.set_ylabel("per output interval")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle("solver work: " + title)
    fig.tight_layout()
    fig.savefig(file, dpi=100)
    plt.close(fig)


def plot_tension(f, path, title, file):
    c = f["/cables"]
    t = series(c, "t", path)
    groups = c["groups"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, name in enumerate(groups):
        g = groups[name]
        color = "C%d" % (i % 10)
        ax.plot(t, series(g, "max_tension", path), lw=1.6, color=color, label=name + " (largest element)")
        if "end_tension" in g:
            ends = series(g, "end_tension", path)
            ax.plot(t, ends, lw=0.5, color=color, alpha=0.35)
            ax.plot([], [], lw=0.5, color=color, alpha=0.6, label=name + " (line ends)")
        if "peak_time" in g.attrs and np.isfinite(g.attrs["peak_time"]):
            ax.plot([g.attrs["peak_time"]], [g.attrs["peak_tension"]], "o", color=color, ms=4)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tension (N)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle("cable tensions: " + title)
    fig.tight_layout()
    fig.savefig(file, dpi=100)
    plt.close(fig)


def plot_membrane_state(f, path, title, file):
    m = f["/membranes"]
    t = series(m, "t", path)
    frac = series(m, "area_fraction", path)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.stackplot(t, frac[:, 0], frac[:, 1], frac[:, 2], labels=("taut", "wrinkled", "slack"),
                 colors=("C2", "C1", "C7"), alpha=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("fraction of the membrane area")
    ax.set_ylim(0, 1)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="lower right")
    fig.suptitle("membrane state: " + title)
    fig.tight_layout()
    fig.savefig(file, dpi=100)
    plt.close(fig)


def main(argv):
    p = argparse.ArgumentParser(description="Plots of a parabench HDF5 run file, as PNG.")
    p.add_argument("run", help="the run file (RUN.h5)")
    p.add_argument("--out", help="folder for the PNG files (default: the run file's folder)")
    args = p.parse_args(argv)

    path = args.run
    if not os.path.isfile(path):
        fail("no such file: %s" % path)
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        fail("cannot open %s as HDF5: %s" % (path, e))
    with f:
        missing = [g for g in REQUIRED if g not in f]
        if missing:
            fail("%s has no group %s (not a parabench run file?)" % (path, ", ".join(missing)))
        out = args.out or os.path.dirname(os.path.abspath(path))
        os.makedirs(out, exist_ok=True)
        stem = os.path.splitext(os.path.basename(path))[0]
        title = title_of(f)
        probes = probes_of(f, path)
        for g in ("/stats", "/energy"):
            for name in ("t",) + (("newton_iters",) if g == "/stats" else tuple(LEDGER)):
                if name not in f[g]:
                    fail("%s has no dataset %s/%s" % (path, g, name))
        load_pyplot()
        files = {k: os.path.join(out, "%s_%s.png" % (stem, k))
                 for k in ("position", "velocity", "trajectory", "energy", "newton")}
        plot_components(probes, "position", "m", title, files["position"])
        plot_components(probes, "velocity", "m/s", title, files["velocity"])
        plot_trajectory(probes, title, files["trajectory"])
        plot_energy(f, path, title, files["energy"])
        plot_newton(f, path, title, files["newton"])
        if "/cables/groups" in f and len(f["/cables/groups"]) > 0:
            files["tension"] = os.path.join(out, "%s_tension.png" % stem)
            plot_tension(f, path, title, files["tension"])
        if "/membranes/area_fraction" in f and "/mesh/tri" in f and \
                len(f["/mesh/tri"]) + len(f["/mesh/quad"]) > 0:
            files["membrane_state"] = os.path.join(out, "%s_membrane_state.png" % stem)
            plot_membrane_state(f, path, title, files["membrane_state"])
    for k in files:
        print(files[k])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
