"""Where the Taylor bar's kinetic energy goes (issue 10; docs/axisymmetric.md section 21), from a run's frames:
plastic work Y eps_p / rho (the case's perfectly plastic von Mises iron), the stored volumetric energy P^2 / (2 K rho)
(K = rho c^2) and deviatoric energy S:S / (4 G rho), and the rest of the internal energy (the heating that is not
plastic work: artificial viscosity, and the shock's entropy), each summed over the particles and divided by the
initial kinetic energy, at every frame.

    python -m warpsph.cases iron_bar --resolution 20 [--set geometry=3d] [--set ...] --out RUN   # with frames
    python benchmarks/bar_energy_partition.py [--by-position] RUN [RUN ...]

--by-position adds the plastic work of four classes of particles by their initial position: the outer ring
(r0 > R - dx), the axis column (r0 < dx), the wall layer (the lowest lattice layer) and the rest (the interior);
and, at every fifth frame, the plastic mass fraction (eps_p > 0.01) and the mass-weighted mean eps_p in bands of
initial lattice layers above the wall.
"""
import glob
import json
import os
import sys

import meshio
import numpy as np

from warpsph.materials import armco_iron


def run_layout(run):
    """A run's summary, spacing dx, axial component, frame files, and per particle its initial radius r0 from the axis
    and lattice layer above the lowest one (0, 1, ...), from the summary and the first frame."""
    s = json.load(open(os.path.join(run, "summary.json")))
    fs = sorted(glob.glob(os.path.join(run, "frames", "*.vtu")))
    up = 2 if s["geometry"] == "3d" else 1
    x0 = meshio.read(fs[0]).points
    r0 = np.hypot(x0[:, 0], x0[:, 1]) if up == 2 else np.abs(x0[:, 0])
    layer = np.rint((x0[:, up] - x0[:, up].min()) / s["dx"])
    return s, s["dx"], up, fs, x0, r0, layer


def partition(run):
    p = json.load(open(os.path.join(run, "summary.json")))["parameters"]
    if p.get("strength", "von_mises") != "von_mises" or p.get("hardening", 0.0):
        raise SystemExit(f"{run}: the plastic work Y eps_p / rho holds for the perfectly plastic bar only")
    Y, G = p["yield_stress"], armco_iron().shear_modulus
    rows = []
    for f in sorted(glob.glob(os.path.join(run, "frames", "*.vtu"))):
        d = meshio.read(f).point_data
        m, rho, P = d["mass"], d["density"], d["pressure"]
        ke = 0.5 * (m * (d["velocity"] ** 2).sum(axis=1)).sum()
        ie = (m * d["internal_energy"]).sum()
        wp = (m * Y * d["plastic_strain"] / rho).sum()
        vol = (m * P ** 2 / (2 * rho * d["sound_speed"] ** 2 * rho)).sum()
        dev = (m * (d["deviatoric_stress"] ** 2).sum(axis=1) / (4 * G * rho)).sum()
        rows.append((ke, wp, vol, dev, ie - wp - vol - dev))
    return np.array(rows) / rows[0][0]


def plastic_work_by_position(run):
    """Per frame: the plastic work of the outer ring, the axis column, the wall layer and the interior, / KE0."""
    s, dx, up, fs, x0, r0, layer = run_layout(run)
    p = s["parameters"]
    outer, axis, wall = r0 > p["diameter"] / 2 - dx, r0 < dx, layer == 0
    classes = dict(outer=outer, axis=axis, wall=wall, interior=~(outer | axis | wall))
    d = meshio.read(fs[0]).point_data
    ke0 = 0.5 * (d["mass"] * (d["velocity"] ** 2).sum(axis=1)).sum()
    bands = list(zip(BANDS[:-1], BANDS[1:]))
    rows, profiles = [], []
    for k, f in enumerate(fs):
        d = meshio.read(f).point_data
        m, ep = d["mass"], d["plastic_strain"]
        wp = m * p["yield_stress"] * ep / d["density"]
        rows.append([wp[c].sum() / ke0 for c in classes.values()])
        if k % 5 == 0:
            prof = [float((m[s] * ep[s]).sum() / m[s].sum()) if s.any() else float("nan")
                    for s in ((layer >= a) & (layer < b) for a, b in bands)]
            profiles.append((k, float(m[ep > 0.01].sum() / m.sum()), prof))
    return list(classes), np.array(rows), profiles


BANDS = (0, 5, 10, 15, 20, 25, 30, 40, 55, 10 ** 6)   # bands of lattice layers above the wall (initial height / dx)


def main(argv=None):
    runs = list(argv if argv is not None else sys.argv[1:])
    by_position = "--by-position" in runs
    runs = [r for r in runs if r != "--by-position"]
    if not runs:
        print(__doc__)
        return 2
    for run in runs:
        a = partition(run)
        print(f"{run}: frame, KE, plastic work, stored volumetric, stored deviatoric, other heating (/ KE0)")
        for i in range(0, len(a), 2):
            print(f"  {i:3d} " + " ".join(f"{q:.4f}" for q in a[i]))
        if (len(a) - 1) % 2:
            print(f"  {len(a) - 1:3d} " + " ".join(f"{q:.4f}" for q in a[-1]))
        if by_position:
            names, b, profiles = plastic_work_by_position(run)
            print(f"{run}: frame, plastic work of the " + ", ".join(names) + " particles (/ KE0)")
            for i in range(0, len(b), 5):
                print(f"  {i:3d} " + " ".join(f"{q:.4f}" for q in b[i]))
            print(f"{run}: frame, plastic mass fraction (eps_p > 0.01), mean eps_p in the bands of initial layers "
                  f"from {list(BANDS[:-1])}")
            for k, frac, prof in profiles:
                print(f"  {k:3d} {frac:.3f} " + " ".join(f"{q:.3f}" for q in prof))
    return 0


if __name__ == "__main__":
    sys.exit(main())
