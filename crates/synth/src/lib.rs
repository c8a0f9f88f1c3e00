//! Synthetic benchmark sequences (the paper's §4 renders its test motions the same way): a
//! walking motion from normative gait curves ([`gait`]), a level walk carried onto a scene's
//! surface for the stairs experiment of §4.7 ([`terrain`]), and a motion rendered as noisy
//! silhouettes in calibrated views with its ground truth ([`render`]) on a person of another
//! shape ([`retarget`]), optionally with the 2D keypoints a detector would give ([`keypoints`]).
//! Lengths in m, times in s.

pub mod gait;
pub mod keypoints;
pub mod render;
pub mod retarget;
pub mod terrain;

pub use gait::normative_walk;
pub use keypoints::{render_keypoints, KeypointNoise};
pub use render::{jittered_figure, synthesize, Noise, SynthOptions, SynthSummary};
pub use retarget::carry_onto;
pub use terrain::onto_scene;

/// What can go wrong making a sequence.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// The motion.
    #[error(transparent)]
    Mocap(#[from] mocap::MocapError),
    /// Writing masks or the sequence.
    #[error(transparent)]
    Vision(#[from] vision::VisionError),
    /// The scene.
    #[error(transparent)]
    Physics(#[from] physics::PhysicsError),
    /// The rendered person's figure.
    #[error(transparent)]
    Body(#[from] body::BodyError),
    /// A shape jitter outside [0, 0.5).
    #[error("shape jitter {jitter} must be in [0, 0.5)")]
    ShapeJitter {
        /// The jitter asked for.
        jitter: f64,
    },
    /// A walk too short to carry onto a scene.
    #[error("a walk to move onto a scene needs at least 3 frames, not {frames}")]
    ShortWalk {
        /// Its frames.
        frames: usize,
    },
    /// A marker the terrain fit needs that the figure lacks.
    #[error("no marker `{name}`")]
    NoMarker {
        /// The marker's name.
        name: String,
    },
}
