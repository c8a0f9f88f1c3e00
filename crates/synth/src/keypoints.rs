//! Synthetic 2D keypoints: what BlazePose would detect of the rendered person, for measuring the
//! keypoint likelihood and the automatic start where the truth is known. Per view and frame, the
//! person's markers are projected into BlazePose's 33-keypoint layout ([`vision::MARKER_KEYPOINTS`]:
//! a marker detected by one keypoint becomes it; the pelvis's and thorax's two are the hips and
//! shoulders; both ears are put at the head), moved by Gaussian noise, and with a small
//! probability every left keypoint exchanged with its right one (a detector's swap). Keypoints
//! the figure has no marker for are unseen (visibility 0).

use body::random::gaussian;
use body::{Figure, Q};
use nalgebra::Vector3;
use rand::Rng;
use vision::{Camera, Keypoint, MARKER_KEYPOINTS};

/// MediaPipe's keypoint count.
const KEYPOINTS: usize = 33;
/// Visibility given to the rendered keypoints.
const VISIBILITY: f64 = 0.95;
/// BlazePose's ears (left, right), put at the head marker.
const EARS: [usize; 2] = [7, 8];

/// How the rendered keypoints depart from the truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeypointNoise {
    /// Standard deviation of each coordinate's error, px.
    pub sigma_px: f64,
    /// Probability that a view's frame has left and right exchanged.
    pub swap_probability: f64,
}

/// The keypoints `camera` would see of `figure` in pose `q`; those that project behind the
/// camera or outside the image are unseen.
pub fn render_keypoints(figure: &Figure, q: &Q, camera: &Camera, noise: &KeypointNoise, rng: &mut impl Rng) -> Vec<Keypoint> {
    let markers = figure.marker_positions(q);
    let mut points = vec![Keypoint { x: 0.0, y: 0.0, visibility: 0.0 }; KEYPOINTS];
    let mut place = |k: usize, at: &Vector3<f64>, rng: &mut dyn rand::RngCore| {
        let Some(p) = camera.project(at) else { return };
        let (x, y) = (p.x + noise.sigma_px * gaussian(rng), p.y + noise.sigma_px * gaussian(rng));
        if x >= 0.0 && y >= 0.0 && x < camera.width as f64 && y < camera.height as f64 {
            points[k] = Keypoint { x, y, visibility: VISIBILITY };
        }
    };
    for (name, keypoints) in MARKER_KEYPOINTS.iter().filter(|(_, k)| k.len() == 1) {
        let m = body::markers::marker_index(name).expect("a figure marker");
        place(keypoints[0], &markers[m], rng);
    }
    let head = &markers[body::markers::marker_index("head").expect("a figure marker")];
    for ear in EARS {
        place(ear, head, rng);
    }
    if rng.gen_bool(noise.swap_probability.clamp(0.0, 1.0)) {
        swap_left_right(&mut points);
    }
    points
}

/// Exchanges every left keypoint of MediaPipe's layout with its right one: the eyes' three
/// (1-3 with 4-6), then each pair from the ears on (7 with 8, … 31 with 32); the nose stays.
fn swap_left_right(points: &mut [Keypoint]) {
    for left in 1..=3 {
        points.swap(left, left + 3);
    }
    for left in (7..KEYPOINTS).step_by(2) {
        points.swap(left, left + 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn keypoints_land_on_the_markers_and_a_swap_exchanges_sides() {
        let figure = Figure::default();
        let q = figure.neutral_pose();
        let camera = &vision::rig("ring4").unwrap()[0];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let exact = render_keypoints(&figure, &q, camera, &KeypointNoise { sigma_px: 0.0, swap_probability: 0.0 }, &mut rng);
        let errors = vision::reprojection_errors_px(camera, &figure.marker_positions(&q), &exact);
        // 16 single-keypoint markers and the head (both ears on it) exactly; the pelvis and
        // thorax are compared with the mean of two projected keypoints (hips, shoulders), which
        // is within a pixel of the projected marker.
        assert_eq!(errors.len(), 19);
        assert!(errors[2..].iter().all(|e| *e < 1e-9) && errors[..2].iter().all(|e| *e < 1.0), "{errors:?}");
        let swapped = render_keypoints(&figure, &q, camera, &KeypointNoise { sigma_px: 0.0, swap_probability: 1.0 }, &mut rng);
        assert_eq!((swapped[11].x, swapped[12].x, swapped[27].y), (exact[12].x, exact[11].x, exact[28].y));
        let noisy = render_keypoints(&figure, &q, camera, &KeypointNoise { sigma_px: 3.0, swap_probability: 0.0 }, &mut rng);
        let spread = (11..29).map(|k| (noisy[k].x - exact[k].x).powi(2)).sum::<f64>() / 18.0;
        assert!(spread.sqrt() > 1.0 && spread.sqrt() < 6.0, "{}", spread.sqrt());
    }
}
