//! The tracker's output as one simulated motion (`track --estimate simulated`): the mean
//! estimate re-simulated ([`control::resimulate`]) in the sequence's scene, with the tracker's
//! figure, physics and controller settings, and scored as the mean is.

use crate::score::{score, ScoredTrack};
use crate::EvalError;
use control::{resimulate, ControllerKind, PoseController};
use physics::{PhysicsModel, Simulator};
use track::{Track, TrackConfig, TrackOutcome};

/// The mean track of `scored` (tracked with `config`) re-simulated and scored, with the frames
/// at which it was re-anchored to the mean; the time taken is added to the run's.
pub fn resimulated(scored: &ScoredTrack, config: &TrackConfig) -> Result<(ScoredTrack, Vec<usize>), EvalError> {
    let run = &scored.run;
    let started = std::time::Instant::now();
    let model = PhysicsModel::new(&run.figure, &run.scene, &config.physics)?;
    let mut simulator = Simulator::new(&model)?;
    let mut controller = PoseController::new(&run.figure, &run.scene, config.controller, ControllerKind::Hybrid);
    let simulation = resimulate(&mut simulator, &mut controller, &run.track.poses, &run.track.times_s)?;
    let track = Track { poses: simulation.poses, ..run.track.clone() };
    let seconds = run.seconds + started.elapsed().as_secs_f64();
    Ok((score(TrackOutcome { track, seconds, ..run.clone() }), simulation.reanchored_frames))
}
