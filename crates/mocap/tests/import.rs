//! Importing the shared motion capture, and round trips through the writers.
//!
//! The shared data is found at `$DYNATRACK_DATA` or `../shared/data` beside the repository;
//! tests that need it say so and pass when it is absent.

use mocap::{import, write_bvh, write_tracks, ImportOptions, Motion};
use std::path::{Path, PathBuf};

fn data_dir() -> Option<PathBuf> {
    testdata::shared_data("mocap")
}

fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynatrack-mocap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn quiet(_: usize, _: usize) {}

#[test]
fn every_shared_mocap_file_imports_and_fits() {
    let Some(data) = data_dir() else { return };
    let mut files: Vec<PathBuf> = Vec::new();
    for sub in ["mocap/bvh", "mocap/cmu-asfamc/01", "mocap/cmu-asfamc/02", "mocap/cmu-asfamc/03", "mocap/cmu-asfamc/135"] {
        for entry in std::fs::read_dir(data.join(sub)).unwrap() {
            let path = entry.unwrap().path();
            if matches!(path.extension().and_then(|e| e.to_str()), Some("bvh" | "amc")) {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 14, "found only {} files", files.len());
    for path in files {
        let imported = import(&path, &ImportOptions::default(), quiet).unwrap_or_else(|e| panic!("{e}"));
        let cmu = path.extension().unwrap() == "amc" || !path.ends_with("Boxing_Toes.bvh");
        eprintln!("{}: fit {:.1} mm mean, {:.1} p95", path.display(), imported.fit_error.mean, imported.fit_error.p95);
        if cmu {
            assert!(imported.fit_error.mean < 25.0, "{}: mean fit error {:.1} mm", path.display(), imported.fit_error.mean);
        }
        assert!(
            (imported.motion.figure().height_m() - imported.source_height_m).abs() < 0.10,
            "{}: figure {:.2} m, skeleton {:.2} m",
            path.display(),
            imported.motion.figure().height_m(),
            imported.source_height_m
        );
    }
}

#[test]
fn cmu_walk_and_run_have_realistic_speeds() {
    let Some(data) = data_dir() else { return };
    let speed = |take: &str| {
        let imported = import(&data.join(format!("mocap/cmu-asfamc/02/{take}.amc")), &ImportOptions::default(), quiet).unwrap();
        imported.motion.mean_horizontal_speed_m_s()
    };
    let walk = speed("02_01");
    let run = speed("02_03");
    assert!((1.1..=1.3).contains(&walk), "walk at {walk:.2} m/s");
    assert!((2.4..=2.8).contains(&run), "run at {run:.2} m/s");
}

#[test]
fn deepmimic_motions_import_with_realistic_speeds() {
    let Some(data) = data_dir() else { return };
    let motions = data.join("mocap/deepmimic/motions");
    for (name, speeds) in [("walk", 0.8..=1.3), ("jog", 2.2..=3.2), ("run", 3.0..=4.5)] {
        let path = motions.join(format!("humanoid3d_{name}.txt"));
        let imported = import(&path, &ImportOptions::default(), quiet).unwrap_or_else(|e| panic!("{e}"));
        let speed = imported.motion.mean_horizontal_speed_m_s();
        eprintln!("{name}: {speed:.2} m/s, fit {:.1} mm mean", imported.fit_error.mean);
        assert!(speeds.contains(&speed), "{name} at {speed:.2} m/s");
        assert!(imported.fit_error.mean < 15.0, "{name}: mean fit error {:.1} mm", imported.fit_error.mean);
        assert!((imported.motion.fps() - 30.0).abs() < 0.01);
        assert!((1.5..=1.75).contains(&imported.motion.figure().height_m()), "{name}: figure {:.2} m", imported.motion.figure().height_m());
    }
    // A frame with a number missing names the file and the frame.
    let text = std::fs::read_to_string(motions.join("humanoid3d_walk.txt")).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["Frames"][3].as_array_mut().unwrap().pop();
    let bad = temp_path("humanoid3d_bad.txt");
    std::fs::write(&bad, json.to_string()).unwrap();
    let options = ImportOptions { skeleton: Some(data.join("mocap/deepmimic/characters/humanoid3d.txt")), ..ImportOptions::default() };
    let err = import(&bad, &options, quiet).unwrap_err().to_string();
    assert!(err.contains("humanoid3d_bad.txt") && err.contains("frame 3"), "{err}");
}

/// Largest distance between the 15 evaluation markers of two motions, frame by frame, m.
fn marker_difference(a: &Motion, b: &Motion) -> f64 {
    assert_eq!(a.len(), b.len());
    a.frames()
        .iter()
        .zip(b.frames())
        .map(|(qa, qb)| {
            let (ma, mb) = (a.figure().marker_positions(qa), b.figure().marker_positions(qb));
            ma.iter().zip(&mb).take(15).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn walk_sample(data: &Path) -> Motion {
    let options = ImportOptions { fps: Some(30.0), ..ImportOptions::default() };
    import(&data.join("mocap/cmu-asfamc/02/02_01.amc"), &options, quiet).unwrap().motion
}

#[test]
fn bvh_round_trip_keeps_the_markers() {
    let Some(data) = data_dir() else { return };
    let motion = walk_sample(&data);
    let path = temp_path("walk.bvh");
    std::fs::write(&path, write_bvh(&motion)).unwrap();
    let back = import(&path, &ImportOptions::default(), quiet).unwrap();
    let difference = marker_difference(&motion, &back.motion);
    assert!(difference < 0.001, "markers differ by {:.2} mm", difference * 1000.0);
    assert_eq!(back.motion.fps(), motion.fps());
}

#[test]
fn csv_round_trip_keeps_the_markers() {
    let Some(data) = data_dir() else { return };
    let motion = walk_sample(&data);
    let path = temp_path("walk.joints.csv");
    std::fs::write(&path, write_tracks(&motion)).unwrap();
    let back = import(&path, &ImportOptions::default(), quiet).unwrap();
    assert!(back.fit_error.max < 1.0, "fit error {:?}", back.fit_error);
    let difference = marker_difference(&motion, &back.motion);
    assert!(difference < 0.001, "markers differ by {:.2} mm", difference * 1000.0);
}

#[test]
fn bad_inputs_are_one_clear_error() {
    let bvh = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n End Site\n {\n OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 3\nFrame Time: 0.01\n";
    let truncated = temp_path("truncated.bvh");
    std::fs::write(&truncated, format!("{bvh}0 0 0 0 0 0\n0 0 0 0 0 0\n")).unwrap();
    let err = import(&truncated, &ImportOptions::default(), quiet).unwrap_err().to_string();
    assert!(err.contains("truncated.bvh") && err.contains("truncated"), "{err}");

    let wrong = temp_path("wrong-channels.bvh");
    std::fs::write(&wrong, format!("{bvh}0 0 0 0 0 0\n0 0 0 0 0\n0 0 0 0 0 0\n")).unwrap();
    let err = import(&wrong, &ImportOptions::default(), quiet).unwrap_err().to_string();
    assert!(err.contains("wrong-channels.bvh") && err.contains("line 15"), "{err}");

    let csv = temp_path("tracks.csv");
    std::fs::write(&csv, "frame,time_s,elbow_x,elbow_y,elbow_z\n0,0,1,2,3\n").unwrap();
    let err = import(&csv, &ImportOptions::default(), quiet).unwrap_err().to_string();
    assert!(err.contains("tracks.csv") && err.contains("elbow_x"), "{err}");

    if let Some(data) = data_dir() {
        let amc = temp_path("02_99.amc");
        std::fs::write(&amc, ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\ntail 1 2 3\n").unwrap();
        let options = ImportOptions { skeleton: Some(data.join("mocap/cmu-asfamc/02/02.asf")), ..ImportOptions::default() };
        let err = import(&amc, &options, quiet).unwrap_err().to_string();
        assert!(err.contains("02_99.amc") && err.contains("line 5") && err.contains("tail"), "{err}");
    }
}
