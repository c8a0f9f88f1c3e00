//! The exemplar database of the active policy (§3.2.1, eq. 3-4): pairs of a dynamic pose and the
//! next pose from training motions, and k-nearest-neighbour kernel regression of the next
//! desired pose q_d.
//!
//! Invariance: global position and heading are removed. A pose's features are its root height,
//! roll and pitch and its 25 joint angles; its velocity features are the root's horizontal
//! velocity in the heading frame, its vertical velocity, the four root angular rates and the 25
//! joint rates. An exemplar's output is the next pose relative to the current one: the root's
//! horizontal displacement in the heading frame and its change of heading, with everything else
//! absolute; q_d is put back into the query's global frame.
//!
//! Distance (eq. 4): `d = w · d_M(q) + (1 − w) · d_M(q̇)`, Mahalanobis distances with the
//! covariances of the training features, w = 0.9. The covariances are shrunk towards their mean
//! variance (`Σ' = (1 − 0.1) Σ + 0.1 · tr(Σ)/n · I`): DOFs that barely move in the training data
//! (clavicles, neck) would otherwise get huge weights, and a small offset in them between
//! subjects would pick the wrong neighbours. Measured with `dynatrack predict` (train CMU 02_02
//! and 03_01, test 02_01): without shrinkage the mocap prior is 96 mm off 0.05 s ahead, with it
//! 30 mm.
//! The search is exact brute force over whitened features, stopping each candidate once its
//! partial distance exceeds the k-th best. The whitened features are rotated onto their
//! principal axes, largest variance first (a rotation keeps the distances), so that the first
//! few features carry most of a distance and the partial sums pass the bound early; and each
//! search starts from the previous query's nearest exemplar. Kernel (eq. 3): Gaussian weights
//! `exp(−d² / 2σ²)` with σ = `kernel_scale` × the k-th neighbour's distance (adaptive, so the
//! same setting suits dense and sparse training data).

use crate::ControlError;
use body::{DOF_COUNT, Q, ROOT_DOF_COUNT};
use mocap::Motion;
use nalgebra::{DMatrix, DVector};

/// Weight of the mean variance in the shrunk covariances.
pub const COVARIANCE_SHRINKAGE: f64 = 0.1;

/// Number of pose features.
pub const POSE_FEATURES: usize = 3 + (DOF_COUNT - ROOT_DOF_COUNT);
/// Number of velocity features.
pub const VELOCITY_FEATURES: usize = 6 + (DOF_COUNT - ROOT_DOF_COUNT);

/// Settings of the regression.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegressionConfig {
    /// Weight w of the pose distance against the velocity distance (eq. 4).
    pub w: f64,
    /// Number of neighbours k.
    pub k: usize,
    /// Kernel width σ as a multiple of the k-th neighbour's distance.
    pub kernel_scale: f64,
}

impl Default for RegressionConfig {
    fn default() -> Self {
        RegressionConfig { w: 0.9, k: 8, kernel_scale: 0.5 }
    }
}

/// Pose features of `q`.
fn pose_features(q: &Q) -> [f64; POSE_FEATURES] {
    let mut f = [0.0; POSE_FEATURES];
    f[0] = q[2];
    f[1] = q[4];
    f[2] = q[5];
    f[3..].copy_from_slice(&q[ROOT_DOF_COUNT..]);
    f
}

/// Velocity features of `qdot` at heading `heading`.
fn velocity_features(heading: f64, qdot: &Q) -> [f64; VELOCITY_FEATURES] {
    let (s, c) = heading.sin_cos();
    let mut f = [0.0; VELOCITY_FEATURES];
    f[0] = c * qdot[0] + s * qdot[1];
    f[1] = -s * qdot[0] + c * qdot[1];
    f[2..6].copy_from_slice(&qdot[2..6]);
    f[6..].copy_from_slice(&qdot[ROOT_DOF_COUNT..]);
    f
}

/// The next pose relative to the current one (see the module documentation).
fn relative_next(current: &Q, next: &Q) -> Q {
    let (s, c) = current[3].sin_cos();
    let (dx, dy) = (next[0] - current[0], next[1] - current[1]);
    let mut out = *next;
    out[0] = c * dx + s * dy;
    out[1] = -s * dx + c * dy;
    out[3] = next[3] - current[3];
    out
}

/// A relative next pose put back into the global frame of `current`.
fn absolute_next(current: &Q, relative: &Q) -> Q {
    let (s, c) = current[3].sin_cos();
    let mut out = *relative;
    out[0] = current[0] + c * relative[0] - s * relative[1];
    out[1] = current[1] + s * relative[0] + c * relative[1];
    out[3] = current[3] + relative[3];
    out
}

/// Whitening: `Vᵀ L⁻¹ (x − mean)` with `L Lᵀ` the regularized covariance and V the principal
/// axes of the whitened training features, largest variance first.
#[derive(Clone, Debug)]
struct Whitening {
    mean: DVector<f64>,
    transform: DMatrix<f64>,
}

/// Features summed between two checks of a partial distance against the bound.
const DISTANCE_CHUNK: usize = 4;

/// `|a − b|²` summed over chunks of [`DISTANCE_CHUNK`] features, or None once it exceeds `limit`.
#[inline]
fn squared_distance_within(a: &[f64], b: &[f64], limit: f64) -> Option<f64> {
    let mut sum = 0.0;
    for (x, y) in a.chunks(DISTANCE_CHUNK).zip(b.chunks(DISTANCE_CHUNK)) {
        sum += x.iter().zip(y).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
        if sum > limit {
            return None;
        }
    }
    Some(sum)
}

impl Whitening {
    fn fit(rows: &[Vec<f64>]) -> Result<Self, ControlError> {
        let n = rows.len() as f64;
        let dims = rows[0].len();
        let mean = rows.iter().fold(DVector::zeros(dims), |acc, r| acc + DVector::from_column_slice(r)) / n;
        let mut covariance = DMatrix::zeros(dims, dims);
        for r in rows {
            let d = DVector::from_column_slice(r) - &mean;
            covariance += &d * d.transpose();
        }
        covariance /= n.max(2.0) - 1.0;
        let mean_variance = covariance.trace() / dims as f64;
        covariance *= 1.0 - COVARIANCE_SHRINKAGE;
        for i in 0..dims {
            covariance[(i, i)] += COVARIANCE_SHRINKAGE * mean_variance.max(1e-12);
        }
        let factor = covariance.clone().cholesky().ok_or_else(|| ControlError::Training("the training features' covariance is not positive definite".into()))?;
        let inverse_factor = factor.l().try_inverse().ok_or_else(|| ControlError::Training("cannot invert the covariance factor".into()))?;
        // The principal axes of the whitened features: L⁻¹ Σ L⁻ᵀ = V Λ Vᵀ.
        let raw_covariance = (covariance - DMatrix::identity(dims, dims) * (COVARIANCE_SHRINKAGE * mean_variance.max(1e-12))) / (1.0 - COVARIANCE_SHRINKAGE);
        let whitened = &inverse_factor * raw_covariance * inverse_factor.transpose();
        let eigen = whitened.symmetric_eigen();
        let mut order: Vec<usize> = (0..dims).collect();
        order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
        let axes = DMatrix::from_fn(dims, dims, |r, c| eigen.eigenvectors[(c, order[r])]);
        Ok(Whitening { mean, transform: axes * inverse_factor })
    }

    /// `out = Vᵀ L⁻¹ (x − mean)`, without allocating (it runs for every particle every frame).
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        for (r, slot) in out.iter_mut().enumerate() {
            *slot = (0..x.len()).map(|c| self.transform[(r, c)] * (x[c] - self.mean[c])).sum();
        }
    }
}

/// The training exemplars and the regression over them.
#[derive(Clone, Debug)]
pub struct ExemplarDatabase {
    config: RegressionConfig,
    /// Frame duration the exemplars step over, s.
    frame_s: f64,
    pose_whitening: Whitening,
    velocity_whitening: Whitening,
    /// Whitened pose features, exemplar-major.
    poses: Vec<f64>,
    /// Whitened velocity features, exemplar-major.
    velocities: Vec<f64>,
    /// Relative next poses.
    outputs: Vec<Q>,
}

/// Reusable buffers of a query.
#[derive(Clone, Debug, Default)]
pub struct QueryScratch {
    pose: Vec<f64>,
    velocity: Vec<f64>,
    best: Vec<(f64, usize)>,
    /// Where the next search starts: the previous query's nearest exemplar.
    start: usize,
}

impl ExemplarDatabase {
    /// Exemplars from training motions, each resampled to `1 / frame_s` frames per second (the
    /// rate the prior steps at), velocities by central differences.
    pub fn build(motions: &[Motion], frame_s: f64, config: RegressionConfig) -> Result<Self, ControlError> {
        if !(frame_s > 0.0) {
            return Err(ControlError::Training(format!("frame duration {frame_s} s must be positive")));
        }
        let (mut pose_rows, mut velocity_rows, mut outputs) = (Vec::new(), Vec::new(), Vec::new());
        for motion in motions {
            let motion = motion.resampled(1.0 / frame_s).map_err(|e| ControlError::Training(e.to_string()))?;
            for f in 0..motion.len().saturating_sub(1) {
                let q = motion.frames()[f];
                pose_rows.push(pose_features(&q).to_vec());
                velocity_rows.push(velocity_features(q[3], &motion.velocity(f)).to_vec());
                outputs.push(relative_next(&q, &motion.frames()[f + 1]));
            }
        }
        if outputs.len() < config.k.max(2) {
            return Err(ControlError::Training(format!("{} exemplars are too few for k = {}", outputs.len(), config.k)));
        }
        let pose_whitening = Whitening::fit(&pose_rows)?;
        let velocity_whitening = Whitening::fit(&velocity_rows)?;
        let mut poses = vec![0.0; pose_rows.len() * POSE_FEATURES];
        let mut velocities = vec![0.0; velocity_rows.len() * VELOCITY_FEATURES];
        for (i, (p, v)) in pose_rows.iter().zip(&velocity_rows).enumerate() {
            pose_whitening.apply(p, &mut poses[i * POSE_FEATURES..(i + 1) * POSE_FEATURES]);
            velocity_whitening.apply(v, &mut velocities[i * VELOCITY_FEATURES..(i + 1) * VELOCITY_FEATURES]);
        }
        Ok(ExemplarDatabase { config, frame_s, pose_whitening, velocity_whitening, poses, velocities, outputs })
    }

    /// Number of exemplars.
    pub fn len(&self) -> usize {
        self.outputs.len()
    }

    /// Whether there are none (never true for a built database).
    pub fn is_empty(&self) -> bool {
        self.outputs.is_empty()
    }

    /// The frame duration the exemplars step over, s.
    pub fn frame_s(&self) -> f64 {
        self.frame_s
    }

    /// The settings.
    pub fn config(&self) -> &RegressionConfig {
        &self.config
    }

    /// This database with other regression settings.
    pub fn with_config(mut self, config: RegressionConfig) -> Self {
        self.config = config;
        self
    }

    fn whiten_query(&self, q: &Q, qdot: &Q, scratch: &mut QueryScratch) {
        scratch.pose.resize(POSE_FEATURES, 0.0);
        scratch.velocity.resize(VELOCITY_FEATURES, 0.0);
        self.pose_whitening.apply(&pose_features(q), &mut scratch.pose);
        self.velocity_whitening.apply(&velocity_features(q[3], qdot), &mut scratch.velocity);
    }

    /// The distance of eq. 4 to exemplar `i`, or infinity once it is certain to exceed `bound`.
    fn distance_bounded(&self, i: usize, pose: &[f64], velocity: &[f64], bound: f64) -> f64 {
        let w = self.config.w;
        let p = &self.poses[i * POSE_FEATURES..(i + 1) * POSE_FEATURES];
        let pose_limit = if w > 0.0 { (bound / w).powi(2) } else { f64::INFINITY };
        let Some(pose_squared) = squared_distance_within(p, pose, pose_limit) else {
            return f64::INFINITY;
        };
        let pose_part = w * pose_squared.sqrt();
        if pose_part > bound {
            return f64::INFINITY;
        }
        let v = &self.velocities[i * VELOCITY_FEATURES..(i + 1) * VELOCITY_FEATURES];
        let velocity_limit = if w < 1.0 { ((bound - pose_part) / (1.0 - w)).powi(2) } else { f64::INFINITY };
        match squared_distance_within(v, velocity, velocity_limit) {
            Some(velocity_squared) => pose_part + (1.0 - w) * velocity_squared.sqrt(),
            None => f64::INFINITY,
        }
    }

    /// The k nearest exemplars to a dynamic pose: (distance, index), nearest first.
    pub fn neighbours(&self, q: &Q, qdot: &Q, scratch: &mut QueryScratch) -> Vec<(f64, usize)> {
        self.search(q, qdot, scratch);
        scratch.best.clone()
    }

    /// The k-nearest-neighbour search, leaving its result in `scratch.best`.
    fn search(&self, q: &Q, qdot: &Q, scratch: &mut QueryScratch) {
        self.whiten_query(q, qdot, scratch);
        let k = self.config.k.min(self.len());
        let QueryScratch { pose, velocity, best, start } = scratch;
        best.clear();
        // Queries in a row are alike (one worker's particles), and training motions are stored
        // in time order: from the last query's nearest exemplar, the bound tightens at once.
        let start_at = (*start).min(self.len());
        for i in (start_at..self.len()).chain(0..start_at) {
            let bound = if best.len() == k { best[k - 1].0 } else { f64::INFINITY };
            let d = self.distance_bounded(i, pose, velocity, bound);
            if d < bound {
                let at = best.partition_point(|(b, _)| *b <= d);
                best.insert(at, (d, i));
                best.truncate(k);
            }
        }
        *start = best.first().map_or(0, |&(_, i)| i);
    }

    /// The desired next pose q_d for a dynamic pose (eq. 3), in its global frame, for a figure
    /// whose ground is at height `ground_m` (the training motions' is at z = 0): the root height
    /// is taken above that ground, and q_d put back on it, so that a walk up a step is matched to
    /// level walking.
    pub fn predict(&self, q: &Q, qdot: &Q, ground_m: f64, scratch: &mut QueryScratch) -> Q {
        let mut level = *q;
        level[2] -= ground_m;
        self.search(&level, qdot, scratch);
        let neighbours = &scratch.best;
        let sigma = (self.config.kernel_scale * neighbours.last().map_or(1.0, |n| n.0)).max(1e-12);
        let weight = |d: f64| (-(d * d) / (2.0 * sigma * sigma)).exp();
        let total: f64 = neighbours.iter().map(|(d, _)| weight(*d)).sum();
        let mut relative = [0.0; DOF_COUNT];
        for (d, i) in neighbours {
            let w = weight(*d) / total;
            for (slot, value) in relative.iter_mut().zip(&self.outputs[*i]) {
                *slot += w * value;
            }
        }
        let mut next = absolute_next(&level, &relative);
        next[2] += ground_m;
        next
    }
}
