# The 30 s damped relaxation of the kt_impact target, traced: max speed, u_min, axis-column displacement.
# OPTS=... PYTHONPATH=. python benchmarks/results/issue10_lattice_hoop/relax.py [RES]
import numpy as np, sys, copy
from dataclasses import replace
from warpsph import cases
from warpsph.solver import Simulation
KT = cases.get("kt_impact")
import os
OPTS = dict(kv.split("=", 1) for kv in os.environ.get("OPTS", "").split(",") if kv)   # e.g. hoop_terms=lattice,image_pressure=hydrostatic
R = int(sys.argv[1]) if len(sys.argv) > 1 else 8
sc = KT.scene(resolution=R, relax_time=0.0, **OPTS); sc.bodies = sc.bodies[:1]; dx = sc.dx
sim0 = Simulation(sc, "cpu"); sim0.initialise(); arr = sim0.snapshot()
sub = copy.copy(sc); sub.physics = replace(sc.physics, damping=1.0 / 5.0); sub.initializers = []
a0 = {k: v for k, v in sim0.arrays0.items()}
for k in ("x", "rho", "u", "S", "v"):
    a0[k] = arr[k].copy()
sim = Simulation(sub, "cpu", arrays=a0)
x0 = arr["x"].copy()
for t in (1, 2, 5, 10, 20, 30):
    sim.advance_to(float(t))
    s = sim.snapshot(); v = np.sqrt((s["v"] ** 2).sum(1)); k = int(v.argmax()); dz = s["x"][:, 1] - x0[:, 1]
    ax = x0[:, 0] < dx
    print(f"t {t:3d} s: vmax {v.max():.3g} m/s at r {x0[k,0]:.0f} z {x0[k,1]:.0f}; u_min {s['u'].min():.3g}; axis dz min {dz[ax].min():.3g} max {dz[ax].max():.3g}; dr axis max {np.abs(s['x'][ax,0]-x0[ax,0]).max():.3g}", flush=True)
