# Mean vertical acceleration, u and decompression of the kt_impact target by depth and radius, before and after
# its relaxation.  OPTS=... PYTHONPATH=. python benchmarks/results/issue10_lattice_hoop/litho3.py [RES]
import numpy as np, sys
from warpsph import cases
from warpsph.solver import Simulation
KT = cases.get("kt_impact")
import os
OPTS = dict(kv.split("=", 1) for kv in os.environ.get("OPTS", "").split(",") if kv)
R = int(sys.argv[1]) if len(sys.argv) > 1 else 8
sc = KT.scene(resolution=R, **OPTS); sc.bodies = sc.bodies[:1]; dx = sc.dx
for relax in (0.0, 30.0):
    sc2 = KT.scene(resolution=R, relax_time=relax, **OPTS); sc2.bodies = sc2.bodies[:1]
    sim = Simulation(sc2, "cpu"); sim.initialise()
    s = sim.snapshot(); x, u, rho, P = s["x"], s["u"], s["rho"], s["P"]
    a = sim.state.rate("v").numpy()
    depth = -x[:, 1]
    print(f"relax {relax}: n {len(u)}, u<0 {np.sum(u < 0)}, u_min {u.min():.3g}")
    for lo, hi in ((0, 5e3), (5e3, 20e3), (20e3, 60e3), (60e3, 120e3), (120e3, 170e3), (170e3, 200e3)):
        for rsel, nm in ((x[:, 0] < 2 * dx, "axis"), ((x[:, 0] > 10 * dx) & (x[:, 0] < 0.8 * x[:, 0].max()), "bulk"), (x[:, 0] > x[:, 0].max() - 2 * dx, "side")):
            sel = rsel & (depth >= lo) & (depth < hi)
            if sel.any():
                print(f"  depth {lo/1e3:5.0f}-{hi/1e3:5.0f} km {nm:4s}: mean a_z {a[sel,1].mean():+.3e} m/s^2 (g 9.81), u {u[sel].mean():+.3g} J/kg, -drho/rho {np.mean(u[sel] * rho[sel] / np.maximum(P[sel], 1.0)):+.2e}")
