"""Command line: python -m warpsph.cases [--list] CASE [--params] [options]."""
from __future__ import annotations

import argparse
import json
import os
import sys

import time

STARTED = time.perf_counter()

from warpsph.errors import GuardTrip, InputError, RunStopped, WriteError  # noqa: E402

EPILOG = """\
examples:
  python -m warpsph.cases --list
  python -m warpsph.cases elastic_collision --params
  python -m warpsph.cases elastic_collision --resolution 30 --set velocity=-0.05 --out runs/ec
  python -m warpsph.cases elastic_collision --set geometry=3d --resolution 8 --precision fp32
  python -m warpsph.cases kt_impact --resolution 40 --dry-run
  python -m warpsph.cases elastic_collision --restart runs/elastic_collision --t-end 6

Units are SI unless a case says it is dimensionless (elastic_collision).  Outputs in --out:
frames/*.vtu and CASE.pvd (open in ParaView), history.csv, summary.json, checkpoints/checkpoint.h5.
A non-empty --out holding another run is refused unless --overwrite (which clears it).
Restart: --restart RUN_DIR (or a checkpoint file) continues the run in place; --t-end extends it with
the same output interval; cfl, dt, energy_limit (--set) and the output schedule may be changed.
Stopping: Ctrl-C (SIGINT) or SIGTERM, --max-wall and --max-steps stop at the end of the current
guard block (16 steps) with a checkpoint and summary.json; continue with --restart.  A signal during
the case's final analysis (after the stepping) exits at once: the checkpoint and a summary.json without
metrics are written.  A restart keeps the run's frame options unless they are given again.
Exit codes: 0 completed (or ended by the case's criterion), 2 bad input (nothing written; also a run
that would not fit in memory or on disk, and a corrupted checkpoint), 3 a run-time guard tripped (the
last good state is written as a checkpoint and a frame), 4 an output could not be written (the path
is named), 5 stopped by --max-wall/--max-steps, 130 SIGINT, 143 SIGTERM.
"""


def parser():
    from warpsph import __version__
    p = argparse.ArgumentParser(
        prog="python -m warpsph.cases", description="Run a warpsph case (SPH for elastic-plastic solids).",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", nargs="?", help="case name (see --list)")
    p.add_argument("--version", action="version", version=f"warpsph {__version__}")
    p.add_argument("--list", action="store_true", help="list the cases with a one-line description")
    p.add_argument("--params", action="store_true", help="print the case's parameters (name, default, unit, range)")
    p.add_argument("--device", default="cpu", help="Warp device: cpu (default) or cuda:0")
    p.add_argument("--out", default=None, help="output directory (default runs/CASE; on --restart the run's own)")
    p.add_argument("--overwrite", action="store_true", help="clear --out if it holds another run")
    p.add_argument("--resolution", default=None, help="the case's resolution parameter (see --params)")
    p.add_argument("--t-end", dest="t_end", default=None, help="end time [s]")
    p.add_argument("--frames", default=None, help="number of outputs after t = 0 (interval t_end / frames)")
    p.add_argument("--output-every", dest="output_every", default=None, metavar="T",
                   help="output interval [s] (instead of --frames; kept on restart)")
    p.add_argument("--precision", default=None, help="fp64 (default) or fp32")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE",
                   help="set a case parameter (repeatable)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no progress messages")
    p.add_argument("--checkpoint-every", dest="checkpoint_every", default="0", metavar="K",
                   help="write OUT/checkpoints/checkpoint.h5 every K steps (always at the end and on a stop)")
    p.add_argument("--keep-checkpoints", action="store_true", help="also keep one checkpoint file per write")
    p.add_argument("--restart", default=None, metavar="RUN_DIR|FILE",
                   help="continue the run in RUN_DIR (or in checkpoint FILE); in place unless --out")
    p.add_argument("--max-wall", dest="max_wall", default=None, metavar="SECONDS",
                   help="stop cleanly (checkpoint, exit 5) once the wall time exceeds SECONDS")
    p.add_argument("--max-steps", dest="max_steps", default=None, metavar="N",
                   help="stop cleanly (checkpoint, exit 5) after N steps of this invocation")
    p.add_argument("--dry-run", action="store_true",
                   help="print particles, estimated steps, memory, disk and wall time; run nothing")
    p.add_argument("--fields", default=None, metavar="A,B,...",
                   help="point data written to the frames (default all; see frames/*.vtu; on --restart the run's own)")
    p.add_argument("--no-frames", dest="no_frames", action="store_true",
                   help="write no VTU frames (a --restart keeps the run's choice)")
    p.add_argument("--frame-stride", dest="frame_stride", default=None, metavar="N",
                   help="frames keep every N-th particle (by particle id; default 1: all; on --restart the run's own)")
    p.add_argument("--frame-slab", dest="frame_slab", default=None, metavar="AXIS:LO:HI",
                   help="frames keep only the particles with LO <= AXIS <= HI [m] (AXIS x, y or z), e.g. y:0:2000")
    p.add_argument("--vtu-format", dest="vtu_format", default=None, choices=("compressed", "binary", "ascii"),
                   help="frame encoding: compressed (binary + zlib, default), binary (raw, faster), ascii")
    return p


def _fail(msg):
    print(f"error: {msg}", file=sys.stderr)
    return 2


def _command(argv):
    import shlex
    args = sys.argv[1:] if argv is None else list(argv)
    return " ".join(["python -m warpsph.cases"] + [shlex.quote(a) for a in args])


def _warn(obj):
    res = getattr(obj, "result", obj)
    for w in (getattr(res, "summary", None) or {}).get("warnings", []):
        print(f"warning: {w}", file=sys.stderr)


def _size(b):
    if b is None:
        return "unknown"
    for unit, f in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= f:
            return f"{b / f:.3g} {unit}"
    return f"{b} B"


def _frame_select(stride, slab):
    """--frame-stride / --frame-slab as runner.run's frame_select (InputError: one line, exit 2); None when
    neither is given (the default, or on a restart the run's own)."""
    from warpsph.io import check_frame_select
    if stride is None and slab is None:
        return None
    stride = "1" if stride is None else stride
    try:
        n = int(stride)
    except ValueError:
        raise InputError(f"--frame-stride {stride!r} is not an integer >= 1") from None
    box = None
    if slab is not None:
        parts = slab.split(":")
        try:
            assert len(parts) == 3 and parts[0] in ("x", "y", "z")
            box = (parts[0], float(parts[1]), float(parts[2]))
        except (AssertionError, ValueError):
            raise InputError(f"--frame-slab {slab!r} is not of the form AXIS:LO:HI (AXIS x, y or z; LO < HI in m)") \
                from None
    try:
        return check_frame_select(n, box)
    except InputError as e:
        raise InputError(f"--frame-stride/--frame-slab: {e}") from None


def _dry_run(case, args, values, device, fields):
    from warpsph.runner import Schedule, _interval, estimate, frame_options
    v, scene, ck, changes = case.prepare(restart=args.restart, **values)
    t_now = 0.0 if ck is None else float(ck["attrs"]["time"])
    every = _interval(v["t_end"], None if v.get("output_every") else v["frames"], v.get("output_every"))
    if ck is not None and "frames" not in values and "output_every" not in values:
        every = ck["run"].get("output_every", every)
    n_out = Schedule(every, v["t_end"], t_now).last + (1 if ck is None else 0)
    out = args.out or (os.path.join("runs", case.name) if ck is None else args.restart)
    dt_hint = None
    if ck is not None and len(ck["history"]) > 1:
        a, b = ck["history"][-2], ck["history"][-1]
        dt_hint = (b["time"] - a["time"]) / max(b["step"] - a["step"], 1) or None
    write, fields, vtu_format, sel = frame_options(ck, False if args.no_frames else None, fields, args.vtu_format,
                                                   _frame_select(args.frame_stride, args.frame_slab))
    e = estimate(scene, v["t_end"], every, device=device, t_now=t_now, n_outputs=n_out, write_frames=write,
                 fields=fields, vtu_format=vtu_format, frame_stride=sel["stride"],
                 checkpoint_every=int(args.checkpoint_every), keep_checkpoints=args.keep_checkpoints, out=out,
                 calibrate=True, quiet=args.quiet, dt_hint=dt_hint)
    steps = e["steps_estimated"]
    wall = e.get("wall_estimated_s")
    print(f"{case.name} (dry run, nothing written):")
    print(f"  particles        {e['particles']}{'' if e['particles_exact'] else ' (estimated)'}")
    print(f"  steps            {'unknown' if steps is None else f'~{steps}'} (from the first steps' dt; an impact's "
          "dt shrinks, so more is likely)")
    print(f"  outputs          {n_out} every {every:.6g} s to t = {v['t_end']:.6g} s")
    print(f"  memory           device {_size(e['memory_device_bytes'])} ({_size(e['memory_device_free_bytes'])} free "
          f"on {device}), host {_size(e['memory_host_bytes'])} ({_size(e['memory_host_available_bytes'])} available)")
    print(f"  disk             up to {_size(e['disk_bytes'])} (frames {_size(e['disk_frames_bytes'])}, checkpoints "
          f"{_size(e['disk_checkpoint_bytes'])}; {_size(e['disk_free_bytes'])} free)")
    if wall is not None:
        c = e["calibration"]
        print(f"  wall time        ~{wall:.3g} s stepping and outputs, plus setup (calibrated: {c['steps']} steps of "
              f"{c['particles']} particles, {c['s_per_particle_step'] * 1e6:.3g} us per particle-step)")
    if not e["fits"]:
        print(f"error: the run would not fit: {e['why']}", file=sys.stderr)
        return 2
    return 0


def main(argv=None):
    ap = parser()
    # argparse exits with 2 on bad flags, printing usage + one error line; keep that behaviour.
    args = ap.parse_args(argv)
    from warpsph import cases
    try:
        if args.list:
            for n in cases.names():
                print(f"{n:20s} {cases.get(n).description}")
            return 0
        if not args.case:
            return _fail("no case given (use --list to see the cases)")
        case = cases.get(args.case)
        if args.params:
            effective = case.values()
            print(f"{'name':20s} {'default':>14s}  {'unit':10s} {'allowed':28s} description")
            for prm in case.all_params():
                d = effective.get(prm.name, prm.default)
                mark = "*" if d != prm.default else " "
                print(f"{prm.name:20s} {str(d):>13s}{mark}  {prm.unit:10s} {prm.allowed():28s} {prm.help}")
            if case.mode_defaults is not None:
                print("* default of the default mode; another mode (--set mode=...) has its own"
                      if any(p.name == "mode" for p in case.params) else "* default set from the case's other parameters")
            return 0
        by_name = {p.name: p for p in case.all_params()}
        values = case.parse_sets(args.sets)
        for flag, pname in ((args.t_end, "t_end"), (args.frames, "frames"), (args.precision, "precision")):
            if flag is not None:
                values[pname] = by_name[pname].parse(flag)
        if args.resolution is not None:
            values["resolution"] = by_name["resolution"].parse(args.resolution)
        try:
            every = int(args.checkpoint_every)
            assert every >= 0
        except (ValueError, AssertionError):
            return _fail(f"--checkpoint-every {args.checkpoint_every!r} is not an integer >= 0")
        lims = {}
        for flag, label, typ in ((args.max_wall, "--max-wall", float), (args.max_steps, "--max-steps", int)):
            if flag is not None:
                try:
                    lims[label] = typ(flag)
                    assert lims[label] > 0
                except (ValueError, AssertionError):
                    return _fail(f"{label} {flag!r} is not a positive {'number' if typ is float else 'integer'}")
        if args.output_every is not None:
            values["output_every"] = by_name["output_every"].parse(args.output_every)
            if args.frames is not None:
                return _fail("give --frames or --output-every, not both")
        fields = None
        if args.fields is not None:
            from warpsph.io import FIELD_UNITS
            fields = [f.strip() for f in args.fields.split(",") if f.strip()]
            bad = [f for f in fields if f not in FIELD_UNITS]
            if bad:
                return _fail(f"unknown frame field(s) {', '.join(bad)} (known: {', '.join(sorted(FIELD_UNITS))})")
        frame_select = _frame_select(args.frame_stride, args.frame_slab)
        from warpsph.solver import resolve_device
        device = resolve_device(args.device)
        if args.dry_run:
            return _dry_run(case, args, values, device, fields)
        result = case.run(out=args.out, device=device, quiet=args.quiet, checkpoint_every=every,
                          keep_checkpoints=args.keep_checkpoints, restart=args.restart,
                          write_frames=False if args.no_frames else None, overwrite=args.overwrite,
                          max_wall=lims.get("--max-wall"), max_steps=lims.get("--max-steps"), fields=fields,
                          vtu_format=args.vtu_format, frame_select=frame_select, command=_command(argv),
                          started=STARTED, handle_signals="cli",
                          **values)
    except InputError as e:
        return _fail(str(e))
    except GuardTrip as e:
        _warn(e)
        print(f"guard: {e}", file=sys.stderr)
        where = getattr(e, "checkpoint", None)
        if where:
            print(f"the last good state is in {where} (and the last frame of the .pvd)", file=sys.stderr)
        return 3
    except WriteError as e:
        print(f"error: {e}", file=sys.stderr)
        return 4
    except RunStopped as e:
        run_dir = os.path.dirname(os.path.dirname(e.checkpoint)) if e.checkpoint else None
        where = f"; checkpoint {e.checkpoint}, continue with --restart {run_dir}" if run_dir else ""
        print(f"\n{e.reason}{where}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print("\ninterrupted (nothing written)", file=sys.stderr)
        return 130
    except MemoryError:
        print("error: out of memory (see --dry-run for the run's estimated needs)", file=sys.stderr)
        return 2
    s = result.summary
    _warn(result)
    pe = s["momentum_error"]
    pe = f"{pe:.2e}" if isinstance(pe, float) else f"n/a ({s.get('momentum_note')})"
    print(f"{case.name}: {s['n_particles']} particles, {s['steps']} steps, t = {s['t_end']:.6g} s, "
          f"wall {s['wall_s']:.1f} s (stepping {s['stepping_s']:.1f} s), energy error {s['energy_error']:.2e}, "
          f"momentum error {pe}")
    if s["status"] == "stopped":
        print(f"ended early at t = {s['t_end']:.6g} s: {s.get('criterion')}")
    if s.get("metrics"):
        print(json.dumps(s["metrics"], indent=2, default=str))
    print(f"output: {os.path.abspath(result.out_dir)}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BrokenPipeError:          # e.g. piped into head
        sys.exit(0)
