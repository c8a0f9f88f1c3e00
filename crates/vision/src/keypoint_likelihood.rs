//! The keypoint term of the likelihood (beyond the paper): the figure's markers projected into a
//! view against the detected keypoints ([`crate::MARKER_KEYPOINTS`]).
//!
//! Per view, with e_m the distance of marker m's projection to its detection, w_m the
//! detection's visibility and σ the scale ([`crate::LikelihoodConfig::keypoint_scale_px`]):
//! `cost = Σ w_m ρ(e_m / σ) / Σ w_m` with Geman–McClure's `ρ(r) = r² / (1 + r²)`, which grows
//! like a squared error near the detection and saturates at 1 for outliers (a keypoint on the
//! wrong limb costs at most what a missing one would). A view whose detector swapped the
//! person's left and right (seen once in the demo video) is scored with every left and right
//! detection exchanged as well, and the lower cost counts. The view's cost is added to its
//! silhouette cost with the weight [`crate::LikelihoodConfig::keypoint_weight`].

use crate::{Camera, Keypoint, MARKER_KEYPOINTS};
use nalgebra::{Vector2, Vector3};

/// Detections below this visibility are left out.
const MIN_VISIBILITY: f64 = 0.5;

/// One view's detected markers at the working resolution: per marker of [`MARKER_KEYPOINTS`],
/// its position (px) and weight, or None when a keypoint it needs was not seen.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectedMarkers(Vec<Option<(Vector2<f64>, f64)>>);

impl DetectedMarkers {
    /// The markers of a view's keypoints (full-resolution pixels) in images downscaled by `factor`.
    pub fn new(keypoints: &[Keypoint], factor: u32) -> DetectedMarkers {
        let k = factor as f64;
        DetectedMarkers(
            MARKER_KEYPOINTS
                .iter()
                .map(|(_, indices)| {
                    let seen: Vec<&Keypoint> = indices.iter().filter_map(|&i| keypoints.get(i)).filter(|p| p.visibility > MIN_VISIBILITY).collect();
                    (seen.len() == indices.len()).then(|| {
                        let n = seen.len() as f64;
                        let mean = seen.iter().map(|p| Vector2::new(p.x, p.y)).sum::<Vector2<f64>>() / n;
                        let weight = seen.iter().map(|p| p.visibility).fold(1.0, f64::min);
                        (mean.map(|v| (v + 0.5) / k - 0.5), weight)
                    })
                })
                .collect(),
        )
    }

    /// Marker `m`'s detection (px) and weight, or None when it was not seen.
    pub fn get(&self, m: usize) -> Option<(Vector2<f64>, f64)> {
        self.0.get(m).copied().flatten()
    }

    /// The detections with left and right exchanged (a detector's swap undone, or made).
    pub fn mirrored(&self) -> DetectedMarkers {
        let mirror = mirrored();
        DetectedMarkers((0..self.0.len()).map(|m| self.0[mirror[m]]).collect())
    }
}

/// For each marker of [`MARKER_KEYPOINTS`], its mirror (left for right and back; itself for the
/// pelvis, thorax and head).
fn mirrored() -> [usize; MARKER_KEYPOINTS.len()] {
    std::array::from_fn(|i| {
        let name = MARKER_KEYPOINTS[i].0;
        let other = match name.as_bytes()[0] {
            b'l' => format!("r{}", &name[1..]),
            b'r' => format!("l{}", &name[1..]),
            _ => name.to_string(),
        };
        MARKER_KEYPOINTS.iter().position(|(n, _)| *n == other).unwrap_or(i)
    })
}

/// The view's keypoint cost in [0, 1) of the figure's marker positions `markers` (in
/// [`MARKER_KEYPOINTS`] order, m), seen by `camera` (working resolution), with scale `sigma_px`
/// (working pixels); 0 when nothing was detected.
pub fn keypoint_cost(camera: &Camera, markers: &[Vector3<f64>], detected: &DetectedMarkers, sigma_px: f64) -> f64 {
    let projected: Vec<Option<Vector2<f64>>> = markers.iter().map(|m| camera.project(m)).collect();
    let cost_with = |assignment: &dyn Fn(usize) -> usize| {
        let (mut sum, mut weights) = (0.0, 0.0);
        for (m, found) in detected.0.iter().enumerate() {
            let Some((at, weight)) = found else { continue };
            let r2 = projected[assignment(m)].map_or(f64::INFINITY, |p| (p - at).norm_squared() / (sigma_px * sigma_px));
            sum += weight * if r2.is_finite() { r2 / (1.0 + r2) } else { 1.0 };
            weights += weight;
        }
        if weights > 0.0 { sum / weights } else { 0.0 }
    };
    let mirror = mirrored();
    cost_with(&|m| m).min(cost_with(&|m| mirror[m]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig;

    fn markers_of(figure: &body::Figure, q: &body::Q) -> Vec<Vector3<f64>> {
        let all = figure.marker_positions(q);
        MARKER_KEYPOINTS.iter().map(|(name, _)| all[body::markers::marker_index(name).unwrap()]).collect()
    }

    /// Keypoints detected exactly where `markers` project (the ears on the head marker).
    fn detections(camera: &Camera, markers: &[Vector3<f64>]) -> Vec<Keypoint> {
        let mut keypoints = vec![Keypoint { x: 0.0, y: 0.0, visibility: 0.0 }; 33];
        for ((_, indices), marker) in MARKER_KEYPOINTS.iter().zip(markers).filter(|((_, k), _)| k.len() == 1) {
            let p = camera.project(marker).unwrap();
            keypoints[indices[0]] = Keypoint { x: p.x, y: p.y, visibility: 0.9 };
        }
        let head = camera.project(&markers[2]).unwrap();
        keypoints[7] = Keypoint { x: head.x, y: head.y, visibility: 0.9 };
        keypoints[8] = keypoints[7];
        keypoints
    }

    #[test]
    fn the_truth_costs_least_and_swaps_and_outliers_cost_little() {
        let figure = body::Figure::default();
        let mut q = figure.neutral_pose();
        q[body::skeleton::dof_index("lsho_y").unwrap()] = 0.8;
        let truth = markers_of(&figure, &q);
        let camera = &rig("ring4").unwrap()[0];
        let keypoints = detections(camera, &truth);
        let detected = DetectedMarkers::new(&keypoints, 1);
        let at_truth = keypoint_cost(camera, &truth, &detected, 10.0);
        let mut moved = q;
        moved[body::skeleton::dof_index("lelb_y").unwrap()] = -1.0;
        let off = keypoint_cost(camera, &markers_of(&figure, &moved), &detected, 10.0);
        // The truth costs nearly nothing (the detected thorax and pelvis are the means of the
        // shoulders and hips, a few millimetres from the figure's own markers).
        assert!(at_truth < 1e-3 && off > 20.0 * at_truth, "{at_truth} {off}");
        // Left and right exchanged in the detections: the truth costs the same.
        let mut swapped = keypoints.clone();
        for (l, r) in [(11, 12), (13, 14), (15, 16), (23, 24), (25, 26), (27, 28), (29, 30), (31, 32)] {
            swapped.swap(l, r);
        }
        assert!((keypoint_cost(camera, &truth, &DetectedMarkers::new(&swapped, 1), 10.0) - at_truth).abs() < 1e-12);
        // One wild detection costs at most its share.
        let mut wild = keypoints;
        wild[15].x += 5000.0;
        let cost = keypoint_cost(camera, &truth, &DetectedMarkers::new(&wild, 1), 10.0);
        assert!(cost > at_truth && cost < at_truth + 1.0 / 19.0 + 1e-9, "{cost}");
    }
}
