"""Where the axisymmetric (r, z) and the 3D solutions of a vertical impact diverge (issue 10, docs/axisymmetric.md
section 8).

One scene, built twice at the same particle spacing: a basalt sphere (radius R = 15 km, 5 km/s, vertical)
onto a basalt target of half-width 2.5 L and depth 2 L (L = 2R; the target of the vertical kt_impact
comparison of benchmarks/results/kt_oblique.md), in (r, z) (the axis a mirror, walls at r = Rt and z = -Dt)
and in 3D as a quarter space (mirror planes x = 0 and y = 0 through the axis, walls at x = Rt, y = Rt,
z = -Dt).  Both lattices are cell-centred with spacing dx = R / resolution; the sphere's lowest particles
sit dx/2 above the surface in both (first contact at t = 0).

Physics ladder (`--scene`):
  hydro     Tillotson basalt without strength, no gravity (the tensile cut-off of kt_impact's basalt)
  strength  + the Collins et al. 2004 strength of kt_impact (no gravity)
  gravity   + g = 9.81 m/s^2 with the lithostatic target (relaxed 30 s at a damping time of 5 s, as kt_impact before
            docs/axisymmetric.md 16.12; its initial u is now on the compression isentrope, so the records' gravity rows
            predate that)

Every output (every --dt-out s up to --t-end) gives the same diagnostics in both geometries (physical
totals: ring factor 2 pi in (r, z), x 4 for the quarter space):
  depth_f, D_f, V_f   the crater by the volume-fraction floor (warpsph.analysis.crater_metrics_fraction: one rule
            for both geometries): depth of the central bin (r < 2 dx), diameter, volume
  depth_kt  the deepest floor by kt_impact's particle-column rules: crater_metrics in (r, z), oblique_crater in 3D
            (cells of dx x dx, the largest 3 x 3 mean; the quarter space reflected to the half space it expects)
  z_imp     lowest impactor particle (m below the surface) and the impactor's centre of mass
  KE, IE    kinetic and internal energy / initial kinetic energy; KE_t the target's share
  p_z       vertical momentum / initial
  axis r    mean r / dx of the axis column (initial r < dx) and its top's depth
Peak pressure along the axis (target particles with initial r < 2 dx, by initial depth) at the end.

    PYTHONPATH=. python benchmarks/axis_vs_3d.py --scene hydro --resolution 4 6 --t-end 20 --dt-out 2
    PYTHONPATH=. python benchmarks/axis_vs_3d.py --scene gravity --resolution 6 --t-end 21 --dt-out 3 --regions
    PYTHONPATH=. python benchmarks/axis_vs_3d.py --scene strength --resolution 6 --geometries axisymmetric \
        --axis-set av_alpha=0.8 --axis-set av_beta=1.371        # an (r, z) variant against the 3D runs on record
    PYTHONPATH=. python benchmarks/axis_vs_3d.py --synthetic   # both crater rules on one synthetic cavity
    PYTHONPATH=. python benchmarks/axis_vs_3d.py --viscosity   # viscous heating of a uniform compression (2d and 3d option)

Prints markdown tables (one per geometry/resolution, then a side-by-side comparison); --json writes the rows.
--regions adds the internal and kinetic energy per band of initial radius (impactor, target r0 < R/2, ...).
"""
import argparse
import json
import math
import os
import sys
import time
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import warpsph as ws  # noqa: E402
from warpsph.analysis import crater_metrics, crater_metrics_fraction  # noqa: E402
from warpsph.analysis.oblique import oblique_crater  # noqa: E402
from warpsph.initial import lithostatic  # noqa: E402
from warpsph.materials import BASALT_TENSILE_STRENGTH, BASALT_TILLOTSON, Material, tillotson_basalt  # noqa: E402
from warpsph.solver import Simulation  # noqa: E402

R_IMP, U_IMP = 15e3, 5e3
TARGET = (2.5, 2.0)            # half-width and depth in impactor diameters (kt_impact geometry=3d)


def basalt(scene_kind):
    """kt_impact's basalt; `hydro`: the same Tillotson EOS, cut-off and sound-speed floor, no shear modulus."""
    if scene_kind == "hydro":
        return Material("basalt_hydro", rho0=2700.0, eos=BASALT_TILLOTSON, cs_floor=math.sqrt(BASALT_TILLOTSON.A / 2700.0),
                        p_min=-BASALT_TENSILE_STRENGTH, source="Benz & Asphaug 1999 Tillotson, no strength")
    return tillotson_basalt("collins")


def build(geometry, resolution, scene_kind, physics=None, target=TARGET):
    R = R_IMP
    dx = R / resolution
    L = 2 * R
    Rt, Dt = target[0] * L, target[1] * L
    mat = basalt(scene_kind)
    g = 9.81 if scene_kind == "gravity" else 0.0
    up = 1 if geometry == "axisymmetric" else 2
    ph = physics or ws.Physics()
    ph = replace(ph, gravity=tuple(-g if k == up else 0.0 for k in range(3)), fields=("peak_pressure",))
    sc = ws.Scene(geometry="axisymmetric" if geometry == "axisymmetric" else "3d", dx=dx, physics=ph)
    if geometry == "3d_full":
        # the whole target, no mirror through the axis (checks the mirror planes of the quarter space)
        sc.add_body(ws.Box((-Rt, -Rt, -Dt), (Rt, Rt, 0.0)), mat, name="target", group=0)
        sc.add_body(ws.Sphere((0.0, 0.0, R), R), mat, velocity=(0.0, 0.0, -U_IMP), name="impactor", group=0)
        for b in (ws.Wall("x", -Rt), ws.Wall("x", Rt, side=-1), ws.Wall("y", -Rt), ws.Wall("y", Rt, side=-1),
                  ws.Wall("z", -Dt)):
            sc.add_boundary(b)
    elif geometry == "3d":
        sc.add_body(ws.Box((0.0, 0.0, -Dt), (Rt, Rt, 0.0)), mat, name="target", group=0)
        ball = ws.Sphere((0.0, 0.0, R), R).points(dx)
        ball = ball[(ball[:, 0] > 0) & (ball[:, 1] > 0)]
        sc.add_body(ws.Particles(ball), mat, velocity=(0.0, 0.0, -U_IMP), name="impactor", group=0)
        for b in (ws.Mirror("x", 0.0), ws.Mirror("y", 0.0), ws.Wall("x", Rt, side=-1), ws.Wall("y", Rt, side=-1),
                  ws.Wall("z", -Dt)):
            sc.add_boundary(b)
    else:
        sc.add_body(ws.Rectangle(0.0, Rt, -Dt, 0.0), mat, name="target", group=0)
        sc.add_body(ws.Disc((0.0, R), R), mat, velocity=(0.0, -U_IMP, 0.0), name="impactor", group=0)
        sc.add_boundary(ws.Wall("x", Rt, side=-1))
        sc.add_boundary(ws.Wall("y", -Dt))
    if g > 0:
        sc.initializers.append(lithostatic([0], 0.0, g, up_axis=up, relax_time=30.0, relax_tau=5.0))   # as its records (before 16.12)
    return sc


def _rz(x, geometry):
    """(radius from the axis, height) of positions x."""
    if geometry == "axisymmetric":
        return np.abs(x[:, 0]), x[:, 1]
    return np.hypot(x[:, 0], x[:, 1]), x[:, 2]


def multiplicity(geometry):
    """Physical totals from the stored particles' masses: 2 pi (mass per radian), 4 (quarter space), 1."""
    return {"axisymmetric": 2 * math.pi, "3d": 4.0, "3d_full": 1.0}[geometry]


def central_bins(dx, rmax):
    """kt_impact's profile bins: width dx, the central one 2 dx (cases/kt_impact.py _bins)."""
    return np.concatenate([[0.0], np.arange(2, int(np.ceil(rmax / dx)) + 1) * dx])


class Run:
    def __init__(self, geometry, resolution, scene_kind, physics=None, device="cpu", target=TARGET):
        self.geometry, self.resolution, self.kind = geometry, resolution, scene_kind
        self.scene = build(geometry, resolution, scene_kind, physics, target)
        self.dx = self.scene.dx
        self.sim = Simulation(self.scene, device)
        self.sim.initialise()
        a0 = self.sim.arrays0
        self.r0, self.z0 = _rz(a0["x"], geometry)
        self.body = a0["body"]
        self.mult = multiplicity(geometry)
        m = a0["m"] * self.mult
        imp = self.body == 1
        self.m_imp = float(m[imp].sum())
        self.m_sphere = 4 / 3 * math.pi * R_IMP ** 3 * 2700.0
        mon = self.sim.monitors()
        self.ke0 = mon.kinetic * self.mult / self.sim.ring        # monitors carry the ring factor already
        self.ie0 = mon.internal * self.mult / self.sim.ring
        self.pz0 = self.m_imp * U_IMP
        self.rows = []
        self.axis = self.r0 < self.dx            # the first column
        self.rmax = float(self.r0.max()) + self.dx
        self.wall = 0.0

    def diag(self):
        snap = self.sim.snapshot()
        g, dx = self.geometry, self.dx
        x, v = snap["x"], snap["v"]
        r, z = _rz(x, g)
        up = 1 if g == "axisymmetric" else 2
        m = snap["m"] * self.mult
        ke = 0.5 * m * np.einsum("ij,ij->i", v, v)
        parts = dict(x=x, v=v, m=snap["m"], body=snap["body"])
        cm = crater_metrics(parts, "axisymmetric" if g == "axisymmetric" else "3d", dx, 0.0,
                            bins=central_bins(dx, self.rmax))
        imp = self.body == 1
        tgt = ~imp
        ax = self.axis & tgt
        row = dict(t=self.sim.time, steps=self.sim.steps,
                   depth=float(cm["profile_depth"][0]) if np.isfinite(cm["profile_depth"][0]) else float("nan"),
                   depth_max=float(cm["depth"]), D=float(cm["diameter"]), volume=float(cm["volume"]),
                   z_imp_min=float(-z[imp].min()), z_imp_cm=float(-np.sum(m[imp] * z[imp]) / m[imp].sum()),
                   KE=float(ke.sum()) / self.ke0, KE_t=float(ke[tgt].sum()) / self.ke0,
                   IE=(float(np.sum(m * snap["u"])) - self.ie0) / self.ke0,
                   pz=float(-np.sum(m * v[:, up])) / self.pz0,
                   axis_r=float(r[ax].mean() / dx), axis_r_max=float(r[ax].max() / dx),
                   axis_top=float(-z[ax].max()), P_max=float(snap["P"].max()),
                   profile=(cm["profile_r"].tolist(), cm["profile_depth"].tolist()))
        fm = crater_metrics_fraction(dict(x=x, m=snap["m"], rho=snap["rho"]), "axisymmetric" if g == "axisymmetric" else "3d",
                                     dx, 0.0, mirrors=((0, 0.0), (1, 0.0)) if g == "3d" else ())
        row.update(depth_f=float(fm["profile_depth"][0]), depth_f_max=float(fm["depth"]), D_f=float(fm["diameter"]),
                   V_f=float(fm["volume"]), profile_f=(fm["profile_r"].tolist(), fm["profile_depth"].tolist()))
        if g == "axisymmetric":
            row["depth_kt"] = float(cm["depth"])
        else:
            xh = x if g == "3d_full" else np.concatenate([x, x * np.array([-1.0, 1.0, 1.0])])
            row["depth_kt"] = float(oblique_crater(dict(x=xh), dx, 0.0, mirror=g == "3d")["depth"])
        row["regions"] = self.regions(snap, m, ke)
        self.rows.append(row)
        self.snap = snap
        return row

    def regions(self, snap, m, ke):
        """Internal-energy gain and kinetic energy / KE0 per band of initial radius (impactor; target bands)."""
        du = (snap["u"] - self.sim.arrays0["u"]) * m / self.ke0
        imp = self.body == 1
        out = {"impactor": (float(du[imp].sum()), float(ke[imp].sum() / self.ke0))}
        for lo, hi in REGIONS:
            sel = ~imp & (self.r0 >= lo * R_IMP) & (self.r0 < hi * R_IMP)
            out[f"target {lo:g}-{hi:g} R"] = (float(du[sel].sum()), float(ke[sel].sum() / self.ke0))
        return out

    def advance(self, t):
        t0 = time.time()
        self.sim.advance_to(t)
        self.wall += time.time() - t0
        return self.diag()

    def peak_axis(self, dx_bin=None):
        """(initial depth, largest peak pressure) of target particles with initial r < 2 dx, bins of dx."""
        dx = dx_bin or self.dx
        sel = (self.r0 < 2 * self.dx) & (self.body == 0)
        d, p = -self.z0[sel], self.snap["peak_pressure"][sel]
        k = np.floor(d / dx).astype(int)
        out = np.full(k.max() + 1, -np.inf)
        np.maximum.at(out, k, p)
        keep = np.isfinite(out)
        return (np.arange(len(out))[keep] + 0.5) * dx, out[keep]


REGIONS = ((0, 0.5), (0.5, 1), (1, 1.5), (1.5, 2), (2, 3), (3, 99))
COLS = (("t", "t [s]", 1, "{:.2f}"), ("depth_f", "depth_f [km]", 1e3, "{:.2f}"), ("D_f", "D_f [km]", 1e3, "{:.1f}"),
        ("V_f", "V_f [1e12 m3]", 1e12, "{:.2f}"), ("depth_kt", "depth_kt [km]", 1e3, "{:.2f}"), ("z_imp_min", "imp. lowest [km]", 1e3, "{:.2f}"), ("z_imp_cm", "imp. c.o.m. [km]", 1e3, "{:.2f}"),
        ("KE", "KE/KE0", 1, "{:.3f}"), ("KE_t", "KE_target/KE0", 1, "{:.3f}"), ("IE", "dIE/KE0", 1, "{:.3f}"),
        ("pz", "p_z/p0", 1, "{:.3f}"), ("axis_r", "axis r/dx", 1, "{:.2f}"), ("axis_top", "axis top [km]", 1e3, "{:.2f}"),
        ("P_max", "P_max [GPa]", 1e9, "{:.1f}"))


def table(run):
    L = [f"### {run.geometry}, {run.kind}, {run.resolution} particles per radius (dx = {run.dx / 1e3:.3g} km, "
         f"{run.sim.n} particles, impactor mass / sphere {run.m_imp / run.m_sphere:.4f}, {run.wall:.0f} s)", "",
         "| " + " | ".join(c[1] for c in COLS) + " |", "|" + "---:|" * len(COLS)]
    for row in run.rows:
        L.append("| " + " | ".join(c[3].format(row[c[0]] / c[2]) for c in COLS) + " |")
    return "\n".join(L)


def compare(runs, keys=("depth_f", "D_f", "V_f", "depth_kt", "KE_t", "IE", "z_imp_min", "axis_r")):
    """Side by side at common output times."""
    names = [f"{r.geometry[:4]} {r.resolution}{(' ' + r.tag) if getattr(r, 'tag', '') else ''}" for r in runs]
    cols = {k: c for k, *c in COLS}
    L = ["| t [s] | " + " | ".join(f"{cols[k][0]} {n}" for k in keys for n in names) + " |",
         "|---:|" + "---:|" * (len(keys) * len(runs))]
    for i in range(min(len(r.rows) for r in runs)):
        cells = [f"{runs[0].rows[i]['t']:.2f}"]
        for k in keys:
            for r in runs:
                cells.append(cols[k][2].format(r.rows[i][k] / cols[k][1]))
        L.append("| " + " | ".join(cells) + " |")
    return "\n".join(L)


def peak_table(runs, depths_R=(0.25, 0.5, 1, 1.5, 2, 3, 4)):
    names = [f"{r.geometry[:4]} {r.resolution}{(' ' + r.tag) if getattr(r, 'tag', '') else ''}" for r in runs]
    L = ["| depth / R | " + " | ".join(f"P_peak [GPa] {n}" for n in names) + " |", "|---:|" + "---:|" * len(runs)]
    prof = [r.peak_axis() for r in runs]
    for dR in depths_R:
        cells = [f"{dR:g}"]
        for d, p in prof:
            cells.append(f"{np.interp(dR * R_IMP, d, p) / 1e9:.2f}")
        L.append("| " + " | ".join(cells) + " |")
    return "\n".join(L)


def region_table(runs):
    """IE gain / KE0 and KE / KE0 per band of initial radius at every common output."""
    names = [f"{r.geometry[:4]} {r.resolution}" for r in runs]
    bands = list(runs[0].rows[0]["regions"])
    L = ["| t [s] | band | " + " | ".join(f"IE {n} | KE {n}" for n in names) + " |",
         "|---:|---|" + "---:|" * (2 * len(runs))]
    for i in range(min(len(r.rows) for r in runs)):
        for b in bands:
            cells = [f"{runs[0].rows[i]['t']:.2f}", b]
            for r in runs:
                ie, ke = r.rows[i]["regions"][b]
                cells += [f"{ie:.4f}", f"{ke:.4f}"]
            L.append("| " + " | ".join(cells) + " |")
    return "\n".join(L)


def _tests_on_path():
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))


def synthetic_table(dx=2.5e3, rc=30e3, d0=20e3, rt=75e3, dt=60e3):
    """Both crater rules on one paraboloid cavity cut out of an (r, z) lattice and a 3D half-space lattice,
    ordered and disordered (Gaussian jitter of 0.3 dx; tests/test_analysis.py _bowl_states): what each rule reads."""
    _tests_on_path()
    from test_analysis import _bowl_states
    L = [f"Paraboloid cavity: radius {rc / 1e3:g} km, depth {d0 / 1e3:g} km, volume {math.pi * d0 * rc ** 2 / 2:.3g} m^3, "
         f"dx = {dx / 1e3:g} km", "",
         "| jitter | rule | (r, z): D [km] | depth [km] | V [m^3] | 3D: D [km] | depth [km] | V [m^3] |",
         "|---:|---|---:|---:|---:|---:|---:|---:|"]
    for jit in (0.0, 0.3):
        p2, p3, _ = _bowl_states(jit, dx=dx, rc=rc, d0=d0, rt=rt, dt=dt)
        a, b = crater_metrics(p2, "axisymmetric", dx, 0.0, bins=central_bins(dx, rt)), oblique_crater(p3, dx, 0.0)
        fa = crater_metrics_fraction(p2, "axisymmetric", dx, 0.0)
        fb = crater_metrics_fraction(p3, "3d", dx, 0.0, mirrors=((1, 0.0),))
        for name, u, w in (("particle columns (kt_impact)", a, b), ("volume fraction", fa, fb)):
            L.append(f"| {jit:g} dx | {name} | {u['diameter'] / 1e3:.1f} | {u['depth'] / 1e3:.1f} | {u['volume']:.3g} | "
                     f"{w['diameter'] / 1e3:.1f} | {w['depth'] / 1e3:.1f} | {w['volume']:.3g} |")
    return "\n".join(L)


def viscosity_table(dx=0.05):
    """Heating rate of the artificial viscosity alone (P = 0, no strength) under a uniform compression of a
    cylinder lattice (R = H = 1), (r, z) against the 3D quarter cylinder at the same spacing; the interior mean
    of 0.3 < r < 0.6, z < 0.6 (tests/test_axisymmetric.py test_artificial_viscosity_heats_like_3d)."""
    _tests_on_path()
    from test_axisymmetric import _viscous_heating
    L = ["| compression | term | du/dt (r, z) | du/dt (r, z), viscosity_rz = 3d | du/dt 3D | (r, z) / 3D | 3d option / 3D |",
         "|---|---|---:|---:|---:|---:|---:|"]
    for field in ("axial", "radial"):
        for alpha, beta, name in ((1.0, 0.0, "alpha = 1 (linear)"), (0.0, 2.0, "beta = 2 (quadratic)")):
            a, b = _viscous_heating("axisymmetric", field, alpha, beta, dx), _viscous_heating("3d", field, alpha, beta, dx)
            c = _viscous_heating("axisymmetric", field, alpha, beta, dx, viscosity_rz="3d")
            L.append(f"| {field} | {name} | {a:.5g} | {c:.5g} | {b:.5g} | {a / b:.3f} | {c / b:.3f} |")
    return "\n".join(L)


def _physics(base, pairs):
    for kv in pairs:
        k, val = kv.split("=", 1)
        cur = getattr(base, k)
        base = replace(base, **{k: type(cur)(val) if cur is not None and not isinstance(cur, str) else val})
    return base


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="hydro", choices=("hydro", "strength", "gravity"))
    ap.add_argument("--resolution", type=int, nargs="+", default=[4])
    ap.add_argument("--geometries", nargs="+", default=["axisymmetric", "3d"], choices=("axisymmetric", "3d", "3d_full"))
    ap.add_argument("--t-end", type=float, default=12.0)
    ap.add_argument("--dt-out", type=float, default=1.0)
    ap.add_argument("--set", action="append", default=[], help="Physics option NAME=VALUE (all runs)")
    ap.add_argument("--axis-set", action="append", default=[], help="Physics option NAME=VALUE of the (r, z) runs only")
    ap.add_argument("--target", type=float, nargs=2, default=TARGET, metavar=("HALF_WIDTH", "DEPTH"),
                    help="target half-width (radius in (r, z)) and depth in impactor diameters (default 2.5 2)")
    ap.add_argument("--regions", action="store_true", help="also the energy per band of initial radius")
    ap.add_argument("--synthetic", action="store_true", help="only the crater rules on a synthetic cavity")
    ap.add_argument("--viscosity", action="store_true", help="only the viscous heating of a uniform compression")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    if a.synthetic or a.viscosity:
        print(synthetic_table() if a.synthetic else viscosity_table())
        return 0
    ph = _physics(ws.Physics(), a.set)
    runs = []
    for res in a.resolution:
        for g in a.geometries:
            run = Run(g, res, a.scene, _physics(ph, a.axis_set) if g == "axisymmetric" else ph, a.device,
                      tuple(a.target))
            run.tag = ""
            run.diag()
            t = 0.0
            while t < a.t_end - 1e-9:
                t = min(t + a.dt_out, a.t_end)
                run.advance(t)
            print(table(run), "\n", flush=True)
            runs.append(run)
    print(compare(runs), "\n")
    print(peak_table(runs))
    if a.regions:
        print("\n" + region_table(runs))
    if a.json:
        with open(a.json, "w") as f:
            json.dump([dict(geometry=r.geometry, resolution=r.resolution, scene=r.kind, rows=r.rows) for r in runs], f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
