//! The plausibility metrics measure what they claim on real motion capture: captured walks,
//! fitted to the figure, stand on the ground (penetration under 5 mm) without skating (under
//! 0.05 m/s), the same capture gives the same values at any frame rate, and a capture carried
//! onto a person of another shape (the synthetic benchmarks' truth) skates less than the capture.

use eval::plausibility::{plausibility_of, Plausibility};
use mocap::{import, ImportOptions, Motion};
use physics::Scene;
use rand::SeedableRng;
use std::path::Path;

/// `path` imported at `fps` (None: its own rate).
fn capture(path: &Path, fps: Option<f64>) -> Motion {
    import(path, &ImportOptions { fps, ..ImportOptions::default() }, |_, _| {}).unwrap_or_else(|e| panic!("{e}")).motion
}

/// A motion's own plausibility on flat ground.
fn own(motion: &Motion) -> Plausibility {
    plausibility_of(motion.figure(), motion.frames(), &motion.times_s(), &Scene::flat())
}

/// Asserts that a capture stands and does not skate.
fn assert_grounded(name: &str, p: &Plausibility) {
    assert!(p.skate_m_per_s < 0.05 && p.penetration_mm < 5.0, "{name}: {p:?}");
}

#[test]
fn captured_walks_stand_still_at_every_frame_rate() {
    let walk = testdata::fixture("mocap/cmu-asfamc/02/02_01.amc");
    let reference = own(&capture(&walk, None));
    assert_grounded("02_01 at 120 Hz", &reference);
    for fps in [60.0, 50.0, 30.0] {
        let p = own(&capture(&walk, Some(fps)));
        assert_grounded(&format!("02_01 at {fps} Hz"), &p);
        let close = (p.skate_m_per_s - reference.skate_m_per_s).abs() < 0.01
            && (p.penetration_mm - reference.penetration_mm).abs() < 0.5
            && (p.float_mm - reference.float_mm).abs() < 1.0
            && (p.flight_s - reference.flight_s).abs() < 0.05
            && (p.jitter_m_per_s3 / reference.jitter_m_per_s3 - 1.0).abs() < 0.15;
        assert!(close, "02_01 at {fps} Hz: {p:?}, at 120 Hz: {reference:?}");
    }
    assert_grounded("SNU 16_15", &own(&capture(&testdata::fixture("mocap/bvh/16_15_snu.bvh"), None)));
    assert_grounded("CMU 16_11", &own(&capture(&testdata::fixture("mocap/bvh/16_11.bvh"), None)));
}

#[test]
#[ignore = "needs the shared data"]
fn whole_captured_walks_stand_still() {
    let data = testdata::shared_data("mocap");
    assert_grounded("02_01", &own(&capture(&data.join("mocap/cmu-asfamc/02/02_01.amc"), Some(60.0))));
    assert_grounded("16_11", &own(&capture(&data.join("mocap/more-cmu/16/16_11.bvh"), Some(60.0))));
    for walk in ["16_13", "16_15", "16_17", "16_19", "16_47", "16_57"] {
        let path = data.join(format!("mocap/more-cmu/16-snu-30fps/{walk}.bvh"));
        assert_grounded(walk, &own(&capture(&path, None)));
    }
}

#[test]
fn a_capture_carried_onto_another_shape_keeps_its_feet_planted() {
    let scene = Scene::flat();
    for (name, path) in [("02_01", "mocap/cmu-asfamc/02/02_01.amc"), ("SNU 16_15", "mocap/bvh/16_15_snu.bvh")] {
        let motion = capture(&testdata::fixture(path), Some(30.0));
        let reference = own(&motion);
        for seed in 1..=3 {
            let person = synth::jittered_figure(motion.figure(), 0.1, &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed)).unwrap_or_else(|e| panic!("{e}"));
            let carried = synth::carry_onto(motion.figure(), &person, motion.frames(), 1.0 / 30.0, &scene);
            let p = plausibility_of(&person, &carried, &motion.times_s(), &scene);
            assert!(p.skate_m_per_s < 0.02 && p.penetration_mm < 5.0, "{name} on person {seed}: {p:?}");
            assert!(p.skate_m_per_s < reference.skate_m_per_s, "{name} on person {seed}: {p:?}, the capture: {reference:?}");
        }
        assert_eq!(synth::carry_onto(motion.figure(), motion.figure(), motion.frames(), 1.0 / 30.0, &scene), motion.frames(), "{name} on its own figure");
    }
}
