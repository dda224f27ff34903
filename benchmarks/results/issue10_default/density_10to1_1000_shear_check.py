"""The catalogue's density_10to1_1000 (iron into an ice-like solid at 1 km/s, (r, z)) with the ice as catalogued and
with its shear modulus set to 0: the lowest specific internal energy over 40 outputs to t = 2 s, and the state of the
particle that holds it (docs/axisymmetric.md section 20).

    PYTHONPATH=. python benchmarks/results/issue10_default/density_10to1_1000_shear_check.py
"""
import os
import sys
from math import sqrt

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tests"))
import stability_scenarios as st  # noqa: E402
from warpsph.materials import Material, armco_iron  # noqa: E402
from warpsph.solver import Simulation  # noqa: E402


def run(target, label, t_end=2.0, n=40):
    sc = st.impact_scene(armco_iron(), target, 1e3)
    sim = Simulation(sc, "cpu")
    sim.initialise()
    s0 = sim.snapshot()
    m = s0["m"]
    e0 = float(np.sum(m * (0.5 * (s0["v"] ** 2).sum(1) + np.abs(s0["u"]))) / m.sum())
    worst = (np.inf, None)
    for t in np.linspace(t_end / n, t_end, n):
        sim.advance_to(t)
        s = sim.snapshot()
        i = int(np.argmin(s["u"]))
        if s["u"][i] < worst[0]:
            S = s["S"][i]
            G = target.shear_modulus
            worst = (float(s["u"][i]), dict(t=round(float(t), 3), r_dx=round(float(s["x"][i, 0] / sc.dx), 2),
                                            rho=round(float(s["rho"][i]), 1), P=float(s["P"][i]),
                                            elastic_energy=float(np.sum(S * S) / (4 * G * s["rho"][i])) if G else 0.0,
                                            body=int(s["body"][i]), eps_p=float(s["eps_p"][i])))
    print(f"{label}: u_min {worst[0]:.4g} J/kg = {worst[0] / e0:.4f} e0 (e0 {e0:.4g} J/kg); at that particle {worst[1]}")


run(st.ice_like(), "ice as catalogued (G = 2.8 GPa)")
run(Material("ice_fluid", rho0=785.0, eos=st.ICE_TILLOTSON, shear_modulus=0.0,
             cs_floor=sqrt(st.ICE_TILLOTSON.A / 785.0), p_min=-1e6), "ice with G = 0")
