"""Geometry pieces: plane strain, axisymmetric (r, z) and 3D share one set of pair kernels; what
differs is collected here as small functions selected per scene with `wp.static`.

Axisymmetric formulation (issue 7): particles carry the mass per radian m = rho r A (ring mass / 2 pi);
the pair sums run in the (r, z) half-plane with 2D kernels and the planar mass mu = m / r.  Momentum
in the form of Garcia-Senz, Relano, Cabezon & Bravo 2009 (MNRAS 392, 346, eq. 18 with eta = rho r):
dv_i/dt = sum_j m_j (sigma_i/(rho_i^2 r_i) + sigma_j/(rho_j^2 r_j)) . grad_i W_ij - sigma_thth,i/(rho_i r_i) e_r,
which conserves axial momentum pairwise; hoop strain rate v_r/r and the hoop stress S_thth follow
Petschek & Libersky 1993 (JCP 109, 76, eqs. 9-12).  The axis is a mirror (reflected ghosts, r -> -r,
with a signed radius weight, so that sum_j mu_j r_j grad W reproduces grad r = e_r up to the axis).
"""
from typing import Any

import warp as wp

from . import axisym as ax

PLANE, AXISYMMETRIC, THREE_D = "plane", "axisymmetric", "3d"
GEOMETRIES = (PLANE, AXISYMMETRIC, THREE_D)
# the kernels' variant of axisymmetric geometry with the normalised hoop terms (Physics.hoop_terms)
AXISYMMETRIC_CONSISTENT = "axisymmetric_consistent"


def is_axisymmetric(kind):
    return kind in (AXISYMMETRIC, AXISYMMETRIC_CONSISTENT)


def kernel_dim(kind):
    return 3 if kind == THREE_D else 2


# Radius weight w(x): 1 in plane strain and 3D, the signed radius x[0] in axisymmetric geometry.
@wp.func
def weight_flat(x: Any):
    return type(x[0])(1.0)


@wp.func
def weight_axisym(x: Any):
    return x[0]


# Hoop terms (zero in plane strain and 3D).  k is the SPH estimate of grad r of the pair sums (used by
# the normalised variant only).
@wp.func
def hoop_rate_flat(x: Any, v: Any, k: Any):
    return type(x[0])(0.0)


@wp.func
def hoop_force_flat(x: Any, v: Any, P: Any, S_thth: Any, rho: Any, k: Any):
    return type(x)(), type(P)(0.0)


# Hoop velocity gradient L_thth = v_r / r (Petschek & Libersky 1993, eq. 10).
@wp.func
def hoop_rate_axisym(x: Any, v: Any, k: Any):
    return v[0] / x[0]


# Hoop force per unit mass -sigma_thth/(rho r) e_r = (P - S_thth)/(rho r) e_r (Garcia-Senz et al. 2009
# eq. 18, Petschek & Libersky 1993 eq. 11) and the matching pressure work -P v_r/(rho r) in du/dt.
@wp.func
def hoop_force_axisym(x: Any, v: Any, P: Any, S_thth: Any, rho: Any, k: Any):
    r = x[0]
    f = type(x)()
    f[0] = (P - S_thth) / (rho * r)
    return f, -P * v[0] / (rho * r)


def scaled_hoop_terms(hoop_rate, hoop_force, factor):
    """The geometry's hoop rate and hoop force (with its work) x `factor` (Physics.hoop_terms = "lattice": the
    kernel's lattice gradient moment M; docs/axisymmetric.md 16.11); v.f + du stays 0 per particle."""
    @wp.func
    def rate(x: Any, v: Any, k: Any):
        return type(x[0])(factor) * hoop_rate(x, v, k)

    @wp.func
    def force(x: Any, v: Any, P: Any, S_thth: Any, rho: Any, k: Any):
        f, du = hoop_force(x, v, P, S_thth, rho, k)
        return type(P)(factor) * f, type(P)(factor) * du
    return rate, force


GEOMETRY_FUNCS = {
    PLANE: (weight_flat, hoop_rate_flat, hoop_force_flat),
    THREE_D: (weight_flat, hoop_rate_flat, hoop_force_flat),
    AXISYMMETRIC: (weight_axisym, hoop_rate_axisym, hoop_force_axisym),
    # the hoop terms normalised like the pair gradient (kernels/axisym.py; issue 10, opt-in)
    AXISYMMETRIC_CONSISTENT: (weight_axisym, ax.hoop_rate_consistent, ax.hoop_force_consistent),
}


# Mirror images across an axis-aligned plane x_k = c (symmetry planes, rigid free-slip walls, the
# axis r = 0): position 2c - x_k, vector component k negated, tensor R S R with R = diag(+-1).
@wp.func
def reflect_point(x: Any, k: int, c: Any):
    y = x
    y[k] = type(c)(2.0) * c - x[k]
    return y


@wp.func
def reflect_vector(v: Any, k: int):
    y = v
    y[k] = -v[k]
    return y


@wp.func
def reflect_tensor(S: Any, k: int):
    T = S
    for a in range(3):
        if a != k:
            T[a, k] = -S[a, k]
            T[k, a] = -S[k, a]
    return T
