//! The first state and the figure's dimensions from a sequence's 2D keypoints, for sequences
//! with neither ground truth nor `--init`: the figure's markers triangulated across the views in
//! the first frames ([`vision::triangulate_markers`]), then the dimensions and poses fitted to
//! them as to any joint tracks ([`mocap::fit_tracks`]: an anthropometric estimate, inverse
//! kinematics, a joint adjustment of poses and dimensions).

use crate::TrackError;
use body::markers::marker_index;
use body::Figure;
use mocap::{fit_tracks, Tracks};
use physics::State;
use vision::{triangulate_markers, Sequence, MARKER_KEYPOINTS};

/// Frames of the sequence's start the fit uses.
pub const INIT_FRAMES: usize = 10;

/// A start found from keypoints.
#[derive(Clone, Debug)]
pub struct KeypointStart {
    /// The figure with the fitted dimensions.
    pub figure: Figure,
    /// Its pose and velocity at the sequence's first frame.
    pub state: State,
    /// The fit's mean distance to the triangulated markers over the frames used, mm.
    pub fit_mean_mm: f64,
}

/// The start from the first [`INIT_FRAMES`] frames' keypoints, or None when the sequence has no
/// keypoints; an error when they cannot be triangulated (one view) or fitted.
pub fn start_from_keypoints(sequence: &Sequence) -> Result<Option<KeypointStart>, TrackError> {
    let failed = |reason: String| TrackError::Keypoints { sequence: sequence.dir.clone(), reason };
    let Some(tracks) = sequence.keypoints().map_err(|e| failed(e.to_string()))? else { return Ok(None) };
    if sequence.cameras.len() < 2 {
        return Err(failed("the keypoints of one view cannot be triangulated: give a start state".into()));
    }
    let frames = sequence.len().min(INIT_FRAMES);
    let markers: Vec<usize> = MARKER_KEYPOINTS.iter().map(|(name, _)| marker_index(name).expect("a figure marker")).collect();
    let positions = (0..frames)
        .map(|f| {
            let views: Vec<_> = tracks.iter().map(|track| track[f].as_ref()).collect();
            triangulate_markers(&sequence.cameras, &views)
        })
        .collect();
    let tracks = Tracks { markers, times_s: sequence.times_s[..frames].to_vec(), frames: positions };
    let fitted = fit_tracks(&tracks, &mut |_, _| {}).map_err(|e| failed(format!("fitting the figure to the triangulated keypoints: {e}")))?;
    let motion = fitted.motion;
    Ok(Some(KeypointStart { figure: motion.figure().clone(), state: State { q: motion.frames()[0], qdot: motion.velocity(0) }, fit_mean_mm: fitted.fit_error.mean }))
}
