//! A walking motion built from published normative gait curves, for the demo and tests that
//! must run with no motion capture at hand.
//!
//! The sagittal joint angles over a gait cycle follow the shapes of Winter's (2009) normative
//! adult data: the hip flexes to about 30° at heel strike and extends to about 10° at toe-off
//! (a cosine); the knee flexes about 15° in loading response and about 60° in swing (two
//! Gaussian bumps on a 3° offset); the shoulders swing ±15° against the same-side leg with the
//! elbows bent 20°.
//!
//! The root then follows the feet, so that the standing foot does not slide: a standing foot (by gait phase, the
//! first 60 % of its cycle from heel strike) pivots about its lowest sole point, which stays where
//! it is from frame to frame (without ankles, the other foot of a double support slides),
//! and the root's height puts the lowest sole point on the ground (without ankles to lift it, a
//! swinging toe can pass up to a few centimetres lower than the standing foot, which then floats
//! for those frames). The cadence is then set so
//! that the walk has the speed asked for: at 1.1 m/s the stride comes out at 1.21 m and the
//! cadence at 0.91 strides/s (healthy adults: about 1.3 m and 0.85).

use body::markers::SOLES;
use body::{Figure, Q};
use mocap::Motion;

/// Toe and heel (m) of the left and the right foot.
type SolePoints = [[nalgebra::Vector3<f64>; 2]; 2];

/// Walking of `figure` along +x for `seconds` at `speed_m_s`, sampled at `fps`, starting at
/// gait phase `phase` (0-1).
pub fn normative_walk(figure: &Figure, seconds: f64, speed_m_s: f64, phase: f64, fps: f64) -> Result<Motion, mocap::MocapError> {
    // The stride these joint curves make, rolling over the rigid feet: one cycle, finely sampled.
    let samples = 400;
    let cycle = planted(figure, (0..=samples).map(|k| phase + k as f64 / samples as f64).collect());
    let stride_m = cycle.last().map_or(1.0, |q| q[0]).max(0.1);
    let cycles_per_s = speed_m_s / stride_m;
    let cycles: Vec<f64> = (0..=(seconds * fps).round() as usize).map(|f| phase + cycles_per_s * f as f64 / fps).collect();
    Motion::new(figure.clone(), fps, planted(figure, cycles))
}

/// The joint angles at `cycles` gait cycles (the left leg's phase), the root at the origin.
fn joint_pose(figure: &Figure, cycles: f64) -> Q {
    let dof = |name: &str| body::skeleton::dof_index(name).unwrap_or(0);
    let mut q = figure.neutral_pose();
    for (side, offset) in [("l", 0.0), ("r", 0.5)] {
        let p = (cycles + offset).rem_euclid(1.0);
        let hip_flexion = 10f64.to_radians() + 20f64.to_radians() * (std::f64::consts::TAU * p).cos();
        let bump = |centre: f64, width: f64| (-((p - centre) / width).powi(2)).exp();
        let knee_flexion = (3.0 + 12.0 * bump(0.15, 0.08) + 57.0 * bump(0.72, 0.11)).to_radians();
        q[dof(&format!("{side}hip_y"))] = -hip_flexion;
        q[dof(&format!("{side}knee_y"))] = knee_flexion;
        // The arm swings against the same-side leg.
        q[dof(&format!("{side}sho_y"))] = 15f64.to_radians() * (std::f64::consts::TAU * p).cos();
        q[dof(&format!("{side}elb_y"))] = -20f64.to_radians();
    }
    q[dof("lsho_x")] = 0.08;
    q[dof("rsho_x")] = -0.08;
    q
}

/// Share of the gait cycle a foot is on the ground, from its heel strike (Winter: about 60 %).
const STANCE_SHARE: f64 = 0.6;

/// The poses at `cycles` (see [`joint_pose`]) with the root following the feet (see the module
/// documentation); the root starts at x = 0.
fn planted(figure: &Figure, cycles: Vec<f64>) -> Vec<Q> {
    let mut frames: Vec<Q> = cycles.iter().map(|&c| joint_pose(figure, c)).collect();
    // Which feet are on the ground, by gait phase (left, right).
    let stance = |c: f64| [c.rem_euclid(1.0) < STANCE_SHARE, (c + 0.5).rem_euclid(1.0) < STANCE_SHARE];
    // Sole points relative to the root's position (the root turns only with the legs).
    let local = |q: &Q| {
        let mut at_origin = *q;
        at_origin[..3].fill(0.0);
        let markers = figure.marker_positions(&at_origin);
        SOLES.map(|foot| foot.map(|m| markers[m]))
    };
    // The lowest sole point among the feet allowed: (foot, point, position).
    let lowest = |feet: &[[nalgebra::Vector3<f64>; 2]; 2], allowed: [bool; 2]| {
        let (foot, point) = (0..2)
            .filter(|&f| allowed[f])
            .flat_map(|f| (0..2).map(move |p| (f, p)))
            .min_by(|a, b| feet[a.0][a.1].z.total_cmp(&feet[b.0][b.1].z))
            .unwrap_or((0, 0));
        (foot, point, feet[foot][point])
    };
    let mut previous: Option<(SolePoints, [bool; 2], f64)> = None;
    for (q, &c) in frames.iter_mut().zip(&cycles) {
        let feet = local(q);
        // Nothing goes below the ground.
        let (_, _, ground) = lowest(&feet, [true, true]);
        q[2] = -ground.z;
        q[0] = match previous {
            None => 0.0,
            // Last frame's lowest sole point of a standing foot keeps its horizontal place.
            Some((last_feet, last_stance, last_x)) => {
                let (foot, point, pivot) = lowest(&last_feet, last_stance);
                last_x + pivot.x - feet[foot][point].x
            }
        };
        previous = Some((feet, stance(c), q[0]));
    }
    frames
}

#[cfg(test)]
mod tests {
    use super::*;
    use body::markers::MARKER_COUNT;

    #[test]
    fn the_walk_keeps_its_speed_and_its_standing_foot_pivots() {
        let figure = Figure::default();
        let fps = 60.0;
        let walk = normative_walk(&figure, 6.0, 1.1, 0.2, fps).unwrap();
        let speed = walk.mean_horizontal_speed_m_s();
        assert!((speed - 1.1).abs() < 0.05, "speed {speed:.3} m/s");
        let markers: Vec<_> = walk.frames().iter().map(|q| figure.marker_positions(q)).collect();
        assert_eq!(markers[0].len(), MARKER_COUNT);
        let soles = SOLES.as_flattened();
        let mut planted_slides = Vec::new();
        for (f, pair) in markers.windows(2).enumerate() {
            let lowest = soles.iter().map(|&s| pair[1][s].z).fold(f64::INFINITY, f64::min);
            assert!(lowest.abs() < 1e-9, "frame {}: the lowest sole point is {lowest} m from the ground", f + 1);
            // The sole point on the ground in both frames stays put (a pivot, not a slide).
            for &s in soles {
                if pair[0][s].z.abs() < 1e-9 && pair[1][s].z.abs() < 1e-9 {
                    planted_slides.push((pair[1][s] - pair[0][s]).xy().norm());
                }
            }
        }
        assert!(planted_slides.len() > walk.len() / 2, "{} planted pairs", planted_slides.len());
        // Without ankles both feet cannot stay put in double support: the other foot slides there.
        let pivoting = planted_slides.iter().filter(|&&d| d < 1e-3).count() as f64 / planted_slides.len() as f64;
        assert!(pivoting > 0.75, "only {:.0} % of the planted sole points stay put", 100.0 * pivoting);
    }
}
