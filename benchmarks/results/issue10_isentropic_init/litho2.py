# The default kt_impact target alone for 60 s at resolution 8: max speed on the axis column (r < dx) and off it.
# PYTHONPATH=. python benchmarks/results/issue10_isentropic_init/litho2.py OUT
import numpy as np, sys
import warpsph as ws
from warpsph import cases
KT = cases.get("kt_impact")
import os
OPTS = dict(kv.split("=", 1) for kv in os.environ.get("OPTS", "").split(",") if kv)   # e.g. hoop_terms=lattice,image_pressure=hydrostatic
sc = KT.scene(resolution=8, **OPTS); sc.bodies = sc.bodies[:1]; dx = sc.dx
def tr(snap, sim):
    v = np.sqrt((snap["v"] ** 2).sum(1)); x0 = sim.arrays0["x"]
    ax = x0[:,0] < dx
    return dict(vax=float(v[ax].max()), vrest=float(v[~ax].max()), vz_ax_mean=float(snap["v"][ax,1].mean()))
rows = ws.run(sc, out=sys.argv[1], t_end=60.0, frames=12, quiet=True, write_frames=False, track=tr).history
for r in rows: print(round(r["time"],1), 'axis %.3f rest %.3f axis mean vz %.3f'%(r["vax"], r["vrest"], r["vz_ax_mean"]))
