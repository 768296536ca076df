"""Study configuration: expands studies/config/*.yaml into the parabench runs a tier needs.

A run is identified by its key "<tier>/<problem>/<integrator>/<level>", where level is "dt<k>"
(the step dt0/k) or "rtol<i>" (IDA's i-th tolerance). The same key is the same command, so runs
shared by several studies are run once. A study may vary a problem's parameters: its variant
"<problem>~<name>" (extra --set parameters, its own window) is a problem of its own in the key.
The stability study's searches are keyed "<tier>/<problem>/<integrator>/stability": one job each,
which runs its trials itself (engine/stability_search.py).
"""
import dataclasses
import os

import yaml

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # studies/
CONFIG = os.path.join(HERE, "config")
STUDIES = ("dt_convergence", "energy_error", "work_precision", "alpha", "eta", "lambda", "stability", "wrinkling")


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
    cpu_limit: float = 600.0  # s
    run_file: bool = True  # False for a model without a structural mesh (no --out)
    newton_limit: int | None = None  # Newton iterations (parabench --max-newton); None: the CPU limit decides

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


def make_run(tier, problems, integrators, problem, integrator, level, variant=None, extra_params=None):
    """The run of `integrator` at `level` on `problem`, or on its variant {"name", "set", "t_end",
    "args"} (the key's problem is then "<problem>~<name>")."""
    _, t = problem_tier(problems, problem, tier)
    if integrator not in integrators:
        raise ValueError(f"studies/config: unknown integrator '{integrator}' (integrators.yaml)")
    spec = integrators[integrator]
    params = dict(spec.get("params", {}))
    params.update(extra_params or {})
    if variant:
        t = dict(t)
        t["set"] = {**t["set"], **variant.get("set", {})}
        if variant.get("t_end") is not None:
            t["t_end"] = variant["t_end"]
    dt, rtol = float(t["dt0"]), None
    if level.startswith("dt"):
        dt /= int(level[2:])
    elif level.startswith("rtol"):
        rtol = float(t["rtol"][int(level[4:])])
        params["rtol"] = rtol
        if spec.get("atol_equals_rtol"):  # adaptive steps: atol on the motion's scale (1 m, 1 m/s)
            params["atol"] = rtol
    else:
        raise ValueError(f"bad level '{level}'")
    args = ["--problem", problem, "--integrator", spec["integrator"]]
    for k, v in sorted(params.items()):
        args += [f"--{k}", text(v)]
    for k, v in sorted(t["set"].items()):
        args += ["--set", f"{k}={text(v)}"]
    args += ["--t-end", text(float(t["t_end"])), "--dt", text(dt), "--output-every", text(float(t["output_every"]))]
    args += [str(a) for a in spec.get("args", [])]
    if variant:
        args += [str(a) for a in variant.get("args", [])]
    name = f"{problem}~{variant['name']}" if variant else problem
    cpu = float(variant.get("cpu_limit") or t.get("cpu_limit", 600)) if variant else float(t.get("cpu_limit", 600))
    newton = (variant or {}).get("newton_limit") or t.get("newton_limit")
    return Run(tier, name, integrator, level, dt, rtol, tuple(args), cpu, bool(t.get("run_file", True)),
               scaled_newton_limit(spec, newton, problem))


def scaled_newton_limit(spec, limit, problem):
    """A run's Newton-iteration limit: the problem's, times the integrator's newton_scale (IDA's
    iterations reuse its Jacobian and cost a fraction of an in-house one; integrators.yaml): a
    number, or {problem: scale, default: scale}."""
    if limit is None:
        return None
    scale = spec.get("newton_scale", 1)
    if isinstance(scale, dict):
        scale = scale.get(problem, scale.get("default", 1))
    return int(round(float(limit) * float(scale)))


def with_reference_limits(run, ref):
    """A reference run's limits: its own (cpu_limit, newton_limit) or four times a level's."""
    newton = ref.get("newton_limit")
    if newton is None and run.newton_limit is not None:
        newton = 4 * run.newton_limit
    return dataclasses.replace(run, cpu_limit=float(ref.get("cpu_limit", 4 * run.cpu_limit)),
                               newton_limit=None if newton is None else int(newton))


def base_problem(name):
    """The problems.yaml name of a run's problem ("cross~eta_x3" -> "cross")."""
    return name.split("~", 1)[0]


def study_integrators(cfg, problem):
    """The integrators a study runs on a problem: its list, or its per-problem map."""
    ints = cfg["integrators"]
    if isinstance(ints, dict):
        v = ints[problem]
        return v if isinstance(v, list) else [v]
    return ints


def study_variants(cfg, problem, tier):
    """A study's variants of a problem in a tier: [{"name", "set", "t_end", "args", ...}]; [] for
    a study that runs the problem as it is. A tier's "t_end" (per problem) applies to every variant.
    A variant with "only: [tiers]" exists in those tiers only; one with "as_problem: true" is the
    problem itself (its runs are the problem's own, shared with the other studies)."""
    vs = (cfg.get("variants") or {}).get(problem)
    if not vs:
        return []
    t_end = ((cfg.get("windows") or {}).get(tier) or {}).get(problem)
    out = []
    for name, v in vs.items():
        v = dict(v or {})
        if tier not in v.pop("only", [tier]):
            continue
        tiers = v.pop("tiers", {}) or {}
        v.update(tiers.get(tier, {}))
        v["name"] = name
        if v.get("as_problem"):
            out.append(v)
            continue
        common = ((cfg.get("common") or {}).get(tier) or {}).get(problem) or {}
        v["set"] = {**common, **v.get("set", {})}
        if t_end is not None and "t_end" not in v:
            v["t_end"] = t_end
        for key in ("cpu_limit", "newton_limit"):
            limit = ((cfg.get(key + "s") or {}).get(tier) or {}).get(problem)
            if limit is not None:
                v.setdefault(key, limit)
        out.append(v)
    return out


def variant_problem(problem, variant):
    """The problem name of a variant's runs: "cross~tension_field", or "cross" for as_problem."""
    return problem if variant.get("as_problem") else f"{problem}~{variant['name']}"


def study_cases(cfg, tier):
    """The per-case tables of a study: its problems, or (per_variant_tables) each problem's
    variants as [(table name, problem, variant or None)]."""
    if not cfg.get("per_variant_tables"):
        return [(p, p, None) for p in cfg["problems"]]
    return [(variant_problem(p, v), p, v) for p in cfg["problems"] for v in study_variants(cfg, p, tier)]


def variant_references(cfg, tier, problems, integrators, problem, variant):
    """A variant's own reference run and its convergence check (study key variant_reference:
    {problem: {integrator, level, check_level}}, a variant's "reference" overriding it), or []
    (as_problem: the problem's reference)."""
    ref = (cfg.get("variant_reference") or {}).get(problem)
    if not ref or variant.get("as_problem"):
        return []
    ref = {**ref, **(variant.get("reference") or {})}
    runs = [make_run(tier, problems, integrators, problem, ref["integrator"], f"dt{ref[k]}", variant)
            for k in ("level", "check_level")]
    return [with_reference_limits(r, ref) for r in runs]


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
    # The reference must finish: it gets four times a level's limits (or its own). The check
    # level may also be one of the study's levels: the same run, with the longer limits.
    return [with_reference_limits(r, ref) for r in runs]


@dataclasses.dataclass(frozen=True)
class Search:
    """One stability search: the largest step of `integrator` that completes `problem`'s window."""
    tier: str
    problem: str
    integrator: str
    args: tuple  # parabench arguments without --dt
    dt0: float  # the problem's base step (s): the search reports multiples of it
    cpu_limit: float  # per trial (s)
    start_from_estimate: bool  # central difference: start at its Δt_crit estimate
    max_factor: float  # the search's upper bound on f (max_factor, and t_end / (8 dt0))
    newton_limit: int | None = None  # per trial (Newton iterations); None: the CPU limit decides

    @property
    def key(self):
        return f"{self.tier}/{self.problem}/{self.integrator}/stability"


def stability_searches(tier):
    """The stability study's searches in a tier: {key: Search}."""
    cfg = load_yaml("stability.yaml")
    problems = load_yaml("problems.yaml")["problems"]
    integrators = load_yaml("integrators.yaml")["integrators"]
    out = {}
    for problem in cfg["problems"]:
        w = cfg["windows"][tier][problem]
        for integ in cfg["integrators"]:
            explicit = integrators[integ]["integrator"] == "central_difference"
            t_end = float(w.get("cd_t_end", w["t_end"]) if explicit else w["t_end"])
            variant = {"name": "stability", "set": w.get("set", {}), "t_end": t_end}
            extra = (cfg.get("integrator_params") or {}).get(integ, {})
            r = make_run(tier, problems, integrators, problem, integ, "dt1", variant, extra)
            args = list(r.args)
            for opt in ("--dt", "--output-every"):
                i = args.index(opt)
                del args[i:i + 2]
            args += ["--output-every", text(t_end)]
            _, t = problem_tier(problems, problem, tier)
            dt0 = float(w.get("dt0", t["dt0"]))
            bound = float((cfg.get(tier) or {}).get("max_factor", cfg.get("max_factor", 64)))
            s = Search(tier, problem, integ, tuple(args), dt0, float(w["cpu_limit"]), explicit,
                       min(bound, t_end / (8 * dt0)), scaled_newton_limit(integrators[integ], w.get("newton_limit"), problem))
            out[s.key] = s
    return out


def study_runs(study, tier):
    """Every run a study needs in a tier: {key: Run} (the stability study: none, its searches run
    their own trials)."""
    cfg = load_yaml(f"{study}.yaml")
    problems = load_yaml("problems.yaml")["problems"]
    integrators = load_yaml("integrators.yaml")["integrators"]
    runs = {}
    if study == "stability":
        return runs
    for problem in cfg["problems"]:
        variants = study_variants(cfg, problem, tier)
        if variants:
            for v in variants:
                for integ in v.get("integrators") or study_integrators(cfg, problem):
                    if v.get("as_problem"):
                        r = make_run(tier, problems, integrators, problem, integ, "dt1")
                    else:
                        r = make_run(tier, problems, integrators, problem, integ, "dt1", v, v.get("params"))
                    runs[r.key] = r
                for r in variant_references(cfg, tier, problems, integrators, problem, v):
                    runs[r.key] = r
            if any(v.get("as_problem") for v in variants):
                for r in reference_runs(tier, problems, integrators, problem):
                    runs[r.key] = r
            if not cfg.get("references", False):
                continue
        for integ in study_integrators(cfg, problem):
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
