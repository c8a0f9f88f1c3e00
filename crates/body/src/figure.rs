//! The figure: a person's dimensions, joint limits and soles, and everything derived from them
//! (joint offsets, markers, shapes, mass properties). Figure files are JSON holding
//! `{"dimensions": {...}, "limits": {"spine_y": [lo, hi], ...}}` and, when it is not the foot
//! box's flat bottom, `"sole": {"rise": [...]}`; the rest is rebuilt on load.

use crate::dimensions::Dimensions;
use crate::limits::JointLimits;
use crate::markers::{markers, Marker};
use crate::mass::{mass_properties, MassProperties};
use crate::shapes::{collision_shapes, visual_shapes, Attached, CollisionShape, VisualShape};
use crate::skeleton::{Segment, DOF_COUNT, SEGMENT_COUNT};
use crate::sole::Sole;
use crate::{BodyError, FileError};
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::path::Path;

/// The articulated figure of one person.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    dimensions: Dimensions,
    limits: JointLimits,
    sole: Sole,
    joint_offsets: [Vector3<f64>; SEGMENT_COUNT],
    markers: Vec<Marker>,
    collision: Vec<Attached<CollisionShape>>,
    visual: Vec<Attached<VisualShape>>,
    mass: [MassProperties; SEGMENT_COUNT],
}

/// The stored form of a figure.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureFile {
    /// The person's dimensions.
    pub dimensions: Dimensions,
    /// Joint DOF name → `[lower, upper]`, rad.
    pub limits: BTreeMap<String, [f64; 2]>,
    /// The soles; the foot box's flat bottom when absent.
    #[serde(default, skip_serializing_if = "Sole::is_flat")]
    pub sole: Sole,
}

impl Default for Figure {
    fn default() -> Self {
        Figure::from_parts(Dimensions::default(), JointLimits::default(), Sole::default())
    }
}

impl Figure {
    /// A figure of these dimensions with the default joint limits.
    pub fn new(dimensions: Dimensions) -> Result<Self, BodyError> {
        dimensions.validate()?;
        Ok(Figure::from_parts(dimensions, JointLimits::default(), Sole::default()))
    }

    fn from_parts(dimensions: Dimensions, limits: JointLimits, sole: Sole) -> Self {
        Figure {
            joint_offsets: joint_offsets(&dimensions),
            markers: markers(&dimensions, &sole),
            collision: collision_shapes(&dimensions, &sole),
            visual: visual_shapes(&dimensions),
            mass: mass_properties(&dimensions),
            dimensions,
            limits,
            sole,
        }
    }

    /// This figure with other joint limits (for example, learned from training data).
    pub fn with_limits(mut self, limits: JointLimits) -> Self {
        self.limits = limits;
        self
    }

    /// This figure on other soles (for example, learned from training data: [`Sole::learned`]).
    pub fn with_sole(self, sole: Sole) -> Self {
        Figure::from_parts(self.dimensions, self.limits, sole)
    }

    /// The soles of the feet.
    pub fn sole(&self) -> &Sole {
        &self.sole
    }

    /// The person's dimensions.
    pub fn dimensions(&self) -> &Dimensions {
        &self.dimensions
    }

    /// The joint limits.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// Standing height, m.
    pub fn height_m(&self) -> f64 {
        self.dimensions.height_m()
    }

    /// Total mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.dimensions.mass_kg
    }

    /// Position of each segment's joint in its parent's frame (zero for the root), m.
    pub fn joint_offset(&self, segment: Segment) -> Vector3<f64> {
        self.joint_offsets[segment.index()]
    }

    /// All markers: the 15 evaluation markers, then `ltoe, lheel, rtoe, rheel`.
    pub fn markers(&self) -> &[Marker] {
        &self.markers
    }

    /// The collision shapes.
    pub fn collision_shapes(&self) -> &[Attached<CollisionShape>] {
        &self.collision
    }

    /// The visual shapes.
    pub fn visual_shapes(&self) -> &[Attached<VisualShape>] {
        &self.visual
    }

    /// Mass properties of a segment.
    pub fn mass_properties(&self, segment: Segment) -> &MassProperties {
        &self.mass[segment.index()]
    }

    /// The zero pose standing on z = 0: all joint angles zero, facing +x.
    pub fn neutral_pose(&self) -> [f64; DOF_COUNT] {
        let mut q = [0.0; DOF_COUNT];
        q[2] = self.dimensions.standing_root_height_m();
        q
    }

    /// The stored form.
    pub fn to_file(&self) -> FigureFile {
        FigureFile { dimensions: self.dimensions.clone(), limits: self.limits.to_map(), sole: self.sole.clone() }
    }

    /// A figure from its stored form, validated.
    pub fn from_file(file: FigureFile) -> Result<Self, BodyError> {
        file.dimensions.validate().map_err(|e| prefix_field("dimensions", e))?;
        let limits = JointLimits::from_map(&file.limits)?;
        file.sole.validate(&file.dimensions)?;
        Ok(Figure::from_parts(file.dimensions, limits, file.sole))
    }

    /// Parses a figure from JSON text; errors name the field and the line.
    pub fn from_json(text: &str) -> Result<Self, BodyError> {
        let deserializer = &mut serde_json::Deserializer::from_str(text);
        let file: FigureFile = serde_path_to_error::deserialize(deserializer).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if path.is_empty() || path == "." {
                BodyError::field("figure", crate::quote::json_error(&inner))
            } else {
                BodyError::field(crate::quote::excerpt(&path), crate::quote::json_error(&inner))
            }
        })?;
        Figure::from_file(file)
    }

    /// The figure as pretty JSON.
    pub fn to_json(&self) -> String {
        // A map of strings to numbers and a struct of numbers always serialize.
        serde_json::to_string_pretty(&self.to_file()).unwrap_or_default()
    }

    /// Reads a figure file; the error names the file and the field.
    pub fn load(path: &Path) -> Result<Self, BodyError> {
        let text = crate::bounds::read_text(path)
            .map_err(|e| BodyError::File(FileError::new(path, e.to_string())))?;
        Figure::from_json(&text).map_err(|e| BodyError::File(FileError::new(path, e.to_string())))
    }
}

fn prefix_field(prefix: &str, error: BodyError) -> BodyError {
    match error {
        BodyError::Field { field, message } => BodyError::Field { field: format!("{prefix}.{field}"), message },
        other => other,
    }
}

fn joint_offsets(d: &Dimensions) -> [Vector3<f64>; SEGMENT_COUNT] {
    use Segment::*;
    Segment::ALL.map(|segment| match segment {
        Pelvis => Vector3::zeros(),
        Torso => Vector3::new(0.0, 0.0, d.pelvis_length_m),
        Head => Vector3::new(0.0, 0.0, d.torso_length_m),
        LClavicle | RClavicle => {
            let side = if segment == LClavicle { 1.0 } else { -1.0 };
            Vector3::new(0.0, side * d.sternoclavicular_half_width_m, d.torso_length_m - d.shoulder_drop_m)
        }
        LUpperArm => Vector3::new(0.0, d.clavicle_length_m, 0.0),
        RUpperArm => Vector3::new(0.0, -d.clavicle_length_m, 0.0),
        LForearm | RForearm => Vector3::new(0.0, 0.0, -d.upper_arm_length_m),
        LThigh => Vector3::new(0.0, d.hip_half_width_m, 0.0),
        RThigh => Vector3::new(0.0, -d.hip_half_width_m, 0.0),
        LShank | RShank => Vector3::new(0.0, 0.0, -d.thigh_length_m),
    })
}

/// Whether two segments are exempt from self-collision: segments joined by a joint, and
/// segments one segment apart (the upper arm and the torso across the clavicle, the head and
/// the clavicles on the torso), whose shapes meet at the joints by construction. The two thighs
/// are the exception: one segment (the pelvis) apart, they still collide, since legs crossing
/// through each other is a common invalid pose.
pub fn collision_exempt(a: Segment, b: Segment) -> bool {
    let thighs = matches!((a, b), (Segment::LThigh, Segment::RThigh) | (Segment::RThigh, Segment::LThigh));
    let distance = a.tree_distance(b);
    distance == 1 || (distance == 2 && !thighs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip_is_exact() {
        let figure = Figure::new(Dimensions::for_person(1.62, 58.0).unwrap()).unwrap();
        let back = Figure::from_json(&figure.to_json()).unwrap();
        assert_eq!(back, figure);
    }

    #[test]
    fn malformed_files_name_the_field() {
        let good: serde_json::Value = serde_json::from_str(&Figure::default().to_json()).unwrap();
        let mut wrong_type = good.clone();
        wrong_type["dimensions"]["thigh_length_m"] = serde_json::json!("long");
        let err = Figure::from_json(&wrong_type.to_string()).unwrap_err().to_string();
        assert!(err.contains("dimensions.thigh_length_m"), "{err}");

        let mut negative = good.clone();
        negative["dimensions"]["widths"]["neck_radius_m"] = serde_json::json!(-0.1);
        let err = Figure::from_json(&negative.to_string()).unwrap_err().to_string();
        assert!(err.contains("dimensions.widths.neck_radius_m"), "{err}");

        let mut missing = good.clone();
        missing["limits"].as_object_mut().unwrap().remove("lknee_y");
        let err = Figure::from_json(&missing.to_string()).unwrap_err().to_string();
        assert!(err.contains("limits.lknee_y"), "{err}");

        let mut unknown = good;
        unknown["dimensions"]["tail_length_m"] = serde_json::json!(1.0);
        let err = Figure::from_json(&unknown.to_string()).unwrap_err().to_string();
        assert!(err.contains("tail_length_m"), "{err}");

        assert!(Figure::from_json("{\"dimensions\": ").is_err());
    }

    #[test]
    fn collision_exemptions() {
        assert!(collision_exempt(Segment::LThigh, Segment::LShank));
        assert!(collision_exempt(Segment::Torso, Segment::LUpperArm));
        assert!(!collision_exempt(Segment::LThigh, Segment::RThigh));
        assert!(!collision_exempt(Segment::LForearm, Segment::Torso));
        assert!(!collision_exempt(Segment::LShank, Segment::RShank));
    }
}

#[cfg(test)]
mod mirror_tests {
    use super::*;
    use crate::markers::{EVAL_MARKER_NAMES, FOOT_MARKER_NAMES};
    use crate::skeleton::{mirrored_pose, sides_exchanged};
    use nalgebra::Vector3;

    /// Checks that every marker of `mirrored` (a pose made from the test pose `q`) is at the
    /// image by `reflect` of its partner's (the other side's) in `q`.
    fn assert_partners_reflected(mirrored: impl Fn(&[f64; DOF_COUNT]) -> [f64; DOF_COUNT], reflect: impl Fn(&[f64; DOF_COUNT], Vector3<f64>) -> Vector3<f64>) {
        let figure = Figure::default();
        let names: Vec<&str> = EVAL_MARKER_NAMES.iter().chain(FOOT_MARKER_NAMES.iter()).copied().collect();
        let partner = |name: &str| {
            let swapped = match name.as_bytes()[0] {
                b'l' => format!("r{}", &name[1..]),
                b'r' => format!("l{}", &name[1..]),
                _ => name.to_string(),
            };
            names.iter().position(|n| *n == swapped).unwrap_or_else(|| names.iter().position(|n| *n == name).unwrap())
        };
        let q: [f64; DOF_COUNT] = std::array::from_fn(|d| if d == 2 { 0.9 } else { 0.05 + 0.02 * (d as f64 * 1.7).sin() });
        let (original, mirrored) = (figure.marker_positions(&q), figure.marker_positions(&mirrored(&q)));
        for (i, name) in names.iter().enumerate() {
            let (p, m) = (original[i], mirrored[partner(name)]);
            let expected = reflect(&q, p);
            assert!((m - expected).norm() < 1e-9, "{name}: {p} reflected is {expected}, the partner is at {m}");
        }
    }

    #[test]
    fn a_mirrored_pose_puts_every_marker_at_its_partners_mirror_image() {
        assert_partners_reflected(mirrored_pose, |_, p| Vector3::new(p.x, -p.y, p.z));
    }

    #[test]
    fn exchanged_sides_put_every_marker_at_its_partners_image_through_the_heading_plane() {
        // The vertical plane through the root along its heading: normal (−sin ψ, cos ψ, 0).
        let reflect = |q: &[f64; DOF_COUNT], p: Vector3<f64>| {
            let (origin, normal) = (Vector3::new(q[0], q[1], q[2]), Vector3::new(-q[3].sin(), q[3].cos(), 0.0));
            p - 2.0 * (p - origin).dot(&normal) * normal
        };
        assert_partners_reflected(sides_exchanged, reflect);
    }

    #[test]
    fn a_turned_pose_is_the_pose_rotated_about_the_vertical_through_its_root() {
        let figure = Figure::default();
        let q: [f64; DOF_COUNT] = std::array::from_fn(|d| if d == 2 { 0.9 } else { 0.05 + 0.02 * (d as f64 * 1.7).sin() });
        let qdot: [f64; DOF_COUNT] = std::array::from_fn(|d| 0.3 - 0.04 * d as f64);
        let angle = 0.7;
        let (turned_q, turned_qdot) = crate::skeleton::turned(&q, &qdot, angle);
        let rotation = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), angle);
        let root = Vector3::new(q[0], q[1], q[2]);
        // Every marker and its velocity (by a finite step along the velocity) rotated alike.
        let h = 1e-6;
        let stepped = |q: &[f64; DOF_COUNT], qdot: &[f64; DOF_COUNT]| figure.marker_positions(&std::array::from_fn(|d| q[d] + h * qdot[d]));
        let (before, after) = (figure.marker_positions(&q), figure.marker_positions(&turned_q));
        let (before_stepped, after_stepped) = (stepped(&q, &qdot), stepped(&turned_q, &turned_qdot));
        for m in 0..before.len() {
            assert!((after[m] - (root + rotation * (before[m] - root))).norm() < 1e-9, "marker {m}");
            let (v, w) = ((before_stepped[m] - before[m]) / h, (after_stepped[m] - after[m]) / h);
            assert!((w - rotation * v).norm() < 1e-4, "marker {m}: {w} against {}", rotation * v);
        }
    }
}
