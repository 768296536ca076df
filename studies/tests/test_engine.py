"""Tests of the study engine's own logic (run by CTest as studies.engine):
  /usr/bin/python3 -m unittest discover -s studies/tests -t studies
Every expected value is computed here independently (closed forms, hand-made data)."""
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest
from unittest import mock

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from engine import analysis as A  # noqa: E402
from engine import config as C  # noqa: E402
from engine import execute as E  # noqa: E402
from engine import results as R  # noqa: E402
from engine import tables as T  # noqa: E402


def summary(status="ok", qoi=None, t_final=1.0, reason="", cpu=1.0, steps=10):
    return {"status": status, "exit_code": 0 if status == "ok" else 1, "reason": reason, "t_final": t_final,
            "qoi": qoi or {}, "timing": {"cpu": cpu}, "counters": {"steps": steps}, "parameters": {}}


class OrderFitting(unittest.TestCase):
    def test_exact_power_laws(self):
        for p in (1.0, 2.0, 3.7):
            h = [0.1 / 2**k for k in range(4)]
            self.assertAlmostEqual(A.fit_order(h, [5 * x**p for x in h]), p, places=12)

    def test_noisy_data_gives_least_squares_slope(self):
        h = [1.0, 0.5, 0.25]
        e = [1.0, 0.25, 0.0625 * 1.1]
        # Least squares by hand on (log h, log e).
        xs, ys = [math.log(x) for x in h], [math.log(x) for x in e]
        mx, my = sum(xs) / 3, sum(ys) / 3
        slope = sum((a - mx) * (b - my) for a, b in zip(xs, ys)) / sum((a - mx) ** 2 for a in xs)
        self.assertAlmostEqual(A.fit_order(h, e), slope, places=12)
        self.assertNotAlmostEqual(slope, 2.0, places=3)

    def test_failed_levels_are_skipped_and_too_few_give_none(self):
        h = [0.4, 0.2, 0.1, 0.05]
        self.assertAlmostEqual(A.fit_order(h, [None, 0.04, 0.01, 0.0025]), 2.0, places=12)
        self.assertIsNone(A.fit_order(h, [None, None, 0.01, None]))
        self.assertIsNone(A.fit_order(h, [0.0, 0.0, 0.0, 0.0]))


class Errors(unittest.TestCase):
    def test_qoi_error_against_known_and_reference(self):
        s = summary(qoi={"period": {"value": 2.02, "known": 2.0}})
        self.assertAlmostEqual(A.qoi_error(s, "period"), 0.01, places=12)
        ref = summary(qoi={"period": {"value": 2.04}})
        self.assertAlmostEqual(A.qoi_error(s, "period", ref), 0.02 / 2.04, places=12)

    def test_failed_run_and_missing_values_have_no_error(self):
        self.assertIsNone(A.qoi_error(summary("fatal", {"period": {"value": 2.0, "known": 2.0}}), "period"))
        self.assertIsNone(A.qoi_error(summary(qoi={"period": {"value": None, "known": 2.0}}), "period"))
        self.assertIsNone(A.qoi_error(summary(qoi={}), "period"))

    def test_l2_probe_error_of_a_linear_drift(self):
        # x_ref = (t, 0, 0), x = (t + c t, 0, 0) on t in [0, 1]: ||c t|| / ||t|| = c exactly.
        t = [k / 10 for k in range(11)]
        c = 0.03
        err = A.l2_probe_error(t, [[(1 + c) * s, 0, 0] for s in t], t, [[s, 0, 0] for s in t])
        self.assertAlmostEqual(err, c, places=12)

    def test_l2_probe_error_interpolates_and_rejects_a_short_series(self):
        t_ref = [0.0, 0.5, 1.0]
        t = [0.0, 0.25, 0.5, 0.75, 1.0]
        x = [[s, 2 * s, 0] for s in t]
        self.assertAlmostEqual(A.l2_probe_error(t, x, t_ref, [[s, 2 * s, 0] for s in t_ref]), 0.0, places=14)
        self.assertIsNone(A.l2_probe_error(t[:3], x[:3], t_ref, [[s, 2 * s, 0] for s in t_ref]))

    def test_cost_to_reach_interpolates_log_log(self):
        # e = 1/c²: reaching 1e-2 needs c = 10, between the points c = 4 and c = 16.
        costs = [1.0, 4.0, 16.0]
        errs = [1 / c**2 for c in costs]
        self.assertAlmostEqual(A.cost_to_reach(costs, errs, 1e-2), 10.0, places=9)
        self.assertIsNone(A.cost_to_reach(costs, errs, 1e-5))
        self.assertEqual(A.cost_to_reach(costs, errs, 2.0), 1.0)
        self.assertAlmostEqual(A.cost_to_reach([4.0, None, 16.0], [1 / 16, None, 1 / 256], 1e-2), 10.0, places=9)

    def test_failure_text_names_time_status_and_reason(self):
        s = summary("fatal", t_final=0.35, reason="Newton diverged after 10 cuts")
        self.assertEqual(A.failure_text(s), "failed at t = 0.35 s (fatal: Newton diverged after 10 cuts)")


class RunFiles(unittest.TestCase):
    def test_probe_and_energy_read_from_a_run_file_with_a_known_answer(self):
        import h5py

        with tempfile.TemporaryDirectory() as d, mock.patch.object(R, "RUNS", d):
            key = "quick/p/i/dt1"
            os.makedirs(os.path.join(d, key))
            t = [k / 20 for k in range(21)]
            with h5py.File(os.path.join(d, key, "run.h5"), "w") as f:
                g = f.create_group("probes/payload")
                g["t"] = t
                g["x"] = [[2 * s, 0.0, -9.81 / 2 * s * s] for s in t]  # free fall with 2 m/s across
                e = f.create_group("energy")
                e["t"], e["balance"] = t, [0.001 * s for s in t]
            tt, x = R.probe(key, "payload")
            self.assertEqual(tt, t)
            self.assertAlmostEqual(x[-1][2], -4.905, places=12)
            self.assertEqual(R.energy(key)["balance"][-1], 0.001)
            self.assertIsNone(R.probe(key, "node_A"))
            self.assertIsNone(R.probe("quick/p/i/dt2", "payload"))  # no run file
            # The same run against itself has no error; shifted by 1 cm in z, the L2 error is exactly
            # 0.01 / ||x_ref - x_ref(0)||_L2 (trapezoidal sums computed here).
            self.assertEqual(A.l2_probe_error(tt, x, tt, x), 0.0)
            shifted = [[a, b, c + 0.01] for a, b, c in x]
            num = sum(0.5 * (0.01**2 + 0.01**2) * (t[k + 1] - t[k]) for k in range(20))
            den = sum(0.5 * (sum((a - b) ** 2 for a, b in zip(x[k], x[0]))
                             + sum((a - b) ** 2 for a, b in zip(x[k + 1], x[0]))) * (t[k + 1] - t[k])
                      for k in range(20))
            self.assertAlmostEqual(A.l2_probe_error(tt, shifted, tt, x), math.sqrt(num / den), places=12)


class Tables(unittest.TestCase):
    def test_table_with_failed_runs_in_every_format(self):
        st = {"commit": "abc", "machine": "cpu, 2 cores", "date": "today", "command": "studies/run.sh quick",
              "load": "1.0"}
        rows = [["Newmark γ = 0.5", "ok", 1.234567e-3, 2.01],
                ["central", A.failure_text(summary("unstable", t_final=0.1, reason="energy grew")), None, None]]
        t = T.Table("cross: Δt convergence", ["integrator", "status", "err", "order"], rows, ["a note"])
        md = t.markdown(st)
        self.assertIn("| Newmark γ = 0.5 | ok | 0.00123 | 2.01 |", md)
        self.assertIn("failed at t = 0.1 s (unstable: energy grew) | - | - |", md)
        self.assertIn("commit abc", md)
        lines = t.csv(st).splitlines()
        self.assertEqual(lines[5], "integrator,status,err,order")
        self.assertEqual(len(lines), 8)
        self.assertTrue(lines[0].startswith("# commit: abc"))
        tex = t.latex(st)
        self.assertIn(r"\toprule", tex)
        self.assertIn(r"\bottomrule", tex)
        self.assertIn(r"Newmark γ = 0.5 & ok & 0.00123 & 2.01 \\", tex)

    def test_latex_escapes_specials(self):
        t = T.Table("t", ["a_b"], [["50 % & $x$"]])
        self.assertIn(r"a\_b", t.latex())
        self.assertIn(r"50 \% \& \$x\$", t.latex())


class Config(unittest.TestCase):
    def test_every_study_expands_for_both_tiers(self):
        for tier in ("quick", "full"):
            for study in C.STUDIES:
                runs = C.study_runs(study, tier) if study != "stability" else {}
                if study == "stability":
                    searches = C.stability_searches(tier)
                    self.assertEqual(len(searches), 40)  # 5 problems × 8 integrators
                    for key, srch in searches.items():
                        self.assertEqual(key, srch.key)
                        self.assertNotIn("--dt", srch.args)  # the search sets it
                        self.assertGreaterEqual(srch.max_factor, 0.1)
                    continue
                self.assertTrue(runs)
                for key, r in runs.items():
                    self.assertEqual(key, r.key)
                    self.assertIn("--problem", r.args)
                    self.assertTrue(r.dt > 0)

    def test_variants_are_problems_of_their_own_with_their_parameters(self):
        runs = C.study_runs("eta", "full")
        r = runs["full/cross~eta_x3/genalpha_0/dt1"]
        self.assertIn("eta=1000", r.args)
        self.assertEqual(float(r.args[r.args.index("--t-end") + 1]), 20)  # the study's window: a steady descent
        ramp = C.study_runs("eta", "quick")["quick/cross~ramp_x2/genalpha_0/dt1"]
        self.assertIn("eta_ramp=0.6", ramp.args)  # the variant's own setting in the tier
        quick = C.study_runs("eta", "quick")["quick/cross~eta_x1/genalpha_0/dt1"]
        self.assertIn("eta_ramp=0.4", quick.args)  # the tier's common setting
        self.assertEqual(C.base_problem("cross~eta_x3"), "cross")

    def test_wrinkling_cases_share_the_default_law_runs_and_have_their_own_references(self):
        cfg = C.load_yaml("wrinkling.yaml")
        quick, full = C.study_cases(cfg, "quick"), C.study_cases(cfg, "full")
        self.assertEqual([c for c, _, _ in quick], ["cross", "cross~svk", "parafoil",
                                                    "parafoil~tension_field"])  # finer meshes: full only
        self.assertIn("parafoil~tension_field_0.1m", [c for c, _, _ in full])
        runs = C.study_runs("wrinkling", "full")
        alpha = C.study_runs("alpha", "full")
        # as_problem: the cross's default (tension-field) case is the α study's runs
        self.assertEqual(runs["full/cross/newmark_0.6/dt1"], alpha["full/cross/newmark_0.6/dt1"])
        self.assertNotIn("membrane_law=", " ".join(runs["full/cross/newmark_0.6/dt1"].args))
        svk = runs["full/cross~svk/newmark_0.6/dt1"]
        self.assertIn("membrane_law=svk", svk.args)
        self.assertEqual(svk.cpu_limit, 60)  # the study's limit for the problem
        tf = runs["full/parafoil~tension_field/newmark_0.6/dt1"]
        self.assertIn("membrane_law=tension_field", tf.args)
        fine = runs["full/parafoil~tension_field_0.1m/genalpha_0/dt2"]  # its reference (dt0/2)
        self.assertIn("mesh_size=0.1", fine.args)
        self.assertEqual(fine.args[fine.args.index("--t-end") + 1], "0.5")
        self.assertEqual(fine.cpu_limit, 4 * 150)
        self.assertNotIn("full/parafoil~tension_field_0.1m/newmark_0.55/dt1", runs)  # the variant's subset
        self.assertIn("full/parafoil~tension_field_0.15m/newmark_0.55/dt1", runs)
        self.assertIn("full/parafoil/newmark_0.6/dt16", runs)  # the SVK case's reference

    def test_newton_limits_come_from_the_problem_the_study_the_variant_and_scale_for_ida(self):
        problems = C.load_yaml("problems.yaml")["problems"]
        integrators = C.load_yaml("integrators.yaml")["integrators"]
        for tier in ("quick", "full"):
            _, t = C.problem_tier(problems, "cross", tier)
            r = C.make_run(tier, problems, integrators, "cross", "newmark_0.6", "dt1")
            self.assertEqual(r.newton_limit, t["newton_limit"])
            ida = C.make_run(tier, problems, integrators, "cross", "ida_o2", "rtol1")
            self.assertEqual(ida.newton_limit, round(t["newton_limit"] * integrators["ida_o2"]["newton_scale"]["default"]))
            ring = C.make_run(tier, problems, integrators, "ringslot", "ida_o5", "rtol1")
            _, rt = C.problem_tier(problems, "ringslot", tier)
            self.assertEqual(ring.newton_limit, rt["newton_limit"])  # the ring-slot's own scale, 1
        sdof = C.make_run("full", problems, integrators, "sdof", "newmark_0.5", "dt1")
        self.assertIsNone(sdof.newton_limit)  # a verification problem: the CPU limit alone
        runs = C.study_runs("dt_convergence", "full")
        ref = runs["full/ringslot/newmark_0.6/dt16"]  # its own limits (problems.yaml)
        self.assertEqual((ref.cpu_limit, ref.newton_limit), (240, 10000))
        cross_ref = runs["full/cross/genalpha_0/dt16"]  # four times a level's
        self.assertEqual(cross_ref.newton_limit, 4 * problems["cross"]["tiers"]["full"]["newton_limit"])
        eta = C.study_runs("eta", "full")["full/cross~eta_x3/genalpha_0/dt1"]
        self.assertEqual(eta.newton_limit, C.load_yaml("eta.yaml")["newton_limits"]["full"]["cross"])
        fine = C.study_runs("wrinkling", "full")
        self.assertEqual(fine["full/parafoil~svk_0.1m/newmark_0.6/dt1"].newton_limit, 2200)  # the variant's own
        self.assertEqual(fine["full/parafoil~svk_0.1m/genalpha_0/dt2"].newton_limit, 4 * 2200)  # its reference
        searches = C.stability_searches("full")
        self.assertEqual(searches["full/ringslot/newmark_0.5/stability"].newton_limit, 1600)
        self.assertIsNone(searches["full/pendulum/newmark_0.5/stability"].newton_limit)

    def test_stability_search_brackets_and_bisects_to_the_resolution(self):
        from engine import stability_search as S

        class Fake(S.Searcher):
            """Trials pass below a known limit, without running parabench."""

            def __init__(self, limit, bound=64.0, **kw):
                srch = C.Search("quick", "p", "i", (), 1.0, 1.0, False, bound)
                super().__init__(srch, None, kw.get("resolution", 0.05), bound, 1 / 64)
                self.limit = limit

            def trial(self, f):
                t = {"factor": f, "passes": f <= self.limit, "failure_mode": None if f <= self.limit else "energy growth",
                     "reason": ""}
                self.trials[f] = t
                return t

        for limit in (0.3, 1.0, 5.7, 1000.0):
            d = Fake(limit).run()
            if limit > 64:
                self.assertFalse(d["bounded_above"])
                self.assertEqual(d["largest_stable_factor"], 64.0)
                continue
            lo, hi = d["largest_stable_factor"], d["smallest_failing_factor"]
            self.assertLessEqual(lo, limit)
            self.assertGreater(hi, limit)
            self.assertLessEqual(hi / lo, 1.05)
            self.assertEqual(d["failure_mode"], "energy growth")
        # A bound that is not a power of two is tried itself: 1.875 (a 15-step window), not only 1.
        d = Fake(1000.0, bound=1.875).run()
        self.assertEqual(d["largest_stable_factor"], 1.875)
        self.assertFalse(d["bounded_above"])
        d = Fake(1.5, bound=1.875).run()
        self.assertLessEqual(d["largest_stable_factor"], 1.5)
        self.assertGreater(d["smallest_failing_factor"], 1.5)

    def test_failure_modes(self):
        from engine import stability_search as S

        self.assertEqual(S.failure_mode({"status": "unstable", "reason": "KE + SE ... times the energy"}),
                         "energy growth")
        self.assertEqual(S.failure_mode({"status": "fatal", "reason": "unstable at t = 1: non-finite state"}),
                         "non-finite state")
        self.assertIn("Newton divergence", S.failure_mode({"status": "recoverable", "reason": "Newton: no convergence"}))
        self.assertEqual(S.failure_mode({"status": "cpu_limit", "reason": ""}), "CPU-time limit")
        self.assertEqual(S.failure_mode({"status": "wall_limit", "reason": ""}), "hang (wall-time backstop)")
        self.assertEqual(S.failure_mode({"status": "newton_limit", "reason": ""}), "Newton-iteration limit")
        self.assertIsNone(S.failure_mode({"status": "ok"}))

    def test_levels_halve_the_step_and_ida_varies_rtol(self):
        problems = C.load_yaml("problems.yaml")["problems"]
        integrators = C.load_yaml("integrators.yaml")["integrators"]
        r1 = C.make_run("quick", problems, integrators, "sdof", "newmark_0.5", "dt1")
        r4 = C.make_run("quick", problems, integrators, "sdof", "newmark_0.5", "dt4")
        self.assertAlmostEqual(r1.dt / r4.dt, 4.0, places=14)
        ida = C.make_run("quick", problems, integrators, "sdof", "ida_o2", "rtol1")
        self.assertEqual(ida.rtol, problems["sdof"]["rtol"][1])
        self.assertIn("--rtol", ida.args)
        # The output interval is a multiple of every step (no step is cut to land on an output).
        for name in problems:
            for tier in ("quick", "full"):
                _, t = C.problem_tier(problems, name, tier)
                ref = t["reference"]
                for k in t["levels"] + ([ref["level"], ref["check_level"]] if ref != "known" else []):
                    n = t["output_every"] / (t["dt0"] / k)
                    self.assertAlmostEqual(n, round(n), places=9, msg=f"{name} {tier} level {k}")

    def test_shared_runs_have_one_key(self):
        a, b = C.study_runs("dt_convergence", "quick"), C.study_runs("work_precision", "quick")
        shared = set(a) & set(b)
        self.assertTrue(shared)
        for k in shared:
            self.assertEqual(a[k].args, b[k].args)


class Execute(unittest.TestCase):
    def test_a_crashed_run_becomes_a_data_point(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "fake")
            with open(fake, "w") as f:
                f.write("#!/bin/sh\nkill -SEGV $$\n")
            os.chmod(fake, 0o755)
            self.assertEqual(E.run(fake, os.path.join(d, "r"), ["--problem", "x"], 10), 0)
            with open(os.path.join(d, "r", "summary.json")) as f:
                s = json.load(f)
            self.assertEqual(s["status"], "crashed")
            self.assertIn("exit code", s["reason"])

    def test_cpu_limit_stops_a_busy_run(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "fake")
            with open(fake, "w") as f:
                f.write("#!/bin/sh\nwhile :; do :; done\n")
            os.chmod(fake, 0o755)
            t0 = time.monotonic()
            self.assertEqual(E.run(fake, os.path.join(d, "r"), [], 0.3, wall_backstop=60), 0)
            self.assertLess(time.monotonic() - t0, 30)  # stopped by the CPU limit, not the backstop
            with open(os.path.join(d, "r", "summary.json")) as f:
                s = json.load(f)
            self.assertEqual(s["status"], "cpu_limit")
            self.assertIn("CPU-time limit of 0.3 s", s["reason"])
            self.assertGreater(s["timing"]["cpu"], 0.3)  # the CPU it had used when stopped

    def test_a_sleeping_run_is_not_charged_but_the_backstop_stops_it(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "fake")
            with open(fake, "w") as f:
                f.write("#!/bin/sh\nexec sleep 30\n")
            os.chmod(fake, 0o755)
            t0 = time.monotonic()
            self.assertEqual(E.run(fake, os.path.join(d, "r"), [], 0.2, wall_backstop=1.0), 0)
            self.assertGreaterEqual(time.monotonic() - t0, 1.0)  # sleeping uses no CPU: the 0.2 s limit never fires
            with open(os.path.join(d, "r", "summary.json")) as f:
                s = json.load(f)
            self.assertEqual(s["status"], "wall_limit")
            self.assertIn("hang", s["reason"])

    def test_cpu_seconds_of_a_live_and_a_gone_process(self):
        self.assertGreaterEqual(E.cpu_seconds(os.getpid()), 0.0)
        self.assertIsNone(E.cpu_seconds(2 ** 22 + 12345))

    def test_a_run_interrupted_from_outside_is_not_a_data_point(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "fake")
            with open(fake, "w") as f:  # writes the summary parabench writes on SIGTERM, exits 130
                f.write("#!/bin/sh\nfor a; do [ \"$prev\" = --summary ] && s=$a; prev=$a; done\n"
                        "printf '{\"status\": \"interrupted\", \"reason\": \"SIGTERM\"}' > \"$s\"\nexit 130\n")
            os.chmod(fake, 0o755)
            self.assertEqual(E.run(fake, os.path.join(d, "r"), ["--problem", "x"], 10), 3)
            self.assertFalse(os.path.exists(os.path.join(d, "r", "summary.json")))

    def test_a_signal_to_the_engine_reaches_the_run_and_leaves_no_data_point(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "fake")
            with open(fake, "w") as f:  # on SIGTERM writes the summary parabench writes then, exits 143
                f.write("#!/bin/sh\nfor a; do [ \"$prev\" = --summary ] && s=$a; prev=$a; done\n"
                        "trap 'printf \"{\\\"status\\\": \\\"interrupted\\\"}\" > \"$s\"; exit 143' TERM\n"
                        "touch \"$(dirname \"$0\")/started\"\nwhile :; do sleep 0.05; done\n")
            os.chmod(fake, 0o755)
            engine = subprocess.Popen([sys.executable, "-m", "engine.execute", "--parabench", fake, "--dir",
                                       os.path.join(d, "r"), "--cpu-limit", "60", "--", "--problem", "x"],
                                      cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                      stderr=subprocess.PIPE, text=True)
            for _ in range(200):  # until the run is on
                if os.path.exists(os.path.join(d, "started")):
                    break
                time.sleep(0.05)
            engine.send_signal(signal.SIGTERM)
            _, err = engine.communicate(timeout=30)
            self.assertEqual(engine.returncode, 3, err)
            self.assertIn("interrupted from outside (SIGTERM)", err)
            self.assertFalse(os.path.exists(os.path.join(d, "r", "summary.json")))

    def test_a_newton_limit_is_passed_on_and_its_stop_is_a_status_of_its_own(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "fake")
            with open(fake, "w") as f:  # records its arguments; stops as parabench does at --max-newton
                f.write("#!/bin/sh\necho \"$@\" > \"$(dirname \"$0\")/args\"\n"
                        "for a; do [ \"$prev\" = --summary ] && s=$a; prev=$a; done\n"
                        "printf '{\"status\": \"fatal\", \"reason\": \"Newton-iteration limit 7 reached at t = 0.1 "
                        "(7 iterations)\"}' > \"$s\"\nexit 1\n")
            os.chmod(fake, 0o755)
            self.assertEqual(E.run(fake, os.path.join(d, "r"), ["--problem", "x"], 10, newton_limit=7), 0)
            with open(os.path.join(d, "args")) as f:
                self.assertIn("--max-newton 7", f.read())
            with open(os.path.join(d, "r", "summary.json")) as f:
                s = json.load(f)
            self.assertEqual(s["status"], "newton_limit")
            self.assertIn("limit of 7 Newton iterations", s["reason"])
            # Without a Newton limit the same stop is parabench's fatal status, untouched.
            self.assertEqual(E.run(fake, os.path.join(d, "q"), ["--problem", "x"], 10), 0)
            with open(os.path.join(d, "q", "summary.json")) as f:
                self.assertEqual(json.load(f)["status"], "fatal")
            with self.assertRaises(ValueError):
                E.run(fake, os.path.join(d, "z"), [], 10, newton_limit=0)

    def test_the_cpu_limit_is_a_backstop_at_three_times_with_a_newton_limit(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "fake")
            with open(fake, "w") as f:
                f.write("#!/bin/sh\nwhile :; do :; done\n")
            os.chmod(fake, 0o755)
            self.assertEqual(E.run(fake, os.path.join(d, "r"), [], 0.2, wall_backstop=60, newton_limit=5), 0)
            with open(os.path.join(d, "r", "summary.json")) as f:
                s = json.load(f)
            self.assertEqual(s["status"], "cpu_limit")
            self.assertGreater(s["timing"]["cpu"], E.BACKSTOP_FACTOR * 0.2)

    @unittest.skipUnless(os.environ.get("PARABENCH"), "PARABENCH (the built binary) not set: CTest sets it")
    def test_the_real_binary_stops_at_the_same_iteration_every_time(self):
        exe = os.environ["PARABENCH"]
        with tempfile.TemporaryDirectory() as d:
            finals = []
            for name in ("a", "b"):
                args = ["--problem", "pendulum", "--integrator", "newmark", "--t-end", "6.4", "--dt", "0.01"]
                self.assertEqual(E.run(exe, os.path.join(d, name), args, 60, run_file=False, newton_limit=50), 0)
                with open(os.path.join(d, name, "summary.json")) as f:
                    s = json.load(f)
                self.assertEqual(s["status"], "newton_limit", s.get("reason"))
                n = s["counters"]["newton_iters"]
                self.assertGreaterEqual(n, 50)  # checked between steps: at most one step's iterations more
                self.assertLess(n, 50 + 25)
                self.assertLess(s["t_final"], 6.4)
                finals.append((n, s["t_final"], s["counters"]["steps"]))
            self.assertEqual(finals[0], finals[1])

    def test_bad_input_is_the_workflows_error(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "fake")
            with open(fake, "w") as f:
                f.write("#!/bin/sh\necho 'parabench: --bogus: unknown option' >&2\nexit 2\n")
            os.chmod(fake, 0o755)
            with mock.patch("sys.stderr"):
                self.assertEqual(E.run(fake, os.path.join(d, "r"), [], 10), 2)


if __name__ == "__main__":
    unittest.main()
