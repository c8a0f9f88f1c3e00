#!/usr/bin/env bash
# The cross-subject replay protocol (leave one subject out): every test walk is replayed for 4 s
# by the active policy trained on the walks of the other subjects only, and on its own subject's
# other trials, with the desired pose always the kernel blend of the paper's eq. 3
# (`--follow-share 0`), the tracker's mixture (0.3) and always the followed exemplar (1). Prints
# one markdown row per test walk and setting:
#   scripts/cross-subject.sh [DATA_DIR] [OUT_DIR]
# DATA_DIR defaults to ../shared/data, OUT_DIR to out/cross-subject. Needs `make build` first.
set -euo pipefail
data="${1:-../shared/data}"
out="${2:-out/cross-subject}"
bin=target/release/dynatrack
mkdir -p "$out"
# subject:trial:file, the level walks of the shared data that import with the built-in names.
walks=(
    "2:02_01:mocap/cmu-asfamc/02/02_01.amc" "2:02_02:mocap/cmu-asfamc/02/02_02.amc"
    "3:03_01:mocap/cmu-asfamc/03/03_01.amc" "16:16_11:mocap/more-cmu/16/16_11.bvh"
    "131:131_01:mocap/bvh/131_01.bvh" "131:131_02:mocap/bvh/131_02.bvh"
)
for walk in "${walks[@]}"; do
    IFS=: read -r _ trial file <<<"$walk"
    [ -e "$out/$trial.motion.json" ] || "$bin" import "$data/$file" --fps 60 --out "$out/$trial.motion.json" >/dev/null
done
printf '| test walk | trained on | follow share | fell | distance in 4 s (m) | capture over its length (m) | rel error (mm) |\n|---|---|---|---|---|---|---|\n'
for test in 2:02_01 2:02_02 16:16_11; do
    IFS=: read -r subject trial <<<"$test"
    others=() same=()
    for walk in "${walks[@]}"; do
        IFS=: read -r s t _ <<<"$walk"
        if [ "$s" != "$subject" ]; then others+=("$out/$t.motion.json"); elif [ "$t" != "$trial" ]; then same+=("$out/$t.motion.json"); fi
    done
    for split in other same; do
        if [ "$split" = other ]; then train=("${others[@]}"); label="other subjects"; else train=("${same[@]}"); label="same subject"; fi
        [ "${#train[@]}" -gt 0 ] || continue
        for share in 0 0.3 1; do
            "$bin" replay "$out/$trial.motion.json" --train "${train[@]}" --seconds 4 --follow-share "$share" --json |
                python3 -c "import json,sys; d=json.load(sys.stdin); print('| $trial | $label | $share | %s | %.2f | %.2f | %.1f |' % ('yes' if d['fell'] else 'no', d['distance_m'], d['motion_distance_m'], d['rel_error_mm']))"
        done
    done
done
# Tracking across people: each test walk rendered in 4 views (`synth --noise high --shape-jitter
# 0.1`), tracked with 250 particles by the tracker whose figure is the test person's (the paper
# assumes the body known) and whose priors are trained on the other subjects' walks only; mean ±
# standard deviation of the absolute error over seeds 1-3, the physics prior's output also
# re-simulated (`--estimate simulated`). Extra tracker settings (TOML lines, e.g.
# "noise_scale = 0.7") come from $TRACK_CONFIG. Every run's summary is kept in $out/runs.
printf '%b\n' "${TRACK_CONFIG:-}" > "$out/track.toml"
mkdir -p "$out/runs"
methods=("physics pf 1 mean" "physics pf 1 simulated" "mocap pf 1 mean" "mocap apf 5 mean" "smooth apf 5 mean")
printf '\n| test walk | physics | physics, simulated | pf-mocap | apf5-mocap | apf5-smooth |\n|---|---|---|---|---|---|\n'
for test in 2:02_01:5 16:16_11:7; do
    IFS=: read -r subject trial seed <<<"$test"
    others=()
    for walk in "${walks[@]}"; do
        IFS=: read -r s t _ <<<"$walk"
        [ "$s" = "$subject" ] || others+=("$out/$t.motion.json")
    done
    [ -d "$out/$trial-4view" ] || "$bin" synth --motion "$out/$trial.motion.json" --rig ring4 --fps 30 --noise high --shape-jitter 0.1 --seed "$seed" --out "$out/$trial-4view" >/dev/null
    python3 -c "import json,sys; json.dump(json.load(open(sys.argv[1]))['figure'], open(sys.argv[2], 'w'))" "$out/$trial.motion.json" "$out/$trial.figure.json"
    row="| $trial |"
    for method in "${methods[@]}"; do
        set -- $method
        for run in 1 2 3; do
            "$bin" track "$out/$trial-4view" --prior "$1" --filter "$2" --layers "$3" --estimate "$4" --particles 250 --train "${others[@]}" \
                --figure "$out/$trial.figure.json" --config "$out/track.toml" --seed "$run" --overlay-every 0 --out "$out/track" --json > "$out/runs/$trial-$1-$2$3-$4-$run.json"
        done
        row="$row $(python3 -c "import json, statistics as s, sys; v=[json.load(open(f))['abs_mm']['mean'] for f in sys.argv[1:]]; print('%.1f ± %.1f' % (s.mean(v), s.pstdev(v)))" "$out/runs/$trial-$1-$2$3-$4-"*.json) |"
    done
    echo "$row"
done
# The plausibility of the same runs (means over seeds), with the ground truth's at the tracks'
# frame times, held to the same contacts.
printf '\n| test walk | output | abs (mm) | penetration (mm) | floating (mm) | flight (s) | foot skate (m/s) | jitter (m/s³) | re-anchorings |\n|---|---|---|---|---|---|---|---|---|\n'
for trial in 02_01 16_11; do
    for method in "${methods[@]}" "physics pf 1 mean truth"; do
        set -- $method
        python3 - "$trial" "${5:-}" "$out/runs/$trial-$1-$2$3-$4-"*.json <<'PY'
import json, statistics, sys
trial, truth, files = sys.argv[1], sys.argv[2] == "truth", sys.argv[3:]
runs = [json.load(open(f)) for f in files]
key = "truth_plausibility" if truth else "plausibility"
mean = lambda field: statistics.mean(r[key][field] for r in runs)
prior, filtering, estimate = files[0].rsplit("/", 1)[1][len(trial) + 1:].split("-")[:3]
method = "physics" if prior == "physics" else "%s-%s" % ("pf" if filtering == "pf1" else filtering, prior)
name = "ground truth" if truth else method + (", simulated" if estimate == "simulated" else "")
abs_mm = "0" if truth else "%.1f" % statistics.mean(r["abs_mm"]["mean"] for r in runs)
reanchors = "%.1f" % statistics.mean(r["reanchors"] for r in runs) if not truth and "reanchors" in runs[0] else ""
print("| %s | %s | %s | %.1f | %.1f | %.2f | %.3f | %.0f | %s |" % (trial, name, abs_mm, mean("penetration_mm"), mean("float_mm"), mean("flight_s"), mean("skate_m_per_s"), mean("jitter_m_per_s3"), reanchors))
PY
    done
done
