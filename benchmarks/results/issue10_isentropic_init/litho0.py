# The relaxed default kt_impact target at t = 0: its lowest u and how many particles have u < 0.
# PYTHONPATH=. python benchmarks/results/issue10_isentropic_init/litho0.py [RES]
import numpy as np, sys
import warpsph as ws
from warpsph import cases
KT = cases.get("kt_impact")
import os
OPTS = dict(kv.split("=", 1) for kv in os.environ.get("OPTS", "").split(",") if kv)   # e.g. hoop_terms=lattice,image_pressure=hydrostatic
sc = KT.scene(resolution=int(sys.argv[1]) if len(sys.argv) > 1 else 8, **OPTS); sc.bodies = sc.bodies[:1]; dx = sc.dx
print('relax', KT.values().get('relax_time'), 'dx', dx)
from warpsph.solver import Simulation
sim = Simulation(sc, "cpu")
s = sim.snapshot(); x=s["x"]; u=s["u"]; rho=s["rho"]
k=np.argsort(u)[:5]
for i in k: print('u %.3g at r %.0f z %.0f rho %.2f'%(u[i], x[i,0], x[i,1], rho[i]))
print('n', len(u), 'u<0:', (u<0).sum(), 'zmin', x[:,1].min())
