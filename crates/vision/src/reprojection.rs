//! How far the figure's joints, projected into a view, are from the keypoints detected there.

use crate::{Camera, Keypoint, Sequence, VisionError, MARKER_KEYPOINTS};
use nalgebra::{Vector2, Vector3};

/// Keypoints below this visibility are not compared.
const MIN_VISIBILITY: f64 = 0.5;

/// The distance, px, from each visible detected marker (see [`MARKER_KEYPOINTS`]: the mean of
/// its keypoints, all of which must be visible) to the projection of the figure's marker;
/// `markers` are the figure's marker positions (`Figure::marker_positions`), m.
pub fn reprojection_errors_px(camera: &Camera, markers: &[Vector3<f64>], keypoints: &[Keypoint]) -> Vec<f64> {
    MARKER_KEYPOINTS
        .iter()
        .filter_map(|(name, indices)| {
            let seen: Vec<&Keypoint> = indices.iter().filter_map(|&k| keypoints.get(k)).filter(|k| k.visibility > MIN_VISIBILITY).collect();
            if seen.len() != indices.len() {
                return None;
            }
            let detected = seen.iter().map(|k| Vector2::new(k.x, k.y)).sum::<Vector2<f64>>() / seen.len() as f64;
            let marker = markers.get(body::markers::marker_index(name)?)?;
            Some((camera.project(marker)? - detected).norm())
        })
        .collect()
}

/// Mean and 95th percentile of errors, px (None for none).
pub fn mean_p95(errors: &[f64]) -> Option<(f64, f64)> {
    if errors.is_empty() {
        return None;
    }
    let mut sorted = errors.to_vec();
    sorted.sort_by(f64::total_cmp);
    let p95 = sorted[((sorted.len() as f64 * 0.95).ceil() as usize).clamp(1, sorted.len()) - 1];
    Some((sorted.iter().sum::<f64>() / sorted.len() as f64, p95))
}

/// Reprojection errors of a track against a sequence's keypoints, px.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Reprojection {
    /// Mean over views, frames and markers.
    pub mean: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Per view.
    pub views: Vec<ViewReprojection>,
}

/// One view's reprojection errors, px.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ViewReprojection {
    /// The view's camera.
    pub camera: String,
    /// Mean over frames and markers.
    pub mean: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Markers compared.
    pub points: usize,
}

/// The errors of the figure in `poses` (one per frame) against the sequence's keypoints, or None
/// when the sequence has none or none was visible.
pub fn track_reprojection(sequence: &Sequence, figure: &body::Figure, poses: &[body::Q]) -> Result<Option<Reprojection>, VisionError> {
    let Some(tracks) = sequence.keypoints()? else { return Ok(None) };
    let markers: Vec<Vec<Vector3<f64>>> = poses.iter().map(|q| figure.marker_positions(q)).collect();
    let mut all = Vec::new();
    let mut views = Vec::new();
    for (camera, track) in sequence.cameras.iter().zip(&tracks) {
        let errors: Vec<f64> = track.iter().zip(&markers).filter_map(|(k, m)| k.as_ref().map(|k| reprojection_errors_px(camera, m, k))).flatten().collect();
        if let Some((mean, p95)) = mean_p95(&errors) {
            views.push(ViewReprojection { camera: camera.name.clone(), mean, p95, points: errors.len() });
        }
        all.extend(errors);
    }
    Ok(mean_p95(&all).map(|(mean, p95)| Reprojection { mean, p95, views }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig;

    #[test]
    fn projected_markers_match_their_own_keypoints() {
        let figure = body::Figure::default();
        let markers = figure.marker_positions(&figure.neutral_pose());
        let camera = &rig("ring4").unwrap()[0];
        let mut keypoints = vec![Keypoint { x: 0.0, y: 0.0, visibility: 0.0 }; 33];
        for (name, indices) in MARKER_KEYPOINTS.iter().filter(|(_, k)| k.len() == 1) {
            let p = camera.project(&markers[body::markers::marker_index(name).unwrap()]).unwrap();
            keypoints[indices[0]] = Keypoint { x: p.x + 3.0, y: p.y + 4.0, visibility: 1.0 };
        }
        // 16 single-keypoint markers, each 5 px off; the hips' and shoulders' means are compared
        // with the pelvis and thorax markers too; the ears are unseen, so the head is not.
        let errors = reprojection_errors_px(camera, &markers, &keypoints);
        assert_eq!(errors.len(), 18);
        assert_eq!(errors.iter().filter(|e| (**e - 5.0).abs() < 1e-9).count(), 16);
        assert_eq!(mean_p95(&[1.0, 2.0, 3.0, 10.0]), Some((4.0, 10.0)));
    }
}
