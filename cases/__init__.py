"""The case registry: each case is a short declarative description of a scene, its parameters and
its metrics.  `python -m warpsph.cases --list` lists them; `warpsph.cases.get(name).run(...)` runs
one from Python with the same outputs as the CLI."""
from __future__ import annotations

from dataclasses import dataclass

from warpsph.errors import InputError
from warpsph.params import SOLVER_PARAMS, Param, parse_sets, physics_options, resolve


@dataclass
class Case:
    name: str
    description: str
    params: list                      # case parameters (solver options are appended)
    build: object                     # build(values) -> Scene
    t_end: float                      # default end time [s]
    frames: int = 20                  # default number of outputs
    track: object = None              # track(snap, sim, values) -> dict per output
    stop: object = None               # stop(rows, values) -> bool
    metrics: object = None            # metrics(result, values) -> dict
    report: object = None             # report(result, values) -> None (writes extra files)
    mode_defaults: object = None      # mode_defaults(values) -> {name: default} for names not given
    units: str = "SI"                 # "SI" or "dimensionless" (plots and images then show no SI units)

    def all_params(self):
        own = {p.name for p in self.params}
        solver = [p for p in SOLVER_PARAMS if p.name not in own]
        common = [Param("t_end", self.t_end, "s", lo=1e-30, hi=1e30, help="end time"),
                  Param("frames", self.frames, "1", kind="int", lo=1, hi=100000, help="number of outputs after t = 0 "
                        "(output interval t_end / frames)"),
                  Param("output_every", None, "s", lo=1e-30, hi=1e30, optional=True,
                        help="output interval (overrides frames; kept on restart)"),
                  Param("precision", "fp64", kind="choice", choices=("fp64", "fp32"), help="floating-point precision"),
                  Param("energy_limit", 0.2, "1", lo=0.0, hi=1e6, help="stop (exit 3) when the relative energy "
                        "error exceeds this (0: no limit)")]
        return self.params + common + solver

    def values(self, **overrides):
        v = resolve(self.all_params(), overrides)
        if self.mode_defaults is not None:
            for k, val in self.mode_defaults(v).items():
                if k not in overrides or overrides[k] is None:
                    v[k] = val
        return v

    def parse_sets(self, items):
        """{name: value} from NAME=VALUE strings (the CLI's --set), each value parsed and checked by its Param;
        InputError (one line) for a malformed item or an unknown name."""
        return parse_sets(items, self.all_params(), f"case {self.name}")

    def scene(self, **overrides):
        """The Scene this case builds for the given parameter values (defaults otherwise)."""
        v = self.values(**overrides)
        return self._scene(v)

    def _scene(self, v):
        scene = self.build(v)
        scene.name = self.name
        scene.units = self.units
        scene.with_physics(precision=v["precision"], **physics_options(v))
        scene.resolved_physics().validated()
        return scene

    @property
    def criterion(self):
        """One line: when the case ends early by its own criterion (the stop function's docstring)."""
        doc = getattr(self.stop, "__doc__", None) if self.stop else None
        if doc:
            return " ".join(doc.strip().split("\n\n")[0].split()).rstrip(".")
        return "its end criterion" if self.stop else None

    def prepare(self, restart=None, **overrides):
        """(values, scene, ckpt, changes) for a run: with `restart` (a checkpoint or run directory) the
        parameters come from the checkpoint and only the numerical controls (RESTART_CONTROLS: t_end,
        frames, output_every, cfl, dt, energy_limit) may be changed; `changes` lists them (old, new)."""
        from warpsph.runner import RESTART_CONTROLS
        ck, changes = None, {}
        if restart is not None:
            from warpsph.checkpoint import check_compatible, checkpoint_path, read_checkpoint
            extra = set(overrides) - set(RESTART_CONTROLS)
            if extra:
                raise InputError(f"on restart the parameters come from the checkpoint; only "
                                 f"{', '.join(RESTART_CONTROLS)} may be changed (got: {', '.join(sorted(extra))})")
            path = checkpoint_path(restart)
            ck = read_checkpoint(path)
            check_compatible(ck, self.name, path=path)
            stored = ck["attrs"]["parameters"]
            known = {p.name for p in self.all_params()}
            base = {k: val for k, val in stored.items() if k in known}
            for k, val in overrides.items():
                old = base.get(k)
                if old != val:
                    changes[k] = (old, val)
            overrides = dict(base, **overrides)
        v = self.values(**overrides)
        return v, self._scene(v), ck, changes

    def run(self, out=None, device="cpu", quiet=True, write_frames=None, checkpoint_every=0,
            keep_checkpoints=False, restart=None, **kw):
        """Run the case; returns warpsph.runner.RunResult.  With `restart` (a checkpoint path or a run
        directory) the parameters come from the checkpoint; t_end (to extend the run), the output
        schedule and the numerical controls (cfl, dt, energy_limit) may be changed.  Keyword arguments
        of warpsph.run (overwrite, max_wall, max_steps, fields, vtu_format, command, ...) pass through; the
        frame options left None (write_frames, fields, vtu_format, frame_select) are the defaults, or on a
        restart the run's own."""
        from warpsph.runner import run as run_scene
        run_kw = {k: kw.pop(k) for k in ("overwrite", "max_wall", "max_steps", "fields", "vtu_format", "command",
                                         "handle_signals", "started", "check_resources", "frame_select") if k in kw}
        overrides = kw
        v, scene, ck, changes = self.prepare(restart=restart, **overrides)
        explicit_every = overrides.get("output_every", None if restart is not None else v["output_every"])
        frames = None
        if explicit_every is None and (restart is None or "frames" in overrides):
            frames = v["frames"]
        result = run_scene(
            scene, out=out, t_end=v["t_end"], frames=frames, output_every=explicit_every, device=device,
            quiet=quiet, name=self.name, parameters=v,
            track=(lambda snap, sim: self.track(snap, sim, v)) if self.track else None,
            stop=(lambda rows: self.stop(rows, v)) if self.stop else None,
            metrics=(lambda res: self.metrics(res, v)) if self.metrics else None,
            write_frames=write_frames, checkpoint_every=checkpoint_every, keep_checkpoints=keep_checkpoints,
            restart=restart, energy_limit=v["energy_limit"] or None, criterion=self.criterion,
            restart_changes=changes, **run_kw)
        if self.report is not None:
            self.report(result, v)
        return result


REGISTRY: dict[str, Case] = {}


def register(case):
    REGISTRY[case.name] = case
    return case


def get(name):
    _load()
    if name not in REGISTRY:
        raise InputError(f"unknown case {name!r} (known: {', '.join(sorted(REGISTRY))})")
    return REGISTRY[name]


def names():
    _load()
    return sorted(REGISTRY)


def _load():
    from . import elastic_collision, iron_bar, kt_impact, nakamura_fujiwara, pierazzo2008  # noqa: F401
