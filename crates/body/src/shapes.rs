//! The figure's two geometries, each shape fixed in a segment frame (metres): collision shapes
//! (capsules, and each foot on its shank: a box, or the convex solid over a learned [`Sole`]) for
//! the physics, and visual shapes (tapered elliptical cylinders and an ellipsoid head) for
//! silhouettes.

use crate::dimensions::Dimensions;
use crate::sole::Sole;
use crate::skeleton::Segment;
use nalgebra::Vector3;

/// A collision shape in its segment's frame.
#[derive(Clone, Debug, PartialEq)]
pub enum CollisionShape {
    /// The set of points within `radius` of the segment from `start` to `end`.
    Capsule {
        /// One end of the axis, m.
        start: Vector3<f64>,
        /// The other end, m.
        end: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// An axis-aligned box.
    Box {
        /// Centre, m.
        center: Vector3<f64>,
        /// Half extents along the segment axes, m.
        half_extents: Vector3<f64>,
    },
    /// The convex hull of these points, m.
    ConvexHull {
        /// The points (corners of the solid and points on its surface), m.
        points: Vec<Vector3<f64>>,
    },
}

/// A visual shape in its segment's frame.
#[derive(Clone, Debug, PartialEq)]
pub enum VisualShape {
    /// A cylinder from `start` to `end` whose elliptical cross-section shrinks or grows linearly:
    /// semi-axes `start_radii` at `start` and `end_radii` at `end`, the first along
    /// `major_direction` (perpendicular to the axis) and the second perpendicular to both.
    TaperedCylinder {
        /// Centre of the first end cap, m.
        start: Vector3<f64>,
        /// Centre of the second end cap, m.
        end: Vector3<f64>,
        /// Semi-axes at `start`, m.
        start_radii: [f64; 2],
        /// Semi-axes at `end`, m.
        end_radii: [f64; 2],
        /// Unit direction of the first semi-axis.
        major_direction: Vector3<f64>,
    },
    /// An ellipsoid with axes along the segment's axes.
    Ellipsoid {
        /// Centre, m.
        center: Vector3<f64>,
        /// Semi-axes along x, y, z, m.
        semi_axes: Vector3<f64>,
    },
}

/// A shape together with the segment it is fixed to.
#[derive(Clone, Debug, PartialEq)]
pub struct Attached<S> {
    /// The segment.
    pub segment: Segment,
    /// The shape, in that segment's frame.
    pub shape: S,
}

/// Collision capsules are this fraction of a limb's visual radius: flesh gives, bone does not,
/// and slimmer capsules keep the arms clear of the thighs in the zero pose.
const COLLISION_RADIUS_FRACTION: f64 = 0.85;

fn z(value: f64) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, value)
}

fn capsule(segment: Segment, start: Vector3<f64>, end: Vector3<f64>, radius: f64) -> Attached<CollisionShape> {
    Attached { segment, shape: CollisionShape::Capsule { start, end, radius } }
}

fn round_limb(segment: Segment, length: f64, start_radius: f64, end_radius: f64) -> Attached<VisualShape> {
    Attached {
        segment,
        shape: VisualShape::TaperedCylinder {
            start: Vector3::zeros(),
            end: z(-length),
            start_radii: [start_radius, start_radius],
            end_radii: [end_radius, end_radius],
            major_direction: Vector3::x(),
        },
    }
}

/// Centre of the head ellipsoid in the head frame, m.
pub fn head_center(d: &Dimensions) -> Vector3<f64> {
    z(d.head_length_m - d.widths.head_half_height_m)
}

/// The collision shapes of a figure with these dimensions and soles.
pub fn collision_shapes(d: &Dimensions, sole: &Sole) -> Vec<Attached<CollisionShape>> {
    use Segment::*;
    let w = &d.widths;
    let k = COLLISION_RADIUS_FRACTION;
    let pelvis_radius = w.pelvis_half_depth_m * k;
    let pelvis_half_span = (w.pelvis_half_width_m * 0.8 - pelvis_radius).max(0.01);
    let pelvis_z = 0.3 * d.pelvis_length_m;
    let shoulder_z = d.torso_length_m - d.shoulder_drop_m;
    let chest_radius = w.chest_half_depth_m;
    let chest_z = shoulder_z - 0.5 * chest_radius;
    let chest_half_span = (w.chest_half_width_m - chest_radius).max(0.01);
    let waist_radius = w.waist_half_depth_m;
    let head_radius = w.head_half_width_m;
    let head_c = head_center(d);
    let head_half_span = (w.head_half_height_m - head_radius).max(0.0);
    let mut shapes = vec![
        capsule(
            Pelvis,
            Vector3::new(0.0, -pelvis_half_span, pelvis_z),
            Vector3::new(0.0, pelvis_half_span, pelvis_z),
            pelvis_radius,
        ),
        capsule(Torso, z(0.5 * waist_radius), z(chest_z - chest_radius), waist_radius),
        capsule(
            Torso,
            Vector3::new(0.0, -chest_half_span, chest_z),
            Vector3::new(0.0, chest_half_span, chest_z),
            chest_radius,
        ),
        capsule(Head, z(0.0), head_c - z(head_half_span + 0.5 * head_radius), w.neck_radius_m * k),
        capsule(Head, head_c - z(head_half_span), head_c + z(head_half_span), head_radius),
    ];
    let arm_radius = 0.5 * (w.upper_arm_radius_m + w.elbow_radius_m) * k;
    let forearm_radius = 0.5 * (w.elbow_radius_m + w.wrist_radius_m) * k;
    let thigh_radius = 0.5 * (w.thigh_radius_m + w.knee_radius_m) * k;
    let shank_radius = 0.5 * (w.knee_radius_m + w.ankle_radius_m) * k;
    for (upper, fore) in [(LUpperArm, LForearm), (RUpperArm, RForearm)] {
        shapes.push(capsule(upper, z(0.0), z(-d.upper_arm_length_m), arm_radius));
        shapes.push(capsule(fore, z(0.0), z(-(d.forearm_length_m + 0.6 * d.hand_length_m)), forearm_radius));
    }
    for (thigh, shank) in [(LThigh, LShank), (RThigh, RShank)] {
        shapes.push(capsule(thigh, z(0.0), z(-d.thigh_length_m), thigh_radius));
        shapes.push(capsule(shank, z(0.0), z(-d.shank_length_m), shank_radius));
        // The flat sole is the foot box itself (MuJoCo's box-plane contact, and the paper's foot).
        let foot = match sole.is_flat() {
            true => CollisionShape::Box {
                center: Vector3::new(0.5 * d.foot_length_m - d.heel_length_m, 0.0, -d.shank_length_m - 0.5 * d.ankle_height_m),
                half_extents: Vector3::new(0.5 * d.foot_length_m, 0.5 * d.foot_width_m, 0.5 * d.ankle_height_m),
            },
            false => CollisionShape::ConvexHull { points: sole.hull_points(d) },
        };
        shapes.push(Attached { segment: shank, shape: foot });
    }
    shapes
}

/// The visual shapes of a figure with these dimensions.
pub fn visual_shapes(d: &Dimensions) -> Vec<Attached<VisualShape>> {
    use Segment::*;
    let w = &d.widths;
    let shoulder_z = d.torso_length_m - d.shoulder_drop_m;
    let mut shapes = vec![
        Attached {
            segment: Pelvis,
            shape: VisualShape::TaperedCylinder {
                start: z(-0.6 * w.pelvis_half_depth_m),
                end: z(d.pelvis_length_m),
                start_radii: [w.pelvis_half_depth_m, w.pelvis_half_width_m],
                end_radii: [w.waist_half_depth_m, w.waist_half_width_m],
                major_direction: Vector3::x(),
            },
        },
        Attached {
            segment: Torso,
            shape: VisualShape::TaperedCylinder {
                start: z(0.0),
                end: z(shoulder_z + 0.3 * d.shoulder_drop_m),
                start_radii: [w.waist_half_depth_m, w.waist_half_width_m],
                end_radii: [w.chest_half_depth_m, w.chest_half_width_m],
                major_direction: Vector3::x(),
            },
        },
        Attached {
            segment: Head,
            shape: VisualShape::TaperedCylinder {
                start: z(-0.5 * d.shoulder_drop_m),
                end: head_center(d),
                start_radii: [w.neck_radius_m, w.neck_radius_m],
                end_radii: [w.neck_radius_m, w.neck_radius_m],
                major_direction: Vector3::x(),
            },
        },
        Attached {
            segment: Head,
            shape: VisualShape::Ellipsoid {
                center: head_center(d),
                semi_axes: Vector3::new(w.head_half_depth_m, w.head_half_width_m, w.head_half_height_m),
            },
        },
    ];
    for (upper, fore) in [(LUpperArm, LForearm), (RUpperArm, RForearm)] {
        shapes.push(round_limb(upper, d.upper_arm_length_m, w.upper_arm_radius_m, w.elbow_radius_m));
        shapes.push(round_limb(fore, d.forearm_length_m, w.elbow_radius_m, w.wrist_radius_m));
        // The hand hangs with the palm towards the thigh: broad front to back.
        shapes.push(Attached {
            segment: fore,
            shape: VisualShape::TaperedCylinder {
                start: z(-d.forearm_length_m),
                end: z(-(d.forearm_length_m + d.hand_length_m)),
                start_radii: [w.hand_half_width_m * 0.8, w.wrist_radius_m * 0.8],
                end_radii: [w.hand_half_width_m, w.wrist_radius_m * 0.5],
                major_direction: Vector3::x(),
            },
        });
    }
    for (thigh, shank) in [(LThigh, LShank), (RThigh, RShank)] {
        shapes.push(round_limb(thigh, d.thigh_length_m, w.thigh_radius_m, w.knee_radius_m));
        shapes.push(round_limb(shank, d.shank_length_m, w.knee_radius_m, w.ankle_radius_m));
        let sole_z = -d.shank_length_m - d.ankle_height_m;
        shapes.push(Attached {
            segment: shank,
            shape: VisualShape::TaperedCylinder {
                start: Vector3::new(-d.heel_length_m, 0.0, sole_z + 0.5 * d.ankle_height_m),
                end: Vector3::new(d.foot_length_m - d.heel_length_m, 0.0, sole_z + 0.25 * d.ankle_height_m),
                start_radii: [0.5 * d.ankle_height_m, 0.4 * d.foot_width_m],
                end_radii: [0.25 * d.ankle_height_m, 0.5 * d.foot_width_m],
                major_direction: Vector3::z(),
            },
        });
    }
    shapes
}
