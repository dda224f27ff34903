# Moments of the (r, z) pair sums on an ideal lattice (dx = 1, h = 1.2 dx, cubic spline), printed by this script:
# the GS density ratio, the weighted and plain dv_z/dz of a linear field, the weighted dv_r/dr of v_r = a r, and
# grad r with even (ring-radius) and odd (signed) axis images.  Magnitudes matter (the printed signs are negative).
import numpy as np
dx=1.0; h=1.2; nr, nz = 12, 30
r = (np.arange(nr)+0.5)*dx; z=(np.arange(nz)+0.5)*dx
R,Z = np.meshgrid(r,z,indexing='ij'); x=np.c_[R.ravel(),Z.ravel()]
rho=1.0; mu = rho*dx*dx*np.ones(len(x)); m = mu*x[:,0]
def cubic(q):
    s=10/(7*np.pi*h*h)
    w=np.where(q<1,1-1.5*q*q+0.75*q**3,np.where(q<2,0.25*(2-q)**3,0)); dw=np.where(q<1,-3*q+2.25*q*q,np.where(q<2,-0.75*(2-q)**2,0))
    return s*w, s*dw/h
imgs=[(x,1.0),(x*np.array([-1,1]),-1.0)]
sel = [(c, 15) for c in range(5)]
for c, rr in sel:
    i = c*nz+rr; xi=x[i]
    Mzz=Mrr=0; k=0; gs=0; plain_zz=0; plain_rr=0; kodd=0
    for Xj,sr in imgs:
        d = xi - Xj; q=np.hypot(d[:,0],d[:,1])/h; w,dw=cubic(q)
        qq=np.hypot(d[:,0],d[:,1]); g=np.where(qq>0, dw/np.where(qq>0,qq,1),0)[:,None]*d
        wj=np.abs(Xj[:,0]); wsig = Xj[:,0]
        gs += (m*w).sum()/xi[0]
        # weighted moment: (1/rho) sum mu_j (|w_j|/w_i) (x_j - x_i) d W  (gradient of linear field)
        Mzz += (mu*wj/xi[0]*(Xj[:,1]-xi[1])*g[:,1]).sum()
        Mrr += (mu*wj/xi[0]*(sr*Xj[:,0]*0+ (Xj[:,0]-xi[0]))*g[:,0]).sum()
        plain_zz += (mu*(Xj[:,1]-xi[1])*g[:,1]).sum()
        k += (mu*(wj-xi[0])*g[:,0]).sum()
        kodd += (mu*(wsig-xi[0])*g[:,0]).sum()
    print(f"col {c} r={xi[0]:.1f}: GS rho/rho {gs:.3f}  weighted dvz/dz moment {-Mzz:.3f}  plain {-plain_zz:.3f}  weighted dvr/dr {-Mrr:.3f}  k_r even {-k:.3f} odd {-kodd:.3f}")
