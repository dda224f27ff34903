#!/usr/bin/env bash
# All GPU work of a change in as few device calls as possible (../shared/device/README.md):
#   call 1 (carry .wA):                          mkdir -p /tmp/wcache && cp .wA/* /tmp/wcache/
#   call 2 (carry .wB .wC benchmarks/out/before): bash benchmarks/gpu_session.sh final
#   later calls (no carry, machine still warm):   bash benchmarks/gpu_session.sh largest | kt80 | oblique
# benchmarks/out/before: the tree to compare against (git archive COMMIT | tar -x -C benchmarks/out/before).
# final:   the CUDA suite; the profile with memory (guard backup on the host) of plane fp32 1e5-1e7 and 3D fp32
#          1e6 and 8e6 in the three orders (benchmarks/profile_step.py); before/after throughput against the
#          tree in benchmarks/out/before (benchmarks/gpu_compare.py);
# largest: the largest 3D fp32 scene for 100 steps (benchmarks/largest_scene.py);
# kt80:    kt_impact --resolution 80 (fp64) without and with reordering, then the profile of the final
#          checkpoint (the post-impact order) as run, shuffled and reordered;
# cudatest [K]: the CUDA suite but tests/test_gpu_validation.py (with K: only the tests that pytest -k K selects);
# validation [K]: tests/test_gpu_validation.py, the issues' checks at their GPU resolutions (400 s on an H200, 2026-12-24);
# pierazzo: the Pierazzo et al. 2008 resolution study 10 / 20 / 40 at 5 and 20 km/s (benchmarks/pierazzo_resolution.py);
# pvariants: the Pierazzo trade study (benchmarks/pierazzo_resolution.py --variants) at 10 / 20 / 40;
# nakamura [RES...]: the Nakamura & Fujiwara 1991 shot in 3D at resolutions 32 48 (the fragment slope);
# mini:    the CUDA suite and the plane fp32 profile (for a short budget);
# oblique: the oblique 3D impact at 16 particles per impactor radius (issue 16; benchmarks/kt_oblique_runs.py).
# unconfined ANGLE [restart]: the oblique impact at resolution 12 in the unconfined 6 L x 6 L block (issue 16;
#          docs/axisymmetric.md section 11), one angle per call, stopped cleanly at 480 s of wall time and
#          continued by the next call with `restart`; device memory sampled by nvidia-smi every 2 s.  On an H100
#          the 90 deg run needs ~100 s of setup and ~175 s of stepping (6.0 M particles, 1189 steps, 11.1 GB).
# collins [restart]: the Collins et al. 2020 preset (kt_impact --set preset=collins2020) at resolution 8, as unconfined.
# collins_blocks [RES]: the preset at resolution RES (6) in its own 200 x 100 x 80 km block and unconfined (half-width and
#          depth 170 km, 1.9 pi-scaling diameters), each stopped at 260 s of wall time.
# rz [kt]: the CUDA suite, [kt_impact (r, z) at 80,] the (r, z) bar at 80 / 160 / 320 across (benchmarks/bar_study.py).
# issue10: the CUDA suite and the (r, z) throughput before/after (benchmarks/out/before: 79ce2ab); kt80rz: kt_impact (r, z) at 80;
# collins_map: the Collins preset unconfined at resolution 6, its deposit-map inputs back;
# volume: the CUDA suite, the throughput before/after, kt_impact (r, z) at 80 with the volume weights, +- the axis factor;
# consistent: the opt-in pair_energy=consistent on a card (its CUDA-suite test and kt_impact (r, z) at 80);
# limiter16: issue 16's angle runs at 16 (90 / 60 / 45 deg) and the (r, z) run, all with av_limiter=van_leer;
# limiterbar: the 3D bar with av_limiter=van_leer at 40 and 80 across, and with the default viscosity at 80;
# weakbar: the bar at av_alpha 0.25, av_beta 0.5: 3D at 80 across, (r, z) at 160 across (and at the default viscosity);
# plateau [EVERY]: issue 16's angle runs at 16 (90 / 60 / 45 deg) with the crater's volume-plateau range, at the case's
#          3 s outputs or every EVERY s (docs/axisymmetric.md section 17); histories and summaries back.
# Everything lands under $OUT; the last lines printed are the tables.  (The calls of 2026-12-15 and their
# results: benchmarks/results/gpu_issue14_h100.md.)
set -uo pipefail
stage=${1:-final}
if [ ! -d /tmp/site/warp ]; then
  bash .wB/install-warp.sh >/dev/null || exit 1
  if ls .wC/*.whl >/dev/null 2>&1; then   # pytest for the CUDA suite where the image lacks it
    python3 -m pip install -q --no-index --no-deps --target /tmp/site .wC/*.whl || exit 1
  fi
fi
export PYTHONPATH=/tmp/site:$PWD
nvidia-smi --query-gpu=name,memory.total --format=csv,noheader | tee "$OUT/gpu.txt"

profile() {   # profile_step.py with a label: profile LABEL TIMEOUT ARGS...
  local label=$1 limit=$2; shift 2
  timeout "$limit" python3 benchmarks/profile_step.py --device cuda:0 "$@" --out "$OUT/profile_$label" \
    > "$OUT/profile_$label.log" 2>&1
  grep -A12 "^| geometry | precision | N | order | ms/step" "$OUT/profile_$label.log" | head -14
  grep -A12 "^| geometry | precision | N | order | state arrays" "$OUT/profile_$label.log" | head -14
}

cuda_suite() {   # the CUDA suite without tests/test_gpu_validation.py, optionally only what -k $1 selects (386 s on a fresh H200, 2026-12-25 afternoon)
  timeout 450 python3 -m pytest -q -p no:cacheprovider -o addopts="" -m cuda -rs ${1:+-k "$1"} \
    --ignore tests/test_gpu_validation.py tests/ > "$OUT/pytest_cuda.txt" 2>&1
  echo "pytest rc=$?"; tail -4 "$OUT/pytest_cuda.txt"
}

rz_compare() {   # the (r, z) and plane step throughput before/after against the tree in benchmarks/out/before, if there
  if [ -d benchmarks/out/before ]; then
    timeout 150 python3 benchmarks/gpu_compare.py --before benchmarks/out/before --device cuda:0 --out "$OUT/cmp" \
      --variants '[["axisymmetric","fp64","1e6"],["axisymmetric","fp32","1e6 4e6"],["plane","fp32","1e6"]]' \
      > "$OUT/cmp.log" 2>&1
    echo "compare rc=$?"; tail -7 "$OUT/cmp.log"
  fi
}

case $stage in
  final)
    cuda_suite
    profile plane 150 --geometry plane --precision fp32 --sizes 1e5 1e6 4e6 1e7 --repeats 3 --guard-backup host
    profile 3d 110 --geometry 3d --precision fp32 --sizes 1e6 8e6 --orders lattice shuffled reordered --repeats 3 --guard-backup host
    timeout 150 python3 benchmarks/gpu_compare.py --before benchmarks/out/before --device cuda:0 --out "$OUT/cmp" \
      --variants '[["plane","fp32","4e6"],["3d","fp32","8e6"]]' > "$OUT/cmp.log" 2>&1
    tail -5 "$OUT/cmp.log"
    ;;
  cudatest) # the CUDA suite without the validation runs, or the part of it that -k ${2} selects
    cuda_suite "${2:-}"
    ;;
  validation) # the issues' checks at their GPU resolutions (tests/test_gpu_validation.py), or the part -k ${2} selects
    timeout 580 python3 -m pytest -q -p no:cacheprovider -o addopts="" -m cuda -rxXs -s ${2:+-k "$2"} \
      tests/test_gpu_validation.py > "$OUT/pytest_validation.txt" 2>&1
    echo "pytest rc=$?"; grep -E "^(3D|[0-9]+ |D1/D0|n )" "$OUT/pytest_validation.txt"; tail -8 "$OUT/pytest_validation.txt"
    ;;
  pierazzo) # the Pierazzo et al. 2008 benchmark at 10 / 20 / 40 particles per radius, 5 and 20 km/s (issue 13)
    timeout 560 python3 benchmarks/pierazzo_resolution.py --resolutions 10 20 40 --device cuda:0 \
      --out /tmp/p08 --json "$OUT/pierazzo_gpu.json" --markdown "$OUT/pierazzo_gpu.md" > "$OUT/pierazzo.log" 2>&1
    echo "rc=$?"; tail -12 "$OUT/pierazzo.log"
    (cd /tmp && find p08 -name 'peak_pressure.csv' -o -name 'summary.json' -o -name 'report.md' | tar -cf - -T - | tar -xf - -C "$OUT")
    ;;
  pvariants) # the Pierazzo trade study: lower h/dx, Wendland, weaker viscosity, at 10 / 20 / 40 (issue 13 section 3)
    timeout 580 python3 benchmarks/pierazzo_resolution.py --variants --resolutions 10 20 40 --device cuda:0 \
      --out /tmp/p08v --json "$OUT/pierazzo_variants.json" --markdown "$OUT/tradeoff_pierazzo2008.md" > "$OUT/pvariants.log" 2>&1
    echo "rc=$?"; grep -E "^[a-z_=0-9.,]+: V" "$OUT/pvariants.log"
    ;;
  nakamura) # the Nakamura & Fujiwara 1991 shot in 3D at finer resolutions (issue 13 section 1: the fragment slope)
    rs="${*:2}"
    for R in ${rs:-32 48}; do
      timeout 280 python3 -m warpsph.cases nakamura_fujiwara --device cuda:0 --resolution $R --no-frames --quiet \
        --out /tmp/nf$R --overwrite > "$OUT/nf$R.log" 2>&1
      echo "resolution $R rc=$?"; cp /tmp/nf$R/summary.json "$OUT/nf${R}_summary.json" 2>/dev/null
      cp /tmp/nf$R/fragments.csv "$OUT/nf${R}_fragments.csv" 2>/dev/null
      python3 -c "import json,sys; s=json.load(open(sys.argv[1])); m=s['metrics']; print(s['n_particles'], s['steps'], \
        round(s['wall_s'], 1), {k: m.get(k) for k in ('largest_fragment_fraction', 'fragment_slope')})" \
        "$OUT/nf${R}_summary.json" 2>&1 | tail -1
    done
    ;;
  mini)     # what fits a short device budget: the CUDA suite and the plane fp32 profile with memory
    cuda_suite
    profile plane 120 --geometry plane --precision fp32 --sizes 1e5 4e6 1e7 --orders lattice reordered --repeats 3 --guard-backup host
    ;;
  largest)
    timeout 480 python3 benchmarks/largest_scene.py --device cuda:0 --geometry 3d --precision fp32 \
      --sizes 2.5e8 --steps 100 --out "$OUT/largest" > "$OUT/largest.log" 2>&1
    tail -4 "$OUT/largest.log"
    ;;
  kt80)
    for K in 0 20; do
      timeout 260 python3 -m warpsph.cases kt_impact --device cuda:0 --resolution 80 --no-frames --quiet \
        --set reorder_every=$K --out /tmp/kt80_$K --overwrite > "$OUT/kt80_$K.log" 2>&1
      echo "reorder_every=$K rc=$?"; cp /tmp/kt80_$K/summary.json "$OUT/kt80_${K}_summary.json" 2>/dev/null
      tail -4 "$OUT/kt80_$K.log"
    done
    profile kt80 120 --checkpoint /tmp/kt80_0/checkpoints/checkpoint.h5
    ;;
  oblique)
    timeout 560 python3 benchmarks/kt_oblique_runs.py --device cuda:0 --angles 90 60 --resolution 16 \
      --out /tmp/kto > "$OUT/kt_oblique.log" 2>&1
    echo "rc=$?"; tail -16 "$OUT/kt_oblique.log"
    # everything but the checkpoints (600 MB each) comes back; the plots are drawn on the host
    (cd /tmp && find kto -path '*/checkpoints' -prune -o -type f -size -40M -print | tar -cf - -T - | tar -xf - -C "$OUT")
    ;;
  unconfined)
    ang=${2:-90}; d=/tmp/u$ang; log="$OUT/u${ang}_${3:-new}.log"
    nvidia-smi --query-gpu=memory.used --format=csv,noheader,nounits -lms 2000 > "$OUT/smi_${ang}_${3:-new}.txt" &
    smi=$!
    if [ "${3:-}" = restart ]; then
      timeout 590 python3 -m warpsph.cases kt_impact --device cuda:0 --restart $d --quiet --max-wall 480 > "$log" 2>&1
    else
      timeout 590 python3 -m warpsph.cases kt_impact --device cuda:0 --resolution 12 --set geometry=3d \
        --set angle=$ang --set target_radius=180e3 --set target_depth=180e3 --no-frames --quiet --max-wall 480 \
        --out $d --overwrite > "$log" 2>&1
    fi
    echo "rc=$? (5: stopped at --max-wall, continue with: unconfined $ang restart)"; kill $smi
    tail -c 1500 "$log"; echo; sort -n "$OUT/smi_${ang}_${3:-new}.txt" | tail -1 | sed 's/^/peak MiB used: /'
    # the files come back in pieces of at most 15 MB (the device tool's limit per file)
    tar --exclude checkpoints --exclude frames -czf - -C /tmp "u$ang" | split -b 15m - "$OUT/u${ang}.tgz.part"
    ls -la "$OUT"
    ;;
  collins)  # the Collins et al. 2020 Chicxulub preset at resolution 8 (1.3 M particles), as `unconfined`
    d=/tmp/c20; log="$OUT/c20_${2:-new}.log"
    nvidia-smi --query-gpu=memory.used --format=csv,noheader,nounits -lms 2000 > "$OUT/smi_c20_${2:-new}.txt" &
    smi=$!
    if [ "${2:-}" = restart ]; then
      timeout 590 python3 -m warpsph.cases kt_impact --device cuda:0 --restart $d --quiet --max-wall 480 > "$log" 2>&1
    else
      timeout 590 python3 -m warpsph.cases kt_impact --device cuda:0 --set preset=collins2020 --resolution 8 \
        --no-frames --quiet --max-wall 480 --out $d --overwrite > "$log" 2>&1
    fi
    echo "rc=$? (5: stopped at --max-wall, continue with: collins restart)"; kill $smi
    tail -c 1500 "$log"; echo; sort -n "$OUT/smi_c20_${2:-new}.txt" | tail -1 | sed 's/^/peak MiB used: /'
    tar --exclude checkpoints --exclude frames -czf - -C /tmp c20 | split -b 15m - "$OUT/c20.tgz.part"
    ;;
  collins_blocks)  # the Collins et al. 2020 preset at resolution ${2:-6} in its own block and in the unconfined one
    R=${2:-6}
    for B in preset unconfined; do
      extra=""; [ $B = unconfined ] && extra="--set target_radius=170e3 --set target_depth=170e3"
      timeout 290 python3 -m warpsph.cases kt_impact --device cuda:0 --set preset=collins2020 --resolution $R $extra \
        --no-frames --quiet --max-wall 260 --out /tmp/c20_${B}_r$R --overwrite > "$OUT/c20_${B}_r$R.log" 2>&1
      echo "$B rc=$?"; grep "^kt_impact:" "$OUT/c20_${B}_r$R.log"
      cp /tmp/c20_${B}_r$R/summary.json "$OUT/c20_${B}_r${R}_summary.json" 2>/dev/null
      cp /tmp/c20_${B}_r$R/ejecta_azimuth.csv "$OUT/c20_${B}_r${R}_ejecta_azimuth.csv" 2>/dev/null
    done
    ;;
  rz)  # issue 10 section 15 (the work-conjugate stress rate in (r, z)): the CUDA suite, [kt_impact at 80,] the bar 80-320 across
    cuda_suite
    if [ "${2:-}" = kt ]; then
      timeout 200 python3 -m warpsph.cases kt_impact --device cuda:0 --resolution 80 --no-frames --quiet \
        --out /tmp/kt80_rz --overwrite > "$OUT/kt80_rz.log" 2>&1
      echo "kt 80 rc=$?"; grep "^kt_impact:" "$OUT/kt80_rz.log"; cp /tmp/kt80_rz/summary.json "$OUT/kt80_rz_summary.json"
    fi
    timeout 170 python3 benchmarks/bar_study.py --device cuda:0 --resolutions 80 160 320 \
      --variant default: --variant limiter:av_limiter=van_leer --out "$OUT/bar_rz.jsonl" > "$OUT/bar_rz.log" 2>&1
    echo "bar rc=$?"; cut -c1-220 "$OUT/bar_rz.jsonl"
    ;;
  issue10)  # issue 10's GPU rows on the final kernel: the CUDA suite and, with benchmarks/out/before (the tree to
            # compare against) the (r, z) and plane throughput before/after (79ce2ab in section 15, 4e45396 in 22)
    cuda_suite
    rz_compare
    ;;
  kt80rz)   # kt_impact (r, z) at resolution 80 (fp64) on the final kernel, its summary and report back
    timeout 230 python3 -m warpsph.cases kt_impact --device cuda:0 --resolution 80 --no-frames --quiet \
      --out /tmp/kt80_rz --overwrite > "$OUT/kt80_rz.log" 2>&1
    echo "kt 80 rc=$?"; grep "^kt_impact:" "$OUT/kt80_rz.log"
    for f in summary.json report.md report.json; do cp /tmp/kt80_rz/$f "$OUT/kt80_rz_$f" 2>/dev/null; done
    ;;
  collins_map)  # the Collins et al. 2020 preset unconfined at resolution 6 (half-width and depth 170 km), everything but
                # checkpoints and frames back (deposit_sectors.csv, report.json: the deposit map is drawn on the host)
    d=/tmp/c20u6
    timeout 560 python3 -m warpsph.cases kt_impact --device cuda:0 --set preset=collins2020 --resolution 6 \
      --set target_radius=170e3 --set target_depth=170e3 --no-frames --quiet --max-wall 520 --out $d --overwrite \
      > "$OUT/c20u6.log" 2>&1
    echo "rc=$?"; grep "^kt_impact:" "$OUT/c20u6.log"
    tar --exclude checkpoints --exclude frames -czf - -C /tmp c20u6 | split -b 15m - "$OUT/c20u6.tgz.part"
    ls -la "$OUT"
    ;;
  consistent)  # issue 10 section 16.8 on a card: the opt-in pair_energy=consistent in the CUDA suite's opt-in bar
               # (CPU against CUDA) and kt_impact (r, z) at resolution 80 with it
    cuda_suite opt_in
    timeout 230 python3 -m warpsph.cases kt_impact --device cuda:0 --resolution 80 --set pair_energy=consistent \
      --no-frames --quiet --out /tmp/kt80_pc --overwrite > "$OUT/kt80_consistent.log" 2>&1
    echo "kt 80 consistent rc=$?"; grep "^kt_impact:" "$OUT/kt80_consistent.log"
    for f in summary.json report.md report.json; do cp /tmp/kt80_pc/$f "$OUT/kt80_consistent_$f" 2>/dev/null; done
    ;;
  volume)   # docs/axisymmetric.md 19: the CUDA suite, the default physics' throughput before/after (benchmarks/out/before),
            # kt_impact (r, z) at 80 with pair_energy=consistent and the volume weights, without and with the axis factor
    cuda_suite
    rz_compare
    for v in "vol:pair_weights=volume" "volaxis:pair_weights=volume --set axis_factor=kernel"; do
      n=${v%%:*}
      timeout 200 python3 -m warpsph.cases kt_impact --device cuda:0 --resolution 80 --set pair_energy=consistent \
        --set ${v#*:} --no-frames --quiet --out /tmp/kt80_$n --overwrite > "$OUT/kt80_$n.log" 2>&1
      echo "kt 80 $n rc=$?"; grep "^kt_impact:" "$OUT/kt80_$n.log"
      cp /tmp/kt80_$n/summary.json "$OUT/kt80_${n}_summary.json" 2>/dev/null
    done
    ;;
  limiter16) # issue 16's checks at 16 with the limited viscosity in both geometries (90 / 60 / 45 deg and (r, z))
    timeout 580 python3 benchmarks/kt_oblique_runs.py --device cuda:0 --angles 90 60 45 --resolution 16 \
      --set av_limiter=van_leer --out /tmp/ktl > "$OUT/kt_oblique_limiter.log" 2>&1
    echo "rc=$?"; tail -16 "$OUT/kt_oblique_limiter.log"
    (cd /tmp && find ktl \( -name summary.json -o -name history.csv -o -name report.md -o -name 'kt_oblique.*' \
      -o -name ejecta_azimuth.csv \) -print | tar -cf - -T - | tar -xf - -C "$OUT")
    ;;
  limiterbar) # the 3D bar at 40 and 80 across with the limited viscosity, and at 80 across with the default one
    for V in van_leer:40 van_leer:80 none:80; do
      lim=${V%%:*}; R=${V##*:}
      timeout 280 python3 -m warpsph.cases iron_bar --device cuda:0 --set geometry=3d --set av_limiter=$lim \
        --resolution $R --no-frames --quiet --out /tmp/bar3d_${lim}_$R --overwrite > "$OUT/bar3d_${lim}_$R.log" 2>&1
      echo "bar 3d $lim $R rc=$?"; cp /tmp/bar3d_${lim}_$R/summary.json "$OUT/bar3d_${lim}_${R}_summary.json"
      python3 -c "import json,sys; s=json.load(open(sys.argv[1])); m=s['metrics']; print(s['n_particles'], s['steps'], \
        round(s['wall_s'], 1), {k: m.get(k) for k in ('footprint_ratio', 'length_ratio', 'rest_time')})" \
        "$OUT/bar3d_${lim}_${R}_summary.json" 2>&1 | tail -1
      cp /tmp/bar3d_${lim}_$R/history.csv "$OUT/bar3d_${lim}_${R}_history.csv" 2>/dev/null
    done
    ;;
  weakbar)  # the bar at the weak viscosity (av_alpha 0.25, av_beta 0.5): 3D at 80 across; (r, z) at 160 across, weak and default
    for V in 3d:80:0.25 axisymmetric:160:0.25 axisymmetric:160:1; do
      IFS=: read -r g R a <<< "$V"; b=$(python3 -c "print(2 * $a)")
      timeout 250 python3 -m warpsph.cases iron_bar --device cuda:0 --set geometry=$g --set av_alpha=$a --set av_beta=$b \
        --resolution $R --no-frames --quiet --out /tmp/bar_${g}_${R}_$a --overwrite > "$OUT/bar_${g}_${R}_$a.log" 2>&1
      echo "bar $g $R alpha $a rc=$?"; cp /tmp/bar_${g}_${R}_$a/summary.json "$OUT/bar_${g}_${R}_${a}_summary.json"
      python3 -c "import json,sys; s=json.load(open(sys.argv[1])); m=s['metrics']; print(s['n_particles'], s['steps'], \
        round(s['wall_s'], 1), s['energy_error'], {k: m.get(k) for k in ('footprint_ratio', 'length_ratio', 'rest_time')})" \
        "$OUT/bar_${g}_${R}_${a}_summary.json" 2>&1 | tail -1
    done
    ;;
  plateau)  # the oblique runs at 16 with the crater's plateau range (docs/axisymmetric.md section 17)
    every=${2:-}
    timeout 560 python3 benchmarks/kt_oblique_runs.py --device cuda:0 --angles 90 60 45 --resolution 16 \
      --no-axisymmetric ${every:+--output-every $every} --out /tmp/ktp$every > "$OUT/kt_plateau$every.log" 2>&1
    echo "rc=$?"; tail -8 "$OUT/kt_plateau$every.log"
    # the summaries, histories, reports and the table (the tool brings back a limited number of files)
    (cd /tmp && find ktp$every \( -name summary.json -o -name history.csv -o -name report.md -o -name 'kt_oblique.*' \) \
      -print | tar -cf - -T - | tar -xf - -C "$OUT")
    ;;
  *)
    echo "unknown stage $stage (final, cudatest, validation, pierazzo, pvariants, nakamura, mini, largest, kt80, oblique, unconfined, collins, collins_blocks, rz, issue10, kt80rz, collins_map, consistent, limiter16, limiterbar, weakbar, plateau)"; exit 2
    ;;
esac
