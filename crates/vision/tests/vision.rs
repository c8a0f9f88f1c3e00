//! Cameras on real calibration, the rasterizer against its brute-force reference, the likelihood
//! on synthetic frames, and clear errors for bad inputs.

use body::{Figure, DOF_COUNT, DOF_NAMES, Q};
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use vision::*;

fn data_dir() -> Option<PathBuf> {
    testdata::shared_data("real")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynatrack-vision-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn brown_calibration_projects_the_initial_pose_into_every_silhouette() {
    let Some(data) = data_dir() else { return };
    let dir = data.join("real/brown-4view-frame/sequenceB_1");
    let pose: Vec<f64> = std::fs::read_to_string(dir.join("InitialPose.txt")).unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect();
    let root = nalgebra::Vector3::new(pose[3], pose[4], pose[5]) / 1000.0;
    let mut cameras = Vec::new();
    for c in 1..=4 {
        let camera = load_bouguet_cal(&dir.join(format!("CALIB/Camera{c}.cal")), &format!("C{c}"), 640, 480).unwrap();
        let mask = Mask::load(&dir.join(format!("FG{c}/image0000.bmp"))).unwrap();
        let pixel = camera.project(&root).unwrap();
        let (x, y) = (pixel.x.round() as u32, pixel.y.round() as u32);
        assert!(x < 640 && y < 480 && mask.get(x, y), "camera {c}: root projects to {pixel:?}, outside the silhouette");
        cameras.push(camera);
    }
    let json: serde_json::Value = serde_json::from_str(&cameras_to_json(&cameras)).unwrap();
    let back = cameras_from_json_value(json, Path::new("cameras.json")).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for (a, b) in cameras.iter().zip(&back) {
        for _ in 0..100 {
            let p = root + nalgebra::Vector3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-0.8..0.8));
            assert!((a.project(&p).unwrap() - b.project(&p).unwrap()).norm() < 1e-9);
        }
    }
}

fn walking_pose(figure: &Figure, rng: &mut impl Rng) -> Q {
    let mut q = figure.neutral_pose();
    q[0] = rng.gen_range(-0.5..0.5);
    q[1] = rng.gen_range(-0.5..0.5);
    q[3] = rng.gen_range(-3.0..3.0);
    for (dof, value) in q.iter_mut().enumerate().skip(6) {
        *value = rng.gen_range(-0.35..0.35) * if DOF_NAMES[dof].contains("knee") || DOF_NAMES[dof].contains("elb") { 0.0 } else { 1.0 };
    }
    q[body::skeleton::dof_index("lknee_y").unwrap()] = rng.gen_range(0.0..1.0);
    q[body::skeleton::dof_index("relb_y").unwrap()] = rng.gen_range(-1.2..0.0);
    q[body::skeleton::dof_index("lsho_x").unwrap()] = rng.gen_range(0.1..0.5);
    q[body::skeleton::dof_index("rsho_x").unwrap()] = rng.gen_range(-0.5..-0.1);
    q
}

#[test]
fn rasterizer_agrees_with_the_brute_force_reference() {
    let figure = Figure::default();
    let cameras = rig("ring4").unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let mut scratch = RasterScratch::default();
    for _ in 0..5 {
        let q = walking_pose(&figure, &mut rng);
        let frames = figure.forward(&q);
        for camera in &cameras {
            let camera = camera.downscaled(LikelihoodConfig::default().downscale);
            let mut fast = Mask::new(camera.width, camera.height);
            render_silhouette(&figure, &frames, &camera, &mut fast, &mut scratch);
            let reference = reference_silhouette(&figure, &frames, &camera, 0.002);
            let both = fast.overlap(&reference);
            let union = fast.count() + reference.count() - both;
            let differing = union - both;
            let pixels = camera.width * camera.height;
            assert!(differing as f64 <= 0.01 * pixels as f64, "{} of {pixels} pixels differ", differing);
            assert!(both as f64 >= 0.9 * union as f64, "overlap {both} of union {union}");
        }
    }
}

fn render_observation(figure: &Figure, q: &Q, cameras: &[Camera], downscale: u32) -> Observation {
    let frames = figure.forward(q);
    let mut scratch = RasterScratch::default();
    let masks: Vec<Mask> = cameras
        .iter()
        .map(|c| {
            let mut full = Mask::new(c.width, c.height);
            render_silhouette(figure, &frames, c, &mut full, &mut scratch);
            full
        })
        .collect();
    Observation::from_full_resolution(&masks, downscale)
}

#[test]
fn the_true_pose_beats_perturbed_poses_in_every_view() {
    let figure = Figure::default();
    let cameras = rig("ring4").unwrap();
    let config = LikelihoodConfig::default();
    let likelihood = SilhouetteLikelihood::new(&cameras, config);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let q = walking_pose(&figure, &mut rng);
    let observation = render_observation(&figure, &q, &cameras, config.downscale);
    let mut scratch = likelihood.scratch();
    let mut truth = vec![0.0; cameras.len()];
    likelihood.view_costs(&figure, &q, &observation, &mut scratch, &mut truth);
    let truth_sum: f64 = truth.iter().sum();
    let mut perturbed = Vec::new();
    for dof in 0..DOF_COUNT {
        for sign in [-1.0, 1.0] {
            let mut p = q;
            p[dof] += sign * if dof < 3 { 0.05 } else { 5f64.to_radians() };
            let mut costs = vec![0.0; cameras.len()];
            likelihood.view_costs(&figure, &p, &observation, &mut scratch, &mut costs);
            perturbed.push(costs);
        }
    }
    // In one view a perturbation can be invisible (an arm behind the torso, a twist about the
    // line of sight): there the truth must score at least as well; over the 4 views it must
    // score strictly better.
    let share = |better: &dyn Fn(&Vec<f64>) -> bool| perturbed.iter().filter(|c| better(c)).count() as f64 / perturbed.len() as f64;
    for v in 0..cameras.len() {
        let at_least_as_good = share(&|c| c[v] >= truth[v]);
        assert!(at_least_as_good >= 0.95, "view {v}: the truth is at least as good as only {:.0} %", 100.0 * at_least_as_good);
    }
    let beaten = share(&|c| c.iter().sum::<f64>() > truth_sum);
    assert!(beaten >= 0.95, "4 views: the truth beats only {:.0} %", 100.0 * beaten);
    let coupled = likelihood.coupled_log_likelihood(&figure, &q, &[0.0; DOF_COUNT], 1.0 / 30.0, &observation, &observation, &mut scratch);
    assert!((coupled - 2.0 * likelihood.log_likelihood(&figure, &q, &observation, &mut scratch)).abs() < 1e-12);
}

fn write_sequence(dir: &Path, cameras: &[Camera], mask_size: (u32, u32), frames: usize) -> Sequence {
    let mut views = Vec::new();
    for camera in cameras {
        std::fs::create_dir_all(dir.join(&camera.name)).unwrap();
        let masks: Vec<PathBuf> = (0..frames).map(|f| PathBuf::from(format!("{}/{f:06}.png", camera.name))).collect();
        for m in &masks {
            Mask::new(mask_size.0, mask_size.1).save_png(&dir.join(m)).unwrap();
        }
        views.push(SequenceView { camera: camera.name.clone(), masks });
    }
    let sequence = Sequence {
        dir: dir.to_path_buf(),
        cameras: cameras.to_vec(),
        views,
        times_s: (0..frames).map(|f| f as f64 / 30.0).collect(),
        scene: Some(serde_json::json!("flat")),
        ground_truth: None,
    };
    sequence.save().unwrap();
    sequence
}

#[test]
fn bad_sequences_are_clear_errors() {
    let cameras = rig("ring4").unwrap();
    let dir = temp_dir("wrong-size");
    write_sequence(&dir, &cameras, (320, 240), 2);
    // Every mask's size is checked when the sequence is loaded, before any frame is tracked.
    let err = Sequence::load(&dir).unwrap_err().to_string();
    assert!(err.contains("C1/000000.png") && err.contains("320x240") && err.contains("640x480"), "{err}");

    let dir = temp_dir("missing");
    write_sequence(&dir, &cameras, (640, 480), 3);
    std::fs::remove_file(dir.join("C3/000002.png")).unwrap();
    let err = Sequence::load(&dir).unwrap_err().to_string();
    assert!(err.contains("C3/000002.png") && err.contains("frame 2"), "{err}");

    let dir = temp_dir("camera-count");
    write_sequence(&dir, &cameras[..2], (640, 480), 1);
    let text = std::fs::read_to_string(dir.join("sequence.json")).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["cameras"].as_array_mut().unwrap().pop();
    std::fs::write(dir.join("sequence.json"), value.to_string()).unwrap();
    let err = Sequence::load(&dir).unwrap_err().to_string();
    assert!(err.contains("1 cameras for 2 views"), "{err}");

    let cal = dir.join("bad.cal");
    let mut numbers = vec!["500", "500", "320", "240", "0", "0", "0", "0", "0", "0", "1", "0", "0", "0", "2", "0", "0", "0", "1", "0", "0", "3000"];
    std::fs::write(&cal, numbers.join("\n")).unwrap();
    let err = load_bouguet_cal(&cal, "C1", 640, 480).unwrap_err().to_string();
    assert!(err.contains("bad.cal") && err.contains("orthonormal"), "{err}");
    numbers.truncate(10);
    std::fs::write(&cal, numbers.join("\n")).unwrap();
    assert!(load_bouguet_cal(&cal, "C1", 640, 480).unwrap_err().to_string().contains("expected 22 or 25 numbers"));
}
