//! The tracker's output as one simulated motion (`track --estimate simulated`): the mean
//! estimate re-simulated ([`control::resimulate`]) in the sequence's scene, with the tracker's
//! figure, physics and controller settings, and scored as the mean is.

use crate::tracking::{ground_truth, scored, sequence_scene, TrackOutcome};
use crate::EvalError;
use control::{resimulate, ControllerKind, PoseController};
use physics::{PhysicsModel, Simulator};
use track::{Track, TrackConfig};
use vision::Sequence;

/// What a track outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Estimate {
    /// The particles' weighted mean pose at every frame.
    Mean,
    /// The mean re-simulated: one physically valid motion.
    Simulated,
}

impl Estimate {
    /// The names on the command line.
    pub const NAMES: [&'static str; 2] = ["mean", "simulated"];

    /// The estimate named `name`.
    pub fn from_name(name: &str) -> Option<Estimate> {
        match name {
            "mean" => Some(Estimate::Mean),
            "simulated" => Some(Estimate::Simulated),
            _ => None,
        }
    }
}

/// The mean track of `outcome` (on `sequence`, tracked with `config`) re-simulated and scored,
/// with the frames at which it was re-anchored to the mean; the time taken is added to the
/// outcome's.
pub fn resimulated(outcome: &TrackOutcome, sequence: &Sequence, config: &TrackConfig) -> Result<(TrackOutcome, Vec<usize>), EvalError> {
    let scene = sequence_scene(sequence)?;
    let truth = ground_truth(sequence)?;
    let started = std::time::Instant::now();
    let model = PhysicsModel::new(&outcome.figure, &scene, &config.physics)?;
    let mut simulator = Simulator::new(&model)?;
    let mut controller = PoseController::new(&outcome.figure, &scene, config.controller, ControllerKind::Hybrid);
    let simulation = resimulate(&mut simulator, &mut controller, &outcome.track.poses, &outcome.track.times_s).map_err(|e| EvalError::Invalid(e.to_string()))?;
    let track = Track { poses: simulation.poses, ..outcome.track.clone() };
    let seconds = outcome.seconds + started.elapsed().as_secs_f64();
    Ok((scored(track, outcome.figure.clone(), seconds, truth.as_ref(), &scene), simulation.reanchored_frames))
}
