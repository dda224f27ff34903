"""The radial balance of a uniformly pressurised (r, z) lattice cylinder (tests/test_axisymmetric.py's `lattice`) with
the exact, lattice and consistent hoop terms: max |a| / (P / (rho h)) within h of the axis and beyond it, for the
lattice kept with the mass scaled (as the lithostatic initializer) and for the positions compressed by 1 %.
    PYTHONPATH=.:tests python benchmarks/results/issue10_lattice_hoop/uniform_lattice.py"""
import numpy as np
import warpsph as ws
from test_axisymmetric import lattice, R, H

s = 0.99
fluid = ws.Material("fluid", 1000.0, ws.LinearEOS(K=1e9))
for mode in ("mass scaled", "positions compressed"):
    def init(arr, scene):
        if mode == "mass scaled":
            arr["m"][:] /= s ** 3
        else:
            arr["x"][:, :2] *= s
        arr["rho"][:] = 1000.0 / s ** 3
    f = 1.0 if mode == "mass scaled" else s
    for hoop in ("exact", "lattice", "consistent"):
        ph = ws.Physics(density_method="continuity", av_alpha=0.0, av_beta=0.0, hoop_terms=hoop)
        sim, x, o = lattice("axisymmetric", init, mat=fluid, physics=ph)
        inner = (x[:, 0] < f * R - 2.5 * sim.h) & (x[:, 1] < f * H - 2.5 * sim.h)
        near = inner & (x[:, 0] < 0.5 * sim.support)
        far = inner & ~near
        scale = 1e9 * (1 / s ** 3 - 1) / (1000.0 * sim.h)
        print(f"{mode}, {hoop}: within h {np.abs(o['a'][near]).max() / scale:.2e}, beyond h "
              f"{np.abs(o['a'][far]).max() / scale:.2e} ({near.sum()} / {far.sum()} particles)")
