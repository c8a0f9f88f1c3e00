//! BlazePose on real frames of the Pose2Sim demo (frame 30 of each of its four cameras): the
//! person's keypoints and mask against reference values, and the keypoints against each other
//! through the calibration.

use nalgebra::Vector2;
use vision::*;

/// Keypoints checked against the reference (MediaPipe's indices: shoulders, hips, ankles).
const CHECKED: [usize; 6] = [11, 12, 23, 24, 27, 28];
/// Per camera, the checked keypoints (x, y px) and the mask's foreground pixels, as this
/// implementation found them when its overlays were checked by eye (the keypoints on the joints,
/// the mask on the person and not on the bystanders).
const REFERENCE: [([(f64, f64); 6], u32); 4] = [
    ([(649.9, 629.8), (539.3, 505.4), (478.5, 806.5), (394.0, 761.4), (421.4, 1086.2), (215.3, 1072.2)], 138_419),
    ([(703.1, 626.7), (568.9, 537.8), (550.0, 800.9), (467.7, 761.9), (565.5, 1057.0), (371.8, 1001.2)], 106_301),
    ([(379.6, 717.1), (534.9, 607.4), (528.9, 899.2), (617.7, 843.7), (549.7, 1174.7), (703.2, 1043.4)], 128_259),
    ([(221.7, 781.7), (297.0, 660.8), (480.3, 914.4), (531.6, 857.4), (642.1, 1205.7), (832.3, 1101.1)], 153_692),
];
/// Tolerance on a keypoint against the reference, px (ONNX Runtime's kernels may differ in the
/// last bits between versions and processors; the models' own conversion is good to 0.004 px).
const KEYPOINT_TOLERANCE_PX: f64 = 2.0;
/// Tolerance on the mask's area against the reference, as a fraction.
const MASK_TOLERANCE: f64 = 0.01;

#[test]
#[ignore = "needs the shared data"]
fn keypoints_and_masks_of_real_frames_match_the_reference() {
    let data = testdata::shared_data("real/pose2sim-4view-video/frames_sample");
    let cameras = load_calibration(&[testdata::fixture("real/pose2sim/Calib.qca.txt")], None).unwrap();
    let mut models = PoseModels::load(&default_models_dir()).unwrap();
    let mut observations = Vec::new();
    for (c, (points, mask_pixels)) in REFERENCE.iter().enumerate() {
        let path = data.join(format!("real/pose2sim-4view-video/frames_sample/cam0{}_frame030.jpg", c + 1));
        let image = load_rgb(&path).unwrap();
        let observation = PoseTracker::new().observe(&mut models, &image).unwrap().expect("a person");
        assert!(observation.detected && observation.presence > 0.9, "cam0{}: presence {}", c + 1, observation.presence);
        assert_eq!(observation.keypoints.len(), 33);
        for (&k, &(x, y)) in CHECKED.iter().zip(points) {
            let found = observation.keypoints[k];
            println!("cam0{} {}: ({:.1}, {:.1}) visibility {:.2}", c + 1, KEYPOINT_NAMES[k], found.x, found.y, found.visibility);
            assert!((Vector2::new(found.x, found.y) - Vector2::new(x, y)).norm() < KEYPOINT_TOLERANCE_PX, "cam0{} {}: ({:.1}, {:.1}), reference ({x}, {y})", c + 1, KEYPOINT_NAMES[k], found.x, found.y);
            assert!(found.visibility > 0.5, "cam0{}: {} visibility {:.2}", c + 1, KEYPOINT_NAMES[k], found.visibility);
        }
        let area = observation.mask.count();
        println!("cam0{} mask {area} px", c + 1);
        assert!((area as f64 - *mask_pixels as f64).abs() < MASK_TOLERANCE * *mask_pixels as f64, "cam0{}: mask of {area} px, reference {mask_pixels}", c + 1);
        // The mask covers the body's keypoints.
        for &k in &CHECKED {
            let p = observation.keypoints[k];
            assert!(observation.mask.get(p.x.round() as u32, p.y.round() as u32), "cam0{}: {} outside the mask", c + 1, KEYPOINT_NAMES[k]);
        }
        observations.push(observation);
    }
    // Independently of the reference: the views' keypoints, triangulated through the Qualisys
    // calibration, reproject near where they were found: keypoints are good to 1-2 % of the
    // body's height (700-900 px here) and the cameras are not synchronised (cam03 is 7 frames
    // late at 60 fps); 15.5 px found.
    let mut errors = Vec::new();
    for k in CHECKED {
        let point = triangulate(cameras.iter().zip(&observations).map(|(c, o)| (c, Vector2::new(o.keypoints[k].x, o.keypoints[k].y), o.keypoints[k].visibility))).unwrap();
        for (camera, o) in cameras.iter().zip(&observations) {
            errors.push((camera.project(&point).unwrap() - Vector2::new(o.keypoints[k].x, o.keypoints[k].y)).norm());
        }
    }
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    println!("reprojection of triangulated keypoints: median {median:.1} px, max {:.1} px", errors[errors.len() - 1]);
    assert!(median < 20.0, "median reprojection {median:.1} px");
}
