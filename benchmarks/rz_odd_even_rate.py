"""The (r, z) stress rate's response to a radial odd-even velocity field (issue 10; docs/axisymmetric.md section 21).

On the resting (r, z) lattice of tests/test_axisymmetric.py (radius and height 1, dx = 0.05, a linear-elastic solid,
no viscosity) the field v_r = delta (-1)^k (k the lattice column) is set and the rates are evaluated once.  Printed per
column 1-8, at mid-height: dS_rr and dS_thth over 2G delta / dx, and the radial strain rate they imply,
eps_rr = (3 dS_rr / 2G + eps_thth) / 2 (from dS_rr / 2G = eps_rr - (eps_rr + eps_thth) / 3), over delta / dx, with
eps_thth = v_r / r the field's hoop rate.  The plain plane-strain SPH gradient is blind
to this field (eps_rr = 0); the corrected gradient of section 7 is too; the pair weights of section 22 (rz_divergence)
set how much the conjugate form sees it.

    python benchmarks/rz_odd_even_rate.py
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
import warpsph as ws                               # noqa: E402
from test_axisymmetric import DX, MAT, INVISCID_FLUID as FLUID, lattice    # noqa: E402

DELTA = 1.0


def odd_even(arr, scene):
    k = np.rint(arr["x"][:, 0] / DX - 0.5)
    arr["v"][:, 0] = DELTA * (-1.0) ** k


def main():
    G = MAT.shear_modulus
    for name, ph in (("default (conjugate form)", dict()), ("pair_energy=symmetric", dict(pair_energy="symmetric")),
                     ("gradient=corrected", dict(gradient="corrected")),
                     ("rz_divergence=product", dict(rz_divergence="product")),
                     ("rz_divergence=geometric", dict(rz_divergence="geometric"))):
        _, x, o = lattice("axisymmetric", odd_even, physics=ws.Physics(av_alpha=0.0, av_beta=0.0, **ph))
        k = np.rint(x[:, 0] / DX - 0.5)
        mid = (x[:, 1] > 0.3) & (x[:, 1] < 0.7)
        rows = {"dS_rr / (2G delta/dx)": [], "dS_thth / (2G delta/dx)": [], "eps_rr / (delta/dx)": []}
        for c in range(1, 9):
            s = mid & (k == c)
            srr, stt = o["dS"][s, 0, 0].mean() / (2 * G), o["dS"][s, 2, 2].mean() / (2 * G)
            ett = DELTA * (-1.0) ** c / ((c + 0.5) * DX)
            # dS_rr / 2G = eps_rr - (eps_rr + eps_thth) / 3  =>  eps_rr = (3 dS_rr / 2G + eps_thth) / 2
            rows["dS_rr / (2G delta/dx)"].append(srr * DX / DELTA)
            rows["dS_thth / (2G delta/dx)"].append(stt * DX / DELTA)
            rows["eps_rr / (delta/dx)"].append((3 * srr + ett) / 2 * DX / DELTA)
        print(name)
        for key, vals in rows.items():
            print(f"  {key:24s} " + " ".join(f"{v:7.3f}" for v in vals))
    # the force's side: an odd-even pressure P = eps K (-1)^k at rest (an inviscid fluid, continuity density), the radial
    # acceleration per column over eps K / (rho dx) (docs/axisymmetric.md 22: blind where d_ij = (r_j / r_i) c_ji is the
    # same for the columns at r +- dx)
    print("radial acceleration of an odd-even pressure, a_r / (eps K / (rho dx)), columns 1-8")
    eps = 1e-4
    for name, ph in (("default (ring)", dict()), ("rz_divergence=product", dict(rz_divergence="product")),
                     ("rz_divergence=geometric", dict(rz_divergence="geometric"))):
        def odd_even_pressure(arr, scene):
            k = np.rint(arr["x"][:, 0] / DX - 0.5)
            arr["rho"][:] = FLUID.rho0 * (1.0 + eps * (-1.0) ** k)
        _, x, o = lattice("axisymmetric", odd_even_pressure, mat=FLUID, physics=ws.Physics(
            density_method="continuity", av_alpha=0.0, av_beta=0.0, **ph))
        k = np.rint(x[:, 0] / DX - 0.5)
        mid = (x[:, 1] > 0.3) & (x[:, 1] < 0.7)
        scale = eps * FLUID.eos.K / (FLUID.rho0 * DX)
        vals = [o["a"][mid & (k == c), 0].mean() / scale for c in range(1, 9)]
        print(f"  {name:24s} " + " ".join(f"{v:7.3f}" for v in vals))
    return 0


if __name__ == "__main__":
    sys.exit(main())
