//! One tracker frame with 4 views: the physics prior with the particle filter (250 particles),
//! and the smooth prior with the annealed filter (5 layers of 250 and of 1000 particles). The sequence
//! is a normative-gait walk rendered in the `ring4` rig; the time per frame is the run over its
//! frames divided by their count. The split between prediction, likelihood and resampling is
//! printed once.
#![allow(missing_docs)] // criterion_group! defines an undocumented public function.
use body::Figure;
use control::{ExemplarDatabase, RegressionConfig};
use criterion::{criterion_group, criterion_main, Criterion};
use synth::normative_walk;
use synth::{synthesize, Noise, SynthOptions};
use physics::{Scene, State};
use std::time::{Duration, Instant};
use track::{sigma_from_training, Filter, MotionModel, Prior, TrackConfig, Tracker};
use vision::{rig, Sequence};

fn frames(c: &mut Criterion) {
    let figure = Figure::default();
    let training = vec![normative_walk(&figure, 6.0, 1.2, 0.0, 30.0).unwrap()];
    let test = normative_walk(&figure, 1.0, 1.1, 0.3, 30.0).unwrap();
    let dir = std::env::temp_dir().join(format!("dynatrack-bench-{}", std::process::id()));
    let options = SynthOptions { fps: 30.0, shape_jitter: 0.05, noise: Noise::Low, seed: 1, scene: "flat".into(), keypoints: None };
    synthesize(&test, &rig("ring4").unwrap(), &options, &dir, |_, _| {}).unwrap();
    let sequence = Sequence::load(&dir).unwrap();
    let scene = Scene::flat();
    let database = ExemplarDatabase::build(&training, 1.0 / 30.0, RegressionConfig::default(), &figure).unwrap();
    let start = State { q: test.frames()[0], qdot: test.velocity(0) };
    let transitions = (sequence.len() - 1) as u32;
    let mut group = c.benchmark_group("tracker_frame_4_views");
    group.sample_size(10);
    let apf5 = Filter::Apf { layers: 5 };
    for (name, prior, filter, particles) in [("physics_pf_250", Prior::Physics, Filter::Pf, 250), ("smooth_apf5_250", Prior::Smooth, apf5, 250), ("smooth_apf5_1000", Prior::Smooth, apf5, 1000)] {
        let mut config = TrackConfig::new(prior, filter, 4);
        config.particles = particles;
        let sigma = sigma_from_training(&MotionModel::new(&config, &figure, &scene, Some(&database)).unwrap(), &training, 1.0 / 30.0);
        let tracker = Tracker::new(&sequence, &figure, &scene, config, Some(&database), sigma).unwrap();
        let timing = tracker.run(start, |_| {}).unwrap().timing;
        let per_frame_ms = |s: f64| 1e3 * s / transitions as f64;
        eprintln!(
            "{name}: per frame observation {:.1} ms, prediction {:.1} ms, likelihood {:.1} ms, resampling {:.2} ms",
            per_frame_ms(timing.observation_s),
            per_frame_ms(timing.prediction_s),
            per_frame_ms(timing.likelihood_s),
            per_frame_ms(timing.resampling_s)
        );
        group.bench_function(name, |b| {
            b.iter_custom(|iterations| {
                let mut total = Duration::ZERO;
                for _ in 0..iterations {
                    let clock = Instant::now();
                    tracker.run(start, |_| {}).unwrap();
                    total += clock.elapsed() / transitions;
                }
                total
            })
        });
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, frames);
criterion_main!(benches);
