//! Evaluation: synthetic benchmark sequences rendered from motion capture ([`synth`]), and (as
//! the tracking issue lands) error and plausibility metrics and the paper's experiments.

pub mod metrics;
pub mod synth;

/// What can go wrong in an evaluation.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A motion could not be used.
    #[error(transparent)]
    Mocap(#[from] mocap::MocapError),
    /// Cameras, masks or sequences.
    #[error(transparent)]
    Vision(#[from] vision::VisionError),
    /// A scene.
    #[error(transparent)]
    Physics(#[from] physics::PhysicsError),
    /// Options that do not fit together.
    #[error("{0}")]
    Invalid(String),
}
