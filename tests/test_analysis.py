"""Tests of warpsph.analysis on synthetic particle sets with known answers (numpy only, fast)."""
import csv
import json
import math
import os

import numpy as np
import pytest

from warpsph.analysis import (
    EJECTA_COLUMNS, ballistic_apex, crater_metrics, crater_profile, crater_time, dust_budget,
    ejecta_mass_faster_than, ejecta_table, excavated_mass, growth_stop_time, growth_stopped,
    impact_report, layer_thickness, physical_masses, pi_scaling, plane_to_ring_mass,
    read_ejecta_csv, thesis_excavated_mass, write_crater_profile_csv, write_ejecta_csv,
    write_report,
)

DX = 1.0e3          # 1 km spacing
R_CAV = 20.4e3      # cavity radius (off the lattice knife edges)
D_CAV = 10.0e3      # cavity depth


def _lattice2d(x_lo, x_hi, y_lo, y_hi, dx):
    xs = x_lo + (np.arange(int(round((x_hi - x_lo) / dx))) + 0.5) * dx
    ys = y_lo + (np.arange(int(round((y_hi - y_lo) / dx))) + 0.5) * dx
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return X.ravel(), Y.ravel()


def _parts2d(X, Y, body=0, rho=2700.0, dx=DX, axisym=False, vel=(0.0, 0.0)):
    n = X.size
    x = np.zeros((n, 3))
    x[:, 0], x[:, 1] = X, Y
    m = rho * dx * dx * (np.abs(X) if axisym else 1.0) * np.ones(n)
    v = np.tile(np.array([vel[0], vel[1], 0.0]), (n, 1))
    return dict(x=x, v=v, m=m, body=np.full(n, body, int))


def _concat(*ps):
    return {k: np.concatenate([p[k] for p in ps]) for k in ps[0]}


def _paraboloid_floor(r):
    return np.where(np.abs(r) < R_CAV, -D_CAV * (1 - (r / R_CAV) ** 2), 0.0)


def _target_with_cavity(geometry, full=False):
    x_lo = -60e3 if full else 0.0
    X, Y = _lattice2d(x_lo, 60e3, -40e3, 0.0, DX)
    keep = Y <= _paraboloid_floor(X)
    return _parts2d(X[keep], Y[keep], axisym=(geometry == "axisymmetric"))


def _curtain_and_debris(full=False):
    """An inclined ejecta curtain rising outward from near the rim, plus debris over the cavity:
    all separated from the ground by more than 2 dx and moving up/outward."""
    s = np.linspace(0, 1, 40)
    cx = R_CAV + 2e3 + 15e3 * s
    cy = 4e3 + 15e3 * s
    dbx, dby = np.meshgrid(np.arange(0.5, 15) * DX, [3e3, 6e3, 8e3], indexing="ij")
    X = np.concatenate([cx, dbx.ravel()])
    Y = np.concatenate([cy, dby.ravel()])
    if full:
        X, Y = np.concatenate([X, -X]), np.concatenate([Y, Y])
    p = _parts2d(X, Y, body=1)
    p["v"][:, 0] = 800.0 * np.sign(X)
    p["v"][:, 1] = 1500.0
    return p


@pytest.mark.parametrize("geometry,full", [("axisymmetric", False), ("plane", False), ("plane", True)])
def test_paraboloid_cavity(geometry, full):
    tgt = _target_with_cavity(geometry, full)
    parts = _concat(tgt, _curtain_and_debris(full))
    if geometry == "axisymmetric":
        parts["m"][parts["body"] == 1] = 1.0       # irrelevant for the profile
    r, depth = crater_profile(parts, geometry, DX)
    # undisturbed ground: depth 0 (cell-centred particles + dx/2 offset)
    far = r > 30e3
    assert np.allclose(depth[far], 0.0, atol=1e-6)
    # the profile follows the paraboloid within one dx (curtain/debris ignored)
    inside = r < R_CAV - DX
    assert np.all(np.abs(depth[inside] - (-_paraboloid_floor(r[inside]))) <= DX)
    cm = crater_metrics(parts, geometry, DX, density=2700.0)
    assert cm["closed"]
    assert abs(cm["diameter"] - 2 * R_CAV) <= DX, cm["diameter"]
    assert abs(cm["depth"] - D_CAV) <= DX, cm["depth"]
    v_rev = math.pi * D_CAV * R_CAV ** 2 / 2          # integral 2 pi r d0 (1 - r^2/R^2) dr
    assert abs(cm["volume_revolved"] / v_rev - 1) < 0.03, cm["volume_revolved"] / v_rev
    if geometry == "plane":
        v_plane = 4.0 / 3.0 * D_CAV * R_CAV           # full width, per unit depth
        assert abs(cm["volume"] / v_plane - 1) < 0.03, cm["volume"] / v_plane
    else:
        assert abs(cm["volume"] / v_rev - 1) < 0.03          # axisymmetric: the volume is the revolved one
    v_true = v_plane if geometry == "plane" else v_rev
    assert abs(cm["mass"] / (2700.0 * v_true) - 1) < 0.03      # rho x the analytic volume


def test_disordered_cavity():
    """Particle positions jittered by up to 0.2 dx (a disordered free surface): same tolerances."""
    rng = np.random.default_rng(3)
    for _ in range(3):
        parts = _concat(_target_with_cavity("axisymmetric"), _curtain_and_debris())
        parts["x"][:, :2] += rng.uniform(-0.2, 0.2, (len(parts["m"]), 2)) * DX
        parts["x"][:, 0] = np.abs(parts["x"][:, 0])
        cm = crater_metrics(parts, "axisymmetric", DX)
        assert abs(cm["diameter"] - 2 * R_CAV) <= DX, cm["diameter"]
        assert abs(cm["depth"] - D_CAV) <= DX, cm["depth"]
        assert abs(cm["volume"] / (math.pi * D_CAV * R_CAV ** 2 / 2) - 1) < 0.03


def test_curtain_is_ignored_but_would_fail_without_gap_rule():
    """With a gap threshold larger than the curtain offset the debris is (wrongly) counted:
    shows the profile test can fail."""
    parts = _concat(_target_with_cavity("plane"), _curtain_and_debris())
    r, d_ok = crater_profile(parts, "plane", DX)
    r, d_bad = crater_profile(parts, "plane", DX, gap=30e3)
    centre = r < 10e3
    assert np.all(d_ok[centre] > 5e3)
    assert np.all(d_bad[centre] < 0)          # debris top taken as the floor


def test_3d_cavity():
    dx = 1.0e3
    xs = (np.arange(-24, 24) + 0.5) * dx
    zs = (np.arange(-16, 0) + 0.5) * dx
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing="ij")
    X, Y, Z = X.ravel(), Y.ravel(), Z.ravel()
    R, d0 = 12e3, 6e3
    rh = np.hypot(X, Y)
    keep = Z <= np.where(rh < R, -d0 * (1 - (rh / R) ** 2), 0.0)
    n = keep.sum()
    parts = dict(x=np.stack([X[keep], Y[keep], Z[keep]], 1), v=np.zeros((n, 3)),
                 m=np.full(n, 2700.0 * dx ** 3), body=np.zeros(n, int))
    cm = crater_metrics(parts, "3d", dx)
    assert abs(cm["diameter"] - 2 * R) <= dx
    assert abs(cm["depth"] - d0) <= dx
    assert abs(cm["volume"] / (math.pi * d0 * R ** 2 / 2) - 1) < 0.05


def test_no_crater_and_open_crater():
    X, Y = _lattice2d(0, 30e3, -10e3, 0, DX)
    flat = _parts2d(X, Y)
    cm = crater_metrics(flat, "plane", DX)
    assert cm["diameter"] == 0.0 and cm["volume"] == 0.0 and cm["depth"] == 0.0
    # a cavity wider than the target never closes: diameter NaN, closed False
    keep = Y <= -5e3
    cm = crater_metrics(_parts2d(X[keep], Y[keep]), "plane", DX)
    assert not cm["closed"] and math.isnan(cm["diameter"])
    assert abs(cm["depth"] - 5e3) < 1e-6


def test_crater_time_and_growth_stopped():
    t = np.arange(0, 200, 10.0)
    D = 75e3 * (1 - np.exp(-t / 20.0))
    V = np.concatenate([np.linspace(0, 4e13, 8), np.linspace(3.9e13, 3.0e13, 12)])
    assert crater_time(t, V) == 70.0
    assert not growth_stopped(t[:4], D[:4], window=30.0)
    # the diameter changes by < 1 % over the last 30 s (3 intervals) only late in the history
    assert growth_stopped(t, D, window=30.0, rel_tol=0.01)
    ts = growth_stop_time(t, D, window=30.0, rel_tol=0.01)
    k = np.flatnonzero(t == ts)[0]
    w = D[k - 3:k + 1]
    assert w.max() - w.min() <= 0.01 * w[-1]
    w = D[k - 4:k]
    assert w.max() - w.min() > 0.01 * w[-1]
    # volume past its maximum also stops it
    growing = np.linspace(1e3, 5e4, t.size)
    assert growth_stopped(t, growing, window=30.0, volumes=V)
    assert not growth_stopped(t, growing, window=30.0, volumes=np.linspace(0, 1, t.size))
    # one-dx absolute tolerance
    assert growth_stopped(t[:5], [10e3, 10.4e3, 10.8e3, 10.9e3, 11e3], window=30.0, abs_tol=1e3)


def test_growth_stop_does_not_depend_on_the_output_interval():
    """The plateau is a time window: D(t) = D_inf (1 - exp(-t / tau)) has changed by less than 1 % of D over a
    window w from t*(w) = tau ln((exp(w / tau) - 1 + 0.01) / 0.01) on (the analytic stop).  The window of outputs
    spans w_eff = max(w, 3 intervals) to w_eff + one interval (plateau_start), so the history sampled at any interval
    must stop between t*(w_eff) and t*(w_eff + interval) + interval: the same lower bound for every interval up to w / 3.
    (Counted in outputs, as before, 3 outputs stopped at 28.5 / 36 / 51 / 66 s at intervals of 0.5 / 1 / 3 / 6 s;
    here t*(9 s) = 49.9 s.)"""
    tau, w, d_inf = 10.0, 9.0, 80e3

    def t_star(win):
        return tau * np.log((np.exp(win / tau) - 1 + 0.01) / 0.01)

    for every in (0.5, 1.0, 3.0, 6.0):
        t = np.arange(0.0, 200.0, every)
        ts = growth_stop_time(t, d_inf * (1 - np.exp(-t / tau)), window=w, rel_tol=0.01)
        w_eff = max(w, 3 * every)
        assert t_star(w_eff) <= ts <= t_star(w_eff + every) + every + 1e-9, (every, ts, t_star(w_eff))


def test_ballistic_apex():
    apex = ballistic_apex(1000.0, 3000.0, 9.81)
    assert apex == pytest.approx(459715.5963, rel=1e-9)          # 1000 m + (3 km/s)^2 / (2 x 9.81), by hand
    assert ballistic_apex(1000.0, -50.0, 9.81) == pytest.approx(1000.0)
    assert np.isinf(ballistic_apex(1000.0, 10.0, 0.0))
    assert ballistic_apex(1000.0, -10.0, 0.0) == 1000.0
    assert np.isinf(ballistic_apex(0.0, 12e3, 9.81, speed=12e3, escape_speed=11.19e3))
    # in the table, from an axisymmetric particle set (ring mass 2 pi m)
    parts = dict(x=np.array([[5e3, 1000.0, 0.0]]), v=np.array([[2000.0, 3000.0, 0.0]]),
                 m=np.array([7.0]), body=np.array([0]))
    x0 = np.array([[5e3, -2e3, 0.0]])
    t = ejecta_table(parts, x0, "axisymmetric", 9.81, 0.0)
    assert len(t) == 1
    assert t["apex_altitude"][0] == pytest.approx(459715.5963, rel=1e-9)
    assert t["mass"][0] == pytest.approx(43.982297, rel=1e-7)     # 2 pi x 7 kg/rad
    assert t["angle_deg"][0] == pytest.approx(56.309932, rel=1e-7)  # atan(3/2)
    assert t["speed"][0] == pytest.approx(3605.551275, rel=1e-9)    # sqrt(13) km/s
    assert t["z_init"][0] == -2e3


def test_ejecta_csv_roundtrip(tmp_path):
    rng = np.random.default_rng(1)
    n = 50
    x = np.zeros((n, 3))
    x[:, 0] = rng.uniform(-30e3, 30e3, n)
    x[:, 1] = rng.uniform(-5e3, 20e3, n)
    v = np.zeros((n, 3))
    v[:, 0] = rng.normal(0, 500, n)
    v[:, 1] = rng.normal(500, 800, n)
    x0 = x.copy()
    x0[:, 1] = -1.0
    parts = dict(x=x, v=v, m=np.full(n, 3.0), body=np.zeros(n, int))
    t = ejecta_table(parts, x0, "plane", 9.81, half_model=False)
    p = tmp_path / "ejecta.csv"
    write_ejecta_csv(p, t)
    with open(p) as f:
        header = next(csv.reader(f))
    assert header == list(EJECTA_COLUMNS)
    back = read_ejecta_csv(p)
    for c in EJECTA_COLUMNS:
        assert np.array_equal(back[c], t[c])
    # plane: outward velocity uses the side of the axis
    i = np.flatnonzero(x[:, 0] < 0)
    row = {int(q): j for j, q in enumerate(t["particle"])}
    for k in i:
        if k in row:
            assert t["vx"][row[k]] == pytest.approx(-v[k, 0])
            assert t["x0"][row[k]] == pytest.approx(-x[k, 0])
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp")]


def test_dust_budget_numbers():
    # the thesis: 3e14 kg of fine dust at rho 2950 -> a 0.2 mm global layer
    assert layer_thickness(3e14, 2950.0) == pytest.approx(0.2e-3, rel=0.01)
    table = dict(mass=np.array([1e17, 2e17, 5e16, 4e16, 3e16]),
                 apex_altitude=np.array([10e3, 20e3, 49.9e3, 60e3, np.inf]))
    b = dust_budget(table, fine_fraction=1e-3, density=2950.0)
    assert b["mass_band"] == pytest.approx(2.5e17)
    assert b["mass_above"] == pytest.approx(7e16)
    assert b["mass_escaping"] == pytest.approx(3e16)
    assert b["mass_stratosphere"] == pytest.approx(3.2e17)
    assert b["fine_dust_mass"] == pytest.approx(3.2e14)
    assert b["layer_thickness"] == pytest.approx(2.12668e-4, rel=1e-5)   # 3.2e14 kg over 4 pi (6371 km)^2 x 2950
    b2 = dust_budget(table, include_above=False)
    assert b2["mass_stratosphere"] == pytest.approx(2.5e17)
    # the thesis' figures: 3e17 kg reaching the stratosphere, 0.1 % fine -> 3e14 kg, ~0.2 mm
    b3 = dust_budget(dict(mass=np.array([3e17]), apex_altitude=np.array([30e3])), 1e-3, 2950.0)
    assert b3["fine_dust_mass"] == pytest.approx(3e14)
    assert b3["layer_thickness"] * 1e3 == pytest.approx(0.2, rel=0.01)


def test_pi_scaling_brief_numbers():
    s = pi_scaling(30e3, 5e3, 2700.0, 2700.0, 9.81)
    assert s["pi2"] == pytest.approx(0.01895, rel=1e-3)
    assert s["transient_diameter"] == pytest.approx(92.6e3, rel=0.005)
    assert s["transient_volume"] == pytest.approx(3.7e13, rel=0.02)
    # by hand: m = 2700 pi/6 (30 km)^3, pi2 = 1.61 g L / U^2 = 0.018953, D = 1.6 (m/rho)^(1/3) pi2^-0.22 = 92.573 km,
    # V = 0.2 pi2^-0.65 m / rho = 3.7231e13 m^3, depth D / 2 sqrt 2 = 32.730 km
    assert s["transient_diameter"] == pytest.approx(92573.2, rel=1e-5)
    assert s["transient_volume"] == pytest.approx(3.72308e13, rel=1e-5)
    assert s["transient_mass"] == pytest.approx(1.005233e17, rel=1e-5)
    assert s["transient_depth"] == pytest.approx(32729.6, rel=1e-5)
    assert s["transient_depth"] == pytest.approx(33e3, rel=0.02)
    assert s["formation_time"] == pytest.approx(54.0, rel=0.02)
    assert s["collins_diameter"] == pytest.approx(s["transient_diameter"], rel=0.005)
    assert 165e3 < s["final_diameter"] < 190e3
    # the same density at 2950 (thesis basalt) gives the BRIEF's 1.1e17 kg
    s2 = pi_scaling(30e3, 5e3, 2950.0, 2950.0, 9.81)
    assert s2["transient_mass"] == pytest.approx(1.1e17, rel=0.02)
    assert s2["transient_mass"] == pytest.approx(1.098310e17, rel=1e-5)         # by hand, as above
    with pytest.raises(ValueError):
        pi_scaling(30e3, 5e3, 2700.0, 2700.0, 0.0)


def test_housen_holsapple_ejecta():
    m, U = 1e16, 5e3
    # (3 k / 4 pi) C1^(3 mu) with k = 0.3, C1 = 1.5, mu = 0.55: 0.0716197 x 1.95233 = 0.139824 (by hand)
    assert ejecta_mass_faster_than(U, m, U) == pytest.approx(m * 0.1398245, rel=1e-6)
    v = np.array([100.0, 1000.0])
    M = ejecta_mass_faster_than(v, m, U)
    assert M[0] / M[1] == pytest.approx(10 ** 1.65)
    assert ejecta_mass_faster_than(1.0, m, U, max_mass=5e16) == 5e16


def test_ring_mass_conversion():
    rho, W, H = 2950.0, 20e3, 10e3
    X, Y = _lattice2d(0, W, -H, 0, DX)
    m = np.full(X.size, rho * DX * DX)          # kg per unit depth
    ring = plane_to_ring_mass(X, m, DX, half_model=True)
    assert ring.sum() == pytest.approx(rho * math.pi * W ** 2 * H, rel=1e-12)
    assert ring[0] == pytest.approx(2 * math.pi * X[0] * m[0])
    # full model (both sides): the same total
    Xf, Yf = _lattice2d(-W, W, -H, 0, DX)
    mf = np.full(Xf.size, rho * DX * DX)
    assert plane_to_ring_mass(Xf, mf, DX, half_model=False).sum() == pytest.approx(
        rho * math.pi * W ** 2 * H, rel=1e-12)
    # a full model with a particle column on the axis (odd width): exact revolved cells
    Xo, Yo = _lattice2d(-W - DX / 2, W + DX / 2, -H, 0, DX)
    mo = np.full(Xo.size, rho * DX * DX)
    assert plane_to_ring_mass(Xo, mo, DX, half_model=False).sum() == pytest.approx(
        rho * math.pi * (W + DX / 2) ** 2 * H, rel=1e-12)
    # physical_masses: plane with plane_ring, axisymmetric 2 pi, half-model doubling
    parts = dict(x=np.stack([X, Y, 0 * X], 1), m=m)
    assert physical_masses(parts, "plane", half_model=True).sum() == pytest.approx(2 * m.sum())
    assert physical_masses(parts, "plane", half_model=True, plane_ring=True, dx=DX).sum() == \
        pytest.approx(ring.sum())
    ax = dict(x=parts["x"], m=rho * DX * DX * X)
    assert physical_masses(ax, "axisymmetric").sum() == pytest.approx(rho * math.pi * W ** 2 * H)


def _hand_set():
    # 0: target, above, moving up              -> both rules
    # 1: target, above, moving outward & down  -> both
    # 2: target, above, falling inward         -> thesis only
    # 3: target, below surface, moving up      -> neither
    # 4: impactor material above, moving up    -> neither (not target)
    # 5: target on the -x side, above, moving to -x (outward) -> both
    x = np.array([[1e3, 2e3, 0], [5e3, 1e3, 0], [3e3, 1e3, 0], [2e3, -1e3, 0], [1e3, 4e3, 0],
                  [-4e3, 3e3, 0]], float)
    v = np.array([[0, 100, 0], [200, -50, 0], [-100, -10, 0], [0, 500, 0], [0, 900, 0],
                  [-300, -1, 0]], float)
    m = np.array([1.0, 2.0, 4.0, 8.0, 16.0, 32.0])
    body = np.array([1, 1, 1, 1, 0, 1])
    x0 = np.array([[1e3, -1e3, 0], [5e3, -1e3, 0], [3e3, -1e3, 0], [2e3, -2e3, 0], [1e3, 5e3, 0],
                   [-4e3, -1e3, 0]], float)
    return dict(x=x, v=v, m=m, body=body), x0


def test_excavated_mass_rules():
    parts, x0 = _hand_set()
    # target selected by initial position (x0 below the surface)
    assert excavated_mass(parts, "plane", 0.0, x0=x0) == pytest.approx(1 + 2 + 32)
    assert thesis_excavated_mass(parts, "plane", 0.0, x0=x0) == pytest.approx(1 + 2 + 4 + 32)
    # ... or by body id; the same answer
    assert excavated_mass(parts, "plane", 0.0, target_bodies=[1]) == pytest.approx(35)
    # no selection: all particles (the impactor's 16 joins)
    assert excavated_mass(parts, "plane", 0.0) == pytest.approx(51)
    # half model doubles plane masses; axisymmetric multiplies by 2 pi
    assert excavated_mass(parts, "plane", 0.0, x0=x0, half_model=True) == pytest.approx(70)
    assert thesis_excavated_mass(parts, "axisymmetric", 0.0, target_bodies=[1]) == \
        pytest.approx(2 * math.pi * (1 + 2 + 4 + 32))
    # a raised surface level changes the set: only particles above 2.5 km count
    assert thesis_excavated_mass(parts, "plane", 2.5e3, target_bodies=[1]) == pytest.approx(32)
    _, mask = excavated_mass(parts, "plane", 0.0, x0=x0, return_mask=True)
    assert mask.tolist() == [True, True, False, False, False, True]
    t = ejecta_table(parts, x0, "plane", 9.81, 0.0)
    assert sorted(t["particle"].tolist()) == [0, 1, 5]
    t = ejecta_table(parts, x0, "plane", 9.81, 0.0, rule="thesis")
    assert sorted(t["particle"].tolist()) == [0, 1, 2, 5]


def test_impact_report_files(tmp_path):
    tgt = _target_with_cavity("axisymmetric")
    tgt["x0"] = tgt["x"].copy()
    cur = _curtain_and_debris()
    cur["m"] = 2700.0 * DX * DX * cur["x"][:, 0]
    cur["x0"] = cur["x"].copy()
    cur["x0"][:, 1] = -cur["x0"][:, 1]               # they came from below the surface
    parts = _concat(tgt, cur)
    hist = dict(times=[80, 90, 100, 110], volumes=[1e12, 2e12, 2.1e12, 2.0e12],
                diameters=[39.5e3, 40e3, 40e3, 40e3])
    rep = impact_report(parts, "axisymmetric", DX, 30e3, 5e3, 2950.0, 2950.0, g=9.81,
                        time=110.0, history=hist)
    assert abs(rep["crater"]["diameter"] - 2 * R_CAV) <= DX
    assert rep["history"]["crater_time"] == 100
    assert rep["history"]["growth_stopped"]
    # the cavity is 2 R_CAV = 40.8 km wide (+- dx) against the 92.573 km of pi-scaling (hand value above)
    assert abs(rep["ratios"]["diameter"] - 2 * R_CAV / 92573.2) <= DX / 92573.2
    ring = 2 * math.pi * cur["m"]
    assert rep["excavated"]["thesis_rule"] == pytest.approx(ring.sum())
    assert rep["excavated"]["moving_rule"] == pytest.approx(ring.sum())
    # curtain particles: apex = y + 1500^2 / (2 g) -> all above 15 km? y from 4 to 19 km, +114.7 km
    assert rep["dust"]["mass_above"] == pytest.approx(ring.sum())
    paths = write_report(tmp_path / "out", rep)
    with open(paths["json"]) as f:
        data = json.load(f)
    assert data["thesis"]["excavated_mass"] == 9e17
    assert data["crater"]["diameter"] == pytest.approx(rep["crater"]["diameter"])
    md = open(paths["md"]).read()
    for s in ("Thesis (2000)", "9e+17", "75", "84", "3e+14", "0.2", "Pi-scaling"):
        assert s in md
    with open(paths["profile_csv"]) as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["r", "depth"]
    assert len(rows) - 1 == len(rep["profile"]["r"])
    p = tmp_path / "prof.csv"
    write_crater_profile_csv(p, [1.0, 2.0], [3.0, float("nan")])
    assert open(p).read().splitlines() == ["r,depth", "1.0,3.0", "2.0,nan"]
    assert not [f for f in os.listdir(tmp_path / "out") if f.endswith(".tmp")]


def test_plane_report_ring_units():
    parts = _concat(_target_with_cavity("plane"), _curtain_and_debris())
    parts["x0"] = parts["x"].copy()
    parts["x0"][parts["body"] == 1, 1] *= -1
    rep = impact_report(parts, "plane", DX, 30e3, 5e3, 2950.0, 2950.0, half_model=True)
    assert rep["run"]["mass_units"] == "kg"
    cur = parts["body"] == 1
    # ring masses by hand: a column at x (cell [x - dx/2, x + dx/2]) revolved about the axis: 2 pi x m per depth
    expect = float(np.sum(2 * math.pi * np.abs(parts["x"][cur, 0]) * parts["m"][cur]))
    assert rep["excavated"]["thesis_rule"] == pytest.approx(expect, rel=1e-12)
    # the 3D-equivalent volume of the plane cavity is the paraboloid revolved: pi D R^2 / 2
    assert abs(rep["crater"]["volume_3d_equivalent"] / (math.pi * D_CAV * R_CAV ** 2 / 2) - 1) < 0.03
    rep2 = impact_report(parts, "plane", DX, 30e3, 5e3, 2950.0, 2950.0, half_model=True,
                         plane_ring=False)
    assert rep2["run"]["mass_units"] == "kg/m"
    assert rep2["excavated"]["thesis_rule"] == pytest.approx(2 * parts["m"][cur].sum())
    assert math.isnan(rep2["dust"]["layer_thickness"])


# ---- one crater rule for (r, z) and 3D (issue 10, docs/axisymmetric.md section 8) --------------------------------
def _bowl_states(jitter, dx=3e3, rc=24e3, d0=15e3, rt=54e3, dt=36e3, seed=0):
    """The same paraboloid cavity (radius rc, depth d0) cut out of a cell-centred (r, z) lattice and out of a 3D
    half-space lattice (y >= 0, mirror y = 0), every particle moved by `jitter` dx (Gaussian) as in a disordered
    run; returns the two particle sets (x, m, rho, body)."""
    rng = np.random.default_rng(seed)

    def lat(lo, hi):
        return lo + (np.arange(int(round((hi - lo) / dx))) + 0.5) * dx

    def below(r, z):
        return z + 0.5 * dx <= -np.where(r < rc, d0 * (1 - (r / rc) ** 2), 0.0) + 1e-9

    R, Z = (a.ravel() for a in np.meshgrid(lat(0, rt), lat(-dt, 0), indexing="ij"))
    k = below(R, Z)
    x2 = np.stack([R[k], Z[k], 0 * R[k]], 1)
    x2[:, :2] += jitter * dx * rng.standard_normal((k.sum(), 2))
    x2[:, 0] = np.abs(x2[:, 0])
    X, Y, Z3 = (a.ravel() for a in np.meshgrid(lat(-rt, rt), lat(0, rt), lat(-dt, 0), indexing="ij"))
    k3 = below(np.hypot(X, Y), Z3)
    x3 = np.stack([X[k3], Y[k3], Z3[k3]], 1) + jitter * dx * rng.standard_normal((k3.sum(), 3))
    x3[:, 1] = np.abs(x3[:, 1])
    rz = dict(x=x2, m=2700.0 * dx ** 2 * x2[:, 0], rho=np.full(len(x2), 2700.0), body=np.zeros(len(x2), int))
    d3 = dict(x=x3, m=np.full(len(x3), 2700.0 * dx ** 3), rho=np.full(len(x3), 2700.0), body=np.zeros(len(x3), int))
    return rz, d3, dict(dx=dx, rc=rc, d0=d0, volume=math.pi * d0 * rc ** 2 / 2)


def test_fraction_rule_measures_rz_and_3d_alike():
    """The volume-fraction floor (crater_metrics_fraction) of one paraboloid cavity on an (r, z) lattice and on a
    3D half-space lattice: ordered, depth within dx/4 of the cavity's and volumes within 3 % of each other; with a
    0.3 dx disorder, depth within dx/2 and each volume within 2 x 0.3 dx / depth of its ordered value (reference:
    the same cavity, ordered; the bound is the volume change of a paraboloid whose whole floor moved by the
    jitter's standard deviation, dV / V = 2 delta / d0: a disorder of zero mean must not do worse)."""
    from warpsph.analysis import crater_metrics_fraction
    out = {}
    for jitter in (0.0, 0.3):
        rz, d3, ref = _bowl_states(jitter)
        out[jitter] = (crater_metrics_fraction(rz, "axisymmetric", ref["dx"], 0.0),
                       crater_metrics_fraction(d3, "3d", ref["dx"], 0.0, mirrors=((1, 0.0),)))
    dx, d0 = ref["dx"], ref["d0"]
    a, b = out[0.0]
    assert abs(a["depth"] - d0) < 0.25 * dx and abs(b["depth"] - d0) < 0.25 * dx
    assert abs(b["volume"] / a["volume"] - 1) < 0.03
    assert abs(b["diameter"] - a["diameter"]) < 0.5 * dx
    for ordered, disordered in zip(out[0.0], out[0.3]):
        assert abs(disordered["depth"] - d0) < 0.5 * dx
        assert abs(disordered["volume"] / ordered["volume"] - 1) < 2 * 0.3 * dx / d0


@pytest.mark.xfail(strict=True, reason="the 3D rule of kt_impact (oblique_crater: dx x dx particle columns, the "
                   "largest 3 x 3 mean) reads a disordered cavity deep: 18.1 km for 15 km at 0.3 dx (dx = 3 km; "
                   "docs/axisymmetric.md section 8); the (r, z) rule 15.2 km")
def test_particle_column_rules_agree_on_a_disordered_cavity():
    """The particle-column rules of kt_impact (crater_metrics in (r, z), oblique_crater in 3D) on the same
    disordered cavity: depth within dx/2 of the cavity's (as the fraction rule does above)."""
    from warpsph.analysis.oblique import oblique_crater
    rz, d3, ref = _bowl_states(0.3)
    bins = np.concatenate([[0.0], np.arange(2, 20) * ref["dx"]])
    a = crater_metrics(rz, "axisymmetric", ref["dx"], 0.0, bins=bins)
    b = oblique_crater(d3, ref["dx"], 0.0)
    assert abs(a["depth"] - ref["d0"]) < 0.5 * ref["dx"]
    assert abs(b["depth"] - ref["d0"]) < 0.5 * ref["dx"]


def test_volume_drop_stop_does_not_depend_on_the_output_interval():
    """A cavity volume V(t) = (t / tau)^2 exp(-t / tau) peaks at 2 tau and falls below 0.99 of the sampled maximum at
    t_d (root of the analytic V).  The drop must last the drop window dw: sampled at any interval the history
    stops in (t_d + dw - interval, t_d + dw + interval] (the output before the window then lies before t_d, the
    ones in it after).  (Counted in outputs, as before, one output below 0.99 V_max was enough: at 0.5 / 1 / 2 s
    that stopped at the first output after t_d = 33.1 s, 33.5 / 34 / 34 s.)"""
    tau, dw = 15.0, 3.0

    def vol(t):
        return (t / tau) ** 2 * np.exp(-t / tau)

    for every in (0.5, 1.0, 2.0, 3.0):
        t = np.arange(0.0, 200.0, every)
        V = vol(t)
        lo, hi = 2 * tau, 10 * tau                      # bisection for t_d on the falling side
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if vol(mid) > 0.99 * V.max() else (lo, mid)
        t_d = 0.5 * (lo + hi)
        growing = np.linspace(1e3, 9e4, t.size)          # no diameter plateau: the volume rule alone
        ts = growth_stop_time(t, growing, window=1e6, rel_tol=0.01, volumes=V, drop_window=dw)
        assert t_d + dw - every < ts <= t_d + dw + every + 1e-9, (every, ts, t_d)
