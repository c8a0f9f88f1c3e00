//! Scoring a track (§4 of the paper): the per-frame 15-marker errors against the sequence's
//! ground truth, absolute and pelvis-relative (mm), and the physical plausibility of the track in
//! its scene.

use crate::metrics::{marker_errors_mm, mean_std};
use crate::plausibility::{plausibility, Plausibility};
use crate::EvalError;
use track::{track_sequence, TrackOutcome, TrackRequest};
use vision::Sequence;

/// Per-frame 15-marker errors, mm.
#[derive(Clone, Debug)]
pub struct Errors {
    /// Absolute errors, mm.
    pub absolute_mm: Vec<f64>,
    /// Pelvis-relative errors, mm.
    pub relative_mm: Vec<f64>,
}

impl Errors {
    /// Mean and standard deviation of the absolute errors, mm.
    pub fn absolute(&self) -> (f64, f64) {
        mean_std(&self.absolute_mm)
    }

    /// Mean and standard deviation of the pelvis-relative errors, mm.
    pub fn relative(&self) -> (f64, f64) {
        mean_std(&self.relative_mm)
    }
}

/// A track and how good it is.
#[derive(Clone, Debug)]
pub struct ScoredTrack {
    /// The tracking run.
    pub run: TrackOutcome,
    /// The errors against the ground truth, when the sequence has one.
    pub errors: Option<Errors>,
    /// Physical plausibility of the track in the sequence's scene.
    pub plausibility: Plausibility,
}

impl ScoredTrack {
    /// Mean and standard deviation of the absolute errors, mm.
    pub fn abs_mm(&self) -> Option<(f64, f64)> {
        self.errors.as_ref().map(Errors::absolute)
    }

    /// Mean and standard deviation of the pelvis-relative errors, mm.
    pub fn rel_mm(&self) -> Option<(f64, f64)> {
        self.errors.as_ref().map(Errors::relative)
    }
}

/// `run` scored against its ground truth and its scene.
pub fn score(run: TrackOutcome) -> ScoredTrack {
    let (figure, track) = (&run.figure, &run.track);
    let errors = run.truth.as_ref().map(|truth| {
        let (absolute_mm, relative_mm) = track.poses.iter().zip(&track.times_s).map(|(q, &t)| marker_errors_mm(figure, q, truth.figure(), &truth.pose_at(t))).unzip();
        Errors { absolute_mm, relative_mm }
    });
    let plausibility = plausibility(figure, &track.poses, &run.scene);
    ScoredTrack { run, errors, plausibility }
}

/// Tracks `sequence` as `request` says ([`track_sequence`], `progress(frame)` after every frame)
/// and scores the track.
pub fn track_and_score(sequence: &Sequence, request: &TrackRequest, progress: impl FnMut(usize)) -> Result<ScoredTrack, EvalError> {
    Ok(score(track_sequence(sequence, request, progress)?))
}
