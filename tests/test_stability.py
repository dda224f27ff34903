"""Issue 5, items 3 and 4: extreme regimes on the CPU at coarse resolution.

Each scenario of the catalogue tests/stability_scenarios.py (impact speed 1 m/s .. 30 km/s, density ratios
10:1 and 1:10, fp32 far from the origin, time steps at and beyond the Courant limit, tensile loading with and
without artificial stress, zero/huge yield stress and G = 0, one/two particles and a body one particle thick)
must EITHER run within the stated tolerances (energy, momentum, u >= 0; their references are in the
catalogue's docstring) OR stop with a GuardTrip naming the quantity, and say which of the two it does; its
output directory is audited (all frames readable and finite, no half-written file).  Scenarios that violate
the contract today name the failing checks in `known` with the measured values and the reason: their other
checks must still pass, the failing ones are reported as xfail, and the test fails once they pass (strict),
so that the catalogue is updated when the solver is fixed.  The tests after the scenario list are
regression tests of issues found while building it.
"""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import stability_scenarios as S
import warpsph as ws
from warpsph import cases
from warpsph.checkpoint import read_checkpoint

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.slow
@pytest.mark.parametrize("sc", S.SCENARIOS, ids=[s.key for s in S.SCENARIOS])
def test_scenario(sc, tmp_path):
    o = S.run_scenario(sc, str(tmp_path / sc.key))
    failed = {k: txt for k, (ok, txt) in o.checks.items() if not ok}
    where = f"{sc.key}: {o.status} {o.message}"
    unexpected = {k: v for k, v in failed.items() if k not in sc.known}
    assert not unexpected, f"{where}\n{unexpected}"
    fixed = [k for k in sc.known if k not in failed]
    if fixed:
        pytest.fail(f"{sc.key}: known issue(s) {fixed} no longer show; update tests/stability_scenarios.py")
    if failed:
        pytest.xfail("; ".join(f"{k}: {v} ({sc.known[k]})" for k, v in failed.items()))


def test_every_regime_is_covered():
    regimes = {s.regime for s in S.SCENARIOS}
    assert regimes == {"impact speed", "density ratio", "fp32 offset", "time step", "tensile", "strength limits",
                       "few particles"}
    assert {s.expect for s in S.SCENARIOS} >= {"ran", "guard:dt"}
    assert all(s.expect in ("ran", "refused") or s.expect.startswith("guard:") for s in S.SCENARIOS)


@pytest.mark.slow
def test_cli_beyond_courant_limit_exits_3(tmp_path):
    """dt 5 % above the C = 1 step: exit code 3, the Courant guard named, the state restored to t = 0."""
    dt = 1.05 * S.bar_courant_step()
    out = tmp_path / "cli"
    r = subprocess.run([sys.executable, "-m", "warpsph.cases", "iron_bar", "--resolution", str(S.BAR_RES),
                        "--set", f"dt={dt!r}", "--t-end", "4e-6", "--frames", "2", "--out", str(out), "--quiet"],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 3, r.stderr
    assert "Courant limit" in r.stderr and "Traceback" not in r.stderr
    ck = read_checkpoint(str(out / "checkpoints" / "checkpoint.h5"))
    assert ck["attrs"]["step"] == 0 and np.all(np.isfinite(ck["state"]["F/x"]))


@pytest.mark.slow
def test_cli_at_adaptive_courant_limit_rk4_runs(tmp_path):
    """cfl = 1 (the largest accepted) with RK4 through the CLI: exit code 0."""
    r = subprocess.run([sys.executable, "-m", "warpsph.cases", "iron_bar", "--resolution", str(S.BAR_RES),
                        "--set", "cfl=1.0", "--set", "integrator=rk4", "--t-end", "10e-6", "--frames", "2",
                        "--out", str(tmp_path / "cli"), "--quiet"], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr


# ---- issues found while building the scenarios (fixed since; kept as regression tests) ---------------
def test_shape_across_a_mirror_is_clipped(tmp_path):
    """A shape given whole across a symmetry plane is clipped to the material side (its other half is
    the image); nothing may start behind a rigid wall (input error)."""
    sc = ws.Scene(geometry="plane", dx=0.1)
    sc.add_body(ws.Rectangle(-0.5, 0.5, 0.0, 0.5), S.UNIT)      # half of it lies at x < 0
    sc.add_boundary(ws.Mirror("x", 0.0))
    r = ws.run(sc, out=str(tmp_path / "m"), t_end=0.1, frames=1, quiet=True, write_frames=False)
    assert r.sim.n == 25 and r.summary["status"] == "completed"
    sc = ws.Scene(geometry="plane", dx=0.1)
    sc.add_body(ws.Rectangle(-0.5, 0.5, 0.0, 0.5), S.UNIT)
    sc.add_boundary(ws.Wall("x", 0.0))
    with pytest.raises(ws.InputError, match="behind the wall"):
        ws.run(sc, out=str(tmp_path / "w"), t_end=0.1, frames=1, quiet=True, write_frames=False)


@pytest.mark.slow
def test_kt_impact_plane_modern_runs(tmp_path):
    try:
        r = cases.get("kt_impact").run(out=str(tmp_path / "kt"), geometry="plane", resolution=3, gravity=0.0,
                                       relax_time=0.0, target_radius=60e3, target_depth=60e3, t_end=5.0, frames=1,
                                       write_frames=False)
    except ws.GuardTrip as e:
        raise AssertionError(f"guard {e.quantity!r}: {e}") from None
    assert r.summary["status"].startswith(("completed", "stopped"))


def test_elastic_collision_fluid_limit(tmp_path):
    out = tmp_path / "ec"
    try:
        cases.get("elastic_collision").run(out=str(out), shear_modulus=0.0, resolution=6, t_end=0.2, frames=1,
                                           write_frames=False)
    except Exception as e:                                     # noqa: BLE001
        raise AssertionError(f"{type(e).__name__}: {e}; summary.json written: {(out / 'summary.json').exists()}") \
            from None
    with open(out / "summary.json") as f:
        assert json.load(f)["status"] == "completed"


def test_energy_guard_frames_listed_once(tmp_path):
    """An energy-guard trip (here: a limit of 1e-5, below the bar's measured error) writes its frames and
    the last good state once each."""
    out = str(tmp_path / "eg")
    with pytest.raises(ws.GuardTrip) as e:
        ws.run(S.bar_scene(), out=out, t_end=40e-6, frames=8, quiet=True, energy_limit=1e-5)
    assert e.value.quantity == "energy"
    problems, dup, _, _ = S.audit(out)
    assert not problems and dup == 0, f"{problems}; {dup} duplicate .pvd entries"


@pytest.mark.parametrize("cfl", [0.6, 1.0])
def test_kdk_beyond_its_stable_courant_number_is_refused(tmp_path, cfl):
    """KDK above C = 0.5 (its measured stable range: at C = 0.6 the Taylor bar ends with an 18-24 % energy
    error that no guard notices below energy_limit = 0.2) is refused before anything runs, with one
    line naming the parameter and the allowed range; RK4 keeps up to 1."""
    with pytest.raises(ws.InputError, match=r"cfl .*kdk"):
        ws.run(S.bar_scene(cfl=cfl), out=str(tmp_path / "kdk"), t_end=40e-6, frames=4, quiet=True,
               write_frames=False)
    assert not (tmp_path / "kdk" / "summary.json").exists()
    S.bar_scene(cfl=1.0, integrator="rk4").physics.validated()


@pytest.mark.parametrize("sets", [["bogus=1"], ["pair_energy=x"], ["pair_energy=consistent", "density_method=summation"],
                                  ["pair_energy=consistent", "hoop_terms=lattice"], ["pair_energy=symmetric", "pair_weights=volume"],
                                  ["pair_energy=own", "axis_factor=kernel"]])
def test_catalogue_refuses_bad_options(tmp_path, sets):
    """benchmarks/stability.py --set: an unknown option, a bad value or options that exclude each other give one line
    on stderr and exit code 2 before any scenario runs; nothing is written."""
    doc = tmp_path / "cat.md"
    cmd = [sys.executable, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "benchmarks",
                                        "stability.py"), "--doc", str(doc)]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("error:")
    assert p.stdout == "" and not doc.exists()
