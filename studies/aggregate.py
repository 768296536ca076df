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
        return self.integrators[integ]["label"]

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

    def status_cell(self, s):
        return "ok" if A.completed(s) else A.failure_text(s)

    def cpu(self, s):
        return s.get("timing", {}).get("cpu")


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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
        fig.tight_layout()
        fig.savefig(os.path.join(st.out, f"{problem}.png"), dpi=100)
        plt.close(fig)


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
        fig.tight_layout()
        fig.savefig(os.path.join(st.out, f"{problem}.png"), dpi=100)
        plt.close(fig)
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
        fig.tight_layout()
        fig.savefig(os.path.join(st.out, f"{problem}.png"), dpi=100)
        plt.close(fig)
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


STUDY_FUNCTIONS = {"dt_convergence": dt_convergence, "energy_error": energy_error, "work_precision": work_precision}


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
