"""Initial states: the lithostatic (self-compressed, hydrostatic) target under uniform gravity."""
import numpy as np

from .errors import InputError
from .materials import evaluate_eos


def compression_isentrope(material, rho_tab, tol=1e-12, max_iter=50):
    """u(rho) along rho_tab (increasing from the initial density) on the adiabat through (rho_tab[0], u0):
    du = P(rho, u) d rho / rho^2 (the first law at constant entropy, the solver's energy equation without
    viscosity), integrated by the trapezoidal rule and iterated to a fixed point (19 iterations for the
    Tillotson basalt over rho0..3 rho0).  A porous material is compacted along its crush curve
    (`porous_state`); its u is then the overburden's compaction work, as the solver books it."""
    alpha = porous_state(material, rho_tab)[:1]
    u = np.full_like(rho_tab, float(material.u0))
    for _ in range(max_iter):
        p, _ = evaluate_eos(material, rho_tab, u, *alpha)
        f = p / rho_tab ** 2
        u_new = material.u0 + np.concatenate(([0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(rho_tab))))
        done = np.max(np.abs(u_new - u)) <= tol * max(np.max(np.abs(u_new)), 1.0)
        u = u_new
        if done:
            break
    else:
        raise InputError(f"{material.name}: the compression isentrope did not converge in {max_iter} iterations; "
                         f"no lithostatic state")
    p, _ = evaluate_eos(material, rho_tab, u, *alpha)
    return u, p


def lithostatic_profile(material, g, depth_max, n=4000):
    """Depth grid d [m] and (P, rho, u) along it from dP/dd = rho(P) g, rho(P) the EOS on the compression
    isentrope through (rho0, u0) (`compression_isentrope`: the overburden's compression work is in u, so a
    particle that decompresses during the relaxation stays at u >= u0) inverted by interpolation; P(0) = 0
    at the free surface.  RK4 in depth.  A porous material (ε-α) is compacted by its overburden along its
    crush curve: P(rho) = P_s(alpha rho)/alpha, alpha = alpha(ln(rho00/rho)) from the bulk density
    rho00 = rho0/alpha0 (`porous_state` gives alpha, eps_v)."""
    if g <= 0:
        raise InputError("lithostatic state needs gravity > 0")
    rho0 = material.initial_density()
    rho_tab = rho0 * np.linspace(1.0, 3.0, 20001)
    u_tab, p_tab = compression_isentrope(material, rho_tab)
    if np.any(np.diff(p_tab) <= 0):
        raise InputError(f"{material.name}: the pressure along the compression isentrope is not increasing with "
                         f"density; no lithostatic state")
    p_tab = p_tab - p_tab[0]

    def rho_of(p):
        return np.interp(p, p_tab, rho_tab)

    d = np.linspace(0.0, depth_max, n + 1)
    P = np.zeros_like(d)
    for k in range(n):
        h = d[k + 1] - d[k]
        k1 = rho_of(P[k]) * g
        k2 = rho_of(P[k] + 0.5 * h * k1) * g
        k3 = rho_of(P[k] + 0.5 * h * k2) * g
        k4 = rho_of(P[k] + h * k3) * g
        P[k + 1] = P[k] + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    rho = rho_of(P)
    return d, P, rho, np.interp(rho, rho_tab, u_tab)


def porous_state(material, rho):
    """(alpha, eps_v) of a porous material compressed monotonically from rho0/alpha0 to bulk density rho
    (the crush curve, warpsph.materials.EpsAlpha.alpha_of_strain); () for a material that is not porous."""
    if not material.porous:
        return ()
    eps = np.log(material.initial_density() / np.asarray(rho, float))
    return material.eos.alpha_of_strain(eps), eps


def lattice_gradient_moment(kernel, h_over_dx, dim):
    """M = sum_j V_j (x_j - x_i)_z d_z W_ij on the scene's square/cubic lattice: the factor by which the
    SPH pair sums see the gradient of a linear field (1 - M ~ 1 % for the cubic spline at h = 1.2 dx)."""
    n = int(np.ceil(kernel.support * h_over_dx)) + 1
    g = np.arange(-n, n + 1, dtype=float)
    pts = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    r = np.linalg.norm(pts, axis=1)
    q = r / h_over_dx
    keep = (r > 0) & (q < kernel.support)       # the pair sums' neighbours: r < support (kernels/passes.py)
    pts, r, q = pts[keep], r[keep], q[keep]
    e = 1e-7
    # central differences, one-sided where q + e would cross the support (a kernel truncated with a jump there,
    # the Gaussian at 3h: the central difference across it gave M ~ 1e3 for a lattice point at q = 3 exactly)
    inside = q + e < kernel.support
    df = np.where(inside, (kernel.f_np(q + e) - kernel.f_np(q - e)) / (2 * e), (kernel.f_np(q) - kernel.f_np(q - e)) / e)
    grad = (kernel.sigma(dim) / h_over_dx ** (dim + 1) * df / r)[:, None] * (-pts)
    return float(np.sum(pts[:, -1] * grad[:, -1]))


def scene_gradient_moment(physics, dim):
    """The lattice gradient moment M that the scene's pair sums see (`lattice_gradient_moment` of its kernel at its
    h / dx); 1 with the corrected gradient (kernels/correction.py), whose B = M^-1 divides it out."""
    if physics.gradient == "corrected":
        return 1.0
    from .kernels.smoothing import KERNELS
    return lattice_gradient_moment(KERNELS[physics.kernel], physics.h_over_dx, dim)


def lithostatic(bodies, surface_level, g, up_axis, relax_time=0.0, relax_tau=10.0):
    """Scene initializer: particles of `bodies` below `surface_level` get the lithostatic density
    rho(P(depth)) and their mass is scaled to rho dx^d (the lattice is not compressed), u on the compression
    isentrope through (rho0, u0), S = 0.  The pressure then follows from the EOS: P(rho, u) = P_lithostatic.
    The profile is integrated with g / M, M the lattice gradient moment of the scene's kernel, so that the
    discrete SPH pressure gradient (which sees M dP/dz) balances rho g exactly in the interior (M = 1 with the
    corrected gradient, which is exact for a linear field).

    relax_time > 0: the free surface (where the SPH sums are one-sided) is then relaxed: the bodies
    alone run for relax_time [s] with velocity damping 1/relax_tau, and their relaxed positions,
    densities, stresses and energies become the initial state (velocities zero, plastic strain 0).
    This happens before t = 0 and is not part of the run's energy budget.  A mode of angular frequency
    omega decays at gamma / 2 (gamma = 1/relax_tau) if omega > gamma / 2, else slower (~omega^2 / gamma for
    omega << gamma / 2): relax_tau near 1/(2 omega) of the slowest mode relaxes them all fastest
    (kt_impact's default target: periods 106-146 s, relax_tau 10 s; docs/axisymmetric.md 16.12)."""
    bodies = set(bodies)

    def init(arrays, scene):
        M = scene_gradient_moment(scene.physics, scene.dim)
        mats = scene.materials()
        sel_all = np.isin(arrays["body"], list(bodies))
        depth = surface_level - arrays["x"][:, up_axis]
        for mid in np.unique(arrays["mat"][sel_all]):
            sel = sel_all & (arrays["mat"] == mid)
            mat = mats[mid]
            d, P, rho, u = lithostatic_profile(mat, g / M, max(depth[sel].max(), 0.0) * 1.01 + scene.dx)
            dd = np.clip(depth[sel], 0.0, None)
            r = np.interp(dd, d, rho)
            arrays["m"][sel] *= r / arrays["rho"][sel]
            arrays["rho"][sel] = r
            arrays["u"][sel] = np.interp(dd, d, u)
            arrays["S"][sel] = 0.0
            if mat.porous:                 # compacted by the overburden along the crush curve
                arrays["alpha"][sel], eps = porous_state(mat, r)
                arrays.setdefault("eps_v", np.zeros(len(arrays["m"])))[sel] = eps
        if relax_time > 0:
            _relax(arrays, scene, sel_all, relax_time, relax_tau)
    return init


def _relax(arrays, scene, sel, relax_time, relax_tau):
    """Damped run of the selected particles alone; their relaxed state replaces the initial one."""
    import copy
    from dataclasses import replace
    from .solver import Simulation
    sub = copy.copy(scene)
    sub.physics = replace(scene.physics, damping=1.0 / relax_tau)
    sub.initializers = []
    part = {k: (a[sel].copy() if hasattr(a, "__len__") and len(a) == len(sel) else a) for k, a in arrays.items()}
    sim = Simulation(sub, getattr(scene, "device_hint", "cpu"), arrays=part)
    sim.advance_to(relax_time)
    snap = sim.snapshot()
    for k in ("x", "rho", "u", "S") + tuple(k for k in ("alpha", "eps_v") if k in arrays):
        arrays[k][sel] = snap[k]
    arrays["v"][sel] = 0.0
    arrays["eps_p"][sel] = 0.0
