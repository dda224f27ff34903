"""Impact report: crater, excavated mass, dust budget and pi-scaling side by side with the thesis.

``impact_report`` combines the analysis functions on one particle set (plus an optional output
history) into a plain dict; ``write_report`` writes ``report.json``, ``report.md`` (a table with
our numbers beside the thesis' and beside pi-scaling) and ``crater_profile.csv``.  All writes are
atomic (a temporary file in the target directory, then ``os.replace``).

JSON has no NaN or infinity: NaN is written as null and +-inf as the strings "inf" / "-inf".
"""
from __future__ import annotations

import json
import math
import os
from warpsph.io import write_text

import numpy as np

from .crater import crater_metrics, crater_time, growth_stopped, growth_stop_time, growth_window, plateau_range
from .ejecta import dust_budget, ejecta_table, excavated_mass, thesis_excavated_mass
from .scaling import ejecta_mass_faster_than, pi_scaling

__all__ = ["THESIS", "atomic_write_text", "write_crater_profile_csv", "impact_report",
           "write_report", "report_markdown"]

# Miyagi Univ. of Education thesis (2000), K/T run at t = 110 s (BRIEF sec. 1): SI units.
THESIS = dict(
    excavated_mass=9e17,           # kg, particles above the original surface (y > 0)
    transient_diameter=75e3,       # m
    final_diameter=150e3,          # m, 2 x transient
    crater_time=110.0,             # s, ejecta curtain stopped spreading
    stratosphere_mass=3e17,        # kg, dust reaching the stratosphere (15-50 km)
    fine_dust_mass=3e14,           # kg, 0.1 % below 1 um
    layer_thickness=0.2e-3,        # m, global layer
    scaling_excavated_mass=1e17,   # kg, the thesis' own pi-scaling
    scaling_diameter=84e3,         # m, the thesis' own pi-scaling
)


def atomic_write_text(path, text):
    """Write text to path atomically (warpsph.io.write_text: temporary file, then os.replace)."""
    return write_text(os.fspath(path), text)


def write_crater_profile_csv(path, r, depth):
    """CSV with exactly the columns ``r,depth`` (m; NaN columns written as nan)."""
    r = np.asarray(r, dtype=float)
    depth = np.asarray(depth, dtype=float)
    if r.shape != depth.shape:
        raise ValueError("r and depth must have the same shape")
    lines = ["r,depth"] + [f"{float(a)!r},{float(b)!r}" for a, b in zip(r, depth)]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def _ratio(a, b):
    try:
        a, b = float(a), float(b)
    except (TypeError, ValueError):
        return float("nan")
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0:
        return float("nan")
    return a / b


def impact_report(parts, geometry, dx, impactor_diameter, velocity, rho_impactor, rho_target,
                  g=9.81, surface_level=0.0, x0=None, time=None, target_bodies=None,
                  crater_bodies=None, half_model=False, plane_ring=True, history=None,
                  fine_fraction=1e-3, dust_density=None, strat_band=(15e3, 50e3),
                  include_above=True, escape_speed=None, threshold=0.0, ejecta_rule="moving",
                  scaling_kwargs=None, growth_kwargs=None, bins=None):
    """Analysis of one impact output.

    parts, geometry, dx, surface_level: as in the crater / ejecta functions.
    impactor_diameter, velocity, rho_impactor, rho_target: the impact, for pi scaling.
    g: the planet's gravity (m/s^2) used for the ballistic apex and for scaling (independent of
       whether the run itself had gravity; the thesis' run had none and used 9.81).
    x0: initial positions (or parts["x0"]) — used to tell target material (started below the
       surface) when target_bodies is None, and recorded as the ejecta origin.
    crater_bodies: bodies forming the cavity floor (None = all particles).
    half_model: plane/3d mirrored half models (masses doubled for full-model totals).
    plane_ring: plane geometry only — report masses as axisymmetric ring equivalents (kg) like
       the thesis (default); otherwise plane masses stay per unit depth (kg/m).
    history: optional dict with "times" and "volumes" (and "diameters") of earlier outputs, for
       the crater time (maximum volume) and the growth-stopped criterion.
    bins: profile bin edges (default: width dx from the axis).
    Ratios are simulation / pi-scaling; for plane runs the crater volume/mass compared is the
    revolved profile (``volume_revolved``).
    """
    scaling_kwargs = dict(scaling_kwargs or {})
    dust_density = float(rho_target if dust_density is None else dust_density)
    cm = crater_metrics(parts, geometry, dx, surface_level, crater_bodies, bins=bins, threshold=threshold,
                        density=rho_target)
    profile = dict(r=cm.pop("profile_r"), depth=cm.pop("profile_depth"))
    vol3 = cm["volume_revolved"] if geometry == "plane" else cm["volume"]
    cm["volume_3d_equivalent"] = vol3
    cm["mass_3d_equivalent"] = rho_target * vol3 if math.isfinite(vol3) else float("nan")

    ring = plane_ring and geometry == "plane"
    mass_units = "kg/m" if (geometry == "plane" and not plane_ring) else "kg"
    kw = dict(target_bodies=target_bodies, x0=x0, half_model=half_model, plane_ring=ring, dx=dx)
    ex_moving = excavated_mass(parts, geometry, surface_level, **kw)
    ex_thesis = thesis_excavated_mass(parts, geometry, surface_level, **kw)
    table = ejecta_table(parts, x0, geometry, g, surface_level, target_bodies=target_bodies,
                         half_model=half_model, plane_ring=ring, dx=dx, rule=ejecta_rule,
                         escape_speed=escape_speed)
    dust = dust_budget(table, fine_fraction, dust_density, strat_band, include_above)
    if mass_units != "kg":
        dust["layer_thickness"] = float("nan")     # per-depth masses give no global layer

    sc = pi_scaling(impactor_diameter, velocity, rho_impactor, rho_target, g, **scaling_kwargs)
    # Housen & Holsapple 2011 cross-check: mass launched fast enough to reach strat_band[0]
    # when launched vertically (v >= sqrt(2 g h)); an upper bound on the stratospheric mass.
    v15 = math.sqrt(2.0 * g * strat_band[0]) if g > 0 else 0.0
    hh = ejecta_mass_faster_than(v15, sc["impactor_mass"], velocity,
                                 max_mass=sc["transient_mass"]) if v15 > 0 else float("nan")
    sc["hh2011_v_min_strat"] = v15
    sc["hh2011_mass_faster_than_v_min_strat"] = hh

    hist = None
    if history is not None:
        ht = np.asarray(history["times"], dtype=float)
        hv = np.asarray(history["volumes"], dtype=float) if "volumes" in history else None
        hd = np.asarray(history["diameters"], dtype=float) if "diameters" in history else None
        gk = dict(growth_window(sc["formation_time"]), rel_tol=0.01, abs_tol=float(dx))
        gk.update(growth_kwargs or {})
        hist = dict(n_outputs=int(ht.size))
        hist["crater_time"] = crater_time(ht, hv) if hv is not None else float("nan")
        if hd is not None and hv is not None:
            lo, hi, n = plateau_range(hv, hd)
            hist["diameter_plateau"] = dict(min=lo, max=hi, outputs=n)
        if hd is not None:
            hist["growth_stopped"] = bool(growth_stopped(ht, hd, volumes=hv, **gk))
            hist["growth_stop_time"] = growth_stop_time(ht, hd, volumes=hv, **gk)
        elif hv is not None:       # volumes alone: the volume-drop rule
            hist["growth_stopped"] = bool(growth_stopped(ht, np.full(ht.shape, np.nan), volumes=hv, **gk))
        hist["growth_rule"] = ("diameter spread over the last `window` seconds (and >= 3 output intervals) <= "
                               "max(rel_tol*D, abs_tol), or every output of the last `drop_window` seconds (>= 1 "
                               "interval) below an earlier maximum volume by > volume_drop")
        hist["growth_params"] = gk

    ratios = dict(
        diameter=_ratio(cm["diameter"], sc["transient_diameter"]),
        depth=_ratio(cm["depth"], sc["transient_depth"]),
        volume=_ratio(vol3, sc["transient_volume"]),
        mass=_ratio(cm["mass_3d_equivalent"], sc["transient_mass"]),
        excavated_mass_thesis_rule=_ratio(ex_thesis, sc["transient_mass"]) if mass_units == "kg" else float("nan"),
        excavated_mass_moving_rule=_ratio(ex_moving, sc["transient_mass"]) if mass_units == "kg" else float("nan"),
        crater_time=_ratio(hist["crater_time"] if hist else time, sc["formation_time"]),
    )
    n = len(np.asarray(parts["m"]))
    return dict(
        run=dict(geometry=geometry, time=None if time is None else float(time), dx=float(dx),
                 n_particles=int(n), half_model=bool(half_model), plane_ring=bool(ring),
                 surface_level=float(surface_level), g=float(g), mass_units=mass_units,
                 ejecta_rule=ejecta_rule, n_ejecta=int(len(table))),
        crater=cm, profile=profile, history=hist,
        excavated=dict(moving_rule=ex_moving, thesis_rule=ex_thesis,
                       rules=dict(thesis_rule="target material above the pre-impact surface",
                                  moving_rule="target material above the surface moving upward "
                                              "(v_vertical > 0) or outward (v_horizontal_out > 0)")),
        dust=dust, scaling=sc, ratios=ratios,
    )


def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return [_jsonable(v) for v in o.tolist()]
    if isinstance(o, (np.bool_, bool)):
        return bool(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (float, np.floating)):
        f = float(o)
        if math.isnan(f):
            return None
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return f
    return o


def _fmt(x, scale=1.0, digits=3):
    if x is None:
        return "—"
    try:
        f = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(f):
        return "n/a"
    if math.isinf(f):
        return "inf"
    return f"{f / scale:.{digits}g}"


def report_markdown(report, thesis=True):
    """The human-readable report (markdown) for an ``impact_report`` dict."""
    run, cm, ex, dust, sc, ra = (report["run"], report["crater"], report["excavated"],
                                 report["dust"], report["scaling"], report["ratios"])
    hist = report.get("history") or {}
    mu = run["mass_units"]
    T = THESIS if thesis else {}
    ct = hist.get("crater_time", run.get("time"))
    rows = [
        # (quantity, ours, thesis, thesis' pi-scaling, pi-scaling here, ratio ours/scaling)
        (f"Excavated mass, thesis rule (above surface) [{mu}]", _fmt(ex["thesis_rule"]),
         _fmt(T.get("excavated_mass")), _fmt(T.get("scaling_excavated_mass")),
         _fmt(sc["transient_mass"]), _fmt(ra["excavated_mass_thesis_rule"])),
        (f"Excavated mass, moving rule [{mu}]", _fmt(ex["moving_rule"]), "—", "—",
         _fmt(sc["transient_mass"]), _fmt(ra["excavated_mass_moving_rule"])),
        ("Transient crater diameter [km]", _fmt(cm["diameter"], 1e3), _fmt(T.get("transient_diameter"), 1e3),
         _fmt(T.get("scaling_diameter"), 1e3), _fmt(sc["transient_diameter"], 1e3), _fmt(ra["diameter"])),
        ("Transient crater depth [km]", _fmt(cm["depth"], 1e3), "—", "—",
         _fmt(sc["transient_depth"], 1e3), _fmt(ra["depth"])),
        ("Crater volume (3D-equivalent) [m^3]", _fmt(cm["volume_3d_equivalent"]), "—", "—",
         _fmt(sc["transient_volume"]), _fmt(ra["volume"])),
        ("Crater mass rho_t V [kg]", _fmt(cm["mass_3d_equivalent"]), "—", "—",
         _fmt(sc["transient_mass"]), _fmt(ra["mass"])),
        ("Crater time [s]", _fmt(ct), _fmt(T.get("crater_time")), "—", _fmt(sc["formation_time"]),
         _fmt(ra["crater_time"])),
        ("Final crater, 2 x transient [km]", _fmt(2 * cm["diameter"], 1e3), _fmt(T.get("final_diameter"), 1e3),
         "—", _fmt(sc["final_diameter_2x"], 1e3), "—"),
        ("Final crater, Collins et al. 2005 Eq. 27 [km]", "—", "—", "—", _fmt(sc["final_diameter"], 1e3), "—"),
        (f"Dust reaching the stratosphere, apex >= {dust['strat_band'][0] / 1e3:g} km [{mu}]",
         _fmt(dust["mass_stratosphere"]), _fmt(T.get("stratosphere_mass")), "—",
         _fmt(sc.get("hh2011_mass_faster_than_v_min_strat")) + " (HH2011 bound)", "—"),
        (f"  of which apex {dust['strat_band'][0] / 1e3:g}-{dust['strat_band'][1] / 1e3:g} km [{mu}]",
         _fmt(dust["mass_band"]), "—", "—", "—", "—"),
        (f"  of which apex > {dust['strat_band'][1] / 1e3:g} km (incl. escaping) [{mu}]",
         _fmt(dust["mass_above"]), "—", "—", "—", "—"),
        (f"Fine dust ({dust['fine_fraction']:g} of stratospheric) [{mu}]", _fmt(dust["fine_dust_mass"]),
         _fmt(T.get("fine_dust_mass")), "—", "—", "—"),
        ("Global fine-dust layer [mm]", _fmt(dust["layer_thickness"], 1e-3), _fmt(T.get("layer_thickness"), 1e-3),
         "—", "—", "—"),
    ]
    head = ["Quantity", "This run"]
    if thesis:
        head += ["Thesis (2000)", "Thesis' pi-scaling"]
    head += ["Pi-scaling (here)", "Run / pi-scaling"]
    lines = ["# Impact analysis report", ""]
    lines.append(f"- geometry: {run['geometry']}, dx = {_fmt(run['dx'])} m, particles: {run['n_particles']}, "
                 f"half model: {run['half_model']}, analysis time: {_fmt(run['time'])} s")
    lines.append(f"- masses in {mu}" + (" (plane particles converted to axisymmetric ring masses, "
                                        "the thesis' crude step)" if run["plane_ring"] else ""))
    lines.append(f"- ballistic/scaling gravity g = {_fmt(run['g'])} m/s^2; pi2 = {_fmt(sc['pi2'], digits=4)}; "
                 f"impactor {_fmt(sc['impactor_diameter'], 1e3)} km at {_fmt(sc['velocity'], 1e3)} km/s, "
                 f"rho_i = {_fmt(sc['rho_impactor'])}, rho_t = {_fmt(sc['rho_target'])} kg/m^3")
    lines.append(f"- crater closed (floor back at the surface): {cm['closed']}; ejecta rows: {run['n_ejecta']} "
                 f"({run['ejecta_rule']} rule)")
    if hist:
        lines.append(f"- history: {hist.get('n_outputs')} outputs; growth stopped: {hist.get('growth_stopped')}"
                     f" (first at t = {_fmt(hist.get('growth_stop_time'))} s)")
        dp = hist.get("diameter_plateau")
        if dp and dp["outputs"]:
            lines.append(f"- diameter over the {dp['outputs']} output(s) with a volume within 1 % of the largest (the "
                         f"transient crater's uncertainty from the choice of output): {_fmt(dp['min'], 1e3)} - "
                         f"{_fmt(dp['max'], 1e3)} km")
    lines += ["", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = list(row) if thesis else [row[0], row[1], row[4], row[5]]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "Rules: crater floor = top of the material contiguous from below in columns of width dx "
        "(gaps > 2 dx end the column; curtain and debris ignored); diameter where the floor, scanned "
        "outward of the deepest point, returns to the pre-impact surface (extrapolated from its "
        "crossings of depth dx/2 and 3dx/2); excavated (thesis rule) = "
        "target material above the surface; moving rule additionally requires upward or outward "
        "velocity; apex = altitude + vy^2/2g; stratospheric = apex >= "
        f"{dust['strat_band'][0] / 1e3:g} km ({'including' if dust['include_above'] else 'excluding'} "
        f"apex > {dust['strat_band'][1] / 1e3:g} km); layer = fine mass / (4 pi R_E^2 rho), "
        f"rho = {_fmt(dust['density'])} kg/m^3.",
        "Pi-scaling: D = C_D (m/rho_t)^(1/3) pi2^-beta, V = C_V (m/rho_t) pi2^-gamma "
        f"(C_D = {sc['C_D']:g}, beta = {sc['beta']:g}, C_V = {sc['C_V']:g}, gamma = {sc['gamma']:g}); "
        f"Collins et al. 2005 cross-check D = {_fmt(sc['collins_diameter'], 1e3)} km.",
        "",
    ]
    if report.get("ejecta"):
        from .impact_ejecta import ejecta_markdown
        lines += ejecta_markdown(report["ejecta"], dust)
    return "\n".join(lines)


def write_report(out_dir, report, thesis=True):
    """Write report.json, report.md and crater_profile.csv (if the report has a profile) into
    out_dir, atomically.  Returns the dict of written paths."""
    out_dir = os.fspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    paths = {}
    data = dict(report)
    if data.get("ejecta"):          # the per-record arrays go to ejecta.h5 / ejecta.csv, not into the JSON
        data["ejecta"] = {k: v for k, v in data["ejecta"].items() if k not in ("records", "flights")}
    if thesis:
        data["thesis"] = THESIS
    paths["json"] = atomic_write_text(os.path.join(out_dir, "report.json"),
                                      json.dumps(_jsonable(data), indent=2, allow_nan=False) + "\n")
    paths["md"] = atomic_write_text(os.path.join(out_dir, "report.md"), report_markdown(report, thesis))
    prof = report.get("profile")
    if prof is not None:
        paths["profile_csv"] = write_crater_profile_csv(os.path.join(out_dir, "crater_profile.csv"),
                                                        prof["r"], prof["depth"])
    return paths

