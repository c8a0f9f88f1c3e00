//! Cameras on real calibration (the Brown fixtures), the rasterizer against its brute-force
//! reference, the likelihood on synthetic frames, and clear errors for bad inputs.

use body::{Figure, DOF_COUNT, DOF_NAMES, Q};
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use vision::*;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynatrack-vision-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn brown_calibration_projects_the_initial_pose_into_every_silhouette() {
    let dir = testdata::fixture("real/brown");
    let pose: Vec<f64> = std::fs::read_to_string(dir.join("InitialPose.txt")).unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect();
    let root = nalgebra::Vector3::new(pose[3], pose[4], pose[5]) / 1000.0;
    let mut cameras = Vec::new();
    for c in 1..=4 {
        let camera = load_bouguet_cal(&dir.join(format!("CALIB/Camera{c}.cal")), &format!("C{c}"), 640, 480).unwrap();
        let mask = Mask::load(&dir.join(format!("FG{c}/image0000.png"))).unwrap();
        // The 1-bit PNG holds the foreground pixels of bodytrack's 8-bit BMP (counted there).
        assert_eq!(mask.count(), [19616, 23116, 18378, 15358][c - 1], "camera {c}: foreground pixels");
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

#[test]
#[ignore = "needs the shared data"]
fn brown_silhouette_fixtures_are_the_shared_bitmaps() {
    let shared = testdata::shared_data("real").join("real/brown-4view-frame/sequenceB_1");
    for c in 1..=4 {
        let bmp = Mask::load(&shared.join(format!("FG{c}/image0000.bmp"))).unwrap();
        let png = Mask::load(&testdata::fixture(&format!("real/brown/FG{c}/image0000.png"))).unwrap();
        assert_eq!((png.width(), png.height()), (bmp.width(), bmp.height()));
        assert_eq!(png.overlap(&bmp), bmp.count(), "camera {c}");
        assert_eq!(png.count(), bmp.count(), "camera {c}");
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

/// The rasterizer against the ray-marched reference: through a camera without distortion (the
/// image conics exact but for the tapered sides' grazing lines) and through a strongly distorted
/// lens (each cap's conic through the lens linearized about the cap).
#[test]
fn rasterizer_agrees_with_the_brute_force_reference() {
    let figure = Figure::default();
    let cameras = rig("ring4").unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let (mut differing_pinhole, mut differing_distorted, mut area) = (0, 0, 0);
    for _ in 0..5 {
        let q = walking_pose(&figure, &mut rng);
        let frames = figure.forward(&q);
        for camera in &cameras {
            let pinhole = camera.downscaled(LikelihoodConfig::default().downscale);
            let mut distorted = pinhole.clone();
            distorted.dist = [-0.2, 0.05, 0.001, -0.001, 0.0];
            for (camera, differing_total) in [(&pinhole, &mut differing_pinhole), (&distorted, &mut differing_distorted)] {
                let mut fast = Mask::new(camera.width, camera.height);
                render_silhouette(&figure, &frames, camera, &mut fast);
                let reference = reference_silhouette(&figure, &frames, camera, 0.002);
                let both = fast.overlap(&reference);
                let union = fast.count() + reference.count() - both;
                let differing = union - both;
                let pixels = camera.width * camera.height;
                assert!(differing as f64 <= 0.01 * pixels as f64, "{} of {pixels} pixels differ", differing);
                assert!(both as f64 >= 0.9 * union as f64, "overlap {both} of union {union}");
                *differing_total += differing;
                if camera.dist[0] == 0.0 {
                    area += reference.count();
                }
            }
        }
    }
    println!("pixels differing from the reference: pinhole {differing_pinhole}, distorted {differing_distorted}, of {area} in the silhouettes");
    // Measured: 0.19 % and 0.58 % (the outline hulls this renderer replaced: 0.65 % distorted).
    for (lens, differing, share) in [("pinhole", differing_pinhole, 0.004), ("distorted", differing_distorted, 0.01)] {
        assert!(differing as f64 <= share * area as f64, "{lens}: {differing} of {area} pixels differ from the reference");
    }
}

fn render_observation(figure: &Figure, q: &Q, cameras: &[Camera], downscale: u32) -> Observation {
    let frames = figure.forward(q);
    let masks: Vec<Mask> = cameras
        .iter()
        .map(|c| {
            let mut full = Mask::new(c.width, c.height);
            render_silhouette(figure, &frames, c, &mut full);
            full
        })
        .collect();
    Observation::from_full_resolution(&masks, downscale)
}

/// For the poses 5 cm (root position) or 5° (angles) off the truth, one DOF at a time: the share
/// at which the truth scores at least as well in each view, and the share at which it scores
/// strictly better over all views, by `likelihood` (built for the ring4 rig).
fn perturbation_shares(likelihood: &SilhouetteLikelihood) -> (Vec<f64>, f64) {
    let figure = Figure::default();
    let cameras = rig("ring4").unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let q = walking_pose(&figure, &mut rng);
    let observation = render_observation(&figure, &q, &cameras, likelihood.config().downscale);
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
    let share = |better: &dyn Fn(&Vec<f64>) -> bool| perturbed.iter().filter(|c| better(c)).count() as f64 / perturbed.len() as f64;
    let per_view = (0..cameras.len()).map(|v| share(&|c| c[v] >= truth[v])).collect();
    (per_view, share(&|c| c.iter().sum::<f64>() > truth_sum))
}

#[test]
fn the_true_pose_beats_perturbed_poses_in_every_view() {
    let cameras = rig("ring4").unwrap();
    let likelihood = SilhouetteLikelihood::new(&cameras, LikelihoodConfig::default());
    let (per_view, beaten) = perturbation_shares(&likelihood);
    // In one view a perturbation can be invisible (an arm behind the torso, a twist about the
    // line of sight): there the truth must score at least as well; over the 4 views it must
    // score strictly better.
    for (v, at_least_as_good) in per_view.iter().enumerate() {
        assert!(*at_least_as_good >= 0.95, "view {v}: the truth is at least as good as only {:.0} %", 100.0 * at_least_as_good);
    }
    assert!(beaten >= 0.95, "4 views: the truth beats only {:.0} %", 100.0 * beaten);
    // The coarse likelihood of the first annealing layers (twice the downscale, limbs 2-3
    // pixels wide) misses a few in single views (89-100 % at least as good), but over the 4
    // views still beats 98 %.
    let (per_view, beaten) = perturbation_shares(&likelihood.coarse(&cameras));
    for (v, at_least_as_good) in per_view.iter().enumerate() {
        assert!(*at_least_as_good >= 0.85, "coarse, view {v}: the truth is at least as good as only {:.0} %", 100.0 * at_least_as_good);
    }
    assert!(beaten >= 0.95, "coarse, 4 views: the truth beats only {:.0} %", 100.0 * beaten);
}

#[test]
fn view_costs_equal_the_pixel_by_pixel_costs() {
    // The likelihood counts the model and its overlaps with the observation's coverage masks
    // word by word; here each pixel is visited on its own, on random poses scored against
    // another pose's observation.
    let figure = Figure::default();
    let cameras = rig("ring4").unwrap();
    let config = LikelihoodConfig::default();
    let likelihood = SilhouetteLikelihood::new(&cameras, config);
    let mut scratch = likelihood.scratch();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
    for _ in 0..10 {
        let observed_pose = walking_pose(&figure, &mut rng);
        let frames = figure.forward(&observed_pose);
        let full: Vec<Mask> = cameras
            .iter()
            .map(|c| {
                let mut m = Mask::new(c.width, c.height);
                render_silhouette(&figure, &frames, c, &mut m);
                m
            })
            .collect();
        let observation = Observation::from_full_resolution(&full, config.downscale);
        let q = walking_pose(&figure, &mut rng);
        let mut costs = vec![0.0; cameras.len()];
        likelihood.view_costs(&figure, &q, &observation, &mut scratch, &mut costs);
        let frames = figure.forward(&q);
        for (v, camera) in likelihood.cameras().iter().enumerate() {
            let mut model = Mask::new(camera.width, camera.height);
            render_silhouette(&figure, &frames, camera, &mut model);
            let pixels: Vec<(u32, u32)> = (0..camera.height).flat_map(|y| (0..camera.width).map(move |x| (x, y))).collect();
            let model_count = pixels.iter().filter(|&&(x, y)| model.get(x, y)).count() as f64;
            let levels = full[v].coverage_levels(config.downscale, &COVERAGE_LEVELS);
            let reference = levels
                .iter()
                .map(|level| {
                    let observed = pixels.iter().filter(|&&(x, y)| level.get(x, y)).count() as f64;
                    let both = pixels.iter().filter(|&&(x, y)| level.get(x, y) && model.get(x, y)).count() as f64;
                    let unexplained = if model_count == 0.0 { 1.0 } else { (model_count - both) / model_count };
                    let uncovered = if observed == 0.0 { 0.0 } else { (observed - both) / observed };
                    (1.0 - config.alpha) * unexplained + config.alpha * uncovered
                })
                .sum::<f64>()
                / COVERAGE_LEVELS.len() as f64;
            assert!((costs[v] - reference).abs() <= 1e-12 * reference.abs(), "view {v}: {} against {reference}", costs[v]);
        }
    }
}

#[test]
fn the_coupled_likelihood_scores_the_next_frame_at_the_predicted_pose() {
    // Eq. 10 on a moving pose: frame f observed at q, frame f+1 (Δt = 50 ms, not the nominal
    // 1/30 s) at q + Δt·q̇, computed here; the coupled score must be the sum of the two
    // single-frame scores, each at its own pose.
    let figure = Figure::default();
    let cameras = rig("ring4").unwrap();
    let config = LikelihoodConfig::default();
    let likelihood = SilhouetteLikelihood::new(&cameras, config);
    let mut scratch = likelihood.scratch();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
    let q = walking_pose(&figure, &mut rng);
    let mut qdot = [0.0; DOF_COUNT];
    qdot[0] = 1.2; // walking forward, m/s
    qdot[body::skeleton::dof_index("lhip_y").unwrap()] = 3.0; // a swinging thigh, rad/s
    qdot[body::skeleton::dof_index("rsho_y").unwrap()] = -2.0;
    let dt = 0.05;
    let next: Q = std::array::from_fn(|d| q[d] + dt * qdot[d]);
    let (current_frame, next_frame) = (render_observation(&figure, &q, &cameras, config.downscale), render_observation(&figure, &next, &cameras, config.downscale));
    let expected = likelihood.log_likelihood(&figure, &q, &current_frame, &mut scratch) + likelihood.log_likelihood(&figure, &next, &next_frame, &mut scratch);
    let coupled = likelihood.coupled_log_likelihood(&figure, &q, &qdot, dt, &current_frame, &next_frame, &mut scratch);
    assert!((coupled - expected).abs() < 1e-9, "coupled {coupled}, the two frames {expected}");
    // The two frames differ (6 cm of walking, a thigh 8.6° further), so the equality above means
    // something: scoring the second frame at q, or at the nominal Δt, loses (measured: by 18.4
    // and 6.2 in log-likelihood; 3 is asked).
    let standing = likelihood.coupled_log_likelihood(&figure, &q, &[0.0; DOF_COUNT], dt, &current_frame, &next_frame, &mut scratch);
    let nominal = likelihood.coupled_log_likelihood(&figure, &q, &qdot, 1.0 / 30.0, &current_frame, &next_frame, &mut scratch);
    assert!(coupled > standing + 3.0 && coupled > nominal + 3.0, "coupled {coupled}, without velocity {standing}, with Δt = 1/30 s {nominal}");
}

fn write_sequence(dir: &Path, cameras: &[Camera], mask_size: (u32, u32), frames: usize) -> Sequence {
    let mut views = Vec::new();
    for camera in cameras {
        std::fs::create_dir_all(dir.join(&camera.name)).unwrap();
        let masks: Vec<PathBuf> = (0..frames).map(|f| PathBuf::from(format!("{}/{f:06}.png", camera.name))).collect();
        for m in &masks {
            Mask::new(mask_size.0, mask_size.1).save_png(&dir.join(m)).unwrap();
        }
        views.push(SequenceView { camera: camera.name.clone(), masks, images: None, keypoints: None, time_offset_s: 0.0 });
    }
    let sequence = Sequence {
        dir: dir.to_path_buf(),
        cameras: cameras.to_vec(),
        views,
        times_s: (0..frames).map(|f| f as f64 / 30.0).collect(),
        scene: Some(serde_json::json!("flat")),
        floor: None,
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

#[test]
fn qualisys_calibration_and_its_pose2sim_toml_project_identically() {
    let qca = testdata::fixture("real/pose2sim/Calib.qca.txt");
    let cameras = load_calibration(&[qca], None).unwrap();
    let names: Vec<&str> = cameras.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["cam01", "cam02", "cam03", "cam04"]);
    // cam01: focalLengthU 107599.671875 / 64, centerPointU 34110.316406 / 64 − left 0, centre in mm.
    let c = &cameras[0];
    assert_eq!((c.width, c.height), (1088, 1920));
    assert!((c.fx - 1681.2449).abs() < 1e-3 && (c.cx - 532.9737).abs() < 1e-3, "{c:?}");
    assert!((c.center() - nalgebra::Vector3::new(1.4602, -1.9092, 1.8965)).norm() < 1e-3);
    // The capture volume's centre (the world origin, on the floor) is in front of every camera
    // and inside its image.
    for c in &cameras {
        let pixel = c.project(&nalgebra::Vector3::zeros()).unwrap_or_else(|| panic!("{}: origin behind the camera", c.name));
        assert!(pixel.x > 0.0 && pixel.x < c.width as f64 && pixel.y > 0.0 && pixel.y < c.height as f64, "{}: origin at {pixel:?}", c.name);
    }
    let dir = temp_dir("qca-toml");
    let toml = dir.join("Calib.toml");
    std::fs::write(&toml, cameras_to_pose2sim_toml(&cameras)).unwrap();
    let back = load_calibration(&[toml], None).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for (a, b) in cameras.iter().zip(&back) {
        assert_eq!((&a.name, a.width, a.height), (&b.name, b.width, b.height));
        for _ in 0..200 {
            let p = nalgebra::Vector3::new(rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5), rng.gen_range(0.0..2.0));
            assert!((a.project(&p).unwrap() - b.project(&p).unwrap()).norm() < 1e-6, "{}: {p:?}", a.name);
        }
    }
}

#[test]
fn formats_without_an_image_size_need_one() {
    let cal = testdata::fixture("real/brown/CALIB/Camera1.cal");
    let err = load_calibration(std::slice::from_ref(&cal), None).unwrap_err().to_string();
    assert!(err.contains("Camera1.cal") && err.contains("no image size"), "{err}");
    let cameras = load_calibration(&[cal], Some((640, 480))).unwrap();
    assert_eq!((cameras[0].name.as_str(), cameras[0].width, cameras[0].height), ("Camera1", 640, 480));
}
