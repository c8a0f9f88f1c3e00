#!/usr/bin/env bash
# The cross-subject replay protocol (leave one subject out): every test walk is replayed for 4 s
# by the active policy trained on the walks of the other subjects only, and on its own subject's
# other trials, with each way of proposing the desired pose (`blend`, the paper's eq. 3, and
# `follow`). Prints one markdown row per test walk and proposal:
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
printf '| test walk | trained on | proposal | fell | distance in 4 s (m) | the capture's over its length (m) | rel error (mm) |\n|---|---|---|---|---|---|---|\n'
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
        for proposal in blend follow; do
            "$bin" replay "$out/$trial.motion.json" --train "${train[@]}" --seconds 4 --proposal "$proposal" --json |
                python3 -c "import json,sys; d=json.load(sys.stdin); print('| $trial | $label | $proposal | %s | %.2f | %.2f | %.1f |' % ('yes' if d['fell'] else 'no', d['distance_m'], d['motion_distance_m'], d['rel_error_mm']))"
        done
    done
done
