"""How much of the 3D Taylor bar's footprint D1/D0 is the contact-width rule?  The 3D iron_bar at rest: the case's
rule (cases/iron_bar.py `bar_shape`: 2 (largest radius in the wall layer + dx/2), divided by the same rule at t = 0),
the same largest radius divided by the bar's diameter D0, and the rim per azimuthal sector (9 sectors of 10 deg in
the quarter: largest radius in each); and the lattice's own initial footprint by the rule at several resolutions
(issue 10; docs/axisymmetric.md section 16.5).

    python benchmarks/bar_footprint_rule.py --resolutions 10 20 [--set yield_stress=0 --set t_end=20e-6] [--out rows.jsonl]
"""
import argparse
import json
import sys
import tempfile

import numpy as np

import warpsph.cases as cases


def lattice_initial_footprint(across):
    """The rule's initial footprint / D0 of the 3D quarter-cylinder lattice (cell centres (i + 1/2) dx, r < D0/2)."""
    c = np.arange(across) + 0.5
    r = np.hypot(*np.meshgrid(c, c))
    return 2 * (r[r < across / 2].max() + 0.5) / across


def run(res, device, sets):
    with tempfile.TemporaryDirectory(prefix="bar_rule_") as out:
        r = cases.get("iron_bar").run(out=out, device=device, resolution=res, write_frames=False, geometry="3d",
                                        **sets)
    s, x = r.summary, r.snapshot["x"]
    dx, D0 = s["dx"], res * s["dx"]
    foot = x[:, 2] < x[:, 2].min() + dx
    rad = np.hypot(x[:, 0], x[:, 1])
    phi = np.degrees(np.arctan2(x[:, 1], x[:, 0]))
    sectors = np.array([rad[foot & (phi >= a) & (phi < a + 10)].max() for a in range(0, 90, 10)])

    def ratio(rr):
        return float(2 * (rr + dx / 2) / D0)
    return {"res": res, "sets": sets, "n_particles": len(x), "rule_ratio": s["metrics"]["footprint_ratio"],
            "rule_initial_over_D0": s["metrics"]["initial_footprint"] / D0,
            "max_over_D0": ratio(sectors.max()), "median_sector_over_D0": ratio(np.median(sectors)),
            "min_sector_over_D0": ratio(sectors.min()), "sector_max_r_dx": [round(v / dx, 2) for v in sectors],
            "length_ratio": s["metrics"]["length_ratio"], "device_name": s.get("device_name")}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=[10, 20])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="key=value for the case (e.g. yield_stress=0)")
    ap.add_argument("--out", help="append the rows to this jsonl file")
    a = ap.parse_args(argv)
    rows = [{"lattice_initial_footprint_over_D0": {n: round(lattice_initial_footprint(n), 4)
                                                   for n in (10, 20, 40, 80, 160, 320)}}]
    print(json.dumps(rows[0]), flush=True)
    for res in a.resolutions:
        rows.append(run(res, a.device, cases.get("iron_bar").parse_sets(a.sets)))
        print(json.dumps(rows[-1]), flush=True)
    if a.out:
        with open(a.out, "a") as f:
            f.writelines(json.dumps(row) + "\n" for row in rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
