"""Measure the extreme-regime scenarios and regenerate docs/stability.md.

    python benchmarks/stability.py                      # all scenarios, writes docs/stability.md
    python benchmarks/stability.py --only speed_1 cfl_   # a subset (key prefixes), no doc unless --doc
    python benchmarks/stability.py --out-dir /tmp/stab   # keep the run directories
    python benchmarks/stability.py --no-sweep --set pair_energy=consistent --doc /tmp/cat.md   # with an option

The scenarios, their tolerances (with references) and the known contract violations are the test-support
catalogue tests/stability_scenarios.py (the one tests/test_stability.py runs); this script only runs them,
prints one line each and writes the Markdown table.  The notes below quote the measured values of this run
(nothing in docs/stability.md is hand-kept).
"""
import argparse
import os
import platform
import shutil
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for p in (ROOT, os.path.join(ROOT, "tests")):
    if p not in sys.path:
        sys.path.insert(0, p)

import stability_scenarios as S  # noqa: E402

_fmt = S._fmt


def _m(O, key, name, spec=".3g"):
    o = O.get(key)
    if o is None or name not in o.metrics:
        return "n/a"
    return format(o.metrics[name], spec)


def _e(O, key, attr="energy_error", spec=".2g"):
    o = O.get(key)
    return "n/a" if o is None or getattr(o, attr) is None else format(getattr(o, attr), spec)


def _st(O, key):
    o = O.get(key)
    return "n/a" if o is None else o.status.replace("guard:", "guard ")


def notes(O):
    """Notes per regime from the outcomes of this run (O: key -> Outcome)."""
    return {
        "impact speed": (
            "An axisymmetric basalt sphere onto a basalt cylinder (Tillotson + Collins strength, no gravity, no "
            f"walls) at 1 m/s ({_st(O, 'speed_1')}), 100 m/s ({_st(O, 'speed_100')}), 5 km/s "
            f"({_st(O, 'speed_5000')}) and 30 km/s ({_st(O, 'speed_30000')}); energy errors "
            f"{_e(O, 'speed_1')}, {_e(O, 'speed_100')}, {_e(O, 'speed_5000')}, {_e(O, 'speed_30000')}.  At 1 m/s "
            f"no plastic strain (eps_p max {_m(O, 'speed_1', 'eps_p_max', '.2g')}); at 30 km/s u exceeds "
            "Tillotson's complete-vaporisation energy.  Axial momentum errors (1 m/s: "
            f"{_e(O, 'speed_1', 'momentum_error')}, 30 km/s: {_e(O, 'speed_30000', 'momentum_error')}; "
            "tolerance 2 %): with the (r, z) default, the work-conjugate form, the axis images' forces are the "
            "transpose of the continuity equation's pair terms (docs/axisymmetric.md sections 18-20); with "
            "pair_energy = symmetric, the default until 2026-12-25, the 1 m/s run ended at 4.2e-2.  u_min over the "
            f"frames {_m(O, 'speed_1', 'u_min_all')} J/kg at 1 m/s ({_m(O, 'speed_1', 'e0')} J/kg = e0), "
            f"{_m(O, 'speed_100', 'u_min_all')} J/kg at 100 m/s (e0 {_m(O, 'speed_100', 'e0')} J/kg).  The "
            "kt_impact case itself (gravity, lithostatic target) runs at 30 km/s "
            f"({_st(O, 'kt_case_3e4')}, u_min {_m(O, 'kt_case_3e4', 'u_min_all')} J/kg)."),
        "density ratio": (
            "Armco iron (Mie-Grueneisen, von Mises) against an ice-like Tillotson material (ratio exactly 10), "
            f"axisymmetric.  Outcomes: iron into ice at 1 km/s {_st(O, 'density_10to1_1000')}, ice into iron "
            f"{_st(O, 'density_1to10_1000')}; at 5 km/s {_st(O, 'density_10to1_5000')} and "
            f"{_st(O, 'density_1to10_5000')}.  Energy errors {_e(O, 'density_10to1_1000')}, "
            f"{_e(O, 'density_1to10_1000')}, {_e(O, 'density_10to1_5000')}, {_e(O, 'density_1to10_5000')}; axial "
            f"momentum errors {_e(O, 'density_10to1_1000', 'momentum_error')}, "
            f"{_e(O, 'density_1to10_1000', 'momentum_error')}, {_e(O, 'density_10to1_5000', 'momentum_error')}, "
            f"{_e(O, 'density_1to10_5000', 'momentum_error')}; u_min/e0 {_ratio(O, 'density_10to1_1000')}, "
            f"{_ratio(O, 'density_1to10_1000')}, {_ratio(O, 'density_10to1_5000')}, "
            f"{_ratio(O, 'density_1to10_5000')}.  The volume-weighted continuity sum of the (r, z) default "
            "(Colagrossi & Landrini 2003) keeps a light particle among heavy ones from being driven to zero "
            "density; with pair_energy = symmetric, the default until 2026-12-25, all four stopped on a guard "
            "(sound speed, energy, density, density) with u_min/e0 -0.068, -18, -0.18, -13."),
        "fp32 offset": (
            "The solver stores positions relative to the centre of the initial bounding box (the axis stays at "
            "r = 0; warpsph/solver.py), so a scene far from the origin costs fp32 nothing: the bar shifted by "
            f"1e6 m gives L/L0 {_m(O, 'fp_fp32_1e+06', 'length_ratio', '.5f')} in fp32 against "
            f"{_m(O, 'fp_fp64_0', 'length_ratio', '.5f')} in fp64 at the origin (the sweep below)."),
        "time step": (
            f"The fixed-dt guard compares dt with the C = 1 step of the current state ({S.bar_courant_step():.3g} s "
            "at t = 0 of the bar; the signal speed includes the viscous term).  At exactly that step KDK stops at "
            f"the first guard read ({_st(O, 'cfl_fixed_1_kdk')}): the shock raises the signal speed, so the "
            f"limit falls below the fixed dt.  At 1.05 x both integrators stop ({_st(O, 'cfl_fixed_1.05_kdk')}, "
            f"{_st(O, 'cfl_fixed_1.05_rk4')}) and the "
            f"state is restored to t = 0 (CLI: exit code 3).  RK4 runs at 0.9 x the limit "
            f"({_st(O, 'cfl_fixed_0.9_rk4')}) and adaptively at C = 1 ({_st(O, 'cfl_adaptive_1_rk4')}).  KDK is "
            "unstable above C ~ 0.5 (at C = 0.6 the bar ended with an 18-24 % energy error that no guard below "
            "energy_limit = 0.2 noticed), so Physics refuses cfl > 0.5 with KDK: C = 0.6 "
            f"({_st(O, 'cfl_adaptive_0.6_kdk')}) and C = 1 ({_st(O, 'cfl_adaptive_1_kdk')}) are refused (exit 2)."),
        "tensile": (
            "Without artificial stress the rubber rings show the tensile instability (Swegle et al. 1995; Gray, "
            f"Monaghan & Swift 2001): nearest-neighbour distance down to {_m(O, 'rings_plain', 'min_pair_dx', '.2f')} "
            f"dx, {_m(O, 'rings_plain', 'clump_fraction', '.1%')} of the particles closer than dx/2, restitution "
            f"{_m(O, 'rings_plain', 'restitution', '.2f')}.  Energy and momentum are conserved all along "
            f"({_e(O, 'rings_plain')}, {_e(O, 'rings_plain', 'momentum_error')}), so no guard can notice.  With "
            f"Monaghan's artificial stress (eps = 0.3, n = 4) the spacing stays above "
            f"{_m(O, 'rings_as', 'min_pair_dx', '.2f')} dx and the rings bounce back (restitution "
            f"{_m(O, 'rings_as', 'restitution', '.2f')}).  Both runs reach negative u (u_min/e0 "
            f"{_ratio(O, 'rings_plain')} and {_ratio(O, 'rings_as')}) in plane strain, i.e. not through the axis "
            "(known issue, see the catalogue)."),
        "strength limits": (
            f"Y0 = 0: S = 0 every step and the bar flows like a fluid (L/L0 {_m(O, 'yield_0', 'length_ratio')} "
            f"at 40 us).  Y0 = 1e11 Pa: no plastic strain, the bar rebounds at {_m(O, 'yield_1e11', 'vy', '.0f')} "
            "m/s, length kept.  G = 0: a fluid pair of squares (the strength terms compiled out) hands part of "
            f"its momentum on (body 2 at {_m(O, 'fluid_G0', 'v2')} after t = 3; the 1D theory's complete "
            "transfer needs a lateral confinement that a fluid square lacks).  u_min/e0 of the two bars "
            f"{_ratio(O, 'yield_0')}, {_ratio(O, 'yield_1e11')} (with pair_energy = symmetric, the (r, z) default "
            "until 2026-12-25: -2.3 at Y0 = 0, and L/L0 1.0103 at Y0 = 1e11 Pa)."),
        "few particles": (
            "A single particle moves exactly ballistically (energy error "
            f"{_e(O, 'one_particle')}); next to the axis it stays at r = dx/2; against a wall it bounces off "
            f"its own image; two particles bounce apart with momentum conserved to round-off.  The two-particle "
            f"contacts lose {_e(O, 'two_particles')} of the energy (one violent pair interaction at C = 0.3), "
            "inside the tolerance.  A plate one particle thick bounces off a wall without a guard trip."),
    }


def fp32_sweep(out_root, offsets=(0.0, 1.0, 10.0, 30.0, 100.0, 300.0, 1e3, 1e4, 1e5, 1e6)):
    """fp32 error growth with the offset: the bar shifted along its axis, vs fp64 at the origin."""
    ref = S.fp_reference()
    dx = S.BAR_D0 / S.BAR_RES
    rows = []
    for off in offsets:
        d = os.path.join(out_root, f"sweep_{off:g}")
        o = S.execute(f"sweep_{off:g}", d, S.bar_scene(off, "fp32"), t_end=40e-6)
        lr = S.bar_length_ratio(o.final(), dx) if o.frames and o.ran else None
        rows.append(dict(offset=off, ulp_dx=float(np.spacing(np.float32(off + S.BAR_L0))) / dx, outcome=o.status,
                         energy_error=o.energy_error, length_ratio=lr, diff=None if lr is None else lr - ref))
        shutil.rmtree(d, ignore_errors=True)
    return ref, rows


def _ratio(O, key):
    o = O.get(key)
    if o is None or not o.metrics.get("e0"):
        return "n/a"
    return format(o.metrics["u_min_all"] / o.metrics["e0"], "+.2g")


def markdown(outcomes, sweep=None, runtime=None):
    O = {sc.key: o for sc, o in outcomes}
    lines = ["# Stability in extreme regimes", "",
             "Generated by `python benchmarks/stability.py` from the scenario catalogue `tests/stability_scenarios.py` "
             f"(the scenarios of `tests/test_stability.py`); CPU, {platform.processor() or platform.machine()}, "
             f"Python {platform.python_version()}.  Coarse resolutions: this is a robustness study, not a "
             "convergence study." + (f"  Physics options of every scenario (they override the scenario's own): "
                                     f"{', '.join(f'{k} = {v}' for k, v in S.PHYSICS.items())}; the notes and the "
                                     "open problems below the table are written for the default physics: read the "
                                     "table and the measured values they quote." if S.PHYSICS else ""),
             "",
             "Contract: each scenario either runs within the stated tolerances or stops with a `GuardTrip` that names "
             "the quantity; its output directory is audited (every frame of the .pvd readable and finite, history.csv, "
             "summary.json and the checkpoint readable, no temporary file left).", "",
             f"Tolerances (references in the catalogue's docstring): energy error <= {S.ENERGY_TOL:.0%} (the thesis' "
             "criterion, enforced by the runner's energy guard, `energy_limit`); momentum error <= 1e-9 in plane "
             "strain/3D, <= 2 % in axisymmetric geometry, n/a where no axis is conserved (walls); internal energy "
             f"u >= -{S.ENERGY_TOL:.0%} of the specific initial energy e0 in every written frame.  For a guard trip the "
             "errors are those of the outputs written before it (0 when it came before the first output); the "
             f"outcome gives the step and time at which the guard flags were read (every {16} steps).  Wall time: the "
             "runner's (without scene set-up such as kt_impact's lithostatic relaxation).", "",
             "| regime | setup | expected | outcome | energy error | momentum error | u_min / e0 | wall [s] | key metrics | contract |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for sc, o in outcomes:
        bad = [k for k, (ok, _) in o.checks.items() if not ok]
        contract = "ok" if not bad else "**violated**: " + "; ".join(f"{k} ({o.checks[k][1]})" for k in bad)
        if bad and all(k in sc.known for k in bad):
            contract += " (known issue)"
        metric = ""
        if sc.metric is not None:
            try:
                metric = sc.metric(o)
            except Exception:                # noqa: BLE001
                metric = ""
        outcome = "ran" if o.ran else o.status.replace("guard:", "guard: ")
        if o.guard is not None:
            outcome += f" (step {o.guard.step}, t = {o.guard.time:.3g} s)"
        lines.append(f"| {sc.regime} | {sc.setup} | {sc.expect.replace('guard:', 'guard: ')} | {outcome} | "
                     f"{_fmt(o.energy_error, '.2e')} | {_fmt(o.momentum_error, '.2e')} | {_ratio(O, sc.key)} | "
                     f"{o.wall_s:.2f} | {metric} | {contract} |")
    if runtime is not None:
        lines += ["", f"Total: {len(outcomes)} scenarios in {runtime:.0f} s (including kernel compilation where the cache "
                  "was cold)."]
    lines += ["", "## Notes per regime", ""]
    for regime, text in notes(O).items():
        lines += [f"**{regime}.** {text}", ""]
    if sweep is not None:
        ref, rows = sweep
        lines += ["## fp32 error growth with the distance from the origin", "",
                  f"Taylor bar (axisymmetric, {S.BAR_RES} across, 40 us) shifted along its axis, fp32; reference: fp64 at "
                  f"the origin, L/L0 = {ref:.5f}.", "",
                  "| offset [m] | ulp / dx | outcome | energy error | L/L0 | L/L0 - fp64 |", "|---|---|---|---|---|---|"]
        for r in rows:
            lines.append(f"| {r['offset']:g} | {r['ulp_dx']:.1e} | {r['outcome'].replace('guard:', 'guard: ')} | "
                         f"{_fmt(r['energy_error'], '.2e')} | {_fmt(r['length_ratio'], '.4f')} | "
                         f"{_fmt(r['diff'], '+.2e')} |")
        lines.append("")
    lines += ["## Open problems (the catalogue's known contract violations)", "",
              "Each is a strict xfail in `tests/test_stability.py`: the test fails once the problem is gone, so this list "
              "shrinks with the fixes.", ""]
    for sc, o in outcomes:
        for k, why in sc.known.items():
            measured = o.checks.get(k, (None, "not evaluated"))[1]
            lines.append(f"- `{sc.key}`, *{k}* (this run: {measured}): {why}.")
    lines.append("")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="*", default=None, help="scenario key prefixes")
    ap.add_argument("--out-dir", default=None, help="keep the run directories here (default: a temporary folder)")
    ap.add_argument("--doc", default=None, help="markdown output (default docs/stability.md for a full run)")
    ap.add_argument("--no-sweep", action="store_true", help="skip the fp32 offset sweep")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE",
                    help="a physics option (warpsph/params.py SOLVER_PARAMS) for every scenario; the doc is then "
                         "written only with --doc")
    args = ap.parse_args(argv)
    from warpsph.errors import InputError
    from warpsph.params import SOLVER_PARAMS, parse_sets, physics_options
    S.PHYSICS.clear()
    try:
        S.PHYSICS.update(physics_options(parse_sets(args.sets, SOLVER_PARAMS, "the catalogue (physics options)")))
        import warpsph as ws
        from warpsph.kernels.geometry import GEOMETRIES
        for g in GEOMETRIES:                         # options that exclude each other: refused before any run
            ws.Physics(**S.PHYSICS).for_geometry(g).validated()
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    from warpsph.solver import init_warp
    init_warp(quiet=True)
    sel = [s for s in S.SCENARIOS if not args.only or any(s.key.startswith(p) for p in args.only)]
    root = args.out_dir or tempfile.mkdtemp(prefix="warpsph-stability-")
    os.makedirs(root, exist_ok=True)
    t0 = time.perf_counter()
    outcomes = []
    for sc in sel:
        o = S.run_scenario(sc, os.path.join(root, sc.key))
        bad = [k for k, (ok, _) in o.checks.items() if not ok]
        print(f"{sc.key:28s} {o.status:22s} E {_fmt(o.energy_error, '.2e'):>9s} p {_fmt(o.momentum_error, '.2e'):>9s} "
              f"{o.wall_s:6.2f} s  {'ok' if not bad else 'VIOLATED: ' + ', '.join(bad)}", flush=True)
        outcomes.append((sc, o))
        o.frames = []                                    # free the frames
    sweep = None if args.no_sweep or args.only else fp32_sweep(root)
    runtime = time.perf_counter() - t0
    doc = args.doc or (None if args.only or S.PHYSICS else os.path.join(ROOT, "docs", "stability.md"))
    if doc:
        os.makedirs(os.path.dirname(os.path.abspath(doc)), exist_ok=True)
        with open(doc, "w") as f:
            f.write(markdown(outcomes, sweep, runtime))
        print(f"wrote {doc}")
    if not args.out_dir:
        shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
