"""The Taylor bar's radial odd-even mode (issue 10; docs/axisymmetric.md section 21): per lattice column (initial
radius r0 in bins of dx), over the lattice layers 5-29 above the wall, the mean hoop strain rate v_r / r and the
deviator's radial-minus-hoop part S_rr - S_thth, at the frames asked for; and the odd-even amplitude of each profile,
the mean of |f_k - (f_{k-1} + f_{k+1}) / 2| over the columns 2 to 8 (the axis column only as a neighbour: its v_r / r is
the noisiest; a smooth profile gives ~0, a column-to-column zig-zag its half-height).  In 3D the radial and hoop components are taken in each particle's azimuth.

    python -m warpsph.cases iron_bar --resolution 20 [--set geometry=3d] [--set ...] --out RUN   # with frames
    python benchmarks/bar_radial_mode.py RUN [RUN ...] [--frames 3 5 10]
    python benchmarks/bar_radial_mode.py runs/kt_impact --frames 2 4 6 --z0=-45e3,-25e3 --columns 12
        # any (r, z) or 3D run with frames: the particles whose initial height lies in [LO, HI) m
"""
import argparse
import os
import sys

import meshio
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bar_energy_partition import run_layout  # noqa: E402

LAYERS = (5, 30)        # the lattice layers above the wall that are averaged (the plastic zone, off the wall layer)
COLUMNS = 10            # columns from the axis


def column_profiles(run, frame, z0_range=None, columns=COLUMNS):
    _, dx, up, fs, x0, r0, layer = run_layout(run)
    threed = up == 2
    f = meshio.read(fs[frame])
    x, d = f.points, f.point_data
    S = d["deviatoric_stress"].reshape(-1, 3, 3)
    v = d["velocity"]
    if threed:
        r = np.hypot(x[:, 0], x[:, 1])
        er = np.stack([x[:, 0] / r, x[:, 1] / r, np.zeros_like(r)], axis=1)
        et = np.stack([-er[:, 1], er[:, 0], np.zeros_like(r)], axis=1)
        vr = (v * er).sum(axis=1)
        srr = np.einsum("ni,nij,nj->n", er, S, er)
        stt = np.einsum("ni,nij,nj->n", et, S, et)
    else:
        r, vr, srr, stt = x[:, 0], v[:, 0], S[:, 0, 0], S[:, 2, 2]
    if z0_range is None:
        band = (layer >= LAYERS[0]) & (layer < LAYERS[1])
    else:
        band = (x0[:, up] >= z0_range[0]) & (x0[:, up] < z0_range[1])
    cols = [band & (r0 >= k * dx) & (r0 < (k + 1) * dx) for k in range(columns)]
    hoop = np.array([np.mean(vr[c] / r[c]) for c in cols])
    split = np.array([np.mean(srr[c] - stt[c]) for c in cols])
    return hoop, split


def odd_even(f):
    g = f[1:]
    return float(np.mean(np.abs(g[1:-1] - 0.5 * (g[:-2] + g[2:]))))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--frames", type=int, nargs="+", default=[3, 5, 10])
    ap.add_argument("--z0", type=lambda t: tuple(float(q) for q in t.split(",")), default=None, metavar="LO,HI",
                    help="initial heights [m] of the particles averaged (default: the bar's layers 5-29 above the wall)")
    ap.add_argument("--columns", type=int, default=COLUMNS)
    a = ap.parse_args(argv)
    where = f"layers {LAYERS[0]}-{LAYERS[1] - 1}" if a.z0 is None else f"initial height {a.z0[0]:g} to {a.z0[1]:g} m"
    for fr in a.frames:
        print(f"frame {fr}: per column from the axis (bins of dx), {where}")
        for run in a.runs:
            hoop, split = column_profiles(run, fr, a.z0, a.columns)
            print(f"  {run}\n    v_r/r [1/s]       " + " ".join(f"{q:9.3g}" for q in hoop)
                  + f"   odd-even {odd_even(hoop):.3g}"
                  + "\n    S_rr - S_tt [GPa] " + " ".join(f"{q / 1e9:9.3f}" for q in split)
                  + f"   odd-even {odd_even(split) / 1e9:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
