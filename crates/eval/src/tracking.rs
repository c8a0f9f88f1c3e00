//! Tracking a sequence end to end, as `dynatrack track`, `bench` and `demo` do: the scene, the
//! initial state, the tracker's figure, the exemplar prior and the noise from training motions,
//! the filter run, and the errors against the ground truth.

use crate::metrics::{marker_errors_mm, mean_std};
use crate::plausibility::{plausibility, Plausibility};
use crate::EvalError;
use body::Figure;
use control::ExemplarDatabase;
use mocap::Motion;
use physics::{Scene, State};
use track::{default_sigma, sigma_from_training, Track, TrackConfig, Tracker};
use vision::Sequence;

/// What to track with.
#[derive(Clone, Debug)]
pub struct TrackRequest {
    /// The filter's settings.
    pub config: TrackConfig,
    /// Training motions of the exemplar prior and the noise (may be empty for the smooth and
    /// constant-velocity priors).
    pub training: Vec<Motion>,
    /// The tracker's figure [default: the first training motion's, else the default adult].
    pub figure: Option<Figure>,
    /// The initial state [default: the sequence's ground truth at its first frame, else the
    /// fit to its keypoints' first frames, which gives the figure too].
    pub start: Option<State>,
}

/// A track and how good it is.
#[derive(Clone, Debug)]
pub struct TrackOutcome {
    /// The track.
    pub track: Track,
    /// The tracker's figure.
    pub figure: Figure,
    /// Seconds of wall time.
    pub seconds: f64,
    /// Per-frame absolute and pelvis-relative 15-marker errors, mm (with ground truth).
    pub errors_mm: Option<(Vec<f64>, Vec<f64>)>,
    /// Physical plausibility of the track in the sequence's scene.
    pub plausibility: Plausibility,
}

impl TrackOutcome {
    /// Mean and standard deviation of the absolute errors, mm.
    pub fn abs_mm(&self) -> Option<(f64, f64)> {
        self.errors_mm.as_ref().map(|(a, _)| mean_std(a))
    }

    /// Mean and standard deviation of the pelvis-relative errors, mm.
    pub fn rel_mm(&self) -> Option<(f64, f64)> {
        self.errors_mm.as_ref().map(|(_, r)| mean_std(r))
    }

    /// Frames per second of the run.
    pub fn frames_per_s(&self) -> f64 {
        self.track.poses.len() as f64 / self.seconds.max(1e-9)
    }
}

/// The scene named or given in a sequence (flat ground when it names none).
pub fn sequence_scene(sequence: &Sequence) -> Result<Scene, EvalError> {
    match &sequence.scene {
        None => Ok(Scene::flat()),
        Some(serde_json::Value::String(name)) => Ok(Scene::resolve(name)?),
        Some(value) => Ok(Scene::from_value(value.clone(), &format!("{}: field `scene`", sequence.dir.join("sequence.json").display()))?),
    }
}

/// The sequence's ground-truth motion, if it has one.
pub fn ground_truth(sequence: &Sequence) -> Result<Option<Motion>, EvalError> {
    match sequence.ground_truth.as_ref().and_then(|g| g.motion.as_ref()) {
        Some(path) => Ok(Some(Motion::load(&sequence.path(path))?)),
        None => Ok(None),
    }
}

/// Tracks `sequence` as `request` says, with `progress(frame)` after every frame.
pub fn track_sequence(sequence: &Sequence, request: &TrackRequest, progress: impl FnMut(usize)) -> Result<TrackOutcome, EvalError> {
    let scene = sequence_scene(sequence)?;
    let truth = ground_truth(sequence)?;
    // Without --init or ground truth, the start and the figure's dimensions from the keypoints.
    let from_keypoints = match (&request.start, &truth) {
        (None, None) => track::start_from_keypoints(sequence).map_err(EvalError::Invalid)?,
        _ => None,
    };
    let start = match (&request.start, &truth, &from_keypoints) {
        (Some(start), _, _) => *start,
        (None, Some(truth), _) => {
            let t = sequence.times_s[0];
            let frame = ((t * truth.fps()).round() as usize).min(truth.len() - 1);
            State { q: truth.pose_at(t), qdot: truth.velocity(frame) }
        }
        (None, None, Some(found)) => found.state,
        (None, None, None) => {
            return Err(EvalError::Invalid(format!(
                "{}: no initialization: pass --init MOTION[:FRAME], or give the sequence keypoints or a ground-truth motion",
                sequence.dir.display()
            )))
        }
    };
    let figure = match (&request.figure, &from_keypoints, request.training.first()) {
        (Some(figure), _, _) => figure.clone(),
        (None, Some(found), _) => found.figure.clone(),
        (None, None, Some(motion)) => motion.figure().clone(),
        (None, None, None) => Figure::default(),
    };
    // Joint limits learned from the training motions (§3.1, §4.1), holding the start pose; not
    // for the passive prior, which is there for what the training motions do not show (narrowed
    // to the demo's walk, its fall off a ledge was tracked at 297 mm instead of 120).
    let figure = if request.config.learn_limits && !request.training.is_empty() && request.config.prior != track::Prior::Passive {
        let limits = figure.limits().narrowed_to(request.training.iter().flat_map(|m| m.frames()), request.config.limits_margin_rad, &start.q)?;
        figure.with_limits(limits)
    } else {
        figure
    };
    let frame_s = sequence.nominal_frame_s();
    let database = if request.training.is_empty() {
        None
    } else {
        Some(ExemplarDatabase::build(&request.training, frame_s, request.config.regression, &figure).map_err(|e| EvalError::Invalid(e.to_string()))?)
    };
    let sigma = if request.training.is_empty() {
        default_sigma().map(|s| s * (frame_s * 30.0).sqrt())
    } else {
        sigma_from_training(request.config.prior, &request.training, frame_s, database.as_ref())
    };
    let tracker = Tracker::new(sequence, &figure, &scene, request.config.clone(), database.as_ref(), sigma).map_err(|e| EvalError::Invalid(e.to_string()))?;
    let started = std::time::Instant::now();
    let track = tracker.run(start, progress).map_err(|e| EvalError::Invalid(e.to_string()))?;
    let seconds = started.elapsed().as_secs_f64();
    let errors_mm = truth.as_ref().map(|truth| {
        track.poses.iter().zip(&track.times_s).map(|(q, &t)| marker_errors_mm(&figure, q, truth.figure(), &truth.pose_at(t))).unzip()
    });
    let plausibility = plausibility(&figure, &track.poses, &scene);
    Ok(TrackOutcome { track, figure, seconds, errors_mm, plausibility })
}
