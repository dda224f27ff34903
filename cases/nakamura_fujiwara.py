"""The Nakamura & Fujiwara 1991 (Icarus 92, 132) basalt-sphere impact, the validation shot of Benz & Asphaug 1994
(Icarus 107, 98; BA94): a 0.2 g nylon sphere at 3.2 km/s into a 6 cm basalt sphere; the largest fragment and the
cumulative fragment-mass distribution.

Model: 3D, full spheres, the experiment's oblique shot (30 degrees from the normal: impact parameter half the
target radius, as the later MPM and SWIFT set-ups of the same shot carry it; BA94 ran it in 3D), 16 particles
per target radius (17285 particles, ~40 s on 2 CPU cores); or `--set geometry=axisymmetric`: the head-on shot,
40 particles per radius (2542 particles, ~10 s), an approximation that shatters the target far more (see
benchmarks/results/fracture.md).
- Target: basalt, Tillotson EOS and shear modulus of Benz & Asphaug 1999 Table II (BASALT_TILLOTSON, 22.7 GPa),
  von Mises yield 3.5 GPa (BA99 Table II; miluphcuda's Nakamura set-up carries the same), no tensile cut-off,
  Grady-Kipp fracture with the Weibull flaws `weibull` (default BA94: m = 8.5, k = 5e34 /m^3; warpsph.materials.
  BASALT_WEIBULL lists the alternatives and their sources), flaws seeded by `seed`.
- Projectile: nylon 6/6, Mie-Grueneisen rho0 = 1140 kg/m^3, c0 = 2570 m/s, s = 1.849 (Marsh 1980, LASL Shock
  Hugoniot Data, nylon), Gamma0 = 0.87 (an estimate of the order of polymers'), strengthless; radius from the
  mass: 3.47 mm for 0.2 g (the lattice sphere's particle masses scaled to give exactly that mass).  Its own
  contact group (it rebounds or sticks as the stresses say).
- Run: cubic kernel, KDK, adaptive dt, to t_end = 40 us (the fragments were compared at 40 us in the SPH runs the
  references quote; beyond ~55 us an expanding debris particle reaches zero density in the axisymmetric run at
  resolution 60); `resolution` = particles per target radius.

Fragments (warpsph.analysis.fragments): connected components of particles joined by bonds shorter than 1.5 dx
between particles both with D < 1; a fully damaged particle is its own fragment; axisymmetric masses are rings
(2 pi m).
Metrics: `largest_fragment_fraction` (largest target fragment / target mass) and `fragment_slope` b of the
cumulative number N(> m) ~ (m/M_t)^-b over fit_from <= m/M_t <= fit_to, against the experiment (0.31, BA94's
3D SPH 0.30) and the power law of the experiment's fine fragments (b = 0.6); see tests/test_fracture.py for the
sources of these numbers.  OUT/fragments.csv lists every fragment's mass (`mass_kg`, `mass_fraction`).
"""
from math import cos, pi, radians, sin, sqrt

import numpy as np

from warpsph.analysis.fragments import cumulative_slope, fragment_masses
from warpsph.errors import InputError
from warpsph.io import write_text
from warpsph.materials import BASALT_TILLOTSON, BASALT_WEIBULL, Material, MieGruneisen, VonMises
from warpsph.params import Param
from warpsph.scene import Disc, Scene, Sphere

from . import Case, register

# Nakamura & Fujiwara 1991 shot and the published comparisons (sources in tests/test_fracture.py):
REFERENCE = dict(largest_fragment_fraction_experiment=0.31, largest_fragment_fraction_ba94=0.30,
                 fragment_slope_experiment=0.6)

PARAMS = [
    Param("resolution", None, "1", kind="int", lo=5, hi=400, optional=True,
          help="particles per target radius (3D 16, axisymmetric 40)"),
    Param("velocity", 3.2e3, "m/s", lo=1.0, hi=2e4, help="impact speed (head-on)"),
    Param("projectile_mass", 0.2e-3, "kg", lo=1e-7, hi=1.0, help="nylon projectile mass"),
    Param("target_diameter", 0.06, "m", lo=1e-3, hi=10.0, help="basalt sphere diameter"),
    Param("weibull", "BA94", kind="choice", choices=tuple(BASALT_WEIBULL),
          help="Weibull flaw parameters: BA94 (m 8.5, k 5e34 /m^3), S16 (8, 5e34), BA99 (9, 4e35), N07 (16, 1e61)"),
    Param("seed", 0, "1", kind="int", lo=0, hi=2 ** 31 - 1, help="seed of the flaw assignment"),
    Param("geometry", "3d", kind="choice", choices=("3d", "axisymmetric"),
          help="3D (full spheres, the experiment's oblique shot) or axisymmetric (head-on only)"),
    Param("angle", None, "deg", lo=0.0, hi=80.0, optional=True,
          help="impact angle from the normal (3D 30: the experiment's impact parameter R/2; axisymmetric 0)"),
    Param("fit_from", 1e-3, "1", lo=1e-9, hi=1.0, help="fragment-slope fit from m/M_t"),
    Param("fit_to", 3e-2, "1", lo=1e-9, hi=1.0, help="fragment-slope fit up to m/M_t"),
]

NYLON = MieGruneisen(c0=2570.0, s=1.849, gamma0=0.87)
NYLON_RHO0 = 1140.0


def mode_defaults(v):
    return dict(resolution=16, angle=30.0) if v["geometry"] == "3d" else dict(resolution=40, angle=0.0)


def basalt_target(weibull="BA94"):
    return Material("basalt_nf91", rho0=2700.0, eos=BASALT_TILLOTSON, shear_modulus=22.7e9, strength=VonMises(3.5e9),
                    cs_floor=sqrt(BASALT_TILLOTSON.A / 2700.0), fracture=BASALT_WEIBULL[weibull],
                    source="Benz & Asphaug 1999 Table II (Tillotson, G, Y); Weibull flaws " + weibull)


def build(v):
    if not v["fit_from"] < v["fit_to"]:
        raise InputError(f"parameters fit_from = {v['fit_from']:g} < fit_to = {v['fit_to']:g} are required")
    R = v["target_diameter"] / 2
    dx = R / v["resolution"]
    a = (3 * v["projectile_mass"] / (4 * pi * NYLON_RHO0)) ** (1 / 3)
    three = v["geometry"] == "3d"
    if v["angle"] > 0 and not three:
        raise InputError(f"parameter angle = {v['angle']:g} needs geometry = 3d (axisymmetric shots are head-on)")
    scene = Scene(geometry=v["geometry"], dx=dx)
    nylon = Material("nylon", NYLON_RHO0, NYLON, cs_floor=0.0, source="Marsh 1980 (nylon Hugoniot)")
    # the projectile touches the target at t = 0 (about one dx between the nearest particles), on the line of
    # centres at `angle` from the velocity (impact parameter (R + a) sin(angle)); velocity along -y (-z in 3D)
    d = R + a + 0.5 * dx
    if three:
        th = radians(v["angle"])
        scene.add_body(Sphere((0.0, 0.0, 0.0), R), basalt_target(v["weibull"]), name="target")
        scene.add_body(Sphere((d * sin(th), 0.0, d * cos(th)), a), nylon, velocity=(0.0, 0.0, -v["velocity"]),
                       name="projectile")
    else:
        scene.add_body(Disc((0.0, 0.0), R), basalt_target(v["weibull"]), name="target")
        scene.add_body(Disc((0.0, d), a), nylon, velocity=(0.0, -v["velocity"], 0.0), name="projectile")
    scene.with_physics(flaw_seed=int(v["seed"]))

    def exact_mass(arrays, sc):
        """The lattice sphere of a few dx has not quite the projectile's mass: its particle masses are scaled so
        that the projectile weighs projectile_mass (rings: 2 pi m per radian)."""
        proj = arrays["body"] == 1
        arrays["m"][proj] *= v["projectile_mass"] / (sc.ring_factor() * arrays["m"][proj].sum())
    scene.initializers.append(exact_mass)
    scene.projectile_radius = a
    return scene


def fragment_metrics(snap, scene, v):
    """Fragments of the target at the end (see the module docstring): the metrics and the masses, descending."""
    tgt = snap["body"] == 0
    D = np.minimum(np.maximum(snap["damage_t"][tgt], 0.0), 1.0) ** 3
    mass = scene.ring_factor() * snap["m"][tgt]
    masses, _ = fragment_masses(snap["x"][tgt, :scene.dim], D, mass, 1.5 * scene.dx)
    M = mass.sum()
    return masses, dict(largest_fragment_fraction=float(masses[0] / M),
                second_fragment_fraction=float(masses[1] / M) if len(masses) > 1 else 0.0,
                fragment_slope=cumulative_slope(masses, M, v["fit_from"], v["fit_to"]),
                n_fragments=int(len(masses)), fully_damaged_mass_fraction=float(mass[D >= 1.0].sum() / M),
                mean_damage=float(np.sum(mass * D) / M), smallest_fragment_fraction=float(masses[-1] / M))


def metrics(result, v):
    result._fragments, out = fragment_metrics(result.snapshot, result.sim.scene, v)
    out.update(projectile_radius=result.sim.scene.projectile_radius, fit_from=v["fit_from"], fit_to=v["fit_to"],
               **{f"reference_{k}": val for k, val in REFERENCE.items()})
    return out


def report(result, v):
    """OUT/fragments.csv: every target fragment's mass, descending (refit the slope over any range from it)."""
    if not hasattr(result, "_fragments"):
        return
    masses = result._fragments
    M = float(np.sum(masses))
    write_text(f"{result.out_dir}/fragments.csv", "mass_kg,mass_fraction\n"
               + "".join(f"{m:.9g},{m / M:.9g}\n" for m in masses))


CASE = register(Case(
    name="nakamura_fujiwara",
    description="Nakamura & Fujiwara 1991 / Benz & Asphaug 1994: 0.2 g nylon at 3.2 km/s into a 6 cm basalt "
                "sphere (Grady-Kipp fracture); largest fragment and fragment-mass slope",
    params=PARAMS, build=build, t_end=40e-6, frames=8, metrics=metrics, report=report, mode_defaults=mode_defaults))
