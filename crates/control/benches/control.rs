//! The active policy's costs: an exemplar query (k = 8) on about 3,000 exemplars, one hybrid
//! controller solve, and one active-policy particle for one 1/60 s frame (regression +
//! controller + simulation).
#![allow(missing_docs)] // criterion_group! defines an undocumented public function.
use body::Figure;
use control::*;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use mocap::Motion;
use physics::{PhysicsConfig, PhysicsModel, Scene, Simulator, State};

/// A 50 s walking-like motion at 60 Hz (3,000 exemplars).
fn training() -> Motion {
    let figure = Figure::default();
    let frames = (0..3001)
        .map(|f| {
            let t = f as f64 / 60.0;
            let mut q = figure.neutral_pose();
            q[0] = 1.2 * t;
            for (dof, value) in q.iter_mut().enumerate().skip(6) {
                *value = 0.3 * (6.0 * t + 0.7 * dof as f64).sin() * (1.0 + 0.2 * (0.3 * t).sin());
            }
            q
        })
        .collect();
    Motion::new(figure, 60.0, frames).unwrap()
}

fn benches(c: &mut Criterion) {
    let motion = training();
    let database = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 60.0, RegressionConfig::default(), motion.figure()).unwrap();
    let (q, qdot) = (motion.frames()[1234], motion.velocity(1234));
    let mut scratch = QueryScratch::default();
    c.bench_function(&format!("exemplar_query_{}_exemplars", database.len()), |b| b.iter(|| database.predict(black_box(&q), &qdot, 0.0, &mut scratch)));
    let figure = motion.figure().clone();
    let scene = Scene::flat();
    let mut controller = PoseController::new(&figure, &scene, ControllerConfig::default(), ControllerKind::Hybrid);
    controller.set_target(&motion.frames()[1236]);
    let state = State { q, qdot };
    c.bench_function("hybrid_controller_solve", |b| b.iter(|| controller.joint_rates(black_box(&state))));
    let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default()).unwrap();
    let mut simulator = Simulator::new(&model).unwrap();
    c.bench_function("active_particle_frame_1_60s", |b| {
        b.iter(|| {
            simulator.set_state(&state);
            controller.set_target(&database.predict(&state.q, &state.qdot, 0.0, &mut scratch));
            simulator.step(1.0 / 60.0, &mut controller).unwrap()
        })
    });
}

criterion_group!(group, benches);
criterion_main!(group);
