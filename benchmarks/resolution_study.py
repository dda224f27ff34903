"""Resolution study: run a case at several resolutions, print a metric per resolution and the
Richardson-extrapolated converged value.

    python benchmarks/resolution_study.py iron_bar --values 10 20 40 --metric length_ratio
    python benchmarks/resolution_study.py kt_impact --values 6 12 --metric transient_crater_diameter

With three resolutions in ratio r (h_k = h_1 / r^k), the observed order is
p = ln((f1 - f2)/(f2 - f3)) / ln r and the extrapolated value f3 + (f3 - f2)/(r^p - 1)
(Richardson 1911; Roache 1998, Verification and Validation in Computational Science, §5.4).  The printed
discretisation-error allowance of a resolution is Fs |f - f_inf| with Roache's safety factor Fs = 1.25 for a
three-grid study (tests/test_iron_bar.py uses it).
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from warpsph import cases  # noqa: E402
from warpsph.errors import InputError  # noqa: E402
from warpsph.solver import init_warp  # noqa: E402


def richardson(values, ratio):
    """(order, extrapolated value) from the last three values of a geometric refinement."""
    if len(values) < 3:
        return None, None
    f1, f2, f3 = values[-3:]
    d1, d2 = f1 - f2, f2 - f3
    if d2 == 0 or d1 / d2 <= 0:
        return None, None
    p = math.log(d1 / d2) / math.log(ratio)
    return p, f3 + (f3 - f2) / (ratio ** p - 1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("--values", nargs="+", type=int, required=True, help="resolutions (geometric sequence)")
    ap.add_argument("--metric", required=True)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--out", default="runs/resolution_study")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--json", default=None, help="write the results here")
    a = ap.parse_args(argv)
    init_warp()
    case = cases.get(a.case)
    try:
        extra = case.parse_sets(a.sets)
    except InputError as e:
        ap.error(str(e))
    rows = []
    for res in a.values:
        r = case.run(overwrite=True, out=os.path.join(a.out, f"{a.case}_r{res}"), device=a.device, resolution=res,
                     write_frames=False, **extra)
        s = r.summary
        rows.append(dict(resolution=res, n_particles=s["n_particles"], value=s["metrics"][a.metric],
                         energy_error=s["energy_error"], wall_s=s["wall_s"]))
        print(f"resolution {res:4d}  N = {s['n_particles']:8d}  {a.metric} = {s['metrics'][a.metric]:.6g}  "
              f"energy error {s['energy_error']:.2e}  wall {s['wall_s']:.1f} s", flush=True)
    ratio = a.values[-1] / a.values[-2]
    p, f_inf = richardson([r["value"] for r in rows], ratio)
    last_change = abs(rows[-1]["value"] / rows[-2]["value"] - 1) if len(rows) > 1 else None
    print(f"change between the two finest: {100 * last_change:.2f} %" if last_change is not None else "")
    if f_inf is not None:
        print(f"observed order p = {p:.2f}; Richardson estimate of the converged {a.metric}: {f_inf:.6g}")
        for r in rows:
            print(f"  resolution {r['resolution']:4d}: allowance Fs |f - f_inf| = {1.25 * abs(r['value'] - f_inf):.4g}")
    else:
        print("Richardson extrapolation not applicable (need 3 monotonically converging values)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(dict(case=a.case, metric=a.metric, rows=rows, order=p, extrapolated=f_inf,
                           finest_change=last_change), f, indent=2)


if __name__ == "__main__":
    main()
