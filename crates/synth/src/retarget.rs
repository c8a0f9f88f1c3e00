//! A motion carried onto a person of another shape: the capture's joint angles on the person's
//! segments, raised or lowered to the capture's floor, with the root's horizontal path corrected
//! so that the feet the capture plants stay planted.
//!
//! Scaling the segments under the capture's joint angles and root path makes a planted foot
//! slide: a leg 10 % longer swings its foot 10 % further about the hip while the hip moves as the
//! capture's did (0.03-0.09 m/s of skate on walks carried onto a figure with a shape jitter of
//! 0.1, against the captures' 0.03-0.04). The root's horizontal displacement is therefore
//! corrected, step by step, by minus the person's sole points' displacements, averaged with
//! weights that say how planted each point is in the capture (near the floor and slow). This is
//! the root adjustment of footskate clean-up (Kovar, Schreiner and Gleicher, "Footskate cleanup
//! for motion capture editing", SCA 2002: constrained feet hold still) without their per-limb IK:
//! the joint angles stay the capture's, so the person moves as the captured person did, and the
//! feet hold still where the capture's own fit let them slide a little. A step in which no sole
//! point is planted (flight, in a jog) takes the correction interpolated between the planted
//! steps around it: a ballistic body keeps its horizontal velocity.

use body::markers::SOLES;
use body::{Figure, Q};
use physics::Scene;

/// A capture's sole point below this height above the surface is fully planted, m.
const PLANTED_HEIGHT_M: f64 = 0.02;
/// Above this height it is not planted at all (linear in between), m.
const LIFTED_HEIGHT_M: f64 = 0.05;
/// A capture's sole point sliding slower than this is fully planted, m/s.
const PLANTED_SPEED_M_S: f64 = 0.25;
/// Faster than this it is not planted at all (linear in between): the swing foot skimming the
/// floor, m/s.
const SWINGING_SPEED_M_S: f64 = 0.6;

/// 1 below `low`, 0 above `high`, linear in between.
fn ramp_down(value: f64, low: f64, high: f64) -> f64 {
    ((high - value) / (high - low)).clamp(0.0, 1.0)
}

/// The capture's `poses` (of `captured`, one every `step_s` seconds, in `scene`) on `person`:
/// lifted by the difference of their floors ([`mocap::floor_height_m`]: a shorter leg would float,
/// a longer one sink), and with the root's horizontal path corrected so that the sole points the
/// capture plants hold still on the person. On the capture's own figure, the poses unchanged.
pub fn carry_onto(captured: &Figure, person: &Figure, poses: &[Q], step_s: f64, scene: &Scene) -> Vec<Q> {
    if person.dimensions() == captured.dimensions() {
        // The capture's own figure (no shape jitter): the motion as it is, a simulated one still
        // a simulation.
        return poses.to_vec();
    }
    let floor_m = mocap::floor_height_m(captured, poses);
    let lift_m = floor_m - mocap::floor_height_m(person, poses);
    let soles = |figure: &Figure, q: &Q| {
        let markers = figure.marker_positions(q);
        SOLES.as_flattened().iter().map(|&m| markers[m]).collect::<Vec<_>>()
    };
    let (theirs, ours): (Vec<_>, Vec<_>) = poses.iter().map(|q| (soles(captured, q), soles(person, q))).unzip();
    // Per step from frame f - 1 to f, the root's horizontal correction (m), where a point is planted.
    let corrections: Vec<Option<nalgebra::Vector2<f64>>> = (1..poses.len())
        .map(|f| {
            let (mut weighted, mut total) = (nalgebra::Vector2::zeros(), 0.0);
            for k in 0..theirs[f].len() {
                let (a, b) = (theirs[f - 1][k], theirs[f][k]);
                let height = 0.5 * (a.z + b.z) - floor_m - scene.support_height_m(0.5 * (a.x + b.x), 0.5 * (a.y + b.y));
                let speed = (b - a).xy().norm() / step_s;
                let weight = ramp_down(height, PLANTED_HEIGHT_M, LIFTED_HEIGHT_M) * ramp_down(speed, PLANTED_SPEED_M_S, SWINGING_SPEED_M_S);
                weighted -= weight * (ours[f][k] - ours[f - 1][k]).xy();
                total += weight;
            }
            (total > 1e-6).then(|| weighted / total)
        })
        .collect();
    let corrections = interpolated(&corrections);
    let mut offset = nalgebra::Vector2::zeros();
    poses
        .iter()
        .enumerate()
        .map(|(f, q)| {
            if f > 0 {
                offset += corrections[f - 1];
            }
            let mut q = *q;
            q[0] += offset.x;
            q[1] += offset.y;
            q[2] += lift_m;
            q
        })
        .collect()
}

/// `values` with every gap filled linearly between the known values around it (held at the
/// ends; all zero when none is known).
fn interpolated(values: &[Option<nalgebra::Vector2<f64>>]) -> Vec<nalgebra::Vector2<f64>> {
    let known: Vec<(usize, nalgebra::Vector2<f64>)> = values.iter().enumerate().filter_map(|(i, v)| v.map(|v| (i, v))).collect();
    (0..values.len())
        .map(|i| {
            let after = known.partition_point(|&(k, _)| k < i);
            match (after.checked_sub(1).map(|j| known[j]), known.get(after)) {
                (_, Some(&(k, v))) if k == i => v,
                (Some((a, va)), Some(&(b, vb))) => va + (vb - va) * ((i - a) as f64 / (b - a) as f64),
                (Some((_, v)), None) | (None, Some(&(_, v))) => v,
                (None, None) => nalgebra::Vector2::zeros(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_are_filled_linearly_and_held_at_the_ends() {
        let v = |x: f64| Some(nalgebra::Vector2::new(x, -x));
        let filled = interpolated(&[None, v(1.0), None, None, v(4.0), None]);
        let xs: Vec<f64> = filled.iter().map(|c| c.x).collect();
        assert_eq!(xs, vec![1.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
        assert!(interpolated(&[None, None]).iter().all(|c| c.norm() == 0.0));
    }
}
