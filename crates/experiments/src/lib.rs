//! The experiments of the paper's §4, built on `track`'s one motion model and `eval`'s scoring:
//! every method on every sequence over seeds ([`bench`](mod@bench): errors in mm, plausibility, frames/s)
//! and the prediction experiment of §4.2 ([`prediction`]: every prior's deterministic step,
//! horizons in s), each with its markdown and SVG writers.

pub mod bench;
pub mod prediction;

/// What can go wrong in an experiment.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// Tracking or scoring a run.
    #[error(transparent)]
    Eval(#[from] eval::EvalError),
    /// A prior's rollout.
    #[error(transparent)]
    Track(#[from] track::TrackError),
    /// A test motion.
    #[error(transparent)]
    Mocap(#[from] mocap::MocapError),
    /// The physics model of the prediction experiment.
    #[error(transparent)]
    Physics(#[from] physics::PhysicsError),
    /// The exemplar database of the prediction experiment.
    #[error(transparent)]
    Control(#[from] control::ControlError),
    /// Test motions too short for the longest horizon of the prediction experiment.
    #[error("no starting poses: the longest horizon needs test motions of more than {frames} frames at {fps} fps, the longest has {longest}")]
    NoStarts {
        /// Frames a test motion needs.
        frames: usize,
        /// The experiment's rate, frames/s.
        fps: f64,
        /// Frames of the longest test motion.
        longest: usize,
    },
}
