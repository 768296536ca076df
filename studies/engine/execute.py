"""Runs one parabench run of a study and always leaves its summary, so that a failed run is a data
point and not a workflow failure:

  /usr/bin/python3 -m engine.execute --parabench BIN --dir DIR --wall-limit S -- ARGS...

writes DIR/run.h5 (not with --no-run-file), DIR/summary.json (parabench's own, or one written here for a run that
crashed or hit the wall-clock limit: status "crashed" / "wall_limit"), DIR/log.txt. Exits 0
whatever the run did; non-zero only when the run could not be started at all (the workflow's
own error: a missing binary, bad arguments).
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time


def write_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def run(parabench, directory, args, wall_limit, run_file=True):
    os.makedirs(directory, exist_ok=True)
    out, summary, log = (os.path.join(directory, n) for n in ("run.h5", "summary.json", "log.txt"))
    for stale in (out, summary, os.path.join(directory, "run.xdmf")):
        if os.path.exists(stale):
            os.remove(stale)
    cmd = [parabench, *args, *(["--out", out, "--snapshot-every", "0"] if run_file else []), "--summary", summary,
           "--quiet"]
    t0 = time.monotonic()
    with open(log, "w", encoding="utf-8") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        proc = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
        timed_out = False
        try:
            code = proc.wait(timeout=wall_limit)
        except subprocess.TimeoutExpired:
            timed_out = True
            proc.send_signal(signal.SIGTERM)  # parabench writes "interrupted" at its next check
            try:
                code = proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                code = proc.wait()
    wall = time.monotonic() - t0
    if code == 2:  # bad input: the study's configuration is wrong, not the integrator
        with open(log, encoding="utf-8") as f:
            sys.stderr.write(f.read())
        return 2
    data = None
    if os.path.exists(summary):
        with open(summary, encoding="utf-8") as f:
            data = json.load(f)
    if data is None or timed_out:
        data = data or {"format": "parabench-summary/1", "parameters": {}, "counters": {}, "qoi": {},
                        "timing": {"wall": wall}, "t_final": None}
        data["status"] = "wall_limit" if timed_out else "crashed"
        data["reason"] = (f"no result within the study's wall-clock limit of {wall_limit:g} s" if timed_out
                          else f"parabench ended with exit code {code} and no summary")
        data["exit_code"] = code
        write_json(summary, data)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--parabench", required=True)
    ap.add_argument("--dir", required=True)
    ap.add_argument("--wall-limit", type=float, default=600)
    ap.add_argument("--no-run-file", action="store_true", help="no --out (a model without a structural mesh)")
    ap.add_argument("args", nargs=argparse.REMAINDER)
    a = ap.parse_args(argv)
    args = a.args[1:] if a.args[:1] == ["--"] else a.args
    return run(a.parabench, a.dir, args, a.wall_limit, not a.no_run_file)


if __name__ == "__main__":
    sys.exit(main())
