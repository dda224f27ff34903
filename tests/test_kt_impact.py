"""Issue 6: the K/T impact (modern default and thesis mode) and its lithostatic target.

References (BRIEF §3 and §1):
- pi-group scaling (Schmidt & Housen 1987; Melosh 1989), competent rock, 30 km basalt at 5 km/s, g = 9.81:
  transient crater D_tc = 92.6 km (independent of the density when impactor and target share it), depth
  D_tc / 2 sqrt 2 = 32.7 km, mass 1.005e17 kg at the modern basalt's rho = 2700 (1.1e17 at the thesis' 2950);
- Chicxulub itself: transient crater about 100 km wide and 30 km deep (Morgan et al. 2016);
- the thesis (plane model, dx = 5 km, t = 110 s): excavated mass 9e17 kg, transient crater 75 km,
  stratospheric dust 3e17 kg.
Discretisation allowance: the crater rim is located to one particle spacing on each side, so a diameter
carries +-2 dx (dx = 0.94 km at the default resolution 16, 5 km in thesis mode); the crater depth +-dx.
The default model's crater diameter was the same at twice the resolution (README), so a gap beyond that
allowance is a model difference, not a resolution one.
"""
import os

import numpy as np
import pytest

import warpsph as ws
from warpsph import cases

KT = cases.get("kt_impact")
D_SCALING, D_CHICXULUB = 92.6e3, 100e3
DEPTH_CHICXULUB = 30e3


@pytest.fixture(scope="module")
def modern(tmp_path_factory):
    return KT.run(out=str(tmp_path_factory.mktemp("kt")))          # the default model and resolution


def _dx(summary):
    p = summary["parameters"]
    return p["impactor_diameter"] / 2 / p["resolution"]


@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
def test_modern_default_runs(modern):
    s, m = modern.summary, modern.summary["metrics"]
    assert s["geometry"] == "axisymmetric" and s["parameters"]["gravity"] == pytest.approx(9.81)
    assert m["growth_stopped"]                                       # ended on the growth criterion
    assert m["energy_accounting_error"] < 0.03                       # the thesis' energy criterion
    for key in ("transient_crater_diameter", "transient_crater_depth", "crater_time", "excavated_mass",
                "stratosphere_mass", "fine_dust_mass", "layer_thickness", "pi_scaling_diameter",
                "pi_scaling_mass", "stratosphere_mass_thesis_method", "fine_dust_mass_thesis_method",
                "ejecta_mass_above_1kms", "ejecta_mass_above_1kms_scaling", "escaping_mass", "fine_dust_mass_low",
                "fine_dust_mass_high", "melt_mass", "vapour_mass", "ejecta_mu_velocity", "ejecta_mu_mass"):
        assert key in m and np.isfinite(m[key]), key
    # the scaling the metrics compare with is the hand value (BRIEF §3; the density of Tillotson basalt, 2700)
    assert m["pi_scaling_diameter"] == pytest.approx(92.57e3, rel=5e-3)
    assert m["pi_scaling_mass"] == pytest.approx(1.00523e17, rel=1e-4)


@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured 76.7 km (0.83 of pi-scaling), 14.0 km below the reference band "
                   "[92.6, 100] km widened by 2 dx = 1.9 km (78.0 km at resolution 80, GPU): a model difference "
                   "(docs/axisymmetric.md section 20; 75.3 km with pair_energy = symmetric); candidates: a vertical impact in axisymmetry, Collins strength without "
                   "damage or acoustic fluidisation, the transient crater taken at maximum cavity volume (t = 39 s "
                   "against the scaling's formation time of 54 s)")
def test_modern_crater_diameter_against_scaling_and_chicxulub(modern):
    m = modern.summary["metrics"]
    dx = _dx(modern.summary)
    D = m["transient_crater_diameter"]
    assert D_SCALING - 2 * dx <= D <= D_CHICXULUB + 2 * dx, f"D = {D / 1e3:.1f} km"


@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured 20.2 km (depth/diameter 0.26), 6.0 km below the band [26.2, 33.7] "
                   "km (Chicxulub's 30 km, D/2 sqrt 2 of the measured and of the scaling diameter, +- dx): "
                   "the modelled cavity is shallower than a simple transient crater; same candidates as the "
                   "diameter")
def test_modern_crater_depth_against_chicxulub(modern):
    """Depth between Chicxulub's 30 km and the scaling's D_tc / 2 sqrt 2 = 32.7 km, +- dx and +- the
    depth the scaling predicts for the measured diameter (depth/diameter of simple transient craters
    ~ 1 / 2 sqrt 2)."""
    m = modern.summary["metrics"]
    dx = _dx(modern.summary)
    d = m["transient_crater_depth"]
    lo = min(DEPTH_CHICXULUB, m["transient_crater_diameter"] / (2 * np.sqrt(2))) - dx
    hi = max(D_SCALING / (2 * np.sqrt(2)), DEPTH_CHICXULUB) + dx
    assert lo <= d <= hi, f"depth {d / 1e3:.1f} km, band [{lo / 1e3:.1f}, {hi / 1e3:.1f}] km"


@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured 1.64e17 kg = 1.63x the pi-scaling crater mass, beyond the band "
                   "1.005e17 kg x [0.94, 1.33] (the diameter band and its 2 dx allowance, cubed): the cavity is "
                   "narrower and shallower than the scaling's but fuller (volume 6.06e13 m^3, 1.30x the paraboloid "
                   "of its own diameter and depth)")
def test_modern_crater_mass_against_scaling(modern):
    m = modern.summary["metrics"]
    dx = _dx(modern.summary)
    M, M_pi = m["crater_mass"], m["pi_scaling_mass"]
    lo = M_pi * ((D_SCALING - 2 * dx) / D_SCALING) ** 3
    hi = M_pi * ((D_CHICXULUB + 2 * dx) / D_SCALING) ** 3
    assert lo <= M <= hi, f"crater mass {M:.3g} kg = {M / M_pi:.2f} x pi-scaling"


@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
def test_modern_report_files(modern):
    out = modern.out_dir
    for f in ("report.md", "report.json", "crater_profile.csv", "ejecta.csv", "ejecta.h5", "ejecta_snapshot.csv",
              "deposit.csv", "summary.json", "history.csv", "kt_impact.pvd"):
        assert os.path.isfile(os.path.join(out, f)), f
    header = open(os.path.join(out, "ejecta_snapshot.csv")).readline().strip()
    assert header == "particle,x0,y0,vx,vy,speed,angle_deg,mass,apex_altitude"
    header = open(os.path.join(out, "ejecta.csv")).readline().strip().split(",")
    from warpsph.analysis.launch import LAUNCH_COLUMNS
    assert header[:len(LAUNCH_COLUMNS)] == list(LAUNCH_COLUMNS) and "range_m" in header
    assert open(os.path.join(out, "deposit.csv")).readline().strip().split(",")[:3] == \
        ["distance_m", "thickness_m", "thickness_eq47_m"]


# ---- ejecta (issue 12): launch records against Housen & Holsapple 2011 and Collins et al. 2005 ---------------
# The targets are issue 12's acceptance windows around the references: mu within 0.55 +- 0.08 from both curves
# (HH2011 Table 3 case C2, non-porous rock: mu = 0.55); M(>1 km/s) within a factor 2 of the law's value for
# this impact; the ballistic deposit within a factor 3 of eq. 47 on the rings from 2 to 20 crater radii.

@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
def test_modern_ejecta_mu_from_mass(modern):
    m = modern.summary["metrics"]
    assert abs(m["ejecta_mu_mass"] - 0.55) <= 0.08, m["ejecta_mu_mass"]


@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured mu = 0.774 +- 0.049 from v(x) over 18-30.7 km with the HH2011 C2 "
                   "rim factor divided out, outside 0.55 +- 0.08 by 0.14; at an earlier commit (0.72 then, 0.81 at "
                   "twice the resolution) it moved with the comparison, not the physics: 0.43 without the rim factor, 0.52 with the C1 constants "
                   "(n2 = 1.5), 0.60 with the launch surface at 2 dx; the resolved range spans only a factor 1.8 "
                   "in launch position (R/a = 2.6); benchmarks/results/kt_ejecta.md")
def test_modern_ejecta_mu_from_velocity(modern):
    m = modern.summary["metrics"]
    assert abs(m["ejecta_mu_velocity"] - 0.55) <= 0.08, m["ejecta_mu_velocity"]


@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
def test_modern_ejecta_mass_above_1kms(modern):
    m = modern.summary["metrics"]
    ratio = m["ejecta_mass_above_1kms"] / m["ejecta_mass_above_1kms_scaling"]
    assert 0.5 <= ratio <= 2.0, ratio


@pytest.mark.xdist_group("kt_modern")
@pytest.mark.slow
def test_modern_deposit_against_eq47(modern):
    """Every ring from 2 to 20 crater radii within a factor 3 of eq. 47 (before the (r, z) stress rate of
    docs/axisymmetric.md section 15: 5 of 6, the outermost, 550-790 km, at 0.32 of it with few landings)."""
    m = modern.summary["metrics"]
    assert m["deposit_rings_within_factor3_eq47"] == 6


LITHO_RESOLUTION = 8     # the lithostatic checks' resolution (the case's default: 16)


def test_compression_isentrope_of_an_ideal_gas():
    """warpsph/initial.py `compression_isentrope` (the lithostatic target's u, docs/axisymmetric.md 16.12): for
    P = (gamma - 1) rho u the adiabat du = P d rho / rho^2 is u0 (rho / rho0)^(gamma - 1).  The trapezoidal rule on
    the 2e4-interval table over rho0..3 rho0 errs at second order in d rho (1.4e-6 with 200 intervals, so ~1e-10
    here): bound 1e-7."""
    from warpsph.initial import compression_isentrope
    from warpsph.materials import IdealGas, Material
    gas = Material("gas", rho0=2.0, eos=IdealGas(gamma=1.4), u0=3.0e5)
    rho = 2.0 * np.linspace(1.0, 3.0, 20001)
    u, _ = compression_isentrope(gas, rho)
    exact = 3.0e5 * (rho / 2.0) ** 0.4
    assert np.max(np.abs(u / exact - 1)) < 1e-7


@pytest.mark.slow
@pytest.mark.parametrize("physics", [{}, dict(hoop_terms="lattice", image_pressure="hydrostatic"), dict(porosity=0.2)],
                         ids=["default", "lattice_hydrostatic", "porous"])
def test_lithostatic_target_stays_at_rest(tmp_path, physics):
    """The default target without the impactor: max speed < 1 m/s over 60 s of simulated time and the
    surface does not drift (mean top-row displacement < 1 % of the default dx, 9.4 m) (issue 6); and no particle
    has u < 0 at any output: the initial u lies on the compression isentrope through (rho0, u0 = 0), and no
    decompression from it (nor the viscous heating) takes u below u0 (round-off: 1e-9 of max |u|).  Run at resolution
    8 (8x cheaper than the default 16): the settling does not depend on it.  Measured (docs/axisymmetric.md 16.12):
    max speed 0.166 m/s, drift 1.6 m, u_min +4.6 J/kg.  Before the isentropic u and the relaxation of 60 s with a
    damping time of 10 s (it was 30 s at 5 s, which overdamps the target's slowest modes): 0.951 m/s and 8.5 m at 8,
    u_min -4.5e3 J/kg.  The profile integrated with g instead of g / M (M the lattice gradient moment,
    warpsph/initial.py) gave 3.0 m/s and 97 m at 8.  With the opt-in pair (docs/axisymmetric.md 16.11): 0.001 m/s.
    The porous target (porosity 0.2, compacted along its crush curve): 0.282 m/s, 4.4 m, u_min +199 J/kg (before
    16.12: 1.039 m/s, 12.4 m and u_min -4.3e3 J/kg, so it failed all three)."""
    dx_default = KT.scene().dx
    sc = KT.scene(resolution=LITHO_RESOLUTION, **physics)
    sc.bodies = sc.bodies[:1]
    dx = sc.dx
    rows = ws.run(sc, out=str(tmp_path / "litho"), t_end=60.0, frames=12, quiet=True, write_frames=False,
                  track=lambda snap, sim: dict(
                      vmax=float(np.sqrt((snap["v"] ** 2).sum(1)).max()),
                      umin=float(snap["u"].min()), umax=float(np.abs(snap["u"]).max()),
                      top=float(np.mean(snap["x"][sim.arrays0["x"][:, 1] > -dx, 1] - sim.arrays0["x"][sim.arrays0["x"][:, 1] > -dx, 1])))
                  ).history
    assert max(r["vmax"] for r in rows) < 1.0
    assert max(abs(r["top"]) for r in rows) < 0.01 * dx_default
    assert min(r["umin"] for r in rows) >= -1e-9 * max(r["umax"] for r in rows)


@pytest.fixture(scope="module")
def thesis(tmp_path_factory):
    return KT.run(out=str(tmp_path_factory.mktemp("kt_thesis")), mode="thesis", frames=11)


@pytest.mark.xdist_group("kt_thesis")
@pytest.mark.slow
def test_thesis_mode_model(thesis):
    """The thesis' model: its lattice (target 76 x 45 and impactor 6 x 6 particles in the full model, half
    computed), plane geometry, no gravity, analysed at t = 110 s; energy within the thesis' 3 %."""
    s = thesis.summary
    assert s["geometry"] == "plane" and s["parameters"]["gravity"] == 0.0
    assert s["n_particles"] == 76 // 2 * 45 + 6 // 2 * 6
    assert s["t_end"] == pytest.approx(110.0)
    assert s["energy_error"] < 0.03


@pytest.mark.xdist_group("kt_thesis")
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="thesis mode against the thesis' own results (t = 110 s, dx = 5 km): "
                   "measured crater diameter 222 km vs 75 km (3.0x), excavated mass 3.3e18 vs 9e17 kg (3.6x), "
                   "stratospheric dust 1.9e18 vs 3e17 kg (6.4x); the crater has not stopped growing at 110 s "
                   "(no gravity).  Documented differences from the thesis' program: the Gaussian kernel is "
                   "truncated at 3h here (untruncated in the thesis), the crater rim is found from the floor "
                   "profile here (the thesis' rule is not given), the plane-to-ring mass conversion is the "
                   "thesis' crude step re-implemented, and the artificial-viscosity and time-step details of the "
                   "thesis' code are not known")
def test_thesis_mode_against_the_thesis(thesis):
    """Tolerances: the diameter +- 2 dx = 10 km (rim located to a particle spacing on each side); the masses
    a factor 2 (the thesis quotes one significant figure and converts particle masses to rings crudely;
    one ring particle near the rim is ~2e16 kg)."""
    m = thesis.summary["metrics"]
    dx = _dx(thesis.summary)
    gaps = dict(diameter=m["transient_crater_diameter"] / 75e3, excavated=m["excavated_mass"] / 9e17,
                stratosphere=m["stratosphere_mass_thesis_method"] / 3e17)
    assert abs(m["transient_crater_diameter"] - 75e3) <= 2 * dx, gaps
    assert 0.5 <= gaps["excavated"] <= 2.0, gaps
    assert 0.5 <= gaps["stratosphere"] <= 2.0, gaps
