"""The growth rule before (6d86922: a count of outputs) and now (a time window) on recorded output histories:
the stop time, the crater time (largest volume up to the stop) and D there, on every output and on every 3rd.

    python benchmarks/results/issue16_crater_sampling/compare_rules.py HISTORY.csv:RESOLUTION:rz|3d ...
"""
import csv, os, sys
import numpy as np
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..'))
from warpsph.analysis.crater import growth_stopped, growth_window, plateau_start
def old_rule(t, d, vol, dx, three_d):
    # the rule of 6d86922 (cases/kt_impact.py stop + growth_stopped with n = 3), re-stated here for the comparison
    if three_d and np.isfinite(vol).any() and not np.isfinite(vol[-3:]).any(): return True
    if d.size >= 4:
        w = d[-4:]
        if np.all(np.isfinite(w)) and w[-1] > 0 and w.max() - w.min() <= max(0.01 * w[-1], dx): return True
    if np.isfinite(vol).any() and vol.size >= 2:
        k = int(np.nanargmax(vol))
        if k < vol.size - 1 and np.isfinite(vol[-1]) and vol[-1] < vol[k] * 0.99: return True
    return False
def new_rule(t, d, vol, dx, three_d, L=30e3, U=5e3):
    win = growth_window(L, U)
    if three_d and np.isfinite(vol).any():
        k0 = plateau_start(t, win["window"])
        if k0 is not None and not np.isfinite(vol[k0 + 1:]).any(): return True
    return growth_stopped(t, d, rel_tol=0.01, abs_tol=dx, volumes=vol, **win)
def evaluate(path, res, step=1, three_d=False, L=30e3, U=5e3):
    rows = list(csv.DictReader(open(path)))[::step]
    t = np.array([float(r['time']) for r in rows]); d = np.array([float(r['crater_diameter']) for r in rows])
    vol = np.array([float(r['crater_volume']) for r in rows]); dx = L / 2 / res
    out = {}
    for name, rule in (('old', old_rule), ('new', new_rule)):
        ks = None
        for k in range(1, t.size + 1):
            if t[k - 1] >= 3 * L / U and rule(t[:k], d[:k], vol[:k], dx, three_d):
                ks = k; break
        ks = ks or t.size
        kc = int(np.nanargmax(vol[:ks]))
        out[name] = (t[ks - 1], t[kc], d[kc] / 1e3)
    return out
for path, res, three_d in [(a, int(b), c == '3d') for a, b, c in (x.split(':') for x in sys.argv[1:])]:
    for step in (1, 3):
        o = evaluate(path, res, step, three_d)
        print(f"{path.split('/')[-2]:16s} every {step} output(s): " + "; ".join(f"{k}: stop {v[0]:.0f} s, crater {v[1]:.0f} s, D {v[2]:.2f} km" for k, v in o.items()))
