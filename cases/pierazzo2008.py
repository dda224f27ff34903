"""The hydrocode benchmark of Pierazzo et al. 2008 (MAPS 43, 1917): a 1 km aluminium sphere strikes an
aluminium half-space vertically; the peak shock pressure along the symmetry axis below the impact point:
the contact/compression pressure P_CC and the power-law decay P ~ (r/a)^-n, a the projectile radius.

Model: axisymmetric (r, z), strengthless (fluid) Tillotson aluminium for projectile and target
(warpsph.materials.tillotson_aluminium: Tillotson 1962 as tabulated by Melosh 1989), no gravity, cubic
kernel, KDK, adaptive dt, the `peak_pressure` field (each particle's running maximum of P).  The sphere
touches the surface at t = 0 at the impact point (0, 0); `resolution` = particles per projectile radius,
default 20 (50,632 particles; the run times on the 2-core VM are in benchmarks/results/pierazzo2008.md).

Measurement, after the rules of Pierazzo et al. 2008 as transcribed from their Table 1 and text (the paper
itself was not readable here; benchmarks/results/pierazzo2008.md names the transcription): the peak pressure
of Lagrangian tracers on the line down from the impact point.  Here: target particles whose initial radius is
below 2 dx (the two columns next to the axis), binned by their initial depth r below the impact point in bins of
width dx; the bin value is the largest peak pressure of its particles (a particle's peak is recorded where it
stood when the shock arrived).
- `peak_pressure_contact` (the paper's P_CC, the pressure of the contact/compression region): the mean of the
  bins with centre depth r <= contact_to a (the paper's 0-300 m at 5 km/s and 0-600 m at 20 km/s, i.e. 0.6 a
  and 1.2 a; other speeds: linear in V between the two, clamped outside: warpsph's choice);
- `decay_exponent` n: the least-squares slope in log P - log(r/a) over fit_from <= r/a <= fit_to (the paper's
  2-5 projectile diameters, 4 <= r/a <= 10); `decay_law_p0` is that line's value at r = a (the fit's P0,
  not a pressure of the run; the comparison quantity before this rule);
- `peak_pressure_8a`: the profile at r = 8 a (4 diameters; log-log interpolation), for which the
  transcription quotes the codes' 3.2 +- 0.5 GPa at 5 km/s;
- `peak_pressure_max` is the largest bin value, against the planar impedance-match pressure of the Tillotson
  Hugoniot (`planar_pressure`, u_p = V/2); `peak_pressure_at_a` is the profile at r = a.

Far field: a target cylinder of radius L and depth 1.25 L (L = profile_extent a: 5 km x 6.25 km by default)
held by rigid free-slip walls.  The run ends at t_end = 1.25 (L + 3 dx) / c0, c0 = sqrt(A/rho0) = 5.28 km/s
(1.20 s at the defaults): a compressive wave is at least as fast as c0, so the shock has passed the deepest
bin by then.  Wall reflections, measured at resolution 10 (benchmarks/results/pierazzo2008.md): a target twice
as wide and deep (10 x 12.5 km) gives the same P_CC and n to 4 digits at 5 and 20 km/s, so no reflected wave
reaches a measured bin before t_end; the margin: radius 0.8 L changes n at 20 km/s by 0.012, radius 0.6 L
spoils n at both speeds (the side wall's reflection reaches the axis inside the fit range).  (With the earlier
profile_extent 8 and continuity density: depth 1.125 L changed the fit by 2e-4, depth L by 22 %.)

Density: summation (mode default); the continuity form lets the vapour expanding next to the axis at
20 km/s reach zero density (guard at t = 0.23 s at resolution 10, the failure docs/stability.md lists);
at 5 km/s the two forms gave the earlier rule's P0 and n within 2 % and 1 % of each other (resolution 10).
"""
from math import sqrt

import numpy as np

from warpsph.errors import InputError
from warpsph.io import write_text
from warpsph.materials import evaluate_eos, tillotson_aluminium
from warpsph.params import Param
from warpsph.scene import Disc, Rectangle, Scene, Wall

from . import Case, register

# Pierazzo et al. 2008, the eight codes' mean and standard deviation (as quoted in issue 13 and in a transcription
# of the paper's Table 1; the paper itself could not be read here): P_CC, the mean peak pressure of the
# contact/compression region 0..contact_to a [Pa], the decay exponent n over 4..10 a, and at 5 km/s the peak
# pressure at 4 projectile diameters (8 a) [Pa].
REFERENCE = {5e3: dict(P_CC=40.4e9, P_CC_sd=6.2e9, n=1.2, n_sd=0.1, n_sph=1.41, contact_to=0.6, P8a=3.2e9, P8a_sd=0.5e9),
             20e3: dict(P_CC=379e9, P_CC_sd=26e9, n=2.3, n_sd=0.1, n_sph=None, contact_to=1.2, P8a=None, P8a_sd=None)}

PARAMS = [
    Param("velocity", 5e3, "m/s", lo=100.0, hi=1e5, help="impact speed (vertical); the references: 5e3, 2e4"),
    Param("resolution", 20, "1", kind="int", lo=2, hi=400, help="particles per projectile radius"),
    Param("projectile_diameter", 1e3, "m", lo=1e-3, hi=1e6, help="projectile diameter 2 a"),
    Param("profile_extent", 10.0, "1", lo=2.0, hi=100.0,
          help="depth of the measured axis profile in projectile radii (sets the target size and t_end)"),
    Param("fit_from", 4.0, "1", lo=0.1, hi=100.0, help="decay fit from r/a (Pierazzo et al. 2008: 2 diameters)"),
    Param("fit_to", 10.0, "1", lo=0.2, hi=100.0, help="decay fit up to r/a (Pierazzo et al. 2008: 5 diameters)"),
    Param("contact_to", None, "1", lo=0.01, hi=100.0, optional=True,
          help="depth of the contact/compression region in r/a whose mean axis peak is peak_pressure_contact "
               "(default 0.6 at <= 5 km/s, 1.2 at >= 20 km/s, the paper's; linear in the speed between)"),
    Param("target_radius", None, "m", lo=1e-3, hi=1e8, optional=True, help="target radius (profile_extent a)"),
    Param("target_depth", None, "m", lo=1e-3, hi=1e8, optional=True, help="target depth (1.25 profile_extent a)"),
]


def _c0():
    m = tillotson_aluminium()
    return sqrt(m.eos.A / m.rho0)


def mode_defaults(v):
    a = v["projectile_diameter"] / 2
    dx = a / v["resolution"]
    # summation density: see the module docstring
    return dict(t_end=1.25 * (v["profile_extent"] * a + 3 * dx) / _c0(), frames=10, density_method="summation")


def build(v):
    a = v["projectile_diameter"] / 2
    dx = a / v["resolution"]
    L = v["profile_extent"] * a
    R, D = v["target_radius"] or L, v["target_depth"] or 1.25 * L
    if not v["fit_from"] < v["fit_to"] <= v["profile_extent"]:
        raise InputError(f"parameters fit_from = {v['fit_from']:g} < fit_to = {v['fit_to']:g} <= profile_extent = "
                         f"{v['profile_extent']:g} are required")
    if min(R, D) < L:     # the far-field study (module docstring): radius 0.8 L already moves n
        raise InputError(f"target radius and depth ({R:g}, {D:g} m) must be at least the profile depth {L:g} m")
    cc = contact_depth(v)
    if not 0.5 / v["resolution"] <= cc <= v["profile_extent"]:
        raise InputError(f"parameter contact_to = {cc:g} must lie between half a particle spacing "
                         f"({0.5 / v['resolution']:g} a) and profile_extent = {v['profile_extent']:g}")
    al = tillotson_aluminium()
    scene = Scene(geometry="axisymmetric", dx=dx)
    scene.add_body(Rectangle(0.0, R, -D, 0.0), al, name="target", group=0)
    # the sphere's lowest particles sit dx/2 above the surface, the target's top row dx/2 below it:
    # the two touch at the impact point (0, 0) at t = 0
    scene.add_body(Disc((0.0, a), a), al, velocity=(0.0, -v["velocity"], 0.0), name="projectile", group=0)
    scene.add_boundary(Wall("x", R, side=-1))
    scene.add_boundary(Wall("y", -D))
    scene.with_physics(fields=("peak_pressure",))
    return scene


def axis_profile(x0, peak, dx, body=None, depth_max=np.inf):
    """(depth [m], peak pressure [Pa]) along the axis: target particles (body 0) with initial radius < 2 dx,
    binned by initial depth below the impact point in bins [k dx, (k + 1) dx) up to depth_max; the bin's
    value is the largest peak pressure in it, its depth the bin centre."""
    x0 = np.asarray(x0)
    sel = (x0[:, 0] < 2 * dx) & (x0[:, 1] < 0) & (-x0[:, 1] <= depth_max)
    if body is not None:
        sel &= np.asarray(body) == 0
    depth, p = -x0[sel, 1], np.asarray(peak)[sel]
    k = np.floor(depth / dx).astype(int)
    out = np.full(k.max() + 1, -np.inf)
    np.maximum.at(out, k, p)
    keep = np.isfinite(out)
    return (np.arange(len(out))[keep] + 0.5) * dx, out[keep]


def fit_decay(r_over_a, p, lo, hi):
    """P0, n of P = P0 (r/a)^-n: least squares in log P vs log(r/a) over lo <= r/a <= hi (positive P)."""
    r_over_a, p = np.asarray(r_over_a, float), np.asarray(p, float)
    sel = (r_over_a >= lo) & (r_over_a <= hi) & (p > 0)
    if sel.sum() < 2:
        return float("nan"), float("nan")
    slope, icpt = np.polyfit(np.log(r_over_a[sel]), np.log(p[sel]), 1)
    return float(np.exp(icpt)), float(-slope)


def planar_pressure(V, material=None):
    """Pressure of the symmetric planar impact at V (u_p = V/2) on the material's own Hugoniot: the
    Rankine-Hugoniot state rho0 U_s u_p with e = u_p^2 / 2 and U_s = u_p / (1 - rho0/rho), solved for the
    compression by bisection on the EOS."""
    m = material or tillotson_aluminium()
    up, rho0 = V / 2, m.rho0

    def f(eta):
        return evaluate_eos(m, rho0 / (1 - eta), 0.5 * up * up)[0][0] - rho0 * up * up / eta

    lo, hi = 1e-6, 0.8
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if f(mid) > 0 else (mid, hi)
    return rho0 * up * up / (0.5 * (lo + hi))


def contact_depth(v):
    """The contact/compression region's depth in projectile radii: the parameter, else Pierazzo et al. 2008's
    0.6 (5 km/s) and 1.2 (20 km/s), linear in the speed between and clamped outside (warpsph's choice)."""
    if v.get("contact_to") is not None:
        return float(v["contact_to"])
    speeds = sorted(REFERENCE)
    return float(np.interp(v["velocity"], speeds, [REFERENCE[k]["contact_to"] for k in speeds]))


def contact_mean(r_over_a, p, upto):
    """P_CC: the mean of the profile bins whose centre lies at r/a <= upto (nan where there is none)."""
    r_over_a, p = np.asarray(r_over_a, float), np.asarray(p, float)
    sel = r_over_a <= upto
    return float(p[sel].mean()) if sel.any() else float("nan")


def profile_at(r_over_a, p, x):
    """The profile at r/a = x (log-log interpolation between bins; nan outside the profile)."""
    r_over_a, p = np.asarray(r_over_a, float), np.maximum(np.asarray(p, float), 1.0)
    if not r_over_a[0] <= x <= r_over_a[-1]:
        return float("nan")
    return float(np.exp(np.interp(np.log(x), np.log(r_over_a), np.log(p))))


def reference(V):
    return next((r for k, r in REFERENCE.items() if abs(V - k) <= 1e-3 * k), None)


def metrics(result, v):
    sim = result.sim
    a, dx = v["projectile_diameter"] / 2, sim.scene.dx
    depth, p = axis_profile(sim.arrays0["x"], result.snapshot["peak_pressure"], dx, sim.arrays0["body"],
                            depth_max=v["profile_extent"] * a)
    P_fit, n = fit_decay(depth / a, p, v["fit_from"], v["fit_to"])
    cc = contact_depth(v)
    result._pierazzo = (depth, p)
    ref = reference(v["velocity"]) or {}
    P_planar = planar_pressure(v["velocity"])
    return dict(peak_pressure_contact=contact_mean(depth / a, p, cc), contact_to=cc, decay_exponent=n,
                decay_law_p0=P_fit, peak_pressure_max=float(p.max()), peak_pressure_at_a=profile_at(depth / a, p, 1.0),
                peak_pressure_8a=profile_at(depth / a, p, 8.0),
                peak_pressure_max_depth=float(depth[int(np.argmax(p))]), planar_pressure=P_planar,
                max_over_planar=float(p.max() / P_planar), projectile_radius=a, fit_from=v["fit_from"],
                fit_to=v["fit_to"], profile_bins=len(depth),
                reference_peak_pressure_contact=ref.get("P_CC"), reference_peak_pressure_contact_sd=ref.get("P_CC_sd"),
                reference_decay_exponent=ref.get("n"), reference_decay_exponent_sd=ref.get("n_sd"),
                reference_peak_pressure_8a=ref.get("P8a"), reference_peak_pressure_8a_sd=ref.get("P8a_sd"))


def report(result, v):
    if not hasattr(result, "_pierazzo"):
        return
    depth, p = result._pierazzo
    out = result.out_dir
    write_text(f"{out}/peak_pressure.csv",
               "distance_m,peak_pressure_pa\n" + "".join(f"{d:.9g},{q:.9g}\n" for d, q in zip(depth, p)))
    m = result.summary["metrics"]
    ref = reference(v["velocity"])
    lines = [f"# pierazzo2008: Al sphere (a = {m['projectile_radius']:g} m) on Al at {v['velocity']:g} m/s, "
             f"{v['resolution']} particles per radius", "",
             "| quantity | this run | Pierazzo et al. 2008, 8 codes (mean +- sd) |", "|---|---:|---:|"]
    fmt = (lambda r, k, s: f"{r[k] / s:.3g} +- {r[k + '_sd'] / s:.2g}") if ref else (lambda r, k, s: "-")
    lines += [f"| P_CC, mean axis peak over r/a <= {m['contact_to']:g} [GPa] | {m['peak_pressure_contact'] / 1e9:.3g} "
              f"| {fmt(ref, 'P_CC', 1e9)} |",
              f"| decay exponent n over {v['fit_from']:g} <= r/a <= {v['fit_to']:g} | {m['decay_exponent']:.3f} "
              f"| {fmt(ref, 'n', 1)} |",
              f"| axis peak pressure at r = 8 a [GPa] | {m['peak_pressure_8a'] / 1e9:.3g} | "
              f"{fmt(ref, 'P8a', 1e9) if ref and ref.get('P8a') else '-'} |",
              f"| the fitted law's P0 (its value at r = a) [GPa] | {m['decay_law_p0'] / 1e9:.3g} | - |",
              f"| axis peak pressure at r = a [GPa] | {m['peak_pressure_at_a'] / 1e9:.3g} | - |",
              f"| largest axis peak pressure [GPa] (at r/a = {m['peak_pressure_max_depth'] / m['projectile_radius']:.2f}) "
              f"| {m['peak_pressure_max'] / 1e9:.3g} | planar impedance match {m['planar_pressure'] / 1e9:.3g} |", "",
              f"Rule (Pierazzo et al. 2008's, as transcribed): target particles with initial radius < 2 dx, binned by "
              f"initial depth r below the impact point (bins of dx = {result.sim.scene.dx:g} m), the largest peak "
              f"pressure per bin; P_CC the mean of the bins down to r/a = {m['contact_to']:g}; P = P0 (r/a)^-n fitted "
              f"by least squares in log-log over {v['fit_from']:g} <= r/a <= {v['fit_to']:g} "
              f"({int(np.sum((depth / m['projectile_radius'] >= v['fit_from']) & (depth / m['projectile_radius'] <= v['fit_to'])))} bins). "
              "Profile: peak_pressure.csv."]
    if ref and ref.get("n_sph"):
        lines.append(f"The SPH code of the comparison decayed fastest: n = {ref['n_sph']:g}.")
    write_text(f"{out}/report.md", "\n".join(lines) + "\n")


CASE = register(Case(
    name="pierazzo2008",
    description="Pierazzo et al. 2008 benchmark: 1 km Al sphere onto Al at 5 (or 20) km/s; axis peak pressure decay",
    params=PARAMS, build=build, t_end=1.0, frames=10, metrics=metrics, report=report,
    mode_defaults=mode_defaults))
