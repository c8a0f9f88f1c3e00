//! Time offsets between unsynchronised calibrated views from their 2D keypoints: for each view,
//! the lag at which its keypoints and the first view's agree best through the calibration (the
//! smallest median reprojection error of the body's keypoints triangulated from the two views).
//!
//! Why not Pose2Sim's cross-correlation of keypoint speeds: on the Pose2Sim demo (100 frames),
//! the speeds' best correlations were 0.24-0.9 and put cam02 at the end of the searched range,
//! while the geometric agreement has one clear minimum per view (README, `dynatrack sequence`).

use crate::{Camera, Keypoint, KeypointTrack};
use nalgebra::Vector2;

/// Keypoints below this visibility do not count.
const MIN_VISIBILITY: f64 = 0.5;
/// Fewest keypoint pairs a lag must leave to be considered.
const MIN_PAIRS: usize = 30;
/// The body's keypoints (shoulders to toes; the face's are too close together to constrain time).
const BODY_KEYPOINTS: std::ops::Range<usize> = 11..33;

/// The summed reprojection error, px, of a keypoint seen at `a` by `ca` and at `b` by `cb`,
/// triangulated from those two views.
fn two_view_error(ca: &Camera, a: &Keypoint, cb: &Camera, b: &Keypoint) -> Option<f64> {
    let (pa, pb) = (Vector2::new(a.x, a.y), Vector2::new(b.x, b.y));
    let point = crate::triangulate([(ca, pa, 1.0), (cb, pb, 1.0)])?;
    Some((ca.project(&point)? - pa).norm() + (cb.project(&point)? - pb).norm())
}

/// The median two-view error of `b`'s frames `t + lag` against `a`'s frames `t`, or None with
/// fewer than [`MIN_PAIRS`] keypoints seen in both.
fn agreement(ca: &Camera, a: &KeypointTrack, cb: &Camera, b: &KeypointTrack, lag: i64) -> Option<f64> {
    let mut errors: Vec<f64> = Vec::new();
    for (t, frame) in a.iter().enumerate() {
        let Some(other) = usize::try_from(t as i64 + lag).ok().and_then(|u| b.get(u)) else { continue };
        let (Some(pa), Some(pb)) = (frame, other) else { continue };
        errors.extend(BODY_KEYPOINTS.filter(|&k| pa[k].visibility > MIN_VISIBILITY && pb[k].visibility > MIN_VISIBILITY).filter_map(|k| two_view_error(ca, &pa[k], cb, &pb[k])));
    }
    if errors.len() < MIN_PAIRS {
        return None;
    }
    errors.sort_by(f64::total_cmp);
    Some(errors[errors.len() / 2])
}

/// Each view's offset against the first, frames: view `v`'s frame `t + offset` shows the
/// instant of the first view's frame `t` (a positive offset is a view that started recording
/// earlier), searched in `-max_lag..=max_lag`, with the median two-view reprojection error
/// reached there, px (the first view's is 0). None for a view whose keypoints never overlap the
/// first's enough.
pub fn estimate_offsets(cameras: &[Camera], tracks: &[KeypointTrack], max_lag: usize) -> Vec<Option<(i64, f64)>> {
    let (Some(c0), Some(t0)) = (cameras.first(), tracks.first()) else { return Vec::new() };
    cameras
        .iter()
        .zip(tracks)
        .enumerate()
        .map(|(v, (camera, track))| {
            if v == 0 {
                return Some((0, 0.0));
            }
            (-(max_lag as i64)..=max_lag as i64)
                .filter_map(|lag| agreement(c0, t0, camera, track, lag).map(|e| (lag, e)))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.abs().cmp(&b.0.abs())))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig;
    use nalgebra::Vector3;

    #[test]
    fn a_view_recorded_earlier_is_found_at_its_lead() {
        // 33 points moving along different paths, seen by two cameras; the second's recording
        // starts 4 frames earlier.
        let cameras = rig("ring4").unwrap();
        let point = |k: usize, t: usize| {
            let (k, t) = (k as f64, t as f64);
            Vector3::new((0.13 * t + k).sin() * 0.4, (0.07 * t + 2.0 * k).cos() * 0.3, 1.0 + 0.2 * (0.11 * t * (1.0 + 0.05 * k)).sin())
        };
        let seen = |camera: &Camera, start: usize| -> KeypointTrack {
            (start..start + 60)
                .map(|t| {
                    Some((0..33).map(|k| {
                        let p = camera.project(&point(k, t)).unwrap();
                        Keypoint { x: p.x, y: p.y, visibility: 1.0 }
                    }).collect())
                })
                .collect()
        };
        let tracks = [seen(&cameras[0], 10), seen(&cameras[1], 6)];
        let offsets = estimate_offsets(&cameras[..2], &tracks, 8);
        assert_eq!(offsets[0], Some((0, 0.0)));
        let (lag, error) = offsets[1].unwrap();
        assert_eq!(lag, 4);
        assert!(error < 1e-6, "{error}");
    }
}
