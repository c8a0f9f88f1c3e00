//! The particle filter over [q, q̇, policy] (Algorithm 1 of the paper) with low-variance
//! resampling, and the annealed particle filter (Deutscher and Reid: exponents chosen for a
//! survival rate, diffusion halving by layer), weighted by the coupled silhouette likelihood of
//! each frame and the next (eq. 10). Times in s; poses in m and rad.
//!
//! Reproducibility: particle i of frame f (and annealing layer l) draws from its own random
//! stream ([`Stream`]), and every reduction runs in particle order, so a run gives the same
//! track whatever the number of threads.

use crate::motion::{MotionModel, MotionState, MotionTools, Step};
use crate::resampling::{Particle, ParticleSet};
use crate::streams::Stream;
use body::random::gaussian;
use crate::{TrackConfig, TrackError};
use body::{Figure, DOF_COUNT, Q};
use control::ExemplarDatabase;
use physics::{PhysicsModel, Scene, Simulator, State};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Mutex;
use std::time::Instant;
use vision::{Observation, Sequence, SilhouetteLikelihood};

/// Particles that share one worker (simulator, controller and buffers): particle i always runs
/// on worker i / 8, whatever the thread count, and the workers last the whole run.
pub const PARTICLES_PER_WORKER: usize = 8;

/// A track: the expected pose at every frame of the sequence.
#[derive(Clone, Debug)]
pub struct Track {
    /// Frame times, s.
    pub times_s: Vec<f64>,
    /// Expected poses.
    pub poses: Vec<Q>,
    /// Seconds spent per part: prediction, likelihood, resampling and estimation.
    pub timing: Timing,
    /// The jumps proposed and accepted over the run.
    pub jumps: Jumps,
}

/// Jumps ([`TrackConfig::side_jump_share`], [`TrackConfig::turn_jump_share`]) over a run: how
/// many predictions proposed one, and how many of those the images accepted.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Jumps {
    /// Predictions that proposed a jump.
    pub proposed: usize,
    /// Jumps accepted.
    pub accepted: usize,
}

/// The jump a prediction proposes: its sides exchanged, a turn about the vertical through its
/// root, or both, with the uniform draw in [0, 1) that accepts or refuses it.
#[derive(Clone, Copy, Debug)]
struct Jump {
    exchange: bool,
    turn_rad: f64,
    draw: f64,
}

/// A particle moved by the prior or the diffusion, with, when its prediction proposed a jump,
/// the state jumped to and the draw that decides it.
struct Moved {
    particle: Particle,
    jump: Option<(Particle, f64)>,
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

/// Overlap of collision shapes tolerated before a pose is invalid, m: the shapes approximate
/// flesh, and shallow overlaps of neighbouring limbs are normal.
pub const PENETRATION_TOLERANCE_M: f64 = 0.02;

/// The inputs of a run that stay fixed.
pub struct Tracker<'a> {
    sequence: &'a Sequence,
    figure: &'a Figure,
    config: TrackConfig,
    motion: MotionModel<'a>,
    sigma: Q,
    likelihood: SilhouetteLikelihood,
    /// The likelihood of the coarse layers ([`TrackConfig::coarse_layer`]), at twice the downscale.
    coarse: Option<SilhouetteLikelihood>,
    physics: PhysicsModel,
}

/// The tools of one chunk of particles: prediction and likelihood buffers (the coarse
/// likelihood's too, when there is one).
struct Worker<'m> {
    motion: MotionTools<'m>,
    likelihood: vision::LikelihoodScratch,
    coarse: Option<vision::LikelihoodScratch>,
}

/// The observed silhouettes of a frame at the working resolution, and at the coarse one when the
/// tracker has a coarse likelihood.
struct FrameObservation {
    fine: Observation,
    coarse: Option<Observation>,
}

impl<'a> Tracker<'a> {
    /// A tracker of `sequence` with `figure` in `scene`; `sigma` is the per-frame noise (at the
    /// sequence's nominal rate); the mocap and physics priors need the exemplar `database`.
    pub fn new(sequence: &'a Sequence, figure: &'a Figure, scene: &'a Scene, config: TrackConfig, database: Option<&'a ExemplarDatabase>, sigma: Q) -> Result<Self, TrackError> {
        let motion = MotionModel::new(&config, figure, scene, database)?;
        config.validate()?;
        let likelihood = SilhouetteLikelihood::new(&sequence.cameras, config.likelihood);
        let coarse = config.coarse_layer(0).then(|| likelihood.coarse(&sequence.cameras));
        // The physics model simulates the physics prior and checks every prior's poses.
        let physics = PhysicsModel::new(figure, scene, &config.physics)?;
        // Every worker simulates (or checks poses) with a simulator of this model: one that
        // cannot be built fails the tracker here, not its run.
        drop(Simulator::new(&physics)?);
        Ok(Tracker { sequence, figure, config, motion, sigma, likelihood, coarse, physics })
    }

    /// `start` raised out of the scene where the tracker's figure in it overlaps the scene, and
    /// the lift, m ([`Simulator::lifted_out_of_scene`], on the tracker's own physics model).
    pub fn lifted_out_of_scene(&self, start: State) -> Result<(State, f64), TrackError> {
        let (q, lift_m) = Simulator::new(&self.physics)?.lifted_out_of_scene(&start.q);
        Ok((State { q, ..start }, lift_m))
    }

    fn worker(&self) -> Result<Worker<'_>, TrackError> {
        Ok(Worker { motion: self.motion.tools(&self.physics)?, likelihood: self.likelihood.scratch(), coarse: self.coarse.as_ref().map(SilhouetteLikelihood::scratch) })
    }

    /// Noise of one DOF for a frame gap, scaled from the nominal rate by √(gap / nominal).
    fn sigma(&self, dof: usize, dt: f64, nominal: f64, share: f64) -> f64 {
        self.config.noise_scale * self.sigma[dof] * (dt / nominal).sqrt() * share.sqrt()
    }

    /// Whether pose `q` stays out of the scene and the body (within the tolerance).
    fn valid(&self, q: &Q, worker: &mut Worker) -> bool {
        worker.motion.simulator.penetrations(q, PENETRATION_TOLERANCE_M).is_empty()
    }

    /// The particle predicted over `dt`, checked for penetration; when it proposes a `jump`, also
    /// the prediction jumped (its sides exchanged, turned), checked alike, with the jump's draw.
    fn predict(&self, particle: &Particle, dt: f64, nominal: f64, jump: Option<Jump>, rng: &mut ChaCha8Rng, worker: &mut Worker) -> Moved {
        let limits = self.figure.limits();
        let mut noise = |base: Q, share: f64, rng: &mut ChaCha8Rng| -> Q {
            let mut out = base;
            for d in 0..DOF_COUNT {
                out[d] += self.sigma(d, dt, nominal, share) * gaussian(rng);
            }
            limits.clamp(&mut out);
            out
        };
        let Ok(Step { mut next, impact }) = self.motion.step(&particle.motion, dt, &mut worker.motion, rng, &mut noise) else {
            // A diverged particle keeps its state; its likelihood decides its fate.
            return Moved { particle: *particle, jump: None };
        };
        next.policy = self.motion.switch(next.policy, impact, rng);
        let jump = jump.map(|Jump { exchange, turn_rad, draw }| {
            let State { mut q, mut qdot } = next.state;
            if exchange {
                (q, qdot) = (body::skeleton::sides_exchanged(&q), body::skeleton::sides_exchanged(&qdot));
                limits.clamp(&mut q);
            }
            (q, qdot) = body::skeleton::turned(&q, &qdot, turn_rad);
            // The exemplar followed by a body whose sides were exchanged is one of the other
            // side's phase; a turned body follows on (the exemplars' steps are in its own frame).
            let cursor = if exchange { None } else { next.cursor };
            (Particle { motion: MotionState { state: State { q, qdot }, cursor, ..next }, valid: self.valid(&q, worker) }, draw)
        });
        // The simulation resolves contacts, but the state noise can push a pose into the scene
        // or the body: checked like every other prior's (the joint limits hold by the clamping
        // in `noise`). Measured with scripts/results.sh and scripts/cross-subject.sh: without
        // the check the walk of a person not trained on (CMU 16_11, 3 seeds) was 75.8 mm
        // against 63.1; lifting a pose pushed into the scene out of it instead of rejecting it
        // gave 60.2 mm there, but 68.6 against 55.0 mm on the 4-view stairs and 39.9 ± 9.5
        // against 34.0 ± 0.6 on the walk.
        let valid = self.valid(&next.state.q, worker);
        Moved { particle: Particle { motion: next, valid }, jump }
    }

    /// The particle that stays of a moved one, and its log-likelihood by `weigh`: a proposed jump
    /// is a Metropolis-Hastings move whose target is the likelihood (the proposal is symmetric:
    /// the exchange is its own inverse, and a turn by δ is undone by one by −δ, as likely),
    /// accepted with probability `min(1, p(jumped) / p(predicted))` by its draw. Where the views
    /// tell the poses apart, a jump from the right one is all but always refused and costs the
    /// filter no particle; where they do not, the particles keep both. Counted in `jumps`.
    fn settle(moved: Moved, mut weigh: impl FnMut(&Particle) -> f64, jumps: &mut Jumps) -> (Particle, f64) {
        let log_weight = weigh(&moved.particle);
        let Some((jumped, draw)) = moved.jump else { return (moved.particle, log_weight) };
        jumps.proposed += 1;
        let jumped_log_weight = weigh(&jumped);
        // ln(draw) < Δ accepts with probability min(1, e^Δ); two invalid states keep the first (Δ is NaN).
        if draw.ln() < jumped_log_weight - log_weight {
            jumps.accepted += 1;
            (jumped, jumped_log_weight)
        } else {
            (moved.particle, log_weight)
        }
    }

    /// The particle's coupled log-likelihood by `likelihood` (the working or the coarse one, with
    /// the observations and buffers at its resolution).
    fn log_weight(&self, likelihood: &SilhouetteLikelihood, particle: &Particle, current: &Observation, next: Option<(&Observation, f64)>, scratch: &mut vision::LikelihoodScratch) -> f64 {
        if !particle.valid {
            return f64::NEG_INFINITY;
        }
        let (q, qdot) = (&particle.motion.state.q, &particle.motion.state.qdot);
        match next {
            Some((next, dt)) => likelihood.coupled_log_likelihood(self.figure, q, qdot, dt, current, next, scratch),
            None => likelihood.log_likelihood(self.figure, q, current, scratch),
        }
    }

    /// Runs the filter from `start` (the state at the first frame); `progress(frame)` after each.
    pub fn run(&self, start: State, mut progress: impl FnMut(usize)) -> Result<Track, TrackError> {
        let times = &self.sequence.times_s;
        let n = self.config.particles;
        let mut particles = ParticleSet::new(Particle { motion: MotionState::start(self.config.prior, start), valid: true }, n);
        let mut poses = vec![start.q];
        let mut timing = Timing::default();
        let mut jumps = Jumps::default();
        // One worker per chunk of particles for the whole run: which particles share one does
        // not depend on the thread count, and nothing is rebuilt per frame.
        let workers: Vec<Mutex<Worker>> = (0..n.div_ceil(PARTICLES_PER_WORKER)).map(|_| self.worker().map(Mutex::new)).collect::<Result<_, _>>()?;
        progress(1);
        // The keypoint files, read once for the run.
        let keypoints = self.sequence.keypoints()?;
        // The likelihood couples each frame with the next (eq. 10): that one is read ahead.
        let mut ahead: Option<FrameObservation> = None;
        for f in 1..times.len() {
            let current = match ahead.take() {
                Some(observation) => observation,
                None => self.observation(f, keypoints.as_deref(), &mut timing)?,
            };
            ahead = if f + 1 < times.len() { Some(self.observation(f + 1, keypoints.as_deref(), &mut timing)?) } else { None };
            let next = ahead.as_ref().map(|o| (o, times[f + 1] - times[f]));
            self.frame(f, &mut particles, &workers, &current, next, &mut timing, &mut jumps);
            poses.push(particles.expected_pose());
            progress(f + 1);
        }
        Ok(Track { times_s: times.clone(), poses, timing, jumps })
    }

    /// The downscaled silhouettes of frame `f` (at the coarse resolution too when there is a
    /// coarse likelihood), with its detected `keypoints` if any.
    fn observation(&self, f: usize, keypoints: Option<&[vision::KeypointTrack]>, timing: &mut Timing) -> Result<FrameObservation, TrackError> {
        let clock = Instant::now();
        let masks = self.sequence.masks(f)?;
        let keypoints = keypoints.map(|tracks| vision::Sequence::keypoints_at(tracks, f));
        let fine = self.likelihood.observe(&masks, keypoints.as_deref());
        let coarse = self.coarse.as_ref().map(|coarse| coarse.observe(&masks, keypoints.as_deref()));
        timing.observation_s += clock.elapsed().as_secs_f64();
        Ok(FrameObservation { fine, coarse })
    }

    /// Frame `f` of the filter: resampling, then per layer the prediction (the prior in the
    /// first, diffusion after, its jumps settled), the weights and, between layers,
    /// resampling.
    #[allow(clippy::too_many_arguments)] // the frame, the particles and their workers, both observations, and what is counted
    fn frame(&self, f: usize, particles: &mut ParticleSet, workers: &[Mutex<Worker>], current: &FrameObservation, next: Option<(&FrameObservation, f64)>, timing: &mut Timing, jumps: &mut Jumps) {
        let seed = self.config.seed;
        let clock = Instant::now();
        particles.resample(&mut Stream::FrameResampling.rng(seed, f));
        timing.resampling_s += clock.elapsed().as_secs_f64();
        let layers = self.config.filter.layers();
        let times = &self.sequence.times_s;
        let dt = times[f] - times[f - 1];
        for layer in 0..layers {
            let clock = Instant::now();
            let moved = self.move_particles(f, layer, particles.particles(), dt, workers);
            timing.prediction_s += clock.elapsed().as_secs_f64();
            let clock = Instant::now();
            let coarse = self.coarse.as_ref().filter(|_| self.config.coarse_layer(layer));
            let settled: Vec<(Particle, f64, Jumps)> = moved
                .into_par_iter()
                .chunks(PARTICLES_PER_WORKER)
                .enumerate()
                .flat_map_iter(|(c, slice): (usize, Vec<Moved>)| {
                    let mut worker = workers[c].lock().unwrap_or_else(|e| e.into_inner());
                    let worker = &mut *worker;
                    // The coarse likelihood where this layer has one and both frames were observed
                    // at its resolution (they always are when it exists), else the working one.
                    let next_coarse = next.map(|(n, dt)| n.coarse.as_ref().map(|observation| (observation, dt)));
                    let (likelihood, current, next, scratch) = match (coarse, &current.coarse, &mut worker.coarse, next_coarse) {
                        (Some(coarse), Some(observation), Some(scratch), None | Some(Some(_))) => (coarse, observation, next_coarse.flatten(), scratch),
                        _ => (&self.likelihood, &current.fine, next.map(|(n, dt)| (&n.fine, dt)), &mut worker.likelihood),
                    };
                    slice
                        .into_iter()
                        .map(|m| {
                            let mut counted = Jumps::default();
                            let (particle, log_weight) = Self::settle(m, |p| self.log_weight(likelihood, p, current, next, scratch), &mut counted);
                            (particle, log_weight, counted)
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            timing.likelihood_s += clock.elapsed().as_secs_f64();
            let mut moved = Vec::with_capacity(settled.len());
            let mut log_weights = Vec::with_capacity(settled.len());
            for (particle, log_weight, counted) in settled {
                moved.push(particle);
                log_weights.push(log_weight);
                jumps.proposed += counted.proposed;
                jumps.accepted += counted.accepted;
            }
            let clock = Instant::now();
            let beta = if layers == 1 { 1.0 } else { annealing_exponent(&log_weights, self.config.survival_rate) };
            particles.reweigh(moved, &log_weights, beta);
            if layer + 1 < layers {
                particles.resample(&mut Stream::LayerResampling { layer }.rng(seed, f));
            }
            timing.resampling_s += clock.elapsed().as_secs_f64();
        }
    }

    /// Every particle moved over `dt` in `layer` of frame `f`: by the prior in the first layer,
    /// by the annealing diffusion after (noise halving by layer), each checked for penetration.
    fn move_particles(&self, f: usize, layer: usize, particles: &[Particle], dt: f64, workers: &[Mutex<Worker>]) -> Vec<Moved> {
        let nominal = self.sequence.nominal_frame_s();
        let seed = self.config.seed;
        particles
            .par_chunks(PARTICLES_PER_WORKER)
            .enumerate()
            .flat_map_iter(|(c, slice)| {
                let mut worker = workers[c].lock().unwrap_or_else(|e| e.into_inner());
                slice
                    .iter()
                    .enumerate()
                    .map(|(k, particle)| {
                        let index = c * PARTICLES_PER_WORKER + k;
                        let mut rng = Stream::Particle { layer, index }.rng(seed, f);
                        if layer == 0 {
                            self.predict(particle, dt, nominal, self.jump(f, index), &mut rng, &mut worker)
                        } else {
                            let mut moved = self.diffuse(particle, 0.5f64.powi(layer as i32), dt, nominal, &mut rng);
                            moved.valid = self.valid(&moved.motion.state.q, &mut worker);
                            Moved { particle: moved, jump: None }
                        }
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// The jump particle `index`'s prediction in frame `f` proposes, if any, from its own stream:
    /// whether its sides are exchanged, then (with turn jumps) whether and by how much it turns,
    /// then the draw that decides it.
    fn jump(&self, f: usize, index: usize) -> Option<Jump> {
        let (sides, turns) = (self.config.side_jump_share, self.config.turn_jump_share);
        if sides <= 0.0 && turns <= 0.0 {
            return None;
        }
        let mut rng = Stream::Jump { index }.rng(self.config.seed, f);
        let exchange = rng.gen::<f64>() < sides;
        let turn_rad = if turns > 0.0 && rng.gen::<f64>() < turns { self.config.turn_jump_rad * gaussian(&mut rng) } else { 0.0 };
        (exchange || turn_rad != 0.0).then(|| Jump { exchange, turn_rad, draw: rng.gen() })
    }

    /// Annealing diffusion: noise scaled down by layer, no motion model.
    fn diffuse(&self, particle: &Particle, scale: f64, dt: f64, nominal: f64, rng: &mut ChaCha8Rng) -> Particle {
        let from = &particle.motion.state;
        let mut q = from.q;
        for d in 0..DOF_COUNT {
            q[d] += scale * self.sigma(d, dt, nominal, 1.0) * gaussian(rng);
        }
        self.figure.limits().clamp(&mut q);
        let qdot: Q = std::array::from_fn(|d| from.qdot[d] + (q[d] - from.q[d]) / dt);
        Particle { motion: MotionState { state: State { q, qdot }, ..particle.motion }, ..*particle }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_jump_is_accepted_by_the_likelihood_ratio() {
        let particle = |x: f64, valid: bool| {
            let mut state = State::at_rest(Figure::default().neutral_pose());
            state.q[0] = x;
            Particle { motion: MotionState::start(crate::Prior::Physics, state), valid }
        };
        // The log-likelihood of a particle: its root's x, so the exchanged (x = 1) is e^1 as likely.
        let weigh = |p: &Particle| if p.valid { p.motion.state.q[0] } else { f64::NEG_INFINITY };
        let settle = |exchanged: Particle, draw: f64, jumps: &mut Jumps| Tracker::settle(Moved { particle: particle(0.0, true), jump: Some((exchanged, draw)) }, weigh, jumps).0.motion.state.q[0];
        let mut jumps = Jumps::default();
        // More likely: accepted whatever the draw.
        assert_eq!(settle(particle(1.0, true), 0.999, &mut jumps), 1.0);
        // Less likely by ln 2: accepted with probability 1/2, so by a draw below it only.
        assert_eq!(settle(particle(-std::f64::consts::LN_2, true), 0.49, &mut jumps), -std::f64::consts::LN_2);
        assert_eq!(settle(particle(-std::f64::consts::LN_2, true), 0.51, &mut jumps), 0.0);
        // Invalid: refused.
        assert_eq!(settle(particle(1.0, false), 0.0, &mut jumps), 0.0);
        assert_eq!(jumps, Jumps { proposed: 4, accepted: 2 });
        // Without a proposal the particle stays and nothing is counted.
        let (kept, log_weight) = Tracker::settle(Moved { particle: particle(0.5, true), jump: None }, weigh, &mut jumps);
        assert_eq!((kept.motion.state.q[0], log_weight, jumps.proposed), (0.5, 0.5, 4));
    }

    #[test]
    fn annealing_exponent_hits_the_survival_rate() {
        let log_weights: Vec<f64> = (0..200).map(|i| -0.05 * i as f64).collect();
        let beta = annealing_exponent(&log_weights, 0.5);
        let w: Vec<f64> = log_weights.iter().map(|l| (beta * l).exp()).collect();
        let ess = w.iter().sum::<f64>().powi(2) / w.iter().map(|x| x * x).sum::<f64>();
        assert!((ess / 200.0 - 0.5).abs() < 0.01, "{}", ess / 200.0);
    }
}
