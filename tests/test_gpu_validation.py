"""The issues' checks at the resolutions the issues name, where those need a GPU (marker `cuda`).

    python -m pytest -m cuda -q tests/test_gpu_validation.py    (400 s on one H200, 2026-12-24: 1 passed, 6 xfailed;
                                                                 benchmarks/results/gpu_validation_h200.txt)

Each check here is the one its issue states, at the issue's resolution; the CPU suite keeps the cheaper
checks of the same models (tests/test_kt_oblique.py, tests/test_axisymmetric.py, tests/test_pierazzo2008.py).
At the CPU suite's resolutions these checks fail for reasons of resolution alone, so they are run here only.
WARPSPH_CUDA_TEST_DEVICE=cpu runs them on the CPU (hours).

References (as in the CPU files):
- issue 16: vertical 3D against axisymmetric at 16 particles per impactor radius: D_tc within 5 %, crater mass
  within 10 %, along/across within 3 %; D_tc(theta)/D_tc(90) = (sin theta)^(1/3) (Collins, Melosh & Marcus 2005,
  MAPS 40, 817, eq. 21; Chapman & McKinnon 1986) within 10 % at 45 and 60 deg;
- issue 10: iron_bar axisymmetric against 3D at 20 across ("3D at 20 on the GPU"): L1/L0 within 1 %, footprint
  D1/D0 within 3 %;
- issue 13: Pierazzo et al. 2008 (MAPS 43, 1917) at 20 km/s, 20 particles per projectile radius: the decay
  exponent n over 4 <= r/a <= 10 inside the eight codes' 2.3 +- 0.1;
- issue 13: Nakamura & Fujiwara 1991 at 48 particles per target radius, the first resolution whose particles
  resolve the experiment's fine-fragment range 1e-5 .. 5e-4 M_t (one particle 2.2e-6 M_t): the largest fragment
  and the cumulative slope over that range within 30 % of the experiment's 0.31 and 0.6 (references and tolerance
  as in tests/test_fracture.py).
"""
import math
import os

import pytest

from warpsph import cases

pytestmark = pytest.mark.cuda

GPU = os.environ.get("WARPSPH_CUDA_TEST_DEVICE", "cuda:0")
KT = cases.get("kt_impact")
RES_3D = 16                      # issue 16: "3D vertical and 60 deg at 16 particles per impactor radius on one H100"


@pytest.fixture(scope="module")
def oblique(tmp_path_factory):
    runs = {}

    def get(angle):
        if angle not in runs:
            r = KT.run(out=str(tmp_path_factory.mktemp(f"a{angle:g}")), geometry="3d", angle=float(angle),
                       resolution=RES_3D, write_frames=False, device=GPU)
            runs[angle] = r.summary["metrics"]
        return runs[angle]
    return get


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured at resolution 16 (H200 and H100, benchmarks/results/kt_oblique.md): "
                   "round (along/across 1.000), D_tc +6.2 % and crater mass +31 % against (r, z) in the same 2.5 L x 2 L "
                   "block (73.1 against 68.8 km, the (r, z) run on the CPU; +12.0 % and +32 % with pair_energy = "
                   "symmetric, the (r, z) default until 2026-12-25, and +8.4 % and +26 % before the (r, z) stress "
                   "rate of docs/axisymmetric.md section 15); unconfined (6 L x 6 L, resolution 12, pair_energy = "
                   "symmetric) D_tc +15.1 % (+11.8 % before): bounded by the (r, z) formulation (issue 10, "
                   "docs/axisymmetric.md sections 8, 11, 15 and 20)")
def test_vertical_3d_against_axisymmetric_at_16(oblique, tmp_path_factory):
    m3 = oblique(90)
    from warpsph.cases.kt_impact import TARGET_3D
    L = KT.values()["impactor_diameter"]
    ax = KT.run(out=str(tmp_path_factory.mktemp("axi")), resolution=RES_3D, target_radius=TARGET_3D[0] * L,
                target_depth=TARGET_3D[1] * L, write_frames=False, device=GPU).summary["metrics"]
    print("3D", m3["transient_crater_diameter"], m3["crater_mass"], "(r, z)", ax["transient_crater_diameter"],
          ax["crater_mass"])
    assert m3["transient_crater_diameter_along"] / m3["transient_crater_diameter_across"] == pytest.approx(1, abs=0.03)
    assert m3["transient_crater_diameter"] == pytest.approx(ax["transient_crater_diameter"], rel=0.05)
    assert m3["crater_mass"] == pytest.approx(ax["crater_mass"], rel=0.10)


@pytest.mark.slow
@pytest.mark.parametrize("angle", [
    60,
    pytest.param(45, marks=pytest.mark.xfail(strict=True, reason="measured at resolution 16 (one H100): "
                 "D_tc(45)/D_tc(90) = 0.989 against (sin 45)^(1/3) = 0.891, +11.0 % (1.024, +14.9 %, in the run "
                 "before docs/axisymmetric.md 16.12, which took the output at 30 s: since, the 45 deg volumes at 27 "
                 "and 30 s differ by 0.1 % and D there by 3.5 %); over the outputs within 1 % of the largest volume "
                 "the ratio spans 0.967-1.043 (+8.6 "
                 "to +17 %) at 3-s outputs and 0.993-1.028 (+11.4 to +15.4 %) at 1-s outputs (section 17); "
                 "the volume ratio 0.75 "
                 "(sin 45 = 0.71); D nearly independent of the angle above 45 deg, as Davison & Collins 2022 and "
                 "Elbeshausen et al. 2009 report")),
])
def test_angle_scaling_sin_one_third_at_16(oblique, angle):
    """Measured at 16: D_tc(60)/D_tc(90) = 1.011 against 0.953 (+6.1 %)."""
    m90, m = oblique(90), oblique(angle)
    law = math.sin(math.radians(angle)) ** (1 / 3)
    print(angle, m["transient_crater_diameter"] / m90["transient_crater_diameter"], law)
    assert m["crater_centre_offset"] > 0                                  # the crater moves downrange
    assert m["transient_crater_diameter"] / m90["transient_crater_diameter"] == pytest.approx(law, rel=0.10)


@pytest.mark.slow
@pytest.mark.xfail(reason="measured at 20 across (CPU): D1/D0 1.7032 vs 3D 1.750 (-2.7 %, within 3 %), L1/L0 0.8378 "
                          "vs 0.8255 (+1.5 %); with pair_energy = symmetric, the (r, z) default until 2026-12-25, "
                          "1.5555 (-11.1 %) and 0.8323 (+0.8 %)", strict=True)
def test_bar_matches_3d_at_20_across(tmp_path):
    """iron_bar, default physics: L1/L0 within 1 % and D1/D0 within 3 % of 3D at 20 across."""
    got = {}
    for g in ("axisymmetric", "3d"):
        res = cases.get("iron_bar").run(out=str(tmp_path / g), write_frames=False, geometry=g, resolution=20,
                                        device=GPU)
        got[g] = res.summary["metrics"]
    ax, d3 = got["axisymmetric"], got["3d"]
    print("D1/D0", ax["footprint_ratio"], d3["footprint_ratio"], "L1/L0", ax["length_ratio"], d3["length_ratio"])
    assert abs(ax["length_ratio"] / d3["length_ratio"] - 1) < 0.01
    assert abs(ax["footprint_ratio"] / d3["footprint_ratio"] - 1) < 0.03


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured n = 2.422 over 4 <= r/a <= 10 at 20 particles per radius (CPU and "
                   "H100), 0.022 above the codes' 2.3 + 0.1 (their individual values 2.27-2.53); 2.257 / 2.48 at 10 / 40 "
                   "per radius (Richardson 2.51): n grows with resolution at 20 km/s")
def test_pierazzo_decay_exponent_20kms(tmp_path):
    m = cases.get("pierazzo2008").run(out=str(tmp_path / "p20"), velocity=2e4, write_frames=False,
                                      device=GPU).summary["metrics"]
    print("n", m["decay_exponent"])
    assert 2.3 - 0.1 <= m["decay_exponent"] <= 2.3 + 0.1


NF_RES = 48                      # 464,133 particles; one particle is 2.2e-6 of the target


@pytest.fixture(scope="module")
def nf48(tmp_path_factory):
    """The experiment's 30-degree shot at 48 per radius, the slope fitted over the experiment's own range."""
    return cases.get("nakamura_fujiwara").run(out=str(tmp_path_factory.mktemp("nf48")), resolution=NF_RES,
                                              fit_from=1e-5, fit_to=5e-4, write_frames=False,
                                              device=GPU).summary["metrics"]


@pytest.mark.slow
@pytest.mark.parametrize("metric, reference", [
    pytest.param("largest_fragment_fraction", 0.31, marks=pytest.mark.xfail(strict=True, reason=(
        "measured 0.435 at 48 (one H100, one H200 and the 2-core CPU, identical to 17 digits; 0.383 / 0.370 / 0.385 at "
        "16 / 20 / 32): +40 %, the largest fragment grows with resolution"))),
    pytest.param("fragment_slope", 0.6, marks=pytest.mark.xfail(strict=True, reason=(
        "measured 0.409 over 1e-5 .. 5e-4 M_t at 48 (85 fragments of 5-230 particles) on the 2-core CPU, -32 %; "
        "the H100 run of the scene and this test on an H200 (0.4091) match that run"))),
])
def test_nakamura_fujiwara_at_48(nf48, metric, reference):
    """Within 30 % of the experiment (Nakamura & Fujiwara 1991; tolerance as in tests/test_fracture.py)."""
    print(metric, nf48[metric], "reference", reference)
    assert abs(nf48[metric] - reference) <= 0.30 * reference
