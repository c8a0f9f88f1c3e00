//! A simulated motion's kinetics held to its kinematics: whether the feet the simulation loads
//! are the feet planted in the motion. Per foot, the share of the 30 Hz steps
//! ([`EVALUATION_STEP_S`]) in which the simulated contact ([`control::kinetics`]: the scene
//! pushes the foot up with more than 2 % of the body weight) agrees with the kinematic contact
//! that the plausibility metrics detect on the same poses ([`Contacts::foot_stance`]: the foot's
//! toe or heel near the surface and still).

use crate::plausibility::{Contacts, MarkerSamples, EVALUATION_STEP_S};
use crate::resimulation::Resimulated;
use body::{Figure, Q};
use control::{Kinetics, KineticsSummary, PerFoot};
use physics::Scene;

/// The kinetics of a re-simulated track in a few numbers (the `kinetics` of `track --json`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct KineticsReport {
    /// The loads' summary.
    #[serde(flatten)]
    pub summary: KineticsSummary,
    /// Per foot, the share of the time its simulated contact agrees with its kinematic one.
    pub stance_agreement: PerFoot<f64>,
    /// How often the simulated body was put back onto the estimate (each time its momentum
    /// changed with no force, so the mean vertical force need not be the weight).
    pub reanchors: usize,
}

/// Per foot, the share of 30 Hz steps over `poses` (of `figure` at `times_s`, in `scene`, the
/// motion `kinetics` simulated) in which the simulated and the kinematic contact agree (NaN
/// without a step or a simulated frame).
pub fn stance_agreement(kinetics: &Kinetics, figure: &Figure, poses: &[Q], times_s: &[f64], scene: &Scene) -> PerFoot<f64> {
    let stance = Contacts::detect(&MarkerSamples::of_poses(figure, poses, times_s), scene).foot_stance();
    let start_s = times_s.first().copied().unwrap_or_default();
    let frames = &kinetics.frames;
    if frames.is_empty() {
        return PerFoot::new([f64::NAN; 2]);
    }
    PerFoot::new([0, 1].map(|foot| {
        let steps = &stance[foot];
        let agreeing = steps
            .iter()
            .enumerate()
            .filter(|&(k, &kinematic)| {
                let mid_s = start_s + (k as f64 + 0.5) * EVALUATION_STEP_S;
                let frame = frames.partition_point(|f| f.end_s < mid_s).min(frames.len() - 1);
                frames[frame].contact[foot] == kinematic
            })
            .count();
        agreeing as f64 / steps.len() as f64
    }))
}

impl KineticsReport {
    /// The report of a re-simulated track.
    pub fn of(resimulated: &Resimulated) -> KineticsReport {
        let (run, kinetics) = (&resimulated.scored.run, &resimulated.kinetics);
        KineticsReport {
            summary: kinetics.summary(),
            stance_agreement: stance_agreement(kinetics, &run.figure, &run.track.poses, &run.track.times_s, &run.scene),
            reanchors: resimulated.reanchored_frames.len(),
        }
    }
}
