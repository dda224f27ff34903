# Rates of linear velocity fields in the first three columns of an ideal (r, z) lattice (dx = 1, h = 1.2 dx, cubic
# spline, axis images with their ring radius), as the conjugate form's continuity equation sees them
# (docs/axisymmetric.md 19), without and with the axis factor s = 1 / f(r / h) (kernels/axisym.py):
#   axial: -(1/rho) d rho/dt of v_z = -z (exact 1; the bulk lattice moment is 0.991);
#   radial: -(1/rho) d rho/dt of v_r = r, split into the weighted pair part and the hoop part (exact 2 = 1 + 1).
# Run: PYTHONPATH=. python benchmarks/results/issue10_volume/axis_factor_moments.py
import numpy as np

from kernels.axisym import axis_factor_polynomial
from kernels.smoothing import KERNELS

dx, h, nr, nz = 1.0, 1.2, 12, 30
K = KERNELS["cubic"]
poly = axis_factor_polynomial(K.f_np, K.support, K.sigma2)


def s_kernel(r):
    q = r / h
    return 1.0 if q >= K.support else q / (q + max(np.polyval(poly[::-1], q), 0.0))


def cubic(q):
    s = 10 / (7 * np.pi * h * h)
    w = np.where(q < 1, 1 - 1.5 * q * q + 0.75 * q ** 3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0))
    dw = np.where(q < 1, -3 * q + 2.25 * q * q, np.where(q < 2, -0.75 * (2 - q) ** 2, 0))
    return s * w, s * dw / h


r = (np.arange(nr) + 0.5) * dx
z = (np.arange(nz) + 0.5) * dx
R, Z = np.meshgrid(r, z, indexing="ij")
x = np.c_[R.ravel(), Z.ravel()]
mu = np.ones(len(x)) * dx * dx          # rho = 1: planar mass
m = mu * x[:, 0]
images = [x, x * np.array([-1, 1])]     # the particles and their axis images (ring radius |r|)


def rates(sfun, c):
    i = c * nz + 15
    xi = x[i]
    si = sfun(xi[0])
    gs = axial = pair = hoop = 0.0
    for Xj in images:
        d = xi - Xj
        qq = np.hypot(d[:, 0], d[:, 1])
        w, dw = cubic(qq / h)
        g = np.where(qq > 0, dw / np.where(qq > 0, qq, 1), 0)[:, None] * d
        wj = np.abs(Xj[:, 0])
        sj = np.array([sfun(a) for a in wj])
        gs += (m * w).sum() / xi[0]
        axial += (si * mu * wj / xi[0] * (Xj[:, 1] - xi[1]) * g[:, 1]).sum()
        pair += (si * mu * wj / xi[0] * (Xj[:, 0] - xi[0]) * g[:, 0]).sum()
        hoop += (mu * (si * (wj - xi[0]) + xi[0] * (sj - si)) * g[:, 0]).sum()
    return gs, axial, pair, hoop


print("column  r/dx  f_lattice  f_kernel | axial (none / kernel) | radial = pair + hoop (none / kernel)")
for c in range(3):
    gs, a0, p0, h0 = rates(lambda a: 1.0, c)
    _, a1, p1, h1 = rates(s_kernel, c)
    print(f"{c:6d}  {(c + 0.5):4.1f}  {gs:9.4f}  {1 / s_kernel((c + 0.5) * dx):8.4f} | {a0:.3f} / {a1:.3f}"
          f"           | {p0 + h0:.3f} = {p0:.3f} + {h0:.3f} / {p1 + h1:.3f} = {p1:.3f} + {h1:.3f}")
