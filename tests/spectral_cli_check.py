"""parabench_spectral's JSON against closed forms written out here, and its bad-input exits.

usage: spectral_cli_check.py PARABENCH_SPECTRAL

Newmark, undamped, with β = ¼(½ + γ)²: the principal roots solve λ² − tr λ + det = 0 with
  tr = (2 − (γ + ½ − 2β)Ω²)/(1 + βΩ²),   det = (1 + (½ − γ + β)Ω²)/(1 + βΩ²)
(docs/integrators.md §1.10), and ρ∞ = (3 − 2γ)/(1 + 2γ). ξ̄ = −ln|λ₁|/θ, PE = Ω/θ − 1.
"""
import cmath
import json
import math
import subprocess
import sys

exe = sys.argv[1]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def close(x, y, rel, what):
    check(x is not None and abs(x - y) <= rel * max(abs(y), 1e-300), f"{what}: {x} != {y} (rel {rel})")


def newmark_props(omega, gamma):
    beta = 0.25 * (0.5 + gamma) ** 2
    d = 1 + beta * omega**2
    tr = (2 - (gamma + 0.5 - 2 * beta) * omega**2) / d
    det = (1 + (0.5 - gamma + beta) * omega**2) / d
    lam = (tr + cmath.sqrt(tr * tr - 4 * det)) / 2
    if lam.imag < 0:
        lam = lam.conjugate()
    theta = cmath.phase(lam)
    return {"rho": abs(lam), "xi_bar": -math.log(abs(lam)) / theta, "period_error": omega / theta - 1}


gamma, omega = 0.6, 0.1
run = subprocess.run([exe, "--integrator", "newmark", "--gamma", str(gamma), "--omega-h", str(omega)],
                     capture_output=True, text=True, check=True)
out = json.loads(run.stdout)
check(out["format"] == "parabench-spectral/1", f"format {out['format']}")
check(out["integrator"] == "newmark", f"integrator {out['integrator']}")
check(out["parameters"]["gamma"] == "0.6", f"parameters {out['parameters']}")
close(float(out["parameters"]["beta"]), 0.25 * 1.1**2, 1e-14, "beta")
check(out["xi"] == 0, f"xi {out['xi']}")
check(len(out["rows"]) == 1 and out["rows"][0]["omega_h"] == omega, f"rows {out['rows']}")
expected = newmark_props(omega, gamma)
for source in ("measured", "closed_form"):
    got = out["rows"][0][source]
    for key, value in expected.items():
        close(got[key], value, 1e-9, f"Omega {omega} {source} {key}")
rho_inf = (3 - 2 * gamma) / (1 + 2 * gamma)
check(out["rho_inf"]["omega_h"] == 1e6, f"rho_inf at {out['rho_inf']}")
for source in ("measured", "closed_form"):
    close(out["rho_inf"][source], rho_inf, 1e-9, f"rho_inf {source}")

# Central difference above its limit Ω = 2: real roots of λ² + 7λ + 1 (Ω = 3), so ξ̄ and PE are
# null.
out = json.loads(subprocess.run([exe, "--integrator", "central_difference", "--omega-h", "3"],
                                capture_output=True, text=True, check=True).stdout)
row = out["rows"][0]
close(row["measured"]["rho"], (7 + math.sqrt(45)) / 2, 1e-12, "central difference Omega 3 rho")
check(row["measured"]["xi_bar"] is None and row["closed_form"]["period_error"] is None, f"nulls {row}")

# Bad input: exit 2, the option named.
for args, named in [
    (["--integrator", "no_such", "--omega-h", "1"], "no_such"),
    (["--integrator", "newmark", "--gama", "0.6", "--omega-h", "1"], "gama"),
    (["--integrator", "newmark", "--gamma", "2", "--omega-h", "1"], "gamma"),
    (["--integrator", "newmark", "--omega-h", "0.1,x"], "--omega-h"),
    (["--integrator", "newmark", "--omega-h", "-1"], "--omega-h"),
    (["--integrator", "newmark", "--xi", "nan", "--omega-h", "1"], "--xi"),
    (["--integrator", "newmark"], "--omega-h"),
    (["--omega-h", "1"], "--integrator"),
]:
    r = subprocess.run([exe] + args, capture_output=True, text=True)
    check(r.returncode == 2 and named in r.stderr and not r.stdout,
          f"{args}: exit {r.returncode}, stderr {r.stderr!r}, stdout {r.stdout!r}")

for f in failures:
    print("FAILED:", f)
sys.exit(1 if failures else 0)
