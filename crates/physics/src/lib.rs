//! The figure simulated in a known scene with MuJoCo (the paper's §3.2.3): the MJCF model is
//! generated from a [`body::Figure`] and a [`Scene`], compiled once into a [`PhysicsModel`]
//! shared by every thread, and each thread runs its own [`Simulator`] (one MuJoCo data buffer).
//! State goes in and out as the figure's (q, q̇); a step calls a [`Controller`] before every
//! physics time step and reports contacts and impact events, and on request the step's loads
//! (the contact forces on each foot with their centres of pressure, the servo torques:
//! [`loads`]); [`Simulator::penetrations`] checks a pose's validity (self- and scene
//! penetration).
//!
//! MuJoCo's own messages never reach its default handler (no `MUJOCO_LOG.TXT`): its warnings
//! are dropped and its errors go to the program's hook ([`set_fatal_error_hook`]).

pub mod loads;
mod messages;
mod model;
mod rollout;
mod scene;
mod simulation;

pub use messages::{set_fatal_error_hook, FatalErrorHook};
pub use loads::{ContactLoad, Loads};
pub use model::{mjcf, JointStrength, PhysicsConfig, BALANCE_SERVOS, FOOT_SEGMENTS, GRAVITY_M_S2};
pub use rollout::{rollout, Rollout};
pub use scene::{Ground, Scene, SceneBox, DEFAULT_FRICTION};
pub use simulation::{
    ContactPart, Controller, Passive, Penetration, PhysicsModel, SceneContact, ServoTarget, Simulator, State, StepClock, StepReport,
};

/// What can go wrong in the physics.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    /// MuJoCo rejected the generated model.
    #[error("MuJoCo model: {0}")]
    Model(String),
    /// A setting is out of range.
    #[error("physics settings: {0}")]
    Config(String),
    /// A scene name or file is wrong.
    #[error("{0}")]
    Scene(String),
    /// The simulation diverged (NaN, infinite or huge accelerations) for this particle.
    #[error("the simulation diverged at t = {time_s:.4} s")]
    Diverged {
        /// Simulated time within the step when it was detected, s.
        time_s: f64,
    },
}
