"""The Taylor bar's foot by azimuth (issue 10; docs/axisymmetric.md section 21): how round the 3D quarter cylinder's
foot is, and how much the footprint rule (iron_bar `bar_shape`: twice the outermost particle radius of the layer within
dx of the lowest, plus dx) depends on taking the outermost particle over all azimuths.

    python benchmarks/bar_foot_azimuth.py --device cpu --resolution 10 --set geometry=3d [--set av_limiter=van_leer ...]

Runs iron_bar to rest with the given options and prints one JSON row: the case's footprint_ratio and length_ratio; the
outer radius of the foot layer in six 15-degree sectors of the quarter (each the outermost particle's radius + dx / 2,
over the nominal radius R = D0 / 2 of the case); and the outer radius of the first layers above the foot (the same rule
over all azimuths).  In (r, z) the sectors are all the same (one half-plane).
"""
import argparse
import json
import sys
import tempfile

import numpy as np

import warpsph.cases as cases


def foot_by_azimuth(x, dx, R, geometry, sectors=6, layers=6):
    up = 2 if geometry == "3d" else 1
    z = x[:, up]
    rad = np.hypot(x[:, 0], x[:, 1]) if geometry == "3d" else np.abs(x[:, 0])
    phi = np.degrees(np.arctan2(x[:, 1], x[:, 0])) if geometry == "3d" else np.zeros(len(x))
    edges = np.linspace(0.0, 90.0, sectors + 1)
    foot = z < z.min() + dx
    if geometry != "3d":              # one half-plane: every sector is the same
        edges = edges[[0, -1]]
    sec = []
    for a, b in zip(edges[:-1], edges[1:]):
        s = foot & (phi >= a) & (phi < b if b < 90.0 else phi <= b)
        sec.append(float((rad[s].max() + dx / 2) / R) if s.any() else None)
    sec = sec * (sectors // len(sec))
    prof = []
    for k in range(layers):
        s = (z >= z.min() + k * dx) & (z < z.min() + (k + 1) * dx)
        prof.append(float((rad[s].max() + dx / 2) / R) if s.any() else None)
    return sec, prof


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--resolution", type=int, default=10)
    ap.add_argument("--set", dest="sets", action="append", default=[], help="key=value (an iron_bar parameter)")
    a = ap.parse_args(argv)
    from warpsph.solver import init_warp
    init_warp(quiet=True)
    case = cases.get("iron_bar")
    sets = case.parse_sets(a.sets)
    with tempfile.TemporaryDirectory(prefix="bar_foot_") as out:
        r = case.run(out=out, device=a.device, resolution=a.resolution, write_frames=False, quiet=True, **sets)
    v = case.values(resolution=a.resolution, **sets)
    s, m = r.summary, r.summary["metrics"]
    R = v["diameter"] / 2
    dx = v["dx"] or v["diameter"] / a.resolution
    sec, prof = foot_by_azimuth(r.snapshot["x"], dx, R, v["geometry"])
    known = [q for q in sec if q is not None]
    row = dict(resolution=a.resolution, sets=sets, geometry=v["geometry"], footprint_ratio=m["footprint_ratio"],
               length_ratio=m["length_ratio"], foot_sectors_over_R=sec,
               foot_sector_mean_over_R=float(np.mean(known)), foot_sector_spread=float((max(known) - min(known)) / np.mean(known)),
               layers_over_R=prof, initial_footprint_over_D0=m["initial_footprint"] / v["diameter"],
               steps=s["steps"], energy_error=s["energy_error"], device=a.device)
    print(json.dumps(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
