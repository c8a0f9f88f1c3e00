//! µs for one 1/60 s frame of passive motion of 64 particles (the figure standing and settling
//! on flat ground, state restored before every frame), on one and on two threads; µs per MuJoCo
//! time step of that figure; and µs per pose validity check (`Simulator::penetrations`, what
//! every tracker prior runs on every particle).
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
        // One simulator per thread, made once (a simulator's data is megabytes), as the tracker's
        // workers are: the bench measures the stepping alone.
        let mut simulators: Vec<Simulator> = (0..threads).map(|_| Simulator::new(&model).unwrap()).collect();
        c.bench_function(&format!("frame_1_60s_x{PARTICLES}_particles_{threads}_threads"), |b| {
            b.iter(|| {
                pool.install(|| {
                    simulators.par_iter_mut().for_each(|sim| {
                        for _ in 0..PARTICLES / threads {
                            sim.set_state(&start);
                            sim.step(1.0 / 60.0, &mut Passive).unwrap();
                        }
                    })
                })
            })
        });
    }
    // One MuJoCo time step (1/300 s) of the standing figure: what MuJoCo itself costs per step
    // of this model, against which a tracker's prediction per particle-frame is measured.
    let mut sim = Simulator::new(&model).unwrap();
    c.bench_function("time_step_1_300s", |b| {
        b.iter(|| {
            sim.set_state(&start);
            sim.step(1.0 / 300.0, &mut Passive).unwrap()
        })
    });
    c.bench_function("penetrations", |b| b.iter(|| sim.penetrations(criterion::black_box(&q), 0.02)));
}

fn model_dof(name: &str) -> usize {
    body::skeleton::dof_index(name).unwrap()
}

criterion_group!(benches, frame);
criterion_main!(benches);
