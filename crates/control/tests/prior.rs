//! The exemplar prior: exact neighbours, exact recall of a training successor, and replay of a
//! training walk in the physics.

use body::{Figure, DOF_COUNT};
use control::*;
use mocap::Motion;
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

#[test]
fn neighbour_search_is_exact() {
    let database = ExemplarDatabase::build(&[swinging_motion()], 1.0 / 30.0, RegressionConfig::default(), &Figure::default()).unwrap();
    let mut scratch = QueryScratch::default();
    let mut q = swinging_motion().frames()[17];
    q[7] += 0.05;
    let qdot = [0.2; DOF_COUNT];
    let found = database.neighbours(&q, &qdot, &mut scratch);
    let mut all: Vec<(f64, usize)> = database.all_distances(&q, &qdot).into_iter().enumerate().map(|(i, d)| (d, i)).collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(found.len(), 8);
    for (a, b) in found.iter().zip(&all) {
        assert_eq!(a.1, b.1);
        assert!((a.0 - b.0).abs() < 1e-12);
    }
}

#[test]
fn a_narrow_kernel_recalls_the_exemplar_successor() {
    let motion = swinging_motion().resampled(30.0).unwrap();
    let config = RegressionConfig { kernel_scale: 1e-3, ..RegressionConfig::default() };
    let database = ExemplarDatabase::build(&[motion.clone()], 1.0 / 30.0, config, motion.figure()).unwrap();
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
fn replay_of_a_training_walk_keeps_walking_for_5_seconds() {
    let Some(dir) = testdata::shared_data("mocap") else { return };
    let mocap_dir = dir.join("mocap");
    // Five walks: the replayed one and four others (CMU subjects 2, 3 and 131).
    let files = ["cmu-asfamc/02/02_01.amc", "cmu-asfamc/02/02_02.amc", "cmu-asfamc/03/03_01.amc", "bvh/131_01.bvh", "bvh/131_02.bvh"].map(|f| mocap_dir.join(f));
    let motions = mocap::load_motions(&files, &mocap::ImportOptions::default()).unwrap();
    let database = ExemplarDatabase::build(&motions, 1.0 / 30.0, RegressionConfig::default(), motions[0].figure()).unwrap();
    let figure = motions[0].figure().clone();
    let scene = Scene::flat();
    let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default()).unwrap();
    let mut simulator = Simulator::new(&model).unwrap();
    let mut controller = PoseController::new(&figure, &scene, ControllerConfig::default(), ControllerKind::Hybrid);
    let start = State { q: motions[0].frames()[0], qdot: motions[0].velocity(0) };
    let rollout = active_rollout(&mut simulator, &database, &mut controller, &start, 150, |_| {}).unwrap();
    assert!(rollout.min_root_height_m() > 0.5, "fell: pelvis down to {:.2} m", rollout.min_root_height_m());
    // Still walking: at least 3 m covered in 5 s, and half a metre in the last second.
    let at = |frame: usize| rollout.states[frame].q;
    let covered = |a: usize, b: usize| (at(b)[0] - at(a)[0]).hypot(at(b)[1] - at(a)[1]);
    assert!(covered(0, 150) > 3.0, "covered only {:.2} m", covered(0, 150));
    assert!(covered(120, 150) > 0.5, "covered only {:.2} m in the last second", covered(120, 150));
}
