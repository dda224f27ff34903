"""Does the (r, z) axis column drift off the axis, or move with the flow?  The catalogue's basalt impact
(tests/stability_scenarios.py `impact_scene`, t = 4 R / v) in (r, z) and in 3D at the same spacing (a quarter block,
two mirrors): the mean radial stretch r / r0 of the particles next to the axis (the first lattice column; in (r, z)
also the second column of the same rows), and their mean drift from the start (issue 10; docs/axisymmetric.md
section 16; the measurement is tests/stability_scenarios.py `axis_column_stretch`).

    python benchmarks/axis_stretch.py [--speed 5000] [--resolutions 4 8 16] [--out rows.jsonl]
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
import stability_scenarios as st  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speed", type=float, default=5e3, help="impact speed [m/s]")
    ap.add_argument("--resolutions", type=int, nargs="+", default=[4, 8, 16], help="particles per impactor radius")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--out", help="append the rows to this jsonl file")
    a = ap.parse_args(argv)
    sink = open(a.out, "a") if a.out else None
    for res in a.resolutions:
        for geometry in ("axisymmetric", "3d"):
            row = json.dumps(st.axis_column_stretch(geometry, a.speed, res, a.device))
            print(row, flush=True)
            if sink:
                print(row, file=sink, flush=True)
    if sink:
        sink.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
