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

/// Slack on the ends of the truth's time span, s.
const SPAN_SLACK_S: f64 = 1e-6;

impl Truth {
    /// The first and last time the truth covers, s.
    fn span_s(&self) -> (f64, f64) {
        match self {
            Truth::Motion(motion) => (0.0, motion.duration_s()),
            Truth::Tracks(tracks) => (tracks.times_s[0], tracks.times_s[tracks.times_s.len() - 1]),
        }
    }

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
/// frame) at `times_s` (increasing) against the truth; frames outside the truth's time span and
/// markers the truth lacks are left out, and pelvis-relative errors need the truth's pelvis. No
/// frame in the truth's span, or none with its pelvis, is an error naming the spans.
pub fn errors_against(track_markers: &[Vec<Vector3<f64>>], times_s: &[f64], truth: &Truth) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
    if let Some(f) = times_s.windows(2).position(|w| w[1] <= w[0] || w[1].is_nan()) {
        return Err(EvalError::Invalid(format!("the track's frame times do not increase at frame {}: {} s after {} s", f + 1, times_s[f + 1], times_s[f])));
    }
    let (start, end) = truth.span_s();
    let inside = |t: f64| t >= start - SPAN_SLACK_S && t <= end + SPAN_SLACK_S;
    if !times_s.iter().any(|&t| inside(t)) {
        let (first, last) = (times_s.first().copied().unwrap_or(f64::NAN), times_s.last().copied().unwrap_or(f64::NAN));
        return Err(EvalError::Invalid(format!("the track ({first:.3}-{last:.3} s) and the truth ({start:.3}-{end:.3} s) do not overlap in time")));
    }
    let (mut absolute, mut relative) = (Vec::new(), Vec::new());
    for (markers, &t) in track_markers.iter().zip(times_s).filter(|(_, &t)| inside(t)) {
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
    if relative.is_empty() {
        return Err(EvalError::Invalid("the truth has no pelvis marker at the track's times: no pelvis-relative error".into()));
    }
    Ok((absolute, relative))
}
