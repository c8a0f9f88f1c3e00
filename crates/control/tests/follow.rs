//! The exemplar prior beyond eq. 3: following one exemplar through time, mirrored training
//! motions, and exemplars shared by people of other sizes.

use body::{Dimensions, Figure};
use control::*;
use mocap::Motion;

/// A walk-like motion of `figure` at 30 frames/s: the root moving along +x at 1 m/s and every
/// joint swinging at 1 Hz with its own phase, so that no two frames of a cycle are alike.
fn cyclic_motion(figure: &Figure, seconds: f64) -> Motion {
    let scale = figure.dimensions().standing_root_height_m();
    let frames = (0..(seconds * 30.0) as usize)
        .map(|f| {
            let t = f as f64 / 30.0;
            let mut q = figure.neutral_pose();
            q[0] = scale * t;
            q[2] = scale * (1.0 + 0.02 * (std::f64::consts::TAU * 2.0 * t).cos());
            for (dof, value) in q.iter_mut().enumerate().skip(6) {
                *value = 0.3 * (std::f64::consts::TAU * t + dof as f64).sin();
            }
            q
        })
        .collect();
    Motion::new(figure.clone(), 30.0, frames).unwrap()
}

#[test]
fn a_follower_moves_on_one_exemplar_a_frame_and_jumps_clear_of_a_motions_end() {
    let figure = Figure::default();
    let motion = cyclic_motion(&figure, 3.0);
    let config = RegressionConfig { follow_share: 1.0, ..RegressionConfig::default() };
    let database = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 30.0, config, &figure).unwrap();
    let (mut scratch, mut cursor) = (QueryScratch::default(), None);
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    let mut followed = Vec::new();
    for f in 0..motion.len() - 1 {
        let q = motion.frames()[f];
        let proposed = database.propose(&q, &motion.velocity(f), 0.0, &mut cursor, &mut rng, &mut scratch);
        followed.push(cursor.unwrap());
        if f < motion.len() - 2 {
            // Along the motion itself, the proposal is the motion's next frame.
            let next = motion.frames()[f + 1];
            let worst = proposed.iter().zip(&next).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-9, "frame {f}: off by {worst}");
        }
    }
    // One exemplar a frame, from the one nearest the first frame.
    assert!(followed.windows(2).all(|w| w[1] == w[0] + 1), "{followed:?}");
    // At the motion's end there is no successor: a held pose jumps to an exemplar with frames
    // after it (the same phase a cycle earlier), never to the dead end.
    let last = motion.len() - 1;
    let q = motion.frames()[last];
    database.propose(&q, &motion.velocity(last), 0.0, &mut cursor, &mut rng, &mut scratch);
    let jumped = cursor.unwrap();
    assert!(jumped + FOLLOWED_FRAMES_AFTER_A_JUMP < database.len(), "jumped to {jumped} of {}", database.len());
    assert!((last - 1).abs_diff(jumped + 30) <= 1, "jumped to {jumped}, not a cycle before {}", last - 1);
}

#[test]
fn mirrored_training_doubles_the_exemplars_and_proposes_the_mirrored_walk() {
    let figure = Figure::default();
    let motion = cyclic_motion(&figure, 2.0);
    let plain = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 30.0, RegressionConfig::default(), &figure).unwrap();
    let config = RegressionConfig { mirror: true, ..RegressionConfig::default() };
    let both = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 30.0, config, &figure).unwrap();
    assert_eq!(both.len(), 2 * plain.len());
    // A frame of the mirrored walk is recalled from the mirrored exemplars: its proposal is the
    // mirrored walk's next frame.
    let mirrored = motion.mirrored();
    let (mut scratch, mut cursor) = (QueryScratch::default(), None);
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    let follow = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 30.0, RegressionConfig { follow_share: 1.0, ..config }, &figure).unwrap();
    let f = 20;
    let proposed = follow.propose(&mirrored.frames()[f], &mirrored.velocity(f), 0.0, &mut cursor, &mut rng, &mut scratch);
    let worst = proposed.iter().zip(&mirrored.frames()[f + 1]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "off by {worst}");
}

#[test]
fn a_person_of_another_size_gets_the_same_joint_angles_and_scaled_lengths() {
    let figure = Figure::default();
    let tall = Figure::new(Dimensions::for_person(1.95, 90.0).unwrap()).unwrap();
    let ratio = tall.dimensions().standing_root_height_m() / figure.dimensions().standing_root_height_m();
    let motion = cyclic_motion(&figure, 2.0);
    let database = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 30.0, RegressionConfig::default(), &tall).unwrap();
    // The tall person walking the same walk geometrically scaled.
    let scaled = cyclic_motion(&tall, 2.0);
    let f = 25;
    let mut scratch = QueryScratch::default();
    let proposed = database.predict(&scaled.frames()[f], &scaled.velocity(f), 0.0, &mut scratch);
    let own = ExemplarDatabase::build(std::slice::from_ref(&motion), 1.0 / 30.0, RegressionConfig::default(), &figure).unwrap();
    let reference = own.predict(&motion.frames()[f], &motion.velocity(f), 0.0, &mut QueryScratch::default());
    for d in 3..body::DOF_COUNT {
        assert!((proposed[d] - reference[d]).abs() < 1e-9, "{}: {} vs {}", body::DOF_NAMES[d], proposed[d], reference[d]);
    }
    assert!((proposed[2] - ratio * reference[2]).abs() < 1e-9, "root height {} vs {}", proposed[2], ratio * reference[2]);
    let step = |q: &body::Q, from: &body::Q| q[0] - from[0];
    assert!((step(&proposed, &scaled.frames()[f]) - ratio * step(&reference, &motion.frames()[f])).abs() < 1e-9);
}
