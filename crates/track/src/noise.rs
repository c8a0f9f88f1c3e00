//! The noise model (§3.4, footnote 7): per-DOF standard deviations set from training data, as a
//! high quantile (95 %) of the per-frame difference between a prior's deterministic prediction
//! and the truth, so that the noise covers what the prior gets wrong. The physics prior splits
//! that variance between the desired pose (Σ_d, Algorithm 1 line 5) and the simulated state
//! (Σ_s, line 10) by ρ: `σ_d² = ρ σ²`, `σ_s² = (1 − ρ) σ²`.
//!
//! The errors are measured in sample, with the kernel regression of eq. 3 for both exemplar
//! priors. Measured out of sample (each training motion predicted by the others' exemplars, the
//! physics prior's by the followed exemplar): across people the per-frame "error" is mostly a
//! constant difference of style (σ of 0.5-1.9 rad on the arms and legs, 0.2 m on the root
//! height), and tracking CMU 02_01 in 4 views trained on subjects 3, 16 and 131 went from 94 to
//! 327 mm (physics) and from 72 to 151 mm (mocap, APF 5).

use crate::MotionModel;
use body::{DOF_COUNT, Q};
use control::QueryScratch;
use mocap::Motion;

/// Quantile of the prediction errors taken as the standard deviation.
pub const NOISE_QUANTILE: f64 = 0.95;

/// Smallest standard deviation of any DOF per frame (m or rad), so that no DOF is frozen.
pub const MIN_SIGMA: f64 = 0.002;

/// Standard deviations used without training data: 3 cm for the root translation, 0.06 rad
/// for every angle, per 1/30 s frame.
pub fn default_sigma() -> Q {
    std::array::from_fn(|d| if d < 3 { 0.03 } else { 0.06 })
}

/// Per-DOF standard deviations of the per-frame error of `model`'s expected next pose
/// ([`MotionModel::expected`]) on `motions` at `frame_s` steps (the velocity is the backward
/// difference).
pub fn sigma_from_training(model: &MotionModel, motions: &[Motion], frame_s: f64) -> Q {
    let mut errors: Vec<Vec<f64>> = vec![Vec::new(); DOF_COUNT];
    let mut scratch = QueryScratch::default();
    for motion in motions {
        let Ok(motion) = motion.resampled(1.0 / frame_s) else { continue };
        let frames = motion.frames();
        for f in 1..frames.len().saturating_sub(1) {
            let (previous, q, next) = (&frames[f - 1], &frames[f], &frames[f + 1]);
            let qdot: Q = std::array::from_fn(|d| (q[d] - previous[d]) / frame_s);
            // The training motions are on level ground at z = 0.
            let predicted = model.expected(q, &qdot, frame_s, 0.0, &mut scratch);
            for d in 0..DOF_COUNT {
                errors[d].push((next[d] - predicted[d]).abs());
            }
        }
    }
    std::array::from_fn(|d| {
        let e = &mut errors[d];
        if e.is_empty() {
            return default_sigma()[d];
        }
        e.sort_by(|a, b| a.total_cmp(b));
        e[((e.len() - 1) as f64 * NOISE_QUANTILE).round() as usize].max(MIN_SIGMA)
    })
}
