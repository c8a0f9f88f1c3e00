//! A motion: the figure's poses over time at a frame rate, with velocities by central
//! differences, resampling (rotations interpolated on the sphere), and the `*.motion.json` file:
//! `{"figure": {...}, "dof_names": ["root_tx", ...], "fps": 120.0, "frames": [[31 numbers], ...]}`
//! (metres and radians, world z up).

use body::bounds;
use crate::MocapError;
use body::euler::{euler_rotation, tait_bryan_from_rotation};
use body::skeleton::{JointKind, Segment};
use body::{Figure, FigureFile, Sole, DOF_COUNT, DOF_NAMES, Q};
use nalgebra::{Rotation3, UnitQuaternion};
use std::path::Path;

/// Poses of one figure sampled at a constant rate.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    figure: Figure,
    fps: f64,
    frames: Vec<Q>,
}

/// The stored form of a motion.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionFile {
    figure: FigureFile,
    dof_names: Vec<String>,
    fps: f64,
    frames: Vec<Vec<f64>>,
}

impl Motion {
    /// A motion of `figure` at `fps` frames per second; needs at least one frame and finite values.
    pub fn new(figure: Figure, fps: f64, frames: Vec<Q>) -> Result<Self, MocapError> {
        bounds::positive("fps", fps, bounds::MAX_FPS)?;
        if frames.is_empty() {
            return Err(MocapError::Invalid("a motion needs at least one frame".into()));
        }
        bounds::count("frames", frames.len(), 1, bounds::MAX_FRAMES)?;
        let bad = |v: &f64| !(v.is_finite() && v.abs() <= bounds::MAX_POSE_VALUE);
        if let Some((f, d)) = frames.iter().enumerate().find_map(|(f, q)| q.iter().position(bad).map(|d| (f, d))) {
            return Err(MocapError::Invalid(format!("frame {f}: {} = {} is not a number of magnitude at most {}", DOF_NAMES[d], body::quote::number(frames[f][d]), bounds::MAX_POSE_VALUE)));
        }
        Ok(Motion { figure, fps, frames })
    }

    /// The figure.
    pub fn figure(&self) -> &Figure {
        &self.figure
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The poses.
    pub fn frames(&self) -> &[Q] {
        &self.frames
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether there are no frames (never true for a constructed motion).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Time from the first to the last frame, s.
    pub fn duration_s(&self) -> f64 {
        (self.frames.len() - 1) as f64 / self.fps
    }

    /// The time of every frame from the first, s.
    pub fn times_s(&self) -> Vec<f64> {
        (0..self.frames.len()).map(|f| f as f64 / self.fps).collect()
    }

    /// Velocity of frame `f` by central differences (one-sided at the ends; zero for a single
    /// frame), in units per second.
    pub fn velocity(&self, f: usize) -> Q {
        let n = self.frames.len();
        if n < 2 {
            return [0.0; DOF_COUNT];
        }
        let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
        let dt = (b - a) as f64 / self.fps;
        std::array::from_fn(|d| (self.frames[b][d] - self.frames[a][d]) / dt)
    }

    /// This motion mirrored through the figure's sagittal plane (left and right swapped, see
    /// [`body::skeleton::mirrored_pose`]); the figure is left-right symmetric, so it is kept.
    pub fn mirrored(&self) -> Motion {
        Motion { figure: self.figure.clone(), fps: self.fps, frames: self.frames.iter().map(body::skeleton::mirrored_pose).collect() }
    }

    /// This motion carried onto `figure` by scaling its root translation by the ratio of the two
    /// figures' standing root heights (the joint angles are kept): what the motion would be for a
    /// person of that size who moved alike.
    pub fn scaled_to(&self, figure: &Figure) -> Motion {
        let ratio = figure.dimensions().standing_root_height_m() / self.figure.dimensions().standing_root_height_m();
        let frames = self
            .frames
            .iter()
            .map(|q| {
                let mut scaled = *q;
                scaled[..3].iter_mut().for_each(|x| *x *= ratio);
                scaled
            })
            .collect();
        Motion { figure: figure.clone(), fps: self.fps, frames }
    }

    /// Mean horizontal speed of the root over the motion, m/s.
    pub fn mean_horizontal_speed_m_s(&self) -> f64 {
        if self.frames.len() < 2 {
            return 0.0;
        }
        let path: f64 = self.frames.windows(2).map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt()).sum();
        path / self.duration_s()
    }

    /// The motion moved horizontally so that the box around its root's path is centred on the
    /// origin (where the built-in camera rigs look).
    pub fn centered(&self) -> Motion {
        let (mut low, mut high) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in &self.frames {
            for axis in 0..2 {
                low[axis] = low[axis].min(q[axis]);
                high[axis] = high[axis].max(q[axis]);
            }
        }
        let mut moved = self.clone();
        for q in &mut moved.frames {
            for axis in 0..2 {
                q[axis] -= 0.5 * (low[axis] + high[axis]);
            }
        }
        moved
    }

    /// The pose at time `t_s` (clamped to the motion), interpolated between frames: linearly for
    /// translations, hinges and saddles, by quaternion slerp for the root rotation and ball joints.
    pub fn pose_at(&self, t_s: f64) -> Q {
        let position = (t_s * self.fps).clamp(0.0, (self.frames.len() - 1) as f64);
        let i = (position.floor() as usize).min(self.frames.len() - 1);
        let alpha = position - i as f64;
        if alpha < 1e-12 || i + 1 >= self.frames.len() {
            return self.frames[i];
        }
        interpolate_pose(&self.frames[i], &self.frames[i + 1], alpha)
    }

    /// This motion resampled at `fps`, from its first frame to its last.
    pub fn resampled(&self, fps: f64) -> Result<Motion, MocapError> {
        bounds::positive("fps", fps, bounds::MAX_FPS)?;
        let count = (self.duration_s() * fps + 1e-9).floor() + 1.0;
        if count > bounds::MAX_FRAMES as f64 {
            return Err(MocapError::Invalid(format!("{:.2} s at {fps} fps is {count} frames, past the bound of {} frames", self.duration_s(), bounds::MAX_FRAMES)));
        }
        let count = count as usize;
        let frames = (0..count).map(|k| self.pose_at(k as f64 / fps)).collect();
        Motion::new(self.figure.clone(), fps, frames)
    }

    /// The motion as JSON text.
    pub fn to_json(&self) -> String {
        let file = MotionFile {
            figure: self.figure.to_file(),
            dof_names: DOF_NAMES.iter().map(|s| s.to_string()).collect(),
            fps: self.fps,
            frames: self.frames.iter().map(|q| q.to_vec()).collect(),
        };
        serde_json::to_string(&file).unwrap_or_default()
    }

    /// Parses a motion from JSON text; `source` names it in errors.
    pub fn from_json(text: &str, source: &Path) -> Result<Self, MocapError> {
        let deserializer = &mut serde_json::Deserializer::from_str(text);
        let file: MotionFile = serde_path_to_error::deserialize(deserializer)
            .map_err(|e| MocapError::format(source, body::quote::field_error(&e)))?;
        if file.dof_names.len() != DOF_COUNT || file.dof_names.iter().zip(DOF_NAMES).any(|(a, b)| a != b) {
            return Err(MocapError::format(source, format!("field `dof_names` must list the figure's DOFs: {}", DOF_NAMES.join(", "))));
        }
        let figure = Figure::from_file(file.figure).map_err(|e| MocapError::format(source, format!("figure: {e}")))?;
        let frames = file
            .frames
            .iter()
            .enumerate()
            .map(|(f, values)| {
                <Q>::try_from(values.as_slice()).map_err(|_| {
                    MocapError::format(source, format!("field `frames[{f}]` has {} values, expected {DOF_COUNT}", values.len()))
                })
            })
            .collect::<Result<Vec<Q>, _>>()?;
        Motion::new(figure, file.fps, frames).map_err(|e| MocapError::format(source, e.to_string()))
    }

    /// Reads a `*.motion.json` file.
    pub fn load(path: &Path) -> Result<Self, MocapError> {
        let text = body::bounds::read_text(path).map_err(|e| MocapError::io(path, e))?;
        Motion::from_json(&text, path)
    }
}

/// `figure` on the sole its feet rest on when it moves as `motions` do, each carried onto it
/// ([`Motion::scaled_to`]): the mean over the motions of each one's [`Sole::learned`] (each
/// capture's floor is placed by its own import, so their envelopes are found apart and then
/// averaged: one capture's feet through its floor would otherwise shape every sole). `figure`
/// unchanged without a frame standing on a foot.
pub fn with_learned_sole(figure: Figure, motions: &[Motion]) -> Figure {
    let soles: Vec<Sole> = motions.iter().filter_map(|m| Sole::learned(&figure, m.scaled_to(&figure).frames())).collect();
    if soles.is_empty() {
        return figure;
    }
    let n = soles.len() as f64;
    figure.with_sole(Sole { rise: std::array::from_fn(|i| soles.iter().map(|s| s.rise[i]).sum::<f64>() / n) })
}

/// Interpolates two poses at `alpha` ∈ [0, 1]: translations, hinges and saddles linearly; the
/// root rotation and ball joints by slerp, read back as Euler angles next to the linear blend.
pub fn interpolate_pose(a: &Q, b: &Q, alpha: f64) -> Q {
    let mut out: Q = std::array::from_fn(|d| a[d] + alpha * (b[d] - a[d]));
    for segment in Segment::ALL {
        let joint = segment.joint();
        if !matches!(joint.kind, JointKind::Free | JointKind::Ball) {
            continue;
        }
        let first = joint.first_rotation_dof();
        let axes = [joint.axes[0], joint.axes[1], joint.axes[2]];
        let rotation = |q: &Q| {
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(euler_rotation(&axes, &q[first..first + 3])))
        };
        let blended = rotation(a).slerp(&rotation(b), alpha);
        let reference = [out[first], out[first + 1], out[first + 2]];
        let angles = tait_bryan_from_rotation(axes, blended.to_rotation_matrix().matrix(), reference);
        out[first..first + 3].copy_from_slice(&angles);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(figure: &Figure) -> Motion {
        let frames = (0..11)
            .map(|f| {
                let mut q = figure.neutral_pose();
                q[0] = 0.1 * f as f64;
                q[3] = 0.05 * f as f64;
                q[26] = 0.02 * f as f64;
                q
            })
            .collect();
        Motion::new(figure.clone(), 10.0, frames).unwrap()
    }

    #[test]
    fn velocities_resampling_and_json() {
        let figure = Figure::default();
        let motion = ramp(&figure);
        let v = motion.velocity(5);
        assert!((v[0] - 1.0).abs() < 1e-12 && (v[3] - 0.5).abs() < 1e-12);
        assert!((motion.mean_horizontal_speed_m_s() - 1.0).abs() < 1e-12);
        let fine = motion.resampled(40.0).unwrap();
        assert_eq!(fine.len(), 41);
        assert!((fine.frames()[2][0] - 0.05).abs() < 1e-12);
        // A rotation about one axis interpolates linearly in its angle.
        assert!((fine.frames()[2][3] - 0.025).abs() < 1e-9);
        let back = Motion::from_json(&motion.to_json(), Path::new("m.json")).unwrap();
        assert_eq!(back, motion);
        let broken = motion.to_json().replacen("\"fps\":10.0", "\"fps\":\"fast\"", 1);
        let err = Motion::from_json(&broken, Path::new("m.json")).unwrap_err().to_string();
        assert!(err.contains("m.json") && err.contains("fps"), "{err}");
    }

    #[test]
    fn a_motion_scaled_to_a_smaller_figure_keeps_its_angles_and_shortens_its_path() {
        let tall = Figure::default();
        let small = Figure::new(tall.dimensions().scaled(0.8, 1.0, 50.0)).unwrap();
        let motion = ramp(&tall);
        let scaled = motion.scaled_to(&small);
        assert_eq!(scaled.figure(), &small);
        for (a, b) in motion.frames().iter().zip(scaled.frames()) {
            assert!((b[0] - 0.8 * a[0]).abs() < 1e-12 && (b[2] - 0.8 * a[2]).abs() < 1e-12);
            assert_eq!(a[3..], b[3..]);
        }
        assert!((scaled.mean_horizontal_speed_m_s() - 0.8).abs() < 1e-12);
    }
}
