"""Issue 10 experiment: the corrected (normalised) kernel gradient, opt-in `Physics(gradient="corrected")`
(kernels/correction.py; Randles & Libersky 1996, Bonet & Lok 1999; docs/axisymmetric.md section 7).

Defining property: L_i = L_raw,i B_i reproduces a linear velocity field exactly at every particle, the
free surface, the corners, the axis and the mirror planes included (the standard gradient is off by up
to ~0.9 of the field's gradient there).  The force is the energy-consistent partner of that L: the
semi-discrete energy and the (axial) momentum are exact for real pairs.  The Taylor-bar comparisons with
3D are slow tests, strict xfails with the measured gaps where they miss.
"""
import numpy as np
import pytest

import warpsph as ws
from warpsph import cases
from warpsph.kernels.fields import unpack_sym
from warpsph.solver import Simulation

from test_axisymmetric import energy_rates, random_stressed_state     # noqa: E402  (tests/ is on the path, as for stability_scenarios)

ELASTIC = ws.Material("el", 1000.0, ws.LinearEOS(K=1e9), shear_modulus=1e9)
STEEL = ws.Material("steel", 7850.0, ws.MieGruneisen(3630.0, 1.8, 1.81), shear_modulus=80e9)


def _linear_field(geometry):
    """(body, velocity gradient G, the exact 3x3 L it implies) for a block with free surfaces."""
    if geometry == "plane":
        G = np.zeros((3, 3))
        G[:2, :2] = [[1.0, 0.3], [-0.2, 0.5]]
        return ws.Rectangle(0.0, 1.0, 0.0, 1.0), 0.05, 1e3 * G, 1e3 * G
    if geometry == "axisymmetric":
        # v_r = a r, v_z = b z (a linear field that is regular on the axis); the hoop rate is v_r/r = a
        G = np.diag([1.0, 0.5, 0.0])
        return ws.Rectangle(0.0, 1.0, 0.0, 1.0), 0.05, 1e3 * G, 1e3 * np.diag([1.0, 0.5, 1.0])
    G = np.array([[1.0, 0.3, -0.1], [-0.2, 0.5, 0.2], [0.4, 0.1, -0.7]])
    return ws.Cylinder(base=(0.0, 0.0, 0.0), radius=0.5, length=1.0, axis=2), 0.1, 1e3 * G, 1e3 * G


def _rates_of_linear_field(geometry, gradient, precision="fp64"):
    body, dx, G, Lexact = _linear_field(geometry)
    sc = ws.Scene(geometry=geometry, dx=dx, physics=ws.Physics(av_alpha=0.0, av_beta=0.0, gradient=gradient,
                                                               precision=precision))
    sc.add_body(body, ELASTIC)

    def init(arr, scene):
        arr["v"][:] = arr["x"] @ G.T
    sc.initializers.append(init)
    sim = Simulation(sc, "cpu")
    sim.initialise()
    s = sim.state
    rho = s.to_numpy()["rho"]
    divv = -s.rate("rho").numpy().astype(np.float64) / rho
    dS = unpack_sym(s.rate("S").numpy().astype(np.float64))
    eps = 0.5 * (Lexact + Lexact.T)
    dev = 2 * ELASTIC.shear_modulus * (eps - np.trace(eps) / 3 * np.eye(3))
    return (np.abs(divv - np.trace(Lexact)).max() / np.abs(Lexact).max(),
            np.abs(dS - dev).max() / np.abs(dev).max())


@pytest.mark.parametrize("geometry,precision", [("plane", "fp64"), ("axisymmetric", "fp64"), ("3d", "fp64"),
                                                ("axisymmetric", "fp32")])
def test_corrected_gradient_reproduces_a_linear_field(geometry, precision):
    """Hand value: for v = G x, div v (through the continuity rate) and the deviatoric strain rate (through
    dS/dt of an unstressed body) equal those of G at every particle, free surface, corners and axis
    included: 1e-12 (fp64) / 1e-5 (fp32) of |G| (measured 1e-15 / 1e-6).  The standard gradient is off by
    0.65-0.92 of |G| there (measured; asserted > 0.3 in fp64)."""
    tol = 1e-12 if precision == "fp64" else 1e-5
    div_err, dev_err = _rates_of_linear_field(geometry, "corrected", precision)
    print(geometry, precision, "corrected: div", div_err, "dev", dev_err)
    assert div_err < tol and dev_err < tol
    if precision == "fp64":
        div_std, dev_std = _rates_of_linear_field(geometry, "standard")
        print("standard: div", div_std, "dev", dev_std)
        assert max(div_std, dev_std) > 0.3


@pytest.mark.parametrize("geometry", ["plane", "axisymmetric", "3d"])
def test_corrected_force_conserves_energy_and_momentum(geometry):
    """Semi-discrete: sum_i m_i (v_i . a_i + du_i/dt) = 0 and sum_i m_i a_i = 0 (axial only in (r, z)) to
    round-off, with pressure, deviatoric stress, viscosity and a random velocity field; in (r, z) a ring
    away from the axis (the axis images are not pair-antisymmetric, as in the standard form)."""
    sc = ws.Scene(geometry=geometry, dx=0.5e-3 if geometry != "3d" else 1e-3,
                  physics=ws.Physics(gradient="corrected"))
    if geometry == "3d":
        sc.add_body(ws.Cylinder(base=(0.0, 0.0, 0.0), radius=4e-3, length=6e-3, axis=2), STEEL,
                    velocity=(0.0, 0.0, -100.0))
    else:
        r0 = 5e-3 if geometry == "axisymmetric" else 0.0
        sc.add_body(ws.Rectangle(r0, r0 + 5e-3, 0.0, 10e-3), STEEL, velocity=(0.0, -100.0, 0.0))
    d = 3 if geometry == "3d" else 2
    sc.initializers.append(random_stressed_state(d))
    ke_rate, u_rate, u_scale, m, a = energy_rates(sc)
    assert abs(ke_rate) > 0
    assert abs(ke_rate + u_rate) < 1e-11 * u_scale
    comps = [1] if geometry == "axisymmetric" else list(range(d))
    p = (m[:, None] * a).sum(0)
    scale = (m[:, None] * np.abs(a)).sum(0)
    assert np.all(np.abs(p[comps]) < 1e-12 * scale[comps])


def test_corrected_uniformly_compressed_cylinder_is_in_balance():
    """The uniformly compressed (r, z) cylinder of tests/test_wall_axisym.py with the corrected gradient:
    interior and axis column in balance within that test's bound, 0.05 P/(rho h) (measured 0.003;
    standard gradient 0.015)."""
    s, K = 0.99, 1e9
    sc = ws.Scene(geometry="axisymmetric", dx=0.05, physics=ws.Physics(density_method="summation", av_alpha=0.0,
                                                                       av_beta=0.0, gradient="corrected"))
    sc.add_body(ws.Rectangle(0.0, 1.0, 0.0, 1.0), ws.Material("fluid", 1000.0, ws.LinearEOS(K=K)))
    sc.add_boundary(ws.Mirror("y", 0.0))

    def compress(arr, scene):
        arr["x"][:, :2] *= s
        arr["rho"][:] = 1000.0 / s ** 3
    sc.initializers.append(compress)
    sim = Simulation(sc, "cpu")
    sim.initialise()
    x = sim.snapshot()["x"]
    a = sim.state.rate("v").numpy()
    inner = (x[:, 0] < s - 2.5 * sim.h) & (x[:, 1] < s - 2.5 * sim.h)
    axis = inner & (x[:, 0] < 2 * sim.scene.dx)
    assert axis.sum() >= 10
    scale = K * (1 / s ** 3 - 1) / (1000.0 * sim.h)
    print("max |a| / (P/(rho h)): axis", np.abs(a[axis]).max() / scale, "interior", np.abs(a[inner]).max() / scale)
    assert np.max(np.abs(a[inner])) < 0.05 * scale


def test_corrected_gradient_refuses_what_it_does_not_cover():
    with pytest.raises(ws.InputError):
        ws.Physics(gradient="corrected", hoop_terms="consistent").validated()
    with pytest.raises(ws.InputError):
        ws.Physics(gradient="normalised").validated()


# ---- the Taylor bar (slow; measured gaps in docs/axisymmetric.md section 7) ------------------------
def _bar(tmp_path, geometry, resolution, gradient):
    res = cases.get("iron_bar").run(out=str(tmp_path / f"{geometry}_{resolution}_{gradient}"), write_frames=False,
                                    geometry=geometry, resolution=resolution, gradient=gradient)
    return res.summary


BAR_GAPS = {  # corrected axisymmetric against 3D with the gradient named, at the same spacing (CPU, fp64)
    (10, "standard"): "D1/D0 1.4435 vs 1.5897 (-9.2 %), L1/L0 0.8556 vs 0.8346 (+2.5 %)",
    (10, "corrected"): "D1/D0 1.4435 vs 1.5521 (-7.0 %); L1/L0 0.8556 vs 0.8487 (+0.8 %, within 1 %)",
}
# at 20 across (3D ~60 s of CPU each, left out of the suite for its time; docs/axisymmetric.md section 7):
# against 3D standard D1/D0 1.5947 vs 1.7499 (-8.9 %), L1/L0 +1.4 %; against 3D corrected -9.7 %, +0.7 %


@pytest.mark.slow
@pytest.mark.parametrize("resolution,gradient_3d", [pytest.param(*k, marks=pytest.mark.xfail(reason=v, strict=True))
                                                    for k, v in BAR_GAPS.items()])
def test_corrected_bar_matches_3d(tmp_path, resolution, gradient_3d):
    """Issue-10 check with the corrected gradient in (r, z): L1/L0 within 1 %, D1/D0 within 3 % of the 3D
    quarter cylinder at the same spacing (3D with the standard or the corrected gradient; 3D at 20 across
    ~60 s of CPU)."""
    ax = _bar(tmp_path, "axisymmetric", resolution, "corrected")
    d3 = _bar(tmp_path, "3d", resolution, gradient_3d)
    a, b = ax["metrics"], d3["metrics"]
    print("D1/D0", a["footprint_ratio"], b["footprint_ratio"], "L1/L0", a["length_ratio"], b["length_ratio"])
    assert ax["energy_error"] < 0.01
    assert abs(a["length_ratio"] / b["length_ratio"] - 1) < 0.01
    assert abs(a["footprint_ratio"] / b["footprint_ratio"] - 1) < 0.03


@pytest.mark.slow
@pytest.mark.xfail(reason="measured D1/D0 = 1.4435 / 1.5947 / 1.6852 at 10 / 20 / 40 across: observed order 0.74, "
                          "finest two 5.7 % apart (standard gradient: 1.411 / 1.562 / 1.678, order 0.38, 7.4 %)",
                   strict=True)
def test_corrected_bar_footprint_converges(tmp_path):
    D = [_bar(tmp_path, "axisymmetric", n, "corrected")["metrics"]["footprint_ratio"] for n in (10, 20, 40)]
    print("D1/D0 at 10/20/40:", D)
    assert np.log2(abs(D[1] - D[0]) / abs(D[2] - D[1])) >= 1.0
    assert abs(D[2] / D[1] - 1) < 0.02


AXIS_GAPS = {"impact_5000": "axis column 0.29 dx from its start (standard gradient 0.32 dx); u_min >= 0.  The flow's "
                            "radial stretch: against the flow 0.029 dx (tests/test_axisymmetric.py "
                            "test_axis_column_follows_the_flow)"}


@pytest.mark.slow
@pytest.mark.parametrize("key", [pytest.param(k, marks=[pytest.mark.xfail(reason=AXIS_GAPS[k], strict=True)]
                                              if k in AXIS_GAPS else []) for k in ("bar", "impact_100", "impact_5000")])
def test_corrected_axis_column_and_internal_energy(key):
    """The axisymmetric stability scenes of tests/test_axisymmetric.py with the corrected gradient: axis
    column within 0.25 dx of its start, no negative internal energy beyond 1e-9 of max |u| (standard
    gradient: impact_100 -4.7 J/kg fails there)."""
    from test_axisymmetric import _axis_and_energy, _stability_scenes
    scene, t_end = _stability_scenes()[key]
    drift, flow, umin, uscale = _axis_and_energy(scene.with_physics(gradient="corrected"), t_end)
    print(key, "axis drift/dx", drift, "against the flow", flow, "u_min", umin, "max|u|", uscale)
    assert drift < 0.25
    assert umin > -1e-9 * uscale


@pytest.mark.slow
def test_corrected_lithostatic_target_stays_at_rest(tmp_path):
    """tests/test_kt_impact.py's lithostatic target (the K/T target without the impactor, gravity, the
    axis and the free surface) with the corrected gradient, at that test's resolution 8 and with its bounds:
    max speed < 1 m/s and the surface does not drift (mean top-row displacement < 1 % of the default dx,
    9.4 m) over 60 s.  The failure they guard against -- the profile integrated with the standard operator's
    lattice moment 0.99 instead of the corrected operator's 1, warpsph/initial.py -- fails it: measured
    2.08 m/s and 87 m by 60 s at resolution 8 (2.2 m/s and 94 m at 16); the fixed profile: 0.010 m/s, 0.29 m (with the
    relaxation of docs/axisymmetric.md 16.12; 0.032 m/s and 0.7 m before it)."""
    from test_kt_impact import LITHO_RESOLUTION
    kt = cases.get("kt_impact")
    dx_default = kt.scene().dx
    sc = kt.scene(gradient="corrected", resolution=LITHO_RESOLUTION)
    sc.bodies = sc.bodies[:1]
    dx = sc.dx

    def track(snap, sim):
        top = sim.arrays0["x"][:, 1] > -dx
        return dict(vmax=float(np.sqrt((snap["v"] ** 2).sum(1)).max()),
                    top=float(np.mean(snap["x"][top, 1] - sim.arrays0["x"][top, 1])))
    rows = ws.run(sc, out=str(tmp_path / "litho"), t_end=60.0, frames=12, quiet=True, write_frames=False,
                  track=track).history
    print("vmax", max(r["vmax"] for r in rows), "top drift [m]", max(abs(r["top"]) for r in rows))
    assert max(r["vmax"] for r in rows) < 1.0
    assert max(abs(r["top"]) for r in rows) < 0.01 * dx_default


STABILITY_GAPS = {  # tests/stability_scenarios.py scenes with the corrected gradient (docs/axisymmetric.md section 7)
    "bar": "the Taylor bar at 8 across trips the 3 % energy guard at 40 us (3.1 %; standard 0.24 %): the axis images",
    "rings": "plane-strain elastic rings in tension: energy error 1.58 at 130 s, a blow-up (standard: runs)",
}


@pytest.mark.slow
@pytest.mark.parametrize("key", [pytest.param(k, marks=pytest.mark.xfail(reason=v, strict=True))
                                 for k, v in STABILITY_GAPS.items()])
def test_corrected_stability_scenes_run_within_the_energy_tolerance(key, tmp_path):
    """The two stability-catalogue regimes that the corrected gradient breaks: they must run (no guard) with
    the catalogue's energy tolerance, as they do with the standard gradient."""
    import stability_scenarios as S
    if key == "bar":
        scene, t_end = S.bar_scene(gradient="corrected"), 40e-6
    else:
        scene, t_end = S.rings_scene(False).with_physics(gradient="corrected"), 150.0
    o = S.execute(key, str(tmp_path / key), scene, t_end=t_end)
    print(key, o.status, o.energy_error)
    assert o.status == "ran"
    assert o.energy_error <= S.ENERGY_TOL
