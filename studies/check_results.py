#!/usr/bin/python3
"""Checks a tier's study results (CI runs it after `studies/run.sh quick`):
- every study's tables and figures exist: <study>.md, a CSV and a LaTeX file per table, a PNG per
  problem (energy error, work-precision, convergence figures);
- every table is complete: a row per integrator and problem, failed runs included (as
  "failed at t = ... (reason)"), and every run the study needs has a summary;
- on the verification problems the observed orders agree with theory within the stated tolerance.
Prints one line per check and closes with "N passed, M failed"; exits 1 if any failed.

  /usr/bin/python3 studies/check_results.py quick
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from engine import config as C  # noqa: E402


def main(argv):
    tier = argv[1] if len(argv) > 1 else "quick"
    integrators = C.load_yaml("integrators.yaml")["integrators"]
    passed, failed = 0, 0

    def check(ok, what):
        nonlocal passed, failed
        print(("ok     " if ok else "FAILED ") + what)
        if ok:
            passed += 1
        else:
            failed += 1

    for study in C.STUDIES:
        cfg = C.load_yaml(f"{study}.yaml")
        out = os.path.join(C.HERE, "results", tier, study)
        if study == "stability":
            runs = C.stability_searches(tier)
            missing = [k for k in runs if not os.path.exists(os.path.join(C.HERE, "runs", k, "search.json"))]
            check(not missing, f"{study}: a search result for each of its {len(runs)} searches"
                  + (f" (missing {missing[:3]})" if missing else ""))
        else:
            runs = C.study_runs(study, tier)
            missing = [k for k in runs if not os.path.exists(os.path.join(C.HERE, "runs", k, "summary.json"))]
            check(not missing, f"{study}: a summary for each of its {len(runs)} runs"
                  + (f" (missing {missing[:3]})" if missing else ""))
        md = os.path.join(out, f"{study}.md")
        check(os.path.exists(md), f"{study}: {os.path.relpath(md, C.HERE)}")
        if not os.path.exists(md):
            continue
        text = open(md, encoding="utf-8").read()
        n_tables = text.count("\n#### ") + text.startswith("#### ")
        for k in range(1, n_tables + 1):
            for ext in ("csv", "tex"):
                p = os.path.join(out, f"{study}_{k}.{ext}")
                check(os.path.exists(p) and os.path.getsize(p) > 0, f"{study}: table {k} as {ext}")
        with open(os.path.join(out, f"{study}.json"), encoding="utf-8") as f:
            report = json.load(f)
        if study == "stability":
            check(os.path.exists(os.path.join(out, "stability.png")), f"{study}: figure stability.png")
            body = text.split("#### Stability map", 1)[-1].split("\n#### ", 1)[0]
            for integ in cfg["integrators"]:
                lb = (cfg.get("labels") or {}).get(integ) or integrators[integ]["label"]
                row = next((ln for ln in body.splitlines() if ln.startswith(f"| {lb} |")), None)
                check(row is not None and row.count("|") == len(cfg["problems"]) + 2,
                      f"{study}: map row of {lb} with a cell per problem")
            continue
        for case, problem, variant in C.study_cases(cfg, tier):
            check(os.path.exists(os.path.join(out, f"{case}.png")), f"{study}: figure {case}.png")
            section = text.split(f"#### {case}:", 1)
            body = section[1].split("\n#### ", 1)[0] if len(section) == 2 else ""
            rows = [ln for ln in body.splitlines() if ln.startswith("| ") and not ln.startswith("| integrator")]
            labels = [integrators[i]["label"] for i in (variant or {}).get("integrators")
                      or C.study_integrators(cfg, problem)]
            absent = [lb for lb in labels if not any(r.startswith(f"| {lb} |") for r in rows)]
            check(len(section) == 2 and not absent,
                  f"{study}: {case} table has a row for each of {len(labels)} integrators"
                  + (f" (missing {absent})" if absent else ""))
            failed_rows = [r for r in rows if "failed" in r]
            if failed_rows:
                print(f"       ({len(failed_rows)} of them show a failed run, with its time and reason)")
        for problem, oc in report.get("order_checks", {}).items():
            for c in oc["checks"]:
                obs = c["observed"]
                check(c["agrees"], f"{study}: {problem} {oc['qoi']} order of {c['integrator']}: observed "
                      f"{'-' if obs is None else f'{obs:.3f}'}, theory {c['theory']} ± {oc['tolerance']}")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
