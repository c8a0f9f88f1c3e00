//! Built-in camera rigs for synthetic sequences: `ring4`, four cameras at the corners of a
//! 3 m × 3 m capture area, 2.5 m high, looking at its centre 1 m above the floor (like the
//! Brown and HumanEva set-ups), 640×480 with a 60° horizontal field of view and no distortion;
//! `mono`, the first of them.

use crate::camera::Camera;
use nalgebra::{Matrix3, Vector3};

/// Horizontal field of view of the rig cameras, rad.
const FIELD_OF_VIEW_RAD: f64 = std::f64::consts::FRAC_PI_3;

/// A camera at `eye` looking at `target` with the world's z up in the image (y down).
pub fn look_at(name: &str, eye: Vector3<f64>, target: Vector3<f64>, width: u32, height: u32, horizontal_fov_rad: f64) -> Camera {
    let forward = (target - eye).normalize();
    let right = forward.cross(&Vector3::z()).normalize();
    let down = forward.cross(&right);
    let rotation = Matrix3::from_rows(&[right.transpose(), down.transpose(), forward.transpose()]);
    let f = 0.5 * width as f64 / (0.5 * horizontal_fov_rad).tan();
    Camera {
        name: name.to_string(),
        width,
        height,
        fx: f,
        fy: f,
        cx: 0.5 * width as f64 - 0.5,
        cy: 0.5 * height as f64 - 0.5,
        skew: 0.0,
        dist: [0.0; 5],
        rotation,
        translation: -(rotation * eye),
    }
}

/// A built-in rig by name (`ring4` or `mono`).
pub fn rig(name: &str) -> Option<Vec<Camera>> {
    let target = Vector3::new(0.0, 0.0, 1.0);
    let corners = [(1.5, -1.5), (1.5, 1.5), (-1.5, 1.5), (-1.5, -1.5)];
    let ring: Vec<Camera> = corners
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| look_at(&format!("C{}", i + 1), Vector3::new(x * 1.4, y * 1.4, 2.5), target, 640, 480, FIELD_OF_VIEW_RAD))
        .collect();
    match name {
        "ring4" => Some(ring),
        "mono" => Some(vec![ring[0].clone()]),
        _ => None,
    }
}
