//! Errors of a track against ground truth given as a motion or as 15-marker joint tracks,
//! matching frames by time (a track may hold fewer frames than the truth, at uneven times: the
//! truth is interpolated at the track's times).

use crate::score::Errors;
use crate::EvalError;
use body::markers::EVAL_MARKER_COUNT;
use mocap::{Motion, Tracks};
use nalgebra::Vector3;

/// Ground truth.
#[allow(clippy::large_enum_variant)] // one per evaluation: boxing would save nothing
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
pub fn errors_against(track_markers: &[Vec<Vector3<f64>>], times_s: &[f64], truth: &Truth) -> Result<Errors, EvalError> {
    if let Some(f) = times_s.windows(2).position(|w| w[1] <= w[0] || w[1].is_nan()) {
        return Err(EvalError::TimesNotIncreasing { frame: f + 1, time_s: times_s[f + 1], previous_s: times_s[f] });
    }
    let (start, end) = truth.span_s();
    let inside = |t: f64| t >= start - SPAN_SLACK_S && t <= end + SPAN_SLACK_S;
    if !times_s.iter().any(|&t| inside(t)) {
        let (track_start_s, track_end_s) = (times_s.first().copied().unwrap_or(f64::NAN), times_s.last().copied().unwrap_or(f64::NAN));
        return Err(EvalError::NoOverlap { track_start_s, track_end_s, truth_start_s: start, truth_end_s: end });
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
        return Err(EvalError::NoMarkers);
    }
    if relative.is_empty() {
        return Err(EvalError::NoPelvis);
    }
    Ok(Errors { absolute_mm: absolute, relative_mm: relative })
}
