//! An estimate made one simulated motion: the hybrid [`PoseController`] follows the estimated
//! poses as its desired poses, frame by frame from the first, through the same [`Simulator`] as
//! the physics prior, so that contacts, penetration, foot skate and kinetics are those of one
//! simulated body (the desired pose is the estimate smoothed over a few frames,
//! [`ResimulationConfig::smoothing_frames`]).
//!
//! The body walks by its own contacts and drifts from the estimate. Three things hold it near:
//! - a **residual force** on the pelvis ([`ResimulationConfig::residual_hz`]), horizontal (also
//!   vertical with [`ResimulationConfig::residual_vertical`]), a critically damped spring towards
//!   the estimate's pelvis (smoothed as the desired pose) with the body's mass, bounded by
//!   [`ResimulationConfig::residual_limit_weights`] body weights: the
//!   "residual force" of physics-based capture (Yuan and Kitani, *Residual Force Control*, 2020;
//!   SimPoE, 2021), an external help reported in the kinetics so that a user sees how much the
//!   motion needed; with `residual_hz = 0` there is none and the motion is a pure simulation
//!   between re-anchorings;
//! - **re-anchoring**: where at the end of a frame its 15 evaluation markers are on average more
//!   than [`ResimulationConfig::reanchor_distance_m`] from the estimate's, it is put back onto the
//!   estimate (the estimated pose, at the velocity of the estimate's last frame), and the
//!   re-anchorings are counted; so is a frame in which every candidate's simulation diverged (a
//!   diverged candidate is dropped, the others carry the lineage on);
//! - a **search over sampled controls** ([`ResimulationConfig::samples`],
//!   [`ResimulationConfig::beam`]): each frame, every kept state is simulated with the smoothed
//!   estimate as its desired pose and with perturbations of it (a random walk on the joint angles
//!   and the root's orientation, [`ResimulationConfig::sample_spread_rad`],
//!   [`ResimulationConfig::sample_persistence`]); of all these, the `beam` states whose lineages
//!   have the least summed marker distance to the smoothed estimate are kept, and the output is
//!   the best lineage at the end: a beam search after SAMCON (Liu, Yin, van de Panne, Shao and Xu,
//!   *Sampling-based Contact-rich Motion Control*, SIGGRAPH 2010), which reconstructs a physically
//!   valid motion from a kinematic one by sampling the controller's targets. Every kept state is
//!   one simulated body's; the output is still one simulation.
//!
//! Its kinetics (contact forces per foot, centres of pressure, servo torques, the residual force:
//! [`crate::kinetics`]) are recorded frame by frame, those of the output lineage.

use crate::kinetics::{feet_in_contact, Kinetics};
use crate::{ControlError, ControllerConfig, ControllerKind, PoseController, TargetPath};
use body::markers::{EVAL_MARKER_COUNT, SOLES};
use body::{Figure, DOF_COUNT, Q};
use nalgebra::Vector3;
use physics::{Controller, Loads, PhysicsModel, ServoTarget, Simulator, State, StepClock};
use rand::SeedableRng;
use rayon::prelude::*;
use rand_chacha::ChaCha8Rng;

/// Settings of the re-simulation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResimulationConfig {
    /// Natural frequency of the residual force's spring on the pelvis, Hz (0: no residual force,
    /// a pure simulation between re-anchorings).
    pub residual_hz: f64,
    /// Bound of the residual force, in body weights.
    ///
    /// The defaults, 3 Hz and 0.5, were chosen on the development walks CMU 02_01 and 16_11
    /// (4 views, the physics APF 3 estimate, seed 1, the desired pose smoothed over 2 frames)
    /// among 1, 2 and 3 Hz and 0.2, 0.5 and 1 body weights: without the force the re-simulation
    /// was 68.2 and 75.3 mm from the truth (the mean 45.5 and 60.3) with 6 and 9 re-anchorings,
    /// at 3 Hz and 0.5 62.5 and 70.7 mm with 0 and 1 (at 1 body weight 3 % better on average,
    /// for twice the help). On the held-out walks s16_15 and s16_17: 75.0 → 63.4 and 90.7 → 73.9
    /// mm (the mean 58.9 and 71.7), re-anchorings 7 → 0 and 10 → 1, the force 0.33-0.34 body
    /// weights on average.
    pub residual_limit_weights: f64,
    /// Whether the residual force also acts vertically (else horizontal only, and the feet bear
    /// all of the body's weight). Off by default: on the development walks (the defaults
    /// otherwise) it made the re-simulation nearer the truth (CMU 02_01 54.5 → 53.5 mm, 16_11
    /// 60.2 → 58.3) by holding the body up (on 02_01 the ground then carried 0.87 of the body
    /// weight on average instead of 0.98). On the held-out tests: walks s16_15 63.6 → 62.9 and
    /// s16_17 96.6 → 95.6 mm, jogs 02_03 64.9 → 65.8 and s16_36 77.2 → 69.9 (the ground
    /// carrying 0.72 and 0.85 of the weight there).
    pub residual_vertical: bool,
    /// A simulated body this far from the estimate is re-anchored to it: mean distance of the 15
    /// evaluation markers, m.
    pub reanchor_distance_m: f64,
    /// Frames on either side of a frame whose estimates are averaged into its desired pose.
    /// Following the raw mean, whose frames scatter by centimetres, shakes the body. Chosen on the
    /// development walks CMU 02_01 and 16_11 (4 views, the physics APF 3 estimate, seeds 1-3,
    /// with the residual force): 0 frames 60.0 and 69.6 mm from the truth, 1 frame 58.6 and 61.8,
    /// 2 frames 62.5 and 63.6.
    pub smoothing_frames: usize,
    /// Candidate desired poses each kept state tries per frame: the smoothed estimate and
    /// `samples − 1` perturbations of it (1: the smoothed estimate alone, no search).
    ///
    /// The search's settings were chosen on the development walks CMU 02_01 and 16_11 (4 views,
    /// the physics APF 3 estimate, seeds 1-3; mm from the truth, the mean estimate 45.9 and
    /// 55.2): no search 58.6 and 61.8; the nearest of 8 each frame (beam 1) 58.7 and 61.7; 8
    /// samples, beam 4, spread 0.05 rad drawn afresh 54.4 and 59.8, 0.02 rad 53.2 and 60.0; 16
    /// and 8 (four times the cost) 52.2 and 58.8. A persistent random walk (0.8, 0.01 rad) is as
    /// near (53.3, 60.2) and jitters less (912 and 840 m/s³ against 1124 and 1038); the hop cost
    /// of 5 mm then cuts the frames on no foot from 29 to 20 % and from 16 to 11 % (at 20 mm 14
    /// % on 02_01, but 62.0 mm on 16_11) for 54.5 and 60.2 mm: the defaults.
    pub samples: usize,
    /// States kept per frame: those of the candidates whose lineages are nearest the smoothed
    /// estimate, summed over the frames so far (1: the nearest at each frame).
    pub beam: usize,
    /// Standard deviation of a perturbed candidate's step of the random walk on each joint angle
    /// and the root's orientation, rad.
    pub sample_spread_rad: f64,
    /// Share of its state's offset a candidate's desired pose keeps (the perturbations are a
    /// random walk that decays by this factor per frame; 0: each frame's are drawn afresh).
    pub sample_persistence: f64,
    /// Added to a candidate's cost (its mean marker distance to the smoothed estimate, m) when no
    /// foot bore weight over the frame ([`crate::kinetics::CONTACT_WEIGHT_SHARE`]) while the
    /// smoothed estimate had a foot down (a toe or heel marker within 3 cm of the ground): a hop
    /// where the estimate walks.
    pub hop_cost_m: f64,
    /// How the controller's target moves through each frame towards the smoothed estimate
    /// (its rates are the tracker's `[controller]`'s). Linear by default, where the physics
    /// prior keeps the paper's step: following a 30 Hz estimate with the step, the servos work
    /// in bursts at the frame rate and a planted foot chatters (the ground truth itself, followed
    /// so, has its sole points in contact only about half of each frame). Chosen on the
    /// development walks CMU 02_01 and 16_11 and the turn s16_19 (4 views, the physics APF 3
    /// estimate, seeds 1-3): the skate over the output's own contacts 0.230 → 0.158, 0.423 →
    /// 0.387 and 0.451 → 0.427 m/s, the jitter 898 → 667, 891 → 820 and 1145 → 961 m/s³, the
    /// error 54.7 → 57.3, 61.5 → 61.3 and 89.6 → 89.4 mm. On the held-out tests: the walks
    /// s16_15 and s16_17 64.7 → 63.3 and 64.2 → 62.6 mm, own skate 0.208 → 0.181 and 0.325 →
    /// 0.324 m/s; the jogs 02_03 and s16_36 67.5 → 67.1 and 73.3 → 76.9 mm.
    pub target_path: TargetPath,
    /// The servos' largest gain in the re-simulation, as a multiple of their force bounds, s/rad
    /// (the tracker's is `physics.servo_gain_s`, 1). MuJoCo integrates the servos' damping
    /// implicitly but sizes contact forces against the mass matrix alone, so a stiff servo lets
    /// a loaded foot slide: replaying one 16_11 estimate step by step, the foot box's corners in
    /// contact slid at 0.29 m/s with the gain at 1, 0.19 at 0.5, 0.11 at 0.25, 0.07 at 0.1 (and
    /// 0.13 at 1 with half the time step), where a friction of 2 instead of 1 and MuJoCo's no-slip
    /// iterations left the output's skate as it was. The tracker keeps 1: the controller's rates are
    /// set for it (at 0.3 the replays across people fell or stalled). Chosen on the development
    /// motions (4 views, the physics APF 3 estimate, seeds 1-3, means over CMU 02_01, 16_11, the
    /// turn s16_19, 16_11 on the stairs and the jog s16_35): at 1 the error 56.8 mm, the skate
    /// against the truth's contacts 0.312 m/s, the jitter 747 m/s³; at 0.3 57.6 mm, 0.257 m/s
    /// and 688 m/s³ (skate lower on all five).
    pub servo_gain_s: f64,
}

impl Default for ResimulationConfig {
    fn default() -> Self {
        ResimulationConfig { residual_hz: 3.0, residual_limit_weights: 0.5, residual_vertical: false, reanchor_distance_m: 0.1, smoothing_frames: 1, samples: 8, beam: 4, sample_spread_rad: 0.01, sample_persistence: 0.8, hop_cost_m: 0.005, target_path: TargetPath::Linear, servo_gain_s: 0.3 }
    }
}

impl ResimulationConfig {
    /// The re-simulation's controller: the tracker's `controller` with this target path.
    pub fn controller(&self, controller: ControllerConfig) -> ControllerConfig {
        ControllerConfig { target_path: self.target_path, ..controller }
    }

    /// The re-simulation's physics: the tracker's `physics` with this servo gain.
    pub fn physics(&self, physics: &physics::PhysicsConfig) -> physics::PhysicsConfig {
        physics::PhysicsConfig { servo_gain_s: self.servo_gain_s, ..physics.clone() }
    }

    /// Checks the settings; errors name the field under `section`.
    pub fn validate(&self, section: &str) -> Result<(), body::OutOfBounds> {
        use body::bounds::{count, positive, within, MAX_FRAMES, MAX_PARTICLES};
        within(&format!("{section}.residual_hz"), self.residual_hz, 0.0, 100.0)?;
        within(&format!("{section}.residual_limit_weights"), self.residual_limit_weights, 0.0, 10.0)?;
        positive(&format!("{section}.reanchor_distance_m"), self.reanchor_distance_m, 10.0)?;
        count(&format!("{section}.smoothing_frames"), self.smoothing_frames, 0, MAX_FRAMES)?;
        count(&format!("{section}.samples"), self.samples, 1, MAX_PARTICLES)?;
        count(&format!("{section}.beam"), self.beam, 1, MAX_PARTICLES)?;
        within(&format!("{section}.sample_spread_rad"), self.sample_spread_rad, 0.0, std::f64::consts::PI)?;
        within(&format!("{section}.sample_persistence"), self.sample_persistence, 0.0, 1.0)?;
        within(&format!("{section}.hop_cost_m"), self.hop_cost_m, 0.0, 10.0)?;
        positive(&format!("{section}.servo_gain_s"), self.servo_gain_s, 100.0)?;
        Ok(())
    }
}

/// The residual force on the pelvis (see the module documentation): a spring and damper towards
/// a target, bounded.
#[derive(Clone, Copy)]
struct Residual {
    /// The pelvis's target position, world, m, and velocity, m/s.
    position_m: Vector3<f64>,
    velocity_m_per_s: Vector3<f64>,
    /// Spring and damper per unit mass: s⁻² and s⁻¹.
    stiffness: f64,
    damping: f64,
    mass_kg: f64,
    limit_n: f64,
    /// Whether the force also acts vertically.
    vertical: bool,
}

/// The pose controller with the residual force on the pelvis added.
struct HeldNear<'c, 'a> {
    controller: &'c mut PoseController<'a>,
    residual: Residual,
}

impl Controller for HeldNear<'_, '_> {
    fn control(&mut self, state: &State, clock: StepClock, target: &mut ServoTarget) -> bool {
        let active = self.controller.control(state, clock, target);
        let r = &self.residual;
        let position = Vector3::new(state.q[0], state.q[1], state.q[2]);
        let velocity = Vector3::new(state.qdot[0], state.qdot[1], state.qdot[2]);
        let mut force = r.mass_kg * (r.stiffness * (r.position_m - position) + r.damping * (r.velocity_m_per_s - velocity));
        if !r.vertical {
            force.z = 0.0;
        }
        target.root_force_n = force.cap_magnitude(r.limit_n);
        active
    }
}

/// A simulator and a controller of the figure: the search simulates its candidates on as many of
/// these as it is given, in parallel (the output does not depend on how many: every candidate
/// starts from a state set exactly, [`Simulator::set_state`]).
pub struct ResimulationWorker<'m, 'a> {
    /// The simulator (of the model whose figure the estimate's poses are of).
    pub simulator: Simulator<'m>,
    /// The controller following the desired poses.
    pub controller: PoseController<'a>,
}

impl<'m> ResimulationWorker<'m, 'm> {
    /// `count` (at least one) workers on `model`, each with a hybrid controller of its figure
    /// and scene with `config`.
    pub fn pool(model: &'m PhysicsModel, config: ControllerConfig, count: usize) -> Result<Vec<Self>, ControlError> {
        (0..count.max(1))
            .map(|_| Ok(ResimulationWorker { simulator: Simulator::new(model)?, controller: PoseController::new(model.figure(), model.scene(), config, ControllerKind::Hybrid) }))
            .collect()
    }
}

/// The re-simulated estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct Resimulation {
    /// The simulated pose at every frame of the estimate.
    pub poses: Vec<Q>,
    /// The frames at which the body was re-anchored to the estimate (at the end of the frame's
    /// simulation, after its kinetics).
    pub reanchored_frames: Vec<usize>,
    /// The simulated loads of every frame after the first.
    pub kinetics: Kinetics,
}

/// The desired pose of frame `f`: the mean of the estimate over `frames` on either side (fewer
/// at the ends).
fn smoothed(estimate: &[Q], f: usize, frames: usize) -> Q {
    let (first, last) = (f.saturating_sub(frames), (f + frames).min(estimate.len() - 1));
    let count = (last - first + 1) as f64;
    std::array::from_fn(|d| estimate[first..=last].iter().map(|q| q[d]).sum::<f64>() / count)
}

/// The velocity of poses `a` to `b` over `dt_s`, m/s and rad/s.
fn velocity(a: &Q, b: &Q, dt_s: f64) -> Q {
    std::array::from_fn::<f64, DOF_COUNT, _>(|d| (b[d] - a[d]) / dt_s)
}

/// Mean distance of the 15 evaluation markers of two poses of `figure`, m.
fn marker_distance_m(figure: &Figure, a: &Q, b: &Q) -> f64 {
    evaluation_distance_m(&figure.marker_positions(a), &figure.marker_positions(b))
}

/// Mean distance of the 15 evaluation markers between two sets of the figure's markers, m.
fn evaluation_distance_m(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter().zip(b).take(EVAL_MARKER_COUNT).map(|(p, q)| (p - q).norm()).sum::<f64>() / EVAL_MARKER_COUNT as f64
}

/// An estimate with a sole point (toe or heel marker) this near the ground has a foot down, m.
const GROUNDED_HEIGHT_M: f64 = 0.03;

/// One simulated frame of a kept lineage: where it came from and what it did.
#[derive(Clone, Copy)]
struct Node {
    /// The kept state of the previous frame it was simulated from (its index there).
    parent: usize,
    pose: Q,
    loads: Loads,
    reanchored: bool,
}

/// The kept states' lineages, frame by frame: the frames that every kept lineage shares are
/// settled (they are the output's, whichever state wins at the end) and kept once, so that a long
/// estimate holds about one node a frame rather than one per kept state.
#[derive(Default)]
struct Lineages {
    /// The output lineage's frames from the first simulated one, as far as it is settled.
    settled: Vec<Node>,
    /// The frames after those, each the kept states' nodes in the order of `kept` at that frame
    /// (the first's parents are all the last settled node).
    open: std::collections::VecDeque<Vec<Node>>,
}

impl Lineages {
    /// Adds a frame's kept nodes, then settles the frames up to the last one all of them descend
    /// from a single node of.
    fn push(&mut self, nodes: Vec<Node>) {
        self.open.push_back(nodes);
        let mut alive: Vec<usize> = (0..self.open.back().map_or(0, Vec::len)).collect();
        for depth in (0..self.open.len()).rev() {
            if let [single] = alive[..] {
                // Frame `depth` has one ancestor of every kept state: it and all before it are settled.
                self.settled.extend(read_back(self.open.range(..=depth), single));
                self.open.drain(..=depth);
                return;
            }
            let nodes = &self.open[depth];
            alive = alive.iter().map(|&i| nodes[i].parent).collect();
            alive.sort_unstable();
            alive.dedup();
        }
    }

    /// The whole lineage of the kept state `best` of the last frame, from the first simulated frame.
    fn finish(mut self, best: usize) -> Vec<Node> {
        self.settled.extend(read_back(self.open.iter(), best));
        self.settled
    }
}

/// The lineage through consecutive `frames` (each the kept states' nodes) of node `last` of the
/// last frame, in frame order.
fn read_back<'n>(frames: impl DoubleEndedIterator<Item = &'n Vec<Node>>, last: usize) -> Vec<Node> {
    let mut index = last;
    let mut lineage: Vec<Node> = frames
        .rev()
        .map(|nodes| {
            let node = nodes[index];
            index = node.parent;
            node
        })
        .collect();
    lineage.reverse();
    lineage
}

/// A kept state at the end of a frame, with its lineage's summed cost (m).
struct Kept {
    state: State,
    cost_m: f64,
    /// The offset of the desired pose it was simulated with, rad (zero on the root's position).
    offset_rad: Q,
}

/// Re-simulates `estimate` (poses of the workers' figure at `times_s`, increasing, at least one)
/// from its first pose, at the velocity of its first frame, with the workers' controllers
/// following it (see the module documentation); `seed` draws the sampled candidates.
pub fn resimulate(workers: &mut [ResimulationWorker<'_, '_>], config: &ResimulationConfig, estimate: &[Q], times_s: &[f64], seed: u64) -> Result<Resimulation, ControlError> {
    let Some(model) = workers.first().map(|w| w.simulator.model()) else { return Err(ControlError::NoWorkers) };
    let (figure, scene) = (model.figure(), model.scene());
    let weight_n = figure.mass_kg() * physics::GRAVITY_M_S2;
    let omega = 2.0 * std::f64::consts::PI * config.residual_hz;
    let mut residual = Residual {
        position_m: Vector3::zeros(),
        velocity_m_per_s: Vector3::zeros(),
        stiffness: omega * omega,
        damping: 2.0 * omega,
        mass_kg: figure.mass_kg(),
        limit_n: config.residual_limit_weights * weight_n,
        vertical: config.residual_vertical,
    };
    let mut kinetics = Kinetics::new(figure.mass_kg());
    let Some(first) = estimate.first() else { return Ok(Resimulation { poses: Vec::new(), reanchored_frames: Vec::new(), kinetics }) };
    let start_velocity = match (estimate.get(1), times_s.get(1)) {
        (Some(next), Some(t)) => velocity(first, next, t - times_s[0]),
        _ => [0.0; DOF_COUNT],
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut kept = vec![Kept { state: State { q: *first, qdot: start_velocity }, cost_m: 0.0, offset_rad: [0.0; DOF_COUNT] }];
    // Per frame after the first, the kept states' frames.
    let mut history = Lineages::default();
    // The pelvis's target position of the previous frame (the smoothed estimate's), m.
    let start = smoothed(estimate, 0, config.smoothing_frames);
    let mut before_m = Vector3::new(start[0], start[1], start[2]);
    for f in 1..estimate.len() {
        let dt_s = times_s[f] - times_s[f - 1];
        let desired = smoothed(estimate, f, config.smoothing_frames);
        residual.position_m = Vector3::new(desired[0], desired[1], desired[2]);
        residual.velocity_m_per_s = (residual.position_m - before_m) / dt_s;
        before_m = residual.position_m;
        // Whether the smoothed estimate has a sole point near the ground.
        let desired_markers = figure.marker_positions(&desired);
        let grounded = SOLES.iter().flatten().any(|&m| desired_markers[m].z - scene.support_height_m(desired_markers[m].x, desired_markers[m].y) < GROUNDED_HEIGHT_M);
        // Every kept state tries the smoothed estimate and `samples − 1` perturbations of it,
        // drawn here in order so that the draws do not depend on the workers.
        let mut jobs: Vec<(usize, Q)> = Vec::with_capacity(kept.len() * config.samples);
        for (parent, from) in kept.iter().enumerate() {
            for sample in 0..config.samples {
                let mut offset_rad = from.offset_rad.map(|o| o * config.sample_persistence);
                if sample > 0 {
                    for angle in &mut offset_rad[3..] {
                        *angle += config.sample_spread_rad * body::random::gaussian(&mut rng);
                    }
                }
                jobs.push((parent, offset_rad));
            }
        }
        let chunk = jobs.len().div_ceil(workers.len());
        let (kept_before, desired_markers) = (&kept, &desired_markers);
        let mut candidates: Vec<(Node, Kept)> = workers
            .par_iter_mut()
            .zip(jobs.par_chunks(chunk))
            .flat_map_iter(|(worker, jobs)| {
                jobs.iter().map(move |&(parent, offset_rad)| {
                    let from = &kept_before[parent];
                    let target: Q = std::array::from_fn(|d| desired[d] + offset_rad[d]);
                    worker.controller.set_target(&target);
                    worker.simulator.set_state(&from.state);
                    let loads = match worker.simulator.step_with_loads(dt_s, &mut HeldNear { controller: &mut worker.controller, residual }) {
                        Ok((_, loads)) => loads,
                        // A diverged candidate is dropped; the others carry the lineage on.
                        Err(physics::PhysicsError::Diverged { .. }) => return Ok(None),
                        Err(error) => return Err(ControlError::from(error)),
                    };
                    let state = worker.simulator.state();
                    let airborne = !feet_in_contact(&loads, weight_n).contains(&true);
                    let hop_m = if airborne && grounded { config.hop_cost_m } else { 0.0 };
                    let cost_m = from.cost_m + evaluation_distance_m(&figure.marker_positions(&state.q), desired_markers) + hop_m;
                    Ok(Some((Node { parent, pose: state.q, loads, reanchored: false }, Kept { state, cost_m, offset_rad })))
                })
            })
            .filter_map(Result::transpose)
            .collect::<Result<_, ControlError>>()?;
        candidates.sort_by(|a, b| a.1.cost_m.total_cmp(&b.1.cost_m));
        candidates.truncate(config.beam);
        // A re-anchored state: the estimated pose at the velocity of the estimate's last frame.
        let anchor = State { q: estimate[f], qdot: velocity(&estimate[f - 1], &estimate[f], dt_s) };
        if candidates.is_empty() {
            // Every candidate diverged: the lineage starts again from the estimate, re-anchored,
            // with no loads for the frame.
            let node = Node { parent: 0, pose: estimate[f], loads: Loads::default(), reanchored: true };
            candidates.push((node, Kept { state: anchor, cost_m: kept[0].cost_m, offset_rad: [0.0; DOF_COUNT] }));
        }
        let mut nodes = Vec::with_capacity(candidates.len());
        kept.clear();
        for (mut node, mut state) in candidates {
            if marker_distance_m(figure, &node.pose, &estimate[f]) > config.reanchor_distance_m {
                node.pose = estimate[f];
                node.reanchored = true;
                state.state = anchor;
            }
            nodes.push(node);
            kept.push(state);
        }
        history.push(nodes);
    }
    // The lineage of the cheapest state at the end (the first kept: they are sorted).
    let lineage = history.finish(0);
    let mut poses = vec![*first];
    let mut reanchored_frames = Vec::new();
    for (f, node) in (1..).zip(&lineage) {
        kinetics.push(times_s[f - 1], times_s[f], node.loads);
        if node.reanchored {
            reanchored_frames.push(f);
        }
        poses.push(node.pose);
    }
    Ok(Resimulation { poses, reanchored_frames, kinetics })
}

#[cfg(test)]
mod tests {
    use super::*;
    use physics::{PhysicsConfig, Scene};

    /// Runs `test` with the default figure on flat ground, two workers, and an estimate that
    /// stands in the neutral pose for `frames` frames at 30 Hz (with its frame times, s).
    fn with_standing_estimate(frames: usize, test: impl FnOnce(&Figure, &mut [ResimulationWorker], Vec<Q>, &[f64])) {
        let (figure, scene) = (Figure::default(), Scene::flat());
        let model = PhysicsModel::new(&figure, &scene, &ResimulationConfig::default().physics(&PhysicsConfig::default())).unwrap();
        let mut workers = ResimulationWorker::pool(&model, ResimulationConfig::default().controller(ControllerConfig::default()), 2).unwrap();
        let times_s: Vec<f64> = (0..frames).map(|f| f as f64 / 30.0).collect();
        test(&figure, &mut workers, vec![figure.neutral_pose(); frames], &times_s);
    }

    #[test]
    fn lineages_settle_the_frames_every_kept_state_shares_and_read_back_the_winner() {
        // Three kept states a frame; frame k's node i descends from node `parents[k][i]` of
        // frame k − 1, its pose's first angle naming it (10 k + i).
        let parents: [[usize; 3]; 6] = [[0, 0, 0], [0, 1, 2], [1, 1, 2], [0, 0, 1], [1, 1, 1], [2, 0, 1]];
        let node = |k: usize, i: usize| {
            let mut pose = [0.0; DOF_COUNT];
            pose[0] = (10 * k + i) as f64;
            Node { parent: parents[k][i], pose, loads: Loads::default(), reanchored: false }
        };
        let mut lineages = Lineages::default();
        let mut settled = Vec::new();
        for k in 0..parents.len() {
            lineages.push((0..3).map(|i| node(k, i)).collect());
            settled.push(lineages.settled.len());
        }
        // Frame 3's nodes all descend from frame 1's node 1 (through frame 2's nodes 0 and 1),
        // frame 4's from frame 3's node 1: frames 0-1, then 0-3 are settled.
        assert_eq!(settled, vec![0, 0, 0, 2, 4, 4]);
        assert_eq!(lineages.open.len(), 2);
        // The read-back of frame 5's node 2, by hand: 5:2 ← 4:1 ← 3:1 ← 2:0 ← 1:1 ← 0:1.
        let names: Vec<f64> = lineages.finish(2).iter().map(|n| n.pose[0]).collect();
        assert_eq!(names, vec![1.0, 11.0, 20.0, 31.0, 41.0, 52.0]);
    }

    #[test]
    fn candidates_that_diverge_are_dropped_and_a_frame_where_all_do_is_reanchored() {
        with_standing_estimate(11, |_, workers, mut estimate, times_s| {
            // The estimate's second frame leaps far outside every joint limit, so that the start
            // velocity (the leap over 1/30 s) and that pose throw every candidate into
            // divergence until the estimate is back and still.
            for angle in &mut estimate[1][6..] {
                *angle += 1e4;
            }
            let simulation = resimulate(workers, &ResimulationConfig::default(), &estimate, times_s, 1).unwrap();
            let frames = &simulation.reanchored_frames;
            assert!(frames.contains(&1) && !frames.contains(&10), "{frames:?}");
            assert_eq!(simulation.poses.len(), estimate.len());
            assert!(simulation.poses.iter().flatten().all(|v| v.is_finite()));
        });
    }

    #[test]
    fn a_standing_estimate_is_simulated_standing_and_a_gliding_one_is_reanchored() {
        with_standing_estimate(31, |figure, workers, mut estimate, times_s| {
            // A pure simulation: no residual force, no search.
            let config = ResimulationConfig { residual_hz: 0.0, samples: 1, beam: 1, ..ResimulationConfig::default() };
            let standing = resimulate(workers, &config, &estimate, times_s, 1).unwrap();
            assert!(standing.reanchored_frames.is_empty(), "{:?}", standing.reanchored_frames);
            let drift = marker_distance_m(figure, &standing.poses[30], &estimate[30]);
            assert!(drift < 0.02, "the standing body drifted {drift:.3} m");
            // The estimate glides sideways at 1 m/s from frame 10, which a standing body cannot do:
            // it is re-anchored once it is 0.1 m behind, and again as the estimate moves on.
            for (f, q) in estimate.iter_mut().enumerate().skip(10) {
                q[1] += (f - 10) as f64 / 30.0;
            }
            let gliding = resimulate(workers, &config, &estimate, times_s, 1).unwrap();
            let frames = &gliding.reanchored_frames;
            assert!(frames.len() >= 2 && frames[0] > 12, "{frames:?}");
            assert!(frames.iter().all(|&f| gliding.poses[f] == estimate[f]));
            assert!(gliding.kinetics.frames.iter().all(|f| f.loads.residual_force_n == Vector3::zeros()), "a residual force without one configured");
            // With a residual force the glide is followed with fewer re-anchorings, the force within
            // its bound and reported.
            let helped = resimulate(workers, &ResimulationConfig::default(), &estimate, times_s, 1).unwrap();
            assert!(helped.reanchored_frames.len() < frames.len(), "{:?} against {frames:?}", helped.reanchored_frames);
            let bound_n = 0.5 * figure.mass_kg() * physics::GRAVITY_M_S2;
            let peak_n = helped.kinetics.frames.iter().map(|f| f.loads.residual_force_n.norm()).fold(0.0, f64::max);
            assert!(peak_n > 0.1 * bound_n && peak_n <= bound_n * (1.0 + 1e-9), "residual peak {peak_n:.1} N, bound {bound_n:.1} N");
            assert!(helped.kinetics.summary().residual_force_over_weight_mean > 0.0);
            // Searching over sampled desired poses: a seed gives one motion, on any number of
            // workers. (Whether the search follows nearer is measured on walks, see `samples`: a
            // standing body cannot glide, and with the balance servo at 600 N·m the search stayed
            // 0.0224 m from the glide against 0.0198 m without, 0.0214 against 0.0234 at 300,
            // while on the development walks it still took the re-simulation from 56.9 and 51.0
            // mm to 46.3 and 47.2.)
            let sampled = ResimulationConfig { samples: 8, beam: 4, ..config };
            let searched = resimulate(workers, &sampled, &estimate, times_s, 1).unwrap();
            assert_eq!(resimulate(workers, &sampled, &estimate, times_s, 1).unwrap(), searched);
            assert_eq!(resimulate(&mut workers[..1], &sampled, &estimate, times_s, 1).unwrap(), searched, "one worker and two differ");
            assert_ne!(resimulate(workers, &sampled, &estimate, times_s, 2).unwrap().poses, searched.poses);
        });
    }
}
