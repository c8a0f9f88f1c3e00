//! Evaluation (§4 of the paper): pose error metrics in mm ([`metrics`]), physical plausibility
//! ([`plausibility`]), comparing a motion with a ground truth ([`compare`]), scoring a track against
//! the sequence's ground truth ([`score`]), the prediction experiment of §4.2 ([`prediction`]),
//! the benchmark over methods and seeds ([`bench`]) and the HTML report ([`report`]).

pub mod bench;
pub mod compare;
pub mod metrics;
pub mod plausibility;
pub mod prediction;
pub mod report;
pub mod score;

/// What can go wrong in an evaluation.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A motion could not be used.
    #[error(transparent)]
    Mocap(#[from] mocap::MocapError),
    /// The physics model of the prediction experiment.
    #[error(transparent)]
    Physics(#[from] physics::PhysicsError),
    /// The exemplar database of the prediction experiment.
    #[error(transparent)]
    Control(#[from] control::ControlError),
    /// The tracker.
    #[error(transparent)]
    Track(#[from] track::TrackError),
    /// Options that do not fit together.
    #[error("{0}")]
    Invalid(String),
}
