//! The files other tools open, checked against those tools' rules: BVH's channel layout as
//! Blender, MotionBuilder and assimp import it; OpenSim's `.trc` and `.mot` headers and columns,
//! and the same files read by OpenSim itself (the `opensim` Python package, through
//! `scripts/read-opensim.py`); C3D read back by independent readers (ezc3d and the `c3d`
//! package, through `scripts/read-c3d.py`). A check whose Python package is not installed is
//! skipped with a message saying what to install.

use body::markers::{EVAL_MARKER_NAMES, FOOT_MARKER_NAMES, MARKER_COUNT};
use body::DOF_NAMES;
use mocap::{import, write_bvh, write_c3d, write_mot, write_trc, ImportOptions, Motion, Tracks};
use std::path::PathBuf;
use testdata::fixture;

fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynatrack-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A second of CMU's walk 02_01 at 30 fps.
fn walk() -> Motion {
    let options = ImportOptions { fps: Some(30.0), ..ImportOptions::default() };
    let motion = import(&fixture("mocap/cmu-asfamc/02/02_01.amc"), &options, |_, _| {}).unwrap().motion;
    Motion::new(motion.figure().clone(), motion.fps(), motion.frames()[..31].to_vec()).unwrap()
}

/// One joint of a BVH hierarchy as an importer sees it.
struct BvhJoint {
    name: String,
    root: bool,
    channels: Vec<String>,
}

/// Reads a BVH hierarchy and motion independently of dynatrack's reader, enforcing the layout
/// that Blender's importer (`import_bvh.py`), MotionBuilder and assimp accept: `ROOT` first
/// with 6 channels, 3 positions then 3 rotations; every `JOINT` with 0 or 3 channels, all
/// rotations; channel names among the six, each axis once; `Frames:` equal to the rows, each row
/// with one number per channel. Returns the joints, the frame time and the rows.
fn check_bvh_layout(text: &str) -> (Vec<BvhJoint>, f64, Vec<Vec<f64>>) {
    const POSITIONS: [&str; 3] = ["Xposition", "Yposition", "Zposition"];
    const ROTATIONS: [&str; 3] = ["Xrotation", "Yrotation", "Zrotation"];
    let (hierarchy, motion) = text.split_once("\nMOTION\n").expect("a MOTION section");
    let mut words = hierarchy.split_whitespace().peekable();
    assert_eq!(words.next(), Some("HIERARCHY"));
    let mut joints: Vec<BvhJoint> = Vec::new();
    let mut depth = 0i32;
    while let Some(word) = words.next() {
        match word {
            "ROOT" | "JOINT" => {
                assert_eq!(word == "ROOT", joints.is_empty(), "ROOT must come first and only once");
                let name = words.next().unwrap().to_string();
                assert_eq!(words.next(), Some("{"));
                depth += 1;
                assert_eq!(words.next(), Some("OFFSET"), "{name}");
                for _ in 0..3 {
                    words.next().unwrap().parse::<f64>().unwrap();
                }
                assert_eq!(words.next(), Some("CHANNELS"), "{name}");
                let count: usize = words.next().unwrap().parse().unwrap();
                let channels: Vec<String> = (0..count).map(|_| words.next().unwrap().to_string()).collect();
                let root = word == "ROOT";
                if root {
                    assert_eq!(count, 6, "the root {name} has {count} channels");
                    let mut positions: Vec<&str> = channels[..3].iter().map(String::as_str).collect();
                    positions.sort();
                    assert_eq!(positions, POSITIONS, "the root's first 3 channels");
                } else {
                    assert!(count == 0 || count == 3, "joint {name} has {count} channels: importers take 0 or 3");
                }
                let mut rotations: Vec<&str> = channels[channels.len().saturating_sub(3)..].iter().map(String::as_str).collect();
                rotations.sort();
                if count > 0 {
                    assert_eq!(rotations, ROTATIONS, "{name}: rotation channels {channels:?}");
                }
                joints.push(BvhJoint { name, root, channels });
            }
            "End" => {
                assert_eq!(words.next(), Some("Site"));
                assert_eq!(words.next(), Some("{"));
                assert_eq!(words.next(), Some("OFFSET"));
                for _ in 0..3 {
                    words.next().unwrap().parse::<f64>().unwrap();
                }
                assert_eq!(words.next(), Some("}"));
            }
            "}" => depth -= 1,
            other => panic!("unexpected `{other}` in the hierarchy"),
        }
    }
    assert_eq!(depth, 0, "unbalanced braces");
    let mut lines = motion.lines();
    let frames: usize = lines.next().unwrap().strip_prefix("Frames: ").expect("`Frames: N`").trim().parse().unwrap();
    let frame_time: f64 = lines.next().unwrap().strip_prefix("Frame Time: ").expect("`Frame Time: T`").trim().parse().unwrap();
    let channels: usize = joints.iter().map(|j| j.channels.len()).sum();
    let rows: Vec<Vec<f64>> = lines.filter(|l| !l.trim().is_empty()).map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), frames, "`Frames: {frames}` but {} rows", rows.len());
    assert!(rows.iter().all(|r| r.len() == channels), "a row without {channels} values");
    (joints, frame_time, rows)
}

#[test]
fn written_bvh_follows_the_importers_channel_layout() {
    let motion = walk();
    let (joints, frame_time, rows) = check_bvh_layout(&write_bvh(&motion));
    assert!(joints[0].root && joints[0].name == "pelvis");
    assert_eq!(joints.len(), 17, "13 segments, 2 feet, 2 hands");
    assert!(joints.iter().all(|j| j.channels.len() == if j.root { 6 } else { 3 }));
    assert_eq!(rows.len(), motion.len());
    assert!((frame_time - 1.0 / motion.fps()).abs() < 1e-8, "frame time {frame_time}");
    // The pelvis height is the root's Yposition (y up).
    let y = joints[0].channels.iter().position(|c| c == "Yposition").unwrap();
    assert!((rows[0][y] - motion.frames()[0][2]).abs() < 1e-6);
    // The padded channels of a hinge are zero in every frame: the knee's only DOF is its first.
    let offset: usize = joints.iter().take_while(|j| j.name != "l_shank").map(|j| j.channels.len()).sum();
    assert!(rows.iter().all(|r| r[offset + 1] == 0.0 && r[offset + 2] == 0.0));
    assert!(rows.iter().any(|r| r[offset] != 0.0));
}

#[test]
fn trc_follows_opensims_header_and_axes() {
    let motion = walk();
    let text = write_trc(&Tracks::of_motion(&motion), "walk.trc");
    let lines: Vec<Vec<&str>> = text.lines().map(|l| l.split('\t').collect()).collect();
    assert_eq!(lines[0], ["PathFileType", "4", "(X/Y/Z)", "walk.trc"]);
    assert_eq!(lines[1], ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"]);
    let value = |k: usize| lines[2][k].parse::<f64>().unwrap();
    assert!((value(0) - 30.0).abs() < 1e-6 && (value(1) - 30.0).abs() < 1e-6 && (value(5) - 30.0).abs() < 1e-6);
    assert_eq!((value(2) as usize, value(3) as usize, lines[2][4], value(6), value(7) as usize), (31, MARKER_COUNT, "mm", 1.0, 31));
    // `Frame# Time name . . name . .`: each name over its X, Y, Z columns.
    assert_eq!(&lines[3][..2], ["Frame#", "Time"]);
    let names: Vec<&str> = EVAL_MARKER_NAMES.iter().chain(FOOT_MARKER_NAMES.iter()).copied().collect();
    for (k, name) in names.iter().enumerate() {
        assert_eq!(lines[3][2 + 3 * k], *name);
        assert_eq!(&lines[4][2 + 3 * k..5 + 3 * k], [format!("X{}", k + 1), format!("Y{}", k + 1), format!("Z{}", k + 1)]);
    }
    assert_eq!(lines[5], [""], "a blank line before the data");
    let data = &lines[6..];
    assert_eq!(data.len(), 31);
    let markers = motion.figure().marker_positions(&motion.frames()[10]);
    let row = &data[10];
    assert_eq!(row.len(), 2 + 3 * MARKER_COUNT);
    assert_eq!(row[0], "11");
    assert!((row[1].parse::<f64>().unwrap() - 10.0 / 30.0).abs() < 1e-6);
    // y up: X forward, Y up, Z to the right, in mm.
    let head = names.iter().position(|n| *n == "head").unwrap();
    let cell = |axis: usize| row[2 + 3 * head + axis].parse::<f64>().unwrap();
    let p = markers[head] * 1000.0;
    assert!((cell(0) - p.x).abs() < 1e-3 && (cell(1) - p.z).abs() < 1e-3 && (cell(2) + p.y).abs() < 1e-3);
}

#[test]
fn mot_follows_opensims_header_in_degrees() {
    let motion = walk();
    let text = write_mot(motion.frames(), &motion.times_s(), "walk");
    let (header, table) = text.split_once("endheader\n").expect("endheader");
    let header: Vec<&str> = header.lines().collect();
    assert_eq!(header, ["walk", "version=1", "nRows=31", &format!("nColumns={}", DOF_NAMES.len() + 1), "inDegrees=yes"]);
    let rows: Vec<Vec<&str>> = table.lines().map(|l| l.split('\t').collect()).collect();
    assert_eq!(rows[0][0], "time");
    assert_eq!(&rows[0][1..], DOF_NAMES);
    assert_eq!(rows.len() - 1, 31);
    let q = motion.frames()[5];
    let value = |name: &str| rows[6][1 + DOF_NAMES.iter().position(|n| *n == name).unwrap()].parse::<f64>().unwrap();
    assert!((rows[6][0].parse::<f64>().unwrap() - 5.0 / 30.0).abs() < 1e-6);
    assert!((value("root_tz") - q[2]).abs() < 1e-6, "translations in metres");
    assert!((value("lknee_y") - q[body::skeleton::dof_index("lknee_y").unwrap()].to_degrees()).abs() < 1e-5, "angles in degrees");
}

/// Runs one of the repository's Python readers (`scripts/NAME`) and parses the JSON it prints;
/// `None`, with a message, when Python or the reader's package is missing (its exit status 3).
fn python_reader(name: &str, args: &[&std::ffi::OsStr]) -> Option<serde_json::Value> {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts").join(name);
    match std::process::Command::new("python3").arg(&script).args(args).output() {
        Ok(output) if output.status.code() == Some(3) => {
            eprintln!("skipped the {name} check: {}", String::from_utf8_lossy(&output.stderr).trim());
            None
        }
        Ok(output) => {
            assert!(output.status.success(), "{name}: {}", String::from_utf8_lossy(&output.stderr));
            Some(serde_json::from_slice(&output.stdout).unwrap())
        }
        Err(e) => {
            eprintln!("skipped the {name} check: no python3 ({e})");
            None
        }
    }
}

#[test]
fn opensim_reads_the_trc_and_mot() {
    let motion = walk();
    let (trc, mot) = (temp_path("walk.trc"), temp_path("walk.mot"));
    let tracks = Tracks::of_motion(&motion);
    std::fs::write(&trc, write_trc(&tracks, "walk.trc")).unwrap();
    std::fs::write(&mot, write_mot(motion.frames(), &motion.times_s(), "walk")).unwrap();
    let Some(read) = python_reader("read-opensim.py", &[trc.as_os_str(), mot.as_os_str()]) else { return };
    let (t, m) = (&read["trc"], &read["mot"]);
    assert_eq!((t["rows"].as_u64(), t["markers"].as_u64()), (Some(31), Some(MARKER_COUNT as u64)));
    let labels: Vec<&str> = t["labels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
    assert_eq!(labels, tracks.names());
    assert_eq!((t["units"].as_str(), t["rate_hz"].as_f64()), (Some("mm"), Some(30.0)));
    // OpenSim's y up: the first frame's markers as (x, z, −y) in mm.
    for (point, expected) in t["first"].as_array().unwrap().iter().zip(&tracks.frames[0]) {
        let p: Vec<f64> = point.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let e = expected.unwrap() * 1000.0;
        assert!((p[0] - e.x).abs() < 1e-3 && (p[1] - e.z).abs() < 1e-3 && (p[2] + e.y).abs() < 1e-3, "{p:?} vs {e}");
    }
    assert_eq!(m["rows"].as_u64(), Some(31));
    assert_eq!(m["in_degrees"], true);
    let columns: Vec<&str> = m["labels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
    assert_eq!(columns, DOF_NAMES);
    let q = motion.frames()[0];
    for (dof, value) in m["first"].as_array().unwrap().iter().enumerate() {
        let expected = if body::skeleton::is_translation_dof(dof) { q[dof] } else { q[dof].to_degrees() };
        assert!((value.as_f64().unwrap() - expected).abs() < 1e-5, "{}: {value} vs {expected}", DOF_NAMES[dof]);
    }
    eprintln!("opensim: {} markers and {} coordinates × 31 frames as written", labels.len(), columns.len());
}

#[test]
fn c3d_reads_back_in_independent_readers() {
    let motion = walk();
    let tracks = Tracks::of_motion(&motion);
    let path = temp_path("walk.c3d");
    std::fs::write(&path, write_c3d(&tracks).unwrap()).unwrap();
    for reader in ["ezc3d", "c3d"] {
        let Some(read) = python_reader("read-c3d.py", &[path.as_os_str(), reader.as_ref()]) else { continue };
        let labels: Vec<&str> = read["labels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
        assert_eq!(labels, tracks.names(), "{reader}");
        assert_eq!(read["units"], "mm", "{reader}");
        assert!((read["rate_hz"].as_f64().unwrap() - 30.0).abs() < 1e-3, "{reader}");
        let frames = read["frames"].as_array().unwrap();
        assert_eq!(frames.len(), motion.len(), "{reader}");
        let mut worst: f64 = 0.0;
        for (frame, expected) in frames.iter().zip(&tracks.frames) {
            for (point, expected) in frame.as_array().unwrap().iter().zip(expected) {
                let p: Vec<f64> = point.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
                let e = expected.unwrap() * 1000.0;
                worst = worst.max((p[0] - e.x).abs().max((p[1] - e.y).abs()).max((p[2] - e.z).abs()));
            }
        }
        assert!(worst < 0.1, "{reader}: markers differ by {worst} mm");
        eprintln!("{reader}: {} markers × {} frames agree within {worst:.2e} mm", labels.len(), frames.len());
    }
}
