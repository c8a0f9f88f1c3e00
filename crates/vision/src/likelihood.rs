//! The silhouette likelihood (§3.3 of the paper, after Balan et al. 2005/2007 and the HumanEva
//! baseline trackers).
//!
//! Per view, with M the figure's silhouette and S the observed one at the working resolution,
//! the bidirectional cost is `(1 − α) |M ∖ S| / |M| + α |S ∖ M| / |S|`: the share of the model
//! the observation does not explain and the share of the observation the model does not cover,
//! equally weighted (α = 0.5, as in Balan et al.). The observation is anti-aliased: downscaling
//! keeps how much of each working pixel's block is foreground, as three masks (more than 1/4,
//! 1/2, 3/4 of it), and the cost is the mean of the costs against them. A binary downscale
//! would bias thin limbs and boundaries by up to half a working pixel, so that poses a few
//! degrees off could score better than the truth. Over views,
//! `log p(I | q) = −Σ_views cost / T` with temperature T ([`LikelihoodConfig::temperature`]).
//! A dynamic pose is scored on two frames (eq. 10): `log p(I_f | q) + log p(I_f+1 | q + Δt·q̇)`,
//! with Δt the actual time between those frames. When the sequence has detected keypoints, each
//! view's cost also gets [`LikelihoodConfig::keypoint_weight`] times its keypoint cost
//! ([`crate::keypoint_cost`]).

use crate::camera::Camera;
use crate::keypoint_likelihood::{keypoint_cost, DetectedMarkers};
use crate::{Keypoint, MARKER_KEYPOINTS};
use nalgebra::Vector3;
use crate::mask::Mask;
use crate::raster::{render_placed, PlacedShapes};
use body::{Figure, Q};
use rayon::prelude::*;

/// Settings of the likelihood.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LikelihoodConfig {
    /// Weight α of the observation-not-covered term (1 − α for model-not-explained).
    pub alpha: f64,
    /// Temperature T of `log p = −Σ cost / T`. 0.05 makes a 1 % change of the summed cost change
    /// the log-likelihood by 0.2.
    pub temperature: f64,
    /// Working resolution: images are downscaled by this factor along each side (2: 640×480
    /// becomes 320×240, a quarter of the pixels). At 4 (160×120) a limb is 2-3 pixels wide and
    /// the likelihood cannot tell a 5° twist of a shoulder from the truth in some views. A
    /// tracker's default is [`downscale_for`] its images (2 for 640×480, 4 for 1080×1920).
    pub downscale: u32,
    /// Weight of a view's keypoint cost (in [0, 1), see `keypoint_likelihood`) added to its
    /// silhouette cost (in [0, 1]), for sequences with keypoints; 0 ignores them. At 1 a view's
    /// keypoints count as much as its silhouette. 0.5 by default: of 0, 0.5 and 1, the weight
    /// with the lowest error on a development walk over three priors in 4 views and 1
    /// (`scripts/keypoints.sh`).
    pub keypoint_weight: f64,
    /// Scale σ of the keypoint cost, full-resolution px: a marker σ from its detection costs half
    /// an outlier. 10 px is about BlazePose's accuracy on the demo's 1920-px-tall views (1-2 %
    /// of a body 700-900 px tall).
    pub keypoint_scale_px: f64,
    /// The first this many layers of each frame, never its last (so the particle filter, with
    /// one layer, is never coarse), are weighed at twice `downscale`: a quarter of the pixels, so
    /// fewer rows to fill and compare, for the same outlines (the coupled likelihood 37 % cheaper,
    /// see the README's benchmarks). 0: every layer at `downscale`. 1 by default, chosen on the
    /// development walks CMU 02_01 and 16_11 (cross-subject, 4 views, 250 particles, seeds 1-3;
    /// mm from the truth, 16_11 / 02_01) among 0, 1 and 2: the physics APF 3 59.4 / 45.9, 52.3 /
    /// 46.6 and 57.3 / 46.0; the mocap APF 5 92.0 / 44.7, 91.2 / 45.0 and 76.2 ± 17.4 / 45.4; the
    /// smooth APF 5 94.4 / 94.1, 88.4 / 87.3 and 84.3 / 88.9. One coarse layer is better or level
    /// for every method; two is better still for the APF 5 methods (the mocap prior's 16_11 by
    /// one seed of three) but worse for the physics APF 3.
    pub coarse_layers: usize,
}

impl LikelihoodConfig {
    /// Checks the settings: α in [0, 1], a temperature above 0 (at most 1000), a downscale of 1
    /// to [`body::bounds::MAX_DOWNSCALE`], at most [`body::bounds::MAX_LAYERS`] coarse layers;
    /// errors name the field under `section`.
    pub fn validate(&self, section: &str) -> Result<(), body::OutOfBounds> {
        use body::bounds;
        bounds::within(&format!("{section}.alpha"), self.alpha, 0.0, 1.0)?;
        bounds::positive(&format!("{section}.temperature"), self.temperature, 1000.0)?;
        bounds::count(&format!("{section}.downscale"), self.downscale as usize, 1, bounds::MAX_DOWNSCALE as usize)?;
        bounds::within(&format!("{section}.keypoint_weight"), self.keypoint_weight, 0.0, 1000.0)?;
        bounds::positive(&format!("{section}.keypoint_scale_px"), self.keypoint_scale_px, 10_000.0)?;
        bounds::count(&format!("{section}.coarse_layers"), self.coarse_layers, 0, bounds::MAX_LAYERS)?;
        Ok(())
    }
}

/// The larger side of the working images a default downscale aims at, px: the 320×240 at which
/// the likelihood's settings were chosen (640×480 halved) has a larger side of 320, and any
/// image up to 480 px on its larger side is worked on at full resolution or halved alike.
pub const WORKING_SIDE_PX: u32 = 480;

/// The default downscale for images whose larger side is `largest_side_px`: the smallest whole
/// factor that brings that side to [`WORKING_SIDE_PX`] or less (640 → 2, 1280 → 3, 1920 → 4;
/// 480 or less → 1).
pub fn downscale_for(largest_side_px: u32) -> u32 {
    largest_side_px.div_ceil(WORKING_SIDE_PX).max(1)
}

impl Default for LikelihoodConfig {
    fn default() -> Self {
        LikelihoodConfig { alpha: 0.5, temperature: 0.05, downscale: 2, keypoint_weight: 0.5, keypoint_scale_px: 10.0, coarse_layers: 1 }
    }
}

/// Coverage levels of the anti-aliased observation.
pub const COVERAGE_LEVELS: [f64; 3] = [0.25, 0.5, 0.75];

/// The observed silhouettes of one frame at the working resolution: per view, one mask per
/// [`COVERAGE_LEVELS`] entry.
#[derive(Clone, Debug)]
pub struct Observation {
    levels: Vec<Vec<Mask>>,
    counts: Vec<Vec<u32>>,
    /// Per view, the detected keypoints' markers at the working resolution (None: none detected).
    keypoints: Vec<Option<DetectedMarkers>>,
}

impl Observation {
    /// An observation from full-resolution masks, one per view, downscaled by `factor`.
    pub fn from_full_resolution(masks: &[Mask], factor: u32) -> Self {
        let levels: Vec<Vec<Mask>> = masks.par_iter().map(|m| m.coverage_levels(factor, &COVERAGE_LEVELS)).collect();
        let counts = levels.iter().map(|view| view.iter().map(Mask::count).collect()).collect();
        let keypoints = vec![None; masks.len()];
        Observation { levels, counts, keypoints }
    }

    /// The observation with each view's detected keypoints (full-resolution pixels; None for a
    /// view where no person was found), for images downscaled by `factor`.
    pub fn with_keypoints(mut self, keypoints: &[Option<&Vec<Keypoint>>], factor: u32) -> Self {
        self.keypoints = keypoints.iter().map(|k| k.map(|k| DetectedMarkers::new(k, factor))).collect();
        self
    }

    /// The half-coverage mask of every view.
    pub fn masks(&self) -> Vec<&Mask> {
        self.levels.iter().map(|view| &view[1]).collect()
    }
}

/// The likelihood of poses given observations in calibrated views.
#[derive(Clone, Debug)]
pub struct SilhouetteLikelihood {
    cameras: Vec<Camera>,
    config: LikelihoodConfig,
}

/// Per-thread buffers of [`SilhouetteLikelihood`].
pub struct LikelihoodScratch {
    model: Vec<Mask>,
    /// The pose's shapes, placed once for all views.
    shapes: PlacedShapes,
    costs: Vec<f64>,
    /// The figure's markers (all of them), then those of [`MARKER_KEYPOINTS`], m.
    markers: Vec<Vector3<f64>>,
    keypoint_markers: Vec<Vector3<f64>>,
}

impl SilhouetteLikelihood {
    /// The likelihood for full-resolution `cameras`.
    pub fn new(cameras: &[Camera], config: LikelihoodConfig) -> Self {
        SilhouetteLikelihood { cameras: cameras.iter().map(|c| c.downscaled(config.downscale)).collect(), config }
    }

    /// The observation of full-resolution `masks` (one per view) at this likelihood's working
    /// resolution, with each view's detected keypoints (full-resolution pixels) when given: the
    /// one place the observation's downscale is chosen, so that it is the cameras'.
    pub fn observe(&self, masks: &[Mask], keypoints: Option<&[Option<&Vec<Keypoint>>]>) -> Observation {
        let observation = Observation::from_full_resolution(masks, self.config.downscale);
        match keypoints {
            Some(keypoints) => observation.with_keypoints(keypoints, self.config.downscale),
            None => observation,
        }
    }

    /// The likelihood for full-resolution `cameras` at twice this one's downscale: that of the
    /// first [`LikelihoodConfig::coarse_layers`] annealing layers.
    pub fn coarse(&self, cameras: &[Camera]) -> Self {
        SilhouetteLikelihood::new(cameras, LikelihoodConfig { downscale: 2 * self.config.downscale, ..self.config })
    }

    /// The working-resolution cameras.
    pub fn cameras(&self) -> &[Camera] {
        &self.cameras
    }

    /// The settings.
    pub fn config(&self) -> &LikelihoodConfig {
        &self.config
    }

    /// Buffers for one thread.
    pub fn scratch(&self) -> LikelihoodScratch {
        LikelihoodScratch {
            model: self.cameras.iter().map(|c| Mask::new(c.width, c.height)).collect(),
            shapes: PlacedShapes::default(),
            costs: vec![0.0; self.cameras.len()],
            markers: vec![Vector3::zeros(); body::markers::MARKER_COUNT],
            keypoint_markers: Vec::with_capacity(MARKER_KEYPOINTS.len()),
        }
    }

    /// The bidirectional cost of `q` in every view, written into `costs`.
    pub fn view_costs(&self, figure: &Figure, q: &Q, observation: &Observation, scratch: &mut LikelihoodScratch, costs: &mut [f64]) {
        let frames = figure.forward(q);
        let alpha = self.config.alpha;
        let keypoints = self.config.keypoint_weight > 0.0 && observation.keypoints.iter().any(Option::is_some);
        if keypoints {
            figure.marker_positions_into(&frames, &mut scratch.markers);
            scratch.keypoint_markers.clear();
            scratch.keypoint_markers.extend(MARKER_KEYPOINTS.iter().map(|(name, _)| scratch.markers[body::markers::marker_index(name).expect("a figure marker")]));
        }
        scratch.shapes.place(figure, &frames);
        for (v, camera) in self.cameras.iter().enumerate() {
            let model = &mut scratch.model[v];
            render_placed(&scratch.shapes, camera, model);
            let levels: [&Mask; COVERAGE_LEVELS.len()] = std::array::from_fn(|l| &observation.levels[v][l]);
            let (model_count, overlaps) = model.take_count_and_overlaps(levels);
            let mut cost = 0.0;
            for (&both, &observed) in overlaps.iter().zip(&observation.counts[v]) {
                let unexplained = if model_count == 0 { 1.0 } else { (model_count - both) as f64 / model_count as f64 };
                let uncovered = if observed == 0 { 0.0 } else { (observed - both) as f64 / observed as f64 };
                cost += (1.0 - alpha) * unexplained + alpha * uncovered;
            }
            costs[v] = cost / COVERAGE_LEVELS.len() as f64;
            if let (true, Some(detected)) = (keypoints, &observation.keypoints[v]) {
                let sigma = self.config.keypoint_scale_px / self.config.downscale as f64;
                costs[v] += self.config.keypoint_weight * keypoint_cost(camera, &scratch.keypoint_markers, detected, sigma);
            }
        }
    }

    /// `log p(I | q)` over all views.
    pub fn log_likelihood(&self, figure: &Figure, q: &Q, observation: &Observation, scratch: &mut LikelihoodScratch) -> f64 {
        let mut costs = std::mem::take(&mut scratch.costs);
        self.view_costs(figure, q, observation, scratch, &mut costs);
        let total: f64 = costs.iter().sum();
        scratch.costs = costs;
        -total / self.config.temperature
    }

    /// The coupled likelihood of a dynamic pose (eq. 10) on frames f and f+1, `dt_s` apart.
    #[allow(clippy::too_many_arguments)] // eq. 10's inputs: the pose, both frames, the gap
    pub fn coupled_log_likelihood(
        &self,
        figure: &Figure,
        q: &Q,
        qdot: &Q,
        dt_s: f64,
        current: &Observation,
        next: &Observation,
        scratch: &mut LikelihoodScratch,
    ) -> f64 {
        let predicted: Q = std::array::from_fn(|d| q[d] + dt_s * qdot[d]);
        self.log_likelihood(figure, q, current, scratch) + self.log_likelihood(figure, &predicted, next, scratch)
    }
}
