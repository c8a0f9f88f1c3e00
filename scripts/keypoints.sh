#!/usr/bin/env bash
# What the keypoint likelihood adds to the silhouettes, measured where the truth is known: walks
# rendered in 4 views and in 1 (640x480) with BlazePose-layout keypoints (3 px of noise per
# coordinate, about BlazePose's disagreement between the real demo's views for a person of this
# image size, and 1 % of view-frames with left and right swapped), tracked by each prior with
# the keypoint term at each weight of $WEIGHTS (0: silhouettes alone; default "0 0.5 1").
# The weight is chosen on the development walk (CMU 03_01, subject 3) as the one with the lowest
# mean error ratio to silhouettes alone over priors and rigs, then reported on the held-out test
# walk (CMU 02_01, subject 2). Both train on other subjects' walks (16_11, the SNU 16_15, 131_01).
#   scripts/keypoints.sh [DATA_DIR] [OUT_DIR]
# Needs `make build` (or $DYNATRACK). About 2 minutes a run on 2 cores (6 runs a weight and
# walk); finished runs are kept and not redone. Prints markdown tables of the mean absolute
# 15-marker error, mm.
set -euo pipefail
data="${1:-../shared/data}"
out="${2:-out/keypoints}"
bin="${DYNATRACK:-target/release/dynatrack}"
read -r -a weights <<<"${WEIGHTS:-0 0.5 1}"
mkdir -p "$out"
training=("$data/mocap/more-cmu/16/16_11.bvh" "$data/mocap/more-cmu/16-snu-30fps/16_15.bvh" "$data/mocap/bvh/131_01.bvh")
declare -A motions=([03_01]=mocap/cmu-asfamc/03/03_01.amc [02_01]=mocap/cmu-asfamc/02/02_01.amc)
# error WALK RIG PRIOR WEIGHT: the run's mean absolute error, mm (tracking it unless kept).
error() {
    local walk="$1" rig="$2" prior="$3" weight="$4"
    local seq="$out/$walk-$rig" result="$out/$walk-$rig-$prior-w$weight"
    [ -e "$out/$walk.motion.json" ] || "$bin" import "$data/${motions[$walk]}" --fps 60 --out "$out/$walk.motion.json" >/dev/null 2>&1
    [ -e "$seq/sequence.json" ] || "$bin" synth --motion "$out/$walk.motion.json" --rig "$rig" --shape-jitter 0.1 --noise low \
        --keypoints-px 3 --keypoint-swaps 0.01 --seed 5 --out "$seq" --json >/dev/null
    if [ ! -s "$result.json" ]; then
        local filter=()
        [ "$prior" = physics ] || filter=(--filter apf --layers 5)
        printf '[likelihood]\nkeypoint_weight = %s\n' "$weight" >"$out/weight$weight.toml"
        rm -rf "$result"
        "$bin" track "$seq" --prior "$prior" "${filter[@]}" --config "$out/weight$weight.toml" --train "${training[@]}" \
            --out "$result" --overlay-every 0 --json >"$result.json.part"
        mv "$result.json.part" "$result.json"
    fi
    python3 -c "import json,sys; print('%.1f' % json.load(open(sys.argv[1]))['abs_mm']['mean'])" "$result.json"
}
# table WALK WEIGHT...: one row per rig and prior, one column per weight, then the mean ratio of
# each weight's error to the first's; the weight with the lowest goes to $out/best-WALK.
table() {
    local walk="$1"
    shift
    local header="| walk | views | prior |" rule="|---|---|---|"
    for w in "$@"; do header="$header weight $w (mm) |"; rule="$rule---|"; done
    printf '%s\n%s\n' "$header" "$rule"
    local ratios=""
    for rig in ring4 mono; do
        for prior in smooth mocap physics; do
            local row="| $walk | $([ $rig = ring4 ] && echo 4 || echo 1) | $prior |" base=""
            for w in "$@"; do
                local e
                e="$(error "$walk" "$rig" "$prior" "$w")"
                row="$row $e |"
                [ -n "$base" ] || base="$e"
                ratios="$ratios $w:$(python3 -c "print($e / $base)")"
            done
            echo "$row"
        done
    done
    python3 -c "
import sys, collections
r = collections.defaultdict(list)
for item in sys.argv[1:-1]:
    w, v = item.split(':'); r[w].append(float(v))
best = min(r, key=lambda w: sum(r[w]) / len(r[w]))
print('\nMean ratio to weight %s: ' % sys.argv[1].split(':')[0] + ', '.join('%s %.3f' % (w, sum(v) / len(v)) for w, v in r.items()) + '\n')
open(sys.argv[-1], 'w').write(best)" $ratios "$out/best-$walk"
}
echo "Development walk (the weight is chosen here):"
table 03_01 "${weights[@]}"
best="$(cat "$out/best-03_01")"
echo "Held-out test walk, at the weight chosen ($best):"
table 02_01 0 "$best"
