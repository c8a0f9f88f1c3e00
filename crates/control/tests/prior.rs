//! The exemplar prior: its neighbours against eq. 4 by brute force, exact recall of a training
//! successor, and replay of a captured walk in the physics.

use body::{Figure, DOF_COUNT};
use control::*;
use mocap::Motion;
use nalgebra::{DMatrix, DVector};
use physics::{PhysicsConfig, PhysicsModel, Scene, Simulator, State};

fn swinging_motion() -> Motion {
    let figure = Figure::default();
    let frames = (0..120)
        .map(|f| {
            let t = f as f64 / 60.0;
            let mut q = figure.neutral_pose();
            q[1] = 0.9 * t;
            q[3] = 1.2 + 0.1 * t;
            for (dof, value) in q.iter_mut().enumerate().skip(6) {
                *value = 0.3 * (3.0 * t + dof as f64).sin();
            }
            q
        })
        .collect();
    Motion::new(figure, 60.0, frames).unwrap()
}

/// Eq. 4 computed independently of the database: the features as the module documents them (root
/// height, roll and pitch, joint angles; root velocity in the heading frame, the other root rates,
/// joint rates), their covariances shrunk towards the mean variance, and Mahalanobis distances
/// solved against those covariances directly (no whitening, no principal axes, no pruning);
/// lengths in standing root heights L of the figure (the query's figure is the training one).
fn brute_force_distances(training: &Motion, frame_s: f64, config: &RegressionConfig, q: &body::Q, qdot: &body::Q) -> Vec<f64> {
    let l = training.figure().dimensions().standing_root_height_m();
    let pose = |q: &body::Q| DVector::from_iterator(POSE_FEATURES, [q[2] / l, q[4], q[5]].into_iter().chain(q[6..].iter().copied()));
    let velocity = |heading: f64, v: &body::Q| {
        let (s, c) = heading.sin_cos();
        let root = [(c * v[0] + s * v[1]) / l, (-s * v[0] + c * v[1]) / l, v[2] / l, v[3], v[4], v[5]];
        DVector::from_iterator(VELOCITY_FEATURES, root.into_iter().chain(v[6..].iter().copied()))
    };
    let motion = training.resampled(1.0 / frame_s).unwrap();
    let exemplars = 0..motion.len() - 1;
    let poses: Vec<DVector<f64>> = exemplars.clone().map(|f| pose(&motion.frames()[f])).collect();
    let velocities: Vec<DVector<f64>> = exemplars.map(|f| velocity(motion.frames()[f][3], &motion.velocity(f))).collect();
    let inverse_covariance = |rows: &[DVector<f64>]| {
        let n = rows.len() as f64;
        let mean = rows.iter().sum::<DVector<f64>>() / n;
        let covariance = rows.iter().map(|r| (r - &mean) * (r - &mean).transpose()).sum::<DMatrix<f64>>() / (n - 1.0);
        let dims = covariance.nrows();
        let shrunk = &covariance * (1.0 - COVARIANCE_SHRINKAGE) + DMatrix::identity(dims, dims) * (COVARIANCE_SHRINKAGE * covariance.trace() / dims as f64);
        shrunk.try_inverse().unwrap()
    };
    let (pose_inverse, velocity_inverse) = (inverse_covariance(&poses), inverse_covariance(&velocities));
    let mahalanobis = |inverse: &DMatrix<f64>, a: &DVector<f64>, b: &DVector<f64>| ((a - b).transpose() * inverse * (a - b))[(0, 0)].sqrt();
    let (query_pose, query_velocity) = (pose(q), velocity(q[3], qdot));
    poses
        .iter()
        .zip(&velocities)
        .map(|(p, v)| config.w * mahalanobis(&pose_inverse, p, &query_pose) + (1.0 - config.w) * mahalanobis(&velocity_inverse, v, &query_velocity))
        .collect()
}

#[test]
fn neighbour_search_is_eq_4_by_brute_force() {
    let (training, frame_s, config) = (swinging_motion(), 1.0 / 30.0, RegressionConfig::default());
    let database = ExemplarDatabase::build(std::slice::from_ref(&training), frame_s, config, training.figure()).unwrap();
    let mut scratch = QueryScratch::default();
    // Two queries in a row (the search starts from the previous one's nearest): one off a
    // training pose, one moving differently from every exemplar.
    for (frame, offset, rate) in [(17, 0.05, 0.2), (40, -0.1, -0.5)] {
        let mut q = training.frames()[frame];
        q[7] += offset;
        let qdot = [rate; DOF_COUNT];
        let found = database.neighbours(&q, &qdot, &mut scratch);
        let mut all: Vec<(f64, usize)> = brute_force_distances(&training, frame_s, &config, &q, &qdot).into_iter().enumerate().map(|(i, d)| (d, i)).collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(found.len(), config.k);
        for (a, b) in found.iter().zip(&all) {
            assert_eq!(a.1, b.1, "query at frame {frame}: neighbours {found:?}, brute force {:?}", &all[..config.k]);
            // The two computations differ by rounding only (distances are a few units).
            assert!((a.0 - b.0).abs() < 1e-9 * b.0.max(1.0), "exemplar {}: {} against {}", a.1, a.0, b.0);
        }
    }
}

#[test]
fn a_repeated_query_is_answered_as_searched_and_per_database() {
    let (training, frame_s) = (swinging_motion(), 1.0 / 30.0);
    let build = |config: RegressionConfig, motion: &Motion| ExemplarDatabase::build(std::slice::from_ref(motion), frame_s, config, motion.figure()).unwrap();
    let database = build(RegressionConfig::default(), &training);
    // Another person's exemplars: the same motion three times as fast.
    let faster = Motion::new(training.figure().clone(), 180.0, training.frames().to_vec()).unwrap();
    let other = build(RegressionConfig::default(), &faster);
    let narrower = database.clone().with_config(RegressionConfig { k: 3, ..RegressionConfig::default() });
    let (q, qdot) = (training.frames()[30], training.velocity(30));
    let fresh = |db: &ExemplarDatabase| db.neighbours(&q, &qdot, &mut QueryScratch::default());
    // One scratch for every query in turn, as one worker's particles share theirs: each answer is
    // that of a search on its own, whatever the scratch answered before.
    let mut shared = QueryScratch::default();
    for db in [&database, &database, &other, &other, &database, &narrower, &database] {
        assert_eq!(db.neighbours(&q, &qdot, &mut shared), fresh(db));
    }
    assert_ne!(fresh(&database), fresh(&other));
    assert_eq!(fresh(&narrower).len(), 3);
}

#[test]
fn a_narrow_kernel_recalls_the_exemplar_successor() {
    let motion = swinging_motion().resampled(30.0).unwrap();
    let config = RegressionConfig { kernel_scale: 1e-3, ..RegressionConfig::default() };
    let database = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 30.0, config, motion.figure()).unwrap();
    let mut scratch = QueryScratch::default();
    for f in [3, 20, 40] {
        let (q, qdot) = (motion.frames()[f], motion.velocity(f));
        let predicted = database.predict(&q, &qdot, 0.0, &mut scratch);
        let next = motion.frames()[f + 1];
        for d in 0..DOF_COUNT {
            assert!((predicted[d] - next[d]).abs() < 1e-9, "frame {f} dof {d}: {} vs {}", predicted[d], next[d]);
        }
    }
}

#[test]
fn a_posture_pull_keeps_the_querys_own_posture_at_any_frame_rate() {
    // A person who holds the spine 0.05 rad further forward and the pelvis 2 cm lower than the
    // training motion, at frame f: eq. 3 (no pull, τ = 0) proposes the training posture; with a
    // time constant τ the query moved as the exemplar moves, exp(−Δt/τ) of its offsets kept, the
    // same share per second at 60 and at 30 frames/s.
    let motion = swinging_motion();
    let spine = body::skeleton::dof_index("spine_y").unwrap();
    for (fps, f, tau) in [(60.0, 30, 0.0), (60.0, 30, 0.32), (30.0, 15, 0.32), (60.0, 30, 1e3)] {
        let motion = motion.resampled(fps).unwrap();
        let mut q = motion.frames()[f];
        q[spine] += 0.05;
        q[2] -= 0.02;
        let next = motion.frames()[f + 1];
        let config = RegressionConfig { kernel_scale: 1e-3, posture_pull_s: tau, ..RegressionConfig::default() };
        let database = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / fps, config, motion.figure()).unwrap();
        let predicted = database.predict(&q, &motion.velocity(f), 0.0, &mut QueryScratch::default());
        let kept = if tau > 0.0 { (-1.0 / (fps * tau)).exp() } else { 0.0 };
        for (d, offset) in [(spine, 0.05), (2, -0.02)] {
            assert!((predicted[d] - (next[d] + kept * offset)).abs() < 1e-9, "{fps} fps, τ {tau}, dof {d}: {} against {}", predicted[d], next[d] + kept * offset);
        }
        // The other joints, and the root's step and turn, are the exemplar's whatever the pull.
        for d in (0..DOF_COUNT).filter(|&d| d != spine && d != 2) {
            assert!((predicted[d] - next[d]).abs() < 1e-9, "{fps} fps, τ {tau}, dof {d}: {} against {}", predicted[d], next[d]);
        }
    }
}

#[test]
fn the_regression_is_the_same_above_a_raised_ground() {
    // A figure 0.3 m up (on a step) with its ground given gets level walking raised by 0.3 m.
    let database = ExemplarDatabase::build(&[swinging_motion()], 1.0 / 30.0, RegressionConfig::default(), &Figure::default()).unwrap();
    let mut scratch = QueryScratch::default();
    let (q, qdot) = (swinging_motion().frames()[30], swinging_motion().velocity(30));
    let level = database.predict(&q, &qdot, 0.0, &mut scratch);
    let mut raised = q;
    raised[2] += 0.3;
    let up = database.predict(&raised, &qdot, 0.3, &mut scratch);
    for d in 0..DOF_COUNT {
        let expected = level[d] + if d == 2 { 0.3 } else { 0.0 };
        assert!((up[d] - expected).abs() < 1e-9, "dof {d}: {} vs {expected}", up[d]);
    }
    // Without its ground the raised figure is matched to other exemplars, farther off.
    let unaware = database.predict(&raised, &qdot, 0.0, &mut scratch);
    assert!((unaware[2] - raised[2]).abs() > (up[2] - raised[2]).abs() + 0.1, "root height {} against {}", unaware[2], up[2]);
}

#[test]
fn a_pose_unlike_every_exemplar_is_proposed_itself() {
    let motion = swinging_motion().resampled(30.0).unwrap();
    let figure = motion.figure().clone();
    let (q, qdot) = (motion.frames()[20], motion.velocity(20));
    // Arms raised and a knee bent far outside the swinging motion: tens of standard deviations.
    let mut strange = q;
    for dof in ["lsho_x", "rsho_x", "lknee_y"] {
        strange[body::skeleton::dof_index(dof).unwrap()] += 2.0;
    }
    let mut scratch = QueryScratch::default();
    let paper_config = RegressionConfig { unfamiliar_distance: 0.0, ..RegressionConfig::default() };
    let paper = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 30.0, paper_config, &figure).unwrap();
    let far = paper.neighbours(&strange, &qdot, &mut scratch)[0].0;
    let near = paper.neighbours(&q, &qdot, &mut scratch)[0].0;
    assert!(near < 1.0 && far > 10.0, "nearest distances {near} and {far}");
    let config = RegressionConfig { unfamiliar_distance: 0.5 * far, unfamiliar_hold_share: 1.0, ..paper_config };
    let seeded = |seed| <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
    for follow_share in [0.0, 1.0] {
        let guarded = paper.clone().with_config(RegressionConfig { follow_share, ..config });
        let mut cursor = None;
        let mut rng = seeded(1);
        // The paper's regression blends exemplars wherever the pose is, as do predict and follow
        // whatever the settings; the guarded proposals are the strange pose itself, and for a
        // familiar one what the paper's are, from the same random draws.
        assert_ne!(paper.predict(&strange, &qdot, 0.0, &mut scratch), strange);
        assert_eq!(guarded.predict(&strange, &qdot, 0.0, &mut scratch), paper.predict(&strange, &qdot, 0.0, &mut scratch));
        assert_eq!(guarded.propose(&strange, &qdot, 0.0, &mut cursor, &mut rng, &mut scratch), strange);
        assert_eq!(cursor, None);
        assert_eq!(guarded.propose_blend(&strange, &qdot, 0.0, &mut rng, &mut scratch), strange);
        let familiar = guarded.propose(&q, &qdot, 0.0, &mut cursor, &mut seeded(2), &mut scratch);
        let expected = paper.clone().with_config(RegressionConfig { follow_share, ..paper_config }).propose(&q, &qdot, 0.0, &mut None, &mut seeded(2), &mut scratch);
        assert_eq!(familiar, expected, "follow share {follow_share}");
        assert_eq!(guarded.propose_blend(&q, &qdot, 0.0, &mut rng, &mut scratch), paper.predict(&q, &qdot, 0.0, &mut scratch));
    }
    // Holding half of the unfamiliar poses: about half of the proposals are the pose itself.
    let half = paper.clone().with_config(RegressionConfig { unfamiliar_hold_share: 0.5, ..config });
    let mut rng = seeded(3);
    let held = (0..400).filter(|_| half.propose_blend(&strange, &qdot, 0.0, &mut rng, &mut scratch) == strange).count();
    assert!((150..250).contains(&held), "{held} of 400 held");
}

#[test]
fn a_turning_query_carries_its_turn_beyond_the_exemplars() {
    // Every exemplar of the swinging motion turns at 0.1 rad/s; a query turning at 0.7 rad/s is
    // proposed the exemplars' heading change plus `turn_carry` of the 0.6 rad/s beyond it, over
    // the 1/30 s frame, and nothing else changes; the paper's regression (carry 0) proposes the
    // exemplars' turn alone.
    let motion = swinging_motion();
    let frame_s = 1.0 / 30.0;
    let paper = ExemplarDatabase::build(std::slice::from_ref(&motion), frame_s, RegressionConfig::default(), motion.figure()).unwrap();
    assert_eq!(RegressionConfig::default().turn_carry, 0.0);
    let (q, mut qdot) = (motion.frames()[30], motion.velocity(30));
    qdot[3] = 0.7;
    let mut scratch = QueryScratch::default();
    let plain = paper.predict(&q, &qdot, 0.0, &mut scratch);
    for turn_carry in [0.5, 1.0] {
        let carried = paper.clone().with_config(RegressionConfig { turn_carry, ..RegressionConfig::default() }).predict(&q, &qdot, 0.0, &mut scratch);
        let expected = turn_carry * 0.6 * frame_s;
        assert!((carried[3] - plain[3] - expected).abs() < 1e-9, "carry {turn_carry}: heading {} beyond, expected {expected}", carried[3] - plain[3]);
        for d in (0..body::DOF_COUNT).filter(|&d| d != 3) {
            assert_eq!(carried[d], plain[d], "carry {turn_carry}, dof {d}");
        }
    }
}

#[test]
fn replay_of_a_captured_walk_keeps_walking_for_5_seconds() {
    // Three real walks (the fixtures: 2 s of CMU subject 2's two walks, 1.5 s of subject 16's),
    // the replayed one among them.
    let files = ["mocap/cmu-asfamc/02/02_01.amc", "mocap/cmu-asfamc/02/02_02.amc", "mocap/bvh/16_11.bvh"].map(testdata::fixture);
    let motions = mocap::load_motions(&files, &mocap::ImportOptions::default()).unwrap();
    let database = ExemplarDatabase::build(&motions, 1.0 / 30.0, RegressionConfig::default(), motions[0].figure()).unwrap();
    let figure = motions[0].figure().clone();
    let scene = Scene::flat();
    let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default()).unwrap();
    let mut simulator = Simulator::new(&model).unwrap();
    let mut controller = PoseController::new(&figure, &scene, ControllerConfig::default(), ControllerKind::Hybrid);
    let start = State { q: motions[0].frames()[0], qdot: motions[0].velocity(0) };
    let rollout = active_rollout(&mut simulator, &database, &mut controller, &start, 150, 1, |_| {}).unwrap();
    assert!(rollout.min_root_height_m() > 0.5, "fell: pelvis down to {:.2} m", rollout.min_root_height_m());
    // Still walking: at least 3 m covered in 5 s, and half a metre in the last second (measured:
    // 5.1 m, 1.0 m; a figure that stalls or falls covers a fraction of that).
    let at = |frame: usize| rollout.states[frame].q;
    let covered = |a: usize, b: usize| (at(b)[0] - at(a)[0]).hypot(at(b)[1] - at(a)[1]);
    assert!(covered(0, 150) > 3.0, "covered only {:.2} m", covered(0, 150));
    assert!(covered(120, 150) > 0.5, "covered only {:.2} m in the last second", covered(120, 150));
}

/// Mean distance over the 15 evaluation markers, relative to the pelvis (§4.1), mm.
fn relative_marker_error_mm(figure: &body::Figure, a: &body::Q, b: &body::Q) -> f64 {
    let (a, b) = (figure.marker_positions(a), figure.marker_positions(b));
    let count = body::markers::EVAL_MARKER_COUNT;
    (0..count).map(|m| ((a[m] - a[0]) - (b[m] - b[0])).norm()).sum::<f64>() * 1e3 / count as f64
}

#[test]
fn a_followed_training_walk_replays_at_half_and_twice_the_controllers_rates() {
    // The controller removes fixed fractions of its errors per reference step; its rates are
    // those fractions per second. Followed exemplars (follow share 1) of the fixture walk 02_01,
    // trained on itself, replayed for 2 s (the fixture's length) at half, the default and twice
    // the rates. Measured: 6.3, 8.7 and 9.9 mm pelvis-relative, and 2.15, 1.92 and 1.44 m of the
    // capture's 2.32 m (the joint-only controller: 4-6 mm, 1.3-1.8 m): the poses follow at every
    // rate, but the stiffer the servos the more the stance foot slips. A stalled walk covers
    // under a quarter of the capture's distance.
    let files = ["mocap/cmu-asfamc/02/02_01.amc"].map(testdata::fixture);
    let motions = mocap::load_motions(&files, &mocap::ImportOptions::default()).unwrap();
    let config = RegressionConfig { follow_share: 1.0, ..RegressionConfig::default() };
    let database = ExemplarDatabase::build(&motions, 1.0 / 30.0, config, motions[0].figure()).unwrap();
    let figure = motions[0].figure().clone();
    let scene = Scene::flat();
    let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default()).unwrap();
    let truth = motions[0].resampled(30.0).unwrap();
    let frames = truth.len() - 1;
    let capture = (truth.frames()[frames][0] - truth.frames()[0][0]).hypot(truth.frames()[frames][1] - truth.frames()[0][1]);
    for rate in [0.5, 1.0, 2.0] {
        let defaults = ControllerConfig::default();
        let rates = ControllerConfig { reference_step_s: defaults.reference_step_s / rate, ..defaults };
        let mut simulator = Simulator::new(&model).unwrap();
        let mut controller = PoseController::new(&figure, &scene, rates, ControllerKind::Hybrid);
        let start = State { q: truth.frames()[0], qdot: truth.velocity(0) };
        let rollout = active_rollout(&mut simulator, &database, &mut controller, &start, frames, 1, |_| {}).unwrap();
        let end = rollout.states[frames].q;
        let covered = (end[0] - start.q[0]).hypot(end[1] - start.q[1]);
        let error_mm = rollout.states.iter().zip(truth.frames()).map(|(s, q)| relative_marker_error_mm(&figure, &s.q, q)).sum::<f64>() / (frames + 1) as f64;
        eprintln!("rate x{rate}: covered {covered:.2} of {capture:.2} m, {error_mm:.1} mm");
        assert!(rollout.min_root_height_m() > 0.5, "rate x{rate}: fell");
        assert!(covered > 0.5 * capture, "rate x{rate}: covered {covered:.2} of {capture:.2} m");
        assert!(error_mm < 40.0, "rate x{rate}: {error_mm:.1} mm off the capture");
    }
}

#[test]
#[ignore = "needs the shared data"]
fn a_walk_replays_on_exemplars_of_other_people_for_4_seconds() {
    // CMU 16_11 (4.4 s) replayed from its first state by the active policy with the paper's
    // regression and the tracker's follow share (`dynatrack replay`'s defaults), trained on the
    // other subjects' level walks of `scripts/cross-subject.sh` (subject 2's two walks, subject
    // 131's start-walk-stop pair and DeepMimic's walk; all imported at 60 fps as the script does).
    // Measured: 4.22 m covered in 4 s (the capture 3.64 m in its first 4 s), 71.6 mm
    // pelvis-relative (through the script's imports, `dynatrack replay` gives 4.41 m and 68.5
    // mm). With subject 3's walk over obstacles (03_01) among them it stalled after 0.11 m; issue
    // 14's goal is 80 % of the distance and at most 60 mm.
    let data = testdata::shared_data("mocap");
    let options = mocap::ImportOptions { fps: Some(60.0), ..mocap::ImportOptions::default() };
    let load = |paths: &[&str]| mocap::load_motions(&paths.iter().map(|p| data.join("mocap").join(p)).collect::<Vec<_>>(), &options).unwrap();
    let test = load(&["more-cmu/16/16_11.bvh"]).remove(0);
    let training = load(&["cmu-asfamc/02/02_01.amc", "cmu-asfamc/02/02_02.amc", "bvh/131_01.bvh", "bvh/131_02.bvh", "deepmimic/motions/humanoid3d_walk.txt"]);
    let figure = test.figure().clone();
    let database = ExemplarDatabase::build(&training, 1.0 / 30.0, RegressionConfig::default(), &figure).unwrap();
    let scene = Scene::flat();
    let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default()).unwrap();
    let mut simulator = Simulator::new(&model).unwrap();
    let mut controller = PoseController::new(&figure, &scene, ControllerConfig::default(), ControllerKind::Hybrid);
    let start = State { q: test.frames()[0], qdot: test.velocity(0) };
    let frames = 120;
    let rollout = active_rollout(&mut simulator, &database, &mut controller, &start, frames, 1, |_| {}).unwrap();
    let end = rollout.states[frames].q;
    let covered = (end[0] - start.q[0]).hypot(end[1] - start.q[1]);
    let capture = test.pose_at(4.0);
    let captured = (capture[0] - start.q[0]).hypot(capture[1] - start.q[1]);
    let error_mm = (0..=frames).map(|f| relative_marker_error_mm(&figure, &rollout.states[f].q, &test.pose_at(f as f64 / 30.0))).sum::<f64>() / (frames + 1) as f64;
    eprintln!("16_11 on other people's walks: covered {covered:.2} m in 4 s (the capture {captured:.2} m), {error_mm:.1} mm pelvis-relative");
    assert!(rollout.min_root_height_m() > 0.5, "fell: pelvis down to {:.2} m", rollout.min_root_height_m());
    assert!(covered > 0.8 * captured, "covered {covered:.2} of {captured:.2} m");
    assert!(error_mm < 80.0, "{error_mm:.1} mm off the capture");
}
