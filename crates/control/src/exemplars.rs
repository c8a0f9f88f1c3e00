//! The exemplar database of the active policy (§3.2.1, eq. 3-4): pairs of a dynamic pose and the
//! next pose from training motions, and k-nearest-neighbour kernel regression of the next
//! desired pose q_d.
//!
//! Invariance: global position and heading are removed. A pose's features are its root height,
//! roll and pitch and its 25 joint angles; its velocity features are the root's horizontal
//! velocity in the heading frame, its vertical velocity, the four root angular rates and the 25
//! joint rates. An exemplar's output is the next pose relative to the current one: the root's
//! horizontal displacement in the heading frame and its change of heading, with everything else
//! absolute; q_d is put back into the query's global frame. With a posture pull
//! ([`RegressionConfig::posture_pull_s`], the tracker's [`TRACKER_POSTURE_PULL_S`]) the absolute part
//! is mostly the query's own pose moved as the exemplars move, so that a person keeps their
//! posture where the exemplars are other people's.
//!
//! Distance (eq. 4): `d = w · d_M(q) + (1 − w) · d_M(q̇)`, Mahalanobis distances with the
//! covariances of the training features, w = 0.9. The covariances are shrunk towards their mean
//! variance (`Σ' = (1 − 0.1) Σ + 0.1 · tr(Σ)/n · I`): DOFs that barely move in the training data
//! (clavicles, neck) would otherwise get huge weights, and a small offset in them between
//! subjects would pick the wrong neighbours. Measured with `dynatrack predict` (train CMU 02_02
//! and 03_01, test 02_01): without shrinkage the mocap prior is 96 mm off 0.05 s ahead, with it
//! 30 mm.
//! The search is exact brute force over whitened features, four exemplars at a time (one
//! vector register), stopping a block once every one's partial distance exceeds the k-th best,
//! and answering a query equal to the last one from its result. The whitened features are rotated onto their
//! principal axes, largest variance first (a rotation keeps the distances), so that the first
//! few features carry most of a distance and the partial sums pass the bound early; and each
//! search starts from the previous query's nearest exemplar. Kernel (eq. 3): Gaussian weights
//! `exp(−d² / 2σ²)` with σ = `kernel_scale` × the k-th neighbour's distance (adaptive, so the
//! same setting suits dense and sparse training data).

use crate::ControlError;
use body::{Figure, DOF_COUNT, Q, ROOT_DOF_COUNT};
use mocap::Motion;
use nalgebra::{DMatrix, DVector};
use rand::Rng;

/// Weight of the mean variance in the shrunk covariances.
pub const COVARIANCE_SHRINKAGE: f64 = 0.1;

/// Frames an exemplar that the follower jumps to must have after it in its training motion.
pub const FOLLOWED_FRAMES_AFTER_A_JUMP: usize = 10;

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
    /// Whether every training motion is also added mirrored left to right.
    pub mirror: bool,
    /// Probability that the active policy's q_d, at a frame, is the followed exemplar's
    /// ([`ExemplarDatabase::follow`]) instead of the kernel blend of eq. 3 (0: always the blend,
    /// as in the paper; 1: always followed). See [`ExemplarDatabase::propose`].
    pub follow_share: f64,
    /// Following ([`ExemplarDatabase::follow`]): the followed exemplar's successor is kept while
    /// its distance is at most this multiple of the nearest exemplar's.
    pub switch_ratio: f64,
    /// A dynamic pose whose nearest exemplar is farther than this (the distance of eq. 4, in
    /// the whitened features' standard deviations) is unlike every training motion: the active
    /// policy's proposal ([`ExemplarDatabase::propose`], [`ExemplarDatabase::propose_blend`]) is
    /// then, with probability [`RegressionConfig::unfamiliar_hold_share`], the pose itself (the
    /// smooth prior's expectation: the noise explores) instead of exemplars that do not apply.
    /// 0: never (the paper, and [`RegressionConfig::default`]); the tracker's default is
    /// [`TRACKER_UNFAMILIAR_DISTANCE`]. [`ExemplarDatabase::predict`] and
    /// [`ExemplarDatabase::follow`] ignore it.
    pub unfamiliar_distance: f64,
    /// Probability that an unfamiliar pose ([`RegressionConfig::unfamiliar_distance`]) is
    /// proposed itself; otherwise the exemplars' proposal stands. The tracker's default is
    /// [`TRACKER_UNFAMILIAR_HOLD_SHARE`].
    pub unfamiliar_hold_share: f64,
    /// Share of the query's turning that its proposal carries on, beyond the exemplars': the
    /// proposal's heading change is the exemplars' plus `turn_carry · (ω − ω̄) · Δt`, with ω the
    /// query's yaw rate, ω̄ the exemplars' (kernel-weighted, or the followed one's) and Δt the
    /// frame. 0: the exemplars' heading change alone (the paper). A walk along a curve is locally
    /// a straight walk turning at a steady rate; exemplars of straight walks propose no turn, and
    /// since the root's orientation is servoed towards q_d's (footnote 2), they then hold the
    /// body's heading against the turn. The tracker's default is [`TRACKER_TURN_CARRY`];
    /// [`ExemplarDatabase::predict`] and [`ExemplarDatabase::follow`] apply it too.
    pub turn_carry: f64,
    /// Time constant, s, of the pull of a proposal's posture towards the exemplars' for the DOFs
    /// they give absolutely (root height, roll and pitch, the joints): over a frame of Δt, q_d
    /// is `a` of the exemplars' own next pose (eq. 3) and `1 − a` of the query's pose moved as
    /// the exemplars move, `q + Σ w (q*_{f+1} − q*_f)`, with `a = 1 − exp(−Δt / τ)`. 0: a = 1,
    /// eq. 3 as written (the paper), which puts the next pose in the training people's posture;
    /// above 0 the query keeps its own posture, pulled towards theirs at the same pace at any
    /// frame rate.
    pub posture_pull_s: f64,
}

/// The tracker's [`RegressionConfig::unfamiliar_distance`]. On the Pose2Sim demo's balancing
/// movement, with priors trained on walks and a jump, the particles' nearest exemplars lie at
/// 4-18 (median 7); on the development walks (CMU 02_01 and 16_11 across people) at 2-7 (median
/// about 3). 10 is the smallest of 8, 10 and 12 that leaves the development walks' tracks
/// unchanged (at 8 the physics APF 3 on 16_11 went from 52.3 to 57.9 mm).
pub const TRACKER_UNFAMILIAR_DISTANCE: f64 = 10.0;

/// The tracker's [`RegressionConfig::unfamiliar_hold_share`]. On the real video (physics APF 3,
/// seeds 1-3, reprojection with 4 views / into the held-out cam04, px): without the fallback
/// 95.0 / 118.5, holding half of the unfamiliar poses 53.9 / 37.9, holding all 37.5 / 30.8 (the
/// smooth prior 39.3 / 29.9). Holding all loses the held-out jog s16_36, whose sparse training
/// (two other people's jogs) puts 6 % of its particles' queries beyond 10: 76.2 mm against 56.7
/// without; holding half, 61.9 (cross-subject, seeds 1-3). The other half of the unfamiliar
/// particles keep the exemplars' proposal, and the images choose between them. Tried on both:
/// the held particles' children holding again while unfamiliar (40.5 / 30.1 px, 72.6 mm: as
/// holding all), and constant velocity instead of the pose (`q + Δt q̇`, which keeps a jog's
/// momentum; half: 57.5 / 63.0 px, 57.6 mm; all: 87.3 mm).
pub const TRACKER_UNFAMILIAR_HOLD_SHARE: f64 = 0.5;

/// The tracker's [`RegressionConfig::turn_carry`]. Chosen among 0, 0.5, 0.75 and 1 by the mean
/// ratio of the physics APF 3's error to that without it over the development motions of the
/// cross-subject protocol (4 views, 250 particles; mm, seeds 1-3, 16_11 seeds 1-6): the walks
/// CMU 02_01 (46.6, 46.2, 46.9, 46.9) and 16_11 (54.2, 54.7, 54.6, 58.6), and subject 16's 90°
/// right turn s16_19 (122.9, 103.1, 84.0, 89.3; the mocap APF 5 119.0): ratios 0.95, 0.90 and
/// 0.94. The straight walks do not move; the turn's error falls by a third. The particle's yaw
/// rate carries the state noise's share of a frame's heading noise (the tracker's q̇ is the
/// noisy step over Δt), so with a carry the heading keeps some momentum under the filter's
/// selection, as the smooth prior's does; at 1 the veering walk 16_11 lost 8 %.
pub const TRACKER_TURN_CARRY: f64 = 0.75;

/// The tracker's [`RegressionConfig::posture_pull_s`]. Across people the exemplars' absolute next
/// pose is another person's posture: 0.05 s ahead the kinematic prior is already 51 mm off on
/// CMU 02_01 where constant velocity is 6 mm. Chosen as a per-frame share a at 30 frames/s among
/// 1 (eq. 3), 0.4, 0.2, 0.1, 0.05, 0.02 and 0 by the mean ratio of the error to that at 1 over the
/// development motions of the cross-subject protocol (4 views, 250 particles, seeds 1-6; mm, CMU
/// 02_01, 16_11 and subject 16's turn s16_19), over both exemplar priors: the physics APF 3 at 1
/// 46.2, 59.8, 90.0; 0.1 42.6, 49.9, 71.1 (ratio 0.85); 0.05 41.2, 47.2, 69.8 (0.82); the mocap
/// APF 5 at 1 46.6, 73.5, 81.2; 0.2 42.8, 46.0, 76.1 (0.83); 0.1 42.2, 54.3, 77.4 (0.87); 0.05
/// (seeds 1-3) 42.8, 63.9, 90.0 (1.02). At 0 (seeds 1-3) the physics APF 3 loses the development
/// motions' shape (51.9, 52.8, 88.1: the pose drifts with nothing to pull it back). 0.1 a frame,
/// best for the two together, is a time constant of 0.32 s (a = 0.099 at 30 frames/s, 0.051 at
/// 60), so that a 60 frames/s video gets the same pull. With one view the tracker keeps eq. 3
/// ([`RegressionConfig::tracker`]): on `scripts/results.sh`'s one-view walk (1000 particles,
/// seeds 1-3) the pull cost every exemplar filter 20-37 % (the physics PF 44.3 → 60.1 mm, the
/// mocap APF 5 49.4 → 67.8), and the one-view stairs' physics PF 89.7 → 355.9. Across people
/// too (the one-view development walks CMU 02_01 and 16_11 of `scripts/cross-subject.sh`, the
/// physics PF, 1000 particles, seeds 1-3): 80.7 and 80.9 mm without the pull, 205.2 and 113.9
/// at 0.32 s, 177.1 and 191.6 at 1 s. With nothing else to hold it, one view's posture drifts.
pub const TRACKER_POSTURE_PULL_S: f64 = 0.32;

impl RegressionConfig {
    /// Checks every setting against its range; the error names it as `section.field`.
    pub fn validate(&self, section: &str) -> Result<(), body::OutOfBounds> {
        use body::bounds;
        bounds::within(&format!("{section}.w"), self.w, 0.0, 1.0)?;
        bounds::count(&format!("{section}.k"), self.k, 1, bounds::MAX_PARTICLES)?;
        bounds::positive(&format!("{section}.kernel_scale"), self.kernel_scale, 1e3)?;
        bounds::within(&format!("{section}.follow_share"), self.follow_share, 0.0, 1.0)?;
        bounds::within(&format!("{section}.switch_ratio"), self.switch_ratio, 1.0, 1e3)?;
        bounds::within(&format!("{section}.unfamiliar_distance"), self.unfamiliar_distance, 0.0, 1e6)?;
        bounds::within(&format!("{section}.unfamiliar_hold_share"), self.unfamiliar_hold_share, 0.0, 1.0)?;
        bounds::within(&format!("{section}.turn_carry"), self.turn_carry, 0.0, 1.0)?;
        bounds::within(&format!("{section}.posture_pull_s"), self.posture_pull_s, 0.0, 1e3)?;
        Ok(())
    }

    /// The settings of a tracker of `views` views: the paper's, with the fallback for unfamiliar
    /// poses ([`TRACKER_UNFAMILIAR_DISTANCE`], [`TRACKER_UNFAMILIAR_HOLD_SHARE`]), the turn
    /// carried on ([`TRACKER_TURN_CARRY`]) and, with several views, the query's own posture
    /// kept ([`TRACKER_POSTURE_PULL_S`]; with one view the images do not pin the posture down in
    /// depth, and the exemplars' is kept, as eq. 3 has it).
    pub fn tracker(views: usize) -> Self {
        RegressionConfig {
            unfamiliar_distance: TRACKER_UNFAMILIAR_DISTANCE,
            unfamiliar_hold_share: TRACKER_UNFAMILIAR_HOLD_SHARE,
            turn_carry: TRACKER_TURN_CARRY,
            posture_pull_s: if views > 1 { TRACKER_POSTURE_PULL_S } else { 0.0 },
            ..RegressionConfig::default()
        }
    }
}

impl Default for RegressionConfig {
    fn default() -> Self {
        RegressionConfig { w: 0.9, k: 8, kernel_scale: 0.5, mirror: false, follow_share: 0.3, switch_ratio: 1.5, unfamiliar_distance: 0.0, unfamiliar_hold_share: 0.0, turn_carry: 0.0, posture_pull_s: 0.0 }
    }
}

/// Pose features of `q` for a figure whose standing root height is `scale_m`.
fn pose_features(q: &Q, scale_m: f64) -> [f64; POSE_FEATURES] {
    let mut f = [0.0; POSE_FEATURES];
    f[0] = q[2] / scale_m;
    f[1] = q[4];
    f[2] = q[5];
    f[3..].copy_from_slice(&q[ROOT_DOF_COUNT..]);
    f
}

/// Velocity features of `qdot` at heading `heading` (rad) for a figure whose standing root height
/// is `scale_m`: root speeds in standing root heights per second.
fn velocity_features(heading: f64, qdot: &Q, scale_m: f64) -> [f64; VELOCITY_FEATURES] {
    let (s, c) = heading.sin_cos();
    let mut f = [0.0; VELOCITY_FEATURES];
    f[0] = (c * qdot[0] + s * qdot[1]) / scale_m;
    f[1] = (-s * qdot[0] + c * qdot[1]) / scale_m;
    f[2] = qdot[2] / scale_m;
    f[3..6].copy_from_slice(&qdot[3..6]);
    f[6..].copy_from_slice(&qdot[ROOT_DOF_COUNT..]);
    f
}

/// The next pose relative to the current one (see the module documentation), lengths in
/// standing root heights `scale_m`.
fn relative_next(current: &Q, next: &Q, scale_m: f64) -> Q {
    let (s, c) = current[3].sin_cos();
    let (dx, dy) = (next[0] - current[0], next[1] - current[1]);
    let mut out = *next;
    out[0] = (c * dx + s * dy) / scale_m;
    out[1] = (-s * dx + c * dy) / scale_m;
    out[2] = next[2] / scale_m;
    out[3] = next[3] - current[3];
    out
}

/// A pose in the units of a relative next pose for a figure whose standing root height is
/// `scale_m`: its root height in standing root heights, its root's horizontal position and
/// heading 0 (a relative next pose gives those as changes).
fn relative_own(q: &Q, scale_m: f64) -> Q {
    let mut own = *q;
    own[0] = 0.0;
    own[1] = 0.0;
    own[2] = q[2] / scale_m;
    own[3] = 0.0;
    own
}

/// A relative next pose put back into the global frame of `current`, for a figure whose
/// standing root height is `scale_m`.
fn absolute_next(current: &Q, relative: &Q, scale_m: f64) -> Q {
    let (s, c) = current[3].sin_cos();
    let mut out = *relative;
    out[0] = current[0] + scale_m * (c * relative[0] - s * relative[1]);
    out[1] = current[1] + scale_m * (s * relative[0] + c * relative[1]);
    out[2] = scale_m * relative[2];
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

/// Exemplars whose distances the search computes together: four f64 fill a vector register of
/// x86-64-v3 (AVX2).
const LANES: usize = 4;

/// Features, exemplar-major with `features` each, as blocks of [`LANES`] exemplars: entry
/// `b · features + f` holds feature f of exemplars `LANES · b ..`; the last block's missing
/// exemplars are zeros.
fn blocked(rows: &[f64], features: usize) -> Vec<[f64; LANES]> {
    let exemplars = rows.len() / features;
    let mut blocks = vec![[0.0; LANES]; exemplars.div_ceil(LANES) * features];
    for i in 0..exemplars {
        for f in 0..features {
            blocks[(i / LANES) * features + f][i % LANES] = rows[i * features + f];
        }
    }
    blocks
}

/// `|a − b|²` for each exemplar a of a block (`block[f]` holds feature f of each) and the query
/// b, summed over chunks of [`DISTANCE_CHUNK`] features; a lane whose sum exceeds its limit has
/// exceeded it (the partial sums only grow). None once every lane has.
#[inline]
fn lane_squared_distances(block: &[[f64; LANES]], query: &[f64], limits: [f64; LANES]) -> Option<[f64; LANES]> {
    let mut sums = [0.0; LANES];
    for (features, values) in block.chunks(DISTANCE_CHUNK).zip(query.chunks(DISTANCE_CHUNK)) {
        let mut chunk = [0.0; LANES];
        for (feature, y) in features.iter().zip(values) {
            for lane in 0..LANES {
                let d = feature[lane] - y;
                chunk[lane] += d * d;
            }
        }
        for lane in 0..LANES {
            sums[lane] += chunk[lane];
        }
        if (0..LANES).all(|lane| sums[lane] > limits[lane]) {
            return None;
        }
    }
    Some(sums)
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
    /// Whitened pose features by blocks of [`LANES`] exemplars, block-major then feature-major
    /// (the last block padded with zeros), for the search.
    pose_blocks: Vec<[f64; LANES]>,
    /// The velocity features so.
    velocity_blocks: Vec<[f64; LANES]>,
    /// Relative next poses.
    outputs: Vec<Q>,
    /// Each exemplar's own pose in the units of its relative next pose (root height in standing
    /// root heights, roll, pitch and joints in rad; the root's horizontal position and heading 0).
    currents: Vec<Q>,
    /// Frames left after each exemplar in its training motion (exemplars are stored in time
    /// order, so exemplar i's successor is i + 1 while this is positive).
    remaining: Vec<usize>,
    /// Each exemplar's yaw rate (heading change per second), rad/s.
    yaw_rates: Vec<f64>,
    /// Standing root height of the figure that follows the exemplars, m.
    follower_scale_m: f64,
    /// This database's number (its clones share it: they hold the same exemplars).
    id: u64,
}

/// Reusable buffers of a query.
#[derive(Clone, Debug, Default)]
pub struct QueryScratch {
    pose: Vec<f64>,
    velocity: Vec<f64>,
    best: Vec<(f64, usize)>,
    /// Where the next search starts: the previous query's nearest exemplar.
    start: usize,
    /// The last search's query, whose neighbours `best` still holds.
    last: Option<SearchKey>,
}

/// What a search's result depends on: a query equal to the last one (the copies of a resampled
/// particle share their state) is answered without searching again.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SearchKey {
    database: u64,
    q: Q,
    qdot: Q,
    min_remaining: usize,
    k: usize,
    w: f64,
}

/// Numbers each built database, for [`SearchKey`].
static DATABASES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

impl ExemplarDatabase {
    /// Exemplars from training motions (and their mirror images, if configured), each resampled
    /// to `1 / frame_s` frames per second (the rate the prior steps at), velocities by central
    /// differences, for `follower` to follow: lengths are compared and proposed in units of each
    /// figure's standing root height, so people of other sizes share exemplars. The training
    /// motions' ground is z = 0. (Estimating each training frame's ground from its lowest sole
    /// point was tried: it makes CMU 03_01's walk over obstacles look like level walking, whose
    /// exemplars then get matched, and 4-view tracking of 02_01 went from 36 to 84 mm.)
    pub fn build(motions: &[Motion], frame_s: f64, config: RegressionConfig, follower: &Figure) -> Result<Self, ControlError> {
        if !(frame_s > 0.0) {
            return Err(ControlError::Training(format!("frame duration {frame_s} s must be positive")));
        }
        let (mut pose_rows, mut velocity_rows, mut outputs, mut currents, mut remaining, mut yaw_rates) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for motion in motions {
            let motion = motion.resampled(1.0 / frame_s)?;
            let scale_m = motion.figure().dimensions().standing_root_height_m();
            let mirrored = if config.mirror { Some(motion.mirrored()) } else { None };
            for version in std::iter::once(&motion).chain(mirrored.as_ref()) {
                let frames = version.frames();
                let count = frames.len().saturating_sub(1);
                for f in 0..count {
                    let (q, qdot) = (frames[f], version.velocity(f));
                    pose_rows.push(pose_features(&q, scale_m).to_vec());
                    velocity_rows.push(velocity_features(q[3], &qdot, scale_m).to_vec());
                    yaw_rates.push(qdot[3]);
                    outputs.push(relative_next(&q, &frames[f + 1], scale_m));
                    currents.push(relative_own(&q, scale_m));
                    remaining.push(count - 1 - f);
                }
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
        let follower_scale_m = follower.dimensions().standing_root_height_m();
        let id = DATABASES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let (pose_blocks, velocity_blocks) = (blocked(&poses, POSE_FEATURES), blocked(&velocities, VELOCITY_FEATURES));
        Ok(ExemplarDatabase { config, frame_s, pose_whitening, velocity_whitening, pose_blocks, velocity_blocks, outputs, currents, remaining, yaw_rates, follower_scale_m, id })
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
        self.pose_whitening.apply(&pose_features(q, self.follower_scale_m), &mut scratch.pose);
        self.velocity_whitening.apply(&velocity_features(q[3], qdot, self.follower_scale_m), &mut scratch.velocity);
    }

    /// The distance of eq. 4 from the whitened query to exemplar `i`.
    fn distance(&self, i: usize, pose: &[f64], velocity: &[f64]) -> f64 {
        self.block_distances(i / LANES, pose, velocity, f64::INFINITY).map_or(f64::INFINITY, |d| d[i % LANES])
    }

    /// The k nearest exemplars to a dynamic pose: (distance, index), nearest first.
    pub fn neighbours(&self, q: &Q, qdot: &Q, scratch: &mut QueryScratch) -> Vec<(f64, usize)> {
        self.search(q, qdot, 0, scratch);
        scratch.best.clone()
    }

    /// The k-nearest-neighbour search over the exemplars with at least `min_remaining` frames
    /// after them in their motion, leaving its result in `scratch.best`.
    fn search(&self, q: &Q, qdot: &Q, min_remaining: usize, scratch: &mut QueryScratch) {
        let key = SearchKey { database: self.id, q: *q, qdot: *qdot, min_remaining, k: self.config.k, w: self.config.w };
        if scratch.last == Some(key) {
            return;
        }
        scratch.last = Some(key);
        self.whiten_query(q, qdot, scratch);
        let k = self.config.k.min(self.len());
        let QueryScratch { pose, velocity, best, start, .. } = scratch;
        best.clear();
        // Queries in a row are alike (one worker's particles), and training motions are stored
        // in time order: from the last query's nearest exemplar, the bound tightens at once.
        let blocks = self.len().div_ceil(LANES);
        let start_block = (*start / LANES).min(blocks);
        for b in (start_block..blocks).chain(0..start_block) {
            let bound = if best.len() == k { best[k - 1].0 } else { f64::INFINITY };
            let Some(distances) = self.block_distances(b, pose, velocity, bound) else {
                continue;
            };
            for (lane, d) in distances.into_iter().enumerate() {
                let i = b * LANES + lane;
                if i >= self.len() || self.remaining[i] < min_remaining {
                    continue;
                }
                let bound = if best.len() == k { best[k - 1].0 } else { f64::INFINITY };
                if d < bound {
                    let at = best.partition_point(|(b, _)| *b <= d);
                    best.insert(at, (d, i));
                    best.truncate(k);
                }
            }
        }
        *start = best.first().map_or(0, |&(_, i)| i);
    }

    /// The distances of eq. 4 from the whitened query to the exemplars of block `b`, computed
    /// together (each lane the same operations in the same order as on its own), infinity for
    /// one certain to exceed `bound`; None when every one is.
    fn block_distances(&self, b: usize, pose: &[f64], velocity: &[f64], bound: f64) -> Option<[f64; LANES]> {
        let w = self.config.w;
        let pose_limit = if w > 0.0 { (bound / w).powi(2) } else { f64::INFINITY };
        let pose_squared = lane_squared_distances(&self.pose_blocks[b * POSE_FEATURES..(b + 1) * POSE_FEATURES], pose, [pose_limit; LANES])?;
        let mut pose_part = [f64::INFINITY; LANES];
        let mut velocity_limit = [f64::NEG_INFINITY; LANES];
        for lane in 0..LANES {
            let part = w * pose_squared[lane].sqrt();
            if pose_squared[lane] <= pose_limit && part <= bound {
                pose_part[lane] = part;
                velocity_limit[lane] = if w < 1.0 { ((bound - part) / (1.0 - w)).powi(2) } else { f64::INFINITY };
            }
        }
        let velocity_squared = lane_squared_distances(&self.velocity_blocks[b * VELOCITY_FEATURES..(b + 1) * VELOCITY_FEATURES], velocity, velocity_limit)?;
        Some(std::array::from_fn(|lane| if velocity_squared[lane] <= velocity_limit[lane] { pose_part[lane] + (1.0 - w) * velocity_squared[lane].sqrt() } else { f64::INFINITY }))
    }

    /// The desired next pose q_d for a dynamic pose (eq. 3), in its global frame, for a figure
    /// whose ground is at height `ground_m` (the training motions' is at z = 0): the root height
    /// is taken above that ground, and q_d put back on it, so that a walk up a step is matched to
    /// level walking.
    pub fn predict(&self, q: &Q, qdot: &Q, ground_m: f64, scratch: &mut QueryScratch) -> Q {
        let level = lowered(q, ground_m);
        self.search(&level, qdot, 0, scratch);
        self.blend(&level, qdot, ground_m, scratch)
    }

    /// The kernel blend (eq. 3) of the last search's neighbours, for the level query `level`.
    fn blend(&self, level: &Q, qdot: &Q, ground_m: f64, scratch: &QueryScratch) -> Q {
        let neighbours = &scratch.best;
        let sigma = (self.config.kernel_scale * neighbours.last().map_or(1.0, |n| n.0)).max(1e-12);
        let weight = |d: f64| (-(d * d) / (2.0 * sigma * sigma)).exp();
        let total: f64 = neighbours.iter().map(|(d, _)| weight(*d)).sum();
        let (mut relative, mut current, mut yaw_rate) = ([0.0; DOF_COUNT], [0.0; DOF_COUNT], 0.0);
        for (n, (d, i)) in neighbours.iter().enumerate() {
            // A kernel so narrow that every weight underflows leaves the nearest exemplar alone.
            let w = if total > 0.0 { weight(*d) / total } else { f64::from(n == 0) };
            for ((slot, own), (value, was)) in relative.iter_mut().zip(current.iter_mut()).zip(self.outputs[*i].iter().zip(&self.currents[*i])) {
                *slot += w * value;
                *own += w * was;
            }
            yaw_rate += w * self.yaw_rates[*i];
        }
        self.placed(level, &relative, &current, qdot[3] - yaw_rate, ground_m)
    }

    /// The desired next pose of a figure that follows one exemplar through time (the active
    /// policy's q_d, beyond eq. 3): the exemplar one frame after the one followed last (`cursor`)
    /// is followed while its distance (eq. 4) is at most [`RegressionConfig::switch_ratio`] times
    /// the nearest exemplar's, otherwise the nearest of those with at least
    /// [`FOLLOWED_FRAMES_AFTER_A_JUMP`] frames after them is (an exemplar at the end of its
    /// motion would be a dead end, where the body stands still); q_d is its next pose, put in the query's
    /// frame as [`ExemplarDatabase::predict`] does. `cursor` is None at the start and is updated.
    ///
    /// Why: the kernel blend of eq. 3 is memoryless. Once the simulated body is slightly off the
    /// training poses, the blend of several neighbours' next poses is a pose the body is nearly
    /// in, the controller reaches it, and the next query finds the same neighbours: the walk
    /// stalls at a fixed point (measured on CMU 16_11: 2.1 of 4.3 m in 4 s). A followed exemplar
    /// moves on one frame every frame, whether the body keeps up or not, as the capture itself
    /// does when it is the desired pose (which replays every walk tried).
    pub fn follow(&self, q: &Q, qdot: &Q, ground_m: f64, cursor: &mut Option<usize>, scratch: &mut QueryScratch) -> Q {
        let level = lowered(q, ground_m);
        self.search_followable(&level, qdot, scratch);
        self.followed(&level, qdot, ground_m, cursor, scratch)
    }

    /// The search of [`Self::follow`]: over the exemplars with frames enough after them, or all
    /// when every training motion is shorter than that.
    fn search_followable(&self, level: &Q, qdot: &Q, scratch: &mut QueryScratch) {
        self.search(level, qdot, FOLLOWED_FRAMES_AFTER_A_JUMP, scratch);
        if scratch.best.is_empty() {
            self.search(level, qdot, 0, scratch);
        }
    }

    /// The followed exemplar's next pose after [`Self::search_followable`]; updates `cursor`.
    fn followed(&self, level: &Q, qdot: &Q, ground_m: f64, cursor: &mut Option<usize>, scratch: &QueryScratch) -> Q {
        let (nearest_distance, nearest) = scratch.best.first().copied().unwrap_or((0.0, 0));
        let successor = cursor.filter(|&c| self.remaining.get(c).is_some_and(|&left| left > 0)).map(|c| c + 1);
        let followed = match successor {
            Some(next) if self.distance(next, &scratch.pose, &scratch.velocity) <= self.config.switch_ratio * nearest_distance => next,
            _ => nearest,
        };
        *cursor = Some(followed);
        self.placed(level, &self.outputs[followed], &self.currents[followed], qdot[3] - self.yaw_rates[followed], ground_m)
    }

    /// The active policy's desired next pose: with probability [`RegressionConfig::follow_share`]
    /// the followed exemplar's ([`Self::follow`], which reads and updates `cursor`), otherwise
    /// [`Self::propose_blend`] (after which nothing is followed: `cursor` is reset);
    /// for a pose unlike every exemplar ([`RegressionConfig::unfamiliar_distance`]), with
    /// probability [`RegressionConfig::unfamiliar_hold_share`], the pose itself (and nothing is
    /// followed).
    ///
    /// Why a mixture: followed exemplars replay walks the blend stalls on, but under the filter's
    /// noise a particle that always follows is pulled back to its exemplar's trajectory whatever
    /// the images say. Chosen on CMU 02_01 (4 views, 250 particles, the priors trained on subjects
    /// 3, 16 and 131 and the figure the person's own), seeds 1 and 2: shares 0, 0.1, 0.3, 0.5 and 1
    /// gave 49.9/45.6, 44.3/44.9, 43.2/42.0, 45.7/45.8 and 81.6 mm; reported on other subjects in
    /// the README.
    pub fn propose(&self, q: &Q, qdot: &Q, ground_m: f64, cursor: &mut Option<usize>, rng: &mut impl Rng, scratch: &mut QueryScratch) -> Q {
        let share = self.config.follow_share;
        let follow = share >= 1.0 || (share > 0.0 && rng.gen_bool(share));
        if !follow {
            *cursor = None;
            return self.propose_blend(q, qdot, ground_m, rng, scratch);
        }
        let level = lowered(q, ground_m);
        self.search_followable(&level, qdot, scratch);
        if self.holds_unfamiliar(scratch, rng) {
            *cursor = None;
            return *q;
        }
        self.followed(&level, qdot, ground_m, cursor, scratch)
    }

    /// The kinematic prior's next pose: the kernel blend ([`Self::predict`]), or for a pose
    /// unlike every exemplar, with probability [`RegressionConfig::unfamiliar_hold_share`], the
    /// pose itself.
    pub fn propose_blend(&self, q: &Q, qdot: &Q, ground_m: f64, rng: &mut impl Rng, scratch: &mut QueryScratch) -> Q {
        let level = lowered(q, ground_m);
        self.search(&level, qdot, 0, scratch);
        if self.holds_unfamiliar(scratch, rng) {
            return *q;
        }
        self.blend(&level, qdot, ground_m, scratch)
    }

    /// Whether the last search's nearest exemplar is farther than
    /// [`RegressionConfig::unfamiliar_distance`] (never when that is 0) and the draw, made only
    /// then (so that familiar poses draw nothing), holds it.
    fn holds_unfamiliar(&self, scratch: &QueryScratch, rng: &mut impl Rng) -> bool {
        let threshold = self.config.unfamiliar_distance;
        let unfamiliar = threshold > 0.0 && scratch.best.first().is_some_and(|&(d, _)| d > threshold);
        unfamiliar && rng.gen_bool(self.config.unfamiliar_hold_share)
    }

    /// A relative next pose of exemplars whose own pose was `current` (both
    /// [`Self::currents`]' units) put in the frame of the level query `level` and back on
    /// `ground_m`, its absolute DOFs pulled towards the exemplars' over a frame
    /// ([`RegressionConfig::posture_pull_s`]), turning by
    /// [`RegressionConfig::turn_carry`] of `extra_yaw_rate` (rad/s, the query's yaw rate beyond
    /// the exemplars') more than the exemplars do.
    fn placed(&self, level: &Q, relative: &Q, current: &Q, extra_yaw_rate: f64, ground_m: f64) -> Q {
        let mut relative = *relative;
        let own = relative_own(level, self.follower_scale_m);
        let tau = self.config.posture_pull_s;
        let drift = if tau > 0.0 { (-self.frame_s / tau).exp() } else { 0.0 };
        // Root height, roll, pitch and the joints: the DOFs an exemplar gives absolutely.
        for d in (2..DOF_COUNT).filter(|&d| d != 3) {
            relative[d] += drift * (own[d] - current[d]);
        }
        relative[3] += self.config.turn_carry * extra_yaw_rate * self.frame_s;
        let mut next = absolute_next(level, &relative, self.follower_scale_m);
        next[2] += ground_m;
        next
    }
}

/// `q` with its root height taken above `ground_m`.
fn lowered(q: &Q, ground_m: f64) -> Q {
    let mut level = *q;
    level[2] -= ground_m;
    level
}
