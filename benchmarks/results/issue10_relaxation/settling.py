# target alone 60 s after the relaxation: max speed per 5 s, u_min at t=0 and end.  OPTS=k=v,... python litho.py OUT RES
import numpy as np, sys, os, time
import warpsph as ws
from warpsph import cases
KT = cases.get("kt_impact")
OPTS = {}
for kv in os.environ.get("OPTS", "").split(","):
    if kv:
        k, v = kv.split("=", 1)
        try: v = float(v)
        except ValueError: pass
        OPTS[k] = v
t0 = time.time()
sc = KT.scene(resolution=int(sys.argv[2]) if len(sys.argv) > 2 else 8, **OPTS); sc.bodies = sc.bodies[:1]; dx = sc.dx
def tr(snap, sim):
    v = np.sqrt((snap["v"] ** 2).sum(1)); x0 = sim.arrays0["x"]; top = x0[:, 1] > -dx
    return dict(vmax=float(v.max()), umin=float(snap["u"].min()), nneg=int((snap["u"] < 0).sum()),
                top=float(np.mean(snap["x"][top, 1] - x0[top, 1])))
rows = ws.run(sc, out=sys.argv[1], t_end=60.0, frames=12, quiet=True, write_frames=False, track=tr).history
print(OPTS, "wall %.0f s" % (time.time() - t0), "vmax %.3f" % max(r["vmax"] for r in rows),
      "top %.2f m" % max(abs(r["top"]) for r in rows), "umin0 %.3g nneg0 %d umin_end %.3g" % (rows[0]["umin"], rows[0]["nneg"], rows[-1]["umin"]))
print(" ".join("%.0f:%.3f" % (r["time"], r["vmax"]) for r in rows))
