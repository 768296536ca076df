"""Runs one parabench run of a study and always leaves its summary, so that a failed run is a data
point and not a workflow failure:

  /usr/bin/python3 -m engine.execute --parabench BIN --dir DIR --cpu-limit S [--newton-limit N] -- ARGS...

writes DIR/run.h5 (not with --no-run-file), DIR/summary.json (parabench's own, or one written here for a run that
crashed or hit the limit: status "crashed" / "cpu_limit" / "wall_limit"; a run stopped by its Newton-iteration
limit keeps parabench's summary with status "newton_limit"), DIR/log.txt. Exits 0 whatever the run
did; non-zero only when the run could not be started at all (the workflow's own error: a missing
binary, bad arguments: 2) or was interrupted from outside (a signal not sent here: 3, no summary
left, so that the workflow runs it again). A SIGTERM or SIGINT to this process (the workflow
stopped, or its user) is passed on to the run, which runs in its own session, and counts as an
interruption from outside too.

A run's work is bounded by its Newton-iteration limit where the study gives one (parabench
--max-newton N: the same run stops at the same iteration on any machine and under any load, so
its status is reproducible). The CPU-time limit (user + system, read from /proc/PID/stat, not
wall time: a run slowed down by other work must not turn into a failed data point) is then a
backstop at BACKSTOP_FACTOR times the study's CPU limit, for runs whose iterations are unusually
expensive, and for explicit runs (no Newton iterations) the limit itself. A wall-clock backstop
(HANG_FACTOR times the CPU limit, at least HANG_MIN s) stops a run that sleeps.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import threading
import time

POLL = 0.05  # s between CPU-time readings
HANG_FACTOR, HANG_MIN = 10.0, 300.0
BACKSTOP_FACTOR = 3.0  # the CPU limit of a run with a Newton-iteration limit, in units of the study's
NEWTON_LIMIT_REASON = "Newton-iteration limit"  # how parabench's reason starts (src/para/run.cpp)


def cpu_seconds(pid):
    """User + system CPU time (s) of a running process, or None once it has gone."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            stat = f.read()
    except OSError:
        return None
    fields = stat[stat.rindex(")") + 2:].split()  # fields 3... (the name may hold spaces)
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def write_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def wait_within(proc, cpu_limit, wall_backstop):
    """Waits for proc; returns (exit code or None, "cpu" | "wall" | None: the limit it hit, the CPU
    time it had used then)."""
    t0 = time.monotonic()
    while True:
        try:
            return proc.wait(timeout=POLL), None, None
        except subprocess.TimeoutExpired:
            pass
        cpu = cpu_seconds(proc.pid)
        if cpu is not None and cpu > cpu_limit:
            return None, "cpu", cpu
        if time.monotonic() - t0 > wall_backstop:
            return None, "wall", cpu


class ForwardSignals:
    """While a run is on: SIGTERM and SIGINT to this process go on to the run's process group (it
    has a session of its own, so a signal to the workflow does not reach it) and are remembered, so
    that the run is not taken for a data point."""

    def __init__(self):
        self.proc, self.received, self.saved = None, None, {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGTERM, signal.SIGINT):
                self.saved[sig] = signal.signal(sig, self.on_signal)
        return self

    def on_signal(self, signum, _frame):
        self.received = signum
        if self.proc is not None and self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass

    def __exit__(self, *exc):
        for sig, handler in self.saved.items():
            signal.signal(sig, handler)
        return False


def run(parabench, directory, args, cpu_limit, run_file=True, wall_backstop=None, newton_limit=None):
    os.makedirs(directory, exist_ok=True)
    if newton_limit is not None:
        if int(newton_limit) < 1:
            raise ValueError(f"engine.execute: newton_limit must be >= 1 (got {newton_limit})")
        args = [*args, "--max-newton", str(int(newton_limit))]
        cpu_limit = BACKSTOP_FACTOR * cpu_limit
    out, summary, log = (os.path.join(directory, n) for n in ("run.h5", "summary.json", "log.txt"))
    for stale in (out, summary, os.path.join(directory, "run.xdmf")):
        if os.path.exists(stale):
            os.remove(stale)
    cmd = [parabench, *args, *(["--out", out, "--snapshot-every", "0"] if run_file else []), "--summary", summary,
           "--quiet"]
    t0 = time.monotonic()
    with open(log, "w", encoding="utf-8") as f, ForwardSignals() as forward:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        proc = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
        forward.proc = proc
        backstop = wall_backstop if wall_backstop is not None else max(HANG_FACTOR * cpu_limit, HANG_MIN)
        code, hit, cpu_used = wait_within(proc, cpu_limit, backstop)
        timed_out = hit is not None
        if timed_out:
            proc.send_signal(signal.SIGTERM)  # parabench writes "interrupted" at its next check
            try:
                code = proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                code = proc.wait()
    wall = time.monotonic() - t0
    if forward.received is not None:
        # This process was stopped (the workflow, its user): the run's summary is not a result.
        if os.path.exists(summary):
            os.remove(summary)
        sys.stderr.write(f"engine.execute: {directory}: interrupted from outside "
                         f"({signal.Signals(forward.received).name}), not a data point\n")
        return 3
    if code == 2:  # bad input: the study's configuration is wrong, not the integrator
        with open(log, encoding="utf-8") as f:
            sys.stderr.write(f.read())
        return 2
    data = None
    if os.path.exists(summary):
        with open(summary, encoding="utf-8") as f:
            data = json.load(f)
    if data is not None and data.get("status") == "interrupted" and not timed_out:
        # A signal from outside (the workflow or its user stopped), not a result of the run: leave no
        # summary, so that the job counts as failed and is run again next time.
        os.remove(summary)
        sys.stderr.write(f"engine.execute: {directory}: interrupted from outside ({data.get('reason')}), "
                         "not a data point\n")
        return 3
    if data is None or timed_out:
        data = data or {"format": "parabench-summary/1", "parameters": {}, "counters": {}, "qoi": {},
                        "timing": {"wall": wall}, "t_final": None}
        data["status"] = {"cpu": "cpu_limit", "wall": "wall_limit"}.get(hit, "crashed")
        if cpu_used is not None:
            data.setdefault("timing", {})["cpu"] = cpu_used  # what the run had used when it was stopped
        if hit == "cpu":
            data["reason"] = f"no result within the study's CPU-time limit of {cpu_limit:g} s"
        elif hit == "wall":
            data["reason"] = f"no result within {backstop:g} s of wall time (the run did not use its CPU: a hang)"
        else:
            data["reason"] = f"parabench ended with exit code {code} and no summary"
        data["exit_code"] = code
        write_json(summary, data)
    elif newton_limit is not None and data.get("status") == "fatal" and \
            (data.get("reason") or "").startswith(NEWTON_LIMIT_REASON):
        data["status"] = "newton_limit"  # the study's work bound, not a failure of the scheme
        data["reason"] = f"no result within the study's limit of {int(newton_limit)} Newton iterations " \
                         f"({data['reason']})"
        data["exit_code"] = code
        write_json(summary, data)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--parabench", required=True)
    ap.add_argument("--dir", required=True)
    ap.add_argument("--cpu-limit", type=float, default=600, help="CPU-time limit of the run (s)")
    ap.add_argument("--newton-limit", type=int, default=None,
                    help="Newton-iteration limit of the run (parabench --max-newton; the CPU limit becomes a backstop)")
    ap.add_argument("--no-run-file", action="store_true", help="no --out (a model without a structural mesh)")
    ap.add_argument("args", nargs=argparse.REMAINDER)
    a = ap.parse_args(argv)
    args = a.args[1:] if a.args[:1] == ["--"] else a.args
    return run(a.parabench, a.dir, args, a.cpu_limit, not a.no_run_file, newton_limit=a.newton_limit)


if __name__ == "__main__":
    sys.exit(main())
