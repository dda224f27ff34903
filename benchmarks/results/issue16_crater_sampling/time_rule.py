"""The cost of one growth_stopped call on a 50-output history, at the tree given (a checkout: 6d86922 or now).

    python benchmarks/results/issue16_crater_sampling/time_rule.py TREE
"""
import sys, timeit, numpy as np
sys.path.insert(0, sys.argv[1])
from warpsph.analysis import crater as C
t = np.arange(0, 150.0, 3.0); D = 8e4 * (1 - np.exp(-t / 10)); V = (t / 15) ** 2 * np.exp(-t / 15)
if 'window' in C.growth_stopped.__code__.co_varnames:      # now: the windows of kt_impact's default (T = 53.9 s)
    from warpsph.analysis.scaling import formation_time
    win = C.growth_window(formation_time(30e3, 5e3, 9.81))
    f = lambda: C.growth_stopped(t, D, rel_tol=0.01, abs_tol=940.0, volumes=V, **win)
else:
    f = lambda: C.growth_stopped(t, D, n=3, rel_tol=0.01, abs_tol=940.0, volumes=V)
n = 20000
print(sys.argv[1], f"{timeit.timeit(f, number=n) / n * 1e6:.1f} us per call (50 outputs)")
