"""The oblique K/T impact in 3D (issue 16): kt_impact --set geometry=3d at several angles, and the
axisymmetric run at the same resolution and target size, with the checks of the issue in one table:

* vertical 3D vs axisymmetric: D_tc within 5 %, crater mass within 10 %, along/across within 3 %;
* D_tc(theta)/D_tc(90) against (sin theta)^(1/3) (Collins et al. 2005, MAPS 40, 817, eq. 21; Chapman &
  McKinnon 1986) within 10 % at 45 and 60 deg; the along/across ratio at every angle.

    python benchmarks/kt_oblique_runs.py --device cuda:0 --angles 90 60 45 30 --resolution 16 --out DIR
    python benchmarks/kt_oblique_runs.py --device cpu --angles 90 --resolution 2 --out /tmp/o   # smoke
    python benchmarks/kt_oblique_runs.py --device cuda:0 --angles 90 60 45 --resolution 12 --target 6 6 --out DIR
        # an unconfined target (docs/axisymmetric.md section 11)

Writes DIR/a<angle>/ (each run's summary.json, report.*, ejecta_azimuth.csv, deposit_sectors.csv, ...;
no frames unless --frames), DIR/axisymmetric/, DIR/kt_oblique.json and DIR/kt_oblique.md (the table,
also printed).  --preset collins2020 runs the Chicxulub scene of Collins et al. 2020 instead of the
30 km / 5 km/s one (its own size, speed and angle unless --angles is given).
"""
import argparse
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from warpsph import cases  # noqa: E402

KEYS = ("transient_crater_diameter", "transient_crater_diameter_along", "transient_crater_diameter_across",
        "transient_crater_depth", "crater_volume", "crater_mass", "crater_time", "crater_centre_offset",
        "deepest_point_offset_x", "rim_height_uprange", "rim_height_downrange", "ejecta_forbidden_zone_width_deg",
        "ejecta_downrange_mass_fraction", "excavated_mass", "crater_diameter_fraction_rule", "crater_depth_fraction_rule",
        "crater_volume_fraction_rule", "crater_mass_fraction_rule", "transient_crater_diameter_plateau_min",
        "transient_crater_diameter_plateau_max", "crater_plateau_outputs")


def one(out, device, resolution, frames, **params):
    kt = cases.get("kt_impact")
    t0 = time.time()
    res = kt.run(out=out, device=device, resolution=resolution, write_frames=frames, overwrite=True, **params)
    s = res.summary
    m = s.get("metrics", {})
    row = {k: m.get(k, float("nan")) for k in KEYS}
    row.update(particles=s["n_particles"], steps=s["steps"], wall_s=time.time() - t0, status=s["status"],
               energy_error=s["energy_error"])
    return row


def _f(x, scale=1.0, d=3):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return "n/a"
    return "n/a" if not math.isfinite(x) else f"{x / scale:.{d}g}"


def table(rows, axi, resolution, device):
    L = [f"kt_impact 3D, {resolution} particles per impactor radius, device {device}", "",
         "| angle [deg] | particles | steps | wall [s] | D_tc [km] | along [km] | across [km] | along/across | "
         "D/D(90) | (sin)^(1/3) | gap | depth [km] | crater mass [kg] | centre offset [km] | forbidden zone [deg] | "
         "D over the volume plateau [km] (outputs) | D/D(90) from the plateaus |",
         "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    d90 = rows.get(90.0, {}).get("transient_crater_diameter", float("nan"))
    lo90 = rows.get(90.0, {}).get("transient_crater_diameter_plateau_min", float("nan"))
    hi90 = rows.get(90.0, {}).get("transient_crater_diameter_plateau_max", float("nan"))
    for a in sorted(rows, reverse=True):
        r = rows[a]
        D = r["transient_crater_diameter"]
        ratio = D / d90 if d90 == d90 else float("nan")
        law = math.sin(math.radians(a)) ** (1 / 3)
        el = r["transient_crater_diameter_along"] / r["transient_crater_diameter_across"]
        L.append(f"| {a:g} | {r['particles']} | {r['steps']} | {r['wall_s']:.0f} | {_f(D, 1e3)} | "
                 f"{_f(r['transient_crater_diameter_along'], 1e3)} | {_f(r['transient_crater_diameter_across'], 1e3)} | "
                 f"{_f(el)} | {_f(ratio)} | {law:.3f} | {_f(100 * (ratio / law - 1), d=2)} % | "
                 f"{_f(r['transient_crater_depth'], 1e3)} | {_f(r['crater_mass'])} | "
                 f"{_f(r['crater_centre_offset'], 1e3)} | {_f(r['ejecta_forbidden_zone_width_deg'])} | "
                 # the plateau: outputs within 1 % of the largest volume (warpsph.analysis.crater.plateau_range);
                 # the ratio's range pairs this angle's extremes with the vertical run's opposite ones
                 f"{_f(r['transient_crater_diameter_plateau_min'], 1e3)} - "
                 f"{_f(r['transient_crater_diameter_plateau_max'], 1e3)} ({r['crater_plateau_outputs']}) | "
                 f"{_f(r['transient_crater_diameter_plateau_min'] / hi90)} - "
                 f"{_f(r['transient_crater_diameter_plateau_max'] / lo90)} |")
    if axi and 90.0 in rows:
        r = rows[90.0]
        L += ["", f"Vertical 3D vs axisymmetric (same resolution and target; axisymmetric: {axi['particles']} "
                  f"particles, {axi['steps']} steps, {axi['wall_s']:.0f} s):", "",
              "| quantity | 3D | axisymmetric | 3D / axisymmetric - 1 | tolerance |", "|---|---:|---:|---:|---|"]
        for k, tol in (("transient_crater_diameter", "5 %"), ("crater_mass", "10 %"),
                       ("transient_crater_depth", ""), ("crater_volume", ""), ("crater_time", ""),
                       # the volume-fraction floor: one rule for both geometries (docs/axisymmetric.md section 8)
                       ("crater_diameter_fraction_rule", ""), ("crater_depth_fraction_rule", ""),
                       ("crater_mass_fraction_rule", "")):
            L.append(f"| {k} | {_f(r[k])} | {_f(axi[k])} | {_f(100 * (r[k] / axi[k] - 1), d=2)} % | {tol} |")
        el = r["transient_crater_diameter_along"] / r["transient_crater_diameter_across"]
        L.append(f"| along / across (3D) | {_f(el)} | 1 | {_f(100 * (el - 1), d=2)} % | 3 % |")
    return "\n".join(L)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--angles", type=float, nargs="+", default=None, help="impact angles [deg] (default 90 60 45 30)")
    ap.add_argument("--resolution", type=int, default=4, help="particles per impactor radius (GPU: 16)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--preset", default="none", choices=("none", "collins2020"))
    ap.add_argument("--no-axisymmetric", dest="axisymmetric", action="store_false",
                    help="skip the axisymmetric run at the same resolution")
    ap.add_argument("--frames", action="store_true", help="write the VTU frames (compressed)")
    ap.add_argument("--precision", default=None, choices=("fp32", "fp64"))
    ap.add_argument("--output-every", type=float, default=None, help="output interval [s] (default the case's 3 s)")
    ap.add_argument("--target", type=float, nargs=2, default=None, metavar=("HALF_WIDTH", "DEPTH"),
                    help="target half-width and depth in impactor diameters (default the 3D case's 2.5 2, which "
                         "confines the crater: docs/axisymmetric.md section 11; 6 6 does not)")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="a kt_impact parameter for every run, 3D and axisymmetric (e.g. av_limiter=van_leer)")
    a = ap.parse_args(argv)
    angles = a.angles or ([60.0] if a.preset == "collins2020" else [90.0, 60.0, 45.0, 30.0])
    common = dict(preset=a.preset, **({"precision": a.precision} if a.precision else {}),
                  **({"output_every": a.output_every} if a.output_every else {}),
                  **cases.get("kt_impact").parse_sets(a.sets))
    if a.target is not None:
        if a.preset != "none":
            ap.error("--target applies to the 30 km / 5 km/s scene, not to a preset (it has its own block)")
        L = cases.get("kt_impact").values(geometry="3d")["impactor_diameter"]
        common.update(target_radius=a.target[0] * L, target_depth=a.target[1] * L)
    os.makedirs(a.out, exist_ok=True)
    rows = {}
    for ang in angles:
        rows[float(ang)] = r = one(os.path.join(a.out, f"a{ang:g}"), a.device, a.resolution, a.frames,
                                   geometry="3d", angle=float(ang), **common)
        print(f"angle {ang:g}: {r['particles']} particles, {r['steps']} steps, {r['wall_s']:.0f} s, D_tc "
              f"{_f(r['transient_crater_diameter'], 1e3)} km (along {_f(r['transient_crater_diameter_along'], 1e3)}, "
              f"across {_f(r['transient_crater_diameter_across'], 1e3)})", flush=True)
    axi = None
    if a.axisymmetric and 90.0 in rows:
        v3 = cases.get("kt_impact").values(geometry="3d", resolution=a.resolution, **common)
        L = v3["impactor_diameter"]
        from warpsph.cases.kt_impact import TARGET_3D
        same = dict(target_radius=TARGET_3D[0] * L, target_depth=TARGET_3D[1] * L)
        same.update({k: c for k, c in common.items() if k != "preset"})
        axi = one(os.path.join(a.out, "axisymmetric"), a.device, a.resolution, a.frames, geometry="axisymmetric",
                  impactor_diameter=L, velocity=v3["velocity"], **same)
    md = table(rows, axi, a.resolution, a.device)
    print(md)
    with open(os.path.join(a.out, "kt_oblique.md"), "w") as f:
        f.write(md + "\n")
    with open(os.path.join(a.out, "kt_oblique.json"), "w") as f:
        json.dump(dict(resolution=a.resolution, device=a.device, runs={str(k): r for k, r in rows.items()},
                       axisymmetric=axi), f, indent=2, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
