"""density_10to1_1000 (iron into an ice-like solid at 1 km/s, (r, z)): the internal energy of the particle that
reaches the lowest u, split into its pressure work, the trapezoid sum of (P / rho^2) d rho over 400 outputs to 2 s
(the own-pressure work that the conjugate form books), and the rest (deviatoric work plus viscous heating, the latter
>= 0 pair by pair), at three Courant numbers; beside it the sum of d(S:S / 4G) / rho along the same path, the work
that the constant-G Jaumann law books for the deviator that the particle carries (docs/axisymmetric.md section 20).

    PYTHONPATH=. python benchmarks/results/issue10_default/density_10to1_1000_work_split.py
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tests"))
import stability_scenarios as st  # noqa: E402
from warpsph.materials import armco_iron  # noqa: E402
from warpsph.solver import Simulation  # noqa: E402

for cfl in (0.3, 0.15, 0.075):
    sc = st.impact_scene(armco_iron(), st.ice_like(), 1e3)
    sc.with_physics(cfl=cfl)
    sim = Simulation(sc, "cpu")
    sim.initialise()
    s = sim.snapshot()
    u0, rho_p, P_p = s["u"].copy(), s["rho"].copy(), s["P"].copy()
    G = st.ice_like().shear_modulus
    E_p = np.einsum("ijk,ijk->i", s["S"], s["S"]) / (4 * G)
    Wp, Wd = np.zeros_like(u0), np.zeros_like(u0)
    best = (np.inf, None)
    for t in np.linspace(2.0 / 400, 2.0, 400):
        sim.advance_to(t)
        s = sim.snapshot()
        rho, P = s["rho"], s["P"]
        E = np.einsum("ijk,ijk->i", s["S"], s["S"]) / (4 * G)
        Wp += 0.5 * (P_p / rho_p ** 2 + P / rho ** 2) * (rho - rho_p)
        Wd += (E - E_p) * 0.5 * (1 / rho_p + 1 / rho)
        rho_p, P_p, E_p = rho.copy(), P.copy(), E
        i = int(np.argmin(s["u"]))
        if s["u"][i] < best[0]:
            best = (float(s["u"][i]), dict(t=round(float(t), 3), pressure_work=round(float(Wp[i]), 1),
                                           rest=round(float(s["u"][i] - u0[i] - Wp[i]), 1),
                                           sum_dE_over_rho=round(float(Wd[i]), 1),
                                           E_over_rho=round(float(E[i] / rho[i]), 1),
                                           r_dx=round(float(s["x"][i, 0] / sc.dx), 2), rho=round(float(rho[i]), 1)))
    print(f"cfl {cfl}: {sim.steps} steps, u_min {best[0]:.1f} J/kg; at that particle {best[1]}", flush=True)
