"""The Taylor bar (iron_bar) at several resolutions and variants: footprint, length, the lowest specific
internal energy and where it sits, the energy error (issue 10; docs/axisymmetric.md sections 14-15).

    python benchmarks/bar_study.py --device cpu --resolutions 10 20 40 [--set av_limiter=van_leer ...]
        [--variant NAME:key=value,key=value ...] [--out rows.jsonl]

One JSON row per run on stdout (and appended to --out).  Each variant is the case's defaults plus --set plus
its own key=value pairs; the default variant list is the case's defaults alone.
"""
import argparse
import json
import platform
import sys
import tempfile
import time

import numpy as np

import warpsph.cases as cases
from warpsph.errors import GuardTrip, InputError
from warpsph.runner import _device_name, _git_commit

# the measured keys of a row (None in a row of a run that stopped on a guard or was refused)
METRIC_KEYS = ("geometry", "footprint_ratio", "length_ratio", "u_min_end", "u_max_end", "fraction_u_below_minus_1",
               "u_min_at_dx", "energy_error", "steps", "n_particles")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--resolutions", type=int, nargs="+", default=[10, 20, 40])
    ap.add_argument("--set", dest="sets", action="append", default=[], help="key=value for every run")
    ap.add_argument("--variant", action="append", default=[], help="NAME:key=value,key=value")
    ap.add_argument("--out", help="append the rows to this jsonl file")
    ap.add_argument("--machine", default=None, help="label of the machine in the rows")
    a = ap.parse_args(argv)
    from warpsph.solver import init_warp
    init_warp(quiet=True)
    case = cases.get("iron_bar")
    common = case.parse_sets(a.sets)      # each value parsed and checked by its Param
    variants = [("default", {})]
    if a.variant:
        variants = []
        for spec in a.variant:
            name, _, kv = spec.partition(":")
            variants.append((name, case.parse_sets([s for s in kv.split(",") if s])))
    for res in a.resolutions:
        for name, extra in variants:
            sets = dict(common, **extra)
            t0 = time.time()
            with tempfile.TemporaryDirectory(prefix="bar_study_") as out:
                try:
                    r = case.run(out=out, device=a.device, resolution=res, write_frames=False, **sets)
                except (GuardTrip, InputError) as e:    # a row that says so, and on with the next run
                    _emit(dict({k: None for k in METRIC_KEYS}, variant=name, res=res, sets=sets,
                               status="guard" if isinstance(e, GuardTrip) else "refused", reason=str(e),
                               guard=dict(step=e.step, time=e.time, particle=e.particle, quantity=e.quantity)
                               if isinstance(e, GuardTrip) else None,
                               wall_s=round(time.time() - t0, 1), device_name=_device_name(a.device),
                               git_commit=_git_commit(), machine=a.machine or platform.node()), a.out)
                    continue
            s, snap = r.summary, r.snapshot
            m = s.get("metrics", {})
            u, x = snap["u"], snap["x"]
            dx = s["dx"]
            k = int(np.argmin(u))
            row = {"variant": name, "geometry": s["geometry"], "res": res, "sets": sets,
                   "footprint_ratio": m.get("footprint_ratio"), "length_ratio": m.get("length_ratio"),
                   "u_min_end": float(u.min()), "u_max_end": float(u.max()),
                   "fraction_u_below_minus_1": float((u < -1.0).mean()),
                   "u_min_at_dx": [round(float(c) / dx, 2) for c in x[k][:3]],
                   "energy_error": s.get("energy_error"), "status": s.get("status"), "steps": s.get("steps"),
                   "n_particles": s.get("n_particles"), "wall_s": round(time.time() - t0, 1),
                   "device_name": s.get("device_name"), "git_commit": s.get("git_commit"),
                   "machine": a.machine or f"{s.get('device_name')} ({platform.node()})"}
            _emit(row, a.out)
    return 0


def _emit(row, path):
    """One JSON row on stdout, and appended to `path` if given."""
    line = json.dumps(row)
    print(line, flush=True)
    if path:
        with open(path, "a") as f:
            f.write(line + "\n")


if __name__ == "__main__":
    sys.exit(main())
