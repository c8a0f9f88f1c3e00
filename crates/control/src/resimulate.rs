//! An estimate made one physically valid motion: the hybrid [`PoseController`] follows the
//! estimated poses as its desired poses, frame by frame from the first, through the same
//! [`Simulator`] as the physics prior, so that contacts, penetration, foot skate and kinetics are
//! those of one simulated body (the desired pose is the estimate smoothed over a few frames,
//! [`TARGET_SMOOTHING_FRAMES`]). The body walks by its own contacts and drifts from the estimate;
//! where at the end of a frame its 15 evaluation markers are on average more than
//! [`REANCHOR_DISTANCE_M`] from the estimate's, it is put back onto the estimate (re-anchored:
//! the estimated pose, at the velocity of the estimate's last frame), and the re-anchorings are
//! counted. Between re-anchorings the motion is a simulation. Its kinetics (contact forces per
//! foot, centres of pressure, servo torques: [`crate::kinetics`]) are recorded frame by frame.

use crate::kinetics::Kinetics;
use crate::{ControlError, PoseController};
use body::markers::EVAL_MARKER_COUNT;
use body::{Figure, DOF_COUNT, Q};
use physics::{Simulator, State};

/// A simulated body this far from the estimate is re-anchored to it: mean distance of the 15
/// evaluation markers, m.
pub const REANCHOR_DISTANCE_M: f64 = 0.1;

/// Frames on either side of a frame whose estimates make its desired pose ([`smoothed`]).
pub const TARGET_SMOOTHING_FRAMES: usize = 2;

/// The re-simulated estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct Resimulation {
    /// The simulated pose at every frame of the estimate.
    pub poses: Vec<Q>,
    /// The frames at which the body was re-anchored to the estimate (at the end of the frame's
    /// simulation, after its kinetics).
    pub reanchored_frames: Vec<usize>,
    /// The simulated loads of every frame after the first.
    pub kinetics: Kinetics,
}

/// The desired pose of frame `f`: the mean of the estimate over [`TARGET_SMOOTHING_FRAMES`] on
/// either side (fewer at the ends). Following the raw mean, whose frames scatter by centimetres,
/// shook the body: on the development sequence (CMU 02_02 in 4 views, trained on other people)
/// jitter 3,860 instead of 2,860 m/s³, 15 instead of 13 re-anchorings, 98.5 instead of 94.0 mm.
fn smoothed(estimate: &[Q], f: usize) -> Q {
    let (first, last) = (f.saturating_sub(TARGET_SMOOTHING_FRAMES), (f + TARGET_SMOOTHING_FRAMES).min(estimate.len() - 1));
    let count = (last - first + 1) as f64;
    std::array::from_fn(|d| estimate[first..=last].iter().map(|q| q[d]).sum::<f64>() / count)
}

/// The velocity of poses `a` to `b` over `dt_s`, m/s and rad/s.
fn velocity(a: &Q, b: &Q, dt_s: f64) -> Q {
    std::array::from_fn::<f64, DOF_COUNT, _>(|d| (b[d] - a[d]) / dt_s)
}

/// Mean distance of the 15 evaluation markers of two poses of `figure`, m.
fn marker_distance_m(figure: &Figure, a: &Q, b: &Q) -> f64 {
    let (a, b) = (figure.marker_positions(a), figure.marker_positions(b));
    a.iter().zip(&b).take(EVAL_MARKER_COUNT).map(|(p, q)| (p - q).norm()).sum::<f64>() / EVAL_MARKER_COUNT as f64
}

/// Re-simulates `estimate` (poses of the simulator's figure at `times_s`, increasing, at least
/// one) from its first pose, at the velocity of its first frame, with `controller` following it.
pub fn resimulate(simulator: &mut Simulator<'_>, controller: &mut PoseController<'_>, estimate: &[Q], times_s: &[f64]) -> Result<Resimulation, ControlError> {
    let figure = simulator.model().figure();
    let mut kinetics = Kinetics::new(figure.mass_kg());
    let Some(first) = estimate.first() else { return Ok(Resimulation { poses: Vec::new(), reanchored_frames: Vec::new(), kinetics }) };
    let start_velocity = match (estimate.get(1), times_s.get(1)) {
        (Some(next), Some(t)) => velocity(first, next, t - times_s[0]),
        _ => [0.0; DOF_COUNT],
    };
    simulator.set_state(&State { q: *first, qdot: start_velocity });
    let mut poses = vec![*first];
    let mut reanchored_frames = Vec::new();
    for f in 1..estimate.len() {
        let dt_s = times_s[f] - times_s[f - 1];
        controller.set_target(&smoothed(estimate, f));
        let (_, loads) = simulator.step_with_loads(dt_s, controller)?;
        kinetics.push(times_s[f - 1], times_s[f], loads);
        let mut pose = simulator.state().q;
        if marker_distance_m(figure, &pose, &estimate[f]) > REANCHOR_DISTANCE_M {
            pose = estimate[f];
            simulator.set_state(&State { q: pose, qdot: velocity(&estimate[f - 1], &estimate[f], dt_s) });
            reanchored_frames.push(f);
        }
        poses.push(pose);
    }
    Ok(Resimulation { poses, reanchored_frames, kinetics })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ControllerConfig, ControllerKind};
    use physics::{PhysicsConfig, PhysicsModel, Scene};

    #[test]
    fn a_standing_estimate_is_simulated_standing_and_a_gliding_one_is_reanchored() {
        let (figure, scene) = (Figure::default(), Scene::flat());
        let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default()).unwrap();
        let mut simulator = Simulator::new(&model).unwrap();
        let mut controller = PoseController::new(&figure, &scene, ControllerConfig::default(), ControllerKind::Hybrid);
        let times_s: Vec<f64> = (0..31).map(|f| f as f64 / 30.0).collect();
        let mut estimate = vec![figure.neutral_pose(); times_s.len()];
        let standing = resimulate(&mut simulator, &mut controller, &estimate, &times_s).unwrap();
        assert!(standing.reanchored_frames.is_empty(), "{:?}", standing.reanchored_frames);
        let drift = marker_distance_m(&figure, &standing.poses[30], &estimate[30]);
        assert!(drift < 0.02, "the standing body drifted {drift:.3} m");
        // The estimate glides sideways at 1 m/s from frame 10, which a standing body cannot do:
        // it is re-anchored once it is 0.1 m behind, and again as the estimate moves on.
        for (f, q) in estimate.iter_mut().enumerate().skip(10) {
            q[1] += (f - 10) as f64 / 30.0;
        }
        let gliding = resimulate(&mut simulator, &mut controller, &estimate, &times_s).unwrap();
        let frames = &gliding.reanchored_frames;
        assert!(frames.len() >= 2 && frames[0] > 12, "{frames:?}");
        assert!(frames.iter().all(|&f| gliding.poses[f] == estimate[f]));
    }
}
