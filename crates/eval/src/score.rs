//! Scoring a track (§4 of the paper): the per-frame 15-marker errors against the sequence's
//! ground truth, absolute and pelvis-relative (mm), and the physical plausibility of the track in
//! its scene, beside the ground truth's own at the track's frame times.

use crate::metrics::{marker_distances_m, marker_errors_mm, mean_std};
use body::markers::EVAL_MARKER_COUNT;
use crate::plausibility::{plausibility_against, plausibility_of, Plausibility};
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

/// Each evaluation marker's errors, averaged over the frames, mm (in the order of
/// `body::markers::EVAL_MARKER_NAMES`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MarkerErrors {
    /// Mean absolute distance to the truth's marker, mm.
    pub absolute_mm: [f64; EVAL_MARKER_COUNT],
    /// Mean pelvis-relative distance, mm.
    pub relative_mm: [f64; EVAL_MARKER_COUNT],
}

impl MarkerErrors {
    /// The mean errors of every marker of `estimates` (of `figure`) against `truths` (of `truth_figure`), frame by frame.
    pub fn of(figure: &body::Figure, estimates: &[body::Q], truth_figure: &body::Figure, truths: &[body::Q]) -> Self {
        let (mut absolute_mm, mut relative_mm) = ([0.0; EVAL_MARKER_COUNT], [0.0; EVAL_MARKER_COUNT]);
        let scale = 1000.0 / estimates.len().max(1) as f64;
        for (q, truth_q) in estimates.iter().zip(truths) {
            for (m, (a, r)) in marker_distances_m(figure, q, truth_figure, truth_q).into_iter().enumerate() {
                absolute_mm[m] += scale * a;
                relative_mm[m] += scale * r;
            }
        }
        MarkerErrors { absolute_mm, relative_mm }
    }
}

/// A track and how good it is.
#[derive(Clone, Debug)]
pub struct ScoredTrack {
    /// The tracking run.
    pub run: TrackOutcome,
    /// The errors against the ground truth, when the sequence has one.
    pub errors: Option<Errors>,
    /// Each evaluation marker's mean errors, when the sequence has a ground truth.
    pub marker_errors: Option<MarkerErrors>,
    /// Physical plausibility of the track in the sequence's scene (with the truth's contacts
    /// when there is a ground truth).
    pub plausibility: Plausibility,
    /// Physical plausibility of the ground truth at the track's frame times (the reference).
    pub truth_plausibility: Option<Plausibility>,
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
    let Some(truth) = run.truth.as_ref() else {
        let plausibility = plausibility_of(figure, &track.poses, &track.times_s, &run.scene);
        return ScoredTrack { run, errors: None, marker_errors: None, plausibility, truth_plausibility: None };
    };
    let truth_poses: Vec<body::Q> = track.times_s.iter().map(|&t| truth.pose_at(t)).collect();
    let (absolute_mm, relative_mm) = track.poses.iter().zip(&truth_poses).map(|(q, truth_q)| marker_errors_mm(figure, q, truth.figure(), truth_q)).unzip();
    let marker_errors = MarkerErrors::of(figure, &track.poses, truth.figure(), &truth_poses);
    let (plausibility, truth_plausibility) = plausibility_against(figure, &track.poses, truth.figure(), &truth_poses, &track.times_s, &run.scene);
    ScoredTrack { errors: Some(Errors { absolute_mm, relative_mm }), marker_errors: Some(marker_errors), plausibility, truth_plausibility: Some(truth_plausibility), run }
}

/// Tracks `sequence` as `request` says ([`track_sequence`], `progress(frame)` after every frame)
/// and scores the track.
pub fn track_and_score(sequence: &Sequence, request: &TrackRequest, progress: impl FnMut(usize)) -> Result<ScoredTrack, EvalError> {
    Ok(score(track_sequence(sequence, request, progress)?))
}
