//! What turns the simulation into a motion prior (§3.2.1-3.2.2): the [`ExemplarDatabase`] of the
//! active policy (kNN kernel regression of the next desired pose), the hybrid and joint-only
//! [`PoseController`]s that follow it through the servos, policy switching, active rollouts, and
//! an estimate re-simulated into one physically valid motion ([`resimulate`]) with its kinetics
//! ([`kinetics`]: ground reaction forces and centres of pressure per foot, contacts, servo
//! torques).

mod controller;
mod exemplars;
pub mod kinetics;
mod policy;
mod resimulate;
mod rollout;

pub use controller::{ControllerConfig, ControllerKind, PoseController, TargetPath};
pub use kinetics::{FrameKinetics, Kinetics, KineticsSummary, PerFoot};
pub use exemplars::{ExemplarDatabase, QueryScratch, RegressionConfig, COVARIANCE_SHRINKAGE, FOLLOWED_FRAMES_AFTER_A_JUMP, POSE_FEATURES, TRACKER_POSTURE_PULL_S, TRACKER_TURN_CARRY, TRACKER_UNFAMILIAR_DISTANCE, TRACKER_UNFAMILIAR_HOLD_SHARE, VELOCITY_FEATURES};
pub use policy::{next_policy, Policy, SwitchingConfig};
pub use resimulate::{resimulate, Resimulation, ResimulationConfig, ResimulationWorker};
pub use rollout::active_rollout;

/// What can go wrong building or running the prior.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// The training data cannot make a database.
    #[error("training: {0}")]
    Training(String),
    /// The simulation failed.
    #[error(transparent)]
    Physics(#[from] physics::PhysicsError),
    /// A training motion cannot be resampled to the prior's rate.
    #[error(transparent)]
    Mocap(#[from] mocap::MocapError),
    /// A re-simulation was given no simulator to run on.
    #[error("the re-simulation was given no simulator")]
    NoWorkers,
}
