//! Fitting the figure to motion capture: which source point corresponds to which point of the
//! figure (built-in CMU mappings, or a mapping file), the figure's dimensions from the source
//! skeleton, and inverse kinematics per frame.
//!
//! IK: damped least squares (Levenberg–Marquardt) on the figure's analytic point Jacobians,
//! minimizing the squared distances between the figure's points and the source positions plus a
//! small pull towards the previous frame (1e-4 per DOF, which keeps unobservable DOFs such as
//! the head's twist still), warm-started from the previous frame, with every joint DOF kept
//! within the figure's limits (projected steps). Euler angles stay continuous because every
//! frame starts from the last. A fit's result is an [`Imported`] motion with its [`FitError`];
//! [`floor_height_m`] finds the floor under fitted poses, [`floor_plane`] its tilt.

use crate::source::SourceMotion;
use crate::{MocapError, Motion};
use body::euler::unwrap_near;
use body::markers::LEFT_TOE;
use body::{Dimensions, Figure, Segment, DOF_COUNT, Q};
use nalgebra::{SMatrix, SVector, Vector3};
use std::collections::BTreeMap;
use std::path::Path;

/// A point of the figure that fitting matches to a source point, named as in mapping files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Target {
    /// Hip centre (`lhip`, `rhip`).
    Hip(Side),
    /// Knee centre (`lkne`, `rkne`).
    Knee(Side),
    /// Ankle centre (`lank`, `rank`).
    Ankle(Side),
    /// Tip of the toes (`ltoe`, `rtoe`).
    ToeTip(Side),
    /// Sternoclavicular joint (`lclav`, `rclav`).
    Clavicle(Side),
    /// Shoulder centre (`lsho`, `rsho`).
    Shoulder(Side),
    /// Elbow centre (`lelb`, `relb`).
    Elbow(Side),
    /// Wrist centre (`lwri`, `rwri`).
    Wrist(Side),
    /// Lumbar joint (`lumbar`).
    Lumbar,
    /// Base of the neck (`neck`).
    Neck,
    /// Top of the head (`head_top`).
    HeadTop,
}

/// Left or right.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Side {
    /// Left (+y).
    Left,
    /// Right.
    Right,
}

impl Target {
    /// Every target, in a fixed order.
    pub fn all() -> Vec<Target> {
        let mut all = Vec::new();
        for side in [Side::Left, Side::Right] {
            all.extend([
                Target::Hip(side),
                Target::Knee(side),
                Target::Ankle(side),
                Target::ToeTip(side),
                Target::Clavicle(side),
                Target::Shoulder(side),
                Target::Elbow(side),
                Target::Wrist(side),
            ]);
        }
        all.extend([Target::Lumbar, Target::Neck, Target::HeadTop]);
        all
    }

    /// The name used in mapping files.
    pub fn name(self) -> String {
        let sided = |side: Side, stem: &str| format!("{}{stem}", if side == Side::Left { 'l' } else { 'r' });
        match self {
            Target::Hip(s) => sided(s, "hip"),
            Target::Knee(s) => sided(s, "kne"),
            Target::Ankle(s) => sided(s, "ank"),
            Target::ToeTip(s) => sided(s, "toe"),
            Target::Clavicle(s) => sided(s, "clav"),
            Target::Shoulder(s) => sided(s, "sho"),
            Target::Elbow(s) => sided(s, "elb"),
            Target::Wrist(s) => sided(s, "wri"),
            Target::Lumbar => "lumbar".into(),
            Target::Neck => "neck".into(),
            Target::HeadTop => "head_top".into(),
        }
    }

    /// Whether fitting needs this target (the others refine it when present).
    fn required(self) -> bool {
        !matches!(self, Target::ToeTip(_) | Target::Clavicle(_) | Target::Lumbar)
    }

    /// Whether `source` has a point of one of this target's built-in names.
    pub(crate) fn found_in(self, source: &SourceMotion) -> bool {
        self.aliases().iter().any(|name| source.index(name).is_some())
    }

    /// Source names tried in order: the figure's own BVH, CMU ASF bones, CMU-derived BVH
    /// conversions (two naming schemes), common BVH names, DeepMimic's humanoid and Daz/Poser's
    /// skeleton (`lThigh`, `lShin`, `lShldr`, ..., as in cgspeed's Daz-friendly CMU release).
    fn aliases(self) -> Vec<String> {
        let sided = |side: Side, ours: &str, asf: &str, bvh: &[&str], deepmimic: &str, daz: &str| {
            let (l, word, lower) = if side == Side::Left { ("l", "Left", "left") } else { ("r", "Right", "right") };
            let mut names = vec![format!("{l}_{ours}"), format!("{l}{asf}")];
            names.extend(bvh.iter().map(|b| format!("{word}{b}")));
            names.push(format!("{lower}_{deepmimic}"));
            names.push(format!("{l}{daz}"));
            names
        };
        match self {
            Target::Hip(s) => sided(s, "thigh", "femur", &["UpLeg", "Hip", "UpperLeg", "Thigh"], "hip", "Thigh"),
            Target::Knee(s) => sided(s, "shank", "tibia", &["Leg", "Knee", "LowerLeg", "Shin"], "knee", "Shin"),
            Target::Ankle(s) => sided(s, "foot", "foot", &["Foot", "Ankle"], "ankle", "Foot"),
            Target::ToeTip(s) => sided(s, "foot_end", "toes_end", &["ToeBase_end", "Toe_end", "Toes_end"], "ankle_end", "Foot_end"),
            Target::Clavicle(s) => sided(s, "clavicle", "clavicle", &["Collar"], "clavicle", "Collar"),
            Target::Shoulder(s) => sided(s, "upper_arm", "humerus", &["Arm", "Shoulder", "UpperArm"], "shoulder", "Shldr"),
            Target::Elbow(s) => sided(s, "forearm", "radius", &["ForeArm", "Elbow", "LowerArm"], "elbow", "ForeArm"),
            // Skeletons retargeted from CMU's without its wrist bone (the SNU course set) start
            // `lhand` at the wrist; CMU's own `lwrist` comes first where both exist.
            Target::Wrist(s) => {
                let mut names = sided(s, "hand", "wrist", &["Hand", "Wrist"], "wrist", "Hand");
                names.push(if s == Side::Left { "lhand" } else { "rhand" }.into());
                names
            }
            // CMU's ASF `upperback` starts where `lowerback` ends; its BVH conversions call that
            // joint `Spine` or `Chest`; `Ab` is other BVH skeletons' lumbar joint.
            // The SNU course set's `thorax` starts 11 cm above its pelvis, at the lumbar joint.
            Target::Lumbar => ["torso", "upperback", "Spine", "Ab", "Chest", "chest", "thorax"].map(String::from).to_vec(),
            // Daz/Poser's `neck` is the base of the neck and its `head` the skull's joint above it;
            // the SNU course set has no neck joint and its `head` starts at the thorax's top.
            Target::Neck => vec!["lowerneck".into(), "Neck".into(), "neck".into(), "head".into()],
            Target::HeadTop => vec!["head_end".into(), "Head_end".into(), "neck_end".into()],
        }
    }

    /// The figure's point: its segment and its position in that segment's frame.
    pub fn figure_point(self, figure: &Figure) -> (Segment, Vector3<f64>) {
        let d = figure.dimensions();
        let z = |v: f64| Vector3::new(0.0, 0.0, v);
        let pick = |side: Side, left: Segment, right: Segment| if side == Side::Left { left } else { right };
        use Segment::*;
        match self {
            Target::Hip(s) => (pick(s, LThigh, RThigh), Vector3::zeros()),
            Target::Knee(s) => (pick(s, LShank, RShank), Vector3::zeros()),
            Target::Ankle(s) => (pick(s, LShank, RShank), z(-d.shank_length_m)),
            Target::ToeTip(s) => (pick(s, LShank, RShank), figure.markers()[LEFT_TOE].offset),
            Target::Clavicle(s) => (pick(s, LClavicle, RClavicle), Vector3::zeros()),
            Target::Shoulder(s) => (pick(s, LUpperArm, RUpperArm), Vector3::zeros()),
            Target::Elbow(s) => (pick(s, LForearm, RForearm), Vector3::zeros()),
            Target::Wrist(s) => (pick(s, LForearm, RForearm), z(-d.forearm_length_m)),
            Target::Lumbar => (Torso, Vector3::zeros()),
            Target::Neck => (Head, Vector3::zeros()),
            Target::HeadTop => (Head, z(d.head_length_m)),
        }
    }
}

/// Which source point each target reads.
#[derive(Clone, Debug)]
pub struct Mapping {
    /// (target, index into the source's points).
    pub pairs: Vec<(Target, usize)>,
}

impl Mapping {
    /// The built-in mapping for `source`, or the one of a mapping file (a JSON object from target
    /// names, e.g. `"lhip"`, to source joint names, e.g. `"LeftHip"`; end points as
    /// `"<joint>_end"`), which replaces the built-in names of the targets it lists.
    pub fn resolve(source: &SourceMotion, mapping_file: Option<&Path>) -> Result<Self, MocapError> {
        let overrides: BTreeMap<String, String> = match mapping_file {
            None => BTreeMap::new(),
            Some(path) => {
                let text = body::bounds::read_text(path).map_err(|e| MocapError::io(path, e))?;
                serde_json::from_str(&text).map_err(|e| MocapError::format(path, format!("a mapping is a JSON object of target names to joint names: {}", body::quote::json_error(&e))))?
            }
        };
        let known: Vec<String> = Target::all().iter().map(|t| t.name()).collect();
        if let Some(unknown) = overrides.keys().find(|k| !known.contains(k)) {
            return Err(MocapError::Invalid(format!("mapping: `{unknown}` is not a target (targets: {})", known.join(", "))));
        }
        let mut pairs = Vec::new();
        for target in Target::all() {
            let candidates = match overrides.get(&target.name()) {
                Some(name) => vec![name.clone()],
                None => target.aliases(),
            };
            match candidates.iter().find_map(|name| source.index(name)) {
                Some(index) => pairs.push((target, index)),
                None if target.required() => {
                    return Err(MocapError::NoSourceJoint { target: target.name(), tried: candidates.join(", ") })
                }
                None => {}
            }
        }
        Ok(Mapping { pairs })
    }

    fn point(&self, target: Target, positions: &[Vector3<f64>]) -> Option<Vector3<f64>> {
        self.pairs.iter().find(|(t, _)| *t == target).map(|(_, i)| positions[*i])
    }
}

/// Body mass assumed for a skeleton of known height: a body-mass index of 23 kg/m².
pub fn mass_for_height_kg(height_m: f64) -> f64 {
    23.0 * height_m * height_m
}

/// The figure's dimensions measured on the source skeleton's rest pose: limb lengths between
/// joint centres, hip and shoulder geometry, head height, ankle height and foot length from the
/// toe tip; the trunk is split at the lumbar joint when the source has one, else in de Leva's
/// proportion; widths are the default adult's scaled to the height and a mass of
/// [`mass_for_height_kg`]. A head top nearer the base of the neck than [`MIN_HEAD_SHARE`] of the
/// default adult's head, scaled to the legs and trunk, is a placeholder (the SNU course's
/// retargeted skeleton ends its head 5 cm above its neck): the head is then the default adult's
/// so scaled, and the source's own neck-to-top distance is returned beside the dimensions, for
/// the fit to place that point along the figure's head ([`Target::HeadTop`]), m.
pub fn dimensions_from_rest(source: &SourceMotion, mapping: &Mapping) -> Result<(Dimensions, Option<f64>), MocapError> {
    let rest = &source.rest;
    let need = |t: Target| mapping.point(t, rest).ok_or_else(|| MocapError::Invalid(format!("no source joint for `{}`", t.name())));
    let both = |f: &dyn Fn(Side) -> Result<f64, MocapError>| -> Result<f64, MocapError> { Ok(0.5 * (f(Side::Left)? + f(Side::Right)?)) };
    let distance = |a: Target, b: Target| -> Result<f64, MocapError> { Ok((need(a)? - need(b)?).norm()) };
    let hips = (need(Target::Hip(Side::Left))?, need(Target::Hip(Side::Right))?);
    let pelvis = 0.5 * (hips.0 + hips.1);
    let neck = need(Target::Neck)?;
    let trunk = (neck - pelvis).norm();
    let default = Dimensions::default();
    let (pelvis_length, torso_length) = match mapping.point(Target::Lumbar, rest) {
        Some(lumbar) if (lumbar - pelvis).norm() > 0.02 => ((lumbar - pelvis).norm(), (neck - lumbar).norm()),
        _ => {
            let share = default.pelvis_length_m / (default.pelvis_length_m + default.torso_length_m);
            (trunk * share, trunk * (1.0 - share))
        }
    };
    let thigh = both(&|s| distance(Target::Hip(s), Target::Knee(s)))?;
    let shank = both(&|s| distance(Target::Knee(s), Target::Ankle(s)))?;
    let upper_arm = both(&|s| distance(Target::Shoulder(s), Target::Elbow(s)))?;
    let forearm = both(&|s| distance(Target::Elbow(s), Target::Wrist(s)))?;
    let measured_head = distance(Target::Neck, Target::HeadTop)?;
    let below_head = (thigh + shank + pelvis_length + torso_length) / (default.thigh_length_m + default.shank_length_m + default.pelvis_length_m + default.torso_length_m);
    let adult_head = default.head_length_m * below_head;
    let placeholder_head = measured_head < MIN_HEAD_SHARE * adult_head;
    let head_length = if placeholder_head { adult_head } else { measured_head };
    // Shoulders: how far below the base of the neck, and how far out.
    let shoulder = |side: Side| -> Result<(f64, f64), MocapError> {
        let offset = need(Target::Shoulder(side))? - neck;
        Ok(((-offset.z).max(0.01), (offset.x.powi(2) + offset.y.powi(2)).sqrt()))
    };
    let (drop_l, out_l) = shoulder(Side::Left)?;
    let (drop_r, out_r) = shoulder(Side::Right)?;
    let (shoulder_drop, shoulder_out) = (0.5 * (drop_l + drop_r), 0.5 * (out_l + out_r));
    let sc_share = default.sternoclavicular_half_width_m / (default.sternoclavicular_half_width_m + default.clavicle_length_m);
    let sternoclavicular = match (mapping.point(Target::Clavicle(Side::Left), rest), mapping.point(Target::Clavicle(Side::Right), rest)) {
        (Some(l), Some(r)) => (0.5 * ((l - r).xy().norm())).clamp(0.0, 0.8 * shoulder_out),
        _ => shoulder_out * sc_share,
    };
    let ankle_to_toe = |side: Side| -> Option<(f64, f64)> {
        let toe = mapping.point(Target::ToeTip(side), rest)?;
        let ankle = mapping.point(Target::Ankle(side), rest)?;
        let d = toe - ankle;
        Some(((d.x.powi(2) + d.y.powi(2)).sqrt(), -d.z))
    };
    let standing = thigh + shank + pelvis_length + torso_length + head_length;
    let scale = standing / (default.height_m() - default.ankle_height_m);
    let (toe_reach, ankle_height) = match (ankle_to_toe(Side::Left), ankle_to_toe(Side::Right)) {
        (Some(l), Some(r)) => (0.5 * (l.0 + r.0), (0.5 * (l.1 + r.1)).max(0.03 * scale)),
        _ => (
            (default.foot_length_m - default.heel_length_m) * scale,
            default.ankle_height_m * scale,
        ),
    };
    let heel_share = default.heel_length_m / (default.foot_length_m - default.heel_length_m);
    let height = standing + ankle_height;
    let base = Dimensions::for_person(height, mass_for_height_kg(height))
        .map_err(|e| MocapError::Invalid(format!("the source skeleton is {height:.2} m tall: {e}")))?;
    let dimensions = Dimensions {
        hip_half_width_m: 0.5 * (hips.0 - hips.1).norm(),
        pelvis_length_m: pelvis_length,
        torso_length_m: torso_length,
        shoulder_drop_m: shoulder_drop.min(0.5 * torso_length),
        sternoclavicular_half_width_m: sternoclavicular.max(0.005),
        clavicle_length_m: (shoulder_out - sternoclavicular).max(0.02),
        head_length_m: head_length,
        upper_arm_length_m: upper_arm,
        forearm_length_m: forearm,
        thigh_length_m: thigh,
        shank_length_m: shank,
        ankle_height_m: ankle_height,
        heel_length_m: toe_reach * heel_share,
        foot_length_m: toe_reach * (1.0 + heel_share),
        ..base
    };
    let mut dimensions = dimensions;
    dimensions.widths.head_half_height_m = dimensions.widths.head_half_height_m.min(0.45 * head_length);
    dimensions.validate().map_err(|e| MocapError::Invalid(format!("dimensions measured on the source skeleton: {e}")))?;
    Ok((dimensions, placeholder_head.then_some(measured_head)))
}

/// The shortest head, from the base of the neck to its top, that a source skeleton is taken to
/// measure, as a share of the default adult's scaled to the skeleton's legs and trunk: the low
/// end of the range a fit to joint tracks keeps the head within (de Leva's proportions, wide).
pub const MIN_HEAD_SHARE: f64 = 0.6;

/// Settings of the inverse kinematics.
#[derive(Clone, Copy, Debug)]
pub struct IkSettings {
    /// Iterations for the first frame.
    pub first_iterations: usize,
    /// Iterations for every later frame (warm-started).
    pub iterations: usize,
    /// Pull towards the previous frame, per DOF.
    pub smoothness: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings { first_iterations: 200, iterations: 30, smoothness: 1e-4 }
    }
}

/// A set of figure points matched to observed positions.
pub struct IkProblem<'a> {
    figure: &'a Figure,
    points: Vec<(Segment, Vector3<f64>)>,
}

impl<'a> IkProblem<'a> {
    /// A problem over these figure points (segment, offset in its frame).
    pub fn new(figure: &'a Figure, points: Vec<(Segment, Vector3<f64>)>) -> Self {
        IkProblem { figure, points }
    }

    fn cost(&self, q: &Q, observed: &[Option<Vector3<f64>>], previous: &Q, smoothness: f64) -> f64 {
        let frames = self.figure.forward(q);
        let data: f64 = self
            .points
            .iter()
            .zip(observed)
            .filter_map(|((segment, offset), o)| o.map(|o| (frames.point(*segment, offset) - o).norm_squared()))
            .sum();
        data + smoothness * (0..DOF_COUNT).map(|d| (q[d] - previous[d]).powi(2)).sum::<f64>()
    }

    /// Solves for the pose nearest the observations, starting from `q` (updated in place) and
    /// pulled towards `previous`.
    pub fn solve(&self, observed: &[Option<Vector3<f64>>], q: &mut Q, previous: &Q, iterations: usize, smoothness: f64) {
        let mut lambda = 1e-3;
        let mut cost = self.cost(q, observed, previous, smoothness);
        for _ in 0..iterations {
            let frames = self.figure.forward(q);
            let mut normal = SMatrix::<f64, DOF_COUNT, DOF_COUNT>::zeros();
            let mut gradient = SVector::<f64, DOF_COUNT>::zeros();
            for ((segment, offset), o) in self.points.iter().zip(observed) {
                let Some(o) = o else { continue };
                let p = frames.point(*segment, offset);
                let jacobian = frames.point_jacobian(*segment, &p);
                normal += jacobian.transpose() * jacobian;
                gradient += jacobian.transpose() * (p - o);
            }
            for d in 0..DOF_COUNT {
                normal[(d, d)] += smoothness;
                gradient[d] += smoothness * (q[d] - previous[d]);
            }
            let mut improved = false;
            for _ in 0..8 {
                let Some(candidate) = self.bounded_step(q, &normal, &gradient, lambda) else {
                    lambda *= 10.0;
                    continue;
                };
                let candidate_cost = self.cost(&candidate, observed, previous, smoothness);
                if candidate_cost < cost {
                    let moved = (0..DOF_COUNT).map(|d| (candidate[d] - q[d]).abs()).fold(0.0, f64::max);
                    *q = candidate;
                    cost = candidate_cost;
                    lambda = (lambda / 3.0).max(1e-9);
                    improved = moved > 1e-10;
                    break;
                }
                lambda *= 4.0;
            }
            if !improved {
                break;
            }
        }
    }

    /// A damped Gauss–Newton step from `q` that respects the joint limits: DOFs the step would
    /// push through a limit are held at it and the step is solved again for the others (an
    /// active set), so a DOF resting on its limit does not stall the rest.
    fn bounded_step(&self, q: &Q, normal: &SMatrix<f64, DOF_COUNT, DOF_COUNT>, gradient: &SVector<f64, DOF_COUNT>, lambda: f64) -> Option<Q> {
        let limits = self.figure.limits();
        let mut held = [false; DOF_COUNT];
        let mut last = *q;
        for _ in 0..4 {
            let mut damped = *normal;
            let mut rhs = -gradient;
            for d in 0..DOF_COUNT {
                damped[(d, d)] += lambda * (normal[(d, d)] + 1e-6);
                if held[d] {
                    damped.row_mut(d).fill(0.0);
                    damped.column_mut(d).fill(0.0);
                    damped[(d, d)] = 1.0;
                    rhs[d] = 0.0;
                }
            }
            let step = damped.cholesky()?.solve(&rhs);
            let mut candidate = *q;
            let mut newly_held = false;
            for d in 0..DOF_COUNT {
                let value = q[d] + step[d];
                if value < limits.lower[d] || value > limits.upper[d] {
                    candidate[d] = value.clamp(limits.lower[d], limits.upper[d]);
                    if !held[d] {
                        held[d] = true;
                        newly_held = true;
                    }
                } else {
                    candidate[d] = value;
                }
            }
            last = candidate;
            if !newly_held {
                break;
            }
        }
        Some(last)
    }

    /// Distances between the figure's points at `q` and the observed positions, m.
    pub fn residuals(&self, q: &Q, observed: &[Option<Vector3<f64>>]) -> Vec<f64> {
        let frames = self.figure.forward(q);
        self.points
            .iter()
            .zip(observed)
            .filter_map(|((segment, offset), o)| o.map(|o| (frames.point(*segment, offset) - o).norm()))
            .collect()
    }
}

/// A first guess for a frame: the zero pose at the observed pelvis, facing where the hips say.
pub fn initial_pose(figure: &Figure, pelvis: Vector3<f64>, left_hip: Vector3<f64>, right_hip: Vector3<f64>) -> Q {
    let mut q = figure.neutral_pose();
    q[0] = pelvis.x;
    q[1] = pelvis.y;
    q[2] = pelvis.z;
    let across = left_hip - right_hip;
    q[3] = (-across.x).atan2(across.y);
    q
}

/// Fits poses to every frame of observations: the first from `start`, each later one from the
/// last; `progress(frame)` after each.
pub fn fit_poses(
    problem: &IkProblem,
    observations: &[Vec<Option<Vector3<f64>>>],
    start: Q,
    settings: IkSettings,
    mut progress: impl FnMut(usize),
) -> Vec<Q> {
    let mut poses: Vec<Q> = Vec::with_capacity(observations.len());
    let mut q = start;
    for (f, observed) in observations.iter().enumerate() {
        let previous = q;
        let iterations = if f == 0 { settings.first_iterations } else { settings.iterations };
        problem.solve(observed, &mut q, &previous, iterations, if f == 0 { 0.0 } else { settings.smoothness });
        if let Some(last) = poses.last() {
            for d in 3..DOF_COUNT {
                q[d] = unwrap_near(q[d], last[d]);
            }
        }
        poses.push(q);
        progress(f + 1);
    }
    poses
}

/// Distances between the fitted figure's points and the source points they were fitted to.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FitError {
    /// Mean, mm.
    pub mean: f64,
    /// 95th percentile, mm.
    pub p95: f64,
    /// Largest, mm.
    pub max: f64,
}

impl FitError {
    /// Statistics of distances in metres, reported in millimetres.
    pub fn from_distances_m(distances: &mut [f64]) -> Self {
        if distances.is_empty() {
            return FitError { mean: 0.0, p95: 0.0, max: 0.0 };
        }
        distances.sort_by(|a, b| a.total_cmp(b));
        let n = distances.len();
        let mean = distances.iter().sum::<f64>() / n as f64;
        let p95 = distances[((0.95 * (n - 1) as f64).round() as usize).min(n - 1)];
        FitError { mean: mean * 1000.0, p95: p95 * 1000.0, max: distances[n - 1] * 1000.0 }
    }
}

/// A fitted motion and how it was made.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The fitted motion.
    pub motion: Motion,
    /// Fit error over all frames and fitted points.
    pub fit_error: FitError,
    /// Height of the source skeleton, m.
    pub source_height_m: f64,
    /// Metres per unit of the source file.
    pub metres_per_unit: f64,
    /// Notes for the user.
    pub warnings: Vec<String>,
}

/// Share of frames whose lowest sole point is taken as the floor height.
const FLOOR_QUANTILE: f64 = 0.1;

/// The floor under poses of `figure`, m: the 10th percentile over frames of the lowest toe or
/// heel marker (the soles), robust to jumps and to frames with a raised foot.
pub fn floor_height_m(figure: &Figure, poses: &[Q]) -> f64 {
    floor_quantile_m(&lowest_sole_points(figure, poses))
}

/// Each pose's lowest toe or heel marker, world m.
fn lowest_sole_points(figure: &Figure, poses: &[Q]) -> Vec<Vector3<f64>> {
    poses
        .iter()
        .map(|q| {
            let markers = figure.marker_positions(q);
            body::markers::SOLES.as_flattened().iter().map(|&m| markers[m]).fold(Vector3::repeat(f64::INFINITY), |low, p| if p.z < low.z { p } else { low })
        })
        .collect()
}

/// The [`FLOOR_QUANTILE`] of the heights of `lowest` (each frame's lowest sole point), m; 0 for
/// none.
fn floor_quantile_m(lowest: &[Vector3<f64>]) -> f64 {
    let mut heights: Vec<f64> = lowest.iter().map(|p| p.z).collect();
    if heights.is_empty() {
        return 0.0;
    }
    heights.sort_by(|a, b| a.total_cmp(b));
    heights[((heights.len() - 1) as f64 * FLOOR_QUANTILE).round() as usize]
}

/// The floor under a motion as a plane, `z = slope · (x, y) + height_m`: world metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorPlane {
    /// Rise of the floor per metre along x and along y.
    pub slope: [f64; 2],
    /// Height at x = y = 0, m.
    pub height_m: f64,
}

impl FloorPlane {
    /// The floor's height under `(x, y)`, m.
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        self.slope[0] * x + self.slope[1] * y + self.height_m
    }

    /// The floor's tilt from the horizontal, rad.
    pub fn tilt_rad(&self) -> f64 {
        self.slope[0].hypot(self.slope[1]).atan()
    }
}

/// Rounds of [`floor_plane`]'s search for the points on the floor.
const FLOOR_PLANE_ROUNDS: usize = 6;

/// A lowest sole point at most this far above the floor fitted so far is on the floor, m.
const FLOOR_BAND_M: f64 = 0.01;

/// While the lower envelope is searched, the weight of the last round's slope against the points'
/// spread along a direction, m².
const FLOOR_SEARCH_WEIGHT_M2: f64 = 0.01;

/// The floor is tilted only along a direction over which the points on the floor spread this far
/// (their standard deviation, m: about 1.7 m of travel); across a walk, where they are the two
/// feet's, it stays level.
const MIN_FLOOR_SPREAD_M: f64 = 0.5;

/// Share of the frames whose lowest sole point must be on the floor for a tilt to be fitted (a
/// walk has a foot down in every frame, the shared data's jogs in a fifth to a quarter of theirs
/// within 1 cm of the floor; CMU 03_01, a walk over obstacles, in a tenth).
const MIN_FLOOR_SHARE: f64 = 0.15;

/// The points on the floor must lie this near the plane fitted to them (root mean square, m) for
/// its tilt to be kept: a capture on several levels has no one floor.
const MAX_FLOOR_RESIDUAL_M: f64 = 0.01;

/// A fitted tilt steeper than this (about 2.9°) is a slope or steps, not a capture's tilted floor:
/// the floor is then level at [`floor_height_m`].
const MAX_FLOOR_SLOPE: f64 = 0.05;

/// The tilt of the floor under poses of `figure`, as a plane through each frame's lowest toe or
/// heel marker where it lies on the floor (the lower envelope: starting level at
/// [`floor_height_m`], the points at most 1 cm above the floor so far, by least squares, six
/// times over; its height is theirs on average, a few millimetres above [`floor_height_m`]'s). A capture's
/// floor can be tilted against its vertical axis: CMU subject 2's walks and jog rise 15-20 mm
/// per metre walked (their stance feet 5 cm higher at the end of a 3.4 m walk than at its start).
/// The plane is level along a direction the points on the floor spread less than 0.5 m in
/// (standard deviation), and wholly level where fewer than 15 % of the frames have a foot on it,
/// where those points lie more than 1 cm (root mean square) from it, or where it is steeper than
/// 2.9° (a real slope or steps).
pub fn floor_plane(figure: &Figure, poses: &[Q]) -> FloorPlane {
    let lowest = lowest_sole_points(figure, poses);
    let level = FloorPlane { slope: [0.0; 2], height_m: floor_quantile_m(&lowest) };
    // The lower envelope is found with a slightly regularized fit (a direction the points on the
    // floor so far barely spread in keeps its last slope), the plane is then fitted to its points
    // along the directions they spread enough in.
    let mut plane = level;
    let (mut residual_m, mut share) = (0.0, 0.0);
    for round in 0..=FLOOR_PLANE_ROUNDS {
        let on_floor: Vec<&Vector3<f64>> = lowest.iter().filter(|p| p.z - plane.height_at(p.x, p.y) <= FLOOR_BAND_M).collect();
        if on_floor.len() < 3 {
            return level;
        }
        let n = on_floor.len() as f64;
        let mean = on_floor.iter().fold(Vector3::zeros(), |sum, p| sum + **p) / n;
        let (mut spread, mut rise) = (nalgebra::Matrix2::zeros(), nalgebra::Vector2::zeros());
        for p in &on_floor {
            let d = nalgebra::Vector2::new(p.x - mean.x, p.y - mean.y);
            spread += d * d.transpose();
            rise += d * (p.z - mean.z);
        }
        let axes = (spread / n).symmetric_eigen();
        let last = nalgebra::Vector2::new(plane.slope[0], plane.slope[1]);
        let mut slope = nalgebra::Vector2::zeros();
        for (variance, axis) in axes.eigenvalues.iter().zip(axes.eigenvectors.column_iter()) {
            slope += axis * if round < FLOOR_PLANE_ROUNDS {
                (axis.dot(&rise) + n * FLOOR_SEARCH_WEIGHT_M2 * axis.dot(&last)) / (n * (variance + FLOOR_SEARCH_WEIGHT_M2))
            } else if *variance >= MIN_FLOOR_SPREAD_M * MIN_FLOOR_SPREAD_M {
                axis.dot(&rise) / (n * variance)
            } else {
                0.0
            };
        }
        plane = FloorPlane { slope: [slope.x, slope.y], height_m: mean.z - slope.x * mean.x - slope.y * mean.y };
        share = n / lowest.len() as f64;
        residual_m = (on_floor.iter().map(|p| (p.z - plane.height_at(p.x, p.y)).powi(2)).sum::<f64>() / n).sqrt();
    }
    if share < MIN_FLOOR_SHARE || residual_m > MAX_FLOOR_RESIDUAL_M || plane.slope[0].hypot(plane.slope[1]) > MAX_FLOOR_SLOPE {
        return level;
    }
    plane
}


