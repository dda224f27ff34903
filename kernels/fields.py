"""Per-particle fields, declared once.

Every per-particle quantity of the solver is a `FieldDecl`: its name, type, SI unit, whether it is
integrated with a rate, when a scene has it, its name in the VTU frames, and (for a running quantity
such as a maximum) its update rule.  From the declarations come the device layout (the real-valued
fields of a scene are the rows of one (n_fields, n) array, `Fields.r`; their rates the rows of
`Rates.r`), the generic integrator loops (kernels/integrators.py), the host `State`, the checkpoint
datasets (`F/<name>`, `Rt/<name>`, ...) and the frame point data.

Adding a field: one `FieldDecl` here, plus its rate term in a pass if it has one.  Positions,
velocities and the deviatoric stress (vectors and tensors, integrated with their own kinematics and
the plastic return) are explicit members of the structs and declared here for their units and output.

This module imports nothing from the host layer.
"""

from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable

import numpy as np
import warp as wp

from .axisym import AXIS_POLY_DEGREE

REALS = {"fp32": wp.float32, "fp64": wp.float64}
VEC3 = {"fp32": wp.vec3f, "fp64": wp.vec3d}
MAT33 = {"fp32": wp.mat33f, "fp64": wp.mat33d}
# symmetric 3x3 tensors (the deviatoric stress, its rate, the artificial stress) are stored as their six
# components (xx, yy, zz, xy, xz, yz): 2/3 of the memory and of the traffic of a full mat33
SYM6 = {"fp32": wp.types.vector(6, wp.float32), "fp64": wp.types.vector(6, wp.float64)}


@wp.func
def sym_mat(s: Any):
    """The 3x3 matrix of a stored symmetric tensor."""
    return wp.matrix(s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2], shape=(3, 3))


@wp.func
def mat_sym(M: Any):
    """The stored form of a 3x3 tensor: its symmetric part."""
    h = type(M[0, 0])(0.5)
    return wp.vector(M[0, 0], M[1, 1], M[2, 2], h * (M[0, 1] + M[1, 0]), h * (M[0, 2] + M[2, 0]),
                     h * (M[1, 2] + M[2, 1]))


def pack_sym(a):
    """Host: (n, 3, 3) symmetric tensors -> (n, 6) stored components (the symmetric part)."""
    a = np.asarray(a)
    return np.stack([a[:, 0, 0], a[:, 1, 1], a[:, 2, 2], 0.5 * (a[:, 0, 1] + a[:, 1, 0]),
                     0.5 * (a[:, 0, 2] + a[:, 2, 0]), 0.5 * (a[:, 1, 2] + a[:, 2, 1])], axis=1)


def unpack_sym(s):
    """Host: (n, 6) stored components -> (n, 3, 3) symmetric tensors."""
    s = np.asarray(s)
    return s[:, [[0, 3, 4], [3, 1, 5], [4, 5, 2]]]


def _always(spec):
    return True


@dataclass(frozen=True)
class FieldDecl:
    name: str
    dtype: str                          # "real", "vec3" or "mat33" (a symmetric tensor, stored as SYM6)
    unit: str
    doc: str
    group: str = "state"                # "state": integrated/persistent (F); "work": derived per step (Wk)
    rate: Callable = None               # spec -> bool: integrated with a rate (None: never)
    active: Callable = _always          # spec -> bool: the scene has this field
    output: str | None = None           # point-data name in frames (None: not written)
    update: Any = None                  # @wp.func (old, P, rho, u) -> new, applied in pass 1 (running values)
    initial: float = 0.0                # value at t = 0 when the scene does not give one
    option: str | None = None           # the name a scene asks for it by (Physics.fields); None: by the physics
    origin_axis: int = -1               # a position component: stored relative to the internal origin's
    #                                     component `origin_axis`, which every host view adds back

    def has_rate(self, spec):
        return self.rate is not None and bool(self.rate(spec))


# Running maximum of the pressure seen by a particle (peak shock pressure; Pierazzo et al. 1997,
# Icarus 127, 408, for its use with tracers).
@wp.func
def running_max_pressure(old: Any, P: Any, rho: Any, u: Any):
    return wp.max(old, P)


def _porous(spec):
    return spec.porous


def _fracture(spec):
    return spec.fracture


def _asked(*options):
    return lambda s: any(o in s.extra_fields for o in options)


# Launch records of ejecta (kernels/ejecta.py writes them once per particle): the state at the end of the
# first step in which the particle is above the launch surface moving upward and not inward.
_LAUNCH = dict(active=_asked("launch_records"), option="launch_records")

FIELDS = (
    # explicit members (vectors and tensors)
    FieldDecl("x", "vec3", "m", "position"),
    FieldDecl("v", "vec3", "m/s", "velocity", rate=_always, output="velocity"),
    FieldDecl("S", "mat33", "Pa", "deviatoric stress (axisymmetric: S_thth in [2, 2])",
              rate=lambda s: s.strength, output="deviatoric_stress"),
    # real-valued state fields: rows of Fields.r
    FieldDecl("rho", "real", "kg/m^3", "density", rate=lambda s: s.density != "summation", output="density"),
    FieldDecl("u", "real", "J/kg", "specific internal energy", rate=_always, output="internal_energy"),
    FieldDecl("eps_p", "real", "1", "equivalent plastic strain", active=lambda s: s.plastic,
              output="plastic_strain"),
    # ε-α porosity (kernels/eos.py), where a material of the scene is porous: the distension and the
    # volumetric strain that drives it (d eps_v/dt = -(1/rho) d rho/dt)
    FieldDecl("alpha", "real", "1", "distension alpha = rho_s/rho (matrix over bulk density)", rate=_porous,
              active=_porous, output="distension", initial=1.0),
    FieldDecl("eps_v", "real", "1", "volumetric strain ln(V/V0) of the compaction law", rate=_porous,
              active=_porous, output="volumetric_strain"),
    # Grady-Kipp tensile fracture (kernels/fracture.py), where a material of the scene has fracture: the cube
    # root of the damage (rated) and the particle's flaws in compact form (assigned on the host, then constant)
    FieldDecl("damage_t", "real", "1", "cube root D^(1/3) of the tensile (Grady-Kipp) damage", rate=_fracture,
              active=_fracture, output="tensile_damage_cbrt"),
    FieldDecl("flaw_n", "real", "1", "number of flaws of the particle", active=_fracture, output="flaw_count"),
    # (1e30 where a particle has no flaws: never reached, and two of them still sum finitely in fp32's guard)
    FieldDecl("flaw_eps_min", "real", "1", "activation strain of the particle's weakest flaw", active=_fracture,
              output="flaw_strain_min", initial=1.0e30),
    FieldDecl("flaw_eps_max", "real", "1", "activation strain of the particle's strongest flaw", active=_fracture,
              initial=1.0e30),
    FieldDecl("peak_pressure", "real", "Pa", "running maximum of the pressure (peak shock pressure)",
              active=_asked("peak_pressure", "launch_records"), option="peak_pressure", output="peak_pressure",
              update=running_max_pressure, initial=-3.0e38),
    FieldDecl("launch_time", "real", "s", "time of launch (-1: not launched)", initial=-1.0,
              output="launch_time", **_LAUNCH),
    *(FieldDecl(f"launch_x{k}", "real", "m", f"position component {k} at launch", origin_axis=k, **_LAUNCH)
      for k in range(3)),
    *(FieldDecl(f"launch_v{k}", "real", "m/s", f"velocity component {k} at launch", **_LAUNCH) for k in range(3)),
    FieldDecl("launch_peak_pressure", "real", "Pa", "peak pressure before launch", **_LAUNCH),
    # work fields (derived in each step; checkpointed for a bitwise restart)
    FieldDecl("P", "real", "Pa", "pressure", group="work", output="pressure"),
    FieldDecl("cs", "real", "m/s", "bulk sound speed from the EOS", group="work", output="sound_speed"),
    FieldDecl("R", "mat33", "m^2/s^2/(kg/m^3)", "artificial stress tensor (Monaghan 2000)", group="work",
              active=lambda s: s.artificial_stress),
    FieldDecl("edot", "real", "1/s", "equivalent strain rate sqrt(2/3 e':e')", group="work",
              active=lambda s: s.strain_rate),
    # corrected kernel gradient (Physics(gradient="corrected"), kernels/correction.py): the particle's
    # correction matrix B = (sum_j V_j (x_j - x_i) (x) grad W_ij)^-1, symmetric; written in pass 1, read in pass 2
    FieldDecl("B", "mat33", "1", "kernel-gradient correction matrix (Randles & Libersky 1996)", group="work",
              active=lambda s: s.corrected),
    # limited viscosity (Physics(av_limiter="van_leer"), kernels/terms.py): the strain rate D = sym(L) of pass 1,
    # from which pass 2 reconstructs each pair's approach speed at the pair's midpoint
    FieldDecl("D", "mat33", "1/s", "strain rate sym(dv/dx) of the velocity reconstruction (limited viscosity)",
              group="work", active=lambda s: s.av_limiter),
)
BY_NAME = {f.name: f for f in FIELDS}
OPTIONAL = tuple(dict.fromkeys(f.option for f in FIELDS if f.option))   # what a scene may ask for by name
LAUNCH = tuple(f.name for f in FIELDS if f.option == "launch_records")
EXPLICIT = ("x", "v", "S")


@dataclass(frozen=True)
class Layout:
    """Which declared fields a scene has, and the rows of the real-valued ones."""

    reals: tuple          # names of the real state fields, in row order of Fields.r (rated ones first)
    rated: tuple          # names of the real state fields with a rate: rows 0 .. len(rated)-1 of Fields.r
    #                       and the rows of Rates.r, in the same order
    work: tuple           # names of the active work fields

    def col(self, name):
        return self.reals.index(name)

    def rate_col(self, name):
        return self.rated.index(name)

    def has(self, name):
        return name in self.reals or name in self.work

    def updates(self):
        """(row, update func) of the running fields."""
        return tuple((self.col(n), BY_NAME[n].update) for n in self.reals if BY_NAME[n].update is not None)


@lru_cache(maxsize=None)
def layout(spec):
    active = [f.name for f in FIELDS if f.group == "state" and f.dtype == "real" and f.active(spec)]
    rated = tuple(n for n in active if BY_NAME[n].has_rate(spec))
    reals = rated + tuple(n for n in active if n not in rated)
    work = tuple(f.name for f in FIELDS if f.group == "work" and f.active(spec))
    return Layout(reals, rated, work)


MAX_MIRRORS = 5          # mirror planes and walls per scene (a 3D half-space: its symmetry plane and 4 walls)


@lru_cache(maxsize=None)
def mirror_vectors(precision):
    """Warp vector types of the per-mirror constants: (int axis, real position/side), MAX_MIRRORS long."""
    return wp.types.vector(MAX_MIRRORS, wp.int32), wp.types.vector(MAX_MIRRORS, REALS[precision])


@lru_cache(maxsize=None)
def axis_poly_vector(precision):
    """Warp vector type of the axis factor's polynomial coefficients (kernels/axisym.py)."""
    return wp.types.vector(AXIS_POLY_DEGREE + 1, REALS[precision])


@lru_cache(maxsize=None)
def struct_types(precision):
    """Warp structs for one precision: the state, its rates, per-particle work arrays, constants."""
    real, vec3, sym6 = REALS[precision], VEC3[precision], SYM6[precision]
    veci_m, vecr_m = mirror_vectors(precision)
    vecr_a = axis_poly_vector(precision)

    @wp.struct
    class Fields:          # the state: explicit vectors/tensors and the real rows of `FIELDS`
        x: wp.array(dtype=vec3)
        v: wp.array(dtype=vec3)
        S: wp.array(dtype=sym6)         # deviatoric stress (symmetric: six components)
        r: wp.array2d(dtype=real)

    @wp.struct
    class Rates:           # time derivatives (position rate = v + dx)
        dx: wp.array(dtype=vec3)      # XSPH correction to the position rate (unused without XSPH)
        dv: wp.array(dtype=vec3)
        dS: wp.array(dtype=sym6)
        r: wp.array2d(dtype=real)     # rates of the rated real fields (Layout.rated order)

    @wp.struct
    class Work:            # per-particle quantities derived in a step (length 1 where inactive)
        P: wp.array(dtype=real)
        cs: wp.array(dtype=real)
        R: wp.array(dtype=sym6)
        edot: wp.array(dtype=real)
        B: wp.array(dtype=sym6)         # corrected gradient: the correction matrix (length 1 when off)
        D: wp.array(dtype=sym6)         # limited viscosity: the strain rate sym(L) (length 1 when off)

    @wp.struct
    class Consts:          # run-time scalars (changing them needs no recompilation)
        h: real
        inv_h: real
        support: real
        support2: real
        radius: real                   # hash-grid query radius = support + skin
        wnorm: real                    # sigma_d / h^d
        dwnorm: real                   # sigma_d / h^(d+1)
        av_alpha: real
        av_beta: real
        av_eps_h2: real                # eps h^2 in the viscosity denominator
        as_eps: real
        as_n: real
        as_winv: real                  # 1 / W(dx)
        xsph_eps: real
        cfl: real
        skin: real
        gravity: vec3
        damping: real                  # 1/tau of the relaxation damping
        mirror_axis: veci_m            # MAX_MIRRORS planes (the first n_mirrors are used)
        mirror_pos: vecr_m
        mirror_side: vecr_m            # +1: particles live at x_k > c, -1: at x_k < c
        domain_lo: vec3                # particles outside [domain_lo, domain_hi] trip a guard
        domain_hi: vec3
        wall_mask: int                 # bit p set: mirror p is a rigid wall (contact, no tension)
        launch_level: real             # height of the launch surface (vertical axis: y in 2D, z in 3D)
        launch_axis: vec3              # a point on the impact axis (its horizontal components are used)
        axis_poly: vecr_a              # axis factor: 2 sigma_2 G(q) (kernels/axisym.py; unused unless Spec.axis_factor)

    return Fields, Rates, Work, Consts
