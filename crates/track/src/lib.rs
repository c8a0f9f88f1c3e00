//! The tracker: particles over [q, q̇, policy] (Algorithm 1 of the paper), four motion models
//! (smooth, eq. 1; constant velocity, eq. 2; kinematic mocap, eq. 11; physics, Algorithm 1), a
//! particle filter with low-variance resampling and an annealed particle filter (Deutscher and
//! Reid), weighted by the coupled silhouette likelihood (eq. 10).
//!
//! Modules: `config` (the settings), `initialization` (the start from triangulated keypoints),
//! `motion` (the priors' one step), `noise` (Σ from training),
//! `filter` (the tracker's loop), `resampling` (the weighted particles), `estimate` (the
//! expected pose), `session` (a sequence tracked end to end from training motions and settings)
//! and `streams` (the random streams: particle i of frame f and annealing layer l
//! draws from its own, so a run gives the same track whatever the number of threads).

mod config;
mod estimate;
mod filter;
mod initialization;
mod motion;
mod noise;
mod resampling;
mod session;
mod streams;

pub use config::{default_temperature, ConfigError, Filter, Overrides, TrackConfig, LEARNED_LIMITS_MARGIN_RAD, ONE_VIEW_PHYSICS_TEMPERATURE, TRACKER_SIDE_JUMP_SHARE, TRACKER_TURN_JUMP_RAD, TRACKER_TURN_JUMP_SHARE};
pub use filter::{annealing_exponent, Jumps, Timing, Track, Tracker, PARTICLES_PER_WORKER, PENETRATION_TOLERANCE_M};
pub use initialization::{start_from_keypoints, KeypointStart, INIT_FRAMES};
pub use motion::{MotionModel, MotionState, MotionTools, Prior, Step};
pub use noise::{default_sigma, sigma_from_training, MIN_SIGMA, NOISE_QUANTILE};
pub use session::{ground_truth, sequence_scene, track_sequence, FigureSource, StartSource, TrackOutcome, TrackRequest};
pub use streams::Stream;

/// What can go wrong tracking.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// Reading the sequence.
    #[error(transparent)]
    Vision(#[from] vision::VisionError),
    /// The physics model or the scene.
    #[error(transparent)]
    Physics(#[from] physics::PhysicsError),
    /// A training or ground-truth motion.
    #[error(transparent)]
    Mocap(#[from] mocap::MocapError),
    /// The figure or its learned limits.
    #[error(transparent)]
    Body(#[from] body::BodyError),
    /// The exemplar database.
    #[error(transparent)]
    Control(#[from] control::ControlError),
    /// A setting past its range or bound.
    #[error("tracker settings: {0}")]
    Bounds(#[from] body::OutOfBounds),
    /// A prior that needs training motions has none.
    #[error("the mocap and physics priors need training motions")]
    NeedsTraining {
        /// The prior.
        prior: Prior,
    },
    /// No start state: none given and the sequence has no ground truth and no keypoints.
    #[error("{}: no initialization: give a start state, or the sequence keypoints or a ground-truth motion", sequence.display())]
    NoStart {
        /// The sequence folder.
        sequence: std::path::PathBuf,
    },
    /// No start state from the sequence's keypoints.
    #[error("{}: no start from the keypoints", sequence.display())]
    Keypoints {
        /// The sequence folder.
        sequence: std::path::PathBuf,
        /// Why: the keypoint files' error, the fit's, or what the one-view fit found wanting.
        #[source]
        cause: Box<dyn std::error::Error + Send + Sync>,
    },
}

