#!/usr/bin/python3
"""Aggregates one study of one tier from its runs' summaries and run files into
studies/results/<tier>/<study>/: Markdown tables (<study>.md), CSV and LaTeX per table, PNG
figures, and a machine-readable <study>.json. Called by the Snakefile:

  /usr/bin/python3 studies/aggregate.py --tier quick --study dt_convergence
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from engine import analysis as A  # noqa: E402
from engine import config as C  # noqa: E402
from engine import results as R  # noqa: E402
from engine.tables import Table, fmt, stamp, write_tables  # noqa: E402


class Study:
    """A study's configuration and its runs' summaries."""

    def __init__(self, name, tier):
        self.name, self.tier = name, tier
        self.cfg = C.load_yaml(f"{name}.yaml")
        self.problems = C.load_yaml("problems.yaml")["problems"]
        self.integrators = C.load_yaml("integrators.yaml")["integrators"]
        self.runs = C.study_runs(name, tier)
        self.summaries = {k: R.summary(k) for k in self.runs}
        self.out = os.path.join(C.HERE, "results", tier, name)
        os.makedirs(self.out, exist_ok=True)

    def label(self, integ):
        """An integrator's label; a study that runs it with other parameters names them (labels:)."""
        return (self.cfg.get("labels") or {}).get(integ) or self.integrators[integ]["label"]

    def levels(self, problem, integ):
        return C.levels_of(self.problems, self.integrators, problem, integ, self.tier)

    def setting(self, problem, key):
        """A problem's setting in this study's tier (problems.yaml, the tier's value first)."""
        return C.problem_tier(self.problems, problem, self.tier)[1].get(key)

    def key(self, problem, integ, level):
        return f"{self.tier}/{problem}/{integ}/{level}"

    def reference(self, problem):
        """(reference summary, its key, check summary) of a parachute problem; Nones for known answers."""
        ref = self.setting(problem, "reference")
        if ref == "known":
            return None, None, None
        k = self.key(problem, ref["integrator"], f"dt{ref['level']}")
        c = self.key(problem, ref["integrator"], f"dt{ref['check_level']}")
        return self.summaries[k], k, self.summaries[c]

    def qoi_error(self, problem, summary, q):
        ref, _, _ = self.reference(problem)
        if self.setting(problem, "reference") != "known" and (ref is None or not A.completed(ref)):
            return None
        return A.qoi_error(summary, q, ref)

    def probe_error(self, problem, key):
        name = self.problems[problem].get("probe")
        _, ref_key, _ = self.reference(problem)
        if not name or ref_key is None or not A.completed(self.summaries[key]):
            return None
        if not A.completed(self.summaries[ref_key]):
            return None
        a, b = R.probe(key, name), R.probe(ref_key, name)
        if a is None or b is None:
            return None
        return A.l2_probe_error(a[0], a[1], b[0], b[1])

    def step_of(self, problem, integ, level):
        """The step a level stands for (s): the requested step, central difference's effective
        one where capped; for a tolerance level, rtol."""
        run = self.runs[self.key(problem, integ, level)]
        if run.rtol is not None:
            return run.rtol
        if self.integrators[integ]["integrator"] == "central_difference":
            eff = A.effective_step(self.summaries[run.key])
            return eff if eff is not None else run.dt
        return run.dt

    def stamp(self):
        loads = [s.get("machine", {}).get("load_start", [None])[0] for s in self.summaries.values()]
        # The revision the runs were made with (recorded by parabench in every summary).
        revs = sorted({s.get("parameters", {}).get("software.git_revision") for s in self.summaries.values()} - {None})
        return stamp(f"studies/run.sh {self.tier} (aggregate {self.name})", loads, revs)

    def stamp_searches(self, found):
        revs = {t.get("revision") for d in found.values() for t in d["trials"]} - {None}
        return stamp(f"studies/run.sh {self.tier} (aggregate {self.name})", [], sorted(revs))

    def status_cell(self, s):
        return "ok" if A.completed(s) else A.failure_text(s)

    def cpu(self, s):
        return s.get("timing", {}).get("cpu")


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(plt, fig, st, name):
    """Lays out `fig`, writes it as <study out>/<name>.png and closes it."""
    fig.tight_layout()
    fig.savefig(os.path.join(st.out, f"{name}.png"), dpi=100)
    plt.close(fig)


def reference_note(st, problem):
    """How the reference of a problem was chosen, and the evidence that it is converged."""
    ref = st.setting(problem, "reference")
    if ref == "known":
        return "reference: the known answer (closed form), so each error is exact"
    rs, rk, cs = st.reference(problem)
    if not A.completed(rs):
        return f"reference {st.label(ref['integrator'])} at dt0/{ref['level']}: {A.failure_text(rs)}"
    diffs = []
    for q in st.problems[problem]["qois"]:
        d = A.qoi_error(cs, q, rs) if A.completed(cs) else None
        diffs.append(f"{q} {fmt(d, 2)}")
    return (f"reference: {st.label(ref['integrator'])} at dt0/{ref['level']}; converged: at dt0/{ref['check_level']} "
            f"its QoIs differ from it by (relative) " + ", ".join(diffs))


# --- Δt convergence --------------------------------------------------------------------------------
def dt_convergence(st):
    tables, report, long_rows = [], {"problems": {}}, []
    tol = float(st.cfg.get("order_tolerance", 0.1))
    for problem in st.cfg["problems"]:
        p = st.problems[problem]
        qois = p["qois"]
        cols = ["integrator", "status at dt0"] + [f"{q} err(dt0)" for q in qois] + [f"{q} order" for q in qois]
        if p.get("probe") and st.setting(problem, "reference") != "known":
            cols += [f"{p['probe']} L2 err(dt0)", f"{p['probe']} L2 order"]
        cols += ["dt0 or rtol", "CPU at dt0 (s)"]
        rows, prep = [], {}
        for integ in st.cfg["integrators"]:
            levels = st.levels(problem, integ)
            keys = [st.key(problem, integ, lv) for lv in levels]
            sums = [st.summaries[k] for k in keys]
            steps = [st.step_of(problem, integ, lv) for lv in levels]
            errs = {q: [st.qoi_error(problem, s, q) for s in sums] for q in qois}
            # Central difference capped by its critical step at every level: one step, no order.
            distinct = len({round(h, 12) for h in steps if h is not None}) >= 2
            orders = {q: A.fit_order(steps, errs[q]) if distinct else None for q in qois}
            perr = [st.probe_error(problem, k) for k in keys] if "L2" in " ".join(cols) else None
            row = [st.label(integ), st.status_cell(sums[0])]
            row += [errs[q][0] for q in qois] + [orders[q] for q in qois]
            if perr is not None:
                row += [perr[0], A.fit_order(steps, perr)]
            row += [steps[0], st.cpu(sums[0])]
            rows.append(row)
            prep[integ] = {"levels": levels, "steps": steps, "distinct_steps": distinct,
                           "status": [s.get("status") for s in sums],
                           "errors": errs, "orders": orders, "probe_errors": perr,
                           "cpu": [st.cpu(s) for s in sums],
                           "failed": [None if A.completed(s) else A.failure_text(s) for s in sums]}
            for lv, k, s, h in zip(levels, keys, sums, steps):
                long_rows.append([problem, st.label(integ), lv, h, st.status_cell(s)]
                                 + [st.qoi_error(problem, s, q) for q in qois] + [st.cpu(s)]
                                 + [s.get("counters", {}).get("factorizations"), s.get("counters", {}).get("steps")])
        notes = [p["description"], reference_note(st, problem),
                 "err: relative QoI error; order: least-squares slope of log err against log dt (IDA: against log rtol) "
                 "over the levels (dt0/" + ", dt0/".join(str(k) for k in st.setting(problem, "levels")) + ") that completed"]
        # The order check against theory, on the problems with known answers.
        if st.setting(problem, "reference") == "known" and p.get("order_qoi"):
            q = p["order_qoi"]
            checks, skipped = [], []
            for integ in st.cfg["integrators"]:
                theory = st.integrators[integ].get("order")
                if theory is None:
                    continue
                obs = prep[integ]["orders"][q]
                if not prep[integ]["distinct_steps"]:  # every level at the critical step: no order to check
                    skipped.append(integ)
                    continue
                agrees = obs is not None and abs(obs - theory) <= tol
                checks.append({"integrator": integ, "theory": theory, "observed": obs, "agrees": agrees})
            report.setdefault("order_checks", {})[problem] = {"qoi": q, "tolerance": tol, "checks": checks,
                                                              "not_checked": skipped}
            ok = all(c["agrees"] for c in checks)
            notes.append(f"order check ({q}, theory ±{tol}): " + ("every fixed-order scheme agrees" if ok else
                         "DISAGREES for " + ", ".join(c["integrator"] for c in checks if not c["agrees"]))
                         + (f"; not checked: {', '.join(st.label(i) for i in skipped)} (every level ran at the "
                            "critical step, so there is one step and no order)" if skipped else ""))
        tables.append(Table(f"{problem}: Δt convergence", cols, rows, notes))
        report["problems"][problem] = prep
    if "order_checks" in report:
        rows = [[pb, c["integrator"], c["theory"], c["observed"], c["agrees"]]
                for pb, oc in report["order_checks"].items() for c in oc["checks"]]
        tables.append(Table("Observed order against theory (verification problems)",
                            ["problem", "integrator", "theory", "observed", "agrees"], rows))
    st_ = st.stamp()
    write_tables(st.out, st.name, tables, st_)
    # Every run, one row each; qoi_errors lists the problem's QoI errors in its config's order.
    runs_table = Table("every run", ["problem", "integrator", "level", "dt_or_rtol", "status", "qoi_errors", "cpu_s",
                                     "factorizations", "steps"],
                       [r[:5] + [" ".join(fmt(e, 4) for e in r[5:-3])] + r[-3:] for r in long_rows])
    with open(os.path.join(st.out, f"{st.name}_runs.csv"), "w", encoding="utf-8") as f:
        f.write(runs_table.csv(st_))
    convergence_figures(st, report)
    report["stamp"] = st_
    return report


def convergence_figures(st, report):
    plt = pyplot()
    for problem in st.cfg["problems"]:
        qois = st.problems[problem]["qois"]
        fig, axes = plt.subplots(1, len(qois), figsize=(4.2 * len(qois), 3.6), squeeze=False)
        for ax, q in zip(axes[0], qois):
            for k, integ in enumerate(st.cfg["integrators"]):
                d = report["problems"][problem][integ]
                if st.integrators[integ]["vary"] != "dt":
                    continue
                pts = [(h, e) for h, e in zip(d["steps"], d["errors"][q]) if A.finite(e) and e > 0]
                if pts:
                    ax.loglog(*zip(*pts), "o-", color=f"C{k}", label=st.label(integ), ms=3)
            ax.set_xlabel("Δt (s)")
            ax.set_ylabel(f"relative error of {q}")
            ax.grid(alpha=0.3, which="both")
        axes[0][0].legend(fontsize=6)
        fig.suptitle(f"{problem}: Δt convergence ({st.tier})", fontsize=10)
        save_figure(plt, fig, st, problem)


# --- energy error ----------------------------------------------------------------------------------
def energy_error(st):
    tables, report = [], {"problems": {}}
    plt = pyplot()
    for problem in st.cfg["problems"]:
        rows, rep = [], {}
        fig, ax = plt.subplots(figsize=(7, 3.8))
        for k, integ in enumerate(st.cfg["integrators"]):
            key = next(rk for rk in st.runs if rk.startswith(f"{st.tier}/{problem}/{integ}/"))
            s = st.summaries[key]
            e = R.energy(key)
            t_peak = max_err = dissipation = None
            if e and e.get("t"):
                errs = [x if A.finite(x) else -1 for x in e["error"]]
                i = max(range(len(errs)), key=lambda j: errs[j])
                t_peak, max_err = e["t"][i], e["error"][i]
                scale = max(max(abs(a + b) for a, b in zip(e["KE"], e["SE"])),
                            max(abs(x) for x in e["W_ext"]), max(abs(x) for x in e["W_drag"]),
                            max(abs(x) for x in e["W_damp"]), 1e-300)
                dissipation = -e["balance"][-1] / scale
                ax.plot(e["t"], [b / scale for b in e["balance"]], color=f"C{k}", label=st.label(integ), lw=1)
            en = s.get("energy", {})
            rows.append([st.label(integ), st.status_cell(s), en.get("max_error", max_err), t_peak, dissipation,
                         en.get("W_damp"), en.get("scale")])
            rep[integ] = {"status": s.get("status"), "max_error": en.get("max_error"), "t_max_error": t_peak,
                          "numerical_dissipation": dissipation, "W_damp": en.get("W_damp"), "scale": en.get("scale")}
        ax.set_xlabel("t (s)")
        ax.set_ylabel("balance / E_scale")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
        ax.set_title(f"{problem}: energy balance at the default step ({st.tier}); < 0: the scheme removes energy",
                     fontsize=9)
        save_figure(plt, fig, st, problem)
        notes = [st.problems[problem]["description"],
                 "max error: largest |balance| / E_scale over the run (E_scale: the largest of KE + SE, |W_ext|, "
                 "|W_drag|, W_damp, |W_act| so far); t: when it peaks (outputs); numerical dissipation: -balance "
                 "at the end / E_scale (> 0: the scheme removed energy, < 0: it added energy); W_damp: the "
                 "physical Rayleigh dissipation (J)"]
        tables.append(Table(f"{problem}: energy error at the default step",
                            ["integrator", "status", "max error", "t of max (s)", "numerical dissipation",
                             "W_damp (J)", "E_scale (J)"], rows, notes))
        report["problems"][problem] = rep
    st_ = st.stamp()
    write_tables(st.out, st.name, tables, st_)
    report["stamp"] = st_
    return report


# --- work-precision --------------------------------------------------------------------------------
def work_precision(st):
    tables, report = [], {"problems": {}}
    targets = [float(x) for x in st.cfg.get("targets", [0.01, 0.001])]
    plt = pyplot()
    for problem in st.cfg["problems"]:
        qois = st.problems[problem]["qois"]
        fig, axes = plt.subplots(2, len(qois), figsize=(4.2 * len(qois), 7), squeeze=False)
        rows, rep = [], {}
        for k, integ in enumerate(st.cfg["integrators"]):
            levels = st.levels(problem, integ)
            sums = [st.summaries[st.key(problem, integ, lv)] for lv in levels]
            cpu = [st.cpu(s) if A.completed(s) else None for s in sums]
            fac = [s.get("counters", {}).get("factorizations") if A.completed(s) else None for s in sums]
            res = [s.get("counters", {}).get("residual_evals") if A.completed(s) else None for s in sums]
            row = [st.label(integ)]
            rep[integ] = {"cpu": cpu, "factorizations": fac, "residual_evals": res, "errors": {}, "cost": {}}
            for col, q in enumerate(qois):
                errs = [st.qoi_error(problem, s, q) for s in sums]
                rep[integ]["errors"][q] = errs
                for target in targets:
                    c = A.cost_to_reach(cpu, errs, target)
                    rep[integ]["cost"][f"{q}@{target:g}"] = c
                    row.append(c if c is not None else "not reached")
                for r, (xs, name) in enumerate(((cpu, "CPU time (s)"), (fac, "factorizations"))):
                    pts = [(x, e) for x, e in zip(xs, errs) if A.finite(x) and x > 0 and A.finite(e) and e > 0]
                    ax = axes[r][col]
                    if pts:
                        pts.sort()
                        ax.loglog(*zip(*pts), "o-", color=f"C{k}", ms=3, label=st.label(integ))
                    ax.set_xlabel(name)
                    ax.set_ylabel(f"relative error of {q}")
                    ax.grid(alpha=0.3, which="both")
            failed = sum(not A.completed(s) for s in sums)
            row.append(f"{failed} of {len(sums)}" if failed else "none")
            rows.append(row)
        axes[0][0].legend(fontsize=6)
        fig.suptitle(f"{problem}: work-precision ({st.tier}); every level that completed", fontsize=10)
        save_figure(plt, fig, st, problem)
        # Which integrator is cheapest at each target, per QoI.
        winners = []
        for q in qois:
            for target in targets:
                best = [(rep[i]["cost"][f"{q}@{target:g}"], i) for i in st.cfg["integrators"]
                        if rep[i]["cost"][f"{q}@{target:g}"] is not None]
                winners.append(f"{q} to {target:g}: " + (f"{st.label(min(best)[1])} ({fmt(min(best)[0])} s CPU)"
                                                         if best else "no integrator reached it"))
        rep["winners"] = winners
        cols = ["integrator"] + [f"{q} to {t:g} (CPU s)" for q in qois for t in targets] + ["failed levels"]
        notes = [st.problems[problem]["description"], reference_note(st, problem),
                 "CPU time to reach a relative QoI error, interpolated log-log between the levels that bracket it",
                 "cheapest: " + "; ".join(winners)]
        tables.append(Table(f"{problem}: cost to reach 1 % and 0.1 % error", cols, rows, notes))
        report["problems"][problem] = rep
    st_ = st.stamp()
    write_tables(st.out, st.name, tables, st_)
    report["stamp"] = st_
    return report



# --- helpers of the parameter studies --------------------------------------------------------------
def counters(s):
    c = s.get("counters", {})
    steps = c.get("steps") or 0
    newton = c.get("newton_iters")
    return c.get("steps"), c.get("rejected"), (newton / steps if newton is not None and steps else None)


def dissipation(s):
    """Numerical dissipation over the run: -balance / E_scale at the end (> 0: the scheme removed
    energy), from the summary's ledger."""
    en = s.get("energy") or {}
    b, sc = en.get("final_balance"), en.get("scale")
    return -b / sc if A.finite(b) and A.finite(sc) and sc > 0 else None


def payload_speed(key):
    """|v| of the payload probe at the last output (m/s), or None."""
    f = R.h5(key)
    if f is None:
        return None
    with f:
        g = f.get("/probes/payload")
        if g is None or "v" not in g:
            return None
        v = g["v"][-1]
        return float(sum(x * x for x in v) ** 0.5)


def payload_mean_speed(key, span):
    """Mean |v| of the payload probe over the last `span` seconds of outputs (m/s; the trapezoidal
    mean of the output series), or None."""
    f = R.h5(key)
    if f is None:
        return None
    with f:
        g = f.get("/probes/payload")
        if g is None or "v" not in g or "t" not in g:
            return None
        t, v = g["t"][...], g["v"][...]
    if len(t) < 2 or t[-1] - t[0] < span:
        return None
    speed = [float(sum(x * x for x in row) ** 0.5) for row in v]
    start = t[-1] - span
    area, i = 0.0, len(t) - 1
    while i > 0 and t[i - 1] >= start - 1e-12:
        area += 0.5 * (speed[i] + speed[i - 1]) * (t[i] - t[i - 1])
        i -= 1
    return area / (t[-1] - t[i]) if t[-1] > t[i] else None


def spectral_rows(integrators, names, omegas, xi=0.0):
    """parabench_spectral's measured and closed-form ρ, ξ̄, PE per integrator and Ω (None if the tool
    is not built)."""
    import subprocess

    tool = os.path.join(os.environ.get("PARABENCH_BUILD", os.path.join(C.HERE, "..", "build")), "src", "app",
                        "parabench_spectral")
    if not os.path.exists(tool):
        return None
    out = {}
    for name in names:
        spec = integrators[name]
        cmd = [tool, "--integrator", spec["integrator"]]
        for k, v in sorted(spec.get("params", {}).items()):
            cmd += [f"--{k}", C.text(v)]
        cmd += ["--xi", C.text(xi), "--omega-h", ",".join(C.text(float(o)) for o in omegas)]
        r = subprocess.run(cmd, capture_output=True, text=True, check=False)
        out[name] = json.loads(r.stdout) if r.returncode == 0 else {"error": r.stderr.strip()}
    return out


def parameter_figure(st, problem, entries, qois, first, second):
    """Two panels over the settings of a parameter study: a scalar per setting, and the QoI
    errors / deviations per setting (log scale); a missing bar is a run that failed."""
    plt = pyplot()
    names = [e[0] for e in entries]
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    axes[0].bar(range(len(names)), [e[1] if A.finite(e[1]) else 0 for e in entries], color="C0")
    axes[0].set_ylabel(first)
    width = 0.8 / max(len(qois), 1)
    for k, q in enumerate(qois):
        vals = [(e[2] or {}).get(q) for e in entries]
        axes[1].bar([i + (k - (len(qois) - 1) / 2) * width for i in range(len(names))],
                    [v if A.finite(v) and v > 0 else 0 for v in vals], width, label=q, color=f"C{k + 1}")
    axes[1].set_yscale("symlog", linthresh=1e-6)
    axes[1].set_ylabel(second)
    axes[1].legend(fontsize=6)
    for ax in axes:
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=60, ha="right", fontsize=6)
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(f"{problem}: {st.name} ({st.tier}); no bar: the run failed or is the baseline", fontsize=9)
    save_figure(plt, fig, st, problem)


# --- α ---------------------------------------------------------------------------------------------
def damping_case(st, case, problem, integs, key_of, error_of, ref_note, what=""):
    """The α table of one case (a problem, or a variant of it): each integrator at the default step
    dt0: status, steps, rejected, Newton iterations per step, CPU, numerical dissipation, peak
    E/E_in, QoI errors; its figure; and the report entry with the answer (smallest Newmark γ and
    largest ρ∞ that complete)."""
    qois = st.problems[problem]["qois"]
    rows, rep = [], {}
    for integ in integs:
        s = st.summaries[key_of(integ)]
        steps, rejected, npi = counters(s)
        errs = [error_of(s, q) for q in qois]
        rows.append([st.label(integ), st.status_cell(s), steps, rejected, npi, st.cpu(s), dissipation(s),
                     (s.get("energy") or {}).get("peak_energy_ratio")] + errs)
        rep[integ] = {"status": s.get("status"), "completed": A.completed(s), "steps": steps,
                      "rejected": rejected, "newton_per_step": npi, "cpu": st.cpu(s),
                      "numerical_dissipation": dissipation(s), "qoi_errors": dict(zip(qois, errs))}
    done = [i for i in integs if rep[i]["completed"]]
    newmarks = [i for i in done if st.integrators[i]["integrator"] == "newmark"]
    gas = [i for i in done if st.integrators[i]["integrator"] == "generalized_alpha"]
    need = []
    if newmarks:
        need.append("smallest Newmark γ that completes: " + st.label(min(
            newmarks, key=lambda i: float(st.integrators[i]["params"]["gamma"]))))
    if gas:
        need.append("largest ρ∞ that completes: " + st.label(max(
            gas, key=lambda i: float(st.integrators[i]["params"]["rho_inf"]))))
    if not done:
        need.append("no setting completes the window at dt0")
    rep["answer"] = need
    notes = [st.problems[problem]["description"] + what, ref_note,
             "at the default step dt0 = " + fmt(st.setting(problem, "dt0")) + " s; N/step: Newton iterations "
             "per accepted step; numerical dissipation: -balance / E_scale at the end (> 0 removed); "
             "E/E_in: peak of (KE + SE) / supplied energy (> 10 is a blow-up); err: relative QoI deviation "
             "from the reference", "; ".join(need)]
    table = Table(f"{case}: numerical damping at the default step",
                  ["integrator", "status", "steps", "rejected", "N/step", "CPU (s)", "num. dissipation",
                   "E/E_in"] + [f"{q} err" for q in qois], rows, notes)
    parameter_figure(st, case, [(st.label(i), rep[i]["numerical_dissipation"] if rep[i]["completed"] else None,
                                 rep[i]["qoi_errors"]) for i in integs], qois,
                     "numerical dissipation", "relative QoI error")
    return table, rep


def alpha(st):
    tables, report = [], {"problems": {}}
    for problem in st.cfg["problems"]:
        table, rep = damping_case(st, problem, problem, st.cfg["integrators"],
                                  lambda integ, p=problem: st.key(p, integ, "dt1"),
                                  lambda s, q, p=problem: st.qoi_error(p, s, q), reference_note(st, problem))
        tables.append(table)
        report["problems"][problem] = rep
    # The spectral properties at the same parameters, measured by stepping each integrator.
    omegas = st.cfg.get("omega_h", [0.1, 1, 10])
    spec = spectral_rows(st.integrators, st.cfg["integrators"], omegas)
    if spec is not None:
        rows = []
        for name, d in spec.items():
            if "rows" not in d:
                rows.append([st.label(name), "error: " + d.get("error", "?")[:60]] + [None] * 7)
                continue
            for r in d["rows"]:
                m, c = r.get("measured") or {}, r.get("closed_form") or {}
                rows.append([st.label(name), r["omega_h"], m.get("rho"), c.get("rho"), m.get("xi_bar"),
                             c.get("xi_bar"), m.get("period_error"), c.get("period_error"), None])
            ri = d.get("rho_inf") or {}
            rows.append([st.label(name), "∞ (1e6)", ri.get("measured"), ri.get("closed_form"), None, None, None,
                         None, None])
        tables.append(Table("Spectral properties on the linear oscillator (measured by stepping the integrator, "
                            "against the closed form)",
                            ["integrator", "Ω = ωΔt", "ρ", "ρ closed", "ξ̄", "ξ̄ closed", "PE", "PE closed", ""],
                            [r[:-1] for r in rows],
                            ["ρ: spectral radius; ξ̄ = -ln|λ₁|/θ; PE = Ω/θ - 1 (λ₁ = |λ₁|e^{iθ} the principal "
                             "root); undamped oscillator (ξ = 0)"]))
        report["spectral"] = spec
    st_ = st.stamp()
    write_tables(st.out, st.name, tables, st_)
    report["stamp"] = st_
    return report


# --- η and λ: problem-parameter variants -----------------------------------------------------------
def variant_study(st, what):
    tables, report = [], {"problems": {}}
    baseline = st.cfg["baseline"]
    for problem in st.cfg["problems"]:
        qois = st.problems[problem]["qois"]
        variants = C.study_variants(st.cfg, problem, st.tier)
        # the speed after the ramp: the payload's mean |v| over the window's last `span` seconds
        span = ((st.cfg.get("speed_mean_over") or {}).get(st.tier) or {}).get(problem)
        rows, rep = [], {}
        for integ in C.study_integrators(st.cfg, problem):
            estimate = st.integrators[integ].get("args")  # the one-step Δt_crit runs
            base = st.summaries[f"{st.tier}/{problem}~{baseline}/{integ}/dt1"]
            for v in variants:
                key = f"{st.tier}/{problem}~{v['name']}/{integ}/dt1"
                s = st.summaries[key]
                if estimate:
                    p = s.get("parameters", {})
                    num = lambda k: float(p[k]) if k in p else None  # noqa: E731
                    w, xi, dtc = num("integrator.omega_max"), num("integrator.xi_max"), num("integrator.dt_crit")
                    lam = float(v["set"].get("lambda", 0))
                    formula = (2 / w) * ((1 + (lam * w / 2) ** 2) ** 0.5 - lam * w / 2) if w else None
                    rep.setdefault(integ, {})[v["name"]] = {"omega_max": w, "xi_max": xi, "dt_crit": dtc,
                                                            "dt_crit_formula": formula}
                    rows.append([st.label(integ), v["name"], "estimate", None, None, None, None, w, xi, dtc, formula]
                                + [None] * len(qois))
                    continue
                steps, rejected, npi = counters(s)
                devs = [A.relative_error(A.qoi_value(s, q), A.qoi_value(base, q)) if A.completed(s) and
                        A.completed(base) else None for q in qois]
                speed = payload_speed(key) if A.completed(s) else None
                mean = payload_mean_speed(key, span) if span and A.completed(s) else None
                rep.setdefault(integ, {})[v["name"]] = {"status": s.get("status"), "steps": steps,
                                                        "newton_per_step": npi, "cpu": st.cpu(s),
                                                        "qoi": {q: A.qoi_value(s, q) for q in qois},
                                                        "deviation": dict(zip(qois, devs)), "final_speed": speed,
                                                        "mean_speed": mean}
                rows.append([st.label(integ), v["name"], st.status_cell(s), npi, st.cpu(s), speed, mean, None, None,
                             None, None] + devs)
        cols = ["integrator", "variant", "status", "N/step", "CPU (s)", "payload |v| end (m/s)",
                f"payload |v| mean, last {fmt(span)} s (m/s)" if span else "-", "ω_max (rad/s)",
                "ξ_max", "Δt_crit (s)", "Δt_crit formula (s)"] + [f"{q} dev" for q in qois]
        keep = [i for i, c in enumerate(cols) if any(r[i] is not None for r in rows)]
        notes = [st.problems[problem]["description"],
                 f"dev: relative QoI deviation from the baseline variant {baseline}; N/step: Newton iterations per "
                 "accepted step; window end t = " + fmt(variants[0].get("t_end") or st.setting(problem, "t_end")) +
                 " s; " + ", ".join(f"{v['name']}: " + ", ".join(f"{k} = {x}" for k, x in v["set"].items())
                                    for v in variants)]
        means = [r["mean_speed"] for r in rep.get(C.study_integrators(st.cfg, problem)[0], {}).values()
                 if r.get("mean_speed") is not None]
        if len(means) > 1:
            notes.append(f"payload |v| mean over the last {fmt(span)} s: {fmt(min(means))} to {fmt(max(means))} m/s "
                         f"across the completed variants (spread {fmt(100 * (max(means) - min(means)) / max(means))} "
                         "% of the largest)")
        if what == "lambda":
            notes.append("Δt_crit formula: (2/ω_max)(√(1+ξ²) − ξ), ξ = λ ω_max / 2 with the same ω_max")
        tables.append(Table(f"{problem}: {what}", [cols[i] for i in keep], [[r[i] for i in keep] for r in rows],
                            notes))
        integ = C.study_integrators(st.cfg, problem)[0]
        speed_key = "mean_speed" if span else "final_speed"
        parameter_figure(st, problem, [(v["name"], rep[integ][v["name"]].get(speed_key),
                                        rep[integ][v["name"]].get("deviation", {})) for v in variants], qois,
                         f"payload |v|, mean over the last {fmt(span)} s (m/s)" if span else
                         "payload |v| at the end (m/s)", f"relative QoI deviation from {baseline}")
        report["problems"][problem] = rep
    st_ = st.stamp()
    write_tables(st.out, st.name, tables, st_)
    report["stamp"] = st_
    return report


def eta(st):
    return variant_study(st, "eta")


def lambda_(st):
    return variant_study(st, "lambda")


# --- wrinkling: the α table per (problem, membrane law, mesh) ----------------------------------------
def variant_reference_note(st, ref_key, check_key, label, level, check_level, qois):
    rs, cs = st.summaries[ref_key], st.summaries[check_key]
    if not A.completed(rs):
        return f"reference {label} at dt0/{level}: {A.failure_text(rs)}"
    diffs = [f"{q} {fmt(A.qoi_error(cs, q, rs) if A.completed(cs) else None, 2)}" for q in qois]
    return (f"reference: {label} at dt0/{level} with the same law and mesh; converged: at dt0/{check_level} its "
            "QoIs differ from it by (relative) " + ", ".join(diffs))


def run_membrane_law(st, keys):
    """The membrane law the runs `keys` used (their recorded problem.membrane_law): the problem's
    default law for a case that sets none."""
    for k in keys:
        law = (st.summaries.get(k) or {}).get("parameters", {}).get("problem.membrane_law")
        if law:
            return law
    return "the problem's default"


def wrinkling(st):
    tables, report = [], {"cases": {}}
    side = {}  # problem -> [(case, variant, rep)]
    for case, problem, v in C.study_cases(st.cfg, st.tier):
        integs = v.get("integrators") or C.study_integrators(st.cfg, problem)
        qois = st.problems[problem]["qois"]
        if v.get("as_problem"):
            key_of = lambda integ, p=problem: st.key(p, integ, "dt1")  # noqa: E731
            error_of = lambda s, q, p=problem: st.qoi_error(p, s, q)  # noqa: E731
            note = reference_note(st, problem)
        else:
            ref = {**st.cfg["variant_reference"][problem], **(v.get("reference") or {})}
            rk, ck = (st.key(case, ref["integrator"], f"dt{ref[k]}") for k in ("level", "check_level"))
            rs = st.summaries[rk]
            key_of = lambda integ, c=case: st.key(c, integ, "dt1")  # noqa: E731
            error_of = lambda s, q, r=rs: A.qoi_error(s, q, r) if A.completed(r) else None  # noqa: E731
            note = variant_reference_note(st, rk, ck, st.label(ref["integrator"]), ref["level"], ref["check_level"],
                                          qois)
        law = v.get("set", {}).get("membrane_law") or run_membrane_law(st, [key_of(i) for i in integs])
        what = f"; membrane law {law}" + (f", mesh {v['set']['mesh_size']} m" if "mesh_size" in v.get("set", {})
                                           else ", default mesh") + (f", window 0–{fmt(v['t_end'])} s" if
                                                                     v.get("t_end") else "")
        table, rep = damping_case(st, case, problem, integs, key_of, error_of, note, what)
        tables.append(table)
        rep["law"], rep["mesh_size"] = law, v.get("set", {}).get("mesh_size")
        report["cases"][case] = rep
        side.setdefault(problem, []).append((case, v, rep))
    # Side by side: which integrators complete each case at dt0.
    for problem, cases in side.items():
        integs = []
        for _, v, _ in cases:
            for i in v.get("integrators") or C.study_integrators(st.cfg, problem):
                if i not in integs:
                    integs.append(i)
        rows = []
        for i in integs:
            cells = []
            for _, _, rep in cases:
                r = rep.get(i)
                cells.append("-" if r is None else ("ok" if r["completed"] else str(r["status"])))
            rows.append([st.label(i)] + cells)
        rows.append(["answer"] + [" / ".join(rep["answer"]).replace("that completes: ", "") for _, _, rep in cases])
        tables.append(Table(f"{problem}: the laws side by side (does the run complete at dt0?)",
                            ["integrator"] + [c for c, _, _ in cases], rows,
                            ["svk: St Venant–Kirchhoff; tension_field: the tension-field (wrinkling) law; "
                             "-: not run; a failure shows its status (details in the case's table)"]))
    st_ = st.stamp()
    write_tables(st.out, st.name, tables, st_)
    report["stamp"] = st_
    return report


# --- stability -------------------------------------------------------------------------------------
def stability(st):
    searches = C.stability_searches(st.tier)
    found = {}
    for k in searches:
        with open(os.path.join(R.run_dir(k), "search.json"), encoding="utf-8") as f:
            found[k] = json.load(f)
    rows, rep = [], {}
    for problem in st.cfg["problems"]:
        for integ in st.cfg["integrators"]:
            d = found[f"{st.tier}/{problem}/{integ}/stability"]
            lo, hi = d["largest_stable_factor"], d["smallest_failing_factor"]
            cell = ("< " + fmt(d["trials"][0]["factor"]) if lo is None else
                    (fmt(lo) if hi is not None else "≥ " + fmt(lo)))
            est = d.get("dt_crit_estimate")
            rows.append([problem, st.label(integ), cell, d["largest_stable_dt"], d["failure_mode"] or "none up to the bound",
                         est, (d["largest_stable_dt"] / est) if est and d["largest_stable_dt"] else None,
                         len(d["trials"])])
            rep.setdefault(problem, {})[integ] = d
    # The map: integrator × problem → largest stable Δt / dt0.
    map_rows = []
    for integ in st.cfg["integrators"]:
        row = [st.label(integ)]
        for problem in st.cfg["problems"]:
            d = rep[problem][integ]
            lo, hi = d["largest_stable_factor"], d["smallest_failing_factor"]
            row.append("< " + fmt(d["trials"][0]["factor"]) if lo is None else (fmt(lo) if hi is not None else "≥ " + fmt(lo)))
        map_rows.append(row)
    tables = [Table("Stability map: largest completing Δt / dt0", ["integrator"] + st.cfg["problems"], map_rows,
                    ["doubling from dt0 (halving if dt0 fails), then geometric bisection to "
                     f"{100 * float({**st.cfg, **(st.cfg.get(st.tier) or {})}.get('resolution', 0.05)):g} %; ≥: no failure up to the search's bound "
                     "(max_factor, and at least 8 steps in the window); central difference starts at its Δt_crit "
                     "estimate"]),
              Table("Stability: every search", ["problem", "integrator", "largest Δt / dt0", "largest Δt (s)",
                                                "failure mode above it", "CD Δt_crit estimate (s)",
                                                "measured / estimate", "trials"], rows)]
    st_ = st.stamp_searches(found)
    write_tables(st.out, st.name, tables, st_)
    plt = pyplot()
    import math as _m
    grid = [[(rep[p][i]["largest_stable_factor"] or rep[p][i]["trials"][0]["factor"] / 2) for p in st.cfg["problems"]]
            for i in st.cfg["integrators"]]
    fig, ax = plt.subplots(figsize=(7, 4))
    im = ax.imshow([[_m.log2(x) for x in row] for row in grid], cmap="viridis", aspect="auto")
    ax.set_xticks(range(len(st.cfg["problems"])))
    ax.set_xticklabels(st.cfg["problems"], fontsize=7)
    ax.set_yticks(range(len(st.cfg["integrators"])))
    ax.set_yticklabels([st.label(i) for i in st.cfg["integrators"]], fontsize=6)
    for r, integ in enumerate(st.cfg["integrators"]):
        for c, p in enumerate(st.cfg["problems"]):
            ax.text(c, r, map_rows[r][c + 1], ha="center", va="center", fontsize=6, color="w")
    fig.colorbar(im, label="log2(largest completing Δt / dt0)")
    ax.set_title(f"stability map ({st.tier})", fontsize=9)
    save_figure(plt, fig, st, "stability")
    return {"searches": rep, "stamp": st_}


STUDY_FUNCTIONS = {"dt_convergence": dt_convergence, "energy_error": energy_error, "work_precision": work_precision,
                   "alpha": alpha, "eta": eta, "lambda": lambda_, "stability": stability, "wrinkling": wrinkling}


def clean(x):
    """JSON-safe: non-finite floats as None."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v) for v in x]
    return x


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tier", required=True, choices=["quick", "full"])
    ap.add_argument("--study", required=True, choices=sorted(STUDY_FUNCTIONS))
    a = ap.parse_args(argv)
    st = Study(a.study, a.tier)
    report = STUDY_FUNCTIONS[a.study](st)
    with open(os.path.join(st.out, f"{a.study}.json"), "w", encoding="utf-8") as f:
        json.dump(clean(report), f, indent=1)
    print(f"aggregate: {a.tier}/{a.study} -> {os.path.relpath(st.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
