//! Errors of a track against ground truth given as a motion or as 15-marker joint tracks,
//! matching frames by time (a track may hold fewer frames than the truth, at uneven times: the
//! truth is interpolated at the track's times).

use crate::EvalError;
use body::markers::{EVAL_MARKER_COUNT, EVAL_MARKER_NAMES};
use mocap::{Motion, Tracks};
use nalgebra::Vector3;

/// Ground truth.
pub enum Truth {
    /// A motion (poses of its own figure).
    Motion(Motion),
    /// Marker tracks.
    Tracks(Tracks),
}

impl Truth {
    /// The 15 evaluation markers at time `t_s` (None where the truth does not see one).
    fn markers_at(&self, t_s: f64) -> Vec<Option<Vector3<f64>>> {
        match self {
            Truth::Motion(motion) => motion.figure().marker_positions(&motion.pose_at(t_s)).into_iter().take(EVAL_MARKER_COUNT).map(Some).collect(),
            Truth::Tracks(tracks) => {
                let times = &tracks.times_s;
                let after = times.partition_point(|&t| t < t_s).min(times.len() - 1);
                let before = after.saturating_sub(1);
                let alpha = if after == before || times[after] <= times[before] { 0.0 } else { ((t_s - times[before]) / (times[after] - times[before])).clamp(0.0, 1.0) };
                (0..EVAL_MARKER_COUNT)
                    .map(|m| {
                        let column = tracks.markers.iter().position(|&k| k == m)?;
                        let (a, b) = (tracks.frames[before][column]?, tracks.frames[after][column]?);
                        Some(a + (b - a) * alpha)
                    })
                    .collect()
            }
        }
    }
}

/// Per-frame absolute and pelvis-relative mean marker errors (mm) of tracked markers (15 per
/// frame) at `times_s` against the truth; markers the truth lacks are left out, and
/// pelvis-relative errors need the truth's pelvis.
pub fn errors_against(track_markers: &[Vec<Vector3<f64>>], times_s: &[f64], truth: &Truth) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
    let (mut absolute, mut relative) = (Vec::new(), Vec::new());
    for (markers, &t) in track_markers.iter().zip(times_s) {
        let expected = truth.markers_at(t);
        let seen: Vec<usize> = (0..EVAL_MARKER_COUNT).filter(|&m| expected[m].is_some()).collect();
        if seen.is_empty() {
            continue;
        }
        let abs = seen.iter().map(|&m| (markers[m] - expected[m].unwrap_or_default()).norm()).sum::<f64>() / seen.len() as f64;
        absolute.push(1000.0 * abs);
        if let Some(pelvis) = expected[0] {
            let rel = seen.iter().map(|&m| ((markers[m] - markers[0]) - (expected[m].unwrap_or_default() - pelvis)).norm()).sum::<f64>() / seen.len() as f64;
            relative.push(1000.0 * rel);
        }
    }
    if absolute.is_empty() {
        return Err(EvalError::Invalid(format!("the truth has none of the markers {} at the track's times", EVAL_MARKER_NAMES.join(", "))));
    }
    Ok((absolute, relative))
}
