//! Markers: named points fixed in segment frames. The 15 evaluation markers at joint centres
//! (the metric of the paper's §4.1 and of HumanEva), then toe and heel markers on each foot for
//! the controller (§3.2.2).

use crate::dimensions::Dimensions;
use crate::skeleton::Segment;
use crate::sole::{Sole, SOLE_SAMPLES};
use nalgebra::Vector3;

/// Names of the 15 evaluation markers, in the order of [`Figure::markers`](crate::Figure::markers).
pub const EVAL_MARKER_NAMES: [&str; 15] =
    ["pelvis", "thorax", "head", "lsho", "lelb", "lwri", "rsho", "relb", "rwri", "lhip", "lkne", "lank", "rhip", "rkne", "rank"];

/// Names of the foot markers, which follow the evaluation markers.
pub const FOOT_MARKER_NAMES: [&str; 4] = ["ltoe", "lheel", "rtoe", "rheel"];

/// The limbs of a stick figure drawn through the markers, as pairs of marker names (the spine,
/// head, arms, legs and each foot's triangle of ankle, heel and toe).
pub const LIMBS: [(&str, &str); 20] = [
    ("pelvis", "thorax"),
    ("thorax", "head"),
    ("thorax", "lsho"),
    ("lsho", "lelb"),
    ("lelb", "lwri"),
    ("thorax", "rsho"),
    ("rsho", "relb"),
    ("relb", "rwri"),
    ("pelvis", "lhip"),
    ("lhip", "lkne"),
    ("lkne", "lank"),
    ("lank", "lheel"),
    ("lheel", "ltoe"),
    ("lank", "ltoe"),
    ("pelvis", "rhip"),
    ("rhip", "rkne"),
    ("rkne", "rank"),
    ("rank", "rheel"),
    ("rheel", "rtoe"),
    ("rank", "rtoe"),
];

/// Number of evaluation markers.
pub const EVAL_MARKER_COUNT: usize = EVAL_MARKER_NAMES.len();
/// Number of markers in all.
pub const MARKER_COUNT: usize = EVAL_MARKER_COUNT + FOOT_MARKER_NAMES.len();

/// Index of the left toe marker.
pub const LEFT_TOE: usize = EVAL_MARKER_COUNT;
/// Index of the right toe marker.
pub const RIGHT_TOE: usize = EVAL_MARKER_COUNT + 2;
/// Indices of the heel markers.
pub const HEELS: [usize; 2] = [EVAL_MARKER_COUNT + 1, EVAL_MARKER_COUNT + 3];
/// The sole markers of each foot (toe, heel), left foot first.
pub const SOLES: [[usize; 2]; 2] = [[LEFT_TOE, HEELS[0]], [RIGHT_TOE, HEELS[1]]];

/// A named point fixed in a segment.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// The marker's name.
    pub name: &'static str,
    /// The segment it moves with.
    pub segment: Segment,
    /// Its position in the segment frame, m.
    pub offset: Vector3<f64>,
}

/// Names of all the markers in order: the evaluation markers, then the foot markers.
pub fn marker_names() -> impl Iterator<Item = &'static str> {
    EVAL_MARKER_NAMES.iter().chain(FOOT_MARKER_NAMES.iter()).copied()
}

/// Index of a marker by name.
pub fn marker_index(name: &str) -> Option<usize> {
    marker_names().position(|n| n == name)
}

/// The markers of a figure with these dimensions: `pelvis` midway between the hip centres,
/// `thorax` on the spine level with the shoulders, `head` at the centre of the head ellipsoid,
/// the limb markers at joint centres, toes at the tip of the sole and heels at its back.
pub fn markers(d: &Dimensions, sole: &Sole) -> Vec<Marker> {
    use Segment::*;
    let z = |v: f64| Vector3::new(0.0, 0.0, v);
    let toe = sole.point(d, SOLE_SAMPLES - 1);
    let heel = sole.point(d, 0);
    let m = |name, segment, offset| Marker { name, segment, offset };
    vec![
        m("pelvis", Pelvis, Vector3::zeros()),
        m("thorax", Torso, z(d.torso_length_m - d.shoulder_drop_m)),
        m("head", Head, crate::shapes::head_center(d)),
        m("lsho", LUpperArm, Vector3::zeros()),
        m("lelb", LForearm, Vector3::zeros()),
        m("lwri", LForearm, z(-d.forearm_length_m)),
        m("rsho", RUpperArm, Vector3::zeros()),
        m("relb", RForearm, Vector3::zeros()),
        m("rwri", RForearm, z(-d.forearm_length_m)),
        m("lhip", LThigh, Vector3::zeros()),
        m("lkne", LShank, Vector3::zeros()),
        m("lank", LShank, z(-d.shank_length_m)),
        m("rhip", RThigh, Vector3::zeros()),
        m("rkne", RShank, Vector3::zeros()),
        m("rank", RShank, z(-d.shank_length_m)),
        m("ltoe", LShank, toe),
        m("lheel", LShank, heel),
        m("rtoe", RShank, toe),
        m("rheel", RShank, heel),
    ]
}
