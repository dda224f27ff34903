"""Axisymmetric (r, z) hoop terms made consistent with the SPH pair gradient (issue 10).

The pair sums of kernels/passes.py estimate the in-plane velocity gradient with the plain SPH
difference formula L_ab = (1/rho_i) sum_j mu_j (v_j - v_i)_a d_b W_ij, whose normalisation is not 1:
about 0.99 inside a lattice and about 0.5 at a free surface (half the neighbours are missing).  In 3D
the same deficit hits every component of L alike (the circumferential one included), so a
free-surface particle of a radially spreading flow keeps tr L ~ 0.  The former axisymmetric code
added the *exact* hoop rate v_r/r to these *deficient* in-plane rates; measured (docs/axisymmetric.md)
the Taylor bar's footprint then came out 11 % below 3D at 10 and 20 across.

Here the hoop strain rate uses the SPH estimate of grad r taken with the same pair sum,
    k_i = (1/rho_i) sum_j mu_j (w_j - w_i) grad_i W_ij       (w = signed radius of j or its image),
    L_thth = k_r v_r / r                                      (Petschek & Libersky 1993 eq. 10 x k_r)
so that a radial field v_r = a r gives L_thth = L_rr exactly (consistent normalisation of the gradient
components, the point of Johnson, Stryk & Beissel 1996's normalised smoothing functions, applied here
only to the factor the hoop terms need, so the pair sums keep their conservation properties).
The hoop force and its work use the factor g = k_r away from the axis:
    a_r += (P - S_thth) g / (rho r)          (Petschek & Libersky 1993 eq. 11; Garcia-Senz et al.
                                              2009 eq. 18, whose grad r = e_r becomes g e_r)
    du  += -P g v_r / (rho r),  and S_thth g v_r / (rho r) in the deviatoric work,
so the hoop force does exactly the work booked in du/dt, per particle, and stays radial (the pair
sums then conserve axial momentum exactly, as before).  A uniformly compressed lattice cylinder
balances to round-off away from the axis: there the radial pressure part of pair sum + hoop force is
algebraically the plane SPH pressure force.  For r < h, g = 1 (the former exact factor; not in the conjugate form
of pair_energy = "consistent" below, whose even images keep k up to the axis): next to the
axis the signed images complete the kernel support (no deficit to match), and a force built on the
SPH k of a disordered neighbourhood, divided by r -> 0, drove the axis column off the axis (Taylor
bar, 20 across: |u| ~ 1e6 J/kg at the foot, a guard trip).  The hoop *rate* keeps k there (measured
harmless; it keeps the density consistent).  Brookshaw 2003 and Omang, Boerve & Trulsen 2006
likewise treat the particles within a smoothing length of the axis apart; Owen's Spheral RZ solid
hydro regularises 1/r there.
"""
from functools import lru_cache
from typing import Any

import numpy as np
import warp as wp

from . import terms as T


# One pair's contribution to sum_j mu_j (w_j - w_i) grad W (divide by rho_i for grad r); w_j is the
# signed radius of j or of its image (an axis image has w = -r_j: (w_j - w_i) is then the r-distance).
@wp.func
def grad_r_pair(mu_j: Any, w_j: Any, w_i: Any, gw: Any):
    return (mu_j * (w_j - w_i)) * gw


# Hoop strain rate L_thth = k_r v_r / r (Petschek & Libersky 1993 eq. 10 with the SPH normalisation k_r).
@wp.func
def hoop_rate_consistent(x: Any, v: Any, k: Any):
    r = x[0]
    if r == type(r)(0.0):
        return type(r)(0.0)
    return k[0] * v[0] / r


# Hoop force per unit mass (P - S_thth) g_r / (rho r) e_r (Petschek & Libersky 1993 eq. 11, Garcia-Senz et
# al. 2009 eq. 18, with grad r -> g = hoop_grad_r) and the pressure work -P g_r v_r / (rho r) that matches it.
@wp.func
def hoop_force_consistent(x: Any, v: Any, P: Any, S_thth: Any, rho: Any, k: Any):
    r = x[0]
    f = type(x)()
    if r == type(r)(0.0):
        return f, type(r)(0.0)
    s = type(r)(1.0) / (rho * r)
    f[0] = (P - S_thth) * k[0] * s
    return f, -P * k[0] * v[0] * s


# Kernel gradient of a pair at distance r (0 for r = 0: a particle meeting its own mirror image on the
# plane, or two coincident particles, has no direction; the pair then carries no force).
@wp.func
def safe_gradient(dw: Any, r: Any, rij: Any):
    if r > type(r)(0.0):
        return (dw / r) * rij
    return type(rij)()



# ---- the work-conjugate (r, z) form (opt-in Physics.pair_energy = "consistent"; docs/axisymmetric.md 18) -------------
# Force and continuity equation are each other's conjugate when the density rate of i is the weighted divergence of
# the force, d rho_i / dt = -sum_j mu_j (w_j / w_i) (v_j - v_i) . grad W_ij - rho_i L_thth (the time derivative of
# (sum_j m_j W_ij) / (2 pi r_i), Garcia-Senz et al. 2009 MNRAS 392, 346, eq. 8, whose axis images carry the mass m_j:
# weight |w_j'| = r_j), and the pressure force's own term carries the same weights, images included; then
# sum_i m_i (v_i . a_i + du_i / dt) = 0 to round-off and the continuity equation is Galilean invariant along z.  The
# plain continuity of the default is not that conjugate: a resting fluid cylinder without viscosity is unstable
# (docs/axisymmetric.md 18).  The hoop terms are then normalised with the grad r of the same even images (no band at
# the axis), which balances a uniform pressure to round-off up to the axis.  Every image carries j's ring radius r_j
# (kernels/passes.py): the axis image's |w_j'|, and a radial wall's image too, whose geometric radius 2 R - r_j would
# make the two particles of a pair see different weights.

# The continuity equation's gradient of the conjugate form: the radius-weighted pair sum of pass 1 (real and wall
# pairs w_j / w_i, axis images r_j / r_i) with the hoop rate of L.
@wp.func
def weighted_continuity_gradient(Lw_sum: Any, L: Any, rho: Any):
    Lc = Lw_sum / rho
    Lc[2, 2] = L[2, 2]
    return Lc


# The pair weights of the conjugate form (Physics.rz_divergence; docs/axisymmetric.md 22).  The continuity equation
# and the deviator's rate of particle i are  L_i = sum_j V_j c_ij (v_j - v_i) grad W_ij + (g_r v_r / w_i) e_th e_th, and
# their conjugate force is the transpose of sum_i V_i w_i sigma_i : L_i:
#     a_i = sum_j V_j (c_ij sigma_i + (w_j / w_i) c_ji sigma_j) grad W_ij / rho_i + (P_i - S_thth,i) g_r / (rho_i w_i),
# pair-antisymmetric per ring (axial momentum pair by pair, total energy to round-off); a uniform stress with S_rr =
# S_thth balances where sum_j V_j grad W = 0 when g = sum_j V_j (w_i c_ij + w_j c_ji - 2 w_i) grad W_ij (derived here).
#   ring (default):  c_ij = w_j / w_i, g = sum_j V_j (w_j - w_i) grad W: the rate of the ring-weighted density,
#                    (1/w_i) sum_j V_j (w_j v_j - w_i v_i) . grad W (Garcia-Senz et al. 2009 eq. 8);
#   product:         c_ij = 1, the same g: its product-rule split, the plain pair gradient plus the hoop rate;
#   geometric:       c_ij = sqrt(w_j / w_i), g = 2 sum_j V_j (sqrt(w_i w_j) - w_i) grad W = 2 sqrt(w_i) grad sqrt(w):
#                    the pair's force weighted by the geometric mean ring radius, (sigma_i + sigma_j) sqrt(w_i w_j).
# Each gives tr L = 2 a for v_r = a r in the bulk.  They differ at the axis and for a radial odd-even field: the ring
# form's term sum_j V_j (c_ij - 1)(v_j - v_i) grad W, O(h^2) for a smooth field, sees such a field as -1.75 v_r / r
# (the geometric form about half of it, the product form none); and in how a small axis ring is counted in its
# neighbours' divergence, c_ji = w_i / w_j (ring), 1 (product), sqrt(w_i / w_j) (geometric): with 1 the axis
# column's radial frequency is high (the product form's resting fluid is unstable at cfl 0.3).
RZ_FORMS = ("ring", "product", "geometric")


# c x the own coefficient c_ij (the continuity weight and i's own stress in the force); (c w_j) / w_i for the ring form,
# in the order of operations of the default before these forms (bit-identical results).
@wp.func
def own_weighted(c: Any, w_j: Any, w_i: Any, form: int):
    if form == 1:
        return c
    if form == 2:
        return c * wp.sqrt(w_j / w_i)
    return c * w_j / w_i


# c x the neighbour coefficient (w_j / w_i) c_ji of j's stress in i's force.
@wp.func
def neighbour_weighted(c: Any, w_j: Any, w_i: Any, form: int):
    if form == 1:
        return c * w_j / w_i
    if form == 2:
        return c * wp.sqrt(w_j / w_i)
    return c


# The geometric form's hoop coefficient, one pair's term of rho_i g: 2 mu_j (sqrt(w_i w_j) - w_i) grad W.
@wp.func
def grad_r_pair_geometric(mu_j: Any, w_j: Any, w_i: Any, gw: Any):
    return (type(w_j)(2.0) * mu_j * (wp.sqrt(w_i * w_j) - w_i)) * gw


# The axis split of the product and geometric forms' deviator rate (derived here).  For a uniform radial expansion
# v_r = a r the rate gives eps_rr = A a and eps_thth = B a, A = sum_j V_j c_ij (x_j - x_i)_r d_r W (axis images at their
# signed radius -r_j) and B = g_r (images with their ring radius +r_j).  In the product form they differ only by the
# axis images (Delta = A - B = 0.52 on the lattice's axis column, 0 beyond the images' support in any configuration), so
# the axis column's deviator sees radial-minus-hoop strain where the continuum has none (eps_rr = eps_thth as r -> 0).
# Moving (Delta / 2) v_r / r from eps_rr to eps_thth makes the two equal for that field and keeps their sum (so the
# continuity equation and the balance of a uniform stress with S_rr = S_thth are untouched); its work (S_thth - S_rr)
# (Delta / 2) v_r / (rho r) is booked through the rate (pass 1), and its conjugate force -(S_thth - S_rr)(Delta / 2) /
# (rho r) e_r (pass 2) does that work exactly, per particle.  One pair's term of rho_i A (c the pair's continuity weight
# mu_j c_ij, rij = x_i - x_j):
@wp.func
def split_moment_pair(c: Any, rij: Any, gw: Any):
    return -c * rij[0] * gw[0]


# The axis split's rates: eps_rr - s, eps_thth + s with s = (Delta / 2) v_r / r (0 on the axis itself).
@wp.func
def axis_split_rate(Lw: Any, x: Any, v: Any, delta: Any):
    r = x[0]
    out = Lw
    if r > type(r)(0.0):
        s = type(r)(0.5) * delta * v[0] / r
        out[0, 0] = Lw[0, 0] - s
        out[2, 2] = Lw[2, 2] + s
    return out


# Its conjugate force per unit mass, -(S_thth - S_rr)(Delta / 2) / (rho r) e_r.
@wp.func
def axis_split_force(x: Any, S_rr: Any, S_thth: Any, rho: Any, delta: Any):
    r = x[0]
    f = type(x)()
    if r > type(r)(0.0):
        f[0] = -(S_thth - S_rr) * type(r)(0.5) * delta / (rho * r)
    return f


# grad r used by the hoop *force* (and its work): the SPH estimate k away from the axis, the exact e_r
# within h of it (r < support/2), where the signed axis images complete the support and the SPH
# estimate of a disordered neighbourhood, divided by r -> 0, only injects noise (measured: the Taylor
# bar at 20 across then drove the axis column off the axis, |u| ~ 1e6 J/kg at the foot).
@wp.func
def hoop_grad_r(x: Any, k: Any, support: Any):
    if x[0] < type(support)(0.5) * support:      # r < h
        e = type(k)()
        e[0] = type(x[0])(1.0)
        return e
    return k


# ---- the axis factor of the conjugate form (opt-in Physics.axis_factor = "kernel"; docs/axisymmetric.md 19) ---------
# Near the axis the ring-weighted sums of the conjugate form overcount: a uniform density's weighted sum
# (1/r_i) sum_j m_j W_ij (Garcia-Senz et al. 2009, MNRAS 392, 346, eq. 8, images with their mass) is f(r_i / h) x rho,
# f = 1 + 2 G(q) / q with G(q) = int_{x > q} (x - q) W_2D(x, y) dx dy (kernel units: the continuum integral of the even
# extension |r| against the kernel, derived here); f = 1 beyond the support, 1.36 at r = dx / 2 for the cubic spline
# at h = 1.2 dx (the lattice gives 1.44).  Scaling every weighted pair sum of particle i by s_i = 1 / f(r_i / h)
# (the idea of Garcia-Senz et al.'s correction of the density near the axis; this form derived here) and taking the
# hoop coefficient k = (1/rho_i) sum_j mu_j (s_i (w_j - w_i) + w_i (s_j - s_i)) grad W (so that a uniform pressure
# still balances on the lattice: the transpose of the continuity equation's pair part is then cancelled column by
# column) keeps the form work-conjugate (the force is still the exact transpose of the continuity equation) and
# brings the axis column's rates of a linear field to 1.04 (axial) and 1.01 (radial) of the exact ones, from
# 1.41 and 1.34, but the second column's radial rate to 1.09 from 1.00 (benchmarks/results/issue10_volume/
# axis_factor_moments.txt).  G is fitted once per kernel by a polynomial of degree AXIS_POLY_DEGREE (|s - s_fit| < 3e-6).
AXIS_POLY_DEGREE = 10


@lru_cache(maxsize=None)
def axis_factor_polynomial(f_np, support, sigma2):
    """Coefficients c_0..c_n (ascending) of 2 sigma_2 G(q) on [0, support] for the kernel shape f_np (numpy)."""
    n = 1601
    x = np.linspace(0.0, support, n)
    y = np.linspace(-support, support, 2 * n - 1)
    trapz = getattr(np, "trapezoid", None) or np.trapz                       # numpy >= 2 / 1.x
    p = trapz(f_np(np.hypot(x[:, None], y[None, :])), y, axis=1)             # int W dy (kernel units / sigma_2)
    # G(q) = int_q^s (x - q) p(x) dx = A(q) - q B(q) with A = int_q^s x p, B = int_q^s p (cumulative trapezoid)
    def tail(v):
        seg = 0.5 * (v[1:] + v[:-1]) * np.diff(x)
        return np.r_[np.cumsum(seg[::-1])[::-1], 0.0]
    g = 2.0 * sigma2 * (tail(x * p) - x * tail(p))
    return tuple(float(c) for c in np.polynomial.polynomial.polyfit(x, g, AXIS_POLY_DEGREE))


# s = 1 / f(r / h) = q / (q + 2 sigma_2 G(q)); 1 beyond the support, 0 on the axis.
@wp.func
def axis_factor(r: Any, inv_h: Any, q_support: Any, poly: Any):
    q = r * inv_h
    one = type(r)(1.0)
    if q >= q_support:
        return one
    g = type(r)(0.0)
    for k in range(wp.static(AXIS_POLY_DEGREE + 1)):
        g = g * q + poly[wp.static(AXIS_POLY_DEGREE) - k]
    g = wp.max(g, type(r)(0.0))
    if q + g <= type(r)(0.0):
        return type(r)(0.0)
    return q / (q + g)


# The hoop coefficient's pair term with the axis factor: mu_j (s_i (w_j - w_i) + w_i (s_j - s_i)) grad W
# (grad_r_pair for s = 1), the column balance of the scaled pair sums (above).
@wp.func
def grad_r_pair_scaled(mu_j: Any, w_j: Any, w_i: Any, s_j: Any, s_i: Any, gw: Any):
    return (mu_j * (s_i * (w_j - w_i) + w_i * (s_j - s_i))) * gw


# ---- the axisymmetric reduction of the 3D artificial viscosity (opt-in Physics.viscosity_rz = "3d") --------------
# Continuum limit of Monaghan's linear term for a uniform strain rate D with every pair approaching (the
# <n n n n> moments of the kernel, the viscosity nu = alpha c h / (2 (d + 2)): alpha c h / 8 in 2D, Murray 1996
# MNRAS 279, 402; alpha c h / 10 in 3D, Monaghan 2005 Rep. Prog. Phys. 68, 1703; Lodato & Price 2010
# MNRAS 405, 1212): du/dt = (alpha c h / 2) (2 D:D + (tr D)^2) / (d + 2).  The (r, z) pair sum is the
# d = 2 limit of the in-plane block D_p; the 3D limit of D = D_p + D_thth e_th e_th is
#     (4/5) x [the d = 2 limit of D_p]  +  (alpha c h / 10) (3 D_thth^2 + 2 D_thth tr D_p)     (derived here).
# The quadratic term's limit (beta h^2 / 2) d <|n.D.n|^3> is not a polynomial in D: for a uniaxial compression
# its 3D / 2D ratio is (3 <n_z^6>_3D) / (2 <cos^6>_2D) = (3/7) / (5/8) = 24/35 (derived for that flow, assumed for
# the others); the hoop part below is derived for the uniform radial compression v = -a r e_r (3D limit
# (48/35) beta h^2 a^3 / 2, the scaled in-plane part (3/7) beta h^2 a^3 / 2: the rest, 33/35 of beta h^2 a^3 / 2,
# is the linear hoop form with alpha c -> (33/35) beta h |D_thth|), assumed for other flows.
AV_LINEAR_3D_OVER_2D = 4.0 / 5.0
AV_QUADRATIC_3D_OVER_2D = 24.0 / 35.0
AV_QUADRATIC_HOOP = 33.0 / 35.0


# The in-plane pair term of the reduction: Monaghan 1992 eq. 4.2 with alpha x 4/5 and beta x 24/35 (the 3D / 2D
# continuum limits above); pair-antisymmetric like the 2D form (momentum and energy pair by pair).
@wp.func
def viscosity_rz3d_pair(vij: Any, rij: Any, r2: Any, ci: Any, cj: Any, rhoi: Any, rhoj: Any, h: Any, eps_h2: Any,
                        alpha: Any, beta: Any, omega: Any):
    return T.monaghan_viscosity(vij, rij, r2, ci, cj, rhoi, rhoj, h, eps_h2, type(r2)(AV_LINEAR_3D_OVER_2D) * alpha,
                                type(r2)(AV_QUADRATIC_3D_OVER_2D) * beta, omega)


# Hoop viscous pressure q_th of a converging ring (D_thth = g_r v_r / r < 0: the azimuthal pairs of 3D), the hoop
# part of the 3D continuum limit above as a viscous pressure in the hoop stress: its work -q_th D_thth / rho is
# (h / 10)(alpha c + (33/35) beta h |D_thth|)(3 D_thth^2 + 2 D_thth min(tr D_p, 0)) >= 0 (in-plane expansion
# clipped: it never cools).  Returns (q_th, h |D_thth|: the time-step signal).  div_p = tr D_p (pair sum).
@wp.func
def hoop_viscous_pressure(x: Any, v: Any, g: Any, div_p: Any, rho: Any, c: Any, h: Any, alpha: Any, beta: Any):
    r = x[0]
    zero = type(r)(0.0)
    if r <= zero:
        return zero, zero
    e = g[0] * v[0] / r
    if e >= zero:
        return zero, zero
    s = type(r)(3.0) * e + type(r)(2.0) * wp.min(div_p, zero)
    cq = alpha * c - type(r)(AV_QUADRATIC_HOOP) * beta * h * e
    return -rho * h * cq * s / type(r)(10.0), -h * e


# Its force q_th g_r / (rho r) e_r and work -q_th g_r v_r / (rho r), paired like the hoop pressure force
# (hoop_force_consistent; Petschek & Libersky 1993 eq. 11 with P -> q_th): v.f + du = 0 per particle.
@wp.func
def hoop_viscous_force(x: Any, v: Any, q: Any, rho: Any, g: Any):
    r = x[0]
    f = type(x)()
    if r <= type(r)(0.0):
        return f, type(r)(0.0)
    s = q * g[0] / (rho * r)
    f[0] = s
    return f, -s * v[0]
