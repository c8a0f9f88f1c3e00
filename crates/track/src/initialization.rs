//! The first state and the figure's dimensions from a sequence's 2D keypoints, for sequences
//! with neither ground truth nor `--init`: the figure's markers triangulated across the views in
//! the first frames ([`vision::triangulate_markers`]), then the dimensions and poses fitted to
//! them as to any joint tracks ([`mocap::fit_tracks`]: an anthropometric estimate, inverse
//! kinematics, a joint adjustment of poses and dimensions). With one view nothing can be
//! triangulated: the figure keeps its default dimensions and each frame's pose is fitted to the
//! detections in the image ([`monocular_poses`]), with the floor as the depth cue.

use crate::TrackError;
use body::markers::{marker_index, SOLES};
use body::{Figure, Q, DOF_COUNT};
use mocap::{fit_tracks, Motion, Tracks};
use nalgebra::{DMatrix, DVector, Vector2};
use physics::State;
use vision::{triangulate_markers, Camera, DetectedMarkers, Keypoint, Sequence, MARKER_KEYPOINTS};

/// Frames of the sequence's start the fit uses.
pub const INIT_FRAMES: usize = 10;

/// A start found from keypoints.
#[derive(Clone, Debug)]
pub struct KeypointStart {
    /// The figure with the fitted dimensions.
    pub figure: Figure,
    /// Its pose and velocity at the sequence's first frame.
    pub state: State,
    /// The fit's mean distance to the triangulated markers over the frames used, mm (None with
    /// one view).
    pub fit_mean_mm: Option<f64>,
    /// The fitted figure's markers against the detections over the frames used, mean, px.
    pub reprojection_mean_px: f64,
    /// Views the start was found from (1: fitted in the image, default dimensions).
    pub views: usize,
}

/// The start from the first [`INIT_FRAMES`] frames' keypoints, or None when the sequence has no
/// keypoints; an error when they cannot be fitted. With several views the figure's dimensions
/// are fitted too; with one the figure keeps its default dimensions ([`KeypointStart::views`]).
pub fn start_from_keypoints(sequence: &Sequence) -> Result<Option<KeypointStart>, TrackError> {
    let failed = |cause: Box<dyn std::error::Error + Send + Sync>| TrackError::Keypoints { sequence: sequence.dir.clone(), cause };
    let Some(tracks) = sequence.keypoints().map_err(|e| failed(e.into()))? else { return Ok(None) };
    let frames = sequence.len().min(INIT_FRAMES);
    let (motion, fit_mean_mm) = if sequence.cameras.len() == 1 {
        let poses = monocular_poses(&Figure::default(), &sequence.cameras[0], &tracks[0][..frames]).map_err(|e| failed(e.into()))?;
        (Motion::new(Figure::default(), 1.0 / sequence.nominal_frame_s(), poses).map_err(|e| failed(e.into()))?, None)
    } else {
        let markers: Vec<usize> = MARKER_KEYPOINTS.iter().map(|(name, _)| marker_index(name).expect("a figure marker")).collect();
        let positions = (0..frames)
            .map(|f| {
                let views: Vec<_> = tracks.iter().map(|track| track[f].as_ref()).collect();
                triangulate_markers(&sequence.cameras, &views)
            })
            .collect();
        let tracks = Tracks { markers, times_s: sequence.times_s[..frames].to_vec(), frames: positions };
        let fitted = fit_tracks(&tracks, &mut |_, _| {}).map_err(|e| failed(e.into()))?;
        (fitted.motion, Some(fitted.fit_error.mean))
    };
    let figure = motion.figure().clone();
    // Over the frames fitted only: the reprojection pairs each view's keypoints with the poses given.
    let reprojection = vision::track_reprojection(sequence, &figure, motion.frames()).map_err(|e| failed(e.into()))?;
    let reprojection_mean_px = reprojection.map_or(0.0, |r| r.mean);
    Ok(Some(KeypointStart { figure, state: State { q: motion.frames()[0], qdot: motion.velocity(0) }, fit_mean_mm, reprojection_mean_px, views: sequence.cameras.len() }))
}

/// Scale of the detections' reprojection residuals, px (a residual of 1 per this distance).
const REPROJECTION_SCALE_PX: f64 = 10.0;
/// Scale of the pull of the joint angles (and the root's pitch and roll) towards the neutral
/// pose, rad: weak, it only settles what one view leaves free.
const POSE_PRIOR_RAD: f64 = 1.0;
/// Scale of the lowest sole marker's height above the floor, m: a person seen walking or
/// standing has a foot on the ground, which fixes the depth one view cannot see.
const FLOOR_SCALE_M: f64 = 0.02;
/// Scale of the change from the previous frame's pose, rad or m.
const TEMPORAL_SCALE: f64 = 0.1;
/// Headings tried for the first frame (the fit is local).
const HEADINGS: usize = 8;
/// Levenberg–Marquardt iterations per fit.
const ITERATIONS: usize = 60;
/// Fewest detected markers a frame needs.
const MIN_MARKERS: usize = 8;

/// The poses of `figure` fitted to one view's detections, frame by frame (the monocular start):
/// per frame, Levenberg–Marquardt on the residuals of [`MonocularFit`] (reprojection, floor,
/// pose prior, and the previous frame), the first frame from [`HEADINGS`] headings with the
/// detections as given and with left and right exchanged, each later frame from the one before
/// (with both assignments). A frame without a person keeps the previous pose; the first must
/// show one with [`MIN_MARKERS`] markers.
pub fn monocular_poses(figure: &Figure, camera: &Camera, track: &[Option<Vec<Keypoint>>]) -> Result<Vec<Q>, String> {
    let detected: Vec<Option<DetectedMarkers>> = track
        .iter()
        .map(|k| k.as_ref().map(|k| DetectedMarkers::new(k, 1)).filter(|d| (0..MARKER_KEYPOINTS.len()).filter(|&m| d.get(m).is_some()).count() >= MIN_MARKERS))
        .collect();
    let Some(Some(first)) = detected.first() else {
        return Err(format!("one view: the first frame shows fewer than {MIN_MARKERS} of the figure's markers, so no start can be fitted: give a start state"));
    };
    let neutral = figure.neutral_pose();
    let depth = first_depth_m(figure, camera, first);
    let pelvis = first.get(marker_index("pelvis").expect("a figure marker")).map_or(Vector2::new(camera.cx, camera.cy), |(p, _)| p);
    let root = camera.center() + camera.ray(&pelvis) * depth;
    let assignments = [first.clone(), first.mirrored()];
    let mut best: Option<(Q, f64)> = None;
    for h in 0..HEADINGS {
        let mut q = neutral;
        q[0] = root.x;
        q[1] = root.y;
        q[3] = h as f64 * std::f64::consts::TAU / HEADINGS as f64;
        for observed in &assignments {
            let fit = MonocularFit { figure, camera, detected: observed, previous: None }.solve(q);
            if best.as_ref().is_none_or(|(_, cost)| fit.1 < *cost) {
                best = Some(fit);
            }
        }
    }
    let mut poses = vec![best.expect("headings were tried").0];
    for observed in &detected[1..] {
        let previous = *poses.last().expect("the first pose");
        let next = match observed {
            Some(observed) => [observed.clone(), observed.mirrored()]
                .iter()
                .map(|o| MonocularFit { figure, camera, detected: o, previous: Some(previous) }.solve(previous))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("two assignments")
                .0,
            None => previous,
        };
        poses.push(next);
    }
    Ok(poses)
}

/// The distance from the camera at which the neutral figure's head-to-ankles height spans the
/// detected head-to-ankles height (pinhole), m; 3 m when those are not seen.
fn first_depth_m(figure: &Figure, camera: &Camera, detected: &DetectedMarkers) -> f64 {
    let index = |name| marker_index(name).expect("a figure marker");
    let markers = figure.marker_positions(&figure.neutral_pose());
    let height_m = markers[index("head")].z - 0.5 * (markers[index("lank")].z + markers[index("rank")].z);
    match (detected.get(index("head")), detected.get(index("lank")), detected.get(index("rank"))) {
        (Some((head, _)), Some((l, _)), Some((r, _))) => {
            let span_px = (head - 0.5 * (l + r)).norm();
            if span_px > 1.0 { camera.fy * height_m / span_px } else { 3.0 }
        }
        _ => 3.0,
    }
}

/// One frame's monocular fit: the residuals whose squares it minimises.
struct MonocularFit<'a> {
    figure: &'a Figure,
    camera: &'a Camera,
    detected: &'a DetectedMarkers,
    previous: Option<Q>,
}

impl MonocularFit<'_> {
    /// The residuals at `q`: per detected marker its projection's offset (x and y, in
    /// [`REPROJECTION_SCALE_PX`], weighted by the square root of its weight; a marker behind the
    /// camera costs a large constant), the lowest sole marker's height, the joint angles'
    /// distance from neutral, and the change from the previous frame.
    fn residuals(&self, q: &Q) -> DVector<f64> {
        let markers = self.figure.marker_positions(q);
        let mut r = Vec::with_capacity(2 * markers.len() + 2 * DOF_COUNT);
        for (m, marker) in markers.iter().enumerate().take(MARKER_KEYPOINTS.len()) {
            let Some((at, weight)) = self.detected.get(m) else { continue };
            let offset = self.camera.project(marker).map_or(Vector2::repeat(100.0 * REPROJECTION_SCALE_PX), |p| p - at);
            r.extend([offset.x, offset.y].map(|e| weight.sqrt() * e / REPROJECTION_SCALE_PX));
        }
        let lowest = SOLES.iter().flatten().map(|&m| markers[m].z).fold(f64::INFINITY, f64::min);
        r.push(lowest / FLOOR_SCALE_M);
        r.extend(q[4..].iter().map(|a| a / POSE_PRIOR_RAD));
        if let Some(previous) = &self.previous {
            r.extend(q.iter().zip(previous).map(|(a, b)| (a - b) / TEMPORAL_SCALE));
        }
        DVector::from_vec(r)
    }

    /// Levenberg–Marquardt from `q` (forward-difference Jacobian, joint limits enforced after
    /// each step): the pose reached and its cost (the residuals' squared norm).
    fn solve(&self, mut q: Q) -> (Q, f64) {
        const STEP: f64 = 1e-6;
        let mut r = self.residuals(&q);
        let mut cost = r.norm_squared();
        let mut damping = 1e-3;
        for _ in 0..ITERATIONS {
            let mut jacobian = DMatrix::zeros(r.len(), DOF_COUNT);
            for d in 0..DOF_COUNT {
                let mut moved = q;
                moved[d] += STEP;
                jacobian.set_column(d, &((self.residuals(&moved) - &r) / STEP));
            }
            let normal = jacobian.transpose() * &jacobian;
            let gradient = jacobian.transpose() * &r;
            let mut improved = false;
            while damping < 1e8 {
                let mut damped = normal.clone();
                for d in 0..DOF_COUNT {
                    damped[(d, d)] += damping * (normal[(d, d)] + 1e-9);
                }
                let Some(step) = damped.cholesky().map(|c| c.solve(&(-&gradient))) else {
                    damping *= 10.0;
                    continue;
                };
                let mut candidate = q;
                for d in 0..DOF_COUNT {
                    candidate[d] += step[d];
                }
                self.figure.limits().clamp(&mut candidate);
                let candidate_r = self.residuals(&candidate);
                let candidate_cost = candidate_r.norm_squared();
                if candidate_cost < cost {
                    let converged = cost - candidate_cost < 1e-9 * cost.max(1e-12);
                    (q, r, cost) = (candidate, candidate_r, candidate_cost);
                    damping = (damping / 3.0).max(1e-9);
                    improved = !converged;
                    break;
                }
                damping *= 4.0;
            }
            if !improved {
                break;
            }
        }
        (q, cost)
    }
}
