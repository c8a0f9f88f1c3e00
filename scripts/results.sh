#!/usr/bin/env bash
# Reproduces the README's results tables (prediction, one tracking run, benchmarks over seeds)
# from the shared CMU motion capture:
#   scripts/results.sh [DATA_DIR] [OUT_DIR]
# DATA_DIR defaults to ../shared/data, OUT_DIR to out/results. Needs `make build` first (or the
# binary named by $DYNATRACK).
set -euo pipefail
data="${1:-../shared/data}"
out="${2:-out/results}"
bin="${DYNATRACK:-target/release/dynatrack}"
cmu="$data/mocap/cmu-asfamc"
# The benchmarks (most of the work) run as `dynatrack bench`, or, with DYNATRACK_SCHEDULER set,
# as one Dask task per run through the Python package (README: Python), writing the same
# folders: `local` for a LocalCluster of one single-threaded worker per core, else the address
# of a running scheduler (e.g. one that dask-jobqueue's SLURMCluster started). DYNATRACK_PYTHON
# names the Python that has the package (default: python3).
run_bench() {
    if [ -z "${DYNATRACK_SCHEDULER:-}" ]; then
        "$bin" bench "$@"
    elif [ "$DYNATRACK_SCHEDULER" = local ]; then
        "${DYNATRACK_PYTHON:-python3}" -m dynatrack bench "$@"
    else
        "${DYNATRACK_PYTHON:-python3}" -m dynatrack bench "$@" --scheduler "$DYNATRACK_SCHEDULER"
    fi
}
mkdir -p "$out"
"$bin" predict --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" --test "$cmu/02/02_01.amc" --out "$out/predict"
"$bin" import "$cmu/02/02_01.amc" --out "$out/walk.motion.json" >/dev/null
# Replay with the hybrid and the joint-only controller (trained with and without the walk itself).
bvh="$data/mocap/bvh"
for controller in hybrid joint; do
    "$bin" replay "$cmu/02/02_01.amc" --train "$cmu/02/02_01.amc" "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" "$bvh/131_01.bvh" "$bvh/131_02.bvh" --seconds 5 --controller "$controller"
    "$bin" replay "$cmu/02/02_01.amc" --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" --controller "$controller"
done
"$bin" synth --motion "$out/walk.motion.json" --rig ring4 --fps 30 --noise high --shape-jitter 0.1 --seed 5 --out "$out/walk4" >/dev/null
printf '| method | particles | abs (mm) | rel (mm) | frames/s | penetration (mm) | floating (mm) | flight (s) | foot skate (m/s) | jitter (m/s³) |\n|---|---|---|---|---|---|---|---|---|---|\n'
# The plausibility cells of a track's or eval's JSON: its own, or with `truth_` its truth's.
plausibility_cells() { python3 -c "import json,sys; p=json.load(sys.stdin)['${1:-}plausibility']; print('%.1f | %.1f | %.2f | %.3f | %.0f' % (p['penetration_mm'], p['float_mm'], p['flight_s'], p['skate_m_per_s'], p['jitter_m_per_s3']))"; }
for particles in 100 250; do
    for method in "physics pf" "smooth pf" "smooth apf" "mocap pf"; do
        set -- $method
        "$bin" track "$out/walk4" --prior "$1" --filter "$2" --particles "$particles" \
            --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" --out "$out/track-$1-$2-$particles" --json |
            python3 -c "import json,sys; d=json.load(sys.stdin); p=d['plausibility']; print('| $1 $2 | $particles | %.1f ± %.1f | %.1f ± %.1f | %.1f | %.1f | %.1f | %.2f | %.3f | %.0f |' % (d['abs_mm']['mean'], d['abs_mm']['std'], d['rel_mm']['mean'], d['rel_mm']['std'], d['frames_per_s'], p['penetration_mm'], p['float_mm'], p['flight_s'], p['skate_m_per_s'], p['jitter_m_per_s3']))"
    done
done
# The truth at the tracks' frame times (the same rate and dropped frames as every track above).
printf '| ground truth | | 0 | 0 | | %s |\n' "$("$bin" eval "$out/track-physics-pf-250" --truth "$out/walk4/truth.motion.json" --json | plausibility_cells truth_)"
"$bin" import "$cmu/02/02_03.amc" --out "$out/jog.motion.json" >/dev/null
"$bin" synth --motion "$out/jog.motion.json" --rig ring4 --fps 30 --noise high --shape-jitter 0.1 --seed 6 --out "$out/jog4" >/dev/null
"$bin" synth --motion "$out/walk.motion.json" --rig mono --fps 30 --noise high --shape-jitter 0.1 --seed 5 --out "$out/walk1" >/dev/null
run_bench "$out/walk4" "$out/jog4" --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" --seeds 3 --particles 250 --methods physics,apf3-physics,pf-smooth,pf-mocap,apf5-smooth,apf5-mocap --out "$out/bench4"
run_bench "$out/walk1" --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" --seeds 3 --methods physics,apf3-physics,pf-smooth,apf5-smooth,pf-mocap,apf5-mocap --out "$out/bench1"
# Stairs (the paper's §4.7): the same walk carried onto three 0.12 m steps (scripts/stairs-02_01.json,
# along the walk's direction, the treads placed under its footfalls); the priors trained on level walks.
for rig in ring4:stairs4 mono:stairs1; do
    "$bin" synth --motion "$out/walk.motion.json" --rig "${rig%%:*}" --scene scripts/stairs-02_01.json --onto-scene --fps 30 --noise high --shape-jitter 0.1 --seed 5 --out "$out/${rig##*:}" >/dev/null
done
"$bin" replay "$out/stairs4/truth.motion.json" --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" --scene scripts/stairs-02_01.json
run_bench "$out/stairs4" --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" --seeds 3 --particles 250 --methods physics,apf3-physics,pf-smooth,apf5-smooth,apf5-mocap --out "$out/bench-stairs4"
run_bench "$out/stairs1" --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" --seeds 3 --methods physics,apf3-physics,pf-smooth,apf5-smooth,apf5-mocap --out "$out/bench-stairs1"
# The physics prior with one setting varied (a TOML line with {} for the value), 3 seeds on the
# 4-view walk and jog: one markdown row per value, mean ± standard deviation of the absolute error.
physics_sweep() {
    local setting="$1"; shift
    for value in "$@"; do
        printf '%s\n' "${setting//\{\}/$value}" > "$out/sweep.toml"
        local row="| $value |"
        for seq in walk4 jog4; do
            local errors=""
            for seed in 1 2 3; do
                errors="$errors $("$bin" track "$out/$seq" --prior physics --filter pf --particles 250 --train "$cmu/02/02_02.amc" "$cmu/03/03_01.amc" \
                    --seed "$seed" --config "$out/sweep.toml" --out "$out/track-sweep" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['abs_mm']['mean'])")"
            done
            row="$row $(python3 -c "import statistics as s, sys; v=[float(x) for x in sys.argv[1:]]; print('%.1f ± %.1f' % (s.mean(v), s.pstdev(v)))" $errors) |"
        done
        echo "$row"
    done
}
# The noise split (the paper's Fig. 7): the share ρ of the noise put on the desired pose.
printf '| ρ | walk, 4 views, abs (mm) | jog, 4 views, abs (mm) |\n|---|---|---|\n'
physics_sweep 'rho = {}' 0 0.25 0.5 0.75 1
# Policy switching (the paper's Table 1): p(A | no impact).
printf '| p(A) | walk, 4 views, abs (mm) | jog, 4 views, abs (mm) |\n|---|---|---|\n'
physics_sweep $'[switching]\np_active = {}' 0.95 0.9 0.75 0.5 0.25 0
