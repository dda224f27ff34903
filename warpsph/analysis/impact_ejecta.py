"""The ejecta analysis of an impact run, from its launch records (issue 12): ejecta scaling against
Housen & Holsapple 2011, flights over a spherical Earth, the deposit against Collins et al. 2005 eq. 47
and the K-Pg observations, the stratospheric and escaping budgets, fine dust per size class and the shock
state.  Works on any impact scene built through the API whose snapshot carries launch records
(`Physics(fields=("launch_records",))`); numpy only.

    table = launch_table(snap, geometry, surface, ...)            # warpsph.analysis.launch
    ej = ejecta_analysis(table, impactor_diameter=30e3, velocity=5e3, rho_impactor=2700, rho_target=2700,
                         crater_diameter=79e3, dx=937.5)

Which records enter what:
* ejecta scaling (mu fits, M(>v) against the law): target material only (the law describes the target's
  ejecta), over the resolved range of launch positions (ejecta_scaling.resolved_range);
* flights, deposit, budgets, dust: every launched particle (target and impactor);
* shock state: the peak pressure of every target and impactor particle (`peak_pressure`, `mass` and
  `launched` of the whole snapshot), split into ejecta (launched) and the rest (crater and target).
"""
from __future__ import annotations

import math
import os

import numpy as np

from . import ballistics as bl
from . import dust as du
from . import ejecta_scaling as es
from .report import _fmt as _g

DEPOSIT_COLUMNS = ("distance_m", "thickness_m", "thickness_eq47_m", "mass_kg")
__all__ = ["ejecta_analysis", "write_deposit_csv", "DEPOSIT_COLUMNS", "METRIC_NAMES"]

MIN_FIT = 5            # records within the resolved range needed for a fitted mu

# summary.json metric names (issue 12), SI units
METRIC_NAMES = ("ejecta_mu_velocity", "ejecta_mu_mass", "ejecta_mass_above_1kms", "ejecta_mass_above_1kms_scaling",
                "stratosphere_mass", "escaping_mass", "fine_dust_mass", "fine_dust_mass_low", "fine_dust_mass_high",
                "melt_mass", "vapour_mass")


def _num(x):
    try:
        f = float(x)
    except (TypeError, ValueError):
        return float("nan")
    return f


def ejecta_analysis(table, impactor_diameter, velocity, rho_impactor, rho_target, crater_diameter, dx,
                    g=bl.EARTH_GRAVITY, planet_radius=bl.EARTH_RADIUS, consts=es.HH2011_DEFAULT,
                    bulk_density=bl.DEPOSIT_BULK_DENSITY, dust_density=None, shock=None, strat_altitude=15e3,
                    upper_altitude=50e3, mark_speed=1e3):
    """The analysis (module docstring).  `table`: launch_table's dict; `shock`: dict(peak_pressure, mass,
    launched) over all particles of the snapshot (None: from the records alone).  Returns a dict of
    sections: scaling, flights (per record arrays), budgets, deposit (arrays), dust, shock, metrics."""
    a = 0.5 * float(impactor_diameter)
    U = float(velocity)
    m_imp = rho_impactor * math.pi / 6.0 * float(impactor_diameter) ** 3
    R_c = 0.5 * float(crater_diameter) if np.isfinite(crater_diameter) else float("nan")
    rod = float(rho_target) / float(rho_impactor)
    n = len(table["time"])
    tgt = np.asarray(table["target"], bool)

    # ---- ejecta scaling (target records, resolved range) ----------------------------------------------------
    rr = es.resolved_range(dx, a, R_c, U, consts, rho_over_delta=rod) if np.isfinite(R_c) else \
        dict(valid=False, x_min=math.nan, x_max=math.nan, v_min=math.nan, v_max=math.nan)
    x, v, m = table["r"][tgt], table["speed"][tgt], table["mass"][tgt]
    nan_fit = dict(mu=math.nan, mu_err=math.nan, n=0)
    fv = fm = nan_fit
    if rr["valid"]:
        # a slope needs records spread over the range: fewer than MIN_FIT in it give no fit (NaN)
        if ((x >= rr["x_min"]) & (x <= rr["x_max"])).sum() >= MIN_FIT:
            fv = es.fit_mu_velocity(x, v, a, U, (rr["x_min"], rr["x_max"]), R_crater=R_c, consts=consts)
        if ((v >= rr["v_min"]) & (v <= rr["v_max"])).sum() >= MIN_FIT:
            fm = es.fit_mu_mass(v, m, m_imp, (rr["v_min"], rr["v_max"]), x=x, R_crater=R_c, consts=consts)
    law_fast = float(es.hh2011_mass_faster_than(mark_speed, a, U, m_imp, R_c, consts, rod)) \
        if np.isfinite(R_c) else math.nan
    scaling = dict(law=consts.case + " " + consts.target, law_source=consts.source, mu_law=consts.mu,
                   a=a, U=U, impactor_mass=m_imp, crater_radius=R_c, rho_over_delta=rod, resolved=rr,
                   fit_velocity=fv, fit_mass=fm, mark_speed=mark_speed,
                   mass_above_mark=float(m[v > mark_speed].sum()), mass_above_mark_scaling=law_fast,
                   n_target_records=int(tgt.sum()))

    # ---- flights over a spherical Earth (all records) --------------------------------------------------------
    fl = bl.flight(table["r"], table["z"], table["v_r"], table["v_z"], table["v_phi"], table["azimuth"], g=g,
                   R=planet_radius) if n else {k: np.zeros(0) for k in ("range_m", "apex_altitude", "flight_time",
                                                                       "escaping", "orbiting", "land_azimuth")}
    mass = np.asarray(table["mass"], float)
    budgets = bl.flight_budgets(fl, mass, strat_altitude, upper_altitude) if n else \
        dict(stratosphere_mass=0.0, above_upper_mass=0.0, escaping_mass=0.0, orbiting_mass=0.0, landed_mass=0.0,
             total_mass=0.0, strat_altitude=strat_altitude, upper_altitude=upper_altitude)
    budgets["impactor_mass_launched"] = float(mass[~tgt].sum())

    # ---- deposit ----------------------------------------------------------------------------------------------
    landed = np.isfinite(fl["range_m"]) if n else np.zeros(0, bool)
    if landed.sum() >= 2:
        dep = bl.deposit_profile(fl["range_m"], mass, bulk_density, R=planet_radius, D_tc=crater_diameter)
    else:
        dep = dict(distance_m=np.zeros(0), thickness_m=np.zeros(0), thickness_eq47_m=np.zeros(0), mass=np.zeros(0),
                   mass_outside=float(mass.sum()), bulk_density=bulk_density)
    # the run's mean thickness over each observation's distance window (mass landed there / ring area)
    dep["observed_windows"] = [float(bl.deposit_profile(fl["range_m"], mass, bulk_density, edges=np.array(o["distance_range_m"]),
                                                        R=planet_radius)["thickness_m"][0]) if n else 0.0
                               for o in bl.KPG_OBSERVATIONS]
    dep["eq47"] = _eq47_comparison(fl["range_m"] if n else np.zeros(0), mass, bulk_density, planet_radius,
                                   crater_diameter)

    # ---- fine dust: the stratospheric ejecta's fragment sizes --------------------------------------------------
    strat = (np.asarray(fl["apex_altitude"], float) > strat_altitude) if n else np.zeros(0, bool)
    rate = du.ejection_strain_rate(table["r"], table["speed"], r_min=dx) if n else np.zeros(0)
    dust = du.dust_size_classes(mass[strat], rate[strat])
    dens = float(dust_density if dust_density is not None else rho_target)
    dust["layer_thickness"] = du.dust_layer_thickness(dust["fine_dust_mass"], dens)
    dust["layer_thickness_low"] = du.dust_layer_thickness(dust["fine_dust_mass_low"], dens)
    dust["layer_thickness_high"] = du.dust_layer_thickness(dust["fine_dust_mass_high"], dens)
    dust["density"] = dens
    dust["published"] = du.PUBLISHED_DUST

    # ---- shock state -----------------------------------------------------------------------------------------
    if shock is None:
        shock = dict(peak_pressure=table["peak_pressure"], mass=mass, launched=np.ones(n, bool))
    sh = du.shock_budgets(shock["peak_pressure"], shock["mass"], shock["launched"])

    metrics = dict(
        ejecta_mu_velocity=_num(fv.get("mu")), ejecta_mu_mass=_num(fm.get("mu")),
        ejecta_mass_above_1kms=scaling["mass_above_mark"], ejecta_mass_above_1kms_scaling=law_fast,
        stratosphere_mass=budgets["stratosphere_mass"], escaping_mass=budgets["escaping_mass"],
        fine_dust_mass=dust["fine_dust_mass"], fine_dust_mass_low=dust["fine_dust_mass_low"],
        fine_dust_mass_high=dust["fine_dust_mass_high"], melt_mass=sh.get("melt_mass", math.nan),
        vapour_mass=sh.get("vapour_mass", math.nan))
    return dict(scaling=scaling, flights=fl, budgets=budgets, deposit=dep, dust=dust, shock=sh, metrics=metrics,
                n_records=int(n))


def _eq47_comparison(range_m, mass, bulk_density, planet_radius, crater_diameter, n_rings=6):
    """The deposit against Collins et al. 2005 eq. 47 on n_rings log-spaced rings from 2 to 20 crater radii
    (the range of the issue-12 target; ~1.5x in distance per ring, so that each ring holds enough landings
    at the default resolution): thickness, eq. 47, their ratio, and how many rings are within a factor 3."""
    R_c = 0.5 * float(crater_diameter)
    if not (np.isfinite(R_c) and R_c > 0):
        return dict(rings=0, within_factor3=0)
    edges = np.geomspace(2 * R_c, 20 * R_c, n_rings + 1)
    prof = bl.deposit_profile(range_m, mass, bulk_density, edges=edges, R=planet_radius, D_tc=crater_diameter)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = prof["thickness_m"] / prof["thickness_eq47_m"]
    ok = np.isfinite(ratio) & (ratio >= 1 / 3) & (ratio <= 3)
    return dict(edges_m=edges, distance_m=prof["distance_m"], thickness_m=prof["thickness_m"],
                thickness_eq47_m=prof["thickness_eq47_m"], ratio=ratio, rings=int(n_rings),
                within_factor3=int(ok.sum()))


def write_deposit_csv(path, deposit):
    """OUT/deposit.csv: distance_m, thickness_m, thickness_eq47_m, mass_kg (atomic replace)."""
    from ..io import write_text
    d = np.asarray(deposit["distance_m"], float)
    cols = [d, np.asarray(deposit["thickness_m"], float),
            np.asarray(deposit.get("thickness_eq47_m", np.full(d.shape, np.nan)), float),
            np.asarray(deposit["mass"], float)]
    lines = [",".join(DEPOSIT_COLUMNS)] + [",".join(repr(float(c[i])) for c in cols) for i in range(d.size)]
    write_text(os.fspath(path), "\n".join(lines) + "\n")
    return os.fspath(path)


def _central(shock, part, criterion):
    """The central value of a shock-budget triple (low, central, high), or None where it is absent."""
    t = (shock.get(part) or {}).get(criterion)
    return t[1] if t else None


def _lch(t):
    """'low / central / high' of a (low, central, high) triple."""
    return " / ".join(_g(v) for v in t)


def ejecta_markdown(ej, thesis_dust=None):
    """The report sections of an ejecta analysis (markdown lines): scaling, deposit, budgets, dust, shock;
    `thesis_dust` (impact_report's snapshot dust dict) is printed beside the flight budgets."""
    sc, bu, dep, du_, sh = ej["scaling"], ej["budgets"], ej["deposit"], ej["dust"], ej["shock"]
    rr, fv, fm = sc["resolved"], sc["fit_velocity"], sc["fit_mass"]
    L = ["## Ejecta from the launch records", "",
         f"- {ej['n_records']} launch records ({sc['n_target_records']} of target material); launch surface "
         f"{_g(ej.get('launch_height'))} m above the pre-impact surface.",
         f"- Law: Housen & Holsapple 2011 case {sc['law']} (mu = {sc['mu_law']:g}; {sc['law_source']}), with "
         f"a = {_g(sc['a'], 1e3)} km, U = {_g(sc['U'], 1e3)} km/s, the run's crater radius R = "
         f"{_g(sc['crater_radius'], 1e3)} km.",
         f"- Resolved range: launch positions {_g(rr['x_min'], 1e3)}-{_g(rr['x_max'], 1e3)} km, speeds "
         f"{_g(rr['v_min'])}-{_g(rr['v_max'])} m/s (x >= max(n1 a, a + {rr.get('n_dx', 3):g} dx), x <= "
         f"{rr.get('rim_fraction', 0.8):g} n2 R).", "",
         "| Ejecta scaling | This run | Housen & Holsapple 2011 | Target |", "|---|---|---|---|",
         f"| mu from v(x) (rim factor divided out) | {_g(fv.get('mu'))} ± {_g(fv.get('mu_err'), digits=2)} "
         f"({fv.get('n', 0)} records) | {sc['mu_law']:g} | 0.55 ± 0.08 |",
         f"| mu from M(>v) | {_g(fm.get('mu'))} ± {_g(fm.get('mu_err'), digits=2)} | {sc['mu_law']:g} | 0.55 ± 0.08 |",
         f"| M(> {sc['mark_speed'] / 1e3:g} km/s) [kg] | {_g(sc['mass_above_mark'])} | "
         f"{_g(sc['mass_above_mark_scaling'])} | within a factor 2 |", ""]
    e47 = dep["eq47"]
    L += ["### Deposit (ballistic, spherical Earth)", "",
          f"Bulk density of the deposit {_g(dep.get('bulk_density'))} kg/m^3.  Against Collins et al. 2005 "
          f"(MAPS 40, 817) eq. 47, t = D_tc^4 / (112 r^3), on {e47.get('rings', 0)} rings from 2 to 20 crater "
          f"radii: {e47.get('within_factor3', 0)} within a factor 3.", "",
          "| distance [km] | thickness [m] | eq. 47 [m] | ratio |", "|---:|---:|---:|---:|"]
    for d, t, t47, r in zip(e47.get("distance_m", []), e47.get("thickness_m", []), e47.get("thickness_eq47_m", []),
                            e47.get("ratio", [])):
        L.append(f"| {_g(d, 1e3)} | {_g(t)} | {_g(t47)} | {_g(r, digits=2)} |")
    L += ["", "Observed K-Pg ejecta and event-bed thicknesses (beside the ballistic deposit; full profile in "
              "deposit.csv):", "", "| where | distance [km] | observed [m] | this run, mean over the distance range [m] | eq. 47 [m] |",
          "|---|---:|---:|---:|---:|"]
    for ob, ours_t in zip(bl.KPG_OBSERVATIONS, dep.get("observed_windows", [])):
        ours = _g(ours_t) if ours_t > 0 else "none landed"
        D = 2 * sc["crater_radius"]
        L.append(f"| {ob['name']} ({ob['citation'].split(';')[0]}) | {_g(ob['distance_m'], 1e3)} | "
                 f"{_g(ob['thickness_m'][0])}-{_g(ob['thickness_m'][1])} | {ours} | "
                 f"{_g(float(bl.collins2005_thickness(ob['distance_m'], D)))} |")
    L += ["", "A ballistic model of the solid ejecta cannot produce the global distal layer: the 2-3 mm "
              "layer found worldwide is mostly condensate of the impact vapour plume (spherules) and the "
              "dust cloud carried by the atmosphere, neither of which is modelled here (no vapour phase, "
              "no atmosphere).  Ejecta launched faster than the run resolves (the early jetting near the "
              f"contact point) are also missing; at this impact speed ({_g(sc['U'], 1e3)} km/s) "
              f"{_g(sh.get('vapour_mass'))} kg of the ejecta ({_g(_central(sh, 'all', 'incipient_vaporisation'))} "
              f"kg of all material) are shocked above the incipient-vaporisation pressure (the shock table "
              f"below); none of it is treated as vapour here.", ""]
    L += ["### Budgets from the flights", "",
          "| Quantity [kg] | From the flights (launch records) | Thesis' method (snapshot, flat planet) |",
          "|---|---|---|"]
    td = thesis_dust or {}
    L += [f"| Stratosphere, apex > {bu['strat_altitude'] / 1e3:g} km | {_g(bu['stratosphere_mass'])} | "
          f"{_g(td.get('mass_stratosphere'))} |",
          f"| apex > {bu['upper_altitude'] / 1e3:g} km | {_g(bu['above_upper_mass'])} | {_g(td.get('mass_above'))} |",
          f"| escaping (> escape speed) | {_g(bu['escaping_mass'])} | {_g(td.get('mass_escaping'))} |",
          f"| all launched | {_g(bu['total_mass'])} (impactor material {_g(bu['impactor_mass_launched'])}) | "
          f"{_g(td.get('mass_total'))} |",
          f"| fine dust | {_g(du_['fine_dust_mass'])} (< 10 um; low {_g(du_['fine_dust_mass_low'])}, high "
          f"{_g(du_['fine_dust_mass_high'])}) | {_g(td.get('fine_dust_mass'))} (fixed fraction "
          f"{_g(td.get('fine_fraction'))}) |",
          f"| global layer of the fine dust [mm] | {_g(du_['layer_thickness'], 1e-3)} | "
          f"{_g(td.get('layer_thickness'), 1e-3)} |", ""]
    L += ["### Fine dust of the stratospheric ejecta (Grady 1982 strain-rate fragment size, fractal "
          "distribution; warpsph/analysis/dust.py)", "",
          f"Characteristic fragment size (central, mass-weighted median): {_g(du_.get('characteristic_size_m'))} m.", "",
          "| size class | low / central / high [kg] |", "|---|---|"]
    for name, label in (("lt_1um", "< 1 um"), ("1_10um", "1-10 um"), ("gt_10um", "> 10 um")):
        if name in du_:
            L.append(f"| {label} | {_lch(du_[name])} |")
    L += ["", "Published estimates: " + "; ".join(f"{p['name']}: {_g(p['mass_kg'])} kg ({p['size']}, "
                                                   f"{p['bound']})" for p in du_.get("published", ())), ""]
    L += ["### Shock state (peak pressure)", "", "| criterion | pressure low / central / high [GPa] | ejecta "
          "[kg] (low / central / high) | rest of the target and impactor [kg] |", "|---|---|---|---|"]
    for name, p in sh.get("criteria", {}).items():
        L.append(f"| {name.replace('_', ' ')} | {' / '.join(_g(x, 1e9) for x in p)} | {_lch(sh['ejecta'][name])} | "
                 f"{_lch(sh['crater'][name])} |")
    L.append("")
    return L
