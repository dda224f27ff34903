"""Pi-group crater scaling and point-source ejecta scaling (gravity regime, SI units).

References
----------
Schmidt, R. M. & Housen, K. R. (1987), Some recent advances in the scaling of impact and explosion
    cratering, Int. J. Impact Eng. 5, 543-560.
Melosh, H. J. (1989), Impact Cratering: A Geologic Process, Oxford Univ. Press, ch. 7 (scaling).
Holsapple, K. A. (1993), The scaling of impact processes in planetary sciences, Annu. Rev. Earth
    Planet. Sci. 21, 333-373.
Collins, G. S., Melosh, H. J. & Marcus, R. A. (2005), Earth Impact Effects Program, Meteoritics &
    Planet. Sci. 40, 817-840.
Housen, K. R. & Holsapple, K. A. (2011), Ejecta from impact craters, Icarus 211, 856-875.

Defaults (C_D = 1.6, beta = 0.22, C_V = 0.2, gamma = 0.65) are the competent-rock / wet-soil
gravity-regime coefficients tabulated by Schmidt & Housen (1987) and Melosh (1989).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["impactor_mass", "pi2", "formation_time", "pi_scaling", "collins_transient_diameter",
           "collins_final_diameter", "ejecta_mass_faster_than"]


def impactor_mass(diameter, rho):
    """Mass of a spherical impactor, rho pi L^3 / 6."""
    return float(rho) * math.pi * float(diameter) ** 3 / 6.0


def pi2(impactor_diameter, velocity, g):
    """Gravity-scaled size pi2 = 1.61 g L / U^2 (Schmidt & Housen 1987; Holsapple 1993; with the
    impactor diameter L: 1.61 = 3.22/2 converts from the radius-based form 3.22 g a / U^2)."""
    return 1.61 * float(g) * float(impactor_diameter) / float(velocity) ** 2


def collins_transient_diameter(impactor_diameter, velocity, rho_impactor, rho_target, g,
                               angle_deg=90.0):
    """Transient (rim-to-rim) diameter, Collins, Melosh & Marcus (2005) Eq. 21:
    D_tc = 1.161 (rho_i/rho_t)^(1/3) L^0.78 U^0.44 g^-0.22 sin^(1/3)(angle)."""
    # Collins et al. 2005, MAPS 40, Eq. 21 (vertical impact: angle 90 deg)
    return (1.161 * (rho_impactor / rho_target) ** (1.0 / 3.0) * impactor_diameter ** 0.78
            * velocity ** 0.44 * g ** -0.22 * math.sin(math.radians(angle_deg)) ** (1.0 / 3.0))


def collins_final_diameter(transient_diameter, simple_complex_diameter=3.2e3):
    """Final complex-crater rim diameter, Collins et al. (2005) Eq. 27:
    D_fr = 1.17 D_tc^1.13 / D_c^0.13 (km in the paper; scale-free in this form up to the units of
    D_c, so both are taken in metres here: D_c = 3.2 km on Earth)."""
    # Collins et al. 2005, Eq. 27 (evaluated in km, returned in m)
    dtc_km = transient_diameter / 1e3
    dc_km = simple_complex_diameter / 1e3
    return 1e3 * 1.17 * dtc_km ** 1.13 / dc_km ** 0.13


def formation_time(impactor_diameter, velocity, g):
    """Gravity-regime formation time of the transient crater [s]: T = 0.8 (L/U) pi2^-0.61 (BRIEF sec. 3, after
    Schmidt & Housen 1987); g > 0."""
    if not float(g) > 0:
        raise ValueError("the gravity-regime formation time needs g > 0 (the planet's gravity)")
    L, U = float(impactor_diameter), float(velocity)
    return 0.8 * (L / U) * pi2(L, U, g) ** -0.61


def pi_scaling(impactor_diameter, velocity, rho_impactor, rho_target, g, C_D=1.6, beta=0.22,
               C_V=0.2, gamma=0.65):
    """Gravity-regime pi-group scaling of the transient crater of a vertical impact.

    Returns a dict (SI units):
      pi2                1.61 g L / U^2
      impactor_mass      m = rho_i pi L^3 / 6
      transient_diameter D = C_D (m/rho_t)^(1/3) pi2^(-beta)
      transient_volume   V = C_V (m/rho_t) pi2^(-gamma)
      transient_mass     rho_t V (mass displaced from the cavity)
      transient_depth    D / (2 sqrt 2)
      formation_time     0.8 (L/U) pi2^(-0.61)
      collins_diameter   Collins et al. (2005) form (cross-check; the same law re-fitted)
      collins_ratio      collins_diameter / transient_diameter
      final_diameter     Collins et al. (2005) complex-crater rim diameter from D
      final_diameter_2x  2 D (the thesis' rule of thumb)
    """
    L, U = float(impactor_diameter), float(velocity)
    g = float(g)
    if not g > 0:
        raise ValueError("gravity-regime pi scaling needs g > 0 (the planet's gravity)")
    if not (L > 0 and U > 0 and rho_impactor > 0 and rho_target > 0):
        raise ValueError("impactor diameter, velocity and densities must be > 0")
    p2 = pi2(L, U, g)
    m = impactor_mass(L, rho_impactor)
    mv = m / rho_target
    # pi_D = D (rho_t/m)^(1/3) = C_D pi2^-beta: Schmidt & Housen 1987 / Melosh 1989 ch. 7 (pi_D-pi2 power law)
    D = C_D * mv ** (1.0 / 3.0) * p2 ** -beta
    # pi_V = rho_t V / m = C_V pi2^-gamma: Schmidt & Housen 1987; Holsapple 1993 (gravity regime, pi_V = K1 pi2^-gamma)
    V = C_V * mv * p2 ** -gamma
    # depth/diameter = 1/(2 sqrt 2): Collins et al. 2005, Eq. 22
    depth = D / (2.0 * math.sqrt(2.0))
    T = formation_time(L, U, g)
    Dc = collins_transient_diameter(L, U, rho_impactor, rho_target, g)
    return dict(pi2=p2, impactor_mass=m, transient_diameter=D, transient_volume=V,
                transient_mass=rho_target * V, transient_depth=depth, formation_time=T,
                collins_diameter=Dc, collins_ratio=Dc / D,
                final_diameter=collins_final_diameter(D), final_diameter_2x=2.0 * D,
                C_D=C_D, beta=beta, C_V=C_V, gamma=gamma,
                impactor_diameter=L, velocity=U, rho_impactor=float(rho_impactor),
                rho_target=float(rho_target), g=g)


def ejecta_mass_faster_than(v, m_impactor, U, k=0.3, C1=1.5, mu=0.55, max_mass=None):
    """Ejecta mass launched faster than v (point-source power law).

    M(>v) = m (3k / 4 pi) C1^(3 mu) (v/U)^(-3 mu)   (equal impactor/target densities)
    Housen & Holsapple (2011) Icarus 211, point-source mass-velocity law (the cumulative-mass and
    launch-velocity power laws combined; BRIEF sec. 3 form; equation numbers not checked here).
    It holds only between the fastest ejecta near the impactor and the slow ejecta near the rim;
    ``max_mass`` (e.g. the crater mass) clips it at low v.
    """
    v = np.asarray(v, dtype=float)
    # Housen & Holsapple 2011: M(>v)/m = (3k/4pi) C1^(3mu) (v/U)^(-3mu)
    M = float(m_impactor) * (3.0 * k / (4.0 * math.pi)) * C1 ** (3.0 * mu) * (v / float(U)) ** (-3.0 * mu)
    if max_mass is not None:
        M = np.minimum(M, float(max_mass))
    return float(M) if M.ndim == 0 else M
