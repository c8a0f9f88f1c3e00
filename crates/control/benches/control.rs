//! The active policy's costs: an exemplar query (k = 8) on about 3,000 exemplars (and a query
//! repeated, answered from the last search), one hybrid
//! controller solve, and one active-policy particle for one 1/60 s frame (regression +
//! controller + simulation); and the re-simulation of 1 s of a standing estimate at 30 Hz with
//! the default search (8 samples, beam 4: 32 one-frame simulations a frame) on 1 and 2 workers.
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
    // Two neighbouring frames in turn: a query equal to the last one is answered from it.
    let states = [1234, 1235].map(|f| State { q: motion.frames()[f], qdot: motion.velocity(f) });
    let mut scratch = QueryScratch::default();
    let mut turn = 0;
    let mut next_state = || {
        turn += 1;
        states[turn % 2]
    };
    c.bench_function(&format!("exemplar_query_{}_exemplars", database.len()), |b| {
        b.iter(|| {
            let s = next_state();
            database.predict(black_box(&s.q), &s.qdot, 0.0, &mut scratch)
        })
    });
    c.bench_function("exemplar_query_repeated", |b| b.iter(|| database.predict(black_box(&q), &qdot, 0.0, &mut scratch)));
    let figure = motion.figure().clone();
    let scene = Scene::flat();
    let mut controller = PoseController::new(&figure, &scene, ControllerConfig::default(), ControllerKind::Hybrid);
    controller.set_target(&motion.frames()[1236]);
    let state = State { q, qdot };
    c.bench_function("hybrid_controller_solve", |b| b.iter(|| controller.joint_rates(black_box(&state), physics::StepClock { elapsed_s: 0.0, duration_s: 1.0 / 30.0 })));
    let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default()).unwrap();
    let mut simulator = Simulator::new(&model).unwrap();
    c.bench_function("active_particle_frame_1_60s", |b| {
        b.iter(|| {
            let state = next_state();
            simulator.set_state(&state);
            controller.set_target(&database.predict(&state.q, &state.qdot, 0.0, &mut scratch));
            simulator.step(1.0 / 60.0, &mut controller).unwrap()
        })
    });
    let times_s: Vec<f64> = (0..31).map(|f| f as f64 / 30.0).collect();
    let estimate = vec![figure.neutral_pose(); times_s.len()];
    let model = PhysicsModel::new(&figure, &scene, &ResimulationConfig::default().physics(&PhysicsConfig::default())).unwrap();
    let mut group = c.benchmark_group("resimulation_1s_30hz");
    group.sample_size(10);
    for workers in [1, 2] {
        let mut pool = ResimulationWorker::pool(&model, ResimulationConfig::default().controller(ControllerConfig::default()), workers).unwrap();
        group.bench_function(format!("{workers}_workers"), |b| b.iter(|| resimulate(&mut pool, &ResimulationConfig::default(), black_box(&estimate), &times_s, 1).unwrap()));
    }
    group.finish();
}

criterion_group!(group, benches);
criterion_main!(group);
