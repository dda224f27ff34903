"""HDF5 checkpoints: the whole device state, the scene, the parameters and the run's history, readable
with plain h5py.  Layout (all SI; attributes on the root unless said):

    /                 attrs: format = "warpsph-checkpoint", format_version, version (warpsph),
                      case, step, time, dt, dt_floor, precision, geometry, integrator, device,
                      n_particles, output_index (last output written), created (ISO time),
                      parameters (JSON), physics (JSON), scene (JSON), units (JSON),
                      position_origin (3,) [m]: the solver's internal origin (the centre of the initial
                      bounding box, r = 0 kept on the axis); F/x + position_origin are the positions
    /state/...        every device array by name: F/x (n, 3) positions [m] relative to position_origin
                      (as on the device: fp32 keeps its resolution far from the origin), F/v [m/s], F/rho [kg/m^3],
                      F/u [J/kg], F/S (n, 6) deviatoric stress [Pa] (xx, yy, zz, xy, xz, yz), F/eps_p, rates Rt/*, work
                      arrays Wk/* (pressure P [Pa], sound speed cs [m/s], ...), integrator scratch (H/*
                      or Y0/*, K/*), m (mass: kg, kg/m plane, kg/rad axisymmetric), mat, grp, body,
                      and the 1-element scalars t, dt, t_stop, dt_min, steps, flags.  Per-particle
                      datasets are in particle-id order (row k: particle k, as in /initial and the
                      frames); particle_id[s] is the particle in device slot s (reordering permutes
                      the slots), so a restart puts every particle back in its slot: bitwise
    /initial/...      the initial state (x, v, m, rho, u, S, eps_p, body, mat, group): for metrics
    /history/...      one dataset per history.csv column; attr `columns` gives their order
    /frames           attrs: times, files (the VTU frames written so far)
    /run              attrs: output_every [s], output_t0 [s], output_k0 (the output schedule
                      t_k = t0 + (k - k0) output_every, capped at t_end), t_end [s], restarts (JSON:
                      one entry per restart with the controls it changed), command (JSON)

Every dataset carries HDF5's Fletcher32 checksum; a corrupted dataset is refused on reading
(InputError naming it: exit code 2).

There is no random-number state: the solver is deterministic.  Writes are atomic (a temporary file
in the same directory, then os.replace), so a run killed while writing leaves the previous
checkpoint intact.
"""
from __future__ import annotations

import datetime
import json
import os

import h5py
import numpy as np

from . import __version__
from .errors import InputError
from .io import FIELD_UNITS, atomic_path

FORMAT = "warpsph-checkpoint"
FORMAT_VERSION = 1
UNITS = dict(FIELD_UNITS, time="s", dt="s", position="m", energy="J (per unit depth in plane strain)")


def _scene_json(scene):
    mats = [dict(name=m.name, rho0=m.rho0, eos=type(m.eos).__name__, eos_params=m.eos.params(),
                 **({"matrix_eos": type(m.eos.matrix).__name__, "matrix_params": m.eos.matrix.params()}
                    if m.porous else {}),
                 shear_modulus=m.shear_modulus,
                 strength=None if m.strength_model() is None else type(m.strength_model()).__name__,
                 strength_params=None if m.strength_model() is None else m.strength_model().params(),
                 fracture=None if m.fracture is None else dict(model=type(m.fracture).__name__,
                                                               params=m.fracture.params()),
                 cs_floor=m.cs_floor, p_min=m.p_min if np.isfinite(m.p_min) else None, source=m.source)
            for m in scene.materials()]
    bodies = [dict(name=b.name, shape=type(b.shape).__name__, material=b.material.name, velocity=b.velocity,
                   group=b.group) for b in scene.bodies]
    return json.dumps(dict(geometry=scene.geometry, dx=scene.dx, materials=mats, bodies=bodies,
                           boundaries=[dict(label=m.label, axis=str(m.axis), position=m.position, side=m.side)
                                       for m in scene.boundaries]), default=str)


def write_checkpoint(path, sim, case, parameters=None, history=(), frames=(), output_index=0, run=None):
    """Write `sim`'s complete state (and the run's bookkeeping) to `path`, atomically."""
    from dataclasses import asdict
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    arrays = sim.state.host_arrays()           # per-particle arrays in particle-id order
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            a = f.attrs
            a["format"], a["format_version"], a["version"] = FORMAT, FORMAT_VERSION, __version__
            a["case"] = case
            a["step"], a["time"] = sim.steps, sim.time
            a["dt"], a["dt_floor"] = float(arrays["dt"][0]), float(sim.dt_floor)
            a["precision"], a["geometry"] = sim.physics.precision, sim.scene.geometry
            a["integrator"], a["device"] = sim.physics.integrator, str(sim.device)
            a["n_particles"], a["output_index"] = sim.n, int(output_index)
            a["created"] = datetime.datetime.now(datetime.timezone.utc).isoformat()
            a["parameters"] = json.dumps(parameters or {}, default=str)
            a["physics"] = json.dumps(asdict(sim.physics), default=str)
            a["scene"] = _scene_json(sim.scene)
            a["units"] = json.dumps(UNITS)
            a["position_origin"] = np.asarray(sim.origin, dtype=float)
            st = f.create_group("state")
            for k, v in arrays.items():
                _dataset(st, k, v)
            ini = f.create_group("initial")
            for k, v in sim.arrays0.items():
                _dataset(ini, k, np.asarray(v))
            h = f.create_group("history")
            cols = list(history[0]) if history else []
            h.attrs["columns"] = json.dumps(cols)
            for c in cols:
                _dataset(h, c, np.array([float(r.get(c, np.nan)) for r in history]))
            rg = f.create_group("run")
            for k, v in (run or {}).items():
                rg.attrs[k] = json.dumps(v, default=str)
            fr = f.create_group("frames")
            fr.attrs["times"] = np.array([t for t, _ in frames], dtype=float)
            fr.attrs["files"] = json.dumps([p for _, p in frames])
    return path


def _dataset(group, name, data):
    data = np.asarray(data)
    if data.size == 0:
        return group.create_dataset(name, data=data)
    return group.create_dataset(name, data=data, fletcher32=True)


def _read(f, name, path):
    """One dataset (the Fletcher32 checksum is verified by HDF5 on reading)."""
    try:
        return f[name][()]
    except OSError as e:
        raise InputError(f"checkpoint {path!r} is corrupted: dataset /{name} fails its checksum ({e})") from None


def run_dir_of(path):
    """The run directory a checkpoint belongs to: RUN/checkpoints/NAME.h5 -> RUN."""
    d = os.path.dirname(os.path.abspath(path))
    return os.path.dirname(d) if os.path.basename(d) == "checkpoints" else d


def checkpoint_path(path):
    """A checkpoint file or a run directory (-> RUN/checkpoints/checkpoint.h5)."""
    if os.path.isdir(path):
        p = os.path.join(path, "checkpoints", "checkpoint.h5")
        if not os.path.isfile(p):
            raise InputError(f"run directory {path!r} has no checkpoint (expected {p})")
        return p
    return path


def read_checkpoint(path):
    """The checkpoint as a dict: attrs (decoded), state, initial, history rows, frames."""
    if not os.path.isfile(path):
        raise InputError(f"checkpoint {path!r} does not exist")
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise InputError(f"{path!r} is not a warpsph checkpoint")
            attrs = {k: (v.item() if hasattr(v, "item") and np.ndim(v) == 0 else v) for k, v in f.attrs.items()}
            for k in ("parameters", "physics", "scene", "units"):
                attrs[k] = json.loads(attrs[k])
            names = []
            f["state"].visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
            state = {name: _read(f, f"state/{name}", path) for name in names}
            initial = {k: _read(f, f"initial/{k}", path) for k in f["initial"]}
            cols = json.loads(f["history"].attrs["columns"])
            data = {c: _read(f, f"history/{c}", path) for c in cols}
            run = {}
            if "run" in f:
                for k, v in f["run"].attrs.items():
                    run[k] = json.loads(v)
            n = len(data[cols[0]]) if cols else 0
            history = [{c: (int(data[c][i]) if c == "step" else float(data[c][i])) for c in cols} for i in range(n)]
            frames = list(zip([float(t) for t in f["frames"].attrs["times"]], json.loads(f["frames"].attrs["files"])))
    except InputError:
        raise
    except (OSError, KeyError, ValueError) as e:
        raise InputError(f"cannot read checkpoint {path!r}: {e}") from None
    return dict(attrs=attrs, state=state, initial=initial, history=history, frames=frames, run=run, path=path)


def check_compatible(ckpt, case, sim=None, path="checkpoint"):
    """InputError unless the checkpoint belongs to `case`, this warpsph version and this scene."""
    a = ckpt["attrs"]
    if a["case"] != case:
        raise InputError(f"{path} is a checkpoint of case {a['case']!r}, not {case!r}")
    if a.get("format_version") != FORMAT_VERSION or str(a.get("version")).split(".")[:2] != __version__.split(".")[:2]:
        raise InputError(f"{path} was written by warpsph {a.get('version')} (checkpoint format "
                         f"{a.get('format_version')}); this is warpsph {__version__}: incompatible")
    if sim is not None:
        for key, mine in (("n_particles", sim.n), ("precision", sim.physics.precision),
                          ("geometry", sim.scene.geometry), ("integrator", sim.physics.integrator)):
            if a[key] != mine:
                raise InputError(f"{path}: {key} = {a[key]!r} but the scene has {mine!r}")
