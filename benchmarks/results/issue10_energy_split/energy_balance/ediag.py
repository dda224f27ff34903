"""Instantaneous energy balance sum_i m_i (v_i . a_i + du_i/dt) of the iron_bar (r, z) at saved frames, by option:
which terms of pair_energy=consistent carry its semi-discrete energy error (docs/axisymmetric.md 16.9)."""
import glob, sys, os
import numpy as np, meshio
from warpsph import cases
from warpsph.solver import Simulation

RES = int(sys.argv[1]) if len(sys.argv) > 1 else 6
OUT = f"/tmp/s13/ediag/run{RES}"
C = cases.get("iron_bar")
if not os.path.exists(OUT + "/summary.json"):
    C.run(out=OUT, device="cpu", resolution=RES, frames=40, t_end=40e-6, overwrite=True, quiet=True, pair_energy="consistent")
frames = sorted(glob.glob(OUT + "/frames/*.vtu"))

def state_init(frame, zero_S=False):
    mesh = meshio.read(frame); pd = mesh.point_data
    o = np.argsort(pd["particle_id"])
    def init(arr, scene):
        arr["x"][:] = mesh.points[o]
        arr["v"][:] = pd["velocity"][o]
        arr["rho"][:] = pd["density"][o]
        arr["u"][:] = pd["internal_energy"][o]
        S = pd["deviatoric_stress"][o]
        arr["S"][:] = 0.0 if zero_S else S.reshape(arr["S"].shape)
        arr["eps_p"][:] = pd["plastic_strain"][o]
    return init

def balance(frame, zero_S=False, **opt):
    sc = C.scene(resolution=RES, **opt)
    sc.initializers = [state_init(frame, zero_S)]
    sim = Simulation(sc, "cpu"); sim.initialise()
    s = sim.state
    m, v, a, du = s.m.numpy(), s.F.v.numpy(), s.rate("v").numpy(), s.rate("u").numpy()
    ke = m * np.einsum("ij,ij->i", v, a)
    return np.sum(ke + m * du), np.sum(m * np.abs(du)), ke + m * du, sim.snapshot()["x"]

VARIANTS = {"symmetric": dict(pair_energy="symmetric"), "consistent": dict(pair_energy="consistent"),
            "symmetric, no viscosity": dict(pair_energy="symmetric", av_alpha=0.0, av_beta=0.0),
            "consistent, no viscosity": dict(pair_energy="consistent", av_alpha=0.0, av_beta=0.0)}
dx = C.scene(resolution=RES).dx
h = 1.2 * dx
ZS = os.environ.get("ZERO_S", "") == "1"
print("S = 0" if ZS else "S as saved")
for f in frames[2:40:6]:
    row = []
    for name, opt in VARIANTS.items():
        tot, scale, per, x = balance(f, ZS, **opt)
        band = lambda sel: np.sum(per[sel]) / scale
        row.append(f"{name}: {tot/scale:+.2e} (r<2h {band(x[:,0] < 2*h):+.1e}, z<2h {band(x[:,1] < 2*h):+.1e}, else {band((x[:,0] >= 2*h) & (x[:,1] >= 2*h)):+.1e})")
    print(os.path.basename(f), " | ".join(row), flush=True)
