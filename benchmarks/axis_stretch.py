"""Does the (r, z) axis column drift off the axis, or move with the flow?  The catalogue's basalt impact
(tests/stability_scenarios.py `impact_scene`, t = 4 R / v) in (r, z) and in 3D at the same spacing (a quarter block,
two mirrors): the mean radial stretch r / r0 of the particles next to the axis (the first lattice column; in (r, z)
also the second column of the same rows), and their mean drift from the start (issue 10; docs/axisymmetric.md
section 16).

    python benchmarks/axis_stretch.py [--speed 5000] [--resolutions 4 8 16] [--out rows.jsonl]
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
import stability_scenarios as st  # noqa: E402
from warpsph import Simulation  # noqa: E402
from warpsph.materials import tillotson_basalt  # noqa: E402


def radius(x, geometry):
    return x[:, 0] if geometry == "axisymmetric" else np.hypot(x[:, 0], x[:, 1])


def measure(geometry, v, res, device):
    mat = tillotson_basalt()
    scene = st.impact_scene(mat, mat, v, res=res, geometry=geometry)
    sim = Simulation(scene, device)
    dx = scene.dx
    s0 = sim.snapshot()
    r0 = radius(s0["x"], geometry)
    col1 = np.abs(r0 - r0.min()) < 1e-6 * dx
    sim.advance_to(st.impact_t_end(v, mat))
    r = radius(sim.snapshot()["x"], geometry)
    row = {"geometry": geometry, "speed": v, "per_radius": res, "n_particles": len(r0), "col1_r0_dx": r0.min() / dx,
           "col1_stretch": float((r[col1] / r0[col1]).mean()), "col1_drift_dx": float((r[col1] - r0[col1]).mean() / dx)}
    if geometry == "axisymmetric":
        z0, body = s0["x"][:, 1], s0["body"]
        col2 = np.where(np.abs(r0 - 1.5 * dx) < 0.1 * dx)[0]
        s1, s2 = [], []
        for i in np.where(col1)[0]:
            j = col2[(body[col2] == body[i]) & (np.abs(z0[col2] - z0[i]) < 1e-6 * dx)]
            if len(j):
                s1.append(r[i] / r0[i])
                s2.append(r[j[0]] / r0[j[0]])
        s1, s2 = np.array(s1), np.array(s2)
        row.update(col2_stretch_same_rows=float(s2.mean()), col1_drift_against_col2_dx=float(((s1 - s2) * 0.5).mean()))
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speed", type=float, default=5e3, help="impact speed [m/s]")
    ap.add_argument("--resolutions", type=int, nargs="+", default=[4, 8, 16], help="particles per impactor radius")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--out", help="append the rows to this jsonl file")
    a = ap.parse_args(argv)
    sink = open(a.out, "a") if a.out else None
    for res in a.resolutions:
        for geometry in ("axisymmetric", "3d"):
            row = json.dumps(measure(geometry, a.speed, res, a.device))
            print(row, file=sink or sys.stdout, flush=True)
            if sink:
                print(row, flush=True)
    if sink:
        sink.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
