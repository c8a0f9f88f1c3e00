//! The figure's structure: its 13 segments, their joints, the Euler conventions of every joint
//! and the names and order of the 31 DOFs. Every other crate takes these conventions from here.
//!
//! Frames: the world is z up. In the zero pose every segment frame is parallel to the world
//! (x forward, y to the figure's left, z up); a joint's origin sits at a fixed offset in its
//! parent's frame. A rotational joint with axes `[a, b, c]` rotates its child by
//! `R_a(q_a) · R_b(q_b) · R_c(q_c)` (intrinsic Euler angles: each rotation about the axis as
//! moved by the previous ones), which is exactly how MuJoCo composes hinges listed in that order
//! within one body. Angles are positive by the right-hand rule about the parent's +x, +y, +z;
//! so, with limbs hanging along −z, a negative `*_y` swings a thigh or upper arm forward and a
//! positive `knee_y` bends the knee.
//!
//! The root is a 6-DOF joint: translation `root_tx, root_ty, root_tz` of the pelvis origin (the
//! midpoint of the hip centres) in the world, then the intrinsic Euler angles `Z, X, Y`
//! (`root_rz` heading, `root_rx` roll, `root_ry` pitch). This order puts the heading first, so
//! removing global heading is dropping one angle, and puts the gimbal lock at a roll of ±90°
//! (lying on a side), away from the upright poses that are tracked and from lying face up or down
//! (pitch ±90°, which is regular). See [`crate::euler::root_quaternion`] and
//! [`crate::euler::root_euler_from_quaternion`] for the conversions the physics needs.

/// One axis of a joint, in the parent's frame at the joint's preceding rotations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Axis {
    /// The forward axis.
    X,
    /// The left axis.
    Y,
    /// The up axis.
    Z,
}

impl Axis {
    /// The unit vector of this axis.
    pub fn unit(self) -> nalgebra::Vector3<f64> {
        match self {
            Axis::X => nalgebra::Vector3::x(),
            Axis::Y => nalgebra::Vector3::y(),
            Axis::Z => nalgebra::Vector3::z(),
        }
    }
}

/// The figure's 13 rigid segments, in the order of the kinematic tree (parents first).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    /// The root: lower trunk, origin midway between the hip centres.
    Pelvis,
    /// Middle and upper trunk, origin at the lumbar (spine) joint.
    Torso,
    /// Neck and head, origin at the base of the neck.
    Head,
    /// Left clavicle, origin at the sternoclavicular joint.
    LClavicle,
    /// Left upper arm, origin at the shoulder centre.
    LUpperArm,
    /// Left forearm with the hand, origin at the elbow centre.
    LForearm,
    /// Right clavicle.
    RClavicle,
    /// Right upper arm.
    RUpperArm,
    /// Right forearm with the hand.
    RForearm,
    /// Left thigh, origin at the hip centre.
    LThigh,
    /// Left shank with the rigid foot, origin at the knee centre.
    LShank,
    /// Right thigh.
    RThigh,
    /// Right shank with the rigid foot.
    RShank,
}

/// Number of segments.
pub const SEGMENT_COUNT: usize = 13;
/// Number of generalized coordinates (DOFs).
pub const DOF_COUNT: usize = 31;
/// Number of root DOFs (3 translations then 3 rotations); they come first in `q`.
pub const ROOT_DOF_COUNT: usize = 6;
/// Number of joint DOFs (every DOF but the root's), each with its own servo in the simulation.
pub const JOINT_DOF_COUNT: usize = DOF_COUNT - ROOT_DOF_COUNT;

impl Segment {
    /// All segments in tree order (index = `segment as usize`).
    pub const ALL: [Segment; SEGMENT_COUNT] = [
        Segment::Pelvis,
        Segment::Torso,
        Segment::Head,
        Segment::LClavicle,
        Segment::LUpperArm,
        Segment::LForearm,
        Segment::RClavicle,
        Segment::RUpperArm,
        Segment::RForearm,
        Segment::LThigh,
        Segment::LShank,
        Segment::RThigh,
        Segment::RShank,
    ];

    /// Index of the segment in [`Segment::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The snake-case name used in files (`"l_upper_arm"`).
    pub fn name(self) -> &'static str {
        match self {
            Segment::Pelvis => "pelvis",
            Segment::Torso => "torso",
            Segment::Head => "head",
            Segment::LClavicle => "l_clavicle",
            Segment::LUpperArm => "l_upper_arm",
            Segment::LForearm => "l_forearm",
            Segment::RClavicle => "r_clavicle",
            Segment::RUpperArm => "r_upper_arm",
            Segment::RForearm => "r_forearm",
            Segment::LThigh => "l_thigh",
            Segment::LShank => "l_shank",
            Segment::RThigh => "r_thigh",
            Segment::RShank => "r_shank",
        }
    }

    /// The parent segment, `None` for the root.
    pub fn parent(self) -> Option<Segment> {
        use Segment::*;
        match self {
            Pelvis => None,
            Torso | LThigh | RThigh => Some(Pelvis),
            Head | LClavicle | RClavicle => Some(Torso),
            LUpperArm => Some(LClavicle),
            RUpperArm => Some(RClavicle),
            LForearm => Some(LUpperArm),
            RForearm => Some(RUpperArm),
            LShank => Some(LThigh),
            RShank => Some(RThigh),
        }
    }

    /// The joint that connects this segment to its parent (or the world, for the root).
    pub fn joint(self) -> &'static JointSpec {
        &JOINTS[self.index()]
    }

    /// Whether `self` is `other`'s ancestor or `other` itself.
    pub fn is_ancestor_of(self, other: Segment) -> bool {
        let mut current = Some(other);
        while let Some(segment) = current {
            if segment == self {
                return true;
            }
            current = segment.parent();
        }
        false
    }

    /// Number of joints on the tree path between two segments (0 for the same segment).
    pub fn tree_distance(self, other: Segment) -> usize {
        let depth = |s: Segment| {
            let mut d = 0;
            let mut cur = s.parent();
            while let Some(p) = cur {
                d += 1;
                cur = p.parent();
            }
            d
        };
        let (mut a, mut b) = (self, other);
        let (mut da, mut db) = (depth(a), depth(b));
        let mut steps = 0;
        while da > db {
            a = a.parent().unwrap_or(a);
            da -= 1;
            steps += 1;
        }
        while db > da {
            b = b.parent().unwrap_or(b);
            db -= 1;
            steps += 1;
        }
        while a != b {
            a = a.parent().unwrap_or(a);
            b = b.parent().unwrap_or(b);
            steps += 2;
        }
        steps
    }
}

/// The kind of a joint, by its number of rotational DOFs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// The 6-DOF root (3 translations, 3 rotations).
    Free,
    /// 3 rotational DOFs.
    Ball,
    /// 2 rotational DOFs.
    Saddle,
    /// 1 rotational DOF.
    Hinge,
}

/// A joint's conventions: its name, kind, rotation axes in Euler order and its first DOF.
#[derive(Clone, Copy, Debug)]
pub struct JointSpec {
    /// Joint name, the prefix of its DOF names.
    pub name: &'static str,
    /// Kind of joint.
    pub kind: JointKind,
    /// Rotation axes in application order (intrinsic Euler angles).
    pub axes: &'static [Axis],
    /// Index in `q` of the joint's first DOF (for the root, its first translation).
    pub first_dof: usize,
}

impl JointSpec {
    /// Index in `q` of the joint's first rotational DOF.
    pub fn first_rotation_dof(&self) -> usize {
        match self.kind {
            JointKind::Free => self.first_dof + 3,
            _ => self.first_dof,
        }
    }

    /// Number of DOFs of the joint, translations included.
    pub fn dof_count(&self) -> usize {
        match self.kind {
            JointKind::Free => 6,
            _ => self.axes.len(),
        }
    }
}

use Axis::{X, Y, Z};

/// The joints, one per segment in [`Segment::ALL`] order.
pub static JOINTS: [JointSpec; SEGMENT_COUNT] = [
    JointSpec { name: "root", kind: JointKind::Free, axes: &[Z, X, Y], first_dof: 0 },
    JointSpec { name: "spine", kind: JointKind::Saddle, axes: &[Y, X], first_dof: 6 },
    JointSpec { name: "neck", kind: JointKind::Ball, axes: &[Y, X, Z], first_dof: 8 },
    JointSpec { name: "lclav", kind: JointKind::Saddle, axes: &[Z, X], first_dof: 11 },
    JointSpec { name: "lsho", kind: JointKind::Ball, axes: &[X, Z, Y], first_dof: 13 },
    JointSpec { name: "lelb", kind: JointKind::Hinge, axes: &[Y], first_dof: 16 },
    JointSpec { name: "rclav", kind: JointKind::Saddle, axes: &[Z, X], first_dof: 17 },
    JointSpec { name: "rsho", kind: JointKind::Ball, axes: &[X, Z, Y], first_dof: 19 },
    JointSpec { name: "relb", kind: JointKind::Hinge, axes: &[Y], first_dof: 22 },
    JointSpec { name: "lhip", kind: JointKind::Ball, axes: &[Y, X, Z], first_dof: 23 },
    JointSpec { name: "lknee", kind: JointKind::Hinge, axes: &[Y], first_dof: 26 },
    JointSpec { name: "rhip", kind: JointKind::Ball, axes: &[Y, X, Z], first_dof: 27 },
    JointSpec { name: "rknee", kind: JointKind::Hinge, axes: &[Y], first_dof: 30 },
];

/// DOF names in `q` order.
pub const DOF_NAMES: [&str; DOF_COUNT] = [
    "root_tx", "root_ty", "root_tz", "root_rz", "root_rx", "root_ry", // root
    "spine_y", "spine_x", // spine
    "neck_y", "neck_x", "neck_z", // neck
    "lclav_z", "lclav_x", "lsho_x", "lsho_z", "lsho_y", "lelb_y", // left arm
    "rclav_z", "rclav_x", "rsho_x", "rsho_z", "rsho_y", "relb_y", // right arm
    "lhip_y", "lhip_x", "lhip_z", "lknee_y", // left leg
    "rhip_y", "rhip_x", "rhip_z", "rknee_y", // right leg
];

/// Index of a DOF by name.
pub fn dof_index(name: &str) -> Option<usize> {
    DOF_NAMES.iter().position(|n| *n == name)
}

/// The segment that a DOF moves (the child of its joint).
pub fn dof_segment(dof: usize) -> Segment {
    Segment::ALL
        .iter()
        .copied()
        .rev()
        .find(|s| s.joint().first_dof <= dof)
        .unwrap_or(Segment::Pelvis)
}

/// The DOF that `dof` becomes in the figure mirrored through its sagittal plane (world y → −y),
/// and the sign its value takes there: left and right swap, and rotations about x and z (and the
/// lateral translation) change sign, since `M R_z(a) R_x(b) R_y(c) M = R_z(−a) R_x(−b) R_y(c)`
/// for `M = diag(1, −1, 1)`; rotations about y (flexion, pitch) keep theirs.
pub fn mirrored_dof(dof: usize) -> (usize, f64) {
    let name = DOF_NAMES[dof];
    let lateral = match name.strip_prefix("root_") {
        Some(root) => root == "ty" || root == "rx" || root == "rz",
        None => name.ends_with("_x") || name.ends_with("_z"),
    };
    let partner = match (name.strip_prefix('l'), name.strip_prefix('r')) {
        (Some(side), _) => dof_index(&format!("r{side}")),
        (_, Some(side)) if !name.starts_with("root_") => dof_index(&format!("l{side}")),
        _ => None,
    };
    (partner.unwrap_or(dof), if lateral { -1.0 } else { 1.0 })
}

/// A pose mirrored through the figure's sagittal plane (see [`mirrored_dof`]).
pub fn mirrored_pose(q: &[f64; DOF_COUNT]) -> [f64; DOF_COUNT] {
    let mut out = [0.0; DOF_COUNT];
    for (dof, value) in q.iter().enumerate() {
        let (to, sign) = mirrored_dof(dof);
        out[to] = sign * value;
    }
    out
}

/// A pose, or a velocity, with the figure's left and right sides exchanged where it stands: its
/// limbs mirrored through its own sagittal plane (the vertical plane of its heading), the root's
/// place and heading kept. The joints are mirrored as by [`mirrored_dof`]; the root keeps its
/// translation, yaw and pitch and its roll changes sign, since with `M = diag(1, −1, 1)`
/// mirroring the world through that plane and the body through its own,
/// `(R_z(ψ) M R_z(−ψ)) R_z(ψ) R_x(φ) R_y(θ) M = R_z(ψ) R_x(−φ) R_y(θ)`. On a velocity the root's
/// linear and yaw rates are kept too: the limbs change sides, the path does not. An involution.
pub fn sides_exchanged(q: &[f64; DOF_COUNT]) -> [f64; DOF_COUNT] {
    let mut out = mirrored_pose(q);
    for kept in [ROOT_TY_DOF, ROOT_YAW_DOF] {
        out[kept] = q[kept];
    }
    out
}

/// A dynamic pose turned by `angle_rad` about the vertical through its root: its heading (the
/// root's yaw, the outermost of its Euler angles, so the other angles and every Euler rate stay)
/// changed by the angle and its root's horizontal velocity rotated with it; the root's place and
/// the joints kept. Returns the pose and the velocity.
pub fn turned(q: &[f64; DOF_COUNT], qdot: &[f64; DOF_COUNT], angle_rad: f64) -> ([f64; DOF_COUNT], [f64; DOF_COUNT]) {
    let (mut q, mut qdot) = (*q, *qdot);
    q[ROOT_YAW_DOF] += angle_rad;
    let (sin, cos) = angle_rad.sin_cos();
    let (vx, vy) = (qdot[0], qdot[1]);
    qdot[0] = cos * vx - sin * vy;
    qdot[1] = sin * vx + cos * vy;
    (q, qdot)
}

/// The root's lateral translation (`root_ty`) in `q`.
const ROOT_TY_DOF: usize = 1;

/// The root's yaw (`root_rz`, its heading) in `q`.
const ROOT_YAW_DOF: usize = 3;

/// Whether a DOF is one of the root's three translations.
pub fn is_translation_dof(dof: usize) -> bool {
    dof < 3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirroring_swaps_sides_flips_lateral_axes_and_is_an_involution() {
        let q: [f64; DOF_COUNT] = std::array::from_fn(|d| 0.1 + 0.01 * d as f64);
        let m = mirrored_pose(&q);
        let at = |name: &str| dof_index(name).unwrap();
        assert_eq!(m[at("rhip_y")], q[at("lhip_y")]);
        assert_eq!(m[at("lhip_x")], -q[at("rhip_x")]);
        assert_eq!(m[at("relb_y")], q[at("lelb_y")]);
        assert_eq!(m[at("root_ty")], -q[at("root_ty")]);
        assert_eq!(m[at("root_tx")], q[at("root_tx")]);
        assert_eq!(m[at("root_tz")], q[at("root_tz")]);
        assert_eq!(m[at("root_rz")], -q[at("root_rz")]);
        assert_eq!(m[at("root_ry")], q[at("root_ry")]);
        assert_eq!(m[at("spine_x")], -q[at("spine_x")]);
        assert_eq!(mirrored_pose(&m), q);
    }

    #[test]
    fn exchanging_sides_keeps_the_root_and_flips_only_its_roll() {
        let q: [f64; DOF_COUNT] = std::array::from_fn(|d| 0.1 + 0.01 * d as f64);
        let x = sides_exchanged(&q);
        let at = |name: &str| dof_index(name).unwrap();
        assert_eq!((DOF_NAMES[ROOT_TY_DOF], DOF_NAMES[ROOT_YAW_DOF]), ("root_ty", "root_rz"));
        for kept in ["root_tx", "root_ty", "root_tz", "root_rz", "root_ry", "spine_y"] {
            assert_eq!(x[at(kept)], q[at(kept)], "{kept}");
        }
        assert_eq!(x[at("root_rx")], -q[at("root_rx")]);
        assert_eq!(x[at("rknee_y")], q[at("lknee_y")]);
        assert_eq!(x[at("lhip_z")], -q[at("rhip_z")]);
        assert_eq!(sides_exchanged(&x), q);
    }

    #[test]
    fn joints_cover_every_dof_once_in_order() {
        let mut next = 0;
        for segment in Segment::ALL {
            let joint = segment.joint();
            assert_eq!(joint.first_dof, next, "{}", joint.name);
            for (k, axis) in joint.axes.iter().enumerate() {
                let dof = joint.first_rotation_dof() + k;
                let suffix = match axis {
                    Axis::X => 'x',
                    Axis::Y => 'y',
                    Axis::Z => 'z',
                };
                let expected = if segment == Segment::Pelvis {
                    format!("root_r{suffix}")
                } else {
                    format!("{}_{suffix}", joint.name)
                };
                assert_eq!(DOF_NAMES[dof], expected);
                assert_eq!(dof_segment(dof), segment);
            }
            next += joint.dof_count();
        }
        assert_eq!(next, DOF_COUNT);
    }

    #[test]
    fn parents_come_before_children() {
        for segment in Segment::ALL {
            if let Some(parent) = segment.parent() {
                assert!(parent.index() < segment.index());
            }
        }
        assert_eq!(Segment::LShank.tree_distance(Segment::LShank), 0);
        assert_eq!(Segment::LShank.tree_distance(Segment::LThigh), 1);
        assert_eq!(Segment::LThigh.tree_distance(Segment::RThigh), 2);
        assert_eq!(Segment::LForearm.tree_distance(Segment::Torso), 3);
        assert!(Segment::Torso.is_ancestor_of(Segment::LForearm));
        assert!(!Segment::LThigh.is_ancestor_of(Segment::RShank));
    }
}
