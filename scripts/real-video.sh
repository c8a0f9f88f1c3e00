#!/usr/bin/env bash
# Real video end to end: the Pose2Sim demo's 4 calibrated videos (100 frames at 60 fps, one
# person balancing and lunging, no ground truth) turned into a sequence (`sequence`: BlazePose
# masks and keypoints, offsets estimated, the calibration's floor), then tracked from its
# keypoints (no start given) by the annealed smooth and mocap filters and the physics prior, with
# all 4 views, with 3 (cam04 held out) and with 1 (cam01). Without ground truth the check is the
# figure's joints projected against the detected keypoints, in the views tracked and, the honest
# one, in the views held out (`eval --keypoints`). The priors train on walks and a jump (CMU
# 02_02, 02_04, 16_11): nothing like this movement; the exemplar priors run with the tracker's
# fallback for poses unlike every exemplar, turn carry and posture pull and the filter's side
# and turn jumps (the defaults) and without them (`-paper`).
#   scripts/real-video.sh [DATA_DIR] [OUT_DIR]
# Needs `make build` (or $DYNATRACK). About 4-8 minutes on 2 cores (the sequence itself 2-3 more).
# Prints a markdown table.
set -euo pipefail
data="${1:-../shared/data}"
out="${2:-out/real-video}"
bin="${DYNATRACK:-target/release/dynatrack}"
video="$data/real/pose2sim-4view-video"
mkdir -p "$out"
[ -e "$out/seq/sequence.json" ] || "$bin" sequence --videos "$video"/videos/cam0{1,2,3,4}.mp4 --calib "$video/calibration/Calib.qca.txt" --out "$out/seq" >&2
train=("$data/mocap/cmu-asfamc/02/02_02.amc" "$data/mocap/cmu-asfamc/02/02_04.amc" "$data/mocap/more-cmu/16/16_11.bvh")
# The numbers of a summary: reprojection over the given views (all when none), and plausibility.
summarize() {
    python3 - "$@" <<'PY'
import json, sys
track, held = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
tracked = set(sys.argv[3].split(",")) if sys.argv[3] else None
def over(views, keep):
    chosen = [v for v in views if keep(v["camera"])]
    if not chosen: return "–"
    points = sum(v["points"] for v in chosen)
    return "%.1f" % (sum(v["mean"] * v["points"] for v in chosen) / points) + " (" + ", ".join("%s %.1f" % (v["camera"], v["mean"]) for v in chosen) + ")"
views = held["reprojection_px"]["views"]
p = track["plausibility"]
print("| %s | %s | %.1f | %.1f | %.3f | %.1f |" % (
    over(views, lambda c: tracked is None or c in tracked),
    over(views, lambda c: tracked is not None and c not in tracked),
    p["penetration_mm"], p["float_mm"], p["skate_m_per_s"], track["frames_per_s"]))
PY
}
printf '| views tracked | method | reprojection in the views tracked, px (per view) | in the views held out, px | penetration mm | floating mm | skate m/s | frames/s |\n|---|---|---|---|---|---|---|---|\n'
for views in "" "cam01,cam02,cam03" "cam01"; do
    # The exemplar priors also without the fallback for poses unlike every exemplar, the turn
    # carry, the posture pull and the jumps (`-paper`: regression.unfamiliar_distance = 0,
    # turn_carry = 0 and posture_pull_s = 0, the paper's regression, and side_jump_share = 0 and
    # turn_jump_share = 0).
    for method in smooth-apf5 mocap-apf5 physics mocap-apf5-paper physics-paper; do
        base="${method%-paper}"
        prior="${base%-apf5}"
        filter=()
        [ "$prior" = physics ] || filter=(--filter apf --layers 5)
        paper=()
        [ "$base" = "$method" ] || paper=(--set regression.unfamiliar_distance=0 --set regression.turn_carry=0 --set regression.posture_pull_s=0 --set side_jump_share=0 --set turn_jump_share=0)
        select=()
        [ -z "$views" ] || select=(--views "$views")
        name="${views:-all}-$method"
        name="${name//,/+}"
        rm -rf "$out/$name"
        "$bin" track "$out/seq" "${select[@]}" --prior "$prior" "${filter[@]}" "${paper[@]}" --train "${train[@]}" --out "$out/$name" --json >"$out/$name.json"
        "$bin" eval "$out/$name" --keypoints "$out/seq" --json >"$out/$name.eval.json"
        printf '| %s | %s ' "${views:-all 4}" "$method"
        summarize "$out/$name.json" "$out/$name.eval.json" "$views"
    done
done
