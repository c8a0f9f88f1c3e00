//! µs per particle for one 1/60 s frame of passive motion (the figure standing and settling on
//! flat ground, state restored before every frame), on one and on two threads; and µs per pose
//! validity check (`Simulator::penetrations`, what every tracker prior runs on every particle).
#![allow(missing_docs)] // criterion_group! defines an undocumented public function.
use body::Figure;
use criterion::{criterion_group, criterion_main, Criterion};
use physics::{Passive, PhysicsConfig, PhysicsModel, Scene, Simulator, State};
use rayon::prelude::*;

const PARTICLES: usize = 64;

fn frame(c: &mut Criterion) {
    let model = PhysicsModel::new(&Figure::default(), &Scene::flat(), &PhysicsConfig::default()).unwrap();
    let mut q = model.figure().neutral_pose();
    q[2] += 0.01;
    q[model_dof("lhip_y")] = -0.3;
    q[model_dof("lknee_y")] = 0.4;
    let start = State::at_rest(q);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        c.bench_function(&format!("frame_1_60s_x{PARTICLES}_particles_{threads}_threads"), |b| {
            b.iter(|| {
                pool.install(|| {
                    (0..PARTICLES).into_par_iter().for_each_init(
                        || Simulator::new(&model).unwrap(),
                        |sim, _| {
                            sim.set_state(&start);
                            sim.step(1.0 / 60.0, &mut Passive).unwrap();
                        },
                    )
                })
            })
        });
    }
    let mut sim = Simulator::new(&model).unwrap();
    c.bench_function("penetrations", |b| b.iter(|| sim.penetrations(criterion::black_box(&q), 0.02)));
}

fn model_dof(name: &str) -> usize {
    body::skeleton::dof_index(name).unwrap()
}

criterion_group!(benches, frame);
criterion_main!(benches);
