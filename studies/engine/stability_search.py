"""The stability study's search (docs/studies.md): the largest step Δt = f·dt0 with which one
integrator completes one problem's window, by doubling (or halving) f from a start until the
outcome changes, then bisecting (geometrically) the bracket to `resolution` (5 %):

  /usr/bin/python3 -m engine.stability_search --tier quick --key quick/pendulum/newmark_0.5/stability \\
      --parabench BIN

Every trial is an ordinary run (engine.execute) in <key>/f<factor>/, so its summary, log and
run file stay for inspection; the search writes <key>/search.json: the trials, the largest
completing factor, the smallest failing one, and the failure mode there (Newton divergence,
cut-back exhaustion, energy growth, non-finite state, Newton-iteration or CPU-time limit). Central difference starts
at its own Δt_crit estimate (from a one-step run), so that the bracket is found in a few trials.
"""
import argparse
import json
import math
import os
import sys

from . import config as C
from . import execute
from . import results as R


def failure_mode(summary):
    """A failed trial's failure mode, from its status and reason."""
    status, reason = summary.get("status"), summary.get("reason") or ""
    if status == "ok":
        return None
    if status == "unstable":
        return "non-finite state" if "non-finite" in reason else "energy growth"
    if status == "cpu_limit":
        return "CPU-time limit"
    if status == "newton_limit":
        return "Newton-iteration limit"
    if status == "wall_limit":
        return "hang (wall-time backstop)"
    if status == "recoverable":
        what = "Newton divergence" if "Newton" in reason or "converge" in reason else "step failure"
        return f"{what} (cut-backs exhausted)"
    if status == "fatal" and "non-finite" in reason:
        return "non-finite state"
    return f"{status}: {reason[:60]}"


def passes(summary):
    return summary.get("status") == "ok" and summary.get("exit_code", 0) == 0


class Searcher:
    def __init__(self, search, parabench, resolution, max_factor, min_factor):
        self.s, self.parabench = search, parabench
        self.resolution, self.max_factor, self.min_factor = resolution, max_factor, min_factor
        self.trials = {}

    def trial(self, f):
        key = f"{self.s.key}/f{f:.6g}"
        if key in self.trials:
            return self.trials[key]
        dt = f * self.s.dt0
        code = execute.run(self.parabench, R.run_dir(key), [*self.s.args, "--dt", repr(dt)], self.s.cpu_limit,
                           newton_limit=self.s.newton_limit)
        if code == 3:
            raise SystemExit(f"stability search {self.s.key}: trial at dt = {dt:g} s was interrupted from outside")
        if code != 0:
            raise SystemExit(f"stability search {self.s.key}: trial at dt = {dt:g} s is bad input (see its log)")
        summ = R.summary(key)
        t = {"factor": f, "dt": dt, "status": summ.get("status"), "passes": passes(summ),
             "failure_mode": failure_mode(summ), "reason": summ.get("reason"), "t_final": summ.get("t_final"),
             "cpu": summ.get("timing", {}).get("cpu"), "steps": summ.get("counters", {}).get("steps"),
             "dt_crit": _num(summ.get("parameters", {}).get("integrator.dt_crit")),
             "revision": summ.get("parameters", {}).get("software.git_revision")}
        self.trials[key] = t
        return t

    def estimate(self):
        """Central difference's Δt_crit from a one-step run (its init estimates it)."""
        key = f"{self.s.key}/estimate"
        args = [*self.s.args, "--dt", repr(self.s.dt0), "--max-steps", "1"]  # dt_policy free (stability.yaml)
        execute.run(self.parabench, R.run_dir(key), args, self.s.cpu_limit, newton_limit=self.s.newton_limit)
        return _num(R.summary(key).get("parameters", {}).get("integrator.dt_crit"))

    def run(self):
        start, dt_crit = 1.0, None
        if self.s.start_from_estimate:
            dt_crit = self.estimate()
            if dt_crit and math.isfinite(dt_crit):
                start = dt_crit / self.s.dt0
        lo = hi = None  # largest passing, smallest failing factor
        f = start
        first = self.trial(f)
        if first["passes"]:
            lo = f
            bound = max(self.s.max_factor, start)
            while hi is None and f < bound:
                f = min(2 * f, bound)  # doubling, and the bound itself last
                (lo, hi) = (f, None) if self.trial(f)["passes"] else (lo, f)
        else:
            hi = f
            while lo is None and f / 2 >= self.min_factor * start:
                f /= 2
                (lo, hi) = (f, hi) if self.trial(f)["passes"] else (None, f)
        while lo is not None and hi is not None and hi / lo > 1 + self.resolution:
            mid = math.sqrt(lo * hi)
            if self.trial(mid)["passes"]:
                lo = mid
            else:
                hi = mid
        fail = next((t for t in self.trials.values() if hi is not None and t["factor"] == hi), None)
        return {"format": "parabench-stability-search/1", "key": self.s.key, "problem": self.s.problem,
                "integrator": self.s.integrator, "dt0": self.s.dt0, "resolution": self.resolution,
                "largest_stable_factor": lo, "largest_stable_dt": lo * self.s.dt0 if lo else None,
                "smallest_failing_factor": hi, "failure_mode": fail["failure_mode"] if fail else None,
                "failure_reason": fail["reason"] if fail else None,
                "max_factor": self.s.max_factor, "bounded_above": hi is not None, "bounded_below": lo is not None,
                "dt_crit_estimate": dt_crit, "start_factor": start,
                "trials": sorted(self.trials.values(), key=lambda t: t["factor"])}


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tier", required=True, choices=["quick", "full"])
    ap.add_argument("--key", required=True)
    ap.add_argument("--parabench", required=True)
    a = ap.parse_args(argv)
    searches = C.stability_searches(a.tier)
    if a.key not in searches:
        raise SystemExit(f"stability search: unknown key {a.key}")
    cfg = C.load_yaml("stability.yaml")
    s = searches[a.key]
    tier = {**cfg, **(cfg.get(a.tier) or {})}  # a tier's own search settings first
    out = Searcher(s, a.parabench, float(tier.get("resolution", 0.05)), s.max_factor,
                   float(tier.get("min_factor", 1 / 64))).run()
    path = os.path.join(R.run_dir(s.key), "search.json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    execute.write_json(path, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
