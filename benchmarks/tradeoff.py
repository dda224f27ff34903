"""Speed/accuracy trade study (issue 4 item 5): for each case, wall time vs error over resolution,
kernel, integrator, precision and CFL number; the Pareto front and a recommended default.

    python benchmarks/tradeoff.py --case iron_bar --quick          # a small grid, a few minutes
    python benchmarks/tradeoff.py --case elastic_collision         # the full grid
    python benchmarks/tradeoff.py --case all --quick --out DIR
    python benchmarks/tradeoff.py --case iron_bar --dry-run        # list the planned runs
    python benchmarks/tradeoff.py --report-only                    # rebuild plots/Markdown from the CSVs

Design (not the full factorial: kernel x integrator x precision x CFL x resolution would be 36 runs per
resolution).  Around a *baseline* -- the case's own defaults, read from the case (`python -m
warpsph.cases CASE --params`: its kernel at its default h/dx, its integrator, precision and CFL
number) -- the study runs

  1. the resolution ladder of the baseline (all resolutions of the mode);
  2. at every resolution of the ladder but the finest, one factor at a time: the other kernels, the
     other integrator, the other precision, the other CFL numbers of (0.15, 0.3, 0.5);
  3. at the same resolutions two combinations: "fast" (kdk + fp32 + CFL 0.5: the cheap choice of every
     factor at once, to see whether the savings add up) and "reference_settings" (the reference
     settings below);
  4. at the second-finest resolution the other integrator at the reference CFL (does the reference's
     integrator matter?);
  5. at the finest resolution the baseline, the "fast" combination and the converged *reference* run.

Reference settings: the baseline at CFL 0.15 (half the default CFL number).  The reference used for the
errors is the finest-resolution run with the reference settings present in the CSV, so a full study
that follows a quick one sharpens the errors of the quick rows too; the error columns are recomputed
whenever the CSV is written.

The runs go through the parameter sweep (`warpsph.sweep`, Dask): the study builds its member list and
hands it to the sweep, which runs each member as `python -m warpsph.cases CASE --set ...` in
--runs-dir/CASE/members/<hash>/ (resumable: a study killed at any point reruns only what had not
finished).  One member at a time by default (--workers 1), so that the wall times are comparable.

Resolutions (particles across the side / the bar diameter / the impactor radius):
  elastic_collision  quick 10 20 40      full 10 20 40 80
  iron_bar           quick 10 20 40      full 10 20 40 80
  kt_impact          quick 4 6 8         full 4 6 8 12      (a run at 8 takes ~20 s, at 12 ~1-2 min)
The gaussian kernel runs at its default h/dx = 1.0 (h_factor is left at each kernel's default).

Metrics and errors (relative, |value / reference - 1|; the STUDY table below):
  elastic_collision  metric contact_time; error_vs_reference = max over contact_time and
                     interface_velocity; error_vs_physical = max(|v_i / (V/2) - 1|,
                     |t_c / contact_time_expected_bar - 1|)
  iron_bar           metric length_ratio; error_vs_physical = distance to the rigid-plastic band
                     [0.77, 0.80] relative to the nearest edge (0 inside)
  kt_impact          metric transient_crater_diameter; error_vs_physical = |D / pi_scaling_diameter - 1|
error_vs_richardson (every case): vs the Richardson estimate from the three finest baseline resolutions
(the general three-grid form, which allows unequal refinement ratios); blank where the three values do
not converge monotonically.

Recommended default: the cheapest run (summary wall_s) whose error_vs_reference is <= 2 %, among the
resolutions from which on the baseline ladder stays within 2 % of the reference (a coarse run can land
within 2 % by chance where the metric does not converge monotonically; the naive pick is reported too).

Outputs in --out (default benchmarks/results): tradeoff_<case>.csv (one row per run, every scalar
metric of the case as a column; runs whose settings are already in the CSV are not planned again,
failed runs included; each row records the solver version, and a warning says when a study would mix
versions -- after a solver change start over with a fresh --out and --runs-dir), tradeoff_<case>.png
(error vs wall time, log-log, Pareto front highlighted) and tradeoff.md (all the cases with a CSV in
--out).  Member directories (summary.json, history.csv, frames) go to --runs-dir/CASE/members/.
Before the timed runs a tiny warm-up sweep (--runs-dir/CASE_warmup: each compiled configuration at the
case's smallest resolution to 1/1000 of its end time) fills Warp's kernel cache, so that no timed run
pays for compilation.  wall_s is the runner's time stepping loop (summary wall_s); total_s is the
member process' wall time (Python start-up, set-up such as kt_impact's lithostatic relaxation, the
metrics); cpu_s is the member process' CPU time and loadavg the 1-min load average before it (the
wall times are only comparable on an otherwise idle machine).
"""
import argparse
import csv
import datetime
import json
import math
import os
import platform
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOL = 0.02                       # the recommended default: within 2 % of the converged reference
KERNELS = ("cubic", "wendland", "gaussian")
INTEGRATORS = ("kdk", "rk4")
PRECISIONS = ("fp64", "fp32")
CFLS = (0.15, 0.3, 0.5)

# The study design per case: what it measures and against what.  How a case runs (kernel, integrator,
# precision, CFL number, default resolution, end time) is not repeated here: it comes from the case.
STUDY = {
    "elastic_collision": dict(
        metric="contact_time", also=("interface_velocity",),
        physical=(("contact_time", "contact_time_expected_bar"), ("interface_velocity", "interface_velocity_expected")),
        quick=(10, 20, 40), full=(10, 20, 40, 80)),
    "iron_bar": dict(
        metric="length_ratio", physical_band=(0.77, 0.80),
        quick=(10, 20, 40), full=(10, 20, 40, 80)),
    "kt_impact": dict(
        metric="transient_crater_diameter", physical=(("transient_crater_diameter", "pi_scaling_diameter"),),
        quick=(4, 6, 8), full=(4, 6, 8, 12)),
}

# trade studies of other scripts, appended to tradeoff.md (file in --out: the script that writes it)
OTHER_STUDIES = {"tradeoff_pierazzo2008.md": "benchmarks/pierazzo_resolution.py --variants"}

SETTINGS = ("resolution", "kernel", "integrator", "precision", "cfl")
BASE_COLUMNS = ("case", "design", "resolution", "kernel", "h_factor", "integrator", "precision", "cfl", "status",
                "n_particles", "steps", "wall_s", "total_s", "cpu_s", "loadavg", "metric_name", "metric",
                "error_vs_reference", "error_vs_physical", "error_vs_richardson", "energy_error")
_CONFIG = {}


def config(case_name):
    """The study's configuration of a case: its STUDY entry plus, from the case's own defaults, the
    baseline settings, the reference settings (the baseline at CFL 0.15), the default resolution and
    the warm-up member."""
    if case_name not in _CONFIG:
        from warpsph import cases
        case = cases.get(case_name)
        v = case.values()
        base = dict(kernel=v["kernel"], integrator=v["integrator"], precision=v["precision"], cfl=float(v["cfl"]))
        other = [i for i in INTEGRATORS if i != base["integrator"]][0]
        res_lo = next(p.lo for p in case.all_params() if p.name == "resolution")
        _CONFIG[case_name] = dict(
            STUDY[case_name], baseline=base, reference=dict(base, cfl=min(CFLS)),
            checks=[("reference_integrator_check", -2, dict(integrator=other, cfl=min(CFLS)))],
            default_resolution=int(v["resolution"]),
            warmup=dict(resolution=int(max(res_lo, 2)), t_end=float(v["t_end"]) * 1e-3, frames=1))
    return _CONFIG[case_name]


# ---- the grid ------------------------------------------------------------------------------------
def plan(case, mode):
    """[(design label, settings dict)] in run order (cheap first), without duplicates."""
    cfg = config(case)
    ladder = cfg[mode]
    base, ref = cfg["baseline"], cfg["reference"]
    runs, seen = [], set()

    def add(label, res, **over):
        s = dict(base, resolution=res)
        s.update(over)
        k = key(s)
        if k not in seen:
            seen.add(k)
            runs.append((label, s))

    for res in ladder[:-1]:
        add("baseline", res)
        for kern in KERNELS:
            add("kernel", res, kernel=kern)
        for integ in INTEGRATORS:
            add("integrator", res, integrator=integ)
        for prec in PRECISIONS:
            add("precision", res, precision=prec)
        for cfl in CFLS:
            add("cfl", res, cfl=cfl)
        add("fast", res, integrator="kdk", precision="fp32", cfl=max(CFLS))
        add("reference_settings", res, **ref)
    for lab, where, over in cfg["checks"]:
        add(lab, ladder[where] if len(ladder) >= -where else ladder[-1], **over)
    add("baseline", ladder[-1])
    add("fast", ladder[-1], integrator="kdk", precision="fp32", cfl=max(CFLS))
    add("reference", ladder[-1], **ref)
    return runs


def key(s):
    return (int(s["resolution"]), str(s["kernel"]), str(s["integrator"]), str(s["precision"]),
            round(float(s["cfl"]), 6))


# ---- running: through the sweep ------------------------------------------------------------------
def members_of(case_name, settings):
    """The sweep members of a list of settings dicts (one each, same order)."""
    from warpsph.sweep import plan as sweep_plan
    return [sweep_plan(case_name, members_csv=[{k: s[k] for k in SETTINGS}])[0] for s in settings]


def warm_up(case_name, todo, runs_dir, device, quiet):
    """A tiny member of each compiled configuration (kernel, integrator, precision) in the plan."""
    from warpsph.sweep import run_sweep
    w = config(case_name)["warmup"]
    specs, seen = [], set()
    for _, s in todo:
        spec = (s["kernel"], s["integrator"], s["precision"])
        if spec not in seen:
            seen.add(spec)
            specs.append(dict(zip(("kernel", "integrator", "precision"), spec), **w))
    if specs:
        from warpsph.sweep import plan as sweep_plan
        ms = sweep_plan(case_name, members_csv=specs)
        wdir = os.path.join(runs_dir, f"{case_name}_warmup")
        shutil.rmtree(wdir, ignore_errors=True)          # always run: the point is Warp's kernel cache
        run_sweep(case_name, ms, wdir, workers=1, device=device, quiet=quiet,
                  log=(lambda s: None) if quiet else None)


def row_of(case_name, label, s, rec):
    """A CSV row from a sweep record (member.json) and the member's summary.json."""
    cfg = config(case_name)
    summ = {}
    p = os.path.join(rec.get("_dir", ""), "summary.json")
    if os.path.isfile(p):
        with open(p) as f:
            summ = json.load(f)
    m = rec.get("metrics") or {}
    val = m.get(cfg["metric"])
    st = rec["status"]
    if st == "ok":
        status = rec.get("run_status") or "completed"
        if val is None or not isinstance(val, (int, float)) or not math.isfinite(val):
            status = f"no metric ({status})"
    elif st == "guard":
        status = rec.get("message") or "guard"
        status = status if status.startswith("guard") else f"guard: {status}"
    else:
        status = f"{st}: {rec.get('message', '')}"
    h, dx = summ.get("h"), summ.get("dx")
    row = dict(case=case_name, design=label, resolution=s["resolution"], kernel=s["kernel"],
               integrator=s["integrator"], precision=s["precision"], cfl=s["cfl"], metric_name=cfg["metric"],
               status=status.replace("\n", " ")[:200], n_particles=rec.get("n_particles"), steps=rec.get("steps"),
               wall_s=rec.get("run_wall_s"), total_s=rec.get("wall_s"), cpu_s=rec.get("cpu_s"),
               loadavg=rec.get("loadavg"), energy_error=rec.get("energy_error"),
               h_factor=round(h / dx, 4) if h and dx else None, metric=val, timestamp=rec.get("finished"))
    for k, x in m.items():
        if k not in row and isinstance(x, (int, float, bool)):
            row[k] = x
    return row


def run_plan(case_name, todo, runs_dir, device, workers, quiet, version):
    """Run the planned settings through the sweep; returns their rows (finished ones only)."""
    from warpsph.sweep import run_sweep
    members = members_of(case_name, [s for _, s in todo])
    out = os.path.join(runs_dir, case_name)
    records, _ = run_sweep(case_name, members, out, workers=workers, device=device, quiet=quiet,
                           meta_extra=dict(solver=version, study="benchmarks/tradeoff.py"))
    rows = []
    for m, (lab, s) in zip(members, todo):
        rec = records.get(m.hash)
        if rec is None or rec["status"] == "pending":
            continue
        rec = dict(rec, _dir=os.path.join(out, "members", m.hash))
        row = row_of(case_name, lab, s, rec)
        row["solver"] = version
        rows.append(row)
        if not quiet:
            v = row["metric"]
            v = f"{v:.6g}" if isinstance(v, float) else v
            print(f"  {case_name} {lab:26s} {label(row):36s} N={row['n_particles']} steps={row['steps']} "
                  f"wall={_fmt(row['wall_s'])} s  {config(case_name)['metric']}={v}  [{row['status']}]", flush=True)
    return rows


def _fmt(x, f=".2f"):
    return format(x, f) if isinstance(x, (int, float)) and x is not None else str(x)


# ---- errors --------------------------------------------------------------------------------------
def _num(x):
    try:
        v = float(x)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def ok(r):
    return not str(r.get("status", "")).startswith(("guard", "no metric")) and _num(r.get("metric")) is not None


def rel(a, b):
    a, b = _num(a), _num(b)
    if a is None or b is None or b == 0:
        return None
    return abs(a / b - 1.0)


def richardson3(hs, fs):
    """Three-grid Richardson extrapolation f(h) = f0 + C h^p for arbitrary h1 > h2 > h3:
    (order p, f0), or (None, None) where the values do not converge monotonically."""
    (h1, h2, h3), (f1, f2, f3) = hs, fs
    d1, d2 = f1 - f2, f2 - f3
    if d2 == 0 or d1 / d2 <= 0:
        return None, None
    target = d1 / d2

    def g(p):
        return (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p)

    lo, hi = 0.05, 12.0
    if not (g(lo) - target) * (g(hi) - target) < 0:
        return None, None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (g(lo) - target) * (g(mid) - target) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    C = d2 / (h2 ** p - h3 ** p)
    return p, f3 - C * h3 ** p


def is_settings(r, s):
    return (r["kernel"] == s["kernel"] and r["integrator"] == s["integrator"] and r["precision"] == s["precision"]
            and abs(float(r["cfl"]) - s["cfl"]) < 1e-9)


def analyse(case_name, rows):
    """Fill the error columns of `rows` in place; returns the study's reference information."""
    cfg = config(case_name)
    good = [r for r in rows if ok(r)]
    refs = sorted([r for r in good if is_settings(r, cfg["reference"])], key=lambda r: int(r["resolution"]))
    ref = refs[-1] if refs else None
    base = sorted([r for r in good if is_settings(r, cfg["baseline"])], key=lambda r: int(r["resolution"]))
    p = f0 = None
    if len(base) >= 3:
        b3 = base[-3:]
        p, f0 = richardson3([1.0 / int(r["resolution"]) for r in b3], [_num(r["metric"]) for r in b3])
    info = dict(reference=ref, richardson_order=p, richardson_value=f0,
                richardson_from=[int(r["resolution"]) for r in base[-3:]] if len(base) >= 3 else [])
    for r in rows:
        for c in ("error_vs_reference", "error_vs_physical", "error_vs_richardson"):
            r[c] = None
        if not ok(r):
            continue
        m = _num(r["metric"])
        if ref is not None:                     # the key metric and the study's other metrics
            er = [rel(_val(r, k, cfg), _val(ref, k, cfg)) for k in (cfg["metric"],) + tuple(cfg.get("also", ()))]
            r["error_vs_reference"] = max(er) if None not in er else None
        if f0 is not None:
            r["error_vs_richardson"] = rel(m, f0)
        if "physical_band" in cfg:
            lo, hi = cfg["physical_band"]
            r["error_vs_physical"] = (lo - m) / lo if m < lo else ((m - hi) / hi if m > hi else 0.0)
        elif cfg.get("physical"):
            ep = [rel(_val(r, a, cfg), _val(r, b, cfg)) for a, b in cfg["physical"]]
            r["error_vs_physical"] = max(ep) if None not in ep else None
    return info


def _val(r, k, cfg):
    """A metric of a row (the key metric is in the `metric` column)."""
    return r.get("metric") if k == cfg["metric"] else r.get(k)


def pareto(rows, err="error_vs_reference"):
    """Runs not dominated in (wall_s, err), cheapest first."""
    pts = sorted([r for r in rows if ok(r) and _num(r.get(err)) is not None and _num(r.get("wall_s")) is not None],
                 key=lambda r: (float(r["wall_s"]), float(r[err])))
    front, best = [], math.inf
    for r in pts:
        if float(r[err]) < best:
            front.append(r)
            best = float(r[err])
    return front


def converged_resolution(case_name, rows):
    """The smallest resolution R* from which on every baseline run is within TOL of the reference."""
    cfg = config(case_name)
    base = sorted([r for r in rows if is_settings(r, cfg["baseline"])], key=lambda r: -int(r["resolution"]))
    rstar = None
    for r in base:
        e = _num(r.get("error_vs_reference")) if ok(r) else None
        if e is None or e > TOL:
            break
        rstar = int(r["resolution"])
    return rstar


def recommend(rows, min_resolution=None):
    """The cheapest run within TOL of the reference (at resolution >= min_resolution)."""
    cand = [r for r in rows if ok(r) and _num(r.get("error_vs_reference")) is not None
            and float(r["error_vs_reference"]) <= TOL and _num(r.get("wall_s")) is not None
            and (min_resolution is None or int(r["resolution"]) >= min_resolution)]
    return min(cand, key=lambda r: float(r["wall_s"])) if cand else None


def recommendation(case_name, rows):
    """(recommended, naive, R*): naive is the cheapest run within TOL of the reference; the
    recommendation applies the same rule only at resolutions >= R*, where the baseline ladder has
    converged to within TOL (a coarse run can land within TOL by chance when the metric does not
    converge monotonically)."""
    naive = recommend(rows)
    rstar = converged_resolution(case_name, rows)
    robust = recommend(rows, rstar) if rstar is not None else naive
    return robust, naive, rstar


# ---- files ---------------------------------------------------------------------------------------
def columns(case_name, rows=()):
    """The fixed columns, then every other scalar metric found in the rows, then solver and timestamp."""
    fixed = list(BASE_COLUMNS)
    extra = []
    for r in rows:
        for k in r:
            if k not in fixed and k not in extra and k not in ("solver", "timestamp") and not k.startswith("_"):
                extra.append(k)
    return fixed + extra + ["solver", "timestamp"]


def read_csv(path):
    if not os.path.isfile(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write_csv(path, case_name, rows):
    from warpsph.io import atomic_path
    cols = columns(case_name, rows)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
            w.writeheader()
            for r in rows:
                w.writerow({c: _cell(r.get(c)) for c in cols})


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return v


def label(r):
    return f"r{r['resolution']} {r['kernel']} {r['integrator']} {r['precision']} cfl {float(r['cfl']):g}"


def plot(case_name, rows, info, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    markers = dict(cubic="o", wendland="s", gaussian="^")
    colours = dict(kdk="tab:blue", rk4="tab:orange")
    panels = [("error_vs_reference", "error vs converged reference"),
              ("error_vs_physical", "error vs physical reference")]
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    good = [r for r in rows if ok(r) and _num(r.get("wall_s"))]
    for ax, (err, title) in zip(axes, panels):
        vals = [float(r[err]) for r in good if _num(r.get(err))]
        pos = [v for v in vals if v > 0]
        floor = (min(pos) / 3 if pos else 1e-6)
        for r in good:
            e = _num(r.get(err))
            if e is None:
                continue
            y = max(e, floor)
            c = colours[r["integrator"]]
            ax.scatter(float(r["wall_s"]), y, marker=markers[r["kernel"]], s=46,
                       facecolors=c if r["precision"] == "fp64" else "none", edgecolors=c, linewidths=1.3, zorder=3)
            ax.annotate(f"{r['resolution']}/{float(r['cfl']):g}", (float(r["wall_s"]), y), fontsize=6,
                        xytext=(3, 3), textcoords="offset points", color="0.3")
        front = pareto(rows, err)
        if front:
            xs = [float(r["wall_s"]) for r in front]
            ys = [max(float(r[err]), floor) for r in front]
            ax.step(xs, ys, where="post", color="tab:red", lw=1.2, zorder=2)
            ax.scatter(xs, ys, s=150, facecolors="none", edgecolors="tab:red", linewidths=1.5, zorder=4)
        rec = recommendation(case_name, rows)[0]
        if rec is not None and _num(rec.get(err)) is not None:
            ax.scatter(float(rec["wall_s"]), max(float(rec[err]), floor), marker="D", s=260, facecolors="none",
                       edgecolors="tab:green", linewidths=1.8, zorder=4)
        ref = info.get("reference")
        if ref is not None and err == "error_vs_reference":
            ax.scatter(float(ref["wall_s"]), floor, marker="*", s=220, color="k", zorder=5)
            ax.annotate("reference (error 0)", (float(ref["wall_s"]), floor), fontsize=7, xytext=(-10, 8),
                        textcoords="offset points", ha="right")
        if err == "error_vs_reference":
            ax.axhline(TOL, color="0.5", ls="--", lw=0.8)
            ax.annotate("2 %", (ax.get_xlim()[0], TOL), fontsize=7, color="0.4")
        if err == "error_vs_physical" and len(pos) < len(vals):
            ax.annotate("error 0 (e.g. inside a physical band): plotted at the floor", (0.02, 0.02),
                        xycoords="axes fraction", fontsize=7, color="0.4")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s] (summary wall_s)")
        cfg = config(case_name)
        what = (cfg["metric"],) + tuple(cfg.get("also", ()))
        ax.set_ylabel("relative error of " + what[0] if len(what) == 1 else
                      f"relative error (max of {', '.join(what)})")
        ax.set_title(f"{case_name}: {title}", fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
    handles = [Line2D([], [], marker=markers[k], ls="", color="0.3", label=k) for k in KERNELS]
    handles += [Line2D([], [], marker="o", ls="", color=colours[k], label=k) for k in INTEGRATORS]
    handles += [Line2D([], [], marker="o", ls="", color="0.3", label="fp64 (filled)"),
                Line2D([], [], marker="o", ls="", color="0.3", markerfacecolor="none", label="fp32 (hollow)"),
                Line2D([], [], color="tab:red", marker="o", markerfacecolor="none", label="Pareto front"),
                Line2D([], [], color="tab:green", marker="D", ls="", markerfacecolor="none", label="recommended")]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.text(0.5, 0.075, "labels: resolution/CFL", ha="center", fontsize=7, color="0.4")
    fig.tight_layout(rect=(0, 0.09, 1, 1))
    fig.savefig(path, dpi=130)
    plt.close(fig)


def machine():
    try:
        model = next((ln.split(":", 1)[1].strip() for ln in subprocess.run(["lscpu"], capture_output=True, text=True)
                      .stdout.splitlines() if ln.startswith("Model name")), platform.processor())
    except OSError:
        model = platform.processor()
    return dict(nproc=os.cpu_count(), model=model, python=platform.python_version(), system=platform.platform())


def solver_version():
    if os.environ.get("WARPSPH_COMMIT"):
        return os.environ["WARPSPH_COMMIT"]
    try:
        rev = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        return (rev + (" (+ uncommitted changes)" if dirty else "")) if rev else "unknown"
    except OSError:
        return "unknown"


def _e(x):
    v = _num(x)
    return "" if v is None else f"{100 * v:.2f} %"


def _g(x, f=".5g"):
    v = _num(x)
    return "" if v is None else format(v, f)


def md_case(case_name, rows, info):
    cfg = config(case_name)
    out = [f"## {case_name}", ""]
    ref = info["reference"]
    good = [r for r in rows if ok(r)]
    versions = sorted({r.get("solver") or "unknown" for r in rows})
    out.append(f"Solver version of the runs: {'; '.join(versions)}.")
    out.append("")
    out.append(f"Key metric: `{cfg['metric']}`.  Runs: {len(rows)} ({len(rows) - len(good)} failed or without "
               f"the metric).  Baseline: {fmt_settings(cfg['baseline'])}; reference settings: "
               f"{fmt_settings(cfg['reference'])}.")
    out.append("")
    if ref is not None:
        out.append(f"Converged reference: {label(ref)} (N = {ref['n_particles']}, {ref['steps']} steps, "
                   f"{_g(ref['wall_s'], '.1f')} s): {cfg['metric']} = {_g(ref['metric'], '.6g')}"
                   + "".join(f", {k} = {_g(ref.get(k), '.6g')}" for k in cfg.get("also", ())) + ".")
    ladder = sorted([r for r in good if is_settings(r, cfg["baseline"])], key=lambda r: int(r["resolution"]))
    if ladder:
        out.append("Baseline resolution ladder: " + ", ".join(
            f"{r['resolution']}: {_g(r['metric'], '.5g')} ({_g(r['wall_s'], '.1f')} s)" for r in ladder) + ".")
    if info["richardson_value"] is not None:
        out.append(f"Richardson estimate from the baseline at resolutions {info['richardson_from']}: "
                   f"{_g(info['richardson_value'], '.6g')} (observed order {info['richardson_order']:.2f}).")
    elif info["richardson_from"]:
        out.append(f"Richardson extrapolation of the baseline at resolutions {info['richardson_from']}: not "
                   "applicable (the values do not converge monotonically).")
    if good:
        r0 = good[0]
        if "physical_band" in cfg:
            lo, hi = cfg["physical_band"]
            out.append(f"Physical reference: the band {cfg['metric']} in [{lo}, {hi}] (error_vs_physical: the "
                       "distance to the nearest edge, 0 inside).")
        elif cfg.get("physical"):
            out.append("Physical reference (error_vs_physical): " + ", ".join(
                f"{a} vs {b} = {_g(r0.get(b), '.5g')}" for a, b in cfg["physical"]) + ".")
    out.append("")
    rec, naive, rstar = recommendation(case_name, rows)
    front = pareto(rows)
    cols = ["resolution", "kernel", "integrator", "precision", "CFL", "N", "steps", "wall_s", cfg["metric"],
            "err vs ref", "err vs physical", "err vs Richardson", "energy err"]
    out.append("Pareto-optimal runs (wall time vs error against the converged reference), cheapest first; "
               "**bold**: the recommended default (listed even where it is not on the front).")
    out.append("")
    out.append("| " + " | ".join(cols) + " |")
    out.append("|" + "---|" * len(cols))
    shown = front + ([rec] if rec is not None and all(rec is not r for r in front) else [])
    for r in sorted(shown, key=lambda r: float(r["wall_s"])):
        cells = [r["resolution"], r["kernel"], r["integrator"], r["precision"], f"{float(r['cfl']):g}",
                 r["n_particles"], r["steps"], _g(r["wall_s"], ".2f"), _g(r["metric"], ".6g"),
                 _e(r["error_vs_reference"]), _e(r["error_vs_physical"]), _e(r["error_vs_richardson"]),
                 _g(r["energy_error"], ".1e")]
        cells = [str(c) for c in cells]
        if rec is r:
            cells = [f"**{c}**" if c else c for c in cells]
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    if rec is not None:
        out.append(f"**Recommended default: {label(rec)}** -- the cheapest run within {100 * TOL:g} % of the "
                   f"converged reference" + (f" at a resolution >= {rstar}, from which on the baseline ladder stays "
                                             f"within {100 * TOL:g} %" if rstar is not None else "")
                   + f": error {_e(rec['error_vs_reference'])} vs reference, "
                   f"{_e(rec['error_vs_physical'])} vs physical, wall {_g(rec['wall_s'], '.2f')} s "
                   f"(reference {_g(ref['wall_s'], '.1f')} s).")
        if naive is not None and naive is not rec:
            out.append(f"(The cheapest run within {100 * TOL:g} % at any resolution is {label(naive)}, "
                       f"{_e(naive['error_vs_reference'])} off, {_g(naive['wall_s'], '.2f')} s; not recommended: the "
                       "baseline at a finer resolution is further off, so its agreement is a coincidence.)")
        if rstar is not None and ref is not None and rstar == int(ref["resolution"]):
            out.append(f"Caution: only the finest resolution ({rstar}) is within {100 * TOL:g} % -- the reference "
                       "itself may not be converged; a finer reference would sharpen this.")
    else:
        out.append(f"No run is within {100 * TOL:g} % of the converged reference.")
    dflt = [r for r in good if is_settings(r, cfg["baseline"]) and int(r["resolution"]) == cfg["default_resolution"]]
    if dflt:
        d = dflt[0]
        out.append(f"For comparison, the case's current default ({label(d)}): error {_e(d['error_vs_reference'])} "
                   f"vs reference, {_e(d['error_vs_physical'])} vs physical, wall {_g(d['wall_s'], '.2f')} s.")
    out += md_effects(case_name, rows)
    bad = [r for r in rows if not ok(r)]
    if bad:
        out.append("")
        out.append("Failed runs / runs without the metric:")
        out.append("")
        for r in bad:
            out.append(f"- {label(r)}: {r['status']}")
    out.append("")
    out.append(f"All runs: `tradeoff_{case_name}.csv`; plot: `tradeoff_{case_name}.png`.")
    out.append("")
    out.append(f"![{case_name}](tradeoff_{case_name}.png)")
    out.append("")
    return out


def md_effects(case_name, rows):
    """One factor at a time: each setting vs the baseline at the finest resolution with variants."""
    cfg = config(case_name)
    good = [r for r in rows if ok(r)]
    varied = [r for r in good if not is_settings(r, cfg["baseline"])]
    res_with = sorted({int(r["resolution"]) for r in varied
                       if any(int(b["resolution"]) == int(r["resolution"]) for b in good if is_settings(b, cfg["baseline"]))})
    if not res_with:
        return []
    out = ["", "One factor at a time: each run vs the baseline at the same resolution (metric change and wall-time "
           "ratio; steps taken / steps of the baseline).", "",
           "| resolution | setting | " + cfg["metric"] + " change | wall ratio | steps ratio | energy err |",
           "|---|---|---|---|---|---|"]
    for res in res_with:
        b = next(r for r in good if is_settings(r, cfg["baseline"]) and int(r["resolution"]) == res)
        out.append(f"| {res} | baseline ({fmt_settings(cfg['baseline'])}): {_g(b['metric'], '.6g')}, "
                   f"{_g(b['wall_s'], '.2f')} s | | 1 | 1 | {_g(b['energy_error'], '.1e')} |")
        for r in good:
            if int(r["resolution"]) != res or r is b:
                continue
            diff = [k for k in ("kernel", "integrator", "precision") if r[k] != b[k]]
            if abs(float(r["cfl"]) - float(b["cfl"])) > 1e-9:
                diff.append("cfl")
            what = ", ".join(f"{k} {float(r[k]):g}" if k == "cfl" else f"{r[k]}" for k in diff)
            dm = _num(r["metric"]) / _num(b["metric"]) - 1
            out.append(f"| {res} | {what} | {100 * dm:+.3f} % | {float(r['wall_s']) / float(b['wall_s']):.2f} | "
                       f"{int(float(r['steps'])) / int(float(b['steps'])):.2f} | {_g(r['energy_error'], '.1e')} |")
    return out


def fmt_settings(s):
    return f"{s['kernel']}, {s['integrator']}, {s['precision']}, CFL {s['cfl']:g}"


def write_md(out_dir):
    mach = machine()
    lines = ["# Speed/accuracy trade study", "",
             f"Generated by `benchmarks/tradeoff.py` ({datetime.datetime.now().strftime('%Y-%m-%d %H:%M')}).  "
             f"Machine: `nproc` = {mach['nproc']}, `lscpu` model name: {mach['model']}; device cpu; "
             f"Python {mach['python']}.", "",
             "Design, metrics and error definitions: the docstring of `benchmarks/tradeoff.py`.  Errors are "
             "relative.  The recommended default is the cheapest run (summary wall_s) whose key metric "
             "(" + "; ".join(f"{n}: {', '.join((c['metric'],) + tuple(c['also']))}" for n, c in STUDY.items()
                           if c.get("also")) + f") is within {100 * TOL:g} % of the converged "
             "reference, among the resolutions from which on the baseline ladder stays within "
             f"{100 * TOL:g} % (so that a coarse run that lands near the reference by chance is not picked).  "
             "The rule looks at the key metric only: check the energy error column too.  Wall times were measured on a shared 2-core machine, one run at a time; "
             "differences below ~10-20 % are within the noise (see the cpu_s and loadavg columns).", ""]
    for case_name in STUDY:
        path = os.path.join(out_dir, f"tradeoff_{case_name}.csv")
        rows = read_csv(path)
        if not rows:
            continue
        info = analyse(case_name, rows)
        lines += md_case(case_name, rows, info)
    for name in OTHER_STUDIES:          # written by their own scripts; carried into tradeoff.md as they are
        path = os.path.join(out_dir, name)
        if os.path.isfile(path):
            with open(path) as f:
                lines += ["", f.read().rstrip("\n"), ""]
    from warpsph.io import write_text
    write_text(os.path.join(out_dir, "tradeoff.md"), "\n".join(lines))


def finish(case_name, rows, out_dir):
    info = analyse(case_name, rows)
    write_csv(os.path.join(out_dir, f"tradeoff_{case_name}.csv"), case_name, rows)
    if any(ok(r) for r in rows):
        plot(case_name, rows, info, os.path.join(out_dir, f"tradeoff_{case_name}.png"))
    write_md(out_dir)


def study(case_name, mode, out_dir, runs_dir, device, dry_run, quiet, max_runs=None, workers=1):
    path = os.path.join(out_dir, f"tradeoff_{case_name}.csv")
    rows = read_csv(path)
    done = {key(r) for r in rows}
    todo = [(lab, s) for lab, s in plan(case_name, mode) if key(s) not in done]
    print(f"{case_name}: {len(todo)} runs to do ({len(done)} already in {path})", flush=True)
    version = solver_version()
    other = sorted({r.get("solver") or "unknown" for r in rows} - {version})
    if other and todo:
        print(f"warning: {path} holds runs of solver version(s) {', '.join(other)}; this is {version}.  The "
              "study would mix versions (timings in particular); use a fresh --out to start over.", flush=True)
    if dry_run:
        for (lab, s), m in zip(todo, members_of(case_name, [s for _, s in todo])):
            print(f"  {lab:26s} {m.hash}  " + " ".join(m.args))
        return
    if max_runs is not None:
        todo = todo[:max_runs]
    if not todo:
        finish(case_name, rows, out_dir)
        return
    warm_up(case_name, todo, runs_dir, device, quiet)
    new = run_plan(case_name, todo, runs_dir, device, workers, quiet, version)
    keys = {key(r) for r in new}
    rows = [r for r in rows if key(r) not in keys] + new
    finish(case_name, rows, out_dir)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", action="append", default=None,
                    help="elastic_collision, iron_bar, kt_impact or all (repeatable; default all)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", help="the small grid (a few minutes per case)")
    g.add_argument("--full", action="store_true", help="the full grid (the default)")
    ap.add_argument("--out", default=os.path.join(ROOT, "benchmarks", "results"), help="results directory")
    ap.add_argument("--runs-dir", default=os.path.join("runs", "tradeoff"),
                    help="sweep directories (one per case: members/<hash>/ with summary.json, history.csv)")
    ap.add_argument("--device", default="cpu", help="cpu (default), cuda or cuda:K")
    ap.add_argument("--workers", type=int, default=1,
                    help="members run at once (default 1: comparable wall times; more only for the metrics)")
    ap.add_argument("--dry-run", action="store_true", help="list the runs still to do and exit")
    ap.add_argument("--report-only", action="store_true", help="only rebuild the CSV errors, plots and Markdown")
    ap.add_argument("--max-runs", type=int, default=None, help="stop after this many new runs per case")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    names = a.case or ["all"]
    if "all" in names:
        names = list(STUDY)
    for n in names:
        if n not in STUDY:
            ap.error(f"unknown case {n!r} (known: {', '.join(STUDY)}, all)")
    if a.workers < 1:
        ap.error("--workers must be at least 1")
    os.makedirs(a.out, exist_ok=True)
    mode = "quick" if a.quick else "full"
    from warpsph.errors import InputError
    try:
        for n in names:
            if a.report_only:
                rows = read_csv(os.path.join(a.out, f"tradeoff_{n}.csv"))
                if rows:
                    finish(n, rows, a.out)
                continue
            study(n, mode, a.out, a.runs_dir, a.device, a.dry_run, a.quiet, a.max_runs, a.workers)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: the finished runs are kept in --runs-dir; run the same command again to resume",
              file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
