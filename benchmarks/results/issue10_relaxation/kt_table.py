# The kt_impact (r, z) resolution study before/after 16.12 as a Markdown table, from the summaries in this folder and
# ../issue10_stress_rate_kt (before, 79ce2ab).  python kt_table.py
import json, os
HERE = os.path.dirname(os.path.abspath(__file__))
ROWS = [(8, "../issue10_stress_rate_kt/after_8_summary.json", "kt8_after_summary.json", "CPU"),
        (16, "kt16_before_summary.json", "kt16_after_summary.json", "CPU"),
        (32, "../issue10_stress_rate_kt/after_32_summary.json", "kt32_after_summary.json", "CPU"),
        (80, "gpu_h100/kt80_before_summary.json", "gpu_h100/kt80_rz_summary.json", "one H100")]
SAME = (16, 80)    # before and after in one session on one machine (8, 32: the before is another session's, wall not comparable)
print("| resolution (particles) | D_tc [km] | depth [km] | mass ratio | M(>1 km/s) [kg] | stratospheric [kg] | steps, t | energy error | wall [s] |")
print("|---|---|---|---|---|---|---|---|---|")
for res, b, a, dev in ROWS:
    sb, sa = (json.load(open(os.path.join(HERE, f))) for f in (b, a))
    mb, ma = sb["metrics"], sa["metrics"]
    f = lambda k, s=1.0, fmt="%.2f": f"{fmt % (mb[k] / s)} -> **{fmt % (ma[k] / s)}**"
    print(f"| {res} ({sa['n_particles']:,}, {dev}) | {f('transient_crater_diameter', 1e3)} | {f('transient_crater_depth', 1e3)} | "
          f"{f('mass_ratio', fmt='%.3f')} | {f('ejecta_mass_above_1kms', fmt='%.3g')} | {f('stratosphere_mass', fmt='%.3g')} | "
          f"{sb['steps']}, {sb['time']:.0f} s -> {sa['steps']}, {sa['time']:.0f} s | {sb['energy_error']:.2g} -> {sa['energy_error']:.2g} | "
          + (f"{sb['wall_s']:.0f} -> {sa['wall_s']:.0f} |" if res in SAME else f"{sa['wall_s']:.0f} |"))
