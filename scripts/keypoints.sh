#!/usr/bin/env bash
# What the keypoint likelihood adds to the silhouettes, measured where the truth is known: a
# held-out walk rendered in 4 views and in 1 (640x480) with BlazePose-layout keypoints (3 px of
# noise per coordinate, about what BlazePose's disagreement between the real demo's views is for
# a person of this image size, and 1 % of view-frames with left and right swapped), tracked with
# each prior with silhouettes alone (keypoint_weight = 0) and with both terms (the default 1).
#   scripts/keypoints.sh [DATA_DIR] [OUT_DIR]
# Needs `make build` (or $DYNATRACK). About 15 minutes on 2 cores. Prints a markdown table of the
# mean absolute 15-marker error, mm.
set -euo pipefail
data="${1:-../shared/data}"
out="${2:-out/keypoints}"
bin="${DYNATRACK:-target/release/dynatrack}"
mkdir -p "$out"
# test:file:training files (other subjects' walks only).
tests=(
    "02_01:mocap/cmu-asfamc/02/02_01.amc:mocap/more-cmu/16/16_11.bvh mocap/more-cmu/16-snu-30fps/16_15.bvh mocap/bvh/131_01.bvh"
)
printf '| test | views | prior | silhouettes (mm) | silhouettes + keypoints (mm) |\n|---|---|---|---|---|\n'
for test in "${tests[@]}"; do
    IFS=: read -r name file train <<<"$test"
    [ -e "$out/$name.motion.json" ] || "$bin" import "$data/$file" --fps 60 --out "$out/$name.motion.json" >/dev/null
    training=()
    for t in $train; do training+=("$data/$t"); done
    for rig in ring4 mono; do
        seq="$out/$name-$rig"
        [ -e "$seq/sequence.json" ] || "$bin" synth --motion "$out/$name.motion.json" --rig "$rig" --shape-jitter 0.1 --noise low \
            --keypoints-px 3 --keypoint-swaps 0.01 --seed 5 --out "$seq" --json >/dev/null
        for prior in smooth mocap physics; do
            filter=()
            [ "$prior" = physics ] || filter=(--filter apf --layers 5)
            row="| $name | $([ $rig = ring4 ] && echo 4 || echo 1) | $prior"
            for weight in 0 1; do
                printf '[likelihood]\nkeypoint_weight = %s\n' "$weight" >"$out/weight$weight.toml"
                result="$out/$name-$rig-$prior-w$weight"
                rm -rf "$result"
                "$bin" track "$seq" --prior "$prior" "${filter[@]}" --config "$out/weight$weight.toml" --train "${training[@]}" \
                    --out "$result" --overlay-every 0 --json >"$result.json"
                row="$row | $(python3 -c "import json,sys; print('%.1f' % json.load(open(sys.argv[1]))['abs_mm']['mean'])" "$result.json")"
            done
            echo "$row |"
        done
    done
done
