//! µs per silhouette likelihood evaluation of one pose over the 4 views of the `ring4` rig at
//! the working resolution (also through lenses distorted as the Pose2Sim demo's cameras are), and
//! per coupled (two-frame) evaluation, at the working and at the coarse resolution.
#![allow(missing_docs)] // criterion_group! defines an undocumented public function.
use body::Figure;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use vision::{rig, LikelihoodConfig, Mask, Observation, SilhouetteLikelihood};

fn likelihood(c: &mut Criterion) {
    let figure = Figure::default();
    let cameras = rig("ring4").unwrap();
    let mut q = figure.neutral_pose();
    for (dof, v) in q.iter_mut().enumerate().skip(6) {
        *v += 0.15 * ((dof as f64) * 0.9).sin();
    }
    let frames = figure.forward(&q);
    let masks: Vec<Mask> = cameras
        .iter()
        .map(|camera| {
            let mut m = Mask::new(camera.width, camera.height);
            vision::render_silhouette(&figure, &frames, camera, &mut m);
            m
        })
        .collect();
    let config = LikelihoodConfig::default();
    let observation = Observation::from_full_resolution(&masks, config.downscale);
    let likelihood = SilhouetteLikelihood::new(&cameras, config);
    let mut scratch = likelihood.scratch();
    let mut p = q;
    p[0] += 0.02;
    c.bench_function("likelihood_4_views", |b| b.iter(|| likelihood.log_likelihood(&figure, black_box(&p), &observation, &mut scratch)));
    // The Pose2Sim demo's cameras (Calib.qca.txt): k1 ≈ −0.047, k2 ≈ 0.137, tangential ≈ 0.0006.
    let distorted_cameras: Vec<_> = cameras.iter().map(|c| vision::Camera { dist: [-0.047, 0.137, 0.0006, 0.0005, 0.0], ..c.clone() }).collect();
    let distorted = SilhouetteLikelihood::new(&distorted_cameras, config);
    let mut distorted_scratch = distorted.scratch();
    c.bench_function("likelihood_4_views_distorted", |b| b.iter(|| distorted.log_likelihood(&figure, black_box(&p), &observation, &mut distorted_scratch)));
    let qdot = [0.1; body::DOF_COUNT];
    c.bench_function("coupled_likelihood_4_views", |b| {
        b.iter(|| likelihood.coupled_log_likelihood(&figure, black_box(&p), &qdot, 1.0 / 30.0, &observation, &observation, &mut scratch))
    });
    // The coarse likelihood of the first annealing layers (`coarse_layers`): twice the downscale.
    let coarse = likelihood.coarse(&cameras);
    let coarse_observation = Observation::from_full_resolution(&masks, coarse.config().downscale);
    let mut coarse_scratch = coarse.scratch();
    c.bench_function("coupled_likelihood_4_views_coarse", |b| {
        b.iter(|| coarse.coupled_log_likelihood(&figure, black_box(&p), &qdot, 1.0 / 30.0, &coarse_observation, &coarse_observation, &mut coarse_scratch))
    });
}

criterion_group!(benches, likelihood);
criterion_main!(benches);
