#!/usr/bin/env bash
# The cross-subject protocol (leave one subject out) over the shared motion capture: straight
# walks, turning walks and jogs, each tested on priors trained on the other subjects' motions of
# the same kind (walks, straight and turning, train walks; jogs train jogs, as the paper does),
# and for replay also on the same subject's other trials.
#   scripts/cross-subject.sh [DATA_DIR] [OUT_DIR]
# DATA_DIR defaults to ../shared/data, OUT_DIR to out/cross-subject. Needs `make build` first (or
# the binary named by $DYNATRACK).
# About 15-50 minutes on 2 cores (15 on a quiet machine). Extra tracker
# settings (TOML lines, e.g. "noise_scale = 0.7") come from $TRACK_CONFIG. LEARNED_SOLE=1 stands
# every figure on the sole learned from its training motions (replay and predict
# `--learned-sole`, the tracker `learn_sole = true`).
#
# Settings chosen on the development walks 02_01 and 16_11 only (the follow share, the annealed
# physics filter's 3 layers, the fallback's distance), the turn carry and the posture pull on those
# and the development turn s16_19 (subject 16's 90° right turn), the side jumps' share on those,
# 16_11 carried onto stairs, subject 16's jog s16_35 and, in one view, 02_01 and 16_11 (which
# also chose one view's turn jumps off); every other test motion is held out from every choice
# but one: the fallback's hold share was chosen between the real video and the jog s16_36
# (README, Across people). Subject 8's walk 08_11 is the one test whose person is new to every
# choice.
set -euo pipefail
data="${1:-../shared/data}"
out="${2:-out/cross-subject}"
bin="${DYNATRACK:-target/release/dynatrack}"
mkdir -p "$out"
sole_flag=()
if [ "${LEARNED_SOLE:-0}" = 1 ]; then sole_flag=(--learned-sole); fi
snu=mocap/more-cmu/16-snu-30fps
# subject:trial:kind:file. Subject 16 has two skeletons (the original 16_11 and the SNU course's
# retargeting, trials s16_*); DeepMimic's humanoid counts as a subject of its own. Walks train
# walks on level ground: subject 3's 03_01 is a walk over obstacles (its feet 10-30 cm above the
# floor a third of the time), kind `uneven`, which trains and tests nothing here. Chosen on the
# development motions: trained on it too, the replay of 16_11 across people loops over its last
# second and stalls (0.11 m of 4.34 in 4 s; without it 4.41 m), and the annealed mocap filter
# tracks 16_11 at 82.6 mm (without it 61.8; the physics APF 3 55.5 and 55.6, seeds 1-3).
# Subjects 6 and 8 come as cgspeed's Daz-named skeleton (one skeleton for both): subject 8's
# walk 08_11 trains the walks and is a test held out of every choice; subject 6's 06_02 is a
# walk while dribbling a ball, kind `dribble`, which trains and tests nothing here. Chosen on the
# development motions (4 views, seeds 1-3, the mean ratio of the error to that without either):
# with 08_11 the physics APF 3 1.007 and the mocap APF 5 0.982; with both 1.019 and 0.973.
motions=(
    "2:02_01:walk:mocap/cmu-asfamc/02/02_01.amc" "2:02_02:walk:mocap/cmu-asfamc/02/02_02.amc"
    "2:02_03:jog:mocap/cmu-asfamc/02/02_03.amc"
    "3:03_01:uneven:mocap/cmu-asfamc/03/03_01.amc"
    "16:16_11:walk:mocap/more-cmu/16/16_11.bvh"
    "16:s16_15:walk:$snu/16_15.bvh" "16:s16_21:walk:$snu/16_21.bvh" "16:s16_33:walk:$snu/16_33.bvh" "16:s16_47:walk:$snu/16_47.bvh"
    "16:s16_13:walk:$snu/16_13.bvh" "16:s16_17:walk:$snu/16_17.bvh" "16:s16_19:walk:$snu/16_19.bvh"
    "16:s16_24:walk:$snu/16_24.bvh" "16:s16_29:walk:$snu/16_29.bvh"
    "16:s16_35:jog:$snu/16_35.bvh" "16:s16_36:jog:$snu/16_36.bvh" "16:s16_41:jog:$snu/16_41.bvh" "16:s16_57:jog:$snu/16_57.bvh"
    "131:131_01:walk:mocap/bvh/131_01.bvh" "131:131_02:walk:mocap/bvh/131_02.bvh"
    "dm:dm_walk:walk:mocap/deepmimic/motions/humanoid3d_walk.txt" "dm:dm_jog:jog:mocap/deepmimic/motions/humanoid3d_jog.txt"
    "8:08_11:walk:mocap/more-cmu/08/08_11_daz.bvh"
    "6:06_02:dribble:mocap/more-cmu/06/06_02_daz.bvh"
)
for motion in "${motions[@]}"; do
    IFS=: read -r _ trial _ file <<<"$motion"
    [ -e "$out/$trial.motion.json" ] || "$bin" import "$data/$file" --fps 60 --out "$out/$trial.motion.json" >/dev/null
done
# training SUBJECT TRIAL KIND SPLIT: the motion files a test trains on, one per line; SPLIT is
# `other` (the other subjects' motions of the kind) or `same` (the subject's other trials).
training() {
    local subject="$1" trial="$2" kind="$3" split="$4"
    for motion in "${motions[@]}"; do
        IFS=: read -r s t k _ <<<"$motion"
        [ "$k" = "$kind" ] || continue
        if { [ "$split" = other ] && [ "$s" != "$subject" ]; } || { [ "$split" = same ] && [ "$s" = "$subject" ] && [ "$t" != "$trial" ]; }; then
            echo "$out/$t.motion.json"
        fi
    done
}
# abs_mean_std RUN.json...: the mean ± standard deviation over runs of their mean absolute error, mm.
abs_mean_std() { python3 -c "import json, statistics as s, sys; v=[json.load(open(f))['abs_mm']['mean'] for f in sys.argv[1:]]; print('%.1f ± %.1f' % (s.mean(v), s.pstdev(v)))" "$@"; }

# The motions replayed and predicted (subject:trial:kind).
motion_tests=(2:02_01:walk 2:02_02:walk 16:16_11:walk 16:s16_15:walk 16:s16_17:walk 16:s16_19:walk 8:08_11:walk 2:02_03:jog 16:s16_36:jog)

# Replay: the active policy from the capture's first state for 4 s, the desired pose always the
# kernel blend of the paper's eq. 3 (follow share 0), the tracker's mixture (0.3) or always the
# followed exemplar (1).
printf '| test | kind | trained on | follow share | fell | distance in 4 s (m) | capture over its length (m) | rel error (mm) |\n|---|---|---|---|---|---|---|---|\n'
for test in "${motion_tests[@]}"; do
    IFS=: read -r subject trial kind <<<"$test"
    for split in other same; do
        mapfile -t train < <(training "$subject" "$trial" "$kind" "$split")
        [ "${#train[@]}" -gt 0 ] || continue
        label=$([ "$split" = other ] && echo "other subjects" || echo "same subject")
        for share in 0 0.3 1; do
            "$bin" replay "$out/$trial.motion.json" --train "${train[@]}" --seconds 4 --follow-share "$share" "${sole_flag[@]}" --json |
                python3 -c "import json,sys; d=json.load(sys.stdin); print('| $trial | $kind | $label | $share | %s | %.2f | %.2f | %.1f |' % ('yes' if d['fell'] else 'no', d['distance_m'], d['motion_distance_m'], d['rel_error_mm']))"
        done
    done
done

# Prediction (the paper's Fig. 9) from every 10th frame of each test motion, the exemplar priors
# trained on the other subjects' motions of its kind: mean 15-marker error over horizons
# 0.05-0.5 s, pelvis-relative / absolute, mm; with the paper's regression, then with the
# tracker's settings (those the tracking below runs with: the fallback for unfamiliar poses, the
# turn carry and the posture pull).
printf '%b\n' "${TRACK_CONFIG:-}" > "$out/track.toml"
if [ "${LEARNED_SOLE:-0}" = 1 ]; then echo "learn_sole = true" >> "$out/track.toml"; fi
for settings in paper tracker; do
    printf '\n| test | kind | regression | none | constant velocity | mocap (kinematic) | physics, active | physics, passive |\n|---|---|---|---|---|---|---|---|\n'
    for test in "${motion_tests[@]}"; do
        IFS=: read -r subject trial kind <<<"$test"
        mapfile -t train < <(training "$subject" "$trial" "$kind" other)
        config=()
        [ "$settings" = paper ] || config=(--config "$out/track.toml")
        "$bin" predict --train "${train[@]}" --test "$out/$trial.motion.json" --out "$out/predict-$settings-$trial" "${sole_flag[@]}" "${config[@]}" --json |
            python3 -c "import json,sys; p=json.load(sys.stdin)['priors']; print('| $trial | $kind | $settings | ' + ' | '.join('%.1f / %.1f' % (p[k]['rel_mean_mm'], p[k]['abs_mean_mm']) for k in ['none', 'constvel', 'mocap', 'active', 'passive']) + ' |')"
    done
done

# Tracking across people: each test rendered in 4 views (`synth --noise high --shape-jitter
# 0.1`), tracked with 250 particles by the tracker whose figure is the test person's (the paper
# assumes the body known) and whose priors are trained on the other subjects' motions of its kind
# only; mean ± standard deviation of the absolute error (mm) over seeds 1-3, the ratios the
# paper's §4.3 margins are stated in (physics with the annealed filter against the mocap prior's
# filters), and the annealed physics filter's output also re-simulated (`--estimate
# simulated`). Every run's summary is kept in $out/runs.
mkdir -p "$out/runs"
methods=("physics pf 1 mean" "physics apf 3 mean" "physics apf 3 simulated" "mocap pf 1 mean" "mocap apf 5 mean" "smooth apf 5 mean")
# subject:trial:kind:seed[:scene]; with a scene (scripts/SCENE.json) the motion is carried onto it
# (`synth --onto-scene`) and the test is named TRIAL-SCENE: 16_11 on three steps placed under its
# footfalls.
tests=(2:02_01:walk:5 16:16_11:walk:7 16:s16_19:walk:11 16:16_11:walk:12:stairs-16_11 16:s16_35:jog:13 16:s16_15:walk:8 16:s16_17:walk:9 8:08_11:walk:19 2:02_03:jog:6 16:s16_36:jog:10)
# The motions the settings were chosen on (the rest are held out), marked in the table: the
# side jumps' share also on 16_11 on the stairs and subject 16's jog s16_35.
development="02_01 16_11 s16_19 16_11-stairs-16_11 s16_35"
printf '\n| test | kind | physics PF | physics APF 3 | physics APF 3, simulated | mocap PF | mocap APF 5 | smooth APF 5 | APF 3 physics / APF 5 mocap | APF 3 physics / PF mocap |\n|---|---|---|---|---|---|---|---|---|---|\n'
# test_name TEST: the name of a test entry (TRIAL, or TRIAL-SCENE).
test_name() { local _s trial _k _seed scene; IFS=: read -r _s trial _k _seed scene <<<"$1"; echo "$trial${scene:+-$scene}"; }
# sequence TEST RIG VIEWS: renders the test's sequence in RIG (once) and writes its figure; prints its folder.
sequence() {
    local _s trial _k seed scene name
    IFS=: read -r _s trial _k seed scene <<<"$1"
    name="$(test_name "$1")-$3"
    local onto=()
    [ -z "$scene" ] || onto=(--scene "scripts/$scene.json" --onto-scene)
    [ -d "$out/$name" ] || "$bin" synth --motion "$out/$trial.motion.json" --rig "$2" "${onto[@]}" --fps 30 --noise high --shape-jitter 0.1 --seed "$seed" --out "$out/$name" >/dev/null
    python3 -c "import json,sys; json.dump(json.load(open(sys.argv[1]))['figure'], open(sys.argv[2], 'w'))" "$out/$trial.motion.json" "$out/$trial.figure.json"
    echo "$out/$name"
}
for test in "${tests[@]}"; do
    IFS=: read -r subject trial kind _ <<<"$test"
    name="$(test_name "$test")"
    mapfile -t train < <(training "$subject" "$trial" "$kind" other)
    folder="$(sequence "$test" ring4 4view)"
    label="$kind"
    case " $development " in *" $name "*) label="$kind, development" ;; esac
    row="| $name | $label |"
    means=()
    for method in "${methods[@]}"; do
        set -- $method
        for run in 1 2 3; do
            "$bin" track "$folder" --prior "$1" --filter "$2" --layers "$3" --estimate "$4" --particles 250 --train "${train[@]}" \
                --figure "$out/$trial.figure.json" --config "$out/track.toml" --seed "$run" --overlay-every 0 --out "$out/track" --json > "$out/runs/$name-$1-$2$3-$4-$run.json"
        done
        runs=("$out/runs/$name-$1-$2$3-$4-"[123].json)
        row="$row $(abs_mean_std "${runs[@]}") |"
        means+=("$(python3 -c "import json, statistics as s, sys; print(s.mean(json.load(open(f))['abs_mm']['mean'] for f in sys.argv[1:]))" "${runs[@]}")")
    done
    echo "$row $(python3 -c "import sys; m=[float(x) for x in sys.argv[1:]]; print('%.2f | %.2f |' % (m[1] / m[4], m[1] / m[3]))" "${means[@]}")"
done
# The plausibility of the same runs (means over seeds), with the ground truth's at the tracks'
# frame times, held to the same contacts.
printf '\n| test | output | abs (mm) | penetration (mm) | floating (mm) | flight (s) | foot skate (m/s) | skate, own contacts (m/s) | standing, own contacts | jitter (m/s³) | re-anchorings |\n|---|---|---|---|---|---|---|---|---|---|---|\n'
for test in "${tests[@]}"; do
    trial="$(test_name "$test")"
    for method in "${methods[@]}" "physics pf 1 mean truth"; do
        set -- $method
        python3 - "$trial" "${5:-}" "$out/runs/$trial-$1-$2$3-$4-"*.json <<'PY'
import json, statistics, sys
trial, truth, files = sys.argv[1], sys.argv[2] == "truth", sys.argv[3:]
runs = [json.load(open(f)) for f in files]
key = "truth_plausibility" if truth else "plausibility"
mean = lambda field: statistics.mean(r[key][field] for r in runs)
prior, filtering, estimate = files[0].rsplit("/", 1)[1][len(trial) + 1:].split("-")[:3]
method = "%s %s" % (prior, "PF" if filtering == "pf1" else "APF " + filtering[3:])
name = "ground truth" if truth else method + (", simulated" if estimate == "simulated" else "")
abs_mm = "0" if truth else "%.1f" % statistics.mean(r["abs_mm"]["mean"] for r in runs)
reanchors = "%.1f" % statistics.mean(r["reanchors"] for r in runs) if not truth and "reanchors" in runs[0] else ""
print("| %s | %s | %s | %.1f | %.1f | %.2f | %.3f | %.3f | %.0f %% | %.0f | %s |" % (trial, name, abs_mm, mean("penetration_mm"), mean("float_mm"), mean("flight_s"), mean("skate_m_per_s"), mean("own_skate_m_per_s"), 100 * mean("own_stance_share"), mean("jitter_m_per_s3"), reanchors))
PY
    done
done

# in_view TEST: the test's one-view sequence (`sequence TEST mono 1view`), or, when its person
# leaves the one camera's image (a joint of the truth projected outside it), the sequence of the
# motion up to that moment (`TRIAL-inview-1view`); prints its folder. One view shows nothing of
# a person who has walked out of it.
in_view() {
    local folder subject trial kind seed until
    folder="$(sequence "$1" mono 1view)"
    IFS=: read -r subject trial kind seed _ <<<"$1"
    until="$(python3 - "$folder" <<'PY'
import csv, json, sys
folder = sys.argv[1]
camera = json.load(open(f"{folder}/sequence.json"))["cameras"][0]
rotation, translation = camera["camera_from_world"]["rotation"], camera["camera_from_world"]["translation_m"]
def inside(x):
    c = [sum(rotation[r][k] * x[k] for k in range(3)) + translation[r] for r in range(3)]
    u, v = camera["fx"] * c[0] / c[2] + camera["cx"], camera["fy"] * c[1] / c[2] + camera["cy"]
    return c[2] > 0 and 0 <= u < camera["width"] and 0 <= v < camera["height"]
rows = list(csv.DictReader(open(f"{folder}/truth.joints.csv")))
names = [k[:-2] for k in rows[0] if k.endswith("_x")]
seen = [all(inside([float(r[n + a]) for a in ("_x", "_y", "_z")]) for n in names) for r in rows]
print("" if all(seen) else rows[max(seen.index(False) - 1, 0)]["time_s"])
PY
)"
    if [ -z "$until" ]; then echo "$folder"; return; fi
    [ -e "$out/$trial-inview.motion.json" ] || python3 -c "import json, sys; m = json.load(open(sys.argv[1])); m['frames'] = m['frames'][:int(float(sys.argv[2]) * m['fps']) + 1]; json.dump(m, open(sys.argv[3], 'w'))" "$out/$trial.motion.json" "$until" "$out/$trial-inview.motion.json"
    sequence "$subject:$trial-inview:$kind:$seed" mono 1view
}
# One view (the `mono` rig), 1000 particles, the development walks (as rendered) and three
# motions held out of every one-view choice (up to where the person leaves the view,
# `in_view`): the physics prior's plain filter (the default with one view) against both mocap
# baselines, seeds 1-3.
printf '\n| test, one view | physics PF | mocap PF | mocap APF 5 |\n|---|---|---|---|\n'
for test in 2:02_01:walk:15 16:16_11:walk:14 16:s16_15:walk:16 16:s16_17:walk:17 8:08_11:walk:20 16:s16_36:jog:18; do
    IFS=: read -r subject trial kind _ <<<"$test"
    mapfile -t train < <(training "$subject" "$trial" "$kind" other)
    case "$trial" in
        02_01|16_11) folder="$(sequence "$test" mono 1view)" ;;
        *) folder="$(in_view "$test")" ;;
    esac
    row="| $trial |"
    for method in "physics pf 1" "mocap pf 1" "mocap apf 5"; do
        set -- $method
        for run in 1 2 3; do
            "$bin" track "$folder" --prior "$1" --filter "$2" --layers "$3" --particles 1000 --train "${train[@]}" \
                --figure "$out/$trial.figure.json" --config "$out/track.toml" --seed "$run" --overlay-every 0 --out "$out/track" --json > "$out/runs/$trial-1view-$1-$2$3-$run.json"
        done
        row="$row $(abs_mean_std "$out/runs/$trial-1view-$1-$2$3-"[123].json) |"
    done
    echo "$row"
done
