//! The prediction experiment of the paper's §4.2 (Fig. 8-9): from ground-truth dynamic poses of
//! test motions, predict h seconds ahead with five deterministic priors (Σ = 0) and measure the
//! 15-marker error against the truth at t + h.
//!
//! Priors: every [`Prior`] with its tracking step ([`MotionModel::rollout`]), labelled `none`
//! (eq. 1: the pose stays), `constvel` (eq. 2: `q + h q̇`), `mocap` (eq. 11: the exemplar
//! regression iterated, the root translation held), `active` and `passive` (the simulation with
//! the active policy held, or with no actuation). Everything steps at
//! [`PREDICTION_STEP_S`]; horizons are rounded to whole steps. The noise experiment adds
//! Gaussian noise of a given standard deviation (m for the root translation, rad for angles, and
//! per second for velocities) to the initial dynamic pose before predicting at one horizon.

use crate::ExperimentError;
use eval::metrics::{marker_errors_mm, mean_std};
use control::{ExemplarDatabase, RegressionConfig};
use mocap::Motion;
use physics::{PhysicsModel, Scene, State};
use rand::SeedableRng;
use body::random::gaussian;
use track::{Filter, MotionModel, Prior, TrackConfig};

/// Step of every prior in the experiment, s (0.05 s horizons are 3 steps).
pub const PREDICTION_STEP_S: f64 = 1.0 / 60.0;

/// Errors of one prior.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PriorErrors {
    /// Pelvis-relative error per horizon, mm.
    pub rel_mm: Vec<f64>,
    /// Absolute error per horizon, mm.
    pub abs_mm: Vec<f64>,
    /// Mean over horizons, mm.
    pub rel_mean_mm: f64,
    /// Mean over horizons, mm.
    pub abs_mean_mm: f64,
}

/// The noise experiment's result for one prior.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct NoiseErrors {
    /// Relative error per noise level, mm.
    pub rel_mm: Vec<f64>,
    /// Absolute error per noise level, mm.
    pub abs_mm: Vec<f64>,
}

/// The experiment's results.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PredictionReport {
    /// Horizons, s.
    pub horizons_s: Vec<f64>,
    /// Per prior.
    pub priors: std::collections::BTreeMap<String, PriorErrors>,
    /// The noise experiment at `noise.horizon_s`.
    pub noise: NoiseReport,
    /// Start frames used.
    pub starts: usize,
    /// Error at the longest horizon against the gait phase of the start (Fig. 8).
    pub gait_phase: GaitPhaseReport,
}

/// Error against gait phase: the phase of a start is its place between two consecutive peaks of
/// left-hip flexion (0 at a peak, about the left heel strike); starts outside a full cycle are
/// left out.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GaitPhaseReport {
    /// Horizon, s.
    pub horizon_s: f64,
    /// Centres of the phase bins.
    pub phases: Vec<f64>,
    /// Mean pelvis-relative error per bin for every prior, mm (NaN for an empty bin).
    pub rel_mm: std::collections::BTreeMap<String, Vec<f64>>,
}

/// Bins of the gait-phase analysis.
const PHASE_BINS: usize = 10;

/// Gait phase (0-1) of every frame of a motion, from the peaks of left-hip flexion at least
/// 0.5 s apart; None outside a full cycle.
fn gait_phases(motion: &Motion) -> Vec<Option<f64>> {
    let hip = body::skeleton::dof_index("lhip_y").unwrap_or(23);
    let frames = motion.frames();
    let gap = (0.5 * motion.fps()) as usize;
    let mut peaks: Vec<usize> = Vec::new();
    for f in 1..frames.len().saturating_sub(1) {
        let window = f.saturating_sub(gap)..(f + gap + 1).min(frames.len());
        if window.clone().all(|g| frames[g][hip] >= frames[f][hip]) && peaks.last().is_none_or(|&p| f - p >= gap) {
            peaks.push(f);
        }
    }
    let mut phases = vec![None; frames.len()];
    for w in peaks.windows(2) {
        for (f, slot) in phases.iter_mut().enumerate().take(w[1]).skip(w[0]) {
            *slot = Some((f - w[0]) as f64 / (w[1] - w[0]) as f64);
        }
    }
    phases
}

/// The noise experiment.
#[derive(Clone, Debug, serde::Serialize)]
pub struct NoiseReport {
    /// Horizon, s.
    pub horizon_s: f64,
    /// Noise standard deviations.
    pub levels: Vec<f64>,
    /// Per prior.
    pub priors: std::collections::BTreeMap<String, NoiseErrors>,
}

/// Settings of the experiment.
#[derive(Clone, Debug)]
pub struct PredictionOptions {
    /// Horizons, s.
    pub horizons_s: Vec<f64>,
    /// Noise levels for the noise experiment.
    pub noise_levels: Vec<f64>,
    /// Horizon of the noise experiment, s.
    pub noise_horizon_s: f64,
    /// Take every n-th frame (at the step rate) of the test motions as a start.
    pub start_stride: usize,
    /// Whether the figure stands on the sole learned from the training motions
    /// ([`mocap::with_learned_sole`]) instead of its foot boxes' flat bottoms.
    pub learn_sole: bool,
    /// The tracker's settings whose `regression`, `controller`, `physics` and `learn_sole` the
    /// priors take (None: the paper's regression, [`RegressionConfig::default`], and the
    /// defaults).
    pub settings: Option<TrackConfig>,
}

impl Default for PredictionOptions {
    fn default() -> Self {
        PredictionOptions {
            horizons_s: (1..=10).map(|k| 0.05 * k as f64).collect(),
            noise_levels: vec![0.0, 0.01, 0.02, 0.04, 0.08],
            noise_horizon_s: 0.25,
            start_stride: 10,
            learn_sole: false,
            settings: None,
        }
    }
}

/// The label of a prior in the experiment's reports: the smooth prior predicts no motion, and
/// the physics prior is run with its active policy held.
pub fn label(prior: Prior) -> &'static str {
    match prior {
        Prior::Smooth => "none",
        Prior::ConstVel => "constvel",
        Prior::Mocap => "mocap",
        Prior::Physics => "active",
        Prior::Passive => "passive",
    }
}

/// Seed of the exemplar proposal's random choices in every rollout of the physics prior.
const ROLLOUT_SEED: u64 = 1;

struct Predictor {
    database: ExemplarDatabase,
    model: PhysicsModel,
    scene: Scene,
    /// The settings each prior runs with but for the prior itself.
    settings: TrackConfig,
}

impl Predictor {
    /// Poses at every step up to `steps` ahead with one prior, from `start`.
    fn predict(&self, prior: Prior, start: &State, steps: usize) -> Result<Vec<body::Q>, ExperimentError> {
        let config = TrackConfig { prior, filter: Filter::Pf, ..self.settings.clone() };
        let motion = MotionModel::new(&config, self.model.figure(), &self.scene, Some(&self.database))?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(ROLLOUT_SEED);
        Ok(motion.rollout(&self.model, start, steps, PREDICTION_STEP_S, &mut rng)?)
    }
}

/// Per prior label, the pelvis-relative and the absolute errors (mm) per horizon or noise level.
type Samples = std::collections::BTreeMap<String, (Vec<Vec<f64>>, Vec<Vec<f64>>)>;

/// Runs the experiment: the exemplar prior from `training`, starts from `tests`.
pub fn prediction_experiment(training: &[Motion], tests: &[Motion], options: &PredictionOptions, mut progress: impl FnMut(usize, usize)) -> Result<PredictionReport, ExperimentError> {
    let steps_of = |h: f64| ((h / PREDICTION_STEP_S).round() as usize).max(1);
    let max_steps = options.horizons_s.iter().map(|&h| steps_of(h)).max().unwrap_or(1).max(steps_of(options.noise_horizon_s));
    let mut sums: Samples =
        Prior::ALL.iter().map(|&p| (label(p).to_string(), (vec![Vec::new(); options.horizons_s.len()], vec![Vec::new(); options.horizons_s.len()]))).collect();
    let mut noise_sums: Samples =
        Prior::ALL.iter().map(|&p| (label(p).to_string(), (vec![Vec::new(); options.noise_levels.len()], vec![Vec::new(); options.noise_levels.len()]))).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut phase_sums: std::collections::BTreeMap<String, Vec<Vec<f64>>> = Prior::ALL.iter().map(|&p| (label(p).to_string(), vec![Vec::new(); PHASE_BINS])).collect();
    let longest = options.horizons_s.iter().cloned().fold(0.0, f64::max);
    let motions: Vec<Motion> = tests.iter().map(|t| t.resampled(1.0 / PREDICTION_STEP_S)).collect::<Result<_, _>>()?;
    let starts: Vec<(usize, usize)> = motions
        .iter()
        .enumerate()
        .flat_map(|(m, motion)| (1..motion.len().saturating_sub(max_steps)).step_by(options.start_stride.max(1)).map(move |f| (m, f)))
        .collect();
    if starts.is_empty() {
        let longest_test = motions.iter().map(Motion::len).max().unwrap_or(0);
        return Err(ExperimentError::NoStarts { frames: max_steps + 1, fps: 1.0 / PREDICTION_STEP_S, longest: longest_test });
    }
    let settings = options.settings.clone().unwrap_or_else(|| TrackConfig { regression: RegressionConfig::default(), ..TrackConfig::new(Prior::Physics, Filter::Pf, 1) });
    let learn_sole = options.learn_sole || options.settings.as_ref().is_some_and(|c| c.learn_sole);
    let predictors: Vec<Predictor> = motions
        .iter()
        .map(|motion| {
            let figure = if learn_sole { mocap::with_learned_sole(motion.figure().clone(), training) } else { motion.figure().clone() };
            let database = ExemplarDatabase::build(training, PREDICTION_STEP_S, settings.regression, &figure)?;
            Ok(Predictor { database, model: PhysicsModel::new(&figure, &Scene::flat(), &settings.physics)?, scene: Scene::flat(), settings: settings.clone() })
        })
        .collect::<Result<_, ExperimentError>>()?;
    let phases: Vec<Vec<Option<f64>>> = motions.iter().map(gait_phases).collect();
    let total = starts.len();
    for (n, &(m, f)) in starts.iter().enumerate() {
        let (motion, predictor) = (&motions[m], &predictors[m]);
        let start = State { q: motion.frames()[f], qdot: motion.velocity(f) };
        let figure = motion.figure();
        for prior in Prior::ALL {
            let poses = predictor.predict(prior, &start, max_steps)?;
            for (k, &h) in options.horizons_s.iter().enumerate() {
                let s = steps_of(h);
                let (a, r) = marker_errors_mm(figure, &poses[s.min(poses.len() - 1)], figure, &motion.frames()[f + s]);
                if let Some((rel, abs)) = sums.get_mut(label(prior)) {
                    rel[k].push(r);
                    abs[k].push(a);
                }
                if (h - longest).abs() < 1e-9 {
                    if let (Some(phase), Some(bins)) = (phases[m][f], phase_sums.get_mut(label(prior))) {
                        bins[((phase * PHASE_BINS as f64) as usize).min(PHASE_BINS - 1)].push(r);
                    }
                }
            }
            for (k, &level) in options.noise_levels.iter().enumerate() {
                let mut noisy = start;
                for d in 0..body::DOF_COUNT {
                    noisy.q[d] += level * gaussian(&mut rng);
                    noisy.qdot[d] += level * gaussian(&mut rng);
                }
                let s = steps_of(options.noise_horizon_s);
                let poses = predictor.predict(prior, &noisy, s)?;
                let (a, r) = marker_errors_mm(figure, &poses[s.min(poses.len() - 1)], figure, &motion.frames()[f + s]);
                if let Some((rel, abs)) = noise_sums.get_mut(label(prior)) {
                    rel[k].push(r);
                    abs[k].push(a);
                }
            }
        }
        progress(n + 1, total);
    }
    let mean = |v: &Vec<f64>| mean_std(v).0;
    let priors = sums
        .into_iter()
        .map(|(name, (rel, abs))| {
            let rel_mm: Vec<f64> = rel.iter().map(mean).collect();
            let abs_mm: Vec<f64> = abs.iter().map(mean).collect();
            let errors = PriorErrors { rel_mean_mm: mean_std(&rel_mm).0, abs_mean_mm: mean_std(&abs_mm).0, rel_mm, abs_mm };
            (name, errors)
        })
        .collect();
    let noise_priors = noise_sums.into_iter().map(|(name, (rel, abs))| (name, NoiseErrors { rel_mm: rel.iter().map(mean).collect(), abs_mm: abs.iter().map(mean).collect() })).collect();
    Ok(PredictionReport {
        horizons_s: options.horizons_s.clone(),
        priors,
        noise: NoiseReport { horizon_s: options.noise_horizon_s, levels: options.noise_levels.clone(), priors: noise_priors },
        starts: total,
        gait_phase: GaitPhaseReport {
            horizon_s: longest,
            phases: (0..PHASE_BINS).map(|b| (b as f64 + 0.5) / PHASE_BINS as f64).collect(),
            rel_mm: phase_sums.into_iter().map(|(name, bins)| (name, bins.iter().map(|v| mean_std(v).0).collect())).collect(),
        },
    })
}

/// The results as a markdown table.
pub fn markdown(report: &PredictionReport) -> String {
    let mut text = String::from("| prior | rel mean (mm) | abs mean (mm) |");
    for h in &report.horizons_s {
        text.push_str(&format!(" rel {h:.2} s |"));
    }
    text.push('\n');
    text.push_str(&"|---".repeat(3 + report.horizons_s.len()));
    text.push_str("|\n");
    for name in Prior::ALL.map(label) {
        if let Some(e) = report.priors.get(name) {
            text.push_str(&format!("| {name} | {:.1} | {:.1} |", e.rel_mean_mm, e.abs_mean_mm));
            for v in &e.rel_mm {
                text.push_str(&format!(" {v:.1} |"));
            }
            text.push('\n');
        }
    }
    let phase = &report.gait_phase;
    text.push_str(&format!("\nPelvis-relative error {:.2} s ahead against gait phase (mm):\n\n| prior |", phase.horizon_s));
    for p in &phase.phases {
        text.push_str(&format!(" {p:.2} |"));
    }
    text.push('\n');
    text.push_str(&"|---".repeat(1 + phase.phases.len()));
    text.push_str("|\n");
    for name in Prior::ALL.map(label) {
        if let Some(values) = phase.rel_mm.get(name) {
            text.push_str(&format!("| {name} |"));
            for v in values {
                text.push_str(&format!(" {v:.0} |"));
            }
            text.push('\n');
        }
    }
    text
}

/// A line plot of error against horizon for every prior, as SVG.
pub fn svg_plot(report: &PredictionReport, absolute: bool) -> String {
    let series: Vec<report::Series> = Prior::ALL
        .map(label)
        .into_iter()
        .zip(report::plot::PALETTE)
        .filter_map(|(p, colour)| report.priors.get(p).map(|e| report::Series { name: p, values: if absolute { e.abs_mm.as_slice() } else { e.rel_mm.as_slice() }, colour, dashed: false }))
        .collect();
    let label = if absolute { "absolute error (mm)" } else { "pelvis-relative error (mm)" };
    report::line_plot(&report.horizons_s, &series, "prediction horizon (s)", label)
}
