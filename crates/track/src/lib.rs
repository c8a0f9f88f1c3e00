//! The tracker: particles over [q, q̇, policy] (Algorithm 1 of the paper), four motion models
//! (smooth, eq. 1; constant velocity, eq. 2; kinematic mocap, eq. 11; physics, Algorithm 1), a
//! particle filter with low-variance resampling and an annealed particle filter (Deutscher and
//! Reid), weighted by the coupled silhouette likelihood (eq. 10).
//!
//! Reproducibility: particle i of frame f (and annealing layer l) draws from its own random
//! stream seeded by (seed, f, l, i), and every reduction runs in particle order, so a run gives
//! the same track whatever the number of threads.

mod initialization;
mod noise;

pub use initialization::{start_from_keypoints, KeypointStart, INIT_FRAMES};
pub use noise::{default_sigma, sigma_from_training, MIN_SIGMA, NOISE_QUANTILE};

use body::{Figure, DOF_COUNT, Q};
use control::{next_policy, ControllerConfig, ControllerKind, ExemplarDatabase, Policy, PoseController, QueryScratch, RegressionConfig, SwitchingConfig};
use physics::{PhysicsConfig, PhysicsModel, Scene, Simulator, State};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use vision::{LikelihoodConfig, Observation, Sequence, SilhouetteLikelihood};

/// Particles that share one worker (simulator, controller and buffers): particle i always runs
/// on worker i / 8, whatever the thread count, and the workers last the whole run.
pub const PARTICLES_PER_WORKER: usize = 8;

/// The motion model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Prior {
    /// `q_{f+1} ~ N(q_f, Σ)` (eq. 1).
    Smooth,
    /// `q_{f+1} ~ N(q_f + Δt q̇_f, Σ)` (eq. 2).
    ConstVel,
    /// `q_{f+1} ~ N(π_A(q_f, q̇_f), Σ)` with the root moved by noise only (eq. 11).
    Mocap,
    /// The simulation of Algorithm 1.
    Physics,
    /// The simulation with the passive policy only (§4.8 of the paper: no motor forces and no
    /// training motions); all of the noise goes on the simulated state.
    Passive,
}

impl Prior {
    /// The names of the priors on the command line, in the order of [`Prior::from_name`].
    pub const NAMES: [&'static str; 5] = ["physics", "passive", "smooth", "constvel", "mocap"];

    /// The prior of a command-line name.
    pub fn from_name(name: &str) -> Option<Prior> {
        let priors = [Prior::Physics, Prior::Passive, Prior::Smooth, Prior::ConstVel, Prior::Mocap];
        Prior::NAMES.iter().position(|&n| n == name).map(|i| priors[i])
    }
}

/// The filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Filter {
    /// A particle filter.
    Pf,
    /// An annealed particle filter with this many layers.
    Apf {
        /// Layers.
        layers: usize,
    },
}

/// Every setting of a tracking run, with the paper's defaults; loadable from TOML (every field
/// optional, sections `likelihood`, `switching`, `controller`, `regression`, `physics`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackConfig {
    /// Motion model.
    pub prior: Prior,
    /// Filter.
    pub filter: Filter,
    /// Particles (per layer for the annealed filter): 250 with several views, 1000 with one.
    pub particles: usize,
    /// Random seed.
    pub seed: u64,
    /// Multiplier of the trained noise.
    pub noise_scale: f64,
    /// Share ρ of the noise variance added to the desired pose (physics prior).
    pub rho: f64,
    /// Survival rate the annealing exponents aim at (Deutscher and Reid: 0.5).
    pub survival_rate: f64,
    /// The likelihood.
    pub likelihood: LikelihoodConfig,
    /// Policy switching.
    pub switching: SwitchingConfig,
    /// The controller.
    pub controller: ControllerConfig,
    /// Whether the joint limits are learned from the training motions (§3.1, §4.1 of the paper),
    /// within the anatomical defaults, for every prior but the passive one; otherwise the
    /// defaults alone.
    pub learn_limits: bool,
    /// Margin by which learned joint limits are widened, rad.
    pub limits_margin_rad: f64,
    /// The exemplar regression (mocap and physics priors).
    pub regression: RegressionConfig,
    /// The physics.
    pub physics: PhysicsConfig,
}

impl Default for TrackConfig {
    fn default() -> Self {
        TrackConfig::new(Prior::Physics, Filter::Pf, 4)
    }
}

impl TrackConfig {
    /// Defaults for a prior, a filter and a number of views.
    pub fn new(prior: Prior, filter: Filter, views: usize) -> Self {
        TrackConfig {
            prior,
            filter,
            particles: if views > 1 { 250 } else { 1000 },
            seed: 1,
            noise_scale: 1.0,
            rho: 0.5,
            survival_rate: 0.5,
            likelihood: LikelihoodConfig::default(),
            switching: SwitchingConfig::default(),
            controller: ControllerConfig::default(),
            learn_limits: true,
            limits_margin_rad: LEARNED_LIMITS_MARGIN_RAD,
            regression: RegressionConfig::default(),
            physics: PhysicsConfig::default(),
        }
    }

    /// Checks every setting against its range and the project's bounds; the error names the
    /// setting as in the TOML file (`particles`, `likelihood.downscale`, …).
    pub fn validate(&self) -> Result<(), body::OutOfBounds> {
        use body::bounds::{count, positive, within, MAX_LAYERS, MAX_PARTICLES};
        count("particles", self.particles, 1, MAX_PARTICLES)?;
        if let Filter::Apf { layers } = self.filter {
            count("filter.layers", layers, 1, MAX_LAYERS)?;
        }
        within("noise_scale", self.noise_scale, 0.0, 100.0)?;
        within("rho", self.rho, 0.0, 1.0)?;
        positive("survival_rate", self.survival_rate, 1.0)?;
        self.likelihood.validate("likelihood")?;
        within("switching.p_active", self.switching.p_active, 0.0, 1.0)?;
        within("switching.p_active_after_impact", self.switching.p_active_after_impact, 0.0, 1.0)?;
        within("controller.c_alpha", self.controller.c_alpha, 0.0, 1.0)?;
        within("controller.c_beta", self.controller.c_beta, 0.0, 1.0)?;
        positive("controller.reference_step_s", self.controller.reference_step_s, 1.0)?;
        positive("physics.timestep_s", self.physics.timestep_s, 0.02)?;
        positive("physics.servo_gain_s", self.physics.servo_gain_s, 1e3)?;
        positive("physics.impact_speed_m_s", self.physics.impact_speed_m_s, 1e3)?;
        within("physics.joint_damping", self.physics.joint_damping, 0.0, 1e6)?;
        within("physics.joint_armature", self.physics.joint_armature, 0.0, 1e6)?;
        within("limits_margin_rad", self.limits_margin_rad, 0.0, std::f64::consts::PI)?;
        self.regression.validate("regression")?;
        Ok(())
    }
}

/// What can go wrong tracking.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// Reading the sequence.
    #[error(transparent)]
    Vision(#[from] vision::VisionError),
    /// The physics model.
    #[error(transparent)]
    Physics(#[from] physics::PhysicsError),
    /// A setting past its range or bound.
    #[error("tracker settings: {0}")]
    Bounds(#[from] body::OutOfBounds),
    /// Settings that do not fit together.
    #[error("{0}")]
    Invalid(String),
}

/// A track: the expected pose at every frame of the sequence.
#[derive(Clone, Debug)]
pub struct Track {
    /// Frame times, s.
    pub times_s: Vec<f64>,
    /// Expected poses.
    pub poses: Vec<Q>,
    /// Seconds spent per part: prediction, likelihood, resampling and estimation.
    pub timing: Timing,
}

/// Where the time went, s.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timing {
    /// Reading and downscaling the observed silhouettes.
    pub observation_s: f64,
    /// Motion model.
    pub prediction_s: f64,
    /// Likelihood.
    pub likelihood_s: f64,
    /// Resampling and estimation.
    pub resampling_s: f64,
}

#[derive(Clone, Copy, Debug)]
struct Particle {
    state: State,
    policy: Policy,
    /// The exemplar the active policy followed last, when it follows one ([`ExemplarDatabase::follow`]).
    cursor: Option<usize>,
    /// False for a pose that penetrates itself or the scene: it gets no weight.
    valid: bool,
}

/// Margin by which joint limits learned from training motions are widened, rad.
pub const LEARNED_LIMITS_MARGIN_RAD: f64 = 0.2;

/// Overlap of collision shapes tolerated before a pose is invalid, m: the shapes approximate
/// flesh, and shallow overlaps of neighbouring limbs are normal.
pub const PENETRATION_TOLERANCE_M: f64 = 0.02;

/// The inputs of a run that stay fixed.
pub struct Tracker<'a> {
    sequence: &'a Sequence,
    figure: &'a Figure,
    scene: &'a Scene,
    config: TrackConfig,
    database: Option<&'a ExemplarDatabase>,
    sigma: Q,
    likelihood: SilhouetteLikelihood,
    physics: PhysicsModel,
}

fn stream(seed: u64, frame: usize, layer: usize, particle: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15u64.wrapping_mul(frame as u64 + 1));
    rng.set_stream(((layer as u64) << 32) | particle as u64);
    rng
}

/// A standard normal sample (Box–Muller).
pub fn gaussian(rng: &mut impl Rng) -> f64 {
    let (u, v): (f64, f64) = (rng.gen_range(f64::EPSILON..1.0), rng.gen());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// The tools of one chunk of particles: prediction and likelihood buffers.
struct Worker<'m> {
    simulator: Option<Simulator<'m>>,
    controller: Option<PoseController<'m>>,
    scratch: QueryScratch,
    likelihood: vision::LikelihoodScratch,
}

impl<'a> Tracker<'a> {
    /// A tracker of `sequence` with `figure` in `scene`; `sigma` is the per-frame noise (at the
    /// sequence's nominal rate); the mocap and physics priors need the exemplar `database`.
    pub fn new(sequence: &'a Sequence, figure: &'a Figure, scene: &'a Scene, config: TrackConfig, database: Option<&'a ExemplarDatabase>, sigma: Q) -> Result<Self, TrackError> {
        if matches!(config.prior, Prior::Mocap | Prior::Physics) && database.is_none() {
            return Err(TrackError::Invalid("the mocap and physics priors need training motions (--train)".into()));
        }
        config.validate()?;
        let likelihood = SilhouetteLikelihood::new(&sequence.cameras, config.likelihood);
        // The physics model simulates the physics prior and checks every prior's poses.
        let physics = PhysicsModel::new(figure, scene, &config.physics)?;
        Ok(Tracker { sequence, figure, scene, config, database, sigma, likelihood, physics })
    }

    fn worker(&self) -> Worker<'_> {
        let simulator = Simulator::new(&self.physics).ok();
        let controller = (self.config.prior == Prior::Physics).then(|| PoseController::new(self.figure, self.scene, self.config.controller, ControllerKind::Hybrid));
        Worker { simulator, controller, scratch: QueryScratch::default(), likelihood: self.likelihood.scratch() }
    }

    /// Noise of one DOF for a frame gap, scaled from the nominal rate by √(gap / nominal).
    fn sigma(&self, dof: usize, dt: f64, nominal: f64, share: f64) -> f64 {
        self.config.noise_scale * self.sigma[dof] * (dt / nominal).sqrt() * share.sqrt()
    }

    fn predict(&self, particle: &Particle, dt: f64, nominal: f64, rng: &mut ChaCha8Rng, worker: &mut Worker) -> Particle {
        let (q, qdot) = (&particle.state.q, &particle.state.qdot);
        let limits = self.figure.limits();
        let noisy = |base: Q, share: f64, rng: &mut ChaCha8Rng| -> Q {
            let mut out = base;
            for d in 0..DOF_COUNT {
                out[d] += self.sigma(d, dt, nominal, share) * gaussian(rng);
            }
            limits.clamp(&mut out);
            out
        };
        let kinematic = |next: Q, worker: &mut Worker| -> Particle {
            let qdot: Q = std::array::from_fn(|d| (next[d] - q[d]) / dt);
            let valid = worker.simulator.as_mut().is_none_or(|s| s.penetrations(&next, PENETRATION_TOLERANCE_M).is_empty());
            Particle { state: State { q: next, qdot }, valid, ..*particle }
        };
        match self.config.prior {
            Prior::Smooth => kinematic(noisy(*q, 1.0, rng), worker),
            Prior::ConstVel => kinematic(noisy(std::array::from_fn(|d| q[d] + dt * qdot[d]), 1.0, rng), worker),
            Prior::Mocap => {
                let ground = self.scene.ground_under_feet_m(self.figure, q);
                let mut desired = self.database.map_or(*q, |db| db.predict(q, qdot, ground, &mut worker.scratch));
                desired[..3].copy_from_slice(&q[..3]);
                let next = noisy(desired, 1.0, rng);
                kinematic(next, worker)
            }
            Prior::Physics | Prior::Passive => {
                let Some(simulator) = worker.simulator.as_mut() else {
                    return *particle;
                };
                simulator.set_state(&particle.state);
                let mut cursor = particle.cursor;
                let report = match (particle.policy, worker.controller.as_mut(), self.database) {
                    (Policy::Active, Some(controller), Some(db)) => {
                        let ground = controller.ground_m(q);
                        let desired = noisy(db.propose(q, qdot, ground, &mut cursor, rng, &mut worker.scratch), self.config.rho, rng);
                        controller.set_target(&desired);
                        simulator.step(dt, controller)
                    }
                    _ => simulator.step(dt, &mut physics::Passive),
                };
                let Ok(report) = report else {
                    // A diverged particle keeps its state; its likelihood decides its fate.
                    return *particle;
                };
                let simulated = simulator.state();
                // The physics prior put a share ρ of the noise on the desired pose (Algorithm 1,
                // line 5) and puts the rest on the state (line 10); the passive prior has no
                // desired pose.
                let state_share = if self.config.prior == Prior::Passive { 1.0 } else { 1.0 - self.config.rho };
                let next_q = noisy(simulated.q, state_share, rng);
                let next_qdot: Q = std::array::from_fn(|d| simulated.qdot[d] + (next_q[d] - simulated.q[d]) / dt);
                let policy = if self.config.prior == Prior::Passive { Policy::Passive } else { next_policy(&self.config.switching, report.impact, rng) };
                // The simulation resolves contacts, but the state noise can push a pose into the
                // scene or the body: checked like every other prior's (the joint limits hold by
                // the clamping in `noisy`). Measured with scripts/results.sh and
                // scripts/cross-subject.sh: without the check the walk of a person not trained on
                // (CMU 16_11, 3 seeds) was 75.8 mm against 63.1; lifting a pose pushed into the
                // scene out of it instead of rejecting it gave 60.2 mm there, but 68.6 against
                // 55.0 mm on the 4-view stairs and 39.9 ± 9.5 against 34.0 ± 0.6 on the walk.
                let valid = simulator.penetrations(&next_q, PENETRATION_TOLERANCE_M).is_empty();
                Particle { state: State { q: next_q, qdot: next_qdot }, policy, cursor, valid }
            }
        }
    }

    fn log_weight(&self, particle: &Particle, current: &Observation, next: Option<(&Observation, f64)>, scratch: &mut vision::LikelihoodScratch) -> f64 {
        if !particle.valid {
            return f64::NEG_INFINITY;
        }
        let (q, qdot) = (&particle.state.q, &particle.state.qdot);
        match next {
            Some((next, dt)) => self.likelihood.coupled_log_likelihood(self.figure, q, qdot, dt, current, next, scratch),
            None => self.likelihood.log_likelihood(self.figure, q, current, scratch),
        }
    }

    /// Runs the filter from `start` (the state at the first frame); `progress(frame)` after each.
    pub fn run(&self, start: State, mut progress: impl FnMut(usize)) -> Result<Track, TrackError> {
        let sequence = self.sequence;
        let times = &sequence.times_s;
        let nominal = sequence.nominal_frame_s();
        let n = self.config.particles;
        let policy = if self.config.prior == Prior::Passive { Policy::Passive } else { Policy::Active };
        let mut particles = vec![Particle { state: start, policy, cursor: None, valid: true }; n];
        let mut weights = vec![1.0 / n as f64; n];
        let mut poses = vec![start.q];
        let mut timing = Timing::default();
        // One worker per chunk of particles for the whole run: which particles share one does
        // not depend on the thread count, and nothing is rebuilt per frame.
        let workers: Vec<std::sync::Mutex<Worker>> = (0..n.div_ceil(PARTICLES_PER_WORKER)).map(|_| std::sync::Mutex::new(self.worker())).collect();
        let downscale = self.config.likelihood.downscale;
        let mut next_observation = if times.len() > 1 { Some(sequence.observation(1, downscale)?) } else { None };
        progress(1);
        for f in 1..times.len() {
            let current = next_observation.take().ok_or_else(|| TrackError::Invalid("missing observation".into()))?;
            let clock = std::time::Instant::now();
            next_observation = if f + 1 < times.len() { Some(sequence.observation(f + 1, downscale)?) } else { None };
            timing.observation_s += clock.elapsed().as_secs_f64();
            let dt = times[f] - times[f - 1];
            let next = next_observation.as_ref().map(|o| (o, times[f + 1] - times[f]));
            let clock = std::time::Instant::now();
            particles = resample(&particles, &weights, &mut stream(self.config.seed, f, usize::MAX >> 33, 0));
            timing.resampling_s += clock.elapsed().as_secs_f64();
            let layers = match self.config.filter {
                Filter::Pf => 1,
                Filter::Apf { layers } => layers,
            };
            for layer in 0..layers {
                let clock = std::time::Instant::now();
                let seed = self.config.seed;
                let diffusion = if layer == 0 { None } else { Some(0.5f64.powi(layer as i32)) };
                let chunk = PARTICLES_PER_WORKER;
                let predicted: Vec<Particle> = particles
                    .par_chunks(chunk)
                    .enumerate()
                    .flat_map_iter(|(c, slice)| {
                        let mut worker = workers[c].lock().unwrap_or_else(|e| e.into_inner());
                        slice
                            .iter()
                            .enumerate()
                            .map(|(k, particle)| {
                                let mut rng = stream(seed, f, layer, c * chunk + k);
                                match diffusion {
                                    None => self.predict(particle, dt, nominal, &mut rng, &mut worker),
                                    Some(scale) => {
                                        let mut moved = self.diffuse(particle, scale, dt, nominal, &mut rng);
                                        moved.valid = worker.simulator.as_mut().is_none_or(|s| s.penetrations(&moved.state.q, PENETRATION_TOLERANCE_M).is_empty());
                                        moved
                                    }
                                }
                            })
                            .collect::<Vec<_>>()
                    })
                    .collect();
                timing.prediction_s += clock.elapsed().as_secs_f64();
                let clock = std::time::Instant::now();
                let log_weights: Vec<f64> = predicted
                    .par_chunks(chunk)
                    .enumerate()
                    .flat_map_iter(|(c, slice)| {
                        let mut worker = workers[c].lock().unwrap_or_else(|e| e.into_inner());
                        slice.iter().map(|p| self.log_weight(p, &current, next, &mut worker.likelihood)).collect::<Vec<_>>()
                    })
                    .collect();
                timing.likelihood_s += clock.elapsed().as_secs_f64();
                let clock = std::time::Instant::now();
                let beta = if layers == 1 { 1.0 } else { annealing_exponent(&log_weights, self.config.survival_rate) };
                let max = log_weights.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                weights = if max.is_finite() {
                    let raw: Vec<f64> = log_weights.iter().map(|w| (beta * (w - max)).exp()).collect();
                    let total: f64 = raw.iter().sum();
                    raw.iter().map(|w| w / total).collect()
                } else {
                    // Every particle invalid: keep them all, equally weighted.
                    vec![1.0 / n as f64; n]
                };
                particles = predicted;
                if layer + 1 < layers {
                    particles = resample(&particles, &weights, &mut stream(self.config.seed, f, layer + (1 << 20), 1));
                    weights = vec![1.0 / n as f64; n];
                }
                timing.resampling_s += clock.elapsed().as_secs_f64();
            }
            poses.push(expected_pose(&particles, &weights));
            progress(f + 1);
        }
        Ok(Track { times_s: times.clone(), poses, timing })
    }

    /// Annealing diffusion: noise scaled down by layer, no motion model.
    fn diffuse(&self, particle: &Particle, scale: f64, dt: f64, nominal: f64, rng: &mut ChaCha8Rng) -> Particle {
        let mut q = particle.state.q;
        for d in 0..DOF_COUNT {
            q[d] += scale * self.sigma(d, dt, nominal, 1.0) * gaussian(rng);
        }
        self.figure.limits().clamp(&mut q);
        let qdot: Q = std::array::from_fn(|d| particle.state.qdot[d] + (q[d] - particle.state.q[d]) / dt);
        Particle { state: State { q, qdot }, ..*particle }
    }
}

/// The exponent β with which `exp(β · log w)` keeps about `survival` of the particles alive
/// (effective sample size over count), by bisection.
pub fn annealing_exponent(log_weights: &[f64], survival: f64) -> f64 {
    let max = log_weights.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let survival_of = |beta: f64| {
        let w: Vec<f64> = log_weights.iter().map(|l| (beta * (l - max)).exp()).collect();
        let (sum, squares): (f64, f64) = (w.iter().sum(), w.iter().map(|x| x * x).sum());
        sum * sum / squares / log_weights.len() as f64
    };
    let (mut low, mut high) = (0.0, 1.0);
    if survival_of(high) >= survival {
        return high;
    }
    for _ in 0..40 {
        let mid = 0.5 * (low + high);
        if survival_of(mid) > survival {
            low = mid;
        } else {
            high = mid;
        }
    }
    0.5 * (low + high)
}

/// Low-variance (systematic) resampling.
fn resample(particles: &[Particle], weights: &[f64], rng: &mut ChaCha8Rng) -> Vec<Particle> {
    let n = particles.len();
    let step = 1.0 / n as f64;
    let mut position = rng.gen_range(0.0..step);
    let mut cumulative = weights[0];
    let mut i = 0;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        while position > cumulative && i + 1 < n {
            i += 1;
            cumulative += weights[i];
        }
        out.push(particles[i]);
        position += step;
    }
    out
}

/// The expected pose: weighted means, angles averaged on the circle.
fn expected_pose(particles: &[Particle], weights: &[f64]) -> Q {
    std::array::from_fn(|d| {
        if d < 3 {
            particles.iter().zip(weights).map(|(p, w)| w * p.state.q[d]).sum()
        } else {
            let (s, c) = particles.iter().zip(weights).fold((0.0, 0.0), |(s, c), (p, w)| (s + w * p.state.q[d].sin(), c + w * p.state.q[d].cos()));
            let mean = s.atan2(c);
            body::euler::unwrap_near(mean, particles[0].state.q[d])
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annealing_exponent_hits_the_survival_rate() {
        let log_weights: Vec<f64> = (0..200).map(|i| -0.05 * i as f64).collect();
        let beta = annealing_exponent(&log_weights, 0.5);
        let w: Vec<f64> = log_weights.iter().map(|l| (beta * l).exp()).collect();
        let ess = w.iter().sum::<f64>().powi(2) / w.iter().map(|x| x * x).sum::<f64>();
        assert!((ess / 200.0 - 0.5).abs() < 0.01, "{}", ess / 200.0);
    }

    #[test]
    fn systematic_resampling_follows_the_weights() {
        let particles: Vec<Particle> = (0..4)
            .map(|i| {
                let mut q = [0.0; DOF_COUNT];
                q[0] = i as f64;
                Particle { state: State::at_rest(q), policy: Policy::Active, cursor: None, valid: true }
            })
            .collect();
        let out = resample(&particles, &[0.0, 0.5, 0.5, 0.0], &mut stream(1, 1, 1, 1));
        let ones = out.iter().filter(|p| p.state.q[0] == 1.0).count();
        let twos = out.iter().filter(|p| p.state.q[0] == 2.0).count();
        assert_eq!((ones, twos), (2, 2));
    }
}
