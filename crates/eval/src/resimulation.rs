//! The tracker's output as one simulated motion (`track --estimate simulated`) and the source of
//! a track's kinetics: the mean estimate re-simulated ([`control::resimulate`]) in the
//! sequence's scene, with the tracker's figure, physics and controller settings, and scored as
//! the mean is.

use crate::score::{score, ScoredTrack};
use crate::EvalError;
use control::{resimulate, Kinetics, ResimulationWorker};
use physics::PhysicsModel;
use track::{Track, TrackConfig, TrackOutcome};

/// A mean track re-simulated.
#[derive(Clone, Debug)]
pub struct Resimulated {
    /// The simulated track, scored; its time includes the re-simulation's.
    pub scored: ScoredTrack,
    /// The frames at which it was re-anchored to the mean.
    pub reanchored_frames: Vec<usize>,
    /// Its loads frame by frame.
    pub kinetics: Kinetics,
    /// The time the re-simulation took, s.
    pub resimulation_s: f64,
}

/// The mean track of `scored` (tracked with `config`) re-simulated and scored.
pub fn resimulated(scored: &ScoredTrack, config: &TrackConfig) -> Result<Resimulated, EvalError> {
    let run = &scored.run;
    let started = std::time::Instant::now();
    let model = PhysicsModel::new(&run.figure, &run.scene, &config.resimulation.physics(&config.physics))?;
    let mut workers = ResimulationWorker::pool(&model, config.resimulation.controller(config.controller), rayon::current_num_threads())?;
    let simulation = resimulate(&mut workers, &config.resimulation, &run.track.poses, &run.track.times_s, config.seed)?;
    let track = Track { poses: simulation.poses, ..run.track.clone() };
    let resimulation_s = started.elapsed().as_secs_f64();
    let seconds = run.seconds + resimulation_s;
    Ok(Resimulated { scored: score(TrackOutcome { track, seconds, ..run.clone() }), reanchored_frames: simulation.reanchored_frames, kinetics: simulation.kinetics, resimulation_s })
}
