//! Forward kinematics with all markers, and the full marker Jacobian (all 19 markers).
#![allow(missing_docs)] // criterion_group! defines an undocumented public function.
use body::Figure;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

fn walking_like_pose(figure: &Figure) -> body::Q {
    let mut q = figure.neutral_pose();
    for (dof, value) in q.iter_mut().enumerate().skip(3) {
        *value += 0.1 * ((dof as f64) * 0.7).sin();
    }
    q
}

fn kinematics(c: &mut Criterion) {
    let figure = Figure::default();
    let q = walking_like_pose(&figure);
    let mut markers = vec![Vector3::zeros(); figure.markers().len()];
    c.bench_function("forward_kinematics_all_markers", |b| {
        b.iter(|| {
            let frames = figure.forward(black_box(&q));
            figure.marker_positions_into(&frames, &mut markers);
            black_box(&markers);
        })
    });
    c.bench_function("marker_jacobian_all_markers", |b| {
        let frames = figure.forward(&q);
        b.iter(|| {
            for marker in 0..figure.markers().len() {
                black_box(figure.marker_jacobian(black_box(&frames), marker));
            }
        })
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
