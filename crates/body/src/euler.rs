//! Euler angles: elementary rotations, extraction of intrinsic Tait–Bryan angles from a rotation
//! (continuous with a previous value, robust at gimbal lock), and the map between Euler-angle
//! rates and angular velocity. The root orientation is stored in `q` as intrinsic `Z, X, Y`
//! angles (see [`crate::skeleton`]); the physics engine holds it as a quaternion with the
//! angular velocity in the root frame, and converts through [`root_quaternion`],
//! [`root_euler_from_quaternion`] and [`euler_rates_from_angular_velocity`].

use crate::skeleton::Axis;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// Below this |cos(middle angle)|, a Tait–Bryan triple is treated as gimbal-locked.
pub const GIMBAL_LOCK_COS: f64 = 1e-9;

/// The rotation by `angle` radians about an axis.
#[inline]
pub fn axis_rotation(axis: Axis, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    match axis {
        Axis::X => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        Axis::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        Axis::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// The rotation of intrinsic Euler angles: `R_a0(angles[0]) · R_a1(angles[1]) · …`.
pub fn euler_rotation(axes: &[Axis], angles: &[f64]) -> Matrix3<f64> {
    axes.iter().zip(angles).fold(Matrix3::identity(), |r, (&axis, &angle)| r * axis_rotation(axis, angle))
}

/// `angle + 2πk` for the integer k that brings it nearest to `reference`.
pub fn unwrap_near(angle: f64, reference: f64) -> f64 {
    angle - (2.0 * PI) * ((angle - reference) / (2.0 * PI)).round()
}

fn axis_index(axis: Axis) -> usize {
    match axis {
        Axis::X => 0,
        Axis::Y => 1,
        Axis::Z => 2,
    }
}

/// The angle of a rotation that is (nearly) about one coordinate axis.
fn angle_about(axis: Axis, m: &Matrix3<f64>) -> f64 {
    let k1 = (axis_index(axis) + 1) % 3;
    let k2 = (axis_index(axis) + 2) % 3;
    m[(k2, k1)].atan2(m[(k1, k1)])
}

/// Intrinsic Tait–Bryan angles `[a, b, c]` with `R = R_i(a) R_j(b) R_k(c)` for three distinct
/// axes, chosen among the two solutions and all 2π shifts to be nearest to `reference` (pass the
/// previous frame's angles to keep a track continuous). At gimbal lock (|cos b| < 1e-9) the first
/// angle keeps its reference value and the third takes the rest of the rotation.
pub fn tait_bryan_from_rotation(axes: [Axis; 3], rotation: &Matrix3<f64>, reference: [f64; 3]) -> [f64; 3] {
    let (i, j, k) = (axis_index(axes[0]), axis_index(axes[1]), axis_index(axes[2]));
    debug_assert!(i != j && j != k && i != k, "Tait–Bryan angles need three distinct axes");
    // Parity of the permutation (i, j, k): +1 for cyclic orders such as (x, y, z).
    let sign = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
    let r = rotation;
    let sin_b = (sign * r[(i, k)]).clamp(-1.0, 1.0);
    let b = sin_b.asin();
    let cos_b = (1.0 - sin_b * sin_b).sqrt();
    let third = |a: f64, b: f64| {
        let residual = (axis_rotation(axes[0], a) * axis_rotation(axes[1], b)).transpose() * r;
        angle_about(axes[2], &residual)
    };
    if cos_b < GIMBAL_LOCK_COS {
        let a = reference[0];
        let c = third(a, b);
        return [a, b, unwrap_near(c, reference[2])];
    }
    let a = (-sign * r[(j, k)]).atan2(r[(k, k)]);
    let c = (-sign * r[(i, j)]).atan2(r[(i, i)]);
    let first = [unwrap_near(a, reference[0]), unwrap_near(b, reference[1]), unwrap_near(c, reference[2])];
    let second = [
        unwrap_near(a + PI, reference[0]),
        unwrap_near(PI - b, reference[1]),
        unwrap_near(c + PI, reference[2]),
    ];
    let distance = |s: &[f64; 3]| (0..3).map(|n| (s[n] - reference[n]).powi(2)).sum::<f64>();
    if distance(&second) < distance(&first) {
        second
    } else {
        first
    }
}

/// The root axes of `q`: intrinsic `Z, X, Y`.
pub const ROOT_AXES: [Axis; 3] = [Axis::Z, Axis::X, Axis::Y];

/// The root orientation of Euler angles `[rz, rx, ry]` as a unit quaternion.
pub fn root_quaternion(euler: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(euler_rotation(&ROOT_AXES, &euler)))
}

/// Root Euler angles `[rz, rx, ry]` of an orientation, nearest to `reference`.
pub fn root_euler_from_quaternion(orientation: &UnitQuaternion<f64>, reference: [f64; 3]) -> [f64; 3] {
    tait_bryan_from_rotation(ROOT_AXES, orientation.to_rotation_matrix().matrix(), reference)
}

/// The matrix E with `ω_world = E · [ȧ, ḃ, ċ]` for intrinsic angles on `axes`: its columns are
/// the world directions of the three rotation axes.
pub fn euler_rate_matrix(axes: [Axis; 3], angles: [f64; 3]) -> Matrix3<f64> {
    let r0 = axis_rotation(axes[0], angles[0]);
    let r01 = r0 * axis_rotation(axes[1], angles[1]);
    Matrix3::from_columns(&[axes[0].unit(), r0 * axes[1].unit(), r01 * axes[2].unit()])
}

/// World angular velocity, rad/s, of root Euler-angle rates.
pub fn angular_velocity_from_euler_rates(euler: [f64; 3], rates: [f64; 3]) -> Vector3<f64> {
    euler_rate_matrix(ROOT_AXES, euler) * Vector3::from(rates)
}

/// Root Euler-angle rates of a world angular velocity, rad/s. Exact away from gimbal lock; near
/// it (|cos rx| small) a damped least-squares solve keeps the rates finite, giving the rotation
/// about the locked axis to the first and third angles equally.
pub fn euler_rates_from_angular_velocity(euler: [f64; 3], angular_velocity_world: &Vector3<f64>) -> [f64; 3] {
    let e = euler_rate_matrix(ROOT_AXES, euler);
    let cos_b = euler[1].cos().abs();
    let solved = if cos_b > 1e-3 {
        e.lu().solve(angular_velocity_world)
    } else {
        let damping = 1e-6;
        (e.transpose() * e + Matrix3::identity() * damping).lu().solve(&(e.transpose() * angular_velocity_world))
    };
    let rates = solved.unwrap_or_else(Vector3::zeros);
    [rates.x, rates.y, rates.z]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    const ORDERS: [[Axis; 3]; 6] = [
        [Axis::X, Axis::Y, Axis::Z],
        [Axis::X, Axis::Z, Axis::Y],
        [Axis::Y, Axis::X, Axis::Z],
        [Axis::Y, Axis::Z, Axis::X],
        [Axis::Z, Axis::X, Axis::Y],
        [Axis::Z, Axis::Y, Axis::X],
    ];

    #[test]
    fn extraction_inverts_composition_for_every_order() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for axes in ORDERS {
            for _ in 0..200 {
                let angles = [rng.gen_range(-3.0..3.0), rng.gen_range(-1.5..1.5), rng.gen_range(-3.0..3.0)];
                let r = euler_rotation(&axes, &angles);
                let back = tait_bryan_from_rotation(axes, &r, angles);
                for n in 0..3 {
                    assert!((back[n] - angles[n]).abs() < 1e-9, "{axes:?} {angles:?} -> {back:?}");
                }
                // From a far reference, the rotation is still reproduced.
                let other = tait_bryan_from_rotation(axes, &r, [0.0; 3]);
                assert!((euler_rotation(&axes, &other) - r).norm() < 1e-9);
            }
        }
    }

    #[test]
    fn extraction_keeps_continuity_across_pi() {
        let axes = ROOT_AXES;
        let reference = [3.1, 0.1, -0.2];
        let r = euler_rotation(&axes, &[3.2, 0.1, -0.2]);
        let back = tait_bryan_from_rotation(axes, &r, reference);
        assert!((back[0] - 3.2).abs() < 1e-9, "{back:?}");
    }

    #[test]
    fn gimbal_lock_keeps_the_first_angle_and_reproduces_the_rotation() {
        let angles = [0.4, std::f64::consts::FRAC_PI_2, 0.3];
        let r = euler_rotation(&ROOT_AXES, &angles);
        let back = tait_bryan_from_rotation(ROOT_AXES, &r, [0.1, 1.5, 0.0]);
        assert!((back[0] - 0.1).abs() < 1e-12);
        assert!((euler_rotation(&ROOT_AXES, &back) - r).norm() < 1e-9);
    }

    #[test]
    fn rates_and_angular_velocity_are_inverse() {
        let euler = [0.7, -0.4, 1.2];
        let rates = [0.3, -1.1, 0.8];
        let w = angular_velocity_from_euler_rates(euler, rates);
        let back = euler_rates_from_angular_velocity(euler, &w);
        for n in 0..3 {
            assert!((back[n] - rates[n]).abs() < 1e-10);
        }
        // ω matches the finite difference of the rotation: Ṙ Rᵀ = [ω]×.
        let h = 1e-6;
        let at = |t: f64| euler_rotation(&ROOT_AXES, &[euler[0] + t * rates[0], euler[1] + t * rates[1], euler[2] + t * rates[2]]);
        let rdot = (at(h) - at(-h)) / (2.0 * h);
        let skew = rdot * at(0.0).transpose();
        let fd = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
        assert!((fd - w).norm() < 1e-6);
        let q = root_quaternion(euler);
        let e2 = root_euler_from_quaternion(&q, euler);
        assert!((e2[0] - euler[0]).abs() < 1e-9 && (e2[2] - euler[2]).abs() < 1e-9);
    }
}
