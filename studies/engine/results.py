"""Loading a study's runs: summaries (always present, see engine.execute) and, where needed, the
probe and energy series of the run files."""
import json
import os

from . import config as C

RUNS = os.path.join(C.HERE, "runs")


def run_dir(key):
    return os.path.join(RUNS, key)


def summary(key):
    with open(os.path.join(run_dir(key), "summary.json"), encoding="utf-8") as f:
        return json.load(f)


def h5(key):
    """The run file of a run, opened read-only, or None if it does not exist or cannot be read."""
    import h5py

    path = os.path.join(run_dir(key), "run.h5")
    if not os.path.exists(path):
        return None
    try:
        return h5py.File(path, "r")
    except OSError:
        return None


def probe(key, name):
    """(t, x) of a probe as lists, or None."""
    f = h5(key)
    if f is None:
        return None
    with f:
        g = f.get(f"/probes/{name}")
        if g is None:
            return None
        return g["t"][...].tolist(), g["x"][...].tolist()


def energy(key):
    """The /energy series as a dict of lists, or None."""
    f = h5(key)
    if f is None:
        return None
    with f:
        g = f.get("/energy")
        if g is None:
            return None
        return {k: g[k][...].tolist() for k in g.keys()}
