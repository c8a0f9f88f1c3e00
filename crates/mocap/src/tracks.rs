//! Joint tracks in CSV: reading, writing, and fitting both the figure's dimensions and its poses
//! to them.
//!
//! Format: lines starting with `#` are comments; the header is `frame,time_s,` then
//! `<marker>_x,<marker>_y,<marker>_z` for any subset of the figure's markers (the 15 evaluation
//! markers `pelvis, thorax, …, rank`, and `ltoe, lheel, rtoe, rheel`) in any order; metres, world
//! z up; an empty or `nan` cell means the marker was not observed in that frame.

use body::bounds;
use body::quote::excerpt;
use crate::fit::{fit_poses, floor_height_m, initial_pose, FitError, IkProblem, IkSettings, Imported};
use crate::source::{nice_rate, LengthUnit, UpAxis};
use crate::{MocapError, Motion};
use body::markers::{marker_index, marker_names, EVAL_MARKER_COUNT, EVAL_MARKER_NAMES, FOOT_MARKER_NAMES, MARKER_COUNT};
use body::{Dimensions, Figure, Q};
use nalgebra::Vector3;
use std::fmt::Write;
use std::path::Path;

/// Marker tracks read from CSV.
#[derive(Clone, Debug)]
pub struct Tracks {
    /// Index into the figure's markers of each tracked marker.
    pub markers: Vec<usize>,
    /// Time of every frame, s.
    pub times_s: Vec<f64>,
    /// Position of every tracked marker in every frame (None: not observed), m, z up.
    pub frames: Vec<Vec<Option<Vector3<f64>>>>,
}

impl Tracks {
    /// Frames per second, from the median time between frames (a whole rate when within 0.01).
    pub fn fps(&self) -> f64 {
        let mut steps: Vec<f64> = self.times_s.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).collect();
        if steps.is_empty() {
            return 30.0;
        }
        steps.sort_by(|a, b| a.total_cmp(b));
        nice_rate(1.0 / steps[steps.len() / 2])
    }

    /// Every marker of the figure (the 15 evaluation markers, then the toe and heel markers) in
    /// every pose, at `times_s`.
    pub fn of_poses(figure: &Figure, poses: &[Q], times_s: &[f64]) -> Tracks {
        Tracks {
            markers: (0..MARKER_COUNT).collect(),
            times_s: times_s.to_vec(),
            frames: poses.iter().map(|q| figure.marker_positions(q).into_iter().map(Some).collect()).collect(),
        }
    }

    /// Every marker of the figure in every frame of a motion (see [`Tracks::of_poses`]).
    pub fn of_motion(motion: &Motion) -> Tracks {
        Tracks::of_poses(motion.figure(), motion.frames(), &motion.times_s())
    }

    /// The name of every tracked marker, in column order.
    pub fn names(&self) -> Vec<&'static str> {
        self.markers.iter().map(|&m| marker_names().nth(m).unwrap_or_default()).collect()
    }

    fn column(&self, name: &str) -> Option<usize> {
        let marker = marker_index(name)?;
        self.markers.iter().position(|&m| m == marker)
    }

    /// Median distance between two tracked markers over the frames where both are seen, m.
    fn median_distance(&self, a: &str, b: &str) -> Option<f64> {
        let (ia, ib) = (self.column(a)?, self.column(b)?);
        let mut distances: Vec<f64> = self.frames.iter().filter_map(|f| Some((f[ia]? - f[ib]?).norm())).collect();
        if distances.is_empty() {
            return None;
        }
        distances.sort_by(|x, y| x.total_cmp(y));
        Some(distances[distances.len() / 2])
    }
}

/// Reads a joint-track CSV file (`up` and `unit` convert other conventions; default z up, m).
pub fn read_tracks(path: &Path, up: UpAxis, unit: Option<LengthUnit>) -> Result<Tracks, MocapError> {
    let text = body::bounds::read_text(path).map_err(|e| MocapError::io(path, e))?;
    let scale = unit.map_or(1.0, LengthUnit::metres);
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (header_line, header) = lines.next().ok_or_else(|| MocapError::format(path, "no header line"))?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    if columns.len() < 2 || columns[0] != "frame" || columns[1] != "time_s" {
        return Err(MocapError::format(path, format!("line {}: the header must start with `frame,time_s`", header_line + 1)));
    }
    let mut markers: Vec<usize> = Vec::new();
    let mut slots: Vec<(usize, usize)> = Vec::new();
    for name in columns.iter().skip(2) {
        let (marker, axis) = name
            .rsplit_once('_')
            .and_then(|(m, a)| Some((marker_index(m)?, ["x", "y", "z"].iter().position(|x| *x == a)?)))
            .ok_or_else(|| MocapError::format(path, format!("line {}: column `{}` is not `<marker>_x|y|z` of a figure marker", header_line + 1, excerpt(name))))?;
        let slot = match markers.iter().position(|&m| m == marker) {
            Some(s) => s,
            None => {
                markers.push(marker);
                markers.len() - 1
            }
        };
        slots.push((slot, axis));
    }
    if markers.is_empty() {
        return Err(MocapError::format(path, "no marker columns (expected e.g. `pelvis_x,pelvis_y,pelvis_z`)"));
    }
    let (mut times_s, mut frames) = (Vec::new(), Vec::new());
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != columns.len() {
            return Err(MocapError::format(path, format!("line {}: {} cells, the header has {}", n + 1, cells.len(), columns.len())));
        }
        let time = cells[1].parse::<f64>().ok().filter(|t| t.is_finite()).ok_or_else(|| MocapError::format(path, format!("line {}: time_s `{}` is not a number", n + 1, excerpt(cells[1]))))?;
        if let Some(&previous) = times_s.last() {
            if time <= previous {
                return Err(MocapError::format(path, format!("line {}: time_s {time} is not after the previous frame's {previous}", n + 1)));
            }
        }
        if frames.len() >= bounds::MAX_FRAMES {
            return Err(MocapError::format(path, format!("line {}: more than {} frames", n + 1, bounds::MAX_FRAMES)));
        }
        let mut values = vec![[f64::NAN; 3]; markers.len()];
        for (cell, &(slot, axis)) in cells[2..].iter().zip(&slots) {
            values[slot][axis] = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                f64::NAN
            } else {
                cell.parse::<f64>().ok().filter(|v| v.abs() <= bounds::MAX_COORDINATE).ok_or_else(|| {
                    MocapError::format(path, format!("line {}: `{}` is not a number of magnitude at most {}", n + 1, excerpt(cell), bounds::MAX_COORDINATE))
                })?
            };
        }
        frames.push(
            values
                .iter()
                .map(|v| v.iter().all(|x| x.is_finite()).then(|| up.to_z_up(Vector3::new(v[0], v[1], v[2])) * scale))
                .collect(),
        );
        times_s.push(time);
    }
    if frames.is_empty() {
        return Err(MocapError::format(path, "no frame rows"));
    }
    if let Some(slot) = (0..markers.len()).find(|&m| frames.iter().all(|f: &Vec<Option<Vector3<f64>>>| f[m].is_none())) {
        return Err(MocapError::format(path, format!("marker `{}` is never observed: all of its cells are empty, nan or incomplete", EVAL_MARKER_NAMES.iter().chain(&body::markers::FOOT_MARKER_NAMES).nth(markers[slot]).copied().unwrap_or("?"))));
    }
    Ok(Tracks { markers, times_s, frames })
}

/// The 15 evaluation markers of every frame of a motion as CSV text.
pub fn write_tracks(motion: &Motion) -> String {
    write_tracks_at(motion.figure(), motion.frames(), &motion.times_s())
}

/// The 15 evaluation markers of poses at given times as CSV text.
pub fn write_tracks_at(figure: &Figure, poses: &[Q], times_s: &[f64]) -> String {
    let mut text = String::from("frame,time_s");
    for name in EVAL_MARKER_NAMES {
        let _ = write!(text, ",{name}_x,{name}_y,{name}_z");
    }
    text.push('\n');
    for (f, (q, t)) in poses.iter().zip(times_s).enumerate() {
        let _ = write!(text, "{f},{t:.6}");
        for p in figure.marker_positions(q).iter().take(EVAL_MARKER_COUNT) {
            let _ = write!(text, ",{:.6},{:.6},{:.6}", p.x, p.y, p.z);
        }
        text.push('\n');
    }
    text
}

/// The dimensions that fitting to tracks adjusts, as (getter, setter, anthropometric range)
/// over [`Dimensions`]. The range is the shares of the default adult's value, scaled to the
/// measured height, that the fit keeps the dimension within: about three standard deviations of
/// the segment-length proportions in de Leva's tables (1996) for the limbs, wider for the hip,
/// head and feet, which vary more, and none to speak of for this figure's own segmentation of the trunk
/// (where its lumbar and neck joints sit), which CMU's skeletons already put far from the default
/// (pelvis 1.5 times, shoulder drop a fifth). Without ranges, a fit to joint tracks of another
/// layout (HumanEva-style 15 joints) came out with a 4.9 cm hip half-width and a 39 cm head.
type Parameter = (fn(&Dimensions) -> f64, fn(&mut Dimensions, f64), (f64, f64));

/// Range of a limb length (see [`Parameter`]).
const LIMB: (f64, f64) = (0.7, 1.4);
/// Range of the hip width and head (see [`Parameter`]).
const VARIED: (f64, f64) = (crate::fit::MIN_HEAD_SHARE, 1.6);
/// Range of the feet's dimensions (see [`Parameter`]): where a skeleton puts its ankle joint
/// varies widely (CMU's sits at 0.45 of the default adult's height above the sole).
const FEET: (f64, f64) = (0.3, 2.0);
/// Range of the trunk's segmentation (see [`Parameter`]).
const TRUNK: (f64, f64) = (0.05, 20.0);

const PARAMETERS: [Parameter; 14] = [
    (|d| d.hip_half_width_m, |d, v| d.hip_half_width_m = v, VARIED),
    (|d| d.thigh_length_m, |d, v| d.thigh_length_m = v, LIMB),
    (|d| d.shank_length_m, |d, v| d.shank_length_m = v, LIMB),
    (|d| d.upper_arm_length_m, |d, v| d.upper_arm_length_m = v, LIMB),
    (|d| d.forearm_length_m, |d, v| d.forearm_length_m = v, LIMB),
    (|d| d.pelvis_length_m, |d, v| d.pelvis_length_m = v, TRUNK),
    (|d| d.torso_length_m, |d, v| d.torso_length_m = v, TRUNK),
    (|d| d.shoulder_drop_m, |d, v| d.shoulder_drop_m = v, TRUNK),
    (|d| d.clavicle_length_m, |d, v| d.clavicle_length_m = v, TRUNK),
    (|d| d.sternoclavicular_half_width_m, |d, v| d.sternoclavicular_half_width_m = v, TRUNK),
    (|d| d.head_length_m, |d, v| d.head_length_m = v, VARIED),
    (|d| d.foot_length_m, |d, v| d.foot_length_m = v, FEET),
    (|d| d.heel_length_m, |d, v| d.heel_length_m = v, FEET),
    (|d| d.ankle_height_m, |d, v| d.ankle_height_m = v, FEET),
];

/// The range each of [`PARAMETERS`] may take for a person whose default-adult proportions are
/// `reference`, m.
fn anthropometric_bounds(reference: &Dimensions) -> [(f64, f64); PARAMETERS.len()] {
    PARAMETERS.map(|(get, _, (low, high))| (low * get(reference), high * get(reference)))
}

/// Every one of [`PARAMETERS`] of `dimensions` clamped into `bounds`.
fn clamp_to(dimensions: &mut Dimensions, bounds: &[(f64, f64); PARAMETERS.len()]) {
    for ((get, set, _), (low, high)) in PARAMETERS.iter().zip(bounds) {
        let value = get(dimensions);
        set(dimensions, value.clamp(*low, *high));
    }
}

/// First estimate of the dimensions from median marker distances: the default adult scaled to
/// the legs (returned second, as the reference of the anthropometric bounds), then every length
/// the tracks measure directly, within those bounds.
fn initial_dimensions(tracks: &Tracks) -> Result<(Dimensions, Dimensions), MocapError> {
    let default = Dimensions::default();
    let both = |a: [&str; 2], b: [&str; 2]| -> Option<f64> {
        let values: Vec<f64> = (0..2).filter_map(|s| tracks.median_distance(a[s], b[s])).collect();
        (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
    };
    let thigh = both(["lhip", "rhip"], ["lkne", "rkne"]);
    let shank = both(["lkne", "rkne"], ["lank", "rank"]);
    let leg_scale = match (thigh, shank) {
        (Some(t), Some(s)) => (t + s) / (default.thigh_length_m + default.shank_length_m),
        _ => 1.0,
    };
    let height = default.height_m() * leg_scale;
    let reference = Dimensions::for_person(height, crate::fit::mass_for_height_kg(height))
        .map_err(|e| MocapError::Invalid(format!("the tracks measure a figure {height:.2} m tall: {e}")))?;
    let mut d = reference.clone();
    if let Some(v) = thigh {
        d.thigh_length_m = v;
    }
    if let Some(v) = shank {
        d.shank_length_m = v;
    }
    if let Some(v) = both(["lsho", "rsho"], ["lelb", "relb"]) {
        d.upper_arm_length_m = v;
    }
    if let Some(v) = both(["lelb", "relb"], ["lwri", "rwri"]) {
        d.forearm_length_m = v;
    }
    if let Some(v) = tracks.median_distance("lhip", "rhip") {
        d.hip_half_width_m = 0.5 * v;
    }
    if let Some(v) = tracks.median_distance("lsho", "rsho") {
        let share = d.clavicle_length_m / (d.clavicle_length_m + d.sternoclavicular_half_width_m);
        d.clavicle_length_m = 0.5 * v * share;
        d.sternoclavicular_half_width_m = 0.5 * v * (1.0 - share);
    }
    if let Some(v) = tracks.median_distance("pelvis", "thorax") {
        let current = d.pelvis_length_m + d.torso_length_m - d.shoulder_drop_m;
        d.pelvis_length_m *= v / current;
        d.torso_length_m *= v / current;
        d.shoulder_drop_m *= v / current;
    }
    if let Some(v) = tracks.median_distance("thorax", "head") {
        let current = d.shoulder_drop_m + d.head_length_m - d.widths.head_half_height_m;
        d.head_length_m = (d.head_length_m + v - current).max(2.0 * d.widths.head_half_height_m + 0.01);
    }
    clamp_to(&mut d, &anthropometric_bounds(&reference));
    Ok((d, reference))
}

/// Frames used to refine the dimensions: at most this many, spread over the motion.
const REFINE_FRAMES: usize = 40;
/// Iterations of the joint adjustment of poses and dimensions.
const ADJUST_ITERATIONS: usize = 100;

/// Fits the dimensions and the poses to marker tracks: an estimate from marker distances, the
/// poses of a spread of frames by IK, then a joint Levenberg–Marquardt adjustment of those poses
/// and the dimensions together (the dimensions eliminated through the Schur complement, as in
/// bundle adjustment), then the poses of every frame with the adjusted figure.
pub fn fit_tracks(tracks: &Tracks, progress: &mut dyn FnMut(usize, usize)) -> Result<Imported, MocapError> {
    let (initial, reference) = initial_dimensions(tracks)?;
    let sample: Vec<usize> = {
        let n = tracks.frames.len();
        let count = n.min(REFINE_FRAMES);
        (0..count).map(|k| k * n / count).collect()
    };
    let observed_sample: Vec<Vec<Option<Vector3<f64>>>> = sample.iter().map(|&f| tracks.frames[f].clone()).collect();
    let start_for = |figure: &Figure, observed: &[Option<Vector3<f64>>]| -> Q {
        let at = |name: &str| tracks.column(name).and_then(|c| observed[c]);
        match (at("pelvis"), at("lhip"), at("rhip")) {
            (Some(p), Some(l), Some(r)) => initial_pose(figure, p, l, r),
            (_, Some(l), Some(r)) => initial_pose(figure, 0.5 * (l + r), l, r),
            _ => figure.neutral_pose(),
        }
    };
    let points = |figure: &Figure| -> Vec<_> { tracks.markers.iter().map(|&m| (figure.markers()[m].segment, figure.markers()[m].offset)).collect() };
    let figure = Figure::new(initial.clone())?;
    let problem = IkProblem::new(&figure, points(&figure));
    let poses: Vec<Q> = observed_sample
        .iter()
        .map(|observed| {
            let mut q = start_for(&figure, observed);
            let previous = q;
            problem.solve(observed, &mut q, &previous, 200, 0.0);
            q
        })
        .collect();
    let dimensions = adjust(initial, poses, &observed_sample, tracks, &anthropometric_bounds(&reference))?;
    let figure = Figure::new(dimensions)?;
    let problem = IkProblem::new(&figure, points(&figure));
    let total = tracks.frames.len();
    let start = start_for(&figure, &tracks.frames[0]);
    let poses = fit_poses(&problem, &tracks.frames, start, IkSettings::default(), |f| progress(f, total));
    let mut distances: Vec<f64> = poses.iter().zip(&tracks.frames).flat_map(|(q, o)| problem.residuals(q, o)).collect();
    let fit_error = FitError::from_distances_m(&mut distances);
    let tracks_soles = FOOT_MARKER_NAMES.iter().any(|name| tracks.column(name).is_some());
    let figure = if tracks_soles { figure } else { soles_on_the_floor(figure, &poses, &reference)? };
    let height = figure.height_m();
    Ok(Imported {
        motion: Motion::new(figure, tracks.fps(), poses)?,
        fit_error,
        source_height_m: height,
        metres_per_unit: 1.0,
        warnings: Vec::new(),
    })
}

/// Rounds of [`soles_on_the_floor`] (each moves the soles by nearly the floor's whole offset).
const FLOOR_ROUNDS: usize = 3;

/// The figure with its ankle height above the soles chosen so that the floor of its poses
/// ([`floor_height_m`]) is at z = 0, the ground of the tracks' world, within the feet's range of
/// `reference`: without toe or heel tracks the soles are otherwise the reference adult's guess and
/// can sit a centimetre under the ground or over it. No tracked marker moves: the ankle joint
/// stays where the tracks put it.
fn soles_on_the_floor(mut figure: Figure, poses: &[Q], reference: &Dimensions) -> Result<Figure, MocapError> {
    let (low, high) = (FEET.0 * reference.ankle_height_m, FEET.1 * reference.ankle_height_m);
    for _ in 0..FLOOR_ROUNDS {
        let mut dimensions = figure.dimensions().clone();
        dimensions.ankle_height_m = (dimensions.ankle_height_m + floor_height_m(&figure, poses)).clamp(low, high);
        figure = Figure::new(dimensions)?;
    }
    Ok(figure)
}

/// Squared marker residuals of poses on a figure of these dimensions.
fn adjustment_cost(dimensions: &Dimensions, poses: &[Q], observed: &[Vec<Option<Vector3<f64>>>], tracks: &Tracks) -> f64 {
    let Ok(figure) = Figure::new(dimensions.clone()) else { return f64::INFINITY };
    poses
        .iter()
        .zip(observed)
        .map(|(q, obs)| {
            let markers = figure.marker_positions(q);
            tracks.markers.iter().zip(obs).filter_map(|(&m, o)| o.map(|o| (markers[m] - o).norm_squared())).sum::<f64>()
        })
        .sum()
}

/// Joint Levenberg–Marquardt over the poses of the sampled frames and the [`PARAMETERS`] of the
/// dimensions, each kept within `bounds`; returns the adjusted dimensions.
fn adjust(mut dimensions: Dimensions, mut poses: Vec<Q>, observed: &[Vec<Option<Vector3<f64>>>], tracks: &Tracks, bounds: &[(f64, f64); PARAMETERS.len()]) -> Result<Dimensions, MocapError> {
    use nalgebra::{DMatrix, DVector, SMatrix, SVector};
    const P: usize = PARAMETERS.len();
    let h = 1e-6;
    let mut lambda = 1e-3;
    let mut cost = adjustment_cost(&dimensions, &poses, observed, tracks);
    for _ in 0..ADJUST_ITERATIONS {
        let figure = Figure::new(dimensions.clone())?;
        let shifted: Vec<Figure> = PARAMETERS
            .iter()
            .map(|(get, set, _)| {
                let mut d = dimensions.clone();
                set(&mut d, get(&dimensions) + h);
                Figure::new(d).unwrap_or_else(|_| figure.clone())
            })
            .collect();
        let mut blocks = Vec::with_capacity(poses.len());
        let mut dims_normal = DMatrix::<f64>::zeros(P, P);
        let mut dims_gradient = DVector::<f64>::zeros(P);
        for (q, obs) in poses.iter().zip(observed) {
            let frames = figure.forward(q);
            let markers = figure.marker_positions(q);
            let shifted_markers: Vec<Vec<Vector3<f64>>> = shifted.iter().map(|f| f.marker_positions(q)).collect();
            let mut a = SMatrix::<f64, 31, 31>::zeros();
            let mut b = SMatrix::<f64, 31, P>::zeros();
            let mut g = SVector::<f64, 31>::zeros();
            for (slot, &m) in tracks.markers.iter().enumerate() {
                let Some(o) = obs[slot] else { continue };
                let r = markers[m] - o;
                let jq = figure.marker_jacobian(&frames, m);
                let mut jd = SMatrix::<f64, 3, P>::zeros();
                for k in 0..P {
                    jd.set_column(k, &((shifted_markers[k][m] - markers[m]) / h));
                }
                a += jq.transpose() * jq;
                b += jq.transpose() * jd;
                g += jq.transpose() * r;
                let jd_dyn = DMatrix::from_column_slice(3, P, jd.as_slice());
                dims_normal += jd_dyn.transpose() * &jd_dyn;
                dims_gradient += jd_dyn.transpose() * DVector::from_column_slice(r.as_slice());
            }
            blocks.push((a, b, g));
        }
        let mut accepted = false;
        for _ in 0..8 {
            let mut schur = dims_normal.clone();
            let mut rhs = -dims_gradient.clone();
            let mut solved = Vec::with_capacity(blocks.len());
            for (a, b, g) in &blocks {
                let mut damped = *a;
                for d in 0..31 {
                    damped[(d, d)] += lambda * (a[(d, d)] + 1e-6);
                }
                let Some(chol) = damped.cholesky() else { break };
                let a_inv_b = chol.solve(b);
                let a_inv_g = chol.solve(g);
                let b_dyn = DMatrix::from_column_slice(31, P, b.as_slice());
                schur -= b_dyn.transpose() * DMatrix::from_column_slice(31, P, a_inv_b.as_slice());
                rhs += b_dyn.transpose() * DVector::from_column_slice(a_inv_g.as_slice());
                solved.push((a_inv_b, a_inv_g));
            }
            if solved.len() != blocks.len() {
                lambda *= 10.0;
                continue;
            }
            for k in 0..P {
                schur[(k, k)] += lambda * (dims_normal[(k, k)] + 1e-9) + 1e-12;
            }
            let Some(step) = schur.cholesky().map(|c| c.solve(&rhs)) else {
                lambda *= 10.0;
                continue;
            };
            let mut candidate = dimensions.clone();
            for (k, (get, set, _)) in PARAMETERS.iter().enumerate() {
                let value = get(&dimensions);
                set(&mut candidate, (value + step[k]).clamp(0.5 * value, 1.5 * value).clamp(bounds[k].0, bounds[k].1));
            }
            let step_d = SVector::<f64, P>::from_iterator(step.iter().copied());
            let candidate_poses: Vec<Q> = poses
                .iter()
                .zip(&solved)
                .map(|(q, (a_inv_b, a_inv_g))| {
                    let dq = -(a_inv_g + a_inv_b * step_d);
                    let mut next = *q;
                    for d in 0..31 {
                        next[d] += dq[d];
                    }
                    next
                })
                .collect();
            let candidate_cost = if candidate.validate().is_ok() { adjustment_cost(&candidate, &candidate_poses, observed, tracks) } else { f64::INFINITY };
            if candidate_cost < cost {
                dimensions = candidate;
                poses = candidate_poses;
                cost = candidate_cost;
                lambda = (lambda / 3.0).max(1e-12);
                accepted = true;
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            break;
        }
    }
    Ok(dimensions)
}
