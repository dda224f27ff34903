# The default kt_impact target alone, no relaxation and no damping, for 240 s: its mean v_z and the axis column's mean
# v_z every 2 s (the slowest mode's period, for the relaxation's damping time).  PYTHONPATH=. python mode.py OUT [RES]
import numpy as np, sys
import warpsph as ws
from warpsph import cases
KT = cases.get("kt_impact")
sc = KT.scene(resolution=int(sys.argv[2]) if len(sys.argv) > 2 else 8, relax_time=0.0); sc.bodies = sc.bodies[:1]; dx = sc.dx
def tr(snap, sim):
    x0 = sim.arrays0["x"]; ax = x0[:, 0] < dx; m = snap["m"]
    return dict(vz=float(np.sum(m * snap["v"][:, 1]) / m.sum()), vz_axis=float(snap["v"][ax, 1].mean()),
                vr=float(np.sum(m * snap["v"][:, 0]) / m.sum()), vmax=float(np.sqrt((snap["v"] ** 2).sum(1)).max()))
rows = ws.run(sc, out=sys.argv[1], t_end=240.0, frames=120, quiet=True, write_frames=False, track=tr).history
for r in rows: print("%.0f %.4f %.4f %.4f %.3f" % (r["time"], r["vz"], r["vz_axis"], r["vr"], r["vmax"]))
