//! Evaluation: synthetic benchmark sequences rendered from motion capture ([`synth`]), a
//! normative walking motion ([`gait`]), pose error metrics ([`metrics`]), and tracking a
//! sequence end to end against its ground truth ([`tracking`]), its output optionally
//! re-simulated into one physically valid motion ([`resimulation`]).

pub mod bench;
pub mod compare;
pub mod gait;
pub mod metrics;
pub mod plausibility;
pub mod prediction;
pub mod report;
pub mod resimulation;
pub mod synth;
pub mod terrain;
pub mod tracking;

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
    /// A figure or its limits.
    #[error(transparent)]
    Body(#[from] body::BodyError),
    /// Options that do not fit together.
    #[error("{0}")]
    Invalid(String),
}
