//! Evaluation (§4 of the paper): pose error metrics in mm ([`metrics`]), physical plausibility
//! ([`plausibility`]), comparing a motion with a ground truth ([`compare`]), scoring a track
//! against the sequence's ground truth ([`score`]), its quality without one (the silhouette
//! overlap, [`quality`]), a track re-simulated into one physically valid motion
//! ([`resimulation`]), and its kinetics held to its kinematics ([`kinetics`]).

pub mod compare;
pub mod kinetics;
pub mod metrics;
pub mod plausibility;
pub mod quality;
pub mod score;
pub mod resimulation;

/// What can go wrong in an evaluation.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The tracker.
    #[error(transparent)]
    Track(#[from] track::TrackError),
    /// The physics model of a re-simulation.
    #[error(transparent)]
    Physics(#[from] physics::PhysicsError),
    /// The controller of a re-simulation.
    #[error(transparent)]
    Control(#[from] control::ControlError),
    /// A track whose frame times do not increase.
    #[error("the track's frame times do not increase at frame {frame}: {time_s} s after {previous_s} s")]
    TimesNotIncreasing {
        /// The frame.
        frame: usize,
        /// Its time, s.
        time_s: f64,
        /// The previous frame's time, s.
        previous_s: f64,
    },
    /// A track and a truth that do not overlap in time.
    #[error("the track ({track_start_s:.3}-{track_end_s:.3} s) and the truth ({truth_start_s:.3}-{truth_end_s:.3} s) do not overlap in time")]
    NoOverlap {
        /// The track's first time, s.
        track_start_s: f64,
        /// The track's last time, s.
        track_end_s: f64,
        /// The truth's first time, s.
        truth_start_s: f64,
        /// The truth's last time, s.
        truth_end_s: f64,
    },
    /// A truth with none of the evaluation markers at the track's times.
    #[error("the truth has none of the markers {} at the track's times", body::markers::EVAL_MARKER_NAMES.join(", "))]
    NoMarkers,
    /// A truth without the pelvis marker at the track's times.
    #[error("the truth has no pelvis marker at the track's times: no pelvis-relative error")]
    NoPelvis,
}
