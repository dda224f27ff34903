"""The growth rule before (6d86922: a count of outputs) and now (a time window) on recorded output histories:
the stop time, the crater time (largest volume up to the stop) and D there, on every output and on every 3rd.

    python benchmarks/results/issue16_crater_sampling/compare_rules.py HISTORY.csv:RESOLUTION:rz|3d ...
"""
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..'))
from warpsph import cases  # noqa: E402

KT = cases.get("kt_impact")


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


def new_rule(t, d, vol, res, three_d):
    # the rule now: cases/kt_impact.py stop itself, on the history's rows and the case's values at that resolution
    rows = [dict(time=a, crater_diameter=b, crater_volume=c) for a, b, c in zip(t, d, vol)]
    return KT.stop(rows, KT.values(resolution=res, geometry="3d" if three_d else "axisymmetric"))


def evaluate(path, res, step=1, three_d=False, L=30e3, U=5e3):
    rows = list(csv.DictReader(open(path)))[::step]
    t = np.array([float(r['time']) for r in rows]); d = np.array([float(r['crater_diameter']) for r in rows])
    vol = np.array([float(r['crater_volume']) for r in rows]); dx = L / 2 / res
    out = {}
    for name, rule, arg in (('old', old_rule, dx), ('new', new_rule, res)):
        ks = None
        for k in range(1, t.size + 1):
            if t[k - 1] >= 3 * L / U and rule(t[:k], d[:k], vol[:k], arg, three_d):
                ks = k; break
        ks = ks or t.size
        kc = int(np.nanargmax(vol[:ks]))
        out[name] = (t[ks - 1], t[kc], d[kc] / 1e3)
    return out


if __name__ == "__main__":
    for path, res, three_d in [(a, int(b), c == '3d') for a, b, c in (x.split(':') for x in sys.argv[1:])]:
        for step in (1, 3):
            o = evaluate(path, res, step, three_d)
            print(f"{path.split('/')[-2]:16s} every {step} output(s): " + "; ".join(
                f"{k}: stop {v[0]:.0f} s, crater {v[1]:.0f} s, D {v[2]:.2f} km" for k, v in o.items()))
