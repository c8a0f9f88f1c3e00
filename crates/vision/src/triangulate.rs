//! A 3D point from its pixels in calibrated views: the point nearest, in the weighted
//! least-squares sense, to the views' rays through those pixels (lens distortion inverted).

use crate::Camera;
use nalgebra::{Matrix3, Vector2, Vector3};

/// The point minimizing `Σ wᵢ · dist(p, rayᵢ)²` over the observations `(camera, pixel, weight)`
/// with positive weight, or None with fewer than two such views or (nearly) parallel rays.
pub fn triangulate<'a>(observations: impl IntoIterator<Item = (&'a Camera, Vector2<f64>, f64)>) -> Option<Vector3<f64>> {
    let (mut a, mut b, mut views) = (Matrix3::zeros(), Vector3::zeros(), 0);
    for (camera, pixel, weight) in observations.into_iter().filter(|o| o.2 > 0.0) {
        let direction = camera.ray(&pixel);
        // The projector onto the plane normal to the ray.
        let across = Matrix3::identity() - direction * direction.transpose();
        a += weight * across;
        b += weight * across * camera.center();
        views += 1;
    }
    if views < 2 {
        return None;
    }
    // Parallel rays leave the system singular along them.
    let eigen = a.symmetric_eigenvalues();
    if eigen.min() < 1e-9 * eigen.max() {
        return None;
    }
    a.lu().solve(&b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig;

    #[test]
    fn rays_of_a_point_meet_at_it() {
        let cameras = rig("ring4").unwrap();
        let point = Vector3::new(0.2, -0.1, 1.1);
        let found = triangulate(cameras.iter().map(|c| (c, c.project(&point).unwrap(), 1.0))).unwrap();
        assert!((found - point).norm() < 1e-9, "{found:?}");
        assert!(triangulate(cameras.iter().take(1).map(|c| (c, c.project(&point).unwrap(), 1.0))).is_none());
        assert!(triangulate(cameras.iter().map(|c| (c, c.project(&point).unwrap(), 0.0))).is_none());
    }
}
