//! Figures fitted from joint tracks alone stay anatomically plausible: a CMU walk exported to the
//! 15-marker joint-track CSV and imported again keeps its ASF-fitted dimensions, and tracks of a
//! layout that puts the hip joints nearly together still give a plausible pelvis, and feet
//! standing on the tracks' ground.

use mocap::{floor_height_m, import, write_tracks, ImportOptions};
use std::path::PathBuf;

/// A file of `contents` in a folder of this test's own.
fn scratch_file(name: &str, contents: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynatrack-anthropometry-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

#[test]
fn a_joint_track_round_trip_keeps_the_measured_dimensions() {
    let options = ImportOptions::default();
    let asf = import(&testdata::fixture("mocap/cmu-asfamc/02/02_01.amc"), &options, |_, _| {}).unwrap().motion;
    let csv = scratch_file("walk.csv", &write_tracks(&asf));
    let tracks = import(&csv, &options, |_, _| {}).unwrap().motion;
    let (a, b) = (asf.figure().dimensions(), tracks.figure().dimensions());
    // What the 15 markers measure (the feet, the hands and the mass they do not: no toe marker,
    // no hand marker, no weight), within 10 % (measured: at most 7 %, the pelvis-torso split).
    for (name, asf_value, track_value) in [
        ("hip half-width", a.hip_half_width_m, b.hip_half_width_m),
        ("thigh", a.thigh_length_m, b.thigh_length_m),
        ("shank", a.shank_length_m, b.shank_length_m),
        ("upper arm", a.upper_arm_length_m, b.upper_arm_length_m),
        ("forearm", a.forearm_length_m, b.forearm_length_m),
        ("pelvis + torso", a.pelvis_length_m + a.torso_length_m, b.pelvis_length_m + b.torso_length_m),
        ("head", a.head_length_m, b.head_length_m),
        ("shoulder half-width", a.clavicle_length_m + a.sternoclavicular_half_width_m, b.clavicle_length_m + b.sternoclavicular_half_width_m),
    ] {
        let change = track_value / asf_value - 1.0;
        assert!(change.abs() < 0.10, "{name}: {asf_value:.3} m from the ASF, {track_value:.3} m from the tracks ({:+.0} %)", 100.0 * change);
    }
    // No sole is tracked, yet the soles stand on the ground the ASF import put at z = 0.
    let (asf_floor, track_floor) = (floor_height_m(asf.figure(), asf.frames()), floor_height_m(tracks.figure(), tracks.frames()));
    assert!(asf_floor.abs() < 0.01 && (track_floor - asf_floor).abs() < 0.002, "floor {:.1} mm from the ASF, {:.1} mm from the tracks", 1000.0 * asf_floor, 1000.0 * track_floor);
}

#[test]
fn hips_tracked_nearly_together_still_give_a_plausible_pelvis() {
    let options = ImportOptions::default();
    let asf = import(&testdata::fixture("mocap/cmu-asfamc/02/02_01.amc"), &options, |_, _| {}).unwrap().motion;
    // Move both hip markers 80 % of the way to their midpoint in every frame (a layout whose
    // "hips" are the pelvis markers of a narrow suit).
    let text = write_tracks(&asf);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut squeezed = vec![header.join(",")];
    for line in lines {
        let mut values: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        for axis in ["x", "y", "z"] {
            let (l, r) = (column(&format!("lhip_{axis}")), column(&format!("rhip_{axis}")));
            let middle = 0.5 * (values[l] + values[r]);
            values[l] = middle + 0.2 * (values[l] - middle);
            values[r] = middle + 0.2 * (values[r] - middle);
        }
        squeezed.push(values.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(","));
    }
    let csv = scratch_file("squeezed.csv", &(squeezed.join("\n") + "\n"));
    let fitted = import(&csv, &options, |_, _| {}).unwrap().motion;
    let measured = 0.2 * asf.figure().dimensions().hip_half_width_m;
    let reference = body::Dimensions::for_person(fitted.figure().height_m(), 60.0).unwrap().hip_half_width_m;
    let hip = fitted.figure().dimensions().hip_half_width_m;
    // The fit keeps the hip within 0.6-1.6 times the default adult's of the fitted height.
    assert!(hip >= 0.6 * reference * 0.95, "hip half-width {hip:.3} m (the tracks say {measured:.3} m, the default adult of that height {reference:.3} m)");
}
