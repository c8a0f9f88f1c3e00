//! Tracking a sequence end to end, as `dynatrack track`, `bench` and `demo` do (§4 of the
//! paper): the scene, the initial state, the tracker's figure with joint limits learned from the
//! training motions (rad), the exemplar prior and the noise from training motions, and the filter
//! run; `eval` scores the outcome against the ground truth.

use crate::{default_sigma, start_from_keypoints, sigma_from_training, MotionModel, Prior, Track, TrackConfig, TrackError, Tracker};
use body::{Figure, Q};
use control::ExemplarDatabase;
use mocap::Motion;
use physics::{Scene, State};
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

/// Where a track's initial state came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartSource {
    /// Given with the request (`track --init`).
    Given,
    /// The sequence's ground truth at its first frame.
    GroundTruth,
    /// Fitted to the keypoints triangulated in the sequence's first frames.
    Keypoints,
}

/// Where the tracker's figure (its dimensions) came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FigureSource {
    /// Given with the request (`track --figure`).
    Given,
    /// Fitted to the sequence's keypoints with the start.
    Keypoints,
    /// The first training motion's.
    Training,
    /// The default adult.
    Default,
}

/// A track with what it was tracked in and against.
#[derive(Clone, Debug)]
pub struct TrackOutcome {
    /// The track.
    pub track: Track,
    /// The tracker's figure.
    pub figure: Figure,
    /// Where the initial state came from.
    pub start_source: StartSource,
    /// How far the initial pose was raised so that no segment started in the scene, m
    /// ([`Tracker::lifted_out_of_scene`]).
    pub start_lift_m: f64,
    /// Where the figure came from.
    pub figure_source: FigureSource,
    /// The sequence's scene.
    pub scene: Scene,
    /// The sequence's ground-truth motion, if it has one.
    pub truth: Option<Motion>,
    /// The per-DOF noise σ the filter ran with, per frame at the sequence's nominal rate (m for
    /// the root's translation, rad for the angles): trained on the motions, or the defaults.
    pub sigma: Q,
    /// Seconds of wall time.
    pub seconds: f64,
}

impl TrackOutcome {
    /// Frames per second of the run.
    pub fn frames_per_s(&self) -> f64 {
        self.track.poses.len() as f64 / self.seconds.max(1e-9)
    }
}

/// The scene named or given in a sequence (flat ground when it names none).
pub fn sequence_scene(sequence: &Sequence) -> Result<Scene, TrackError> {
    match &sequence.scene {
        None => Ok(Scene::flat()),
        Some(serde_json::Value::String(name)) => Ok(Scene::resolve(name)?),
        Some(value) => Ok(Scene::from_value(value.clone(), &format!("{}: field `scene`", sequence.dir.join("sequence.json").display()))?),
    }
}

/// The sequence's ground-truth motion, if it has one.
pub fn ground_truth(sequence: &Sequence) -> Result<Option<Motion>, TrackError> {
    match sequence.ground_truth.as_ref().and_then(|g| g.motion.as_ref()) {
        Some(path) => Ok(Some(Motion::load(&sequence.path(path))?)),
        None => Ok(None),
    }
}

/// Tracks `sequence` as `request` says, with `progress(frame)` after every frame.
pub fn track_sequence(sequence: &Sequence, request: &TrackRequest, progress: impl FnMut(usize)) -> Result<TrackOutcome, TrackError> {
    let scene = sequence_scene(sequence)?;
    let truth = ground_truth(sequence)?;
    // Without --init or ground truth, the start and the figure's dimensions from the keypoints.
    let from_keypoints = match (&request.start, &truth) {
        (None, None) => start_from_keypoints(sequence)?,
        _ => None,
    };
    let (start, start_source) = match (&request.start, &truth, &from_keypoints) {
        (Some(start), _, _) => (*start, StartSource::Given),
        (None, Some(truth), _) => {
            let t = sequence.times_s[0];
            let frame = ((t * truth.fps()).round() as usize).min(truth.len() - 1);
            (State { q: truth.pose_at(t), qdot: truth.velocity(frame) }, StartSource::GroundTruth)
        }
        (None, None, Some(found)) => (found.state, StartSource::Keypoints),
        (None, None, None) => return Err(TrackError::NoStart { sequence: sequence.dir.clone() }),
    };
    let (figure, figure_source) = match (&request.figure, &from_keypoints, request.training.first()) {
        (Some(figure), _, _) => (figure.clone(), FigureSource::Given),
        (None, Some(found), _) => (found.figure.clone(), FigureSource::Keypoints),
        (None, None, Some(motion)) => (motion.figure().clone(), FigureSource::Training),
        (None, None, None) => (Figure::default(), FigureSource::Default),
    };
    // Joint limits learned from the training motions (§3.1, §4.1), holding the start pose; not
    // for the passive prior, which is there for what the training motions do not show (narrowed
    // to the demo's walk, its fall off a ledge was tracked at 297 mm instead of 120).
    let figure = if request.config.learn_limits && !request.training.is_empty() && request.config.prior != Prior::Passive {
        let limits = figure.limits().narrowed_to(request.training.iter().flat_map(|m| m.frames()), request.config.limits_margin_rad, &start.q)?;
        figure.with_limits(limits)
    } else {
        figure
    };
    let figure = if request.config.learn_sole && request.config.prior != Prior::Passive { mocap::with_learned_sole(figure, &request.training) } else { figure };
    let frame_s = sequence.nominal_frame_s();
    let database = if request.training.is_empty() {
        None
    } else {
        Some(ExemplarDatabase::build(&request.training, frame_s, request.config.regression, &figure)?)
    };
    let sigma = match &database {
        None => default_sigma().map(|s| s * (frame_s * 30.0).sqrt()),
        Some(database) => {
            let model = MotionModel::new(&request.config, &figure, &scene, Some(database))?;
            // Each training motion is predicted as the figure tracked would move it (the
            // database compares lengths in the follower's units): a motion of a person of
            // another size, predicted at its own size, has errors of that size difference, not
            // of the prior. Measured on CMU 02_01 (4 views, seed 1) trained on other subjects
            // with the SNU set's 1.42 m person among them: 272 mm unscaled, about 50 mm scaled.
            let scaled: Vec<Motion> = request.training.iter().map(|m| m.scaled_to(&figure)).collect();
            sigma_from_training(&model, &scaled, frame_s)
        }
    };
    let tracker = Tracker::new(sequence, &figure, &scene, request.config.clone(), database.as_ref(), sigma)?;
    let (start, start_lift_m) = tracker.lifted_out_of_scene(start)?;
    let started = std::time::Instant::now();
    let track = tracker.run(start, progress)?;
    let seconds = started.elapsed().as_secs_f64();
    Ok(TrackOutcome { track, figure, start_source, start_lift_m, figure_source, scene, truth, sigma, seconds })
}
