"""Issue 16: the oblique K/T impact in 3D (kt_impact --set geometry=3d --set angle=...).

References:
- the crater rule on a synthetic bowl of known shape (analytic geometry: an elliptic paraboloid of semi-axes
  a, b and depth d, volume pi a b d / 2); the rim rule of warpsph.analysis.crater places a rim to dx/2;
- momentum: the pair forces are antisymmetric (gather form) and the mirror plane y = 0 and the bottom wall
  exert no force along x, so the x momentum of the whole model is conserved to round-off (fp64) until a
  wave reaches the walls x = +-Rt;
- vertical 3D vs axisymmetric and the angle law (sin theta)^(1/3) at 45 and 60 deg: at the issue's resolution 16
  in the CUDA suite, tests/test_gpu_validation.py (at the CPU's resolutions they fail for resolution alone);
- Collins et al. 2020 (Nat. Commun. 11, 1480): 17 km impactor at 12 km/s, 60 deg, from the north-east.
"""
import math
import os

import numpy as np
import pytest

from warpsph import cases
from warpsph.analysis import ballistics as bl
from warpsph.analysis.oblique import (azimuth_table, forbidden_zone, mass_faster_by_sector, oblique_crater)
from warpsph.cases.__main__ import main
from warpsph.io import read_frame

KT = cases.get("kt_impact")


def _bowl(a, b, d, xc, dx, mirror=True):
    """A lattice half-space (y >= 0) z <= 0 with an elliptic-paraboloid cavity about (xc, 0)."""
    g = (np.arange(-40, 40) + 0.5) * dx
    gy = (np.arange(0, 40) + 0.5) * dx if mirror else g
    gz = -(np.arange(0, 30) + 0.5) * dx
    X, Y, Z = np.meshgrid(g, gy, gz, indexing="ij")
    floor = -d * np.clip(1 - ((X - xc) / a) ** 2 - (Y / b) ** 2, 0, None)
    keep = Z <= floor                      # the lattice surface within dx/2 of the floor
    x = np.stack([X[keep], Y[keep], Z[keep]], 1)
    return dict(x=x, body=np.zeros(len(x), int))


def test_oblique_crater_on_a_known_bowl():
    dx = 1.0
    a, b, d, xc = 14.0, 11.0, 12.0, 3.0
    ob = oblique_crater(_bowl(a, b, d, xc, dx), dx)
    assert ob["closed"]
    assert ob["diameter_along"] == pytest.approx(2 * a, abs=dx)
    assert ob["diameter_across"] == pytest.approx(2 * b, abs=dx)
    assert ob["centre_x"] == pytest.approx(xc, abs=dx / 2)
    assert ob["diameter"] == pytest.approx(2 * math.sqrt(a * b), abs=dx)
    assert ob["depth"] == pytest.approx(d, abs=dx)
    assert ob["x_deepest"] == pytest.approx(xc, abs=1.5 * dx)
    # volume: the cells' floors are lattice steps of dx (+- dx/2 on the depth over the bowl's area)
    vol = math.pi * a * b * d / 2
    assert ob["volume"] == pytest.approx(vol, abs=0.5 * dx * math.pi * a * b)


def test_oblique_crater_round_bowl_is_round():
    ob = oblique_crater(_bowl(12.0, 12.0, 10.0, 0.0, 1.0), 1.0)
    assert ob["diameter_along"] / ob["diameter_across"] == pytest.approx(1.0, abs=0.03)


def _records(phi_deg, speed, mass, r=10.0):
    phi = np.radians(np.asarray(phi_deg, float))
    n = phi.size
    return dict(r=np.full(n, r), azimuth=phi, speed=np.asarray(speed, float), mass=np.asarray(mass, float),
                angle_deg=np.full(n, 45.0))


def test_azimuth_table_hand_values_and_forbidden_zone():
    rec = _records([5, 10, 100, 100, 140], [1.0, 3.0, 2.0, 4.0, 5.0], [1.0, 1.0, 2.0, 2.0, 1.0])
    tab = azimuth_table(rec, n_bins=6)                  # 30 deg bins
    np.testing.assert_array_equal(tab["records"], [2, 0, 0, 2, 1, 0])
    assert tab["mass_kg"].sum() == pytest.approx(7.0)
    assert tab["mean_speed_m_s"][0] == pytest.approx(2.0) and tab["mean_speed_m_s"][3] == pytest.approx(3.0)
    assert tab["mass_per_rad_kg"][0] == pytest.approx(2.0 / (2 * math.radians(30)))
    fz = forbidden_zone(tab)
    assert fz["present"] and fz["from_deg"] == 150.0 and fz["width_deg"] == 60.0
    assert not forbidden_zone(azimuth_table(_records([10, 170], [1, 1], [1, 1]), n_bins=6))["present"]
    # about a shifted centre: a record at (10, 0) seen from x = 20 lies uprange
    t2 = azimuth_table(_records([0], [1], [1]), centre_x=20.0, n_bins=6)
    assert t2["records"][-1] == 1


def test_mass_faster_by_sector_hand_values():
    rec = _records([10, 20, 90, 170], [1.0, 3.0, 2.0, 5.0], [1.0, 2.0, 4.0, 8.0])
    m = mass_faster_by_sector(rec, v_grid=np.array([0.5, 1.0, 2.5, 10.0]))
    np.testing.assert_allclose(m["downrange"], [3.0, 2.0, 2.0, 0.0])
    np.testing.assert_allclose(m["across"], [4.0, 4.0, 0.0, 0.0])
    np.testing.assert_allclose(m["uprange"], [8.0, 8.0, 8.0, 0.0])


def test_deposit_by_sector_conserves_mass_and_mirror():
    rng = np.random.default_rng(1)
    rg = rng.uniform(2e5, 3e6, 500)
    az = rng.uniform(0, math.pi, 500)
    m = rng.uniform(1e10, 2e10, 500)
    dep = bl.deposit_by_sector(rg, az, m, n_sectors=8)
    area = bl.ring_areas(dep["edges_m"]) / 8
    landed = (dep["thickness_m"] * area * bl.DEPOSIT_BULK_DENSITY).sum()
    assert landed == pytest.approx(m.sum(), rel=1e-9)
    np.testing.assert_allclose(dep["thickness_m"][1], dep["thickness_m"][7], rtol=1e-12)    # +-45 deg
    np.testing.assert_allclose(dep["thickness_m"][3], dep["thickness_m"][5], rtol=1e-12)


def test_global_map_from_sectors_rotated_by_the_trajectory():
    d = np.geomspace(1e5, 5e6, 20)
    T = np.zeros((8, d.size))
    T[0] = 1e16 / d ** 3                                   # only downrange
    prof = dict(sector_edges_rad=-math.pi / 8 + math.pi / 4 * np.arange(9), distance_m=d, thickness_m=T)
    g = bl.global_thickness_map(None, None, nlat=91, nlon=181, azimuth_profiles=prof, downrange_bearing=225.0)
    LON, LAT = np.meshgrid(g["lon"], g["lat"])
    brg = bl.initial_bearing(*bl.CHICXULUB, LAT, LON)
    ring = (g["distance"] > 5e5) & (g["distance"] < 4e6)
    sw = ring & (np.abs(((brg - 225.0 + 180) % 360) - 180) < 15)
    ne = ring & (np.abs(((brg - 45.0 + 180) % 360) - 180) < 60)
    assert sw.any() and np.all(g["thickness"][sw] > 0) and np.all(g["thickness"][ne] == 0)
    # all sectors equal: the radial map
    prof["thickness_m"] = np.tile(1e16 / d ** 3, (8, 1))
    g2 = bl.global_thickness_map(None, None, nlat=31, nlon=61, azimuth_profiles=prof, downrange_bearing=10.0)
    np.testing.assert_allclose(g2["thickness"], bl.global_thickness_map(d, 1e16 / d ** 3, nlat=31, nlon=61)["thickness"],
                               rtol=1e-12)


def test_3d_scene_half_space_and_impactor_at_first_contact():
    v = KT.values(geometry="3d", angle=45.0, resolution=3)
    s = KT.scene(geometry="3d", angle=45.0, resolution=3, relax_time=0.0)
    p = s.particles()
    dx = s.dx
    imp = p["body"] == 1
    R = v["impactor_diameter"] / 2
    assert np.all(p["x"][:, 1] > 0)                                            # the half y > 0 only
    full = ((np.arange(-3, 3) + 0.5) * dx)
    X = np.stack(np.meshgrid(full, full, full, indexing="ij"), -1).reshape(-1, 3)
    assert imp.sum() * 2 == (np.linalg.norm(X, axis=1) < R).sum()
    assert p["x"][imp, 2].min() - dx / 2 == pytest.approx(0.0, abs=1e-6)        # touching the surface
    assert p["x"][~imp, 2].max() + dx / 2 == pytest.approx(0.0, abs=1e-6)
    U = v["velocity"]
    np.testing.assert_allclose(p["v"][imp][0], [U * math.cos(math.radians(45)), 0, -U * math.sin(math.radians(45))])
    assert s.physics.gravity == (0.0, 0.0, -9.81)
    assert len(s.mirrors()) == 5 and s.mirrors()[0][:2] == (1, 0.0)
    assert v["resolution"] == 3 and KT.values(geometry="3d")["resolution"] == 4


def test_preset_collins2020():
    v = KT.values(preset="collins2020")
    assert (v["impactor_diameter"], v["velocity"], v["angle"], v["geometry"], v["approach_azimuth"]) == \
        (17e3, 12e3, 60.0, "3d", 45.0)
    assert (v["target_radius"], v["target_depth"], v["resolution"]) == (100e3, 80e3, 2)      # crater ~90 km
    assert KT.values(preset="collins2020", angle=45.0, resolution=16)["angle"] == 45.0


@pytest.mark.parametrize("args,needle", [
    (["--set", "angle=45"], "needs geometry=3d"),
    (["--set", "geometry=3d", "--set", "mode=thesis"], "mode=modern"),
    (["--set", "geometry=3d", "--set", "angle=0"], "angle"),
    (["--frame-slab", "q:0:1"], "--frame-slab"),
    (["--frame-stride", "0"], "frame stride"),
])
def test_bad_3d_input_is_one_line_exit_2(tmp_path, capsys, args, needle):
    assert main(["kt_impact", "--out", str(tmp_path / "o"), "--dry-run"] + args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_frame_stride_slab_and_fields(tmp_path):
    """--frame-stride keeps every N-th particle, --frame-slab a slab, --fields the named point data; the
    frame shrinks accordingly."""
    base = ["elastic_collision", "--resolution", "10", "--t-end", "0.2", "--frames", "1", "--quiet"]
    assert main(base + ["--out", str(tmp_path / "all")]) == 0
    assert main(base + ["--out", str(tmp_path / "sub"), "--frame-stride", "3", "--fields", "density,velocity",
                        "--frame-slab", "x:-1e9:0"]) == 0
    f_all = os.path.join(tmp_path, "all", "frames", "frame_00001.vtu")
    f_sub = os.path.join(tmp_path, "sub", "frames", "frame_00001.vtu")
    a, b = read_frame(f_all), read_frame(f_sub)
    import meshio
    keys = set(meshio.read(f_sub).point_data)
    assert keys == {"density", "velocity"}
    n = len(a["x"])
    ids = np.arange(n)[::3]
    assert len(b["x"]) == np.sum(a["x"][ids, 0] <= 0) and len(b["x"]) < n / 3
    assert os.path.getsize(f_sub) < os.path.getsize(f_all) / 3


def test_momentum_x_conserved_in_3d(tmp_path):
    """The oblique impact's x momentum with the mirror y = 0 and the walls y = Rt, z = -Dt (no gravity): these
    planes exert no force along x, so the 3D step conserves it to round-off.  (The walls x = +-Rt of the case
    do push along x, from the first step on which ejecta or a wave reach them, so they are left out here.)"""
    from warpsph.runner import run
    s = KT.scene(geometry="3d", angle=45.0, resolution=2, gravity=0.0)
    s.boundaries = [b for b in s.boundaries if b.resolved()[0] != 0]
    r = run(s, out=str(tmp_path / "m"), t_end=6.0, frames=3, write_frames=False, quiet=True)
    px = np.array([row["momentum_x"] for row in r.history])
    assert px[0] > 0 and len(px) == 4
    assert np.max(np.abs(px - px[0])) / px[0] < 1e-13          # measured 2.5e-16


# ---- the checks of the issue at the CPU resolution (4 particles per impactor radius) ---------------------------


def test_target_block_confinement_warning():
    """The warning threshold is the (r, z) target-size scan of docs/axisymmetric.md section 11 (6 L x 6 L
    unconfined, 2.5 L x 2 L confined): the case's (r, z) default block gets no warning, the 3D default block
    and the Collins et al. 2020 preset's block do, a 6 L x 6 L 3D block does not."""
    from warpsph.analysis import pi_scaling
    from warpsph.cases.kt_impact import confinement_warning

    def warn(**kw):
        v = KT.values(**kw)
        d = pi_scaling(v["impactor_diameter"], v["velocity"], 2700.0, 2700.0, v["planet_gravity"])["transient_diameter"]
        return confinement_warning(v, d)
    L = KT.values()["impactor_diameter"]
    assert warn() is None
    assert "confine" in warn(geometry="3d")
    assert "confine" in warn(preset="collins2020")
    assert warn(geometry="3d", target_radius=6 * L, target_depth=6 * L) is None
    assert "confine" in warn(target_depth=2 * L)
    assert warn(mode="thesis") is None


def test_gpu_script_runs_on_cpu_at_a_tiny_resolution(tmp_path):
    """benchmarks/kt_oblique_runs.py (the lead's GPU command) on the CPU at 2 particles per radius."""
    import importlib.util
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    spec = importlib.util.spec_from_file_location("kt_oblique_runs", os.path.join(root, "benchmarks", "kt_oblique_runs.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--device", "cpu", "--angles", "90", "45", "--resolution", "2", "--out", str(tmp_path)]) == 0
    md = open(tmp_path / "kt_oblique.md").read()
    assert "| 90 |" in md and "| 45 |" in md and "Vertical 3D vs axisymmetric" in md
    for f in ("a45/ejecta_azimuth.csv", "a45/deposit_sectors.csv", "a45/ejecta_sectors.csv", "axisymmetric/summary.json"):
        assert os.path.isfile(tmp_path / f)
    import json
    with open(tmp_path / "a45" / "summary.json") as f:
        assert any("confine" in w for w in json.load(f)["warnings"])     # the 3D default block
    # the oblique run's plots: the rotated global map and the per-sector curves
    from warpsph.viz import make_plots
    paths = [os.path.basename(p) for p in make_plots(str(tmp_path / "a45"), log=lambda *a: None)]
    assert {"global_map.png", "deposit_sectors.png", "mass_faster_sectors.png"} <= set(paths)
