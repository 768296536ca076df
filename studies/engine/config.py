"""Study configuration: expands studies/config/*.yaml into the parabench runs a tier needs.

A run is identified by its key "<tier>/<problem>/<integrator>/<level>", where level is "dt<k>"
(the step dt0/k) or "rtol<i>" (IDA's i-th tolerance). The same key is the same command, so runs
shared by several studies are run once.
"""
import dataclasses
import os

import yaml

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # studies/
CONFIG = os.path.join(HERE, "config")
STUDIES = ("dt_convergence", "energy_error", "work_precision")


def load_yaml(name):
    with open(os.path.join(CONFIG, name), encoding="utf-8") as f:
        return yaml.safe_load(f)


def text(value):
    """A parameter value as parabench reads it (YAML booleans as true/false)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


@dataclasses.dataclass(frozen=True)
class Run:
    tier: str
    problem: str
    integrator: str  # key into integrators.yaml
    level: str  # "dt4" or "rtol2"
    dt: float  # requested step (s)
    rtol: float | None
    args: tuple  # parabench arguments (without --out/--summary)
    wall_limit: float = 600.0  # s
    run_file: bool = True  # False for a model without a structural mesh (no --out)

    @property
    def key(self):
        return f"{self.tier}/{self.problem}/{self.integrator}/{self.level}"

    @property
    def factor(self):
        """The step divisor k of a dt level (None for a tolerance level)."""
        return int(self.level[2:]) if self.level.startswith("dt") else None


def problem_tier(problems, name, tier):
    """A problem's settings in a tier: the problem's keys, overridden by the tier's (its "set"
    parameters added to the problem's)."""
    p = problems[name]
    if tier not in p["tiers"]:
        raise ValueError(f"studies/config/problems.yaml: problem {name} has no tier '{tier}'")
    t = {k: v for k, v in p.items() if k != "tiers"}
    t.update(p["tiers"][tier])
    t["set"] = {**p.get("set", {}), **p["tiers"][tier].get("set", {})}
    return p, t


def make_run(tier, problems, integrators, problem, integrator, level):
    _, t = problem_tier(problems, problem, tier)
    if integrator not in integrators:
        raise ValueError(f"studies/config: unknown integrator '{integrator}' (integrators.yaml)")
    spec = integrators[integrator]
    params = dict(spec.get("params", {}))
    dt, rtol = float(t["dt0"]), None
    if level.startswith("dt"):
        dt /= int(level[2:])
    elif level.startswith("rtol"):
        rtol = float(t["rtol"][int(level[4:])])
        params["rtol"] = rtol
    else:
        raise ValueError(f"bad level '{level}'")
    args = ["--problem", problem, "--integrator", spec["integrator"]]
    for k, v in sorted(params.items()):
        args += [f"--{k}", text(v)]
    for k, v in sorted(t["set"].items()):
        args += ["--set", f"{k}={text(v)}"]
    args += ["--t-end", text(float(t["t_end"])), "--dt", text(dt), "--output-every", text(float(t["output_every"]))]
    return Run(tier, problem, integrator, level, dt, rtol, tuple(args), float(t.get("wall_limit", 600)),
               bool(t.get("run_file", True)))


def levels_of(problems, integrators, problem, integrator, tier):
    """The accuracy levels of one integrator on one problem in a tier, coarsest first."""
    _, p = problem_tier(problems, problem, tier)
    if integrators[integrator]["vary"] == "rtol":
        return [f"rtol{i}" for i in range(len(p["rtol"]))]
    return [f"dt{k}" for k in p["levels"]]


def reference_runs(tier, problems, integrators, problem):
    """The reference run of a parachute problem and its convergence check (a run at half its
    refinement), or [] for a problem with known answers."""
    ref = problem_tier(problems, problem, tier)[1]["reference"]
    if ref == "known":
        return []
    runs = [make_run(tier, problems, integrators, problem, ref["integrator"], f"dt{ref[k]}")
            for k in ("level", "check_level")]
    # The reference must finish: it gets four times a level's wall-clock limit (or its own). The
    # check level may also be one of the study's levels: the same run, with the longer limit.
    return [dataclasses.replace(r, wall_limit=float(ref.get("wall_limit", 4 * r.wall_limit))) for r in runs]


def study_runs(study, tier):
    """Every run a study needs in a tier: {key: Run}."""
    cfg = load_yaml(f"{study}.yaml")
    problems = load_yaml("problems.yaml")["problems"]
    integrators = load_yaml("integrators.yaml")["integrators"]
    runs = {}
    for problem in cfg["problems"]:
        for integ in cfg["integrators"]:
            levels = levels_of(problems, integrators, problem, integ, tier)
            if "level" in cfg:  # one level: the default step (dt0), IDA's middle tolerance
                levels = [levels[0] if levels[0].startswith("dt") else levels[len(levels) // 2]]
            for level in levels:
                r = make_run(tier, problems, integrators, problem, integ, level)
                runs[r.key] = r
        for r in reference_runs(tier, problems, integrators, problem):
            runs[r.key] = r  # replaces a level's run of the same key (its longer limit)
    return runs


def all_runs(tier, studies=STUDIES):
    runs = {}
    for s in studies:
        runs.update(study_runs(s, tier))
    return runs
