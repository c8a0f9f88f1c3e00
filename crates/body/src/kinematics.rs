//! Forward kinematics of a pose `q` (segment frames, markers, the world axis of every DOF),
//! segment linear and angular velocities from (q, q̇), and analytic point and marker Jacobians
//! ∂p/∂q. Each rotational DOF's Jacobian column is `axis_world × (p − joint_origin_world)`;
//! each root translation's is its unit vector.

use crate::euler::axis_rotation;
use crate::skeleton::{JointKind, Segment, DOF_COUNT, SEGMENT_COUNT};
use crate::Figure;
use nalgebra::{Isometry3, Matrix3, SMatrix, Translation3, UnitQuaternion, Vector3};

/// Generalized coordinates of the figure, in [`crate::skeleton::DOF_NAMES`] order: metres for
/// the root translation, radians for every angle.
pub type Q = [f64; DOF_COUNT];

/// A 3 × 31 Jacobian of a world point with respect to `q`.
pub type PointJacobian = SMatrix<f64, 3, DOF_COUNT>;

/// The world frames of one pose.
#[derive(Clone, Debug)]
pub struct Frames {
    /// Rotation `world_from_segment` of each segment.
    pub rotation: [Matrix3<f64>; SEGMENT_COUNT],
    /// Origin of each segment (its joint centre) in the world, m.
    pub origin: [Vector3<f64>; SEGMENT_COUNT],
    /// World direction of each DOF's axis (the root translations' are the world axes).
    pub dof_axis: [Vector3<f64>; DOF_COUNT],
}

/// Linear velocity of a segment's origin and its angular velocity, in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentVelocity {
    /// Velocity of the segment origin, m/s.
    pub linear: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub angular: Vector3<f64>,
}

impl Frames {
    /// A point fixed in a segment (`point_in_segment`, m), in the world.
    #[inline]
    pub fn point(&self, segment: Segment, point_in_segment: &Vector3<f64>) -> Vector3<f64> {
        self.origin[segment.index()] + self.rotation[segment.index()] * point_in_segment
    }

    /// The rigid transform `world_from_segment`.
    pub fn world_from_segment(&self, segment: Segment) -> Isometry3<f64> {
        let rotation = nalgebra::Rotation3::from_matrix_unchecked(self.rotation[segment.index()]);
        Isometry3::from_parts(Translation3::from(self.origin[segment.index()]), UnitQuaternion::from_rotation_matrix(&rotation))
    }

    /// Jacobian ∂p/∂q of a world point `point_world` that moves with `segment`.
    pub fn point_jacobian(&self, segment: Segment, point_world: &Vector3<f64>) -> PointJacobian {
        let mut jacobian = PointJacobian::zeros();
        let mut current = Some(segment);
        while let Some(s) = current {
            let joint = s.joint();
            let lever = point_world - self.origin[s.index()];
            if joint.kind == JointKind::Free {
                for axis in 0..3 {
                    jacobian[(axis, joint.first_dof + axis)] = 1.0;
                }
            }
            let first = joint.first_rotation_dof();
            for dof in first..first + joint.axes.len() {
                jacobian.set_column(dof, &self.dof_axis[dof].cross(&lever));
            }
            current = s.parent();
        }
        jacobian
    }

    /// Velocities of every segment for the coordinate velocities `qdot`.
    pub fn segment_velocities(&self, qdot: &Q) -> [SegmentVelocity; SEGMENT_COUNT] {
        let mut out = [SegmentVelocity { linear: Vector3::zeros(), angular: Vector3::zeros() }; SEGMENT_COUNT];
        for segment in Segment::ALL {
            let i = segment.index();
            let joint = segment.joint();
            let first = joint.first_rotation_dof();
            let own_rates: Vector3<f64> =
                (first..first + joint.axes.len()).map(|dof| self.dof_axis[dof] * qdot[dof]).sum();
            out[i] = match segment.parent() {
                None => SegmentVelocity { linear: Vector3::new(qdot[0], qdot[1], qdot[2]), angular: own_rates },
                Some(parent) => {
                    let p = out[parent.index()];
                    let lever = self.origin[i] - self.origin[parent.index()];
                    SegmentVelocity { linear: p.linear + p.angular.cross(&lever), angular: p.angular + own_rates }
                }
            };
        }
        out
    }
}

impl Figure {
    /// Forward kinematics of a pose.
    pub fn forward(&self, q: &Q) -> Frames {
        let mut frames = Frames {
            rotation: [Matrix3::identity(); SEGMENT_COUNT],
            origin: [Vector3::zeros(); SEGMENT_COUNT],
            dof_axis: [Vector3::zeros(); DOF_COUNT],
        };
        for segment in Segment::ALL {
            let i = segment.index();
            let joint = segment.joint();
            let (mut rotation, origin) = match segment.parent() {
                None => {
                    for axis in 0..3 {
                        frames.dof_axis[axis] = Vector3::ith(axis, 1.0);
                    }
                    (Matrix3::identity(), Vector3::new(q[0], q[1], q[2]))
                }
                Some(parent) => {
                    let p = parent.index();
                    (frames.rotation[p], frames.origin[p] + frames.rotation[p] * self.joint_offset(segment))
                }
            };
            let first = joint.first_rotation_dof();
            for (k, &axis) in joint.axes.iter().enumerate() {
                frames.dof_axis[first + k] = rotation * axis.unit();
                rotation *= axis_rotation(axis, q[first + k]);
            }
            frames.rotation[i] = rotation;
            frames.origin[i] = origin;
        }
        frames
    }

    /// World positions of all markers of a pose, in [`Figure::markers`] order, written into `out`
    /// (which must hold one entry per marker).
    pub fn marker_positions_into(&self, frames: &Frames, out: &mut [Vector3<f64>]) {
        for (slot, marker) in out.iter_mut().zip(self.markers()) {
            *slot = frames.point(marker.segment, &marker.offset);
        }
    }

    /// World positions of all markers of a pose, m.
    pub fn marker_positions(&self, q: &Q) -> Vec<Vector3<f64>> {
        let frames = self.forward(q);
        let mut out = vec![Vector3::zeros(); self.markers().len()];
        self.marker_positions_into(&frames, &mut out);
        out
    }

    /// Jacobian ∂marker/∂q of one marker (index into [`Figure::markers`]).
    pub fn marker_jacobian(&self, frames: &Frames, marker: usize) -> PointJacobian {
        let m = &self.markers()[marker];
        frames.point_jacobian(m.segment, &frames.point(m.segment, &m.offset))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::markers::{EVAL_MARKER_NAMES, HEELS, LEFT_TOE, RIGHT_TOE};
    use crate::skeleton::DOF_NAMES;
    use rand::{Rng, SeedableRng};

    fn random_pose(rng: &mut impl Rng) -> Q {
        let mut q = [0.0; DOF_COUNT];
        for (dof, value) in q.iter_mut().enumerate() {
            *value = if dof < 3 { rng.gen_range(-1.0..1.0) } else { rng.gen_range(-1.2..1.2) };
        }
        q
    }

    #[test]
    fn neutral_pose_stands_on_the_ground_at_full_height() {
        let figure = Figure::default();
        let q = figure.neutral_pose();
        let markers = figure.marker_positions(&q);
        for index in [LEFT_TOE, RIGHT_TOE, HEELS[0], HEELS[1]] {
            assert!(markers[index].z.abs() < 0.005, "{} at {}", figure.markers()[index].name, markers[index].z);
        }
        let frames = figure.forward(&q);
        let top_of_head = frames.point(Segment::Head, &Vector3::new(0.0, 0.0, figure.dimensions().head_length_m));
        assert!((top_of_head.z - figure.height_m()).abs() < 0.01);
        assert!((figure.height_m() - 1.75).abs() < 1e-9);
        // The ellipsoid's top is the top of the head.
        let d = figure.dimensions();
        let head_marker = markers[2];
        assert!((head_marker.z + d.widths.head_half_height_m - figure.height_m()).abs() < 1e-9);
        // Left markers are on the left (+y) and the figure faces +x.
        for (name, p) in EVAL_MARKER_NAMES.iter().zip(&markers) {
            if name.starts_with('l') {
                assert!(p.y > 0.05, "{name}");
            }
        }
        assert!(markers[LEFT_TOE].x > markers[HEELS[0]].x);
        let total: f64 = Segment::ALL.iter().map(|&s| figure.mass_properties(s).mass_kg).sum();
        assert!((total - figure.mass_kg()).abs() < 1e-9);
    }

    #[test]
    fn marker_jacobians_match_central_differences() {
        let figure = Figure::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let h = 1e-6;
        for _ in 0..20 {
            let q = random_pose(&mut rng);
            let frames = figure.forward(&q);
            for marker in 0..figure.markers().len() {
                let analytic = figure.marker_jacobian(&frames, marker);
                for dof in 0..DOF_COUNT {
                    let (mut plus, mut minus) = (q, q);
                    plus[dof] += h;
                    minus[dof] -= h;
                    let fd = (figure.marker_positions(&plus)[marker] - figure.marker_positions(&minus)[marker]) / (2.0 * h);
                    let column = analytic.column(dof).into_owned();
                    let scale = fd.norm().max(column.norm()).max(1e-3);
                    assert!(
                        (fd - column).norm() / scale < 1e-6,
                        "marker {} dof {}: analytic {column:?} fd {fd:?}",
                        figure.markers()[marker].name,
                        DOF_NAMES[dof]
                    );
                }
            }
        }
    }

    #[test]
    fn segment_velocities_match_finite_differences() {
        let figure = Figure::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let h = 1e-6;
        for _ in 0..20 {
            let q = random_pose(&mut rng);
            let mut qdot = [0.0; DOF_COUNT];
            for v in qdot.iter_mut() {
                *v = rng.gen_range(-2.0..2.0);
            }
            let step = |t: f64| {
                let mut p = q;
                for dof in 0..DOF_COUNT {
                    p[dof] += t * qdot[dof];
                }
                figure.forward(&p)
            };
            let (plus, minus, at) = (step(h), step(-h), figure.forward(&q));
            let velocities = at.segment_velocities(&qdot);
            for segment in Segment::ALL {
                let i = segment.index();
                let linear = (plus.origin[i] - minus.origin[i]) / (2.0 * h);
                let rdot = (plus.rotation[i] - minus.rotation[i]) / (2.0 * h);
                let skew = rdot * at.rotation[i].transpose();
                let angular = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
                assert!((linear - velocities[i].linear).norm() < 1e-6 * linear.norm().max(1.0), "{segment:?}");
                assert!((angular - velocities[i].angular).norm() < 1e-6 * angular.norm().max(1.0), "{segment:?}");
            }
        }
    }
}
