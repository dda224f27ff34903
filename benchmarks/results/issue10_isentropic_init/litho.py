# The default kt_impact target alone for 60 s (as tests/test_kt_impact.py test_lithostatic_target_stays_at_rest):
# max speed, where, and u.  PYTHONPATH=. python benchmarks/results/issue10_isentropic_init/litho.py OUT [RES]
import numpy as np, sys
import warpsph as ws
from warpsph import cases
KT = cases.get("kt_impact")
import os
OPTS = dict(kv.split("=", 1) for kv in os.environ.get("OPTS", "").split(",") if kv)   # e.g. hoop_terms=lattice,image_pressure=hydrostatic
sc = KT.scene(resolution=int(sys.argv[2]) if len(sys.argv) > 2 else 8, **OPTS); sc.bodies = sc.bodies[:1]; dx = sc.dx
def tr(snap, sim):
    v = np.sqrt((snap["v"] ** 2).sum(1)); k = int(v.argmax()); x0 = sim.arrays0["x"]
    return dict(vmax=float(v.max()), r=float(x0[k,0]), z=float(x0[k,1]), u=float(snap["u"][k]), umin=float(snap["u"].min()))
rows = ws.run(sc, out=sys.argv[1], t_end=60.0, frames=12, quiet=True, write_frames=False, track=tr).history
for r in rows: print(round(r["time"],1), '%.3f'%r["vmax"], 'at r %.0f z %.0f'%(r["r"], r["z"]), 'u %.3g umin %.3g'%(r["u"], r["umin"]))
