"""Grady-Kipp tensile fracture with Weibull flaws (kernels/fracture.py, warpsph/fracture.py) against its sources:
Benz & Asphaug 1994 (Icarus 107, 98; BA94) and 1995 (CPC 87, 253; BA95).

The references are the model's definitions, evaluated here independently: the Weibull count n(eps) V = k V eps^m
(with the tolerance of counting statistics), the damage growth law d D^(1/3)/dt = n_act c_g / R_s integrated in
closed form, D(t) = (n c_g t / R_s)^3 capped at 1, and the failure of a stretched bar once its tensile strain
passes the weakest flaw's threshold.

    python -m pytest -q tests/test_fracture.py
"""
import math
import os

import numpy as np
import pytest
import warp as wp

import warpsph as ws
from warpsph.errors import InputError
from warpsph.fracture import draw_flaws
from warpsph.kernels.fields import layout
from warpsph.kernels.fracture import active_flaws
from warpsph.materials import BASALT_WEIBULL
from warpsph.solver import Simulation, scene_spec

GPU = os.environ.get("WARPSPH_CUDA_TEST_DEVICE", "cuda:0")
K, G, RHO0 = 26.7e9, 22.7e9, 2700.0            # basalt bulk and shear modulus, density (BA99 Table II)
E_YOUNG = 9 * K * G / (3 * K + G)              # Young's modulus 53.0 GPa
C_L = math.sqrt((K + 4 * G / 3) / RHO0)        # longitudinal sound speed 4594 m/s
WEIBULL = BASALT_WEIBULL["BA94"]                # m = 8.5, k = 5e34 /m^3


def basalt(fracture=WEIBULL, name="basalt"):
    return ws.Material(name, RHO0, ws.LinearEOS(K), shear_modulus=G, strength=ws.Elastic(), fracture=fracture)


@wp.kernel
def _count_active(eps: float, n: wp.array(dtype=wp.float64), lo: wp.array(dtype=wp.float64),
                  hi: wp.array(dtype=wp.float64), m: float, out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    out[i] = active_flaws(wp.float64(eps), n[i], lo[i], hi[i], wp.float64(m))


def device_active(eps, n, lo, hi, m):
    out = wp.zeros(len(n), dtype=wp.float64, device="cpu")
    arrs = [wp.array(np.asarray(a, np.float64), dtype=wp.float64, device="cpu") for a in (n, lo, hi)]
    wp.launch(_count_active, dim=len(n), inputs=[float(eps)] + arrs + [float(m), out], device="cpu")
    return out.numpy()


# ---- the flaws ------------------------------------------------------------------------------------------------
def test_weibull_constants_are_per_cubic_metre():
    """k is stored per m^3: BA99's basalt k = 4e29 cm^-3 is 4e35 m^-3, BA94's 5e28 cm^-3 is 5e34 m^-3 (k[m^-3] =
    k[cm^-3] x 1e6).  A 6 cm basalt sphere (113 cm^3) then has its weakest flaw at eps_1 = (1 / (k V))^(1/m) =
    2.4e-4 (BA94's set), i.e. sigma = E eps_1 = 13 MPa, the order of basalt's tensile strength (10-20 MPa);
    with k misread as per cm^3 it would be 4.8e-5 (2.5 MPa)."""
    assert BASALT_WEIBULL["BA99"].weibull_k == 4e29 * 1e6 and BASALT_WEIBULL["BA94"].weibull_k == 5e28 * 1e6
    V = 4 / 3 * math.pi * 0.03 ** 3
    eps1 = float(WEIBULL.threshold(1, V))
    assert eps1 == pytest.approx((1.0 / (5e34 * V)) ** (1 / 8.5), rel=1e-12)
    assert 5e6 < E_YOUNG * eps1 < 3e7


@pytest.mark.parametrize("geometry", ["3d", "axisymmetric"])
def test_flaw_thresholds_reproduce_the_weibull_count(geometry):
    """BA95 explicit assignment, stored compactly (count, weakest, strongest): the number of flaws active at
    strain eps in a sub-volume V_s (the particles of one half of the body) is k V_s eps^m within counting
    statistics (Poisson, 4 sigma), at strains from the first few flaws to most of them, and the whole body's
    weakest flaw is exactly eps_1 = (1 / (k V))^(1/m).  In axisymmetric geometry particles are rings of volume
    2 pi r dx^2: the flaws go to them in proportion to their volume."""
    rng = np.random.default_rng(1)
    if geometry == "3d":
        vol = np.full(20000, 1e-9)                        # 20000 particles of 1 mm^3
        half = np.arange(len(vol)) < len(vol) // 2
    else:
        r = (np.arange(200) + 0.5) * 1e-3                 # 200 x 100 rings, dx = 1 mm
        rr = np.repeat(r, 100)
        vol = 2 * math.pi * rr * 1e-6
        half = rr < np.median(rr)                          # the inner rings: less than half the volume
    n, lo, hi, total = draw_flaws(vol, WEIBULL, rng)
    V = vol.sum()
    assert total >= len(vol) * math.log(len(vol)) - 1 and np.all(n >= 1) and n.sum() == total
    assert lo.min() == pytest.approx(float(WEIBULL.threshold(1, V)), rel=1e-12)
    Vs = vol[half].sum()
    for frac in (2e-4, 3e-3, 0.05, 0.3):                    # fraction of all flaws active
        eps = float(WEIBULL.threshold(frac * total, V))
        expect = WEIBULL.weibull_k * Vs * eps ** WEIBULL.weibull_m
        got = device_active(eps, n[half], lo[half], hi[half], WEIBULL.weibull_m).sum()
        assert abs(got - expect) < 4.0 * math.sqrt(expect) + 1.0, (frac, got, expect)


def test_flaws_are_deterministic_state_and_follow_the_seed():
    """The same seed gives the same flaws; another seed other flaws with the same statistics (the weakest flaw
    of the body is eps_1 whatever the seed)."""
    def flaws(seed):
        sc = ws.Scene(geometry="plane", dx=1e-3, physics=ws.Physics(flaw_seed=seed))
        sc.add_body(ws.Rectangle(0, 2e-2, 0, 2e-2), basalt())
        return sc.particles()
    a, b, c = flaws(3), flaws(3), flaws(4)
    for key in ("flaw_n", "flaw_eps_min", "flaw_eps_max"):
        np.testing.assert_array_equal(a[key], b[key])
    assert not np.array_equal(a["flaw_eps_min"], c["flaw_eps_min"])
    assert a["flaw_eps_min"].min() == c["flaw_eps_min"].min()


def test_fracture_fields_only_where_asked():
    """A scene without fracture has no damage or flaw rows and Spec.fracture is off (it compiles to the code it
    had before: benchmarks/fracture_overhead.py); a fracture scene has them, and the non-fracture body of it
    no flaws (thresholds 1e30) and no damage growth."""
    plain = ws.Scene(geometry="plane", dx=1e-3)
    plain.add_body(ws.Rectangle(0, 4e-3, 0, 4e-3), basalt(fracture=None))
    spec = scene_spec(plain)
    assert not spec.fracture and not any(r.startswith(("damage", "flaw")) for r in layout(spec).reals)
    sc = ws.Scene(geometry="plane", dx=1e-3)
    sc.add_body(ws.Rectangle(0, 4e-3, 0, 4e-3), basalt())
    sc.add_body(ws.Rectangle(0, 4e-3, 4e-3, 8e-3), basalt(fracture=None, name="intact"), group=0)
    spec = scene_spec(sc)
    assert spec.fracture and "damage_t" in layout(spec).rated
    arr = sc.particles()
    other = arr["body"] == 1
    assert np.all(arr["flaw_n"][other] == 0) and np.all(arr["flaw_eps_min"][other] == 1.0e30)
    assert np.all(arr["flaw_n"][~other] >= 1)


def test_bad_fracture_input_is_refused():
    with pytest.raises(InputError, match="weibull_m"):
        ws.Material("b", RHO0, ws.LinearEOS(K), shear_modulus=G, fracture=ws.GradyKipp(-1.0, 5e34)).row()
    with pytest.raises(InputError, match="shear modulus"):
        ws.Material("b", RHO0, ws.LinearEOS(K), fracture=WEIBULL).row()
    with pytest.raises(InputError, match="crack_speed_ratio"):
        ws.Material("b", RHO0, ws.LinearEOS(K), shear_modulus=G, fracture=ws.GradyKipp(8.5, 5e34, 1.5)).row()
    with pytest.raises(InputError, match="flaw_seed"):
        ws.Physics(flaw_seed=-1).validated()


# ---- damage growth --------------------------------------------------------------------------------------------
def stretched_block(stretch=0.99, n=24, dx=1e-3, dt=2e-9):
    """A basalt block (n x n, plane strain) held at a uniform hydrostatic tension: density stretch x rho0
    (P = -0.01 K = -267 MPa, local tensile strain -P/E = 5.0e-3, above every flaw's threshold), at rest, with
    symmetry planes on three sides.  The interior stays uniform until the rarefaction from the free top arrives."""
    sc = ws.Scene(geometry="plane", dx=dx, physics=ws.Physics(dt=dt))
    sc.add_body(ws.Rectangle(0, n * dx, 0, n * dx), basalt())
    sc.add_boundary(ws.Mirror("x", 0.0))
    sc.add_boundary(ws.Mirror("x", n * dx, side=-1))
    sc.add_boundary(ws.Mirror("y", 0.0))

    def tension(a, scene):
        a["rho"][:] = RHO0 * stretch
    sc.initializers.append(tension)
    return sc


@pytest.mark.parametrize("precision, rtol", [("fp64", 1e-12), ("fp32", 1e-4)])
def test_damage_grows_as_the_analytic_law_under_constant_strain(precision, rtol):
    """BA94: with every flaw active (strain 5e-3 above all thresholds) d D^(1/3)/dt = n c_g / R_s is constant,
    so D(t) = (n c_g t / R_s)^3 until D = 1 (n the particle's flaws, c_g = 0.4 c_L = 1838 m/s, R_s = h).  Checked
    on the particles of the bottom half of the block (the top's rarefaction reaches them after 2.6 us) at 1e-12
    relative (KDK integrates a constant rate exactly; fp32: 1e-4, the round-off of 300 equal increments at 2^-24
    each), and D = 1 two steps after t = R_s / (n c_g)."""
    sc = stretched_block()
    sc.with_physics(precision=precision)
    sim = Simulation(sc, "cpu")
    s0 = sim.snapshot()
    h = sc.h
    cg = 0.4 * C_L
    inner = s0["x"][:, 1] < 0.4 * 24e-3
    n = s0["flaw_n"][inner]
    assert np.all(-s0["P"][inner] / E_YOUNG > s0["flaw_eps_max"][inner])     # every flaw active
    for t in (2e-8, 6e-8, 1.2e-7, 3e-7, 6e-7):
        sim.advance_to(t)
        s = sim.snapshot()["damage_t"][inner]
        ref = n * cg * t / h
        below = ref < 1.0
        np.testing.assert_allclose(s[below], ref[below], rtol=rtol)
        D = np.minimum(s, 1.0) ** 3
        late = ref > 1.0 + 2 * n * cg * sc.physics.dt / h     # KDK: the cap is met within two steps
        assert np.all(D[late] == 1.0)
    assert np.mean(late) > 0.5                          # most particles reached D = 1 within 0.6 us
    sim.close()


# ---- a stretched bar ----------------------------------------------------------------------------------------
def stretched_bar(V=1.0, dx=1e-3, nl=40, na=4, ne=3):
    """A basalt bar 40 mm long (uniaxial strain: symmetry planes at its sides) with unbreakable end caps of three
    rows (same material, no fracture, welded: one contact group) pulled apart at +-V = 1 m/s: strain rate
    2V/L = 43 /s, slow against the 8.7 us wave transit (quasi-static)."""
    sc = ws.Scene(geometry="plane", dx=dx)
    L = nl * dx
    sc.add_body(ws.Rectangle(0, na * dx, 0, L), basalt(), group=0)
    sc.add_body(ws.Rectangle(0, na * dx, -ne * dx, 0), basalt(fracture=None, name="cap"), group=0)
    sc.add_body(ws.Rectangle(0, na * dx, L, L + ne * dx), basalt(fracture=None, name="cap"), group=0)
    sc.add_boundary(ws.Mirror("x", 0.0))
    sc.add_boundary(ws.Mirror("x", na * dx, side=-1))
    return sc


def principal_tensile_strain(snap):
    sigma = snap["S"] - snap["P"][:, None, None] * np.eye(3)
    return np.maximum(np.linalg.eigvalsh(sigma)[:, -1], 0.0) / E_YOUNG


def test_stretched_bar_fails_at_its_weakest_flaw_and_not_before():
    """While every particle's tensile strain sigma_1 / E is below its weakest flaw, nothing is damaged; once the
    strain passes the weakest flaw of some particle, damage grows there and the bar breaks (particles at D = 1).
    The stress it carried (the effective axial stress (1 - D) S_yy - P_eff, BA94) is then released: within
    one wave round trip 2 L / c_L = 17 us it falls below a tenth of its peak (the freed halves ring elastically,
    into compression), and it never again reaches the peak although the caps keep pulling."""
    sc = stretched_bar()
    sim = Simulation(sc, "cpu")
    sim.guard_every = 1
    caps = [np.flatnonzero(sim.state.body_np == b) for b in (1, 2)]
    vcap = [np.array([0.0, s * 1.0, 0.0]) for s in (-1.0, 1.0)]

    def drive(s):
        v = s.state.F.v.numpy()
        for c, w in zip(caps, vcap):
            v[c] = w
        s.state.F.v.assign(v)
    bar = sim.state.body_np == 0
    step = 0.5e-6
    before, passed, broke_at, axial = 0, None, None, []
    for k in range(60):
        sim.advance_to((k + 1) * step, on_block=drive)
        s = sim.snapshot()
        strain = principal_tensile_strain(s)[bar]
        D = np.minimum(s["damage_t"][bar], 1.0) ** 3
        P = s["P"][bar]
        axial.append(np.mean((1 - D) * s["S"][bar, 1, 1] - np.where(P < 0, (1 - D) * P, P)))
        if passed is None and np.any(strain > s["flaw_eps_min"][bar]):
            passed = k
        if passed is None:
            assert D.max() == 0.0, k
            before += 1
        if broke_at is None and D.max() >= 1.0:
            broke_at = k
    sim.close()
    assert before >= 10 and passed is not None and broke_at is not None and broke_at >= passed
    peak = max(axial[:broke_at + 1])
    transit = int(2 * 40e-3 / C_L / step) + 1
    assert min(axial[broke_at:broke_at + transit]) < 0.1 * peak, (axial, peak)
    assert max(axial[broke_at + 1:]) < peak


def test_particles_without_flaws_are_finite_in_fp32():
    """The end caps of the stretched bar have no flaws (thresholds 1e30, not 3e38: the guard's sum over a
    particle's rows must stay finite in fp32); the bar runs in fp32 past its break without a guard."""
    sc = stretched_bar()
    sc.with_physics(precision="fp32")
    sim = Simulation(sc, "cpu")
    sim.advance_to(5e-6)
    s = sim.snapshot()
    sim.close()
    assert np.all(np.isfinite(s["flaw_eps_min"])) and np.all(s["flaw_eps_min"][sim.state.body_np > 0] == np.float32(1e30))


# ---- restart and devices ----------------------------------------------------------------------------------------
def test_fracture_survives_restart_bitwise(tmp_path):
    """The damage and the flaws are state rows: a run restarted from its checkpoint continues bitwise."""
    t_end = 4e-7
    kw = dict(quiet=True, energy_limit=0)                # fracture books no surface energy (docs/design.md)
    full = ws.run(stretched_block(dt=None), out=str(tmp_path / "a"), t_end=t_end, frames=4, **kw)
    part = ws.run(stretched_block(dt=None), out=str(tmp_path / "b"), t_end=t_end / 2, frames=2, **kw)
    rest = ws.run(stretched_block(dt=None), out=str(tmp_path / "b"), t_end=t_end, frames=4,
                  restart=str(tmp_path / "b" / "checkpoints" / "checkpoint.h5"), **kw)
    assert part.summary["status"] == "completed"
    assert 0 < np.max(full.snapshot["damage_t"])
    for key in ("damage_t", "flaw_n", "flaw_eps_min", "flaw_eps_max", "rho", "u", "x", "v"):
        np.testing.assert_array_equal(rest.snapshot[key], full.snapshot[key])


@pytest.mark.cuda
def test_fracture_cpu_vs_cuda(tmp_path):
    """CPU and CUDA agree to round-off growth (tests/test_cuda.py on the tolerances): damage and pressure of the
    stretched block after its free surface has begun to relax it."""
    t_end = 1.5e-6
    a = ws.run(stretched_block(dt=None), out=str(tmp_path / "cpu"), t_end=t_end, frames=1, quiet=True,
               energy_limit=0).snapshot
    b = ws.run(stretched_block(dt=None), out=str(tmp_path / "gpu"), t_end=t_end, frames=1, quiet=True,
               device=GPU, energy_limit=0).snapshot
    np.testing.assert_allclose(b["damage_t"], a["damage_t"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(b["P"], a["P"], rtol=1e-9, atol=1e-9 * np.max(np.abs(a["P"])))


# ---- fragments and the Nakamura & Fujiwara 1991 shot ------------------------------------------------------------
def test_fragment_rule_hand_values():
    """Bonds join particles closer than the link length when both have D < 1; a fully damaged particle is a
    fragment of its own; the cumulative slope of N(> m) = (m / M)^-b is recovered exactly from a power law."""
    from warpsph.analysis.fragments import cumulative_slope, fragment_masses
    x = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [10.0, 0.0], [11.0, 0.0]])
    D = np.array([0.0, 0.5, 1.0, 0.0, 0.0, 0.2])
    m = np.array([1.0, 2.0, 4.0, 8.0, 16.0, 32.0])
    masses, lab = fragment_masses(x, D, m, link=1.5)
    np.testing.assert_array_equal(masses, [48.0, 8.0, 4.0, 3.0])       # {4, 5}, {3}, {2} (D = 1), {0, 1}
    assert lab[0] == lab[1] and lab[2] != lab[1] and lab[2] != lab[3] and lab[4] == lab[5]
    f = np.arange(1, 200) ** (-1 / 0.6)                                # N(> f_k) = k: b = 0.6 exactly
    assert cumulative_slope(f, 1.0, 1e-4, 1.0) == pytest.approx(0.6, rel=1e-9)


def test_nakamura_fujiwara_case_runs_and_reports(tmp_path):
    """`python -m warpsph.cases nakamura_fujiwara` (here coarse and short): the fracture fields are on, the
    projectile's mass is 0.2 g (radius 3.47 mm for nylon at 1140 kg/m^3) and summary.json has the metrics."""
    import json
    from warpsph import cases
    res = cases.get("nakamura_fujiwara").run(out=str(tmp_path / "nf"), geometry="axisymmetric", resolution=8,
                                             t_end=4e-6, write_frames=False)
    m = json.load(open(tmp_path / "nf" / "summary.json"))["metrics"]
    for key in ("largest_fragment_fraction", "fragment_slope", "n_fragments", "fully_damaged_mass_fraction"):
        assert key in m
    sc = res.sim.scene
    proj = res.snapshot["body"] == 1
    assert 2 * math.pi * res.snapshot["m"][proj].sum() == pytest.approx(0.2e-3, rel=1e-12)
    assert sc.projectile_radius == pytest.approx((3 * 0.2e-3 / (4 * math.pi * 1140.0)) ** (1 / 3), rel=1e-12)
    assert 0.0 < m["largest_fragment_fraction"] <= 1.0


# The references (the papers' own text was not in the stored corpora; the numbers as summarised by the public
# notes of an MPM validation against the same shot, which compare its Fig. 9 with both; the same notes give the
# shot's geometry: 30 degrees from the normal, offset by half the target radius):
#   largest fragment: 31 % of the target in the experiment (Nakamura & Fujiwara 1991), 30 % in BA94's SPH;
#   cumulative fragment-mass distribution of the fine fragments: a power law of exponent 3/5 (Nakamura &
#   Fujiwara 1991), i.e. N(> m) ~ (m / M_t)^-0.6;
#   tolerance: the 20-30 % spread typical of planetary hydrocodes (Pierazzo et al. 2008, MAPS 43, 1917, as the
#   same notes quote it): 30 %.
NF91_LARGEST, NF91_SLOPE, NF91_TOL = 0.31, 0.6, 0.30


@pytest.fixture(scope="module")
def nf91(tmp_path_factory):
    """The case's default: 3D, the experiment's 30-degree shot, 16 particles per target radius (17285 particles)."""
    from warpsph import cases
    return cases.get("nakamura_fujiwara").run(out=str(tmp_path_factory.mktemp("nf91")), write_frames=False).summary


@pytest.fixture(scope="module")
def nf91_axisymmetric(tmp_path_factory):
    """The head-on axisymmetric stand-in, 40 particles per target radius (2542 particles)."""
    from warpsph import cases
    return cases.get("nakamura_fujiwara").run(out=str(tmp_path_factory.mktemp("nf91ax")), geometry="axisymmetric",
                                              write_frames=False)


SLOPE_GAP = ("measured: no slope at resolution 16 (fewer than 3 fragments between 1e-3 and 3e-2 M_t: the largest "
             "fragment and single-particle debris); 0.31 at resolution 20 (33600 particles, 100 s) vs 0.6 (Nakamura "
             "& Fujiwara 1991's fine fragments, 1e-5 .. 5e-4 M_t, below one particle's 5.8e-5 M_t at resolution 16); "
             "0.82 / 1.09 at 32 / 48 (one H100: the slope steepens through 0.6 with resolution, not converged)")
AXI_GAP = ("measured largest fragment 0.047 of the target (BA94 flaws, seed 0) vs 0.31; with pair_energy = symmetric, "
           "the (r, z) default until 2026-12-25, 0.060 (0.061 seed 1; 0.135 at resolution 16, 0.17 at 20; 0.10 "
           "with BA99 flaws), where the head-on axisymmetric shot left 83 % of the target "
           "at D = 1 where the 3D head-on shot at resolution 16 leaves 70 % and keeps 0.28")


@pytest.mark.slow
@pytest.mark.parametrize("metric, reference", [
    ("largest_fragment_fraction", NF91_LARGEST),
    pytest.param("fragment_slope", NF91_SLOPE, marks=pytest.mark.xfail(strict=True, reason=SLOPE_GAP))])
def test_nakamura_fujiwara_against_the_experiment(nf91, metric, reference):
    """3D, 30 degrees, resolution 16 (~40 s): the largest-fragment fraction (measured 0.383; 0.406 / 0.370 at
    resolution 12 / 20 on the CPU, 0.385 / 0.435 at 32 / 48 on one H100: outside the 30 % at 48, so the pass at the
    default resolution is not a converged result, benchmarks/results/fracture.md) and the cumulative slope within
    30 % of the experiment's."""
    got = nf91["metrics"][metric]
    assert abs(got - reference) <= NF91_TOL * reference, got


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=AXI_GAP)
def test_nakamura_fujiwara_axisymmetric_stand_in(nf91_axisymmetric):
    """The head-on axisymmetric version (~10 s) against the same reference."""
    got = nf91_axisymmetric.summary["metrics"]["largest_fragment_fraction"]
    assert abs(got - NF91_LARGEST) <= NF91_TOL * NF91_LARGEST, got


@pytest.mark.slow
def test_fragments_csv_lists_every_fragment(nf91_axisymmetric):
    """OUT/fragments.csv: one row per fragment, descending, masses summing to the target's (rings: 2 pi m); the
    summary's largest fraction and count are its first row and its length."""
    import numpy as np
    res = nf91_axisymmetric
    m = res.summary["metrics"]
    tab = np.loadtxt(f"{res.out_dir}/fragments.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(tab) == m["n_fragments"]
    assert np.all(np.diff(tab[:, 0]) <= 0)
    snap = res.snapshot
    target = res.sim.scene.ring_factor() * snap["m"][snap["body"] == 0].sum()
    assert tab[:, 0].sum() == pytest.approx(target, rel=1e-6)           # 9 significant digits written
    assert tab[0, 1] == pytest.approx(m["largest_fragment_fraction"], rel=1e-8)


def test_kt_impact_fracture_option():
    """`kt_impact --set strength=collins_fracture`: the basalt (impactor and target) carries BA99's flaws instead of
    the -10 MPa tensile cut-off, the Collins yield then takes D = max(D_shear, D_tensile); the default is unchanged;
    with porosity the combination is refused with one line."""
    from warpsph import cases
    from warpsph.materials import tillotson_basalt
    kt = cases.get("kt_impact")
    v = kt.values(strength="collins_fracture", resolution=2, relax_time=0.0)
    sc = kt.build(v)
    mats = sc.materials()
    assert all(m.fracture == BASALT_WEIBULL["BA99"] and m.p_min == float("-inf") for m in mats)
    assert scene_spec(sc).fracture and not scene_spec(kt.build(kt.values(resolution=2, relax_time=0.0))).fracture
    assert tillotson_basalt().fracture is None and tillotson_basalt().p_min == -10e6
    with pytest.raises(InputError, match="not combined"):
        scene_spec(kt.build(kt.values(strength="collins_fracture", porosity=0.2, resolution=2, relax_time=0.0)))
