"""A resting fluid cylinder without viscosity whose particles start with random radial velocities of 1 cm/s rms:
does the kinetic energy stay bounded (docs/axisymmetric.md section 18)?

    python benchmarks/resting_fluid_rz.py [--cfl 0.3 0.2 0.1 0.05] [--t-end 2e-3] [--out rows.jsonl]

The cylinder (R = 1 m, H = 2 m, mirror at z = 0, dx = 0.05 m, linear EOS K = 1 GPa, rho = 1000 kg/m^3: c = 1000 m/s)
in plane strain (mirror at x = 0), in (r, z) with the default formulation and with pair_energy = consistent.  Energy
conservation bounds K by K0 plus the energy error (the elastic energy starts at 0).  One JSON row per run and
output time: K / K0, the energy change over K0, the rms speed of the axis column and of all particles.
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
import stability_scenarios as S  # noqa: E402  (the scene: tests/stability_scenarios.py resting_fluid_scene)
from warpsph.errors import GuardTrip  # noqa: E402
from warpsph.solver import Simulation, init_warp  # noqa: E402

VARIANTS = {"plane": ("plane", {}), "rz_default": ("axisymmetric", {}),
            "rz_consistent": ("axisymmetric", dict(pair_energy="consistent"))}


def run(name, cfl, t_end, outputs, seed=1, dx=0.05):
    geometry, opts = VARIANTS[name]
    sc = S.resting_fluid_scene(geometry, seed=seed, dx=dx, cfl=cfl, **opts)
    sim = Simulation(sc, "cpu")
    sim.initialise()
    axis = sim.snapshot()["x"][:, 0] < dx
    m0 = sim.monitors()
    e0 = m0.kinetic + m0.internal
    for k in range(1, outputs + 1):
        row = dict(variant=name, cfl=cfl, t=t_end * k / outputs)
        try:
            sim.advance_to(row["t"])
        except GuardTrip as e:
            yield dict(row, status="guard", reason=str(e))
            return
        s = sim.snapshot()
        mon = sim.monitors(s)
        v2 = (s["v"] ** 2).sum(1)
        yield dict(row, status="ok", K_over_K0=mon.kinetic / m0.kinetic,
                   dE_over_K0=(mon.kinetic + mon.internal - e0) / m0.kinetic,
                   v_rms_axis=float(np.sqrt(v2[axis].mean())), v_rms_all=float(np.sqrt(v2.mean())), steps=sim.steps)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cfl", type=float, nargs="+", default=[0.3, 0.2, 0.1, 0.05])
    ap.add_argument("--t-end", type=float, default=2e-3)
    ap.add_argument("--outputs", type=int, default=4)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--out", help="append the rows to this jsonl file")
    a = ap.parse_args(argv)
    init_warp(quiet=True)
    out = open(a.out, "a") if a.out else None
    last = []
    for cfl in a.cfl:
        for name in a.variants:
            for row in run(name, cfl, a.t_end, a.outputs):
                line = json.dumps(row)
                print(line)
                if out:
                    out.write(line + "\n")
            last.append(row)
            sys.stdout.flush()
    print(f"{'variant':14s} {'cfl':>5s} {'t [ms]':>7s} {'K/K0':>10s} {'dE/K0':>10s}")
    for r in last:
        if r["status"] != "ok":
            print(f"{r['variant']:14s} {r['cfl']:5.2f} {r['t'] * 1e3:7.2f} {r['reason'][:60]}")
        else:
            print(f"{r['variant']:14s} {r['cfl']:5.2f} {r['t'] * 1e3:7.2f} {r['K_over_K0']:10.3g} {r['dE_over_K0']:10.3g}")

if __name__ == "__main__":
    main()
