//! Physical plausibility of a track, as measured in recent physics-based capture work, over the
//! figure's markers and soles (toe and heel markers) in a known scene:
//!
//! - penetration (mm): per frame, the depth of the deepest marker below the scene's surface
//!   under it; the mean over frames;
//! - floating (mm): per frame, how far the lowest sole point is above the surface beyond the
//!   contact tolerance ([`CONTACT_TOLERANCE_M`]), that is how high the body hovers with no foot
//!   on the ground; the mean over frames (flight phases of running or jumping count too);
//! - foot skate (mm per frame): the horizontal displacement of a sole point between consecutive
//!   frames in which it is in contact (within the tolerance of the surface) in both; the mean
//!   over all such pairs;
//! - jitter (mm per frame³): the norm of the third finite difference of every marker's position,
//!   `p[f+1] − 3 p[f] + 3 p[f−1] − p[f−2]`, averaged over markers and frames (frames are taken
//!   as they come, even when some were dropped).

use body::markers::SOLES;
use body::{Figure, Q};
use nalgebra::Vector3;
use physics::Scene;

/// A sole point this close to the surface is in contact, m.
pub const CONTACT_TOLERANCE_M: f64 = 0.02;

/// The plausibility metrics of a track.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Plausibility {
    /// Mean deepest penetration, mm.
    pub penetration_mm: f64,
    /// Mean floating height, mm.
    pub float_mm: f64,
    /// Mean horizontal slide of sole points in contact, mm per frame.
    pub skate_mm_per_frame: f64,
    /// Mean third difference of marker positions, mm per frame³.
    pub jitter: f64,
}

/// The metrics of poses of `figure` in `scene`.
pub fn plausibility(figure: &Figure, poses: &[Q], scene: &Scene) -> Plausibility {
    if poses.is_empty() {
        return Plausibility::default();
    }
    let markers: Vec<Vec<Vector3<f64>>> = poses.iter().map(|q| figure.marker_positions(q)).collect();
    let height = |p: &Vector3<f64>| p.z - scene.support_height_m(p.x, p.y);
    let soles = SOLES.as_flattened();
    let frames = markers.len() as f64;
    let penetration = markers.iter().map(|m| m.iter().map(|p| (-height(p)).max(0.0)).fold(0.0, f64::max)).sum::<f64>() / frames;
    let float = markers
        .iter()
        .map(|m| (soles.iter().map(|&s| height(&m[s])).fold(f64::INFINITY, f64::min) - CONTACT_TOLERANCE_M).max(0.0))
        .sum::<f64>()
        / frames;
    let (mut skate, mut pairs) = (0.0, 0usize);
    for w in markers.windows(2) {
        for &s in soles {
            if height(&w[0][s]) < CONTACT_TOLERANCE_M && height(&w[1][s]) < CONTACT_TOLERANCE_M {
                skate += (w[1][s] - w[0][s]).xy().norm();
                pairs += 1;
            }
        }
    }
    let (mut jitter, mut terms) = (0.0, 0usize);
    for w in markers.windows(4) {
        for m in 0..w[0].len() {
            jitter += (w[3][m] - 3.0 * w[2][m] + 3.0 * w[1][m] - w[0][m]).norm();
            terms += 1;
        }
    }
    Plausibility {
        penetration_mm: 1000.0 * penetration,
        float_mm: 1000.0 * float,
        skate_mm_per_frame: if pairs == 0 { 0.0 } else { 1000.0 * skate / pairs as f64 },
        jitter: if terms == 0 { 0.0 } else { 1000.0 * jitter / terms as f64 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values_on_hand_made_tracks() {
        let figure = Figure::default();
        let scene = Scene::flat();
        // Standing still on the ground: nothing wrong.
        let still = vec![figure.neutral_pose(); 10];
        let clean = plausibility(&figure, &still, &scene);
        assert!(clean.penetration_mm < 1e-6 && clean.float_mm < 1e-6 && clean.skate_mm_per_frame < 1e-6 && clean.jitter < 1e-6, "{clean:?}");
        // 2 cm under the ground.
        let sunk: Vec<Q> = still.iter().map(|q| {
            let mut q = *q;
            q[2] -= 0.02;
            q
        }).collect();
        assert!((plausibility(&figure, &sunk, &scene).penetration_mm - 20.0).abs() < 1e-6);
        // Sliding along x at 5 mm per frame with both feet on the ground.
        let sliding: Vec<Q> = (0..10).map(|f| {
            let mut q = figure.neutral_pose();
            q[0] = 0.005 * f as f64;
            q
        }).collect();
        let slide = plausibility(&figure, &sliding, &scene);
        assert!((slide.skate_mm_per_frame - 5.0).abs() < 1e-6, "{slide:?}");
        assert!(slide.jitter < 1e-6);
        // 10 cm in the air: floating 80 mm above the tolerance.
        let floating: Vec<Q> = still.iter().map(|q| {
            let mut q = *q;
            q[2] += 0.1;
            q
        }).collect();
        assert!((plausibility(&figure, &floating, &scene).float_mm - 80.0).abs() < 1e-6);
    }
}
