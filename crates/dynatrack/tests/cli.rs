//! The command line as a user runs it: summaries, outputs, and one-line errors that leave
//! nothing behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dynatrack(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynatrack")).args(args).output().unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynatrack-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn json(output: &Output) -> serde_json::Value {
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).unwrap()
}

fn assert_one_line_error(output: &Output, needle: &str) {
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(lines[0].starts_with("error: ") && lines[0].contains(needle), "{stderr}");
}

fn folder_is_empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).unwrap().next().is_none()
}

#[test]
fn figure_summary() {
    let dir = temp_dir("figure");
    let out = dir.join("figure.json");
    let summary = json(&dynatrack(&["figure", "--height", "1.62", "--mass", "55", "--out", out.to_str().unwrap(), "--json"]));
    assert_eq!(summary["segments"], 13);
    assert_eq!(summary["dofs"], 31);
    assert_eq!(summary["dof_names"].as_array().unwrap().len(), 31);
    assert!((summary["height_m"].as_f64().unwrap() - 1.62).abs() < 1e-9);
    assert_eq!(summary["markers"].as_array().unwrap()[0], "pelvis");
    let masses: f64 = summary["segment_masses_kg"].as_object().unwrap().values().map(|v| v.as_f64().unwrap()).sum();
    assert!((masses - 55.0).abs() < 1e-9);
    assert!(body::Figure::load(&out).is_ok());
    assert_one_line_error(&dynatrack(&["figure", "--height", "4"]), "height_m");
}

#[test]
fn simulate_then_export() {
    let dir = temp_dir("simulate");
    let motion = dir.join("ledge.motion.json");
    let summary = json(&dynatrack(&["simulate", "--scene", "ledge", "--seconds", "2", "--out", motion.to_str().unwrap(), "--json"]));
    assert_eq!(summary["frames"], 121);
    assert!(summary["impacts"].as_u64().unwrap() > 0);
    assert!(summary["final_root_height_m"].as_f64().unwrap() < 0.5);
    let bvh = dir.join("ledge.bvh");
    assert!(dynatrack(&["export", motion.to_str().unwrap(), "--bvh", bvh.to_str().unwrap()]).status.success());
    assert!(std::fs::read_to_string(&bvh).unwrap().starts_with("HIERARCHY"));
    let csv = dir.join("ledge.joints.csv");
    assert!(dynatrack(&["export", motion.to_str().unwrap(), "--csv", csv.to_str().unwrap()]).status.success());
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 122);
    let (trc, mot, c3d) = (dir.join("ledge.trc"), dir.join("ledge.mot"), dir.join("ledge.c3d"));
    let args = ["export", motion.to_str().unwrap(), "--trc", trc.to_str().unwrap(), "--mot", mot.to_str().unwrap(), "--c3d", c3d.to_str().unwrap()];
    assert!(dynatrack(&args).status.success());
    assert!(std::fs::read_to_string(&trc).unwrap().starts_with("PathFileType\t4\t(X/Y/Z)\tledge.trc\n"));
    assert!(std::fs::read_to_string(&mot).unwrap().contains("nRows=121\n"));
    assert_eq!(mocap::read_c3d(&c3d, mocap::UpAxis::Z, None).unwrap().frames.len(), 121);
}

#[test]
fn bad_imports_fail_cleanly() {
    let inputs = temp_dir("bad-inputs");
    let outputs = temp_dir("bad-outputs");
    let out = outputs.join("out.motion.json");
    let cases = [
        ("truncated.bvh", "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0\n", "truncated"),
        ("channels.bvh", "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0\n", "line 14"),
        ("markers.csv", "frame,time_s,nose_x,nose_y,nose_z\n0,0,1,2,3\n", "nose_x"),
        ("motion.xyz", "", "unknown format"),
    ];
    for (name, text, needle) in cases {
        let path = inputs.join(name);
        std::fs::write(&path, text).unwrap();
        let output = dynatrack(&["import", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_one_line_error(&output, needle);
        assert!(String::from_utf8_lossy(&output.stderr).contains(name));
        assert!(folder_is_empty(&outputs), "{name} left an output");
    }
}

#[test]
fn bad_sequences_fail_cleanly() {
    let root = temp_dir("bad-seq");
    // A two-frame sequence rendered from a simulated motion, then broken in three ways.
    let motion = root.join("m.motion.json");
    assert!(dynatrack(&["simulate", "--seconds", "0.1", "--fps", "30", "--out", motion.to_str().unwrap()]).status.success());
    let make = |name: &str| {
        let dir = root.join(name);
        let status = dynatrack(&["synth", "--motion", motion.to_str().unwrap(), "--rig", "ring4", "--out", dir.to_str().unwrap()]).status;
        assert!(status.success());
        dir
    };
    let out = root.join("out");
    let track = |dir: &Path, extra: &[&str]| {
        let mut args = vec!["track", dir.to_str().unwrap(), "--prior", "smooth", "--particles", "8", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        dynatrack(&args)
    };

    let missing = make("missing-mask");
    std::fs::remove_file(missing.join("C2/000001.png")).unwrap();
    assert_one_line_error(&track(&missing, &[]), "C2/000001.png");

    let cameras = make("camera-count");
    let path = cameras.join("sequence.json");
    let mut value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    value["cameras"].as_array_mut().unwrap().pop();
    std::fs::write(&path, value.to_string()).unwrap();
    assert_one_line_error(&track(&cameras, &[]), "3 cameras for 4 views");

    let no_init = make("no-init");
    let path = no_init.join("sequence.json");
    let mut value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    value.as_object_mut().unwrap().remove("ground_truth");
    std::fs::write(&path, value.to_string()).unwrap();
    assert_one_line_error(&track(&no_init, &[]), "no initialization");
    assert!(!out.exists(), "a failed track left {}", out.display());
}

/// The first second of the CMU 02_01 walk fixture at 30 frames/s, as a motion file in `dir`.
fn captured_walk(dir: &Path) -> PathBuf {
    let amc = testdata::fixture("mocap/cmu-asfamc/02/02_01.amc");
    let motion = dir.join("walk.motion.json");
    json(&dynatrack(&["import", amc.to_str().unwrap(), "--fps", "30", "--out", motion.to_str().unwrap(), "--json"]));
    let mut value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&motion).unwrap()).unwrap();
    value["frames"].as_array_mut().unwrap().truncate(31);
    std::fs::write(&motion, value.to_string()).unwrap();
    motion
}

#[test]
fn replay_writes_the_motion_it_summarises() {
    let dir = temp_dir("replay");
    let walk = captured_walk(&dir);
    let out = dir.join("replayed.motion.json");
    let summary = json(&dynatrack(&["replay", walk.to_str().unwrap(), "--train", walk.to_str().unwrap(), "--seconds", "0.5", "--out", out.to_str().unwrap(), "--json"]));
    let replayed = mocap::Motion::load(&out).unwrap();
    // The start state and one pose per frame after it, at the prior's 30 fps.
    assert_eq!((replayed.len(), replayed.fps()), (16, 30.0));
    assert_eq!(summary["frames"], 15);
    let (first, last) = (replayed.frames()[0], replayed.frames()[15]);
    let distance_m = (last[0] - first[0]).hypot(last[1] - first[1]);
    assert!((distance_m - summary["distance_m"].as_f64().unwrap()).abs() < 1e-9, "{distance_m} vs {summary}");
}

#[test]
fn replay_takes_the_trackers_settings() {
    let dir = temp_dir("replay-settings");
    let walk = captured_walk(&dir);
    let replay = |extra: &[&str]| {
        let mut args = vec!["replay", walk.to_str().unwrap(), "--train", walk.to_str().unwrap(), "--seconds", "0.5", "--json"];
        args.extend_from_slice(extra);
        json(&dynatrack(&args))
    };
    let paper = replay(&[]);
    // The tracker's settings with the paper's regression back: the same replay, to the bit.
    let unset = ["--set", "regression.turn_carry=0", "--set", "regression.unfamiliar_distance=0", "--set", "regression.posture_pull_s=0"];
    assert_eq!(replay(&unset)["rel_error_mm"], paper["rel_error_mm"]);
    // A file's setting is used: mirrored training doubles the exemplars.
    let file = dir.join("track.toml");
    std::fs::write(&file, "[regression]\nmirror = true\n").unwrap();
    let mirrored = replay(&["--config", file.to_str().unwrap()]);
    assert_eq!(mirrored["exemplars"].as_u64().unwrap(), 2 * paper["exemplars"].as_u64().unwrap());
    // The options still win over it.
    assert_eq!(replay(&["--config", file.to_str().unwrap(), "--follow-share", "0"])["exemplars"], mirrored["exemplars"]);
}

#[test]
fn predict_takes_the_trackers_settings() {
    let dir = temp_dir("predict-settings");
    let walk = captured_walk(&dir);
    let predict = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec!["predict", "--train", walk.to_str().unwrap(), "--test", walk.to_str().unwrap(), "--stride", "20", "--out", out.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let priors = json(&dynatrack(&args))["priors"].clone();
        (priors["mocap"]["rel_mean_mm"].clone(), priors["active"]["rel_mean_mm"].clone())
    };
    let paper = predict("paper", &[]);
    // The tracker's settings with the paper's regression back: the same numbers, to the bit.
    let unset = ["--set", "regression.turn_carry=0", "--set", "regression.unfamiliar_distance=0", "--set", "regression.posture_pull_s=0"];
    assert_eq!(predict("unset", &unset), paper);
    // A controller setting moves the physics prior only.
    let linear = predict("linear", &[&unset[..], &["--set", "controller.target_path=\"linear\""]].concat());
    assert_eq!(linear.0, paper.0);
    assert_ne!(linear.1, paper.1);
}

#[test]
fn track_follows_a_captured_walk() {
    let root = temp_dir("track");
    let (_, sequence) = rendered_walk(&root);
    let out = root.join("out");
    let training = testdata::fixture("mocap/cmu-asfamc/02/02_02.amc");
    let args = ["track", sequence.to_str().unwrap(), "--prior", "physics", "--particles", "100", "--train", training.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"];
    let summary = json(&dynatrack(&args));
    assert_eq!(summary["frames"], 31);
    // The walk covers 1.2 m in this second: a track that stayed at the first frame's pose is 563
    // mm off on average (measured with `eval`). This one, trained on the subject's other walk:
    // 25-32 mm over seeds 1-5 (33-48 without the side jumps); 70 mm leaves the worst seed of
    // either a margin of half its error.
    assert!(summary["abs_mm"]["mean"].as_f64().unwrap() < 70.0, "{summary}");
    for file in ["track.motion.json", "track.bvh", "track.joints.csv", "track.trc", "track.mot", "track.forces.mot", "track.torques.mot", "metrics.json", "quality.json", "provenance.json", "report.html"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    // The kinetics of the mean re-simulated: one row per frame after the first, the ground
    // carrying about the body weight over the second (start-up and re-anchorings included).
    let kinetics = &summary["kinetics"];
    let mean = kinetics["vertical_grf_over_weight_mean"].as_f64().unwrap();
    assert!((0.8..1.2).contains(&mean) && kinetics["stance_fraction"]["left"].as_f64().unwrap() > 0.0, "{kinetics}");
    let forces = std::fs::read_to_string(out.join("track.forces.mot")).unwrap();
    let header: Vec<&str> = forces.lines().skip_while(|l| *l != "endheader").nth(1).unwrap().split('\t').collect();
    assert_eq!(header[..4], ["time", "L_ground_force_vx", "L_ground_force_vy", "L_ground_force_vz"]);
    assert!(forces.contains("nRows=30\n") && forces.contains("inDegrees=no\n") && header.len() == 33, "{header:?}");
    assert_eq!(summary["quality"]["collapses"], serde_json::json!([]), "{summary}");
    assert!(summary["quality"]["median_iou"]["C1"].as_f64().unwrap() > 0.5, "{summary}");
    // The noise trained on the walk, per DOF: the root moves a few mm a frame beyond what the
    // prior predicts, an angle a few hundredths of a radian (each at least the floor).
    let provenance: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("provenance.json")).unwrap()).unwrap();
    let sigma = provenance["noise_sigma"].as_object().unwrap();
    assert_eq!(sigma.len(), body::DOF_COUNT);
    let (root, knee) = (sigma["root_tx"].as_f64().unwrap(), sigma["lknee_y"].as_f64().unwrap());
    assert!((track::MIN_SIGMA..0.05).contains(&root) && (track::MIN_SIGMA..0.5).contains(&knee), "{sigma:?}");
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    for needle in ["time (s)", "silhouette overlap (IoU)", "knee flexion (°)", "Vertical ground reaction", "viewer-canvas", "02_02.amc", "the sequence's ground truth at its first frame", "Noise σ per frame", "&quot;particles&quot;: 100"] {
        assert!(report.contains(needle), "the report lacks {needle}");
    }
}

/// The captured walk rendered in 4 views into `root/walk4`: its motion and the sequence.
fn rendered_walk(root: &Path) -> (PathBuf, PathBuf) {
    let motion = captured_walk(root);
    let sequence = root.join("walk4");
    json(&dynatrack(&["synth", "--motion", motion.to_str().unwrap(), "--rig", "ring4", "--out", sequence.to_str().unwrap(), "--json"]));
    (motion, sequence)
}

#[test]
fn a_lost_track_is_warned_of_and_eval_takes_the_recorded_scene() {
    let root = temp_dir("lost");
    let (motion, sequence) = rendered_walk(&root);
    // Started 2 m beside the person, the estimate never meets the silhouettes.
    let mut value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&motion).unwrap()).unwrap();
    for frame in value["frames"].as_array_mut().unwrap() {
        frame[1] = (frame[1].as_f64().unwrap() + 2.0).into();
    }
    let away = root.join("away.motion.json");
    std::fs::write(&away, value.to_string()).unwrap();
    let out = root.join("out");
    let track = |json_flag: bool| {
        let mut args = vec!["track", sequence.to_str().unwrap(), "--prior", "smooth", "--particles", "20", "--init", away.to_str().unwrap(), "--overlay-every", "0", "--out", out.to_str().unwrap()];
        if json_flag {
            args.push("--json");
        }
        dynatrack(&args)
    };
    let summary = json(&track(true));
    let collapses = summary["quality"]["collapses"].as_array().unwrap();
    assert_eq!(collapses.len(), 4, "every view lost: {summary}");
    assert_eq!(collapses[0]["first_frame"], 0, "{summary}");
    let text = String::from_utf8_lossy(&track(false).stdout).into_owned();
    assert!(text.contains("warning: the track may be lost: view C1"), "{text}");
    assert!(std::fs::read_to_string(out.join("report.html")).unwrap().contains("class=\"warning\""));
    let truth = sequence.join("truth.motion.json");
    let eval = json(&dynatrack(&["eval", out.to_str().unwrap(), "--truth", truth.to_str().unwrap(), "--json"]));
    assert!(eval["scene_from"].as_str().unwrap().contains("provenance.json"), "{eval}");
    let eval = json(&dynatrack(&["eval", out.join("track.motion.json").to_str().unwrap(), "--truth", truth.to_str().unwrap(), "--json"]));
    assert!(eval["scene_from"].as_str().unwrap().contains("the sequence"), "{eval}");
}

#[test]
fn settings_given_with_set_reach_the_tracker_and_the_named_options_win() {
    let root = temp_dir("set");
    let (_, sequence) = rendered_walk(&root);
    let out = root.join("out");
    let set = ["--set", "likelihood.temperature=0.1", "--set", "prior=smooth", "--set", "particles=50", "--set", "regression.k=6"];
    let mut args = vec!["track", sequence.to_str().unwrap(), "--particles", "20", "--overlay-every", "0", "--out", out.to_str().unwrap(), "--json"];
    args.extend(set);
    let config = json(&dynatrack(&args))["config"].clone();
    assert_eq!((config["likelihood"]["temperature"].as_f64(), config["prior"].as_str()), (Some(0.1), Some("smooth")), "{config}");
    assert_eq!((config["particles"].as_u64(), config["regression"]["k"].as_u64()), (Some(20), Some(6)), "{config}");
}

#[test]
fn the_report_loads_in_headless_chromium_with_its_3d_view_drawn() {
    let root = temp_dir("chromium");
    let (_, sequence) = rendered_walk(&root);
    let out = root.join("out");
    json(&dynatrack(&["track", sequence.to_str().unwrap(), "--prior", "smooth", "--particles", "20", "--overlay-every", "0", "--out", out.to_str().unwrap(), "--json"]));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/check-report-chromium.sh");
    let output = Command::new("bash").arg(&script).arg(out.join("report.html")).arg(root.join("report.png")).output().unwrap();
    if output.status.code() == Some(2) {
        // scripts/test.sh says so in its summary line.
        eprintln!("skipped: chromium not found");
        return;
    }
    assert!(output.status.success(), "{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
}

#[test]
fn eval_reports_a_known_shift_exactly() {
    let root = temp_dir("eval");
    let truth = captured_walk(&root);
    let csv = root.join("walk.joints.csv");
    assert!(dynatrack(&["export", truth.to_str().unwrap(), "--csv", csv.to_str().unwrap()]).status.success());
    let c3d = root.join("walk.c3d");
    assert!(dynatrack(&["export", truth.to_str().unwrap(), "--c3d", c3d.to_str().unwrap()]).status.success());
    // The same walk moved 30 mm forward and 40 mm sideways: every marker is 50 mm off, and
    // nothing is off relative to the pelvis.
    let mut value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    for frame in value["frames"].as_array_mut().unwrap() {
        frame[0] = (frame[0].as_f64().unwrap() + 0.03).into();
        frame[1] = (frame[1].as_f64().unwrap() + 0.04).into();
    }
    let shifted = root.join("shifted.motion.json");
    std::fs::write(&shifted, value.to_string()).unwrap();
    for truth in [&truth, &csv, &c3d] {
        let summary = json(&dynatrack(&["eval", shifted.to_str().unwrap(), "--truth", truth.to_str().unwrap(), "--json"]));
        let field = |metric: &str, stat: &str| summary[metric][stat].as_f64().unwrap();
        // The CSV holds the markers to the micrometre, the C3D as 32-bit floats; the motion is exact.
        assert!((field("abs_mm", "mean") - 50.0).abs() < 1e-2 && field("abs_mm", "std") < 1e-2, "{summary}");
        assert!(field("rel_mm", "mean") < 1e-2, "{summary}");
    }
}

#[test]
fn a_rerun_replaces_its_own_folder_and_nothing_else() {
    let root = temp_dir("rerun");
    let motion = root.join("m.motion.json");
    assert!(dynatrack(&["simulate", "--seconds", "0.1", "--fps", "30", "--out", motion.to_str().unwrap()]).status.success());
    let out = root.join("seq");
    let synth = || dynatrack(&["synth", "--motion", motion.to_str().unwrap(), "--rig", "mono", "--out", out.to_str().unwrap()]);
    assert!(synth().status.success());
    assert!(out.join(".dynatrack-output").is_file());
    // A second run replaces the folder it wrote; no staging folder is left beside it.
    std::fs::remove_file(out.join("C1/000000.png")).unwrap();
    assert!(synth().status.success());
    assert!(out.join("C1/000000.png").is_file());
    let names: Vec<String> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // A file the user put there stops the next run, and stays.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    assert_one_line_error(&synth(), "did not write");
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
}

#[test]
fn an_interrupted_command_removes_its_staging_and_exits_non_zero() {
    for signal in ["INT", "TERM"] {
        let root = temp_dir(&format!("interrupt-{signal}"));
        let out = root.join("long.motion.json");
        // An hour of simulation: far longer than the test waits.
        let child = Command::new(env!("CARGO_BIN_EXE_dynatrack"))
            .args(["simulate", "--seconds", "3600", "--out", out.to_str().unwrap()])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // The staging file appears when the output is declared, before the simulation.
        let started = std::time::Instant::now();
        while folder_is_empty(&root) && started.elapsed() < std::time::Duration::from_secs(10) {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        assert!(!folder_is_empty(&root), "no staging file appeared");
        let status = Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
        assert!(status.success());
        let output = child.wait_with_output().unwrap();
        assert_eq!(output.status.code(), Some(130), "SIG{signal}");
        assert_one_line_error(&output, "interrupted");
        assert!(folder_is_empty(&root), "the SIG{signal} run left {:?}", std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().path()).collect::<Vec<_>>());
    }
}

#[test]
fn two_runs_on_one_output_never_mix() {
    let root = temp_dir("two-runs");
    let motion = root.join("m.motion.json");
    assert!(dynatrack(&["simulate", "--seconds", "0.3", "--fps", "30", "--out", motion.to_str().unwrap()]).status.success());
    let out = root.join("seq");
    let run = |seed: &str| {
        Command::new(env!("CARGO_BIN_EXE_dynatrack"))
            .args(["synth", "--motion", motion.to_str().unwrap(), "--rig", "ring4", "--noise", "high", "--seed", seed, "--out", out.to_str().unwrap()])
            .output()
            .unwrap()
    };
    let (a, b) = std::thread::scope(|scope| {
        let a = scope.spawn(|| run("1"));
        let b = scope.spawn(|| run("2"));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert!(a.status.success() || b.status.success());
    // The folder is one run's, whole: its marker lists exactly what is in it, and it loads.
    let marker: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join(".dynatrack-output")).unwrap()).unwrap();
    let listed = marker["entries"].as_array().unwrap().len();
    let mut found = 0;
    let mut pending = vec![out.clone()];
    while let Some(dir) = pending.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path.clone());
            }
            found += 1;
        }
    }
    assert_eq!(found, listed + 1);
    assert!(vision::Sequence::load(&out).is_ok());
    // Nothing staged is left beside it.
    assert_eq!(std::fs::read_dir(&root).unwrap().count(), 2);
}

#[test]
#[ignore = "needs the shared data"]
fn sequence_from_the_pose2sim_videos_is_one_the_tracker_reads() {
    let data = testdata::shared_data("real/pose2sim-4view-video").join("real/pose2sim-4view-video");
    let dir = temp_dir("sequence");
    let out = dir.join("seq");
    let videos: Vec<String> = (1..=4).map(|c| data.join(format!("videos/cam0{c}.mp4")).display().to_string()).collect();
    let calib = data.join("calibration/Calib.qca.txt").display().to_string();
    let mut args = vec!["sequence", "--videos"];
    args.extend(videos.iter().map(String::as_str));
    args.extend(["--calib", &calib, "--frames", "20:30", "--fps", "30", "--offsets", "0,0,2,0", "--out", out.to_str().unwrap(), "--json"]);
    let summary = json(&dynatrack(&args));
    assert_eq!(summary["frames"], 5, "{summary}");
    assert_eq!(summary["floor"]["source"], "calibration");
    let lowest = summary["floor"]["lowest_foot_m"].as_f64().unwrap();
    assert!(lowest.abs() < 0.1, "the calibration's floor is the lab's: lowest feet at {lowest} m");
    for (v, view) in summary["views"].as_array().unwrap().iter().enumerate() {
        assert_eq!(view["frames_without_person"], 0);
        assert_eq!(view["cropped_from_calibration"], v < 2, "cam01 and cam02 are 1080 px wide, calibrated at 1088");
    }
    let sequence = vision::Sequence::load(&out).unwrap();
    assert_eq!((sequence.len(), sequence.views.len()), (5, 4));
    assert!((sequence.views[2].time_offset_s - 2.0 / 60.0).abs() < 1e-12);
    assert!((sequence.times_s[1] - 2.0 / 60.0).abs() < 1e-12, "every second frame at 60 fps");
    let keypoints = sequence.keypoints().unwrap().unwrap();
    let masks = sequence.masks(0).unwrap();
    for (track, mask) in keypoints.iter().zip(&masks) {
        let hip = track[0].as_ref().unwrap()[23];
        assert!(mask.get(hip.x.round() as u32, hip.y.round() as u32), "the left hip is inside the person's mask");
    }
    // The recorded images are kept for the overlays, and nothing observed but not kept.
    for (v, camera) in sequence.cameras.iter().enumerate() {
        let image = sequence.image(v, 4).unwrap().expect("the sequence keeps its images");
        assert_eq!((image.width(), image.height()), (camera.width, camera.height));
    }
    assert!(!out.join("observed").exists());
    // Tracked with no start given (from the keypoints), the figure is drawn over the video.
    let tracked = dir.join("track");
    let summary = json(&dynatrack(&["track", out.to_str().unwrap(), "--prior", "smooth", "--particles", "20", "--overlay-every", "2", "--out", tracked.to_str().unwrap(), "--json"]));
    assert!(summary["reprojection_px"]["mean"].as_f64().unwrap() < 60.0, "{summary}");
    let montage = image::open(tracked.join("overlays/montage.png")).unwrap();
    assert_eq!(montage.height(), 4 * (320 + 4), "a row of tiles per view");
    let overlay = image::open(tracked.join("overlays/cam03_000002.jpg")).unwrap().to_rgb8();
    // JPEG moves colours a little: the skeleton's yellow within a few levels.
    let yellow = overlay.pixels().filter(|p| p.0[0] > 230 && (200..240).contains(&p.0[1]) && p.0[2] < 40).count();
    assert!(yellow > 1000, "the skeleton is drawn over the video ({yellow} px)");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_closed_standard_output_ends_the_command_quietly() {
    let root = temp_dir("closed-stdout");
    let out = root.join("figure.json");
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let output = Command::new(env!("CARGO_BIN_EXE_dynatrack"))
        .args(["figure", "--json", "--out", out.to_str().unwrap()])
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    // A shell's code for SIGPIPE, nothing on stderr (no panic), and the file, written before the
    // summary, is there whole.
    assert_eq!(output.status.code(), Some(dynatrack::output::CLOSED_STDOUT_EXIT), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(output.stderr.is_empty(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&out).unwrap()).is_ok());
    assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1);
}
