"""What the studies compute from run summaries and run files: QoI errors against a reference, the
L2 error of a probe's time series, observed orders, the cost to reach an error.

Conventions (as in the work-precision benchmarks of ODE suites):
- the QoI error is relative, |q - q_ref| / |q_ref|, q_ref the known answer or the reference run's;
- the probe error is the L2 error of the probe's position over the window, on the reference's
  output times (every run of a problem shares the output interval): ||x - x_ref|| / ||x_ref - x_ref(0)||;
- work is the run's CPU time (the machine is shared: wall time is noisy), and solver counters
  beside it (factorizations, residual evaluations) for a machine-independent axis.
"""
import math

OK = "ok"


def finite(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def completed(summary):
    """Whether a run reached its end time successfully."""
    return summary.get("status") == OK and summary.get("exit_code", 0) == 0


def failure_text(summary):
    """'failed at t = 0.35 s (fatal: Newton diverged ...)' for a run that did not complete."""
    t = summary.get("t_final")
    at = f" at t = {t:.4g} s" if finite(t) else ""
    reason = (summary.get("reason") or "").strip().replace("\n", " ")
    if len(reason) > 90:
        reason = reason[:87] + "..."
    return f"failed{at} ({summary.get('status', '?')}: {reason})" if reason else f"failed{at} ({summary.get('status')})"


def qoi_value(summary, name):
    q = summary.get("qoi", {}).get(name)
    return q.get("value") if q else None


def qoi_known(summary, name):
    q = summary.get("qoi", {}).get(name)
    return q.get("known") if q else None


def relative_error(value, reference):
    if not finite(value) or not finite(reference):
        return None
    if reference == 0:
        return abs(value)
    return abs(value - reference) / abs(reference)


def qoi_error(summary, name, reference_summary=None):
    """Relative error of QoI `name` of a completed run against the reference run's value, or
    against its known answer when there is no reference run. None where undefined."""
    if not completed(summary):
        return None
    ref = qoi_value(reference_summary, name) if reference_summary is not None else qoi_known(summary, name)
    return relative_error(qoi_value(summary, name), ref)


def interp(t_ref, t, y):
    """Linear interpolation of the samples (t, y) (y a list of 3-vectors) at the times t_ref;
    None if t_ref extends beyond t."""
    if not t or t_ref[-1] > t[-1] * (1 + 1e-9) + 1e-12:
        return None
    out, j = [], 0
    for tr in t_ref:
        while j + 1 < len(t) - 1 and t[j + 1] < tr:
            j += 1
        t0, t1 = t[j], t[min(j + 1, len(t) - 1)]
        w = 0.0 if t1 == t0 else min(max((tr - t0) / (t1 - t0), 0.0), 1.0)
        y0, y1 = y[j], y[min(j + 1, len(t) - 1)]
        out.append([a + w * (b - a) for a, b in zip(y0, y1)])
    return out


def l2_probe_error(t, x, t_ref, x_ref):
    """||x - x_ref||_L2 / ||x_ref - x_ref(0)||_L2 over the reference's times (trapezoidal in time);
    None if the series does not cover the reference's window."""
    xi = interp(t_ref, t, x)
    if xi is None or len(t_ref) < 2:
        return None

    def integral(f):
        return sum(0.5 * (f(k) + f(k + 1)) * (t_ref[k + 1] - t_ref[k]) for k in range(len(t_ref) - 1))

    diff = integral(lambda k: sum((a - b) ** 2 for a, b in zip(xi[k], x_ref[k])))
    scale = integral(lambda k: sum((a - b) ** 2 for a, b in zip(x_ref[k], x_ref[0])))
    if scale <= 0:
        return math.sqrt(diff)
    return math.sqrt(diff / scale)


def fit_order(steps, errors):
    """Least-squares slope of log(error) against log(step) over the pairs with finite, positive
    values; None for fewer than two. Returns the slope (the observed order)."""
    pts = [(math.log(h), math.log(e)) for h, e in zip(steps, errors) if finite(h) and finite(e) and h > 0 and e > 0]
    if len(pts) < 2:
        return None
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return None
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


def cost_to_reach(costs, errors, target):
    """The cost at which an error curve first reaches `target`, interpolated log-log between the
    two points that bracket it (points sorted by cost); None if no point reaches it. A point
    already at or below the target at the lowest cost returns that cost."""
    pts = sorted((c, e) for c, e in zip(costs, errors) if finite(c) and finite(e) and c > 0)
    prev = None
    for c, e in pts:
        if e <= target:
            if prev is None or prev[1] <= 0 or e <= 0:
                return c
            lc0, le0, lc1, le1 = math.log(prev[0]), math.log(prev[1]), math.log(c), math.log(e)
            if le1 == le0:
                return c
            w = (math.log(target) - le0) / (le1 - le0)
            return math.exp(lc0 + w * (lc1 - lc0))
        prev = (c, e)
    return None


def effective_step(summary):
    """The mean step of a run: window / accepted steps (s). For the fixed-step schemes this is the
    requested step (or central difference's capped one); None without steps."""
    steps = summary.get("counters", {}).get("steps")
    t_end, t0 = summary.get("t_final"), float(summary.get("parameters", {}).get("run.t0", 0) or 0)
    if not steps or not finite(t_end):
        return None
    return (t_end - t0) / steps
