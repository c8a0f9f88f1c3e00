//! The motion models, written once: smooth (eq. 1), constant velocity (eq. 2), the kinematic
//! mocap prior (eq. 11) and the simulation of Algorithm 1 (the physics prior, and the passive
//! prior of §4.8). Each [`Prior`] has one deterministic step ([`MotionModel::step`]); the tracker
//! passes it a noise hook (Σ split by ρ for the physics prior, Algorithm 1 lines 5 and 10), the
//! prediction experiment passes none ([`MotionModel::rollout`]), and the noise estimate measures
//! the prior's expected next pose ([`MotionModel::expected`]). Lengths are in m, angles in rad,
//! time steps in s.

use crate::{TrackConfig, TrackError};
use body::{Figure, Q};
use control::{next_policy, ControllerConfig, ControllerKind, ExemplarDatabase, Policy, PoseController, QueryScratch, SwitchingConfig};
use physics::{PhysicsModel, Scene, Simulator, State};
use rand::Rng;

/// The motion model; named on the command line as `smooth`, `constvel`, `mocap`, `physics` and
/// `passive` ([`clap::ValueEnum`], [`std::str::FromStr`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Prior {
    /// `q_{f+1} ~ N(q_f, Σ)` (eq. 1).
    Smooth,
    /// `q_{f+1} ~ N(q_f + Δt q̇_f, Σ)` (eq. 2).
    #[value(name = "constvel")]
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
    /// Every prior, in the order the prediction experiment reports them.
    pub const ALL: [Prior; 5] = [Prior::Smooth, Prior::ConstVel, Prior::Mocap, Prior::Physics, Prior::Passive];

    /// Whether the prior needs the exemplar database of training motions.
    pub fn needs_training(self) -> bool {
        matches!(self, Prior::Mocap | Prior::Physics)
    }

    /// Whether the prior simulates the body.
    pub fn simulates(self) -> bool {
        matches!(self, Prior::Physics | Prior::Passive)
    }

    /// The policy a particle starts with.
    pub fn initial_policy(self) -> Policy {
        if self == Prior::Passive {
            Policy::Passive
        } else {
            Policy::Active
        }
    }
}

impl std::str::FromStr for Prior {
    type Err = String;

    /// The prior of a command-line name.
    fn from_str(name: &str) -> Result<Self, String> {
        <Prior as clap::ValueEnum>::from_str(name, false)
    }
}

/// A dynamic pose with what the prior carries from frame to frame.
#[derive(Clone, Copy, Debug)]
pub struct MotionState {
    /// Pose and velocity (m, rad, m/s, rad/s).
    pub state: State,
    /// The control policy (physics prior).
    pub policy: Policy,
    /// The exemplar the active policy followed last, when it follows one ([`ExemplarDatabase::follow`]).
    pub cursor: Option<usize>,
}

impl MotionState {
    /// `state` with `prior`'s initial policy and no followed exemplar.
    pub fn start(prior: Prior, state: State) -> Self {
        MotionState { state, policy: prior.initial_policy(), cursor: None }
    }
}

/// One step's outcome.
#[derive(Clone, Copy, Debug)]
pub struct Step {
    /// The next dynamic pose (the policy is switched by [`MotionModel::switch`]).
    pub next: MotionState,
    /// Whether the simulation had an impact (false for the kinematic priors).
    pub impact: bool,
}

/// The buffers one thread steps a prior with: a simulator (which also checks poses for
/// penetration), the controller of the active policy and the exemplar query's scratch.
pub struct MotionTools<'m> {
    /// The simulator.
    pub simulator: Simulator<'m>,
    controller: Option<PoseController<'m>>,
    scratch: QueryScratch,
}

/// A prior with the exemplar database it predicts with.
#[derive(Clone, Copy)]
enum Kind<'a> {
    Smooth,
    ConstVel,
    Mocap(&'a ExemplarDatabase),
    Physics(&'a ExemplarDatabase),
    Passive,
}

/// A prior with what it steps with: the figure, the scene, the exemplar database, the
/// controller and the policy switching.
#[derive(Clone, Copy)]
pub struct MotionModel<'a> {
    prior: Prior,
    kind: Kind<'a>,
    figure: &'a Figure,
    scene: &'a Scene,
    controller: ControllerConfig,
    switching: SwitchingConfig,
    rho: f64,
}

impl<'a> MotionModel<'a> {
    /// `config`'s prior (with its controller, switching and noise split ρ) of `figure` in
    /// `scene`. Fails when the prior needs a `database` and has none.
    pub fn new(config: &TrackConfig, figure: &'a Figure, scene: &'a Scene, database: Option<&'a ExemplarDatabase>) -> Result<Self, TrackError> {
        let prior = config.prior;
        let kind = match (prior, database) {
            (Prior::Smooth, _) => Kind::Smooth,
            (Prior::ConstVel, _) => Kind::ConstVel,
            (Prior::Passive, _) => Kind::Passive,
            (Prior::Mocap, Some(database)) => Kind::Mocap(database),
            (Prior::Physics, Some(database)) => Kind::Physics(database),
            (Prior::Mocap | Prior::Physics, None) => return Err(TrackError::NeedsTraining { prior }),
        };
        Ok(MotionModel { prior, kind, figure, scene, controller: config.controller, switching: config.switching, rho: config.rho })
    }

    /// The prior.
    pub fn prior(&self) -> Prior {
        self.prior
    }

    /// The buffers of one thread, simulating in `physics` (a model of this figure and scene).
    pub fn tools<'m>(&self, physics: &'m PhysicsModel) -> Result<MotionTools<'m>, TrackError>
    where
        'a: 'm,
    {
        let controller = (self.prior == Prior::Physics).then(|| PoseController::new(self.figure, self.scene, self.controller, ControllerKind::Hybrid));
        Ok(MotionTools { simulator: Simulator::new(physics)?, controller, scratch: QueryScratch::default() })
    }

    /// The pose the prior expects `dt` after (q, q̇) without noise, with the ground at `ground_m`,
    /// as the noise estimate measures it: the kinematic priors' step; for the physics prior the
    /// regression's desired pose; for the passive prior constant velocity (over one frame a
    /// passive body is nearly that: gravity moves it by g·Δt²/2, 5 mm at 1/30 s).
    pub fn expected(&self, q: &Q, qdot: &Q, dt: f64, ground_m: f64, scratch: &mut QueryScratch) -> Q {
        match self.kind {
            Kind::Smooth => *q,
            Kind::ConstVel | Kind::Passive => std::array::from_fn(|d| q[d] + dt * qdot[d]),
            Kind::Mocap(database) => root_kept(database.predict(q, qdot, ground_m, scratch), q),
            Kind::Physics(database) => database.predict(q, qdot, ground_m, scratch),
        }
    }

    /// One step of `dt` from `from`. `noise(pose, share, rng)` perturbs a pose with `share` of
    /// the noise variance: the kinematic priors' next pose with all of it, the physics prior's
    /// desired pose with ρ and its simulated pose with 1 − ρ (Algorithm 1, lines 5 and 10), the
    /// passive prior's simulated pose with all of it. A diverged simulation is an error.
    pub fn step<R: Rng>(&self, from: &MotionState, dt: f64, tools: &mut MotionTools, rng: &mut R, noise: &mut impl FnMut(Q, f64, &mut R) -> Q) -> Result<Step, TrackError> {
        if self.prior.simulates() {
            tools.simulator.set_state(&from.state);
        }
        self.advance(from, dt, tools, rng, noise)
    }

    /// [`MotionModel::step`] from the state the simulator holds (for the simulated priors).
    fn advance<R: Rng>(&self, from: &MotionState, dt: f64, tools: &mut MotionTools, rng: &mut R, noise: &mut impl FnMut(Q, f64, &mut R) -> Q) -> Result<Step, TrackError> {
        let (q, qdot) = (&from.state.q, &from.state.qdot);
        if !self.prior.simulates() {
            // Only the exemplar regression looks at the ground.
            let ground = if self.prior.needs_training() { self.scene.ground_under_feet_m(self.figure, q) } else { self.scene.ground.height_m };
            let expected = match self.kind {
                // The tracker's kinematic prior also holds unfamiliar poses (RegressionConfig::unfamiliar_distance).
                Kind::Mocap(database) => root_kept(database.propose_blend(q, qdot, ground, rng, &mut tools.scratch), q),
                _ => self.expected(q, qdot, dt, ground, &mut tools.scratch),
            };
            let next = noise(expected, 1.0, rng);
            let qdot: Q = std::array::from_fn(|d| (next[d] - q[d]) / dt);
            return Ok(Step { next: MotionState { state: State { q: next, qdot }, ..*from }, impact: false });
        }
        let simulator = &mut tools.simulator;
        let mut cursor = from.cursor;
        let report = match (from.policy, tools.controller.as_mut(), self.kind) {
            (Policy::Active, Some(controller), Kind::Physics(database)) => {
                let ground = controller.ground_m(q);
                let desired = noise(database.propose(q, qdot, ground, &mut cursor, rng, &mut tools.scratch), self.rho, rng);
                controller.set_target(&desired);
                simulator.step(dt, controller)?
            }
            _ => simulator.step(dt, &mut physics::Passive)?,
        };
        let simulated = simulator.state();
        // The physics prior put a share ρ of the noise on the desired pose (Algorithm 1, line 5)
        // and puts the rest on the state (line 10); the passive prior has no desired pose.
        let state_share = if self.prior == Prior::Passive { 1.0 } else { 1.0 - self.rho };
        let next_q = noise(simulated.q, state_share, rng);
        let next_qdot: Q = std::array::from_fn(|d| simulated.qdot[d] + (next_q[d] - simulated.q[d]) / dt);
        Ok(Step { next: MotionState { state: State { q: next_q, qdot: next_qdot }, policy: from.policy, cursor }, impact: report.impact })
    }

    /// The next policy after a step with or without an impact: drawn for the physics prior
    /// (§3.2.2, Table 1), unchanged for the others.
    pub fn switch(&self, policy: Policy, impact: bool, rng: &mut impl Rng) -> Policy {
        if self.prior == Prior::Physics {
            next_policy(&self.switching, impact, rng)
        } else {
            policy
        }
    }

    /// The poses of `steps` noiseless steps of `dt` from `start` (the start included), with the
    /// policy held (the prediction experiment of §4.2), simulated in `physics`.
    pub fn rollout(&self, physics: &PhysicsModel, start: &State, steps: usize, dt: f64, rng: &mut impl Rng) -> Result<Vec<Q>, TrackError> {
        let mut tools = self.tools(physics)?;
        let mut state = MotionState::start(self.prior, *start);
        let mut poses = vec![start.q];
        if self.prior.simulates() {
            tools.simulator.set_state(start);
        }
        for _ in 0..steps {
            state = self.advance(&state, dt, &mut tools, rng, &mut |q, _, _| q)?.next;
            poses.push(state.state.q);
        }
        Ok(poses)
    }
}

/// The kinematic mocap prior's next pose (eq. 11): the regression's, with the root where it was
/// (it moves by noise only).
fn root_kept(mut next: Q, q: &Q) -> Q {
    next[..3].copy_from_slice(&q[..3]);
    next
}
