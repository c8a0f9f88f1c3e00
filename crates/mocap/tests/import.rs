//! Importing real motion capture (the repository's fixtures, and every file of the shared data),
//! and round trips through the writers (BVH, joint-track CSV, C3D).

use mocap::{import, write_bvh, write_c3d, write_tracks, ImportOptions, LengthUnit, Motion, Tracks};
use std::path::PathBuf;
use testdata::fixture;

fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynatrack-mocap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn quiet(_: usize, _: usize) {}

/// Imports a fixture with the default options.
fn import_fixture(path: &str) -> mocap::Imported {
    import(&fixture(path), &ImportOptions::default(), quiet).unwrap_or_else(|e| panic!("{e}"))
}

/// Mean fit error allowed on the fixtures, mm: measured 8.3-11.9 mm (our 13 segments cannot
/// follow CMU's split spine and toes exactly).
const FIXTURE_FIT_MM: f64 = 15.0;

/// Mean fit error allowed on any CMU-skeleton file of the shared data, mm: measured 9.5-16.7 mm,
/// and 24.4 mm on the karate kata 135_06 (arms far from our shoulder geometry).
const SHARED_FIT_MM: f64 = 25.0;

/// Checks what every CMU-skeleton import must give: a close fit (the figure's joints within
/// `bound_mm` of the skeleton's on average) and a figure as tall as the source skeleton, or, where
/// the skeleton's head was a placeholder that the figure replaced, taller by at most an adult's head.
fn assert_fits(name: &str, imported: &mocap::Imported, bound_mm: f64) {
    assert!(imported.fit_error.mean < bound_mm, "{name}: mean fit error {:.1} mm", imported.fit_error.mean);
    let (figure, source) = (imported.motion.figure().height_m(), imported.source_height_m);
    let taller = if head_replaced(imported) { 0.0..0.3 } else { -0.10..0.10 };
    assert!(taller.contains(&(figure - source)), "{name}: figure {figure:.2} m, skeleton {source:.2} m");
}

/// Whether the import replaced the source skeleton's placeholder head (and warned so).
fn head_replaced(imported: &mocap::Imported) -> bool {
    imported.warnings.iter().any(|w| w.contains("shorter than an adult's"))
}

#[test]
fn cmu_asf_amc_fixtures_fit_with_realistic_speeds() {
    for (take, speeds) in [("02_01", 1.1..=1.3), ("02_02", 1.5..=1.75), ("02_03", 2.4..=2.8)] {
        let imported = import_fixture(&format!("mocap/cmu-asfamc/02/{take}.amc"));
        assert_fits(take, &imported, FIXTURE_FIT_MM);
        assert_eq!(imported.motion.fps(), mocap::CMU_AMC_FPS);
        assert!((imported.metres_per_unit - LengthUnit::Cmu.metres()).abs() < 1e-12, "{take}: the ASF states CMU units");
        // CMU's walks are 1.2 and 1.6 m/s and its run 2.6 m/s (the data's README): a unit or an
        // axis wrong would be off by a factor (inches for CMU units: 2.2 times slower).
        let speed = imported.motion.mean_horizontal_speed_m_s();
        assert!(speeds.contains(&speed), "{take} at {speed:.2} m/s");
    }
}

/// Per frame whose lowest sole point is within 1 cm of the lowest (on the floor), the root's
/// horizontal travel from the start, m, and that point's height, m.
fn floor_points(motion: &Motion) -> Vec<(f64, f64)> {
    let figure = motion.figure();
    let start = motion.frames()[0];
    let lowest: Vec<(f64, f64)> = motion
        .frames()
        .iter()
        .map(|q| {
            let markers = figure.marker_positions(q);
            let low = body::markers::SOLES.as_flattened().iter().map(|&m| markers[m].z).fold(f64::INFINITY, f64::min);
            ((q[0] - start[0]).hypot(q[1] - start[1]), low)
        })
        .collect();
    let floor = lowest.iter().map(|&(_, z)| z).fold(f64::INFINITY, f64::min);
    lowest.into_iter().filter(|&(_, z)| z < floor + 0.01).collect()
}

#[test]
fn a_capture_whose_floor_is_tilted_is_levelled() {
    // CMU subject 2's floor rises about 15 mm per metre walked against the capture's vertical
    // axis: imported level, 02_01's stance feet were 5 cm higher at the end of its 3.4 m than at
    // the start (measured on the shared data's whole take).
    for take in ["02_01", "02_02", "02_03"] {
        let imported = import_fixture(&format!("mocap/cmu-asfamc/02/{take}.amc"));
        let tilt_deg: f64 = imported
            .warnings
            .iter()
            .find_map(|w| w.split("levelled a floor tilted by ").nth(1)?.split('°').next()?.parse().ok())
            .unwrap_or_else(|| panic!("{take}: not levelled: {:?}", imported.warnings));
        assert!((0.6..1.3).contains(&tilt_deg), "{take}: tilted by {tilt_deg}°");
        let motion = &imported.motion;
        let plane = mocap::floor_plane(motion.figure(), motion.frames());
        assert!(plane.tilt_rad().to_degrees() < 0.1, "{take}: still tilted by {:.2}°", plane.tilt_rad().to_degrees());
        // The feet on the floor at the start and at the end of the take are at one height.
        let points = floor_points(motion);
        let travel = points.iter().map(|&(d, _)| d).fold(0.0, f64::max);
        let mean_height = |range: std::ops::Range<f64>| {
            let heights: Vec<f64> = points.iter().filter(|(d, _)| range.contains(d)).map(|&(_, z)| z).collect();
            heights.iter().sum::<f64>() / heights.len() as f64
        };
        let (first, last) = (mean_height(0.0..travel / 3.0), mean_height(2.0 * travel / 3.0..travel + 1.0));
        assert!((last - first).abs() < 0.004, "{take}: the floor {:.1} mm higher at the end of {travel:.1} m", 1000.0 * (last - first));
        assert!(mocap::floor_height_m(motion.figure(), motion.frames()).abs() < 1e-9, "{take}: the floor is at z = 0");
    }
    // A capture on a level floor stays nearly as it was (SNU's retargeted subject 16: 0.1-0.2°).
    let level = import_fixture("mocap/bvh/16_15_snu.bvh");
    let plane = mocap::floor_plane(level.motion.figure(), level.motion.frames());
    assert!(plane.tilt_rad().to_degrees() < 0.3, "16_15: tilted by {:.2}°", plane.tilt_rad().to_degrees());
}

#[test]
fn foreign_bvh_fixtures_detect_their_units_and_fit() {
    // A cgspeed conversion (CMU units, ZYX order, 120 Hz) and a course's retargeting of the same
    // subject to another skeleton (centimetres, ZXY order, 30 Hz; its wrist joint is `lhand`,
    // a built-in name), both walks.
    let cases = [("16_11.bvh", None::<&str>, LengthUnit::Cmu, 120.0), ("16_15_snu.bvh", None, LengthUnit::Centimetres, 30.0)];
    for (file, mapping, unit, fps) in cases {
        let options = ImportOptions { mapping: mapping.map(|m| fixture(&format!("mocap/bvh/{m}"))), ..ImportOptions::default() };
        let imported = import(&fixture(&format!("mocap/bvh/{file}")), &options, quiet).unwrap_or_else(|e| panic!("{e}"));
        assert!((imported.metres_per_unit - unit.metres()).abs() < 1e-12, "{file}: {} m per unit", imported.metres_per_unit);
        assert!(imported.warnings.iter().any(|w| w.contains(&format!("`{}`", unit.name()))), "{file}: {:?}", imported.warnings);
        assert!((imported.motion.fps() - fps).abs() < 0.01, "{file}: {} fps", imported.motion.fps());
        assert_fits(file, &imported, FIXTURE_FIT_MM);
        let speed = imported.motion.mean_horizontal_speed_m_s();
        assert!((0.9..=1.9).contains(&speed), "{file}: a walk at {speed:.2} m/s");
        // Both heads are an adult's: the course's skeleton ends its head 5 cm above the neck, a
        // placeholder that the figure replaces (and says so).
        let head = imported.motion.figure().dimensions().head_length_m;
        assert!((0.18..=0.30).contains(&head), "{file}: head {head:.3} m");
        assert_eq!(head_replaced(&imported), file == "16_15_snu.bvh", "{file}: {:?}", imported.warnings);
    }
}

#[test]
fn deepmimic_fixture_imports_and_a_bad_frame_is_named() {
    let path = fixture("mocap/deepmimic/motions/humanoid3d_walk.txt");
    let imported = import(&path, &ImportOptions::default(), quiet).unwrap_or_else(|e| panic!("{e}"));
    let speed = imported.motion.mean_horizontal_speed_m_s();
    assert_eq!(imported.motion.len(), 10);
    assert!((0.8..=1.3).contains(&speed), "walk at {speed:.2} m/s");
    assert!(imported.fit_error.mean < 15.0, "mean fit error {:.1} mm", imported.fit_error.mean);
    assert!((imported.motion.fps() - 30.0).abs() < 0.01);
    assert!((1.5..=1.75).contains(&imported.motion.figure().height_m()), "figure {:.2} m", imported.motion.figure().height_m());
    // A frame with a number missing names the file and the frame.
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    json["Frames"][3].as_array_mut().unwrap().pop();
    let bad = temp_path("humanoid3d_bad.txt");
    std::fs::write(&bad, json.to_string()).unwrap();
    let options = ImportOptions { skeleton: Some(fixture("mocap/deepmimic/characters/humanoid3d.txt")), ..ImportOptions::default() };
    let err = import(&bad, &options, quiet).unwrap_err().to_string();
    assert!(err.contains("humanoid3d_bad.txt") && err.contains("frame 3"), "{err}");
}

#[test]
#[ignore = "needs the shared data"]
fn every_shared_mocap_file_imports_and_fits() {
    let data = testdata::shared_data("mocap");
    let mut files: Vec<PathBuf> = Vec::new();
    // Every skeleton naming of the shared data (the Daz-named files' head top comes from the eyes).
    let folders = ["mocap/bvh", "mocap/cmu-asfamc/01", "mocap/cmu-asfamc/02", "mocap/cmu-asfamc/03", "mocap/cmu-asfamc/135", "mocap/more-cmu/06", "mocap/more-cmu/08", "mocap/more-cmu/16", "mocap/more-cmu/16-snu-30fps"];
    for sub in folders {
        for entry in std::fs::read_dir(data.join(sub)).unwrap() {
            let path = entry.unwrap().path();
            if matches!(path.extension().and_then(|e| e.to_str()), Some("bvh" | "amc")) {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 35, "found only {} files", files.len());
    for path in files {
        let imported = import(&path, &ImportOptions::default(), quiet).unwrap_or_else(|e| panic!("{e}"));
        let name = path.display().to_string();
        if name.ends_with("_daz.bvh") {
            // The head from the base of the neck to the top placed from the eyes: an adult's.
            let head = imported.motion.figure().dimensions().head_length_m;
            assert!((0.20..=0.28).contains(&head), "{name}: head {head:.3} m");
        }
        if path.ends_with("Boxing_Toes.bvh") {
            let (figure, source) = (imported.motion.figure().height_m(), imported.source_height_m);
            assert!((figure - source).abs() < 0.10, "{name}: figure {figure:.2} m, skeleton {source:.2} m");
        } else {
            assert_fits(&name, &imported, SHARED_FIT_MM);
        }
    }
}

#[test]
#[ignore = "needs the shared data"]
fn whole_deepmimic_cycles_have_realistic_speeds() {
    let motions = testdata::shared_data("mocap").join("mocap/deepmimic/motions");
    for (name, speeds) in [("walk", 0.8..=1.3), ("jog", 2.2..=3.2), ("run", 3.0..=4.5)] {
        let imported = import(&motions.join(format!("humanoid3d_{name}.txt")), &ImportOptions::default(), quiet).unwrap_or_else(|e| panic!("{e}"));
        let speed = imported.motion.mean_horizontal_speed_m_s();
        assert!(speeds.contains(&speed), "{name} at {speed:.2} m/s");
        assert!(imported.fit_error.mean < 15.0, "{name}: mean fit error {:.1} mm", imported.fit_error.mean);
    }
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

fn walk_sample() -> Motion {
    let options = ImportOptions { fps: Some(30.0), ..ImportOptions::default() };
    import(&fixture("mocap/cmu-asfamc/02/02_01.amc"), &options, quiet).unwrap().motion
}

#[test]
fn bvh_round_trip_keeps_the_markers() {
    let motion = walk_sample();
    let path = temp_path("walk.bvh");
    std::fs::write(&path, write_bvh(&motion)).unwrap();
    let back = import(&path, &ImportOptions::default(), quiet).unwrap();
    let difference = marker_difference(&motion, &back.motion);
    assert!(difference < 0.001, "markers differ by {:.2} mm", difference * 1000.0);
    assert_eq!(back.motion.fps(), motion.fps());
}

#[test]
fn csv_round_trip_keeps_the_markers() {
    let motion = walk_sample();
    let path = temp_path("walk.joints.csv");
    std::fs::write(&path, write_tracks(&motion)).unwrap();
    let back = import(&path, &ImportOptions::default(), quiet).unwrap();
    assert!(back.fit_error.max < 1.0, "fit error {:?}", back.fit_error);
    let difference = marker_difference(&motion, &back.motion);
    assert!(difference < 0.001, "markers differ by {:.2} mm", difference * 1000.0);
}

#[test]
fn c3d_round_trip_keeps_the_markers() {
    let motion = walk_sample();
    let path = temp_path("walk.c3d");
    std::fs::write(&path, write_c3d(&Tracks::of_motion(&motion)).unwrap()).unwrap();
    let back = import(&path, &ImportOptions::default(), quiet).unwrap();
    // 32-bit floats in millimetres hold the markers to about 0.1 µm; the toe and heel markers
    // the C3D adds make the feet's dimensions part of the fit (measured: mean 0.08 mm, max 1.9 mm).
    assert!(back.fit_error.mean < 0.5 && back.fit_error.max < 3.0, "fit error {:?}", back.fit_error);
    let difference = marker_difference(&motion, &back.motion);
    assert!(difference < 0.003, "markers differ by {:.2} mm", difference * 1000.0);
    assert_eq!(back.motion.fps(), motion.fps());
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

    let amc = temp_path("02_99.amc");
    std::fs::write(&amc, ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\ntail 1 2 3\n").unwrap();
    let options = ImportOptions { skeleton: Some(fixture("mocap/cmu-asfamc/02/02.asf")), ..ImportOptions::default() };
    let err = import(&amc, &options, quiet).unwrap_err().to_string();
    assert!(err.contains("02_99.amc") && err.contains("line 5") && err.contains("tail"), "{err}");
}
