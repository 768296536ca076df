#!/usr/bin/python3
"""Snakemake cluster-status script for SLURM without accounting: the job's state from
`scontrol show job ID` -> running | success | failed. A job SLURM no longer knows (purged after
MinJobAge) is reported failed, so that a lost job is never mistaken for a finished one."""
import re
import subprocess
import sys

RUNNING = {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED", "RESIZING", "STAGE_OUT"}


def state(job):
    try:
        out = subprocess.run(["scontrol", "show", "job", job], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return "running"  # the controller is busy: ask again later
    m = re.search(r"JobState=(\w+)", out.stdout)
    if not m:
        return "failed" if "Invalid job id" in out.stderr + out.stdout else "running"
    s = m.group(1)
    if s == "COMPLETED":
        return "success"
    return "running" if s in RUNNING else "failed"


if __name__ == "__main__":
    print(state(sys.argv[1]))
