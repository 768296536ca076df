#!/usr/bin/python3
"""Runs the three parachute problems at their defaults and draws the paper's figures from them.

    /usr/bin/python3 studies/parachute_figures.py [--parabench build/src/app/parabench]
        [--runs studies/out] [--figures docs/figures] [--only cross,parafoil,ringslot] [--reuse]

For each problem: `parabench --problem NAME --out RUNS/NAME.h5` with the problem's default
integrator (its log in RUNS/NAME.log), then the figures (PNG, in FIGURES) that correspond to the
paper's Figs. 2-5 (cross), 6-9 (parafoil) and 10-14 (ring-slot), for each problem its opening
shock (NAME_opening_shock.png: the largest element tension of each cable group and the canopy's
taut / wrinkled / slack area fractions during the opening) and a canopy coloured by its major
principal stress (NAME_stress.png), and the observed numbers in RUNS/parachutes.json (the
numbers of the README's problems section).
--reuse skips a run whose run file exists with status "ok". Exits non-zero if a run fails.
Uses Debian's python3-numpy, python3-matplotlib and python3-h5py.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import render_snapshots  # noqa: E402

plt = None


def pyplot():
    global plt
    if plt is None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot

        plt = matplotlib.pyplot
    return plt


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


class Run:
    def __init__(self, path):
        with h5py.File(path, "r") as f:
            self.attrs = {k: text(v) for k, v in f["/run"].attrs.items()}
            self.probes = {}
            for name in f["/probes"]:
                g = f["/probes"][name]
                self.probes[name] = (np.asarray(g["t"][...]), np.asarray(g["x"][...]), np.asarray(g["v"][...]))
            self.snap_t = np.asarray(f["/snapshots/t"][...])
            self.snap_x = np.asarray(f["/snapshots/x"][...]) if len(self.snap_t) else None
            self.cable = np.asarray(f["/mesh/cable"][...], dtype=int)
            self.quad = np.asarray(f["/mesh/quad"][...], dtype=int)
            self.tri = np.asarray(f["/mesh/tri"][...], dtype=int)
            self.probe_node = {name: int(f["/probes"][name].attrs["node"]) for name in f["/probes"]}
            self.x0 = np.asarray(f["/mesh/x0"][...])
            self.stats = {k: np.asarray(f["/stats"][k][...]) for k in f["/stats"]}
            self.energy = {k: np.asarray(f["/energy"][k][...]) for k in f["/energy"]}

    def probe(self, name):
        return self.probes[name]

    def mean_velocity(self, name, t0, t1):
        t, _, v = self.probe(name)
        sel = (t >= t0) & (t <= t1)
        return v[sel].mean(axis=0)

    def position_at(self, name, time):
        t, x, _ = self.probe(name)
        return x[int(np.argmin(np.abs(t - time)))]


def run_problem(parabench, name, runs, reuse):
    out = os.path.join(runs, name + ".h5")
    log = os.path.join(runs, name + ".log")
    if reuse and os.path.exists(out):
        try:
            with h5py.File(out, "r") as f:
                if text(f["/run"].attrs["status"]) == "ok":
                    print("%s: reusing %s" % (name, out))
                    return out, open(log).read() if os.path.exists(log) else ""
        except (OSError, KeyError):
            pass
    print("%s: running parabench --problem %s ..." % (name, name), flush=True)
    start = time.time()
    with open(log, "w") as lf:
        code = subprocess.call([parabench, "--problem", name, "--out", out, "--force", "--quiet", "--summary",
                                os.path.splitext(out)[0] + ".summary.json"], stdout=lf, stderr=subprocess.STDOUT)
    print("%s: done in %.0f s (exit %d)" % (name, time.time() - start, code), flush=True)
    if code != 0:
        sys.exit("parachute_figures.py: parabench --problem %s failed (exit %d); see %s" % (name, code, log))
    return out, open(log).read()


def summary_row(log):
    """The summary table's row of a parabench log: steps, rejected, newton, factor, residuals, times."""
    lines = log.splitlines()
    for i, line in enumerate(lines):
        # the table's header (not the "integrator NAME: ..." parameter line, whose text may say "steps")
        if re.match(r"integrator\s+steps\s+rejected\s", line) and i + 1 < len(lines):
            f = lines[i + 1].split()
            return {"integrator": f[0], "steps": int(f[1]), "rejected": int(f[2]), "newton": int(f[3]),
                    "factorizations": int(f[4]), "residuals": int(f[5]), "t_assembly": float(f[6]),
                    "t_factor": float(f[7]), "t_solve": float(f[8]), "wall": float(f[9]),
                    "max_energy_error": float(f[10])}
    return {}


def probe_figure(run, names, out, title, quantity, components, marks=()):
    """One panel per probe: its position (quantity "x") or velocity ("v") components against t."""
    p = pyplot()
    fig, axes = p.subplots(len(names), 1, figsize=(7, 2.6 * len(names)), sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], names):
        t, x, v = run.probe(name)
        y = v if quantity == "v" else x
        for c in components:
            ax.plot(t, y[:, c], label=("v_" if quantity == "v" else "") + "xyz"[c])
        for m in marks:
            ax.axvline(m, color="0.7", lw=0.8, ls="--")
        ax.set_ylabel(name + (" velocity (m/s)" if quantity == "v" else " position (m)"))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    p.close(fig)


def velocity_figure(run, names, out, title, components=(0, 1, 2), marks=()):
    probe_figure(run, names, out, title, "v", components, marks)


def position_figure(run, names, out, title, components=(0, 2), marks=()):
    probe_figure(run, names, out, title, "x", components, marks)


def opening_shock(path, out, title, window):
    """The opening-shock figure of a run and its numbers: per cable group (/cables/groups) the
    largest element tension against t over [0, window] with its peak marked, and the membranes'
    taut / wrinkled / slack area fractions (/membranes/area_fraction). Returns {group: {peak
    within the window, its time, the run's peak and its time}}."""
    p = pyplot()
    with h5py.File(path, "r") as f:
        t = np.asarray(f["/cables/t"][...])
        groups = {name: np.asarray(g["max_tension"][...]) for name, g in f["/cables/groups"].items()}
        tm = np.asarray(f["/membranes/t"][...]) if "/membranes/area_fraction" in f else None
        frac = np.asarray(f["/membranes/area_fraction"][...]) if tm is not None else None
    fig, axes = p.subplots(1, 2, figsize=(11, 3.8))
    sel = t <= window
    numbers = {}
    for i, (name, n) in enumerate(sorted(groups.items())):
        k = int(np.argmax(np.where(sel, n, -np.inf)))
        kk = int(np.argmax(n))
        numbers[name] = {"peak_in_opening": float(n[k]), "t_peak_in_opening": float(t[k]),
                         "peak_of_run": float(n[kk]), "t_peak_of_run": float(t[kk])}
        axes[0].plot(t[sel], n[sel], color="C%d" % i, lw=1, label=name.replace("_", " "))
        axes[0].plot(t[k], n[k], "o", color="C%d" % i, ms=4)
        axes[0].annotate("%.3g N at %.3g s" % (n[k], t[k]), (t[k], n[k]), fontsize=7, xytext=(4, 4),
                         textcoords="offset points")
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("largest element tension (N)")
    axes[0].set_title("line tensions during the opening", fontsize=9)
    axes[0].grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    if frac is not None:
        ms = tm <= window
        for j, label in enumerate(("taut", "wrinkled", "slack")):
            axes[1].plot(tm[ms], frac[ms, j], label=label)
        axes[1].set_ylim(-0.02, 1.02)
        axes[1].set_ylabel("fraction of canopy area")
        axes[1].legend(fontsize=8)
    axes[1].set_xlabel("t (s)")
    axes[1].set_title("canopy state", fontsize=9)
    axes[1].grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    p.close(fig)
    return numbers


def shock_and_stress(name, label, figs, window, stress_times, **render_options):
    """The opening-shock and the stress-coloured canopy figures of a problem."""
    numbers = opening_shock(RUNPATH[name], figs[name + "_opening_shock"],
                            "%s: opening shock (largest cable tension per group) and canopy state" % label, window)
    render_snapshots.render(RUNPATH[name], stress_times, figs[name + "_stress"], columns=len(stress_times),
                            colour_by="stress", canopy_only=True, elev=35.0,
                            title="%s: major principal stress resultant σ1 (grey: slack; dark edges: wrinkled; "
                            "scale clipped at its 95th percentile)" % label, **render_options)
    return numbers


# --- cross ---------------------------------------------------------------------------------
def cross(run, figs):
    a = run.attrs
    t_control = float(a.get("problem.control_start", 20))
    op = float(a.get("problem.control_duration", 10))
    t, x, v = run.probe("payload")
    t_end = t[-1]
    vz_terminal = run.mean_velocity("payload", t_control - 5, t_control)
    ops = []
    for k in range(4):
        t0 = t_control + 2 * op * k
        vm = run.mean_velocity("payload", t0 + 0.5 * op, t0 + 2 * op)
        ops.append({"operation": k + 1, "t": [t0, t0 + 2 * op], "v_horizontal": [float(vm[0]), float(vm[1])],
                    "speed": float(math.hypot(vm[0], vm[1])),
                    "direction_deg": float(math.degrees(math.atan2(vm[1], vm[0])))})
    corners = [run.position_at("payload", t_control + 2 * op * k).tolist() for k in range(5)]
    numbers = {"terminal_velocity": float(vz_terminal[2]),
               "horizontal_velocity_before_control": float(math.hypot(vz_terminal[0], vz_terminal[1])),
               "operations": ops, "box_corners_xy": [[c[0], c[1]] for c in corners], "t_end": float(t_end)}
    # Fig. 2: opening; Fig. 5: during the first control operation.
    opening = [0.0] + [float(s) for s in a.get("problem.figure_opening_times", "0.3,0.5,0.7").split(",")]
    render_snapshots.render(RUNPATH["cross"], opening, figs["cross_fig2"], columns=4,
                            title="Cross canopy: opening (cf. paper Fig. 2)")
    render_snapshots.render(RUNPATH["cross"], [t_control + 0.5 * op, t_control + op, t_control + 1.5 * op],
                            figs["cross_fig5"], columns=3,
                            title="Cross canopy: first control operation (cf. paper Fig. 5)")
    velocity_figure(run, ["payload"], figs["cross_fig3"], "Cross canopy: payload velocity (cf. paper Fig. 3)",
                    marks=[t_control + 2 * op * k for k in range(5)])
    p = pyplot()
    fig = p.figure(figsize=(10, 4.5))
    ax = fig.add_subplot(1, 2, 1)
    ax.plot(x[:, 0], x[:, 1])
    for k, c in enumerate(corners):
        ax.plot(c[0], c[1], "o", color="C%d" % (k + 1))
        ax.annotate("t = %.0f s" % (t_control + 2 * op * k), (c[0], c[1]), fontsize=7)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.set_title("payload track (top view)", fontsize=9)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    ax3.plot(x[:, 0], x[:, 1], x[:, 2])
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    ax3.set_title("payload trajectory", fontsize=9)
    fig.suptitle("Cross canopy: payload trajectory (cf. paper Fig. 4)", fontsize=10)
    fig.tight_layout()
    fig.savefig(figs["cross_fig4"], dpi=110)
    p.close(fig)
    numbers["opening_shock"] = shock_and_stress("cross", "Cross canopy", figs, 5.0,
                                                [1.0, 3.0, t_control - 1, t_control + op])
    return numbers


# --- parafoil -------------------------------------------------------------------------------
def parafoil(run, figs):
    a = run.attrs
    t_flare = float(a.get("problem.flare_start", 45))
    flare = float(a.get("problem.flare_duration", 5))
    t, _, _ = run.probe("payload")
    glide = run.mean_velocity("payload", t_flare - 5, t_flare)
    after = run.mean_velocity("payload", t_flare + flare, t[-1])
    node_a_glide = run.mean_velocity("node_A", t_flare - 5, t_flare)
    node_a_after = run.mean_velocity("node_A", t_flare + flare, t[-1])
    steady_early = run.mean_velocity("payload", t_flare - 10, t_flare - 5)

    def describe(vm):
        return {"forward": float(vm[0]), "vertical": float(vm[2]), "speed": float(np.linalg.norm(vm)),
                "glide_ratio": float(vm[0] / -vm[2]) if vm[2] < 0 else float("inf")}

    numbers = {"glide": describe(glide), "glide_5s_earlier": describe(steady_early), "after_flare": describe(after),
               "node_A_glide": describe(node_a_glide), "node_A_after_flare": describe(node_a_after)}
    times = [float(s) for s in a.get("problem.figure_inflation_times", "0,0.5,1,2,3,5").split(",")]
    render_snapshots.render(RUNPATH["parafoil"], [0.0], figs["parafoil_fig6"], columns=1, mirror_y=True,
                            title="Parafoil: cut pattern\n(cf. paper Fig. 6)")
    render_snapshots.render(RUNPATH["parafoil"], times, figs["parafoil_fig7"], columns=3, mirror_y=True,
                            title="Parafoil: inflation from the cut pattern (cf. paper Fig. 7)")
    marks = [t_flare, t_flare + flare]
    position_figure(run, ["payload", "node_A"], figs["parafoil_fig8"],
                    "Parafoil: positions (cf. paper Fig. 8)", marks=marks)
    velocity_figure(run, ["payload", "node_A"], figs["parafoil_fig9"],
                    "Parafoil: velocities (cf. paper Fig. 9)", components=(0, 2), marks=marks)
    numbers["opening_shock"] = shock_and_stress("parafoil", "Parafoil", figs, 3.0, [0.3, 1.0, t_flare - 1],
                                                mirror_y=True)
    return numbers


# --- ring-slot ------------------------------------------------------------------------------
def line_loading(run, ea=0.207e9 * 9.29e-6, weight=20 * 9.81):
    """Which suspension lines load first: each line's tension impulse (the integral of its largest
    element tension over the snapshots) until the lines' total tension first reaches the payload's
    weight, averaged over the lines whose skirt end starts above / below the bundle axis. A line is
    the cable chain from the confluence (the node with 29 cables) to the canopy; its elements start
    at their cut length (their distance in /mesh/x0 is the cut length)."""
    apex = run.probe_node["node_A"]
    canopy = set(np.unique(run.quad.ravel()).tolist())
    cab = run.cable
    degree = np.bincount(cab.ravel(), minlength=run.x0.shape[0])
    conf = int(np.nonzero(degree == 29)[0][0])
    adjacent = {}
    for k, (a, b) in enumerate(cab):
        adjacent.setdefault(int(a), []).append((int(b), k))
        adjacent.setdefault(int(b), []).append((int(a), k))
    lines = []
    for nxt, k in adjacent[conf]:
        chain, prev, cur = [k], conf, nxt
        while cur not in canopy and len(adjacent[cur]) == 2:
            cur2, k2 = [(q, kk) for q, kk in adjacent[cur] if q != prev][0]
            prev, cur = cur, cur2
            chain.append(k2)
        if cur in canopy:
            lines.append((cur, chain))
    length0 = {k: np.linalg.norm(run.x0[cab[k][1]] - run.x0[cab[k][0]]) for _, ch in lines for k in ch}
    xs0 = run.snap_x[0]
    z = np.array([xs0[n][2] - xs0[apex][2] for n, _ in lines])
    impulse = np.zeros(len(lines))
    loaded_at, t_prev = None, 0.0
    for ts, xs in zip(run.snap_t, run.snap_x):
        tension = np.zeros(len(lines))
        for i, (_, chain) in enumerate(lines):
            for k in chain:
                l0 = length0[k]
                l = np.linalg.norm(xs[cab[k][1]] - xs[cab[k][0]])
                if l > l0:  # Green strain, St Venant-Kirchhoff: N = EA E l / l0
                    tension[i] = max(tension[i], ea * (l * l - l0 * l0) / (2 * l0 * l0) * l / l0)
        impulse += tension * (ts - t_prev)
        t_prev = ts
        if tension.sum() >= weight:
            loaded_at = float(ts)
            break
    return {"lines": len(lines), "loaded_at": loaded_at,
            "upper_mean_impulse": float(impulse[z > 1e-9].mean()),
            "lower_mean_impulse": float(impulse[z < -1e-9].mean())}


def pressure_share(run):
    """The canopy's projected area at the last snapshot (|sum of the quadrilaterals' vector areas|)
    and the share of the weight its pressure carries there (problem.descent_pressure: the pressure
    once the reference flight has reached its terminal speed)."""
    quad = run.quad
    xs = run.snap_x[-1]
    a, b, c, d = (xs[quad[:, i]] for i in range(4))
    area = float(np.linalg.norm(0.5 * np.cross(c - a, d - b).sum(axis=0)))
    weight = float(run.attrs["problem.total_mass"]) * 9.81
    return {"final_projected_area": area,
            "pressure_share_of_weight": float(run.attrs["problem.descent_pressure"]) * area / weight}


def ringslot(run, figs):
    t, x, v = run.probe("payload")
    angle = np.degrees(np.arctan2(-v[:, 2], np.abs(v[:, 0])))

    def first(cond):
        idx = np.nonzero(cond)[0]
        return float(t[idx[0]]) if len(idx) else None

    # Inflation: the canopy's width across the axis (payload → apex), from the snapshots.
    widths = []
    if run.snap_x is not None and "node_A" in run.probes:
        apex, payload = run.probe_node["node_A"], run.probe_node["payload"]
        canopy = np.unique(run.quad.ravel()) if len(run.quad) else np.unique(run.tri.ravel())
        for xs in run.snap_x:
            axis = xs[apex] - xs[payload]
            axis /= np.linalg.norm(axis)
            rel = xs[canopy] - xs[apex]
            radial = rel - np.outer(rel @ axis, axis)
            widths.append(2 * np.linalg.norm(radial, axis=1).max())
    widths = np.asarray(widths)
    inflation = None
    if len(widths):
        wmax = widths.max()
        idx = np.nonzero(widths >= 0.9 * wmax)[0]
        inflation = float(run.snap_t[idx[0]]) if len(idx) else None
    numbers = {"inflation_time_90pct_width": inflation,
               "line_loading": line_loading(run),
               "max_width": float(widths.max()) if len(widths) else None,
               "path_angle_45deg_at": first(angle >= 45), "path_angle_80deg_at": first(angle >= 80),
               "final_velocity": v[-1].tolist(), "final_descent_speed": float(-v[-1, 2]),
               **pressure_share(run),
               "initial_velocity": v[0].tolist()}
    seq1 = [0.03 * k for k in range(1, 17)]
    seq2 = [0.51 + 0.03 * k for k in range(16)]
    render_snapshots.render(RUNPATH["ringslot"], [0.0], figs["ringslot_fig10"], columns=1,
                            title="Ring-slot: folded bundle\n(cf. paper Fig. 10)")
    render_snapshots.render(RUNPATH["ringslot"], seq1, figs["ringslot_fig11"], columns=8, payload_fixed=True,
                            follow=False, title="Ring-slot: inflation 0.03-0.48 s, payload fixed (cf. paper Fig. 11)")
    render_snapshots.render(RUNPATH["ringslot"], seq2, figs["ringslot_fig12"], columns=8, payload_fixed=True,
                            follow=False, title="Ring-slot: inflation 0.51-0.96 s, payload fixed (cf. paper Fig. 12)")
    velocity_figure(run, ["payload", "node_A"], figs["ringslot_fig13"],
                    "Ring-slot: velocities (cf. paper Fig. 13)", components=(0, 2))
    render_snapshots.render(RUNPATH["ringslot"], [float(run.snap_t[-1])], figs["ringslot_fig14"], columns=1,
                            title="Ring-slot: final shape (cf. paper Fig. 14)")
    numbers["opening_shock"] = shock_and_stress("ringslot", "Ring-slot", figs, 0.6,
                                                [0.06, 0.12, 0.3, float(run.snap_t[-1])])
    return numbers


PROBLEMS = {"cross": (cross, ["fig2", "fig3", "fig4", "fig5", "opening_shock", "stress"]),
            "parafoil": (parafoil, ["fig6", "fig7", "fig8", "fig9", "opening_shock", "stress"]),
            "ringslot": (ringslot, ["fig10", "fig11", "fig12", "fig13", "fig14", "opening_shock", "stress"])}
RUNPATH = {}


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parabench", default=os.path.join(root, "build", "src", "app", "parabench"))
    ap.add_argument("--runs", default=os.path.join(root, "studies", "out"))
    ap.add_argument("--figures", default=os.path.join(root, "docs", "figures"))
    ap.add_argument("--only", default=",".join(PROBLEMS))
    ap.add_argument("--reuse", action="store_true")
    a = ap.parse_args()
    names = [n for n in a.only.split(",") if n]
    for n in names:
        if n not in PROBLEMS:
            sys.exit("parachute_figures.py: --only: unknown problem '%s' (expected %s)" % (n, ", ".join(PROBLEMS)))
    if not os.access(a.parabench, os.X_OK):
        sys.exit("parachute_figures.py: %s is not an executable (run scripts/setup.sh first)" % a.parabench)
    os.makedirs(a.runs, exist_ok=True)
    os.makedirs(a.figures, exist_ok=True)
    results_path = os.path.join(a.runs, "parachutes.json")
    results = json.load(open(results_path)) if os.path.exists(results_path) else {}
    for n in names:
        path, log = run_problem(a.parabench, n, a.runs, a.reuse)
        RUNPATH[n] = path
        run = Run(path)
        fn, fig_names = PROBLEMS[n]
        figs = {"%s_%s" % (n, f): os.path.join(a.figures, "%s_%s.png" % (n, f)) for f in fig_names}
        numbers = fn(run, figs)
        numbers["run"] = summary_row(log)
        summary = os.path.splitext(path)[0] + ".summary.json"
        if os.path.exists(summary):  # CPU time: the number that does not depend on the machine's load
            numbers["run"]["cpu"] = json.load(open(summary)).get("timing", {}).get("cpu")
        numbers["parameters"] = {k: v for k, v in run.attrs.items() if k.startswith("problem.")
                                 or k.startswith("integrator.") or k.startswith("run.")}
        results[n] = numbers
        print("%s: %s" % (n, json.dumps({k: v for k, v in numbers.items() if k != "parameters"})), flush=True)
        for f in figs.values():
            print("  wrote " + os.path.relpath(f, root))
    with open(results_path, "w") as f:
        json.dump(results, f, indent=2)
    print("wrote " + os.path.relpath(results_path, root))


if __name__ == "__main__":
    main()
