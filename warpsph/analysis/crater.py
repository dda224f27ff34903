"""Transient-crater diagnostics from particle positions (solver independent: numpy, and for the volume-fraction
floor a Warp kernel, kernels/fraction.py).

Conventions (shared by the whole ``warpsph.analysis`` package)
-------------------------------------------------------------
A particle set ``parts`` is a dict of numpy arrays: ``x`` (n, 3) positions, ``v`` (n, 3) velocities,
``m`` (n,) masses, ``body`` (n,) integer body ids.  SI units.

geometry
    ``"plane"``         2D plane strain: x horizontal, y vertical, masses per unit depth (kg/m).
                        Horizontal distance from the impact axis is |x| (half models with x >= 0
                        and full models with both signs are both accepted).
    ``"axisymmetric"``  x = radius r >= 0, y = the vertical symmetry axis z; masses per radian.
    ``"3d"``            z vertical, impact axis through x = y = 0; horizontal distance sqrt(x^2+y^2).

The pre-impact target surface is the plane ``vertical == surface_level``; "depth" is measured
positive downward from it.

Crater-floor rule (``crater_profile``)
--------------------------------------
Particles are binned by horizontal distance in columns of width ~dx.  In each column the
particles are sorted by height and walked upward from the lowest one; the walk stops at the
first vertical gap larger than ``gap`` (default 2 dx).  The top of that contiguous stack, plus
``top_offset`` (default dx/2: particles sit at cell centres, half a spacing below the free
surface of the material they represent), is the floor height; everything above the gap (the
ejecta curtain, flying debris, jets) is ignored.  A column is valid only if its lowest particle
lies below ``surface_level`` (i.e. it contains target material that is still in place);
columns that are empty or hold only debris give NaN.  depth = surface_level - floor: positive
inside the cavity, zero on undisturbed ground, negative on the uplifted rim.  In 3D the columns
are the cells of an (x, y) grid of width dx (genuine vertical columns); their floors are averaged
in radial bins of width dx.
"""
from __future__ import annotations

import math

import numpy as np

from ..kernels.smoothing import KERNELS

GEOMETRIES = ("plane", "axisymmetric", "3d")

__all__ = [
    "GEOMETRIES", "horizontal_vertical", "crater_profile", "crater_metrics",
    "crater_metrics_from_profile", "crater_time", "growth_stopped", "growth_stop_time", "growth_window",
    "plateau_start", "plateau_range",
    "fraction_profile", "crater_metrics_fraction",
]


def _check_geometry(geometry):
    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry {geometry!r} is not one of {GEOMETRIES}")
    return geometry


def horizontal_vertical(x, geometry):
    """(horizontal distance from the impact axis >= 0, vertical coordinate) for positions x (n, 3)."""
    _check_geometry(geometry)
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] < 2:
        raise ValueError(f"positions must have shape (n, 2 or 3), got {x.shape}")
    if geometry == "3d":
        if x.shape[1] < 3:
            raise ValueError("3d geometry needs positions of shape (n, 3)")
        return np.hypot(x[:, 0], x[:, 1]), x[:, 2]
    return np.abs(x[:, 0]), x[:, 1]


def _select(parts, target_bodies):
    n = len(np.asarray(parts["x"]))
    if target_bodies is None:
        return np.ones(n, dtype=bool)
    body = np.asarray(parts["body"])
    return np.isin(body, np.atleast_1d(np.asarray(target_bodies)))


def _bin_edges(rh, dx, bins):
    if bins is None:
        rmax = float(rh.max()) if rh.size else dx
        nb = max(1, int(math.floor(rmax / dx)) + 1)
        return np.arange(nb + 1) * dx
    if np.isscalar(bins):
        nb = int(bins)
        if nb < 1:
            raise ValueError("bins must be >= 1")
        rmax = float(rh.max()) if rh.size else dx
        return np.linspace(0.0, rmax * (1 + 1e-12) + 1e-300, nb + 1)
    edges = np.asarray(bins, dtype=float)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0):
        raise ValueError("bins must be an increasing 1D array of bin edges")
    return edges


def _column_tops(col, z, gap, ncol, surface_level=np.inf, min_count=3):
    """Per column: (top, bottom) of the floor segment.

    A column's particles (``col`` in [0, ncol), heights ``z``) split into segments where a vertical gap
    exceeds ``gap``.  The floor segment is the highest one that starts below ``surface_level`` and
    holds at least ``min_count`` particles: flying debris and the ejecta curtain above the surface
    are skipped, and so are a lone particle or a thin slab detached near the bottom of the target
    (a crack must not be taken for the crater floor).  Columns without one give top = -inf,
    bottom = +inf."""
    top = np.full(ncol, -np.inf)
    bottom = np.full(ncol, np.inf)
    if col.size == 0:
        return top, bottom
    order = np.lexsort((z, col))           # by column, then by height
    c, zz = col[order], z[order]
    new_seg = np.ones(c.size, dtype=bool)
    new_seg[1:] = (c[1:] != c[:-1]) | ((zz[1:] - zz[:-1]) > gap)
    seg = np.cumsum(new_seg) - 1           # segment id per particle
    nseg = seg[-1] + 1
    s_col = c[new_seg]
    s_bot = zz[new_seg]
    s_top = np.full(nseg, -np.inf)
    np.maximum.at(s_top, seg, zz)
    s_cnt = np.bincount(seg, None, nseg)
    ok = (s_bot < surface_level) & (s_cnt >= min_count)
    if not ok.any():                       # tiny test sets: fall back to the lowest segment
        ok = np.zeros(nseg, dtype=bool)
        ok[np.flatnonzero(np.r_[True, s_col[1:] != s_col[:-1]])] = True
    # the highest qualifying segment of each column (segments are in height order per column)
    idx = np.flatnonzero(ok)
    last = np.full(ncol, -1)
    last[s_col[idx]] = idx                 # later (higher) segments overwrite earlier ones
    has = last >= 0
    top[has] = s_top[last[has]]
    bottom[has] = s_bot[last[has]]
    return top, bottom


def crater_profile(parts, geometry, dx, surface_level=0.0, target_bodies=None, bins=None,
                   gap=None, top_offset=None, return_edges=False):
    """Transient-cavity floor depth vs horizontal distance.

    Parameters
    ----------
    parts : dict with ``x`` (n, 3) (and ``body`` if ``target_bodies`` is given)
    geometry : "plane" | "axisymmetric" | "3d"
    dx : particle spacing (m); default bin width and gap scale
    surface_level : height of the pre-impact surface (m)
    target_bodies : body ids that make up the floor; None = all particles (impactor material that
        lines the cavity then counts as floor, which is what the cavity shape needs)
    bins : None (width dx from 0), an int (that many equal bins) or an array of bin edges
    gap : largest vertical gap still counted as contiguous material (default 2 dx)
    top_offset : added to the top particle's height to get the material surface (default dx/2)
    return_edges : also return the bin edges

    Returns
    -------
    r : (nb,) bin centres (m);  depth : (nb,) surface_level - floor (m), NaN for invalid columns
    (and edges (nb+1,) when ``return_edges``).  See the module docstring for the rule.
    """
    dx = float(dx)
    if not dx > 0:
        raise ValueError("dx must be > 0")
    gap = 2.0 * dx if gap is None else float(gap)
    top_offset = 0.5 * dx if top_offset is None else float(top_offset)
    sel = _select(parts, target_bodies)
    xs = np.asarray(parts["x"], dtype=float)[sel]
    rh, z = horizontal_vertical(xs, geometry)
    edges = _bin_edges(rh, dx, bins)
    nb = edges.size - 1
    r = 0.5 * (edges[:-1] + edges[1:])
    depth = np.full(nb, np.nan)
    if rh.size == 0:
        return (r, depth, edges) if return_edges else (r, depth)
    if geometry == "3d":
        # genuine vertical columns: an (x, y) grid of cells of width dx; the floor of each cell is
        # found with the contiguity rule, then cell depths are averaged in radial bins (by the
        # cell centre's distance from the axis).
        ix = np.floor(xs[:, 0] / dx).astype(np.int64)
        iy = np.floor(xs[:, 1] / dx).astype(np.int64)
        ix -= ix.min()
        iy -= iy.min()
        key = ix * (iy.max() + 1) + iy
        ukey, col = np.unique(key, return_inverse=True)
        top, bottom = _column_tops(col, z, gap, ukey.size, surface_level)
        # cell centres from the particles' mean horizontal position (robust to lattice offsets)
        cx = np.bincount(col, xs[:, 0], ukey.size) / np.bincount(col, None, ukey.size)
        cy = np.bincount(col, xs[:, 1], ukey.size) / np.bincount(col, None, ukey.size)
        valid = np.isfinite(top) & (bottom < surface_level)
        rc = np.hypot(cx, cy)[valid]
        dc = surface_level - (top[valid] + top_offset)
        ib = np.searchsorted(edges, rc, side="right") - 1
        ok = (ib >= 0) & (ib < nb)
        cnt = np.bincount(ib[ok], None, nb)
        tot = np.bincount(ib[ok], dc[ok], nb)
        has = cnt > 0
        depth[has] = tot[has] / cnt[has]
    else:
        ib = np.searchsorted(edges, rh, side="right") - 1
        inside = (ib >= 0) & (ib < nb)
        if inside.any():
            top, bottom = _column_tops(ib[inside], z[inside], gap, nb, surface_level)
            valid = np.isfinite(top) & (bottom < surface_level)
            depth[valid] = surface_level - (top[valid] + top_offset)
    if return_edges:
        return r, depth, edges
    return r, depth


def _fill_nan(r, d):
    """Linear interpolation over NaN columns (ends stay NaN-free by nearest value)."""
    ok = np.isfinite(d)
    if ok.all() or not ok.any():
        return d.copy()
    out = d.copy()
    out[~ok] = np.interp(r[~ok], r[ok], d[ok])
    return out


def _crossing(r, d, i0, level):
    """First position outward of index i0 where d falls to <= level (linear interpolation)."""
    after = np.flatnonzero(d[i0:] <= level)
    if after.size == 0:
        return float("nan")
    j = i0 + int(after[0])
    if j == 0:
        return float(r[0])
    d0, d1 = d[j - 1], d[j]
    f = (d0 - level) / (d0 - d1) if d0 != d1 else 0.0
    return float(r[j - 1] + f * (r[j] - r[j - 1]))


def crater_metrics_from_profile(r, depth, geometry, dx=None, threshold=0.0, edges=None):
    """Crater metrics from a floor profile (see ``crater_metrics`` for the returned keys)."""
    _check_geometry(geometry)
    r = np.asarray(r, dtype=float)
    depth = np.asarray(depth, dtype=float)
    if edges is None:
        if r.size > 1:
            mid = 0.5 * (r[1:] + r[:-1])
            edges = np.concatenate([[max(0.0, r[0] - (mid[0] - r[0]))], mid,
                                    [r[-1] + (r[-1] - mid[-1])]])
        else:
            w = dx if dx is not None else 2 * r[0]
            edges = np.array([r[0] - w / 2, r[0] + w / 2])
    edges = np.asarray(edges, dtype=float)
    width = np.diff(edges)
    out = dict(diameter=0.0, radius=0.0, depth=0.0, volume=0.0, volume_revolved=0.0,
               r_deepest=float("nan"), rim_height=float("nan"), closed=True,
               n_columns=int(np.isfinite(depth).sum()), threshold=float(threshold),
               volume_units="m^2 (per unit depth, full width)" if geometry == "plane" else "m^3")
    if not np.isfinite(depth).any():
        out.update(diameter=float("nan"), radius=float("nan"), depth=float("nan"),
                   volume=float("nan"), volume_revolved=float("nan"), closed=False)
        return out
    d = _fill_nan(r, depth)
    i0 = int(np.argmax(d))
    dmax = float(d[i0])
    out["r_deepest"] = float(r[i0])
    if not dmax > threshold:
        out["depth"] = max(dmax, 0.0)
        out["rim_height"] = float(max(0.0, -np.min(d)))
        return out
    # rim crossing, scanning outward from the deepest column (see crater_metrics for the rule)
    step = float(dx) if dx is not None else float(np.median(width))
    lev_a, lev_b = threshold + 0.5 * step, threshold + 1.5 * step
    if dmax > lev_b:
        ra, rb = _crossing(r, d, i0, lev_a), _crossing(r, d, i0, lev_b)
        radius = ra + 0.5 * (ra - rb)           # linear extrapolation to the threshold level
    else:
        radius = _crossing(r, d, i0, threshold)
    closed = math.isfinite(radius)
    ilast = int(np.searchsorted(r, radius, side="left")) if closed else d.size
    cav = slice(0, ilast)
    dpos = np.clip(d[cav], 0.0, None)
    w = width[cav]
    rev = float(np.sum(2.0 * np.pi * r[cav] * dpos * w))     # integral 2 pi r depth dr
    plane_full = float(np.sum(2.0 * dpos * w))               # both sides of the axis, per unit depth
    out.update(radius=radius, diameter=2.0 * radius if closed else float("nan"),
               depth=dmax, closed=closed, volume_revolved=rev,
               volume=plane_full if geometry == "plane" else rev)
    if closed:
        rim = (r >= radius) & (r <= 2.0 * radius)
        out["rim_height"] = float(max(0.0, -np.min(d[rim]))) if rim.any() else 0.0
    return out


def crater_metrics(parts, geometry, dx, surface_level=0.0, target_bodies=None, bins=None,
                   gap=None, top_offset=None, threshold=0.0, density=None):
    """Transient-crater metrics of a particle set.

    diameter = 2 x the horizontal distance R at which the floor, scanned outward from its deepest
    column, rises back to the pre-impact surface (depth = ``threshold``, default 0).  To be robust
    to particle noise (a disordered free surface scatters by a fraction of dx about the surface)
    and to the dx quantisation of a lattice, R is found as follows: r_a and r_b are the first
    positions outward of the deepest column where the profile (linearly interpolated between bin
    centres) falls to threshold + dx/2 and threshold + 3 dx/2; R is their linear extrapolation to
    the threshold level, R = r_a + (r_a - r_b)/2.  (Cavities shallower than 3 dx/2: the direct
    crossing of the threshold.)  NaN, with ``closed = False``, if the floor never comes back up
    inside the binned range.  Accuracy on lattices: |R error| <= dx/2 for rim slopes >~ 1;
    ``threshold`` can be raised a little when the far field sits below ``surface_level``
    (lithostatic compaction).
    depth = the largest depth.  volume = cavity volume below the pre-impact surface inside the
    crater radius: axisymmetric / 3D: sum 2 pi r depth dr (m^3); plane: the full-width integral
    per unit depth, 2 x sum depth dr (m^2).  ``volume_revolved`` is always the axisymmetric
    integral of the profile (for a plane run: the crude "revolve the 2D profile" equivalent used
    to compare with 3D scaling).  ``mass`` = density x volume and ``mass_revolved`` when
    ``density`` is given.  Also: radius, r_deepest, rim_height (highest uplift within [R, 2R]),
    closed, n_columns, volume_units, and the profile itself (``profile_r``, ``profile_depth``).
    """
    r, dep, edges = crater_profile(parts, geometry, dx, surface_level, target_bodies, bins,
                                   gap, top_offset, return_edges=True)
    out = crater_metrics_from_profile(r, dep, geometry, dx, threshold, edges)
    if density is not None:
        out["mass"] = float(density) * out["volume"]
        out["mass_revolved"] = float(density) * out["volume_revolved"]
    out["profile_r"] = r
    out["profile_depth"] = dep
    return out


def crater_time(history_times, volumes):
    """Time of the maximum cavity volume over an output history (NaN volumes are skipped)."""
    t = np.asarray(history_times, dtype=float)
    v = np.asarray(volumes, dtype=float)
    if t.shape != v.shape or t.size == 0:
        raise ValueError("times and volumes must be non-empty and of equal length")
    if not np.isfinite(v).any():
        return float("nan")
    return float(t[int(np.nanargmax(v))])


# The growth criterion's windows, as fractions of the gravity-regime formation time T (analysis.scaling
# formation_time): the diameter plateau over T / 6, the volume drop over T / 18.  For kt_impact's default (T = 53.9 s)
# and the Collins et al. 2020 preset (52.4 s) that is 9.0 / 8.7 s and 3.0 / 2.9 s, i.e. 3 outputs and 1 output of the
# case's default 3-s interval: the rule as it was when it counted outputs.  Each window also spans at least that
# many output intervals (plateau_start's min_intervals), so coarser outputs keep the old count.
GROWTH_WINDOW_FRACTION = 1.0 / 6.0
VOLUME_DROP_FRACTION = 1.0 / 18.0
PLATEAU_INTERVALS = 3       # the diameter plateau spans at least 3 output intervals, the volume drop at least 1
VOLUME_DROP = 0.01          # a volume this far below the maximum is a drop, not particle noise


def growth_window(formation_time):
    """growth_stopped's windows [s] for a crater of formation time T [s]: dict(window=T / 6, drop_window=T / 18)."""
    return dict(window=GROWTH_WINDOW_FRACTION * formation_time, drop_window=VOLUME_DROP_FRACTION * formation_time)


def plateau_start(times, window, min_intervals=1):
    """Index of the first output of the window ending at the last output: the last output at least ``window``
    seconds (to 1e-9 relative) and at least ``min_intervals`` outputs before it, so that the window spans >= ``window``
    whatever the output interval; None when the history does not reach back that far."""
    t = np.asarray(times, dtype=float)
    if not window > 0:
        raise ValueError("window must be > 0 s")
    if t.size <= min_intervals:
        return None
    k = np.flatnonzero(t <= t[-1] - window * (1.0 - 1e-9))
    return min(int(k[-1]), t.size - 1 - min_intervals) if k.size else None


def growth_stopped(times, diameters, *, window, rel_tol=0.01, abs_tol=0.0, volumes=None, volume_drop=VOLUME_DROP,
                   drop_window=None):
    """Has the transient crater stopped growing at the last output?

    Rule (either condition is enough), in time rather than in outputs.  (Counted in outputs, kt_impact with outputs
    every 1 s instead of 3 s stopped on a 3-s diameter plateau within dx at resolution 16, D_tc 66.2 km against
    75.3 km, and on a one-output dip of the volume at resolution 8; docs/axisymmetric.md section 17.)
      (a) diameter plateau: over the last ``window`` seconds and at least 3 output intervals (plateau_start)
          every output has a finite diameter and their spread max - min is <= max(rel_tol x last diameter,
          abs_tol); i.e. the diameter changed by less than 1 % (default) or less than ``abs_tol`` (pass abs_tol =
          dx for "one dx") in that time;
      (b) volume past its maximum: ``volumes`` are given, the maximum volume lies at or before the start of the
          last ``drop_window`` seconds and at least 1 output interval (plateau_start; default window / 3), and every
          output after that start is below the maximum by more than ``volume_drop`` (a fraction, default 1 %, to
          ride over particle noise).
    ``times`` must be increasing and match ``diameters`` (it fixes the order of outputs).
    """
    t = np.asarray(times, dtype=float)
    D = np.asarray(diameters, dtype=float)
    if t.shape != D.shape:
        raise ValueError("times and diameters must have equal length")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ValueError("times must be strictly increasing")
    if t.size == 0:
        return False
    k0 = plateau_start(t, window, PLATEAU_INTERVALS)
    if k0 is not None:
        w = D[k0:]
        if np.all(np.isfinite(w)) and w[-1] > 0:
            tol = max(rel_tol * abs(w[-1]), abs_tol)
            if w.max() - w.min() <= tol:
                return True
    if volumes is not None:
        V = np.asarray(volumes, dtype=float)
        if V.shape != t.shape:
            raise ValueError("volumes must match times")
        kd = plateau_start(t, window / 3.0 if drop_window is None else drop_window, 1)
        if np.isfinite(V).any() and kd is not None:
            k = int(np.nanargmax(V))
            vmax = V[k]
            after = V[kd + 1:]
            if k <= kd and vmax > 0 and np.all(np.isfinite(after)) and np.all(after < vmax * (1 - volume_drop)):
                return True
    return False


def growth_stop_time(times, diameters, *, window, rel_tol=0.01, abs_tol=0.0, volumes=None, volume_drop=VOLUME_DROP,
                     drop_window=None):
    """First output time at which ``growth_stopped`` holds on the history up to it; None if never."""
    t = np.asarray(times, dtype=float)
    D = np.asarray(diameters, dtype=float)
    V = None if volumes is None else np.asarray(volumes, dtype=float)
    for k in range(1, t.size + 1):
        if growth_stopped(t[:k], D[:k], window=window, rel_tol=rel_tol, abs_tol=abs_tol,
                          volumes=None if V is None else V[:k], volume_drop=volume_drop, drop_window=drop_window):
            return float(t[k - 1])
    return None


def plateau_range(volumes, values, volume_drop=VOLUME_DROP):
    """(min, max, count) of ``values`` over the outputs whose cavity volume is within ``volume_drop`` of the
    largest: the outputs that the growth criterion's own noise tolerance cannot tell apart from the transient
    crater (the one of maximum volume), so the spread of a crater measure over them is its uncertainty from the
    choice of output.  (kt_impact 3D at resolution 4, 60 deg: D 84.3 and 81.2 km at 27 and 30 s, volumes 0.4 %
    apart.)  NaN volumes are skipped; (nan, nan, 0) when none is finite."""
    V = np.asarray(volumes, dtype=float)
    x = np.asarray(values, dtype=float)
    if V.shape != x.shape:
        raise ValueError("volumes and values must have equal length")
    if not np.isfinite(V).any():
        return float("nan"), float("nan"), 0
    sel = np.isfinite(V) & (V >= (1.0 - volume_drop) * np.nanmax(V))
    xs = x[sel][np.isfinite(x[sel])]
    if not xs.size:
        return float("nan"), float("nan"), int(sel.sum())
    return float(xs.min()), float(xs.max()), int(sel.sum())


# ---- the volume-fraction floor: one rule for (r, z) and 3D (issue 10, docs/axisymmetric.md section 8) ----------
def fraction_profile(parts, geometry, dx, surface_level=0.0, h=None, mirrors=(), spacing=0.5, bins=None,
                     level=0.5, top=6.0, return_edges=False, kernel="cubic", device="cpu"):
    """Crater-floor depth vs horizontal distance from the material's volume fraction.

    phi(x) = sum_j V_j W(x - x_j) with the solver's smoothing kernel (`kernel`, a name of
    kernels/smoothing.py KERNELS; h default its h_factor x dx) in the geometry's own space: the (r, z) half-plane with areas V = m / (rho r) (m per radian)
    and the axis images in axisymmetric geometry, 3D with volumes m / rho and the images of `mirrors`
    (tuples (axis, position): the stored half or quarter space).  phi is ~1 inside the material whatever the
    particles' arrangement, 1/2 at a free surface.  On a grid of nodes `spacing` dx apart, each vertical
    column is scanned upward from one support above the lowest particle; its floor is where phi first falls
    below `level` (linear interpolation), columns that start empty give NaN.  Column floors are averaged in
    radial bins (`bins`: edges; default the kt_impact bins, width dx, the central one 2 dx).  phi is summed by
    kernels/fraction.py on the Warp `device` (a run's own device: millions of particles take seconds on a GPU).

    Unlike crater_profile's particle columns (3D: cells of dx x dx), the floor does not depend on how many
    particles a column holds: in 3D a cell whose particles have moved sideways (the columns of an
    excavation flow spread apart) keeps no upper particles and reads as deep (docs/axisymmetric.md
    section 8), and the (r, z) ring and the 3D cell then measure different things.  Nodes above
    surface_level + `top` dx are not evaluated (the floor of the cavity and the rim lie below)."""
    _check_geometry(geometry)
    dx = float(dx)
    kern = KERNELS[kernel]
    h = kern.h_factor * dx if h is None else float(h)
    sup = kern.support * h
    x = np.asarray(parts["x"], float)
    m, rho = np.asarray(parts["m"], float), np.asarray(parts["rho"], float)
    dim = 3 if geometry == "3d" else 2
    up = dim - 1
    if geometry == "axisymmetric":
        V = m / (rho * np.abs(x[:, 0]))
        mirrors = tuple(mirrors) + ((0, 0.0),)
    else:
        V = m / rho
    pos = x[:, :dim].copy()
    lo_h = [pos[:, d].min() for d in range(dim - 1)]
    hi_h = [pos[:, d].max() for d in range(dim - 1)]
    # columns within one support of a lateral edge of the material see a one-sided sum (phi ~ 1/2 at any
    # height): they are left out, unless the edge is a mirror plane (its images complete the sum; the grid
    # then starts on the plane)
    inner = [[a + sup, b - sup] for a, b in zip(lo_h, hi_h)]
    for axis, c in mirrors:
        if axis < dim - 1 and c <= lo_h[axis]:
            lo_h[axis] = inner[axis][0] = float(c)
    z_lo = pos[:, up].min() + sup
    z_hi = surface_level + top * dx
    P, VV = [pos], [V]
    for axis, c in mirrors:
        P = P + [np.where(np.arange(dim) == axis, 2 * c - p, p) for p in P]
        VV = VV + VV
    pos, V = np.concatenate(P), np.concatenate(VV)
    near = (pos[:, up] > z_lo - sup) & (pos[:, up] < z_hi + sup)
    pos, V = pos[near], V[near]
    s = float(spacing) * dx
    axes = [np.arange(a, b + 0.5 * s, s) + 0.5 * s for a, b in zip(lo_h, hi_h)] + [np.arange(z_lo, z_hi, s)]
    grid = _fraction_nodes(pos, V, axes, s, kern, h, dim, device)
    zs = axes[-1]
    col = grid.reshape(-1, zs.size)
    below = col < level
    j = np.clip(np.where(below.any(1), below.argmax(1), zs.size - 1), 1, zs.size - 1)
    ci = np.arange(col.shape[0])
    p0, p1 = col[ci, j - 1], col[ci, j]
    f = np.where(p0 != p1, (p0 - level) / np.where(p0 != p1, p0 - p1, 1.0), 0.0)
    floor = zs[j - 1] + f * s
    floor[~below.any(1)] = zs[-1]             # material up to the highest node evaluated
    floor[col[:, 0] < level] = np.nan
    keep = np.ones(grid.shape[:-1], bool)
    for d in range(dim - 1):
        sl = [None] * (dim - 1)
        sl[d] = slice(None)
        keep &= ((axes[d] >= inner[d][0]) & (axes[d] <= inner[d][1]))[tuple(sl)]
    floor[~keep.ravel()] = np.nan
    if dim == 2:
        rc = np.abs(axes[0])
    else:
        X, Y = np.meshgrid(axes[0], axes[1], indexing="ij")
        rc = np.hypot(X, Y).ravel()
    edges = np.asarray(bins, float) if bins is not None else \
        np.concatenate([[0.0], np.arange(2, int(np.ceil(rc.max() / dx)) + 1) * dx])
    nb = edges.size - 1
    ib = np.searchsorted(edges, rc, side="right") - 1
    ok = (ib >= 0) & (ib < nb) & np.isfinite(floor)
    cnt = np.bincount(ib[ok], None, nb)
    tot = np.bincount(ib[ok], floor[ok], nb)
    depth = np.where(cnt > 0, surface_level - tot / np.maximum(cnt, 1), np.nan)
    r = 0.5 * (edges[:-1] + edges[1:])
    return (r, depth, edges) if return_edges else (r, depth)


_FRACTION_KERNELS = {}


def _fraction_nodes(pos, V, axes, s, kern, h, dim, device):
    """phi at the nodes of `axes` (uniform, spacing s): the node-gather kernel of kernels/fraction.py over a
    wp.HashGrid of the particles (cells of one support; 2D in the z = 0 plane)."""
    import warp as wp
    from ..kernels.fraction import make_fraction_kernel
    if kern.name not in _FRACTION_KERNELS:
        _FRACTION_KERNELS[kern.name] = make_fraction_kernel(kern.f)
    shape = [a.size for a in axes] + [1] * (3 - dim)
    if len(V) == 0 or 0 in shape:
        return np.zeros(shape[:dim])
    sup = kern.support * h
    p3 = np.zeros((len(V), 3))
    p3[:, :dim] = pos
    ext = np.ptp(p3, axis=0) + 2 * sup
    cells = [int(min(256, max(1, np.ceil(e / sup)))) for e in ext[:dim]] + [1] * (3 - dim)
    x = wp.array(p3, dtype=wp.vec3d, device=device)
    grid = wp.HashGrid(*cells, device=device, dtype=wp.float64)
    grid.build(x, sup)
    phi = wp.zeros(int(np.prod(shape)), dtype=wp.float64, device=device)
    origin = [a[0] for a in axes] + [0.0] * (3 - dim)
    wp.launch(_FRACTION_KERNELS[kern.name], dim=phi.shape[0], device=device,
              inputs=[grid.id, x, wp.array(np.asarray(V, float), dtype=wp.float64, device=device), wp.vec3d(*origin),
                      float(s), shape[1], shape[2], 1.0 / h, sup, kern.sigma(dim) / h ** dim, phi])
    return phi.numpy().reshape(shape[:dim])


def crater_metrics_fraction(parts, geometry, dx, surface_level=0.0, density=None, **kw):
    """crater_metrics (diameter, depth, volume, ...) of the volume-fraction floor (``fraction_profile``; its
    keyword arguments pass through): the same rule in (r, z) and 3D."""
    r, dep, edges = fraction_profile(parts, geometry, dx, surface_level, return_edges=True, **kw)
    out = crater_metrics_from_profile(r, dep, geometry, dx, 0.0, edges)
    if density is not None:
        out["mass"] = float(density) * out["volume"]
    out["profile_r"], out["profile_depth"] = r, dep
    return out
