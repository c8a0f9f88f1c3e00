//! Tracking: a short synthetic walk of a person of another shape (the filters follow it, and a
//! seed gives the same track on one and on two threads), a captured walk (the CMU fixture), and
//! a fall.

use body::Figure;
use control::{ExemplarDatabase, RegressionConfig};
use eval::metrics::marker_errors_mm;
use synth::{synthesize, Noise, SynthOptions};
use mocap::Motion;
use physics::{Scene, State};
use track::{sigma_from_training, Filter, MotionModel, Prior, TrackConfig, Tracker};
use vision::{rig, Sequence};

/// A stepping-in-place-and-forward motion of the default figure at 30 fps.
fn walk(seconds: f64, speed: f64, phase: f64) -> Motion {
    let figure = Figure::default();
    let frames = (0..=(seconds * 30.0) as usize)
        .map(|f| {
            let t = f as f64 / 30.0;
            let w = std::f64::consts::TAU * 0.9 * t + phase;
            let dof = |n: &str| body::skeleton::dof_index(n).unwrap();
            let mut q = figure.neutral_pose();
            q[0] = speed * t;
            q[2] += 0.01 * (2.0 * w).cos() - 0.01;
            q[dof("lhip_y")] = -0.3 * w.sin() - 0.05;
            q[dof("rhip_y")] = 0.3 * w.sin() - 0.05;
            q[dof("lknee_y")] = 0.35 * (1.0 + (w + 1.0).sin()).max(0.0);
            q[dof("rknee_y")] = 0.35 * (1.0 - (w + 1.0).sin()).max(0.0);
            q[dof("lsho_y")] = 0.25 * w.sin();
            q[dof("rsho_y")] = -0.25 * w.sin();
            q[dof("lelb_y")] = -0.3;
            q[dof("relb_y")] = -0.3;
            q[dof("lsho_x")] = 0.1;
            q[dof("rsho_x")] = -0.1;
            q
        })
        .collect();
    Motion::new(figure, 30.0, frames).unwrap()
}

fn sequence(name: &str) -> Sequence {
    sequence_with(name, None)
}

/// The walk rendered in the ring of 4 views, with keypoints of this noise if any.
fn sequence_with(name: &str, keypoints: Option<synth::KeypointNoise>) -> Sequence {
    let out = std::env::temp_dir().join(format!("dynatrack-track-{}-{name}", std::process::id()));
    // The rendered person's segments are 10 % off the tracker's figure, as with a real person.
    let options = SynthOptions { fps: 30.0, shape_jitter: 0.1, noise: Noise::Low, seed: 2, scene: "flat".into(), keypoints };
    synthesize(&walk(0.5, 1.0, 0.3), &rig("ring4").unwrap(), &options, &out, |_, _| {}).unwrap();
    Sequence::load(&out).unwrap()
}

fn start(sequence: &Sequence) -> State {
    let truth = Motion::load(&sequence.path(sequence.ground_truth.as_ref().unwrap().motion.as_ref().unwrap())).unwrap();
    State { q: truth.frames()[0], qdot: truth.velocity(0) }
}

fn mean_error_mm(sequence: &Sequence, figure: &Figure, poses: &[body::Q]) -> f64 {
    let truth = Motion::load(&sequence.path(sequence.ground_truth.as_ref().unwrap().motion.as_ref().unwrap())).unwrap();
    let errors: Vec<f64> = poses.iter().zip(&sequence.times_s).map(|(q, &t)| marker_errors_mm(figure, q, truth.figure(), &truth.pose_at(t)).0).collect();
    errors.iter().sum::<f64>() / errors.len() as f64
}

#[test]
fn the_filters_follow_a_synthetic_walk() {
    let sequence = sequence("follow");
    let figure = Figure::default();
    let scene = Scene::flat();
    let training = vec![walk(3.0, 1.1, 0.0)];
    let database = ExemplarDatabase::build(&training, 1.0 / 30.0, RegressionConfig::default(), &figure).unwrap();
    for prior in [Prior::Smooth, Prior::Mocap] {
        let mut config = TrackConfig::new(prior, Filter::Pf, 4);
        config.particles = 60;
        let sigma = sigma_from_training(&MotionModel::new(&config, &figure, &scene, Some(&database)).unwrap(), &training, 1.0 / 30.0);
        let tracker = Tracker::new(&sequence, &figure, &scene, config, Some(&database), sigma).unwrap();
        let track = tracker.run(start(&sequence), |_| {}).unwrap();
        let error = mean_error_mm(&sequence, &figure, &track.poses);
        // Measured on this rendering over seeds 1-3: smooth 36-48 mm, mocap 48-53 mm (56-62 and
        // 60-64 without the side jumps; 34-64 mm over three renderings); a tracker that stood
        // still is 259 mm off.
        assert!(error < 80.0, "{prior:?}: mean error {error:.1} mm");
    }
}

/// The first second of the CMU 02_01 walk fixture rendered in 4 views (a person of jittered
/// shape, low mask noise, 30 frames/s) into the folder `name`, and the training motions: the
/// subject's other walk and subject 16's (fixtures).
fn captured_walk(name: &str) -> (Sequence, Vec<Motion>) {
    let options = mocap::ImportOptions::default();
    let walk = mocap::load_motions(&[testdata::fixture("mocap/cmu-asfamc/02/02_01.amc")], &options).unwrap().remove(0);
    let training = mocap::load_motions(&["mocap/cmu-asfamc/02/02_02.amc", "mocap/bvh/16_11.bvh"].map(testdata::fixture), &options).unwrap();
    let out = std::env::temp_dir().join(format!("dynatrack-track-{}-{name}", std::process::id()));
    let first_second = Motion::new(walk.figure().clone(), walk.fps(), walk.frames()[..121].to_vec()).unwrap();
    let synth = SynthOptions { fps: 30.0, shape_jitter: 0.1, noise: Noise::Low, seed: 3, scene: "flat".into(), keypoints: None };
    synthesize(&first_second, &rig("ring4").unwrap(), &synth, &out, |_, _| {}).unwrap();
    (Sequence::load(&out).unwrap(), training)
}

/// The physics prior's particle filter on a sequence.
fn physics_request(particles: usize, training: &[Motion]) -> track::TrackRequest {
    let mut config = TrackConfig::new(Prior::Physics, Filter::Pf, 4);
    config.particles = particles;
    track::TrackRequest { config, training: training.to_vec(), figure: None, start: None }
}

#[test]
fn same_seed_same_track_on_one_and_two_threads() {
    let (sequence, training) = captured_walk("threads");
    let request = physics_request(24, &training);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| eval::score::track_and_score(&sequence, &request, |_| {}).unwrap())
    };
    let (one, two) = (run(1), run(2));
    for (a, b) in one.run.track.poses.iter().zip(&two.run.track.poses) {
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }
    // The same track is also a good one (a deterministic tracker that lost the walk, or ignored
    // the silhouettes, would pass the comparison above): with these 24 particles 44-86 mm over
    // seeds 1-4 (63-91 before the start was lifted out of the floor, 53-84 without the side
    // jumps), while weighting every particle alike gave 137-222 mm and standing still 566 mm.
    let error = one.abs_mm().unwrap().0;
    assert!(error < 110.0, "mean error {error:.1} mm");
}

#[test]
fn physics_beats_the_plain_filter_on_a_captured_walk() {
    let (sequence, training) = captured_walk("captured");
    let physics = eval::score::track_and_score(&sequence, &physics_request(100, &training), |_| {}).unwrap().abs_mm().unwrap().0;
    let mut smooth_request = physics_request(100, &training);
    smooth_request.config.prior = Prior::Smooth;
    let smooth = eval::score::track_and_score(&sequence, &smooth_request, |_| {}).unwrap().abs_mm().unwrap().0;
    // Measured with 100 particles, a person of jittered shape and noisy masks: 33-43 mm over
    // tracker seeds 1-4 on this rendering (seed 1, the test's, 42.5), the smooth prior 72-104 mm
    // (before the start was lifted out of the floor 36-54 and 67-87 mm); without the side jumps
    // 40-47 mm over two renderings (seeds 3 and 8; this one 40-44 mm) and the smooth prior 66-99
    // mm. 55 mm is above every seed's.
    assert!(physics < 55.0, "physics prior: {physics:.1} mm");
    assert!(physics < smooth, "physics {physics:.1} mm, smooth {smooth:.1} mm");
}

/// The `prior`'s track (100 particles, `seed`) of `sequence` from `from`, its settings changed by
/// `configure`: the mean absolute error over `frames`, mm, and the jumps.
fn error_from(sequence: &Sequence, training: &[Motion], prior: Prior, seed: u64, from: State, frames: std::ops::Range<usize>, configure: impl FnOnce(&mut TrackConfig)) -> (f64, track::Jumps) {
    let mut request = physics_request(100, training);
    request.config.prior = prior;
    request.config.seed = seed;
    configure(&mut request.config);
    request.start = Some(from);
    let scored = eval::score::track_and_score(sequence, &request, |_| {}).unwrap();
    let errors = scored.errors.unwrap().absolute_mm;
    (errors[frames.clone()].iter().sum::<f64>() / frames.len() as f64, scored.run.track.jumps)
}

#[test]
fn side_jumps_recover_a_track_started_on_the_wrong_sides() {
    let (sequence, training) = captured_walk("sides");
    let truth = start(&sequence);
    // The walk's first state with its legs and arms on the other sides: a pose the silhouettes
    // tell apart from the truth only by small differences.
    let exchanged = State { q: body::skeleton::sides_exchanged(&truth.q), qdot: body::skeleton::sides_exchanged(&truth.qdot) };
    // The mean error over the first third of a second (10 frames), mm, and the jumps.
    let early_error_mm = |prior: Prior, share: f64, seed: u64, from: State| {
        error_from(&sequence, &training, prior, seed, from, 0..10, |config| {
            config.side_jump_share = share;
            config.turn_jump_share = 0.0;
        })
    };
    // From the wrong sides, measured with the default share against none (seeds 1-4; no turn
    // jumps; the start lifted out of the floor): the mocap prior 59.3, 52.1, 59.4 and 50.8
    // against 145.8-158.6 mm, the physics prior 52.3, 61.1, 49.6 and 48.7 against 140.2-149.4.
    // Without jumps the filters also come back, by the silhouettes alone, in about half a second.
    // From the right sides the jumps cost nothing (the same errors to 0.2 mm). How many they
    // accept there is no sign of harm: with the balance servo at 300 N·m the physics prior
    // accepted 9, 29, 2 and 5 of the 714-756 proposed over the second against 47, 104, 42 and 34
    // from the wrong sides; at 600 (the default) 25, 31, 14 and 5 against 38, 32, 76 and 32, the
    // exchanged pose as likely as the truth's while the legs pass (the mocap prior 17-27 % either
    // way). With the jumps, from the wrong sides, the physics prior's errors at 600 N·m: 53.9,
    // 57.6, 45.8 and 50.3 mm against 142.2-151.0 without.
    for seed in 1..=2 {
        for prior in [Prior::Mocap, Prior::Physics] {
            let ((without, _), (with, from_wrong)) = (early_error_mm(prior, 0.0, seed, exchanged), early_error_mm(prior, track::TRACKER_SIDE_JUMP_SHARE, seed, exchanged));
            assert!(with < 0.7 * without, "{prior:?}, seed {seed}: {with:.1} mm with jumps, {without:.1} without");
            let ((right_without, _), (right_with, from_right)) = (early_error_mm(prior, 0.0, seed, truth), early_error_mm(prior, track::TRACKER_SIDE_JUMP_SHARE, seed, truth));
            assert!(right_with < 1.05 * right_without + 1.0, "{prior:?}, seed {seed}: from the right sides {right_with:.1} mm with jumps, {right_without:.1} without");
            assert!(from_wrong.accepted > 0 && from_right.proposed == from_wrong.proposed, "{prior:?}, seed {seed}: {from_right:?} from the right sides, {from_wrong:?} from the wrong");
        }
    }
}

#[test]
fn turn_jumps_recover_a_track_started_off_its_heading() {
    let (sequence, training) = captured_walk("turns");
    let truth = start(&sequence);
    // The walk's first state turned by 0.5 rad about the vertical through its root: the heading
    // a filter has lost when the person turned faster than its noise and exemplars propose.
    let (q, qdot) = body::skeleton::turned(&truth.q, &truth.qdot, 0.5);
    // The mean error over frames 5-15 (a third of a second after the first sixth), mm.
    let error_mm = |prior: Prior, share: f64, seed: u64| {
        let configure = |config: &mut TrackConfig| {
            config.turn_jump_share = share;
            config.turn_jump_rad = 0.2;
        };
        error_from(&sequence, &training, prior, seed, State { q, qdot }, 5..15, configure).0
    };
    // Measured (share 0.25, 0.2 rad, seeds 1-4, with the default side jumps; the start lifted
    // out of the floor, the capture's tilted floor levelled): the physics prior 46.1, 36.6, 35.7
    // and 27.7 against 50.9, 77.1, 46.5 and 47.5 mm without (before the levelling 39.2, 35.2, 47.6
    // and 54.6 against 64.4, 54.9, 77.3 and 53.0). The mocap prior, whose particles no longer
    // start in the floor, comes back without them as well (35.2, 56.9, 98.6 and 65.0 against
    // 60.8, 49.4, 86.7 and 55.1 mm, before the levelling).
    let (mut with_sum, mut without_sum) = (0.0, 0.0);
    for seed in 1..=4 {
        let (without, with) = (error_mm(Prior::Physics, 0.0, seed), error_mm(Prior::Physics, 0.25, seed));
        assert!(with < without, "seed {seed}: {with:.1} mm with turn jumps, {without:.1} without");
        (with_sum, without_sum) = (with_sum + with, without_sum + without);
    }
    assert!(with_sum < 0.8 * without_sum, "seeds 1-4: {:.1} mm with turn jumps, {:.1} without", with_sum / 4.0, without_sum / 4.0);
}

#[test]
fn the_learned_sole_is_the_trackers_and_it_still_tracks() {
    let (sequence, training) = captured_walk("sole");
    let mut request = physics_request(24, &training);
    request.config.learn_sole = true;
    let scored = eval::score::track_and_score(&sequence, &request, |_| {}).unwrap();
    // The training walks' heels land below the foot box's bottom (see crates/mocap/tests/sole.rs),
    // so the tracker's figure stands on a sole other than the box, and tracks as well: with 24
    // particles 38-49 mm over seeds 1-4 (the box 44-86 mm, above).
    let sole = scored.run.figure.sole();
    assert!(!sole.is_flat() && sole.rise[0] < 0.0, "{sole:?}");
    let error = scored.abs_mm().unwrap().0;
    assert!(error < 110.0, "mean error {error:.1} mm");
}

#[test]
fn the_passive_prior_needs_no_training_and_follows_a_fall() {
    // A figure stepping off a 0.5 m ledge at 1 m/s and falling passively: 1.2 s, the landing
    // included (§4.8 of the paper).
    let figure = Figure::default();
    let scene = Scene::ledge(0.5);
    let model = physics::PhysicsModel::new(&figure, &scene, &physics::PhysicsConfig::default()).unwrap();
    let mut simulator = physics::Simulator::new(&model).unwrap();
    let mut state = State::at_rest(scene.standing_pose(&figure, -0.15, 0.0));
    state.qdot[0] = 1.0;
    let fall = physics::rollout(&mut simulator, &state, 36, 1.0 / 30.0, &mut physics::Passive, |_| {}).unwrap();
    assert!(fall.impacts > 0, "the fall has no landing");
    let motion = Motion::new(figure.clone(), 30.0, fall.states.iter().map(|s| s.q).collect()).unwrap();
    let out = std::env::temp_dir().join(format!("dynatrack-track-{}-fall", std::process::id()));
    let options = SynthOptions { fps: 30.0, shape_jitter: 0.0, noise: Noise::Low, seed: 4, scene: "ledge:0.5".into(), keypoints: None };
    synthesize(&motion, &rig("ring4").unwrap(), &options, &out, |_, _| {}).unwrap();
    let sequence = Sequence::load(&out).unwrap();
    // Each prior's noise from the same walk, as `track` estimates it.
    let training = vec![walk(3.0, 1.1, 0.0)];
    let error = |prior: Prior| {
        let mut config = TrackConfig::new(prior, Filter::Pf, 4);
        config.particles = 100;
        let sigma = sigma_from_training(&MotionModel::new(&config, &figure, &scene, None).unwrap(), &training, 1.0 / 30.0);
        let tracker = Tracker::new(&sequence, &figure, &scene, config, None, sigma).unwrap();
        mean_error_mm(&sequence, &figure, &tracker.run(start(&sequence), |_| {}).unwrap().poses)
    };
    let (passive, smooth) = (error(Prior::Passive), error(Prior::Smooth));
    // The pelvis drops by 1.2 m: a track that lags the fall is hundreds of mm off (the smooth
    // prior's, about 450 mm); the passive simulation follows it within a few cm (about 16 mm).
    assert!(passive < 50.0, "passive prior: {passive:.1} mm");
    assert!(passive < smooth, "passive {passive:.1} mm, smooth {smooth:.1} mm");
}

/// Tolerance of the automatic initialization: the mean distance of the 15 evaluation markers of
/// the start found from keypoints to the truth's, mm (BlazePose's pelvis, thorax and head are
/// means of hip, shoulder and ear keypoints; with 1 px of noise the start lands 3.9 mm away).
const INIT_TOLERANCE_MM: f64 = 15.0;
/// The same with one view: default dimensions (the person is 10 % off) and depth from the floor
/// (measured: 75 mm, the fit reprojecting at 1.8 px).
const MONOCULAR_INIT_TOLERANCE_MM: f64 = 100.0;

/// The start found from the keypoints of the first `views` views of the synthetic walk (1 px of
/// noise, no swap) and its mean marker distance to the truth, mm.
fn start_from_rendered_keypoints(name: &str, views: usize) -> (track::KeypointStart, Figure, f64) {
    let mut sequence = sequence_with(name, Some(synth::KeypointNoise { sigma_px: 1.0, swap_probability: 0.0 }));
    let truth = Motion::load(&sequence.path(sequence.ground_truth.as_ref().unwrap().motion.as_ref().unwrap())).unwrap();
    sequence.cameras.truncate(views);
    sequence.views.truncate(views);
    sequence.ground_truth = None;
    sequence.save().unwrap();
    let sequence = Sequence::load(&sequence.dir).unwrap();
    let found = track::start_from_keypoints(&sequence).unwrap().expect("the sequence has keypoints");
    let (error_mm, _) = marker_errors_mm(&found.figure, &found.state.q, truth.figure(), &truth.frames()[0]);
    println!("start from {views} view(s): {error_mm:.1} mm from the truth, fit {:?} mm, reprojection {:.1} px", found.fit_mean_mm, found.reprojection_mean_px);
    (found, truth.figure().clone(), error_mm)
}

#[test]
fn the_start_and_figure_come_from_keypoints_without_ground_truth() {
    let (found, truth, error_mm) = start_from_rendered_keypoints("keypoint-init", 4);
    assert!(error_mm < INIT_TOLERANCE_MM, "{error_mm:.1} mm");
    let height = |f: &Figure| f.height_m();
    assert!((height(&found.figure) - height(&truth)).abs() < 0.05, "{} m tall, truth {} m", height(&found.figure), height(&truth));
}

#[test]
fn one_view_starts_from_its_keypoints_with_the_default_figure() {
    let (found, _, error_mm) = start_from_rendered_keypoints("keypoint-init-mono", 1);
    assert_eq!((found.views, found.fit_mean_mm), (1, None));
    assert_eq!(found.figure.dimensions(), Figure::default().dimensions());
    assert!(error_mm < MONOCULAR_INIT_TOLERANCE_MM, "{error_mm:.1} mm");
}
