# Accelerations of the default kt_impact target (no relaxation) at its bottom rows and its axis column at t = 0.
# OPTS=hoop_terms=lattice,image_pressure=hydrostatic PYTHONPATH=. python benchmarks/results/issue10_lattice_hoop/corner.py [RES]
import numpy as np, sys
from warpsph import cases
from warpsph.solver import Simulation
KT = cases.get("kt_impact")
import os
OPTS = dict(kv.split("=", 1) for kv in os.environ.get("OPTS", "").split(",") if kv)   # e.g. hoop_terms=lattice,image_pressure=hydrostatic
R = int(sys.argv[1]) if len(sys.argv) > 1 else 8
sc = KT.scene(resolution=R, relax_time=0.0, **OPTS); sc.bodies = sc.bodies[:1]; dx = sc.dx
sim = Simulation(sc, "cpu"); sim.initialise(); s = sim.snapshot()
x = s["x"]; a = sim.state.rate("v").numpy(); du = sim.state.rate("u").numpy(); dr = sim.state.rate("rho").numpy()
zmin = x[:, 1].min(); rmax = x[:, 0].max()
for row in range(3):
    sel = np.abs(x[:, 1] - (zmin + row * dx)) < 0.1 * dx
    o = np.argsort(x[sel, 0])
    idx = np.where(sel)[0][o]
    print(f"row {row} (z = {zmin + row*dx:.0f}):", " ".join(f"[{x[i,0]/dx:.1f}: a ({a[i,0]:+.2e},{a[i,1]:+.2e})]" for i in list(idx[:4]) + list(idx[-3:])))
sel = np.abs(x[:, 0] - x[:, 0].min()) < 0.1 * dx
o = np.argsort(x[sel, 1]); idx = np.where(sel)[0][o]
print("axis column, bottom 4 / top 2:", " ".join(f"[{x[i,1]/1e3:.1f} km: a_z {a[i,1]:+.2e} a_r {a[i,0]:+.2e}]" for i in list(idx[:4]) + list(idx[-2:])))
print("max |a|", np.abs(a).max(), "max |drho|/rho", np.abs(dr / s["rho"]).max())
