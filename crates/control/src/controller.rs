//! Motion controllers (§3.2.2): the hybrid constraint-based controller of the paper (eq. 5-9,
//! Fig. 6) and the traditional joint-angle tracker it is compared with (Fig. 5). Both are
//! [`physics::Controller`]s, re-solved before every physics time step.
//!
//! Rates: the paper's c_α = 0.5 and c_β = 0.2 are read as the fractions of the remaining toe and
//! joint errors to remove per control step of [`ControllerConfig::reference_step_s`], that is
//! rates `c / h_ref` in s⁻¹, independent of the physics step actually used. The paper chose its
//! c "so that the controller can replay training motions" (footnote 3); we chose h_ref = 1/540 s
//! the same way: with `dynatrack replay` of CMU 02_01 (trained on 02_01 and 02_02), rates of
//! 0.3-0.35 × 360 s⁻¹ for the joints (here 0.2 × 540 = 108 s⁻¹, toes 270 s⁻¹) keep the figure
//! walking at about 1 m/s, while 0.25 × 360 or 0.4 × 360 stall it within a second.
//!
//! The hybrid solve (first-order inverse dynamics): with the root's velocity held at its current
//! value (eq. 7), the 25 joint rates x minimize
//! `Σ_toes |J_toe,joints x + J_toe,root q̇_root − ż*|² + Σ_joints (x − q̇*)²`, where
//! `ż* = −λ_α (z − z_d)` (eq. 5) and `q̇* = −λ_β (q − q_d)` (eq. 6), subject to the joint limits
//! one control step ahead (eq. 8): `(q_min − q)/h ≤ x ≤ (q_max − q)/h`. The normal equations are
//! solved through the Woodbury identity (six toe rows against 25 rates), and limits enter by an
//! active set (a rate that would cross a limit is fixed
//! at the rate that reaches it and the rest re-solved). The solution is the servo target (eq. 9);
//! the root's orientation is servoed towards q_d's ("simple balancing", footnote 2).
//!
//! Within a step the target is q_d itself ([`TargetPath::Step`], the paper's eq. 5-6, what the
//! physics prior runs) or moves from the step's start pose to q_d at constant pace with that pace
//! fed forward ([`TargetPath::Linear`], what the re-simulation runs; see
//! `ResimulationConfig::target_path` for what it measured).

use body::markers::{LEFT_TOE, RIGHT_TOE};
use body::{Figure, DOF_COUNT, Q, ROOT_DOF_COUNT};
use nalgebra::{SMatrix, SVector, Vector3};
use physics::{Controller, Scene, ServoTarget, State, StepClock};

const JOINTS: usize = DOF_COUNT - ROOT_DOF_COUNT;

/// Settings of the controllers.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// Fraction of the toe-marker error removed per reference step (eq. 5).
    pub c_alpha: f64,
    /// Fraction of the joint-angle error removed per reference step (eq. 6).
    pub c_beta: f64,
    /// The control step the fractions refer to, s.
    pub reference_step_s: f64,
    /// How the target moves over a step towards the desired pose. The physics prior keeps the
    /// paper's step: linear was level on the development motions CMU 02_01, 16_11 and the turn
    /// s16_19 (4 views, physics APF 3, seeds 1-3: 46.9, 55.5 and 84.0 → 46.7, 58.9 and 80.4 mm;
    /// the active policy's prediction, pelvis-relative, 74.5, 64.0 and 83.2 → 66.1, 65.1 and
    /// 83.5 mm; the replay trained on other subjects, 58.1 → 74.7 mm on 02_01, 16_11 stalling
    /// either way); with 03_01 left out of the walks' training (`scripts/cross-subject.sh`),
    /// tracking 45.9, 55.6 and 82.7 → 45.9, 58.6 and 80.9 mm, the prediction 62.6, 52.9 and 87.9
    /// → 59.1, 51.2 and 85.6 mm. The re-simulation moves it linearly
    /// (`ResimulationConfig::target_path`).
    pub target_path: TargetPath,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig { c_alpha: 0.5, c_beta: 0.2, reference_step_s: 1.0 / 540.0, target_path: TargetPath::Step }
    }
}

impl ControllerConfig {
    /// Checks the settings; errors name the field under `section`.
    pub fn validate(&self, section: &str) -> Result<(), body::OutOfBounds> {
        use body::bounds::{positive, within};
        within(&format!("{section}.c_alpha"), self.c_alpha, 0.0, 1.0)?;
        within(&format!("{section}.c_beta"), self.c_beta, 0.0, 1.0)?;
        positive(&format!("{section}.reference_step_s"), self.reference_step_s, 1.0)?;
        Ok(())
    }
}

/// The target the controller servos towards within one simulated step (one frame) of duration
/// Δt, given the desired pose q_d at its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetPath {
    /// q_d itself for the whole step (eq. 5-6 as the paper writes them): the error is removed
    /// at the controller's rates early in the step and the body then waits, so a 30 Hz stream
    /// of desired poses drives the servos in bursts at the frame rate.
    #[default]
    Step,
    /// The straight line from the pose at the step's start q₀ to q_d: at time t into the step the
    /// target is `q₀ + (q_d − q₀) t/Δt` with its velocity `(q_d − q₀)/Δt` fed forward
    /// (`q̇* = (q_d − q₀)/Δt − λ_β (q − q_target(t))`, and so for the toes), so the body
    /// moves through the step at the desired pace instead of in bursts.
    Linear,
}

/// Which controller follows the desired pose (named `hybrid` and `joint`: [`clap::ValueEnum`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Joint angles and toe markers (the paper's).
    Hybrid,
    /// Joint angles only (the traditional one).
    Joint,
}

/// The target at a time into a step.
struct MovingTarget {
    /// The target pose, and its velocity (fed forward), rad or m and per s.
    pose: Q,
    velocity: Q,
    /// Per toe marker, its target position and velocity, m and m/s.
    toes: [(Vector3<f64>, Vector3<f64>); 2],
}

/// A controller following a desired pose q_d through the servos.
pub struct PoseController<'a> {
    figure: &'a Figure,
    scene: &'a Scene,
    config: ControllerConfig,
    kind: ControllerKind,
    desired: Q,
    toe_targets: [Vector3<f64>; 2],
    /// With [`TargetPath::Linear`], the pose and toe positions at the start of the current step
    /// (taken at its first time step).
    start: Option<(Q, [Vector3<f64>; 2])>,
}

impl<'a> PoseController<'a> {
    /// A controller for `figure` in `scene`; set a target with [`PoseController::set_target`].
    pub fn new(figure: &'a Figure, scene: &'a Scene, config: ControllerConfig, kind: ControllerKind) -> Self {
        let neutral = figure.neutral_pose();
        let mut controller = PoseController { figure, scene, config, kind, desired: neutral, toe_targets: [Vector3::zeros(); 2], start: None };
        controller.set_target(&neutral);
        controller
    }

    /// Sets the desired pose q_d; the toe targets are its toe positions, raised out of the scene.
    pub fn set_target(&mut self, desired: &Q) {
        self.desired = *desired;
        self.start = None;
        let markers = self.figure.marker_positions(desired);
        for (slot, marker) in self.toe_targets.iter_mut().zip([LEFT_TOE, RIGHT_TOE]) {
            let mut z = markers[marker];
            z.z = z.z.max(self.scene.support_height_m(z.x, z.y));
            *slot = z;
        }
    }

    /// The ground under the feet of a figure in pose `q` (see [`Scene::ground_under_feet_m`]),
    /// m: where the exemplar prior's level walking is put.
    pub fn ground_m(&self, q: &Q) -> f64 {
        self.scene.ground_under_feet_m(self.figure, q)
    }

    /// The desired pose.
    pub fn target(&self) -> &Q {
        &self.desired
    }

    /// Where the target is `clock` into a step (see [`TargetPath`]).
    fn moving_target(&self, clock: StepClock) -> MovingTarget {
        match self.start {
            Some((q0, toes0)) if self.config.target_path == TargetPath::Linear && clock.duration_s > 0.0 => {
                let share = (clock.elapsed_s / clock.duration_s).clamp(0.0, 1.0);
                let q0: Q = std::array::from_fn(|d| if (3..ROOT_DOF_COUNT).contains(&d) { body::euler::unwrap_near(q0[d], self.desired[d]) } else { q0[d] });
                let pose = std::array::from_fn(|d| q0[d] + (self.desired[d] - q0[d]) * share);
                let velocity = std::array::from_fn(|d| (self.desired[d] - q0[d]) / clock.duration_s);
                let toes = std::array::from_fn(|t| (toes0[t] + (self.toe_targets[t] - toes0[t]) * share, (self.toe_targets[t] - toes0[t]) / clock.duration_s));
                MovingTarget { pose, velocity, toes }
            }
            _ => MovingTarget { pose: self.desired, velocity: [0.0; DOF_COUNT], toes: self.toe_targets.map(|t| (t, Vector3::zeros())) },
        }
    }

    /// The joint rates for `state`, `clock` into a step, solved as described in the module
    /// documentation.
    pub fn joint_rates(&self, state: &State, clock: StepClock) -> [f64; JOINTS] {
        self.rates_towards(state, &self.moving_target(clock))
    }

    /// The joint rates for `state` towards `moving`, the target at this time into the step.
    fn rates_towards(&self, state: &State, moving: &MovingTarget) -> [f64; JOINTS] {
        let h = self.config.reference_step_s;
        let (rate_alpha, rate_beta) = (self.config.c_alpha / h, self.config.c_beta / h);
        let limits = self.figure.limits();
        let q = &state.q;
        let MovingTarget { pose, velocity: feedforward, toes: toe_targets } = moving;
        let mut desired = [0.0; JOINTS];
        let (mut lower, mut upper) = ([0.0; JOINTS], [0.0; JOINTS]);
        for k in 0..JOINTS {
            let d = ROOT_DOF_COUNT + k;
            desired[k] = feedforward[d] - rate_beta * (q[d] - pose[d]);
            lower[k] = ((limits.lower[d] - q[d]) / h).min(0.0);
            upper[k] = ((limits.upper[d] - q[d]) / h).max(0.0);
        }
        if self.kind == ControllerKind::Joint {
            return std::array::from_fn(|k| desired[k].clamp(lower[k], upper[k]));
        }
        let frames = self.figure.forward(q);
        let mut toes = SMatrix::<f64, TOE_ROWS, JOINTS>::zeros();
        let mut wanted = SVector::<f64, TOE_ROWS>::zeros();
        let root_rate = SVector::<f64, ROOT_DOF_COUNT>::from_column_slice(&state.qdot[..ROOT_DOF_COUNT]);
        for (t, (marker, (target, toe_velocity))) in [LEFT_TOE, RIGHT_TOE].into_iter().zip(toe_targets).enumerate() {
            let m = &self.figure.markers()[marker];
            let z = frames.point(m.segment, &m.offset);
            // A toe facing a rise is lifted over it, and its rows weigh more than the joints'.
            let (target, weight) = match self.lifted(&z, target, q[3]) {
                Some(lifted) => (lifted, TOE_PRIORITY),
                None => (*target, 1.0),
            };
            let jacobian = frames.point_jacobian(m.segment, &z);
            toes.fixed_view_mut::<3, JOINTS>(3 * t, 0).copy_from(&(jacobian.fixed_columns::<JOINTS>(ROOT_DOF_COUNT) * weight));
            let root_part = jacobian.fixed_columns::<ROOT_DOF_COUNT>(0);
            wanted.fixed_rows_mut::<3>(3 * t).copy_from(&((toe_velocity - rate_alpha * (z - target) - root_part * root_rate) * weight));
        }
        solve_boxed(&toes, &wanted, &SVector::from(desired), &lower, &upper)
    }
}

impl PoseController<'_> {
    /// The toe target lifted over a rise of the scene ahead of the toe (Fig. 6, step 3, for
    /// steps): when the surface within [`TOE_LOOKAHEAD_M`] ahead of the toe, along the figure's
    /// heading (rad), is higher than the surface under it, the target raised to
    /// [`TOE_CLEARANCE_M`] above that rise; None when nothing rises ahead or the target is
    /// higher already.
    fn lifted(&self, toe: &Vector3<f64>, target: &Vector3<f64>, heading: f64) -> Option<Vector3<f64>> {
        if self.scene.boxes.is_empty() {
            // Level ground: nothing rises (and nothing is computed on this per-step path).
            return None;
        }
        let forward = nalgebra::Vector2::new(heading.cos(), heading.sin());
        let under_toe = self.scene.support_height_m(toe.x, toe.y);
        let highest = (1..=TOE_LOOKAHEAD_SAMPLES)
            .map(|k| toe.xy() + forward * (TOE_LOOKAHEAD_M * k as f64 / TOE_LOOKAHEAD_SAMPLES as f64))
            .map(|p| self.scene.support_height_m(p.x, p.y))
            .fold(under_toe, f64::max);
        let clear = highest + TOE_CLEARANCE_M;
        (highest > under_toe && clear > target.z).then(|| Vector3::new(target.x, target.y, clear))
    }
}

/// How far ahead of a toe the scene is searched for a rise, m. With the next two constants,
/// chosen on replays of a CMU walk carried onto stairs (`synth --onto-scene`, the exemplars
/// queried above the ground under the feet): the replay climbs all three of 9 cm steps (4.4 m
/// covered instead of 0.5 m); on 12 and 15 cm risers it gets 0.7 and 0.9 m instead of 0.3 and 0.4.
pub const TOE_LOOKAHEAD_M: f64 = 0.2;

/// Height above a rise ahead that a toe target is lifted to, m.
pub const TOE_CLEARANCE_M: f64 = 0.03;

/// Weight of a lifted toe's rows against the joint rows: the level-walking exemplars' joint
/// angles would otherwise keep the foot low.
pub const TOE_PRIORITY: f64 = 30.0;

/// Points sampled ahead of a toe.
const TOE_LOOKAHEAD_SAMPLES: usize = 6;

/// Rows of the toe objective: 3 per toe marker.
const TOE_ROWS: usize = 6;

/// `argmin |G x − w|² + |x − d|²` within `[lower, upper]`, by an active set: a rate that leaves
/// its bounds is fixed at the bound it crossed and the rest re-solved. Each solve of the normal
/// equations `(I + G_Fᵀ G_F) x_F = r_F` over the free rates F uses the Woodbury identity
/// `(I + G_Fᵀ G_F)⁻¹ = I − G_Fᵀ (I + G_F G_Fᵀ)⁻¹ G_F`: a 6×6 Cholesky instead of a 25×25 one.
fn solve_boxed(g: &SMatrix<f64, TOE_ROWS, JOINTS>, w: &SVector<f64, TOE_ROWS>, d: &SVector<f64, JOINTS>, lower: &[f64; JOINTS], upper: &[f64; JOINTS]) -> [f64; JOINTS] {
    let b = d + g.transpose() * w;
    let mut fixed: [Option<f64>; JOINTS] = [None; JOINTS];
    let mut x = [0.0; JOINTS];
    for _ in 0..6 {
        let mut g_free = *g;
        let mut fixed_values = SVector::<f64, JOINTS>::zeros();
        for (k, value) in fixed.iter().enumerate() {
            if let Some(value) = value {
                g_free.column_mut(k).fill(0.0);
                fixed_values[k] = *value;
            }
        }
        // The free rows' right-hand side, with the fixed rates moved over.
        let r = b - g_free.transpose() * (g * fixed_values);
        let Some(small) = (SMatrix::<f64, TOE_ROWS, TOE_ROWS>::identity() + g_free * g_free.transpose()).cholesky() else {
            // Only on non-finite input: each rate on its own.
            return std::array::from_fn(|k| (b[k] / (1.0 + g.column(k).norm_squared())).clamp(lower[k], upper[k]));
        };
        let solution = r - g_free.transpose() * small.solve(&(g_free * r));
        let mut changed = false;
        for k in 0..JOINTS {
            x[k] = fixed[k].unwrap_or(solution[k]);
            if fixed[k].is_none() && (x[k] < lower[k] || x[k] > upper[k]) {
                fixed[k] = Some(x[k].clamp(lower[k], upper[k]));
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    std::array::from_fn(|k| x[k].clamp(lower[k], upper[k]))
}

impl Controller for PoseController<'_> {
    fn control(&mut self, state: &State, clock: StepClock, target: &mut ServoTarget) -> bool {
        if clock.elapsed_s == 0.0 && self.config.target_path == TargetPath::Linear {
            let markers = self.figure.marker_positions(&state.q);
            self.start = Some((state.q, [markers[LEFT_TOE], markers[RIGHT_TOE]]));
        }
        let moving = self.moving_target(clock);
        let rates = self.rates_towards(state, &moving);
        target.qdot[ROOT_DOF_COUNT..].copy_from_slice(&rates);
        let rate_beta = self.config.c_beta / self.config.reference_step_s;
        let MovingTarget { pose, velocity: feedforward, .. } = moving;
        for d in 3..ROOT_DOF_COUNT {
            let error = body::euler::unwrap_near(state.q[d], pose[d]) - pose[d];
            target.qdot[d] = feedforward[d] - rate_beta * error;
        }
        target.qdot[..3].fill(0.0);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_toe_facing_a_riser_is_lifted_over_it_and_left_alone_elsewhere() {
        let figure = Figure::default();
        // A 0.12 m step whose riser is at x = 1, the figure heading along +x.
        let stairs = Scene::stairs(1, 0.12, 0.5, 1.0);
        let controller = PoseController::new(&figure, &stairs, ControllerConfig::default(), ControllerKind::Hybrid);
        let target = Vector3::new(0.95, 0.0, 0.05);
        let lifted = controller.lifted(&Vector3::new(0.9, 0.0, 0.04), &target, 0.0).expect("a riser 10 cm ahead");
        assert!((lifted.z - (0.12 + TOE_CLEARANCE_M)).abs() < 1e-12, "lifted to {}", lifted.z);
        assert_eq!(lifted.xy(), target.xy());
        // Heading away from the riser, far from it, on the step itself, or on level ground: no lift.
        assert_eq!(controller.lifted(&Vector3::new(0.9, 0.0, 0.04), &target, std::f64::consts::PI), None);
        assert_eq!(controller.lifted(&Vector3::new(0.2, 0.0, 0.04), &target, 0.0), None);
        assert_eq!(controller.lifted(&Vector3::new(1.2, 0.0, 0.13), &Vector3::new(1.3, 0.0, 0.13), 0.0), None);
        let flat = Scene::flat();
        let level = PoseController::new(&figure, &flat, ControllerConfig::default(), ControllerKind::Hybrid);
        assert_eq!(level.lifted(&Vector3::new(0.9, 0.0, 0.04), &target, 0.0), None);
    }

    #[test]
    fn feasible_objectives_are_met_and_limits_respected() {
        let figure = Figure::default();
        let scene = Scene::flat();
        let mut q = figure.neutral_pose();
        q[2] += 0.3;
        let mut desired = q;
        for (name, change) in [("lhip_y", -0.01), ("rknee_y", 0.01), ("lknee_y", 0.005), ("rhip_x", -0.004)] {
            desired[body::skeleton::dof_index(name).unwrap()] += change;
        }
        // With equal rates and small errors the toe and joint objectives agree (toe targets come
        // from q_d): the solution must meet both.
        let config = ControllerConfig { c_alpha: 0.2, c_beta: 0.2, ..ControllerConfig::default() };
        let mut controller = PoseController::new(&figure, &scene, config, ControllerKind::Hybrid);
        controller.set_target(&desired);
        let state = State::at_rest(q);
        let rates = controller.joint_rates(&state, StepClock { elapsed_s: 0.0, duration_s: 1.0 / 30.0 });
        let rate = config.c_beta / config.reference_step_s;
        let mut qdot = [0.0; DOF_COUNT];
        for k in 0..JOINTS {
            let d = ROOT_DOF_COUNT + k;
            let wanted = -rate * (q[d] - desired[d]);
            assert!((rates[k] - wanted).abs() < 0.02 * 0.01 * rate, "{}: {} vs {}", body::DOF_NAMES[d], rates[k], wanted);
            qdot[d] = rates[k];
        }
        let frames = figure.forward(&q);
        let (now, goal) = (figure.marker_positions(&q), figure.marker_positions(&desired));
        for toe in [LEFT_TOE, RIGHT_TOE] {
            let velocity = figure.marker_jacobian(&frames, toe) * SVector::<f64, DOF_COUNT>::from_column_slice(&qdot);
            let wanted = -rate * (now[toe] - goal[toe]);
            assert!((velocity - wanted).norm() < 0.02 * wanted.norm() + 1e-6, "toe {toe}: {velocity} vs {wanted}");
        }
        // Against a limit, the rate stops at the limit.
        let mut at_limit = q;
        let knee = body::skeleton::dof_index("lknee_y").unwrap();
        at_limit[knee] = figure.limits().upper[knee] - 1e-4;
        let mut beyond = at_limit;
        beyond[knee] = figure.limits().upper[knee] + 1.0;
        controller.set_target(&beyond);
        let rates = controller.joint_rates(&State::at_rest(at_limit), StepClock { elapsed_s: 0.0, duration_s: 1.0 / 30.0 });
        let h = config.reference_step_s;
        assert!(at_limit[knee] + h * rates[knee - ROOT_DOF_COUNT] <= figure.limits().upper[knee] + 1e-9);
    }

    #[test]
    fn a_linear_target_moves_at_the_desired_pace_through_the_step_and_a_stepped_one_waits_there() {
        let figure = Figure::default();
        let scene = Scene::flat();
        let start = figure.neutral_pose();
        let (knee, heading) = (body::skeleton::dof_index("lknee_y").unwrap(), 3);
        let mut desired = start;
        desired[knee] += 0.1;
        desired[heading] += 0.05;
        let duration_s = 1.0 / 30.0;
        let rate = ControllerConfig::default().c_beta / ControllerConfig::default().reference_step_s;
        for path in [TargetPath::Step, TargetPath::Linear] {
            let config = ControllerConfig { target_path: path, ..ControllerConfig::default() };
            let mut controller = PoseController::new(&figure, &scene, config, ControllerKind::Joint);
            controller.set_target(&desired);
            let mut target = ServoTarget::default();
            // At the step's start, at rest in the start pose.
            controller.control(&State::at_rest(start), StepClock { elapsed_s: 0.0, duration_s }, &mut target);
            let pace = [0.1 / duration_s, 0.05 / duration_s];
            let expected = match path {
                TargetPath::Step => [rate * 0.1, rate * 0.05],
                TargetPath::Linear => pace,
            };
            assert!((target.qdot[knee] - expected[0]).abs() < 1e-9 && (target.qdot[heading] - expected[1]).abs() < 1e-9, "{path:?}: {:?}", [target.qdot[knee], target.qdot[heading]]);
            // Halfway, on the line at its pace: the linear target asks for the pace and no more;
            // the stepped one for the rate times what is left.
            let mut halfway = State::at_rest(start);
            halfway.q[knee] += 0.05;
            halfway.q[heading] += 0.025;
            halfway.qdot[knee] = pace[0];
            controller.control(&halfway, StepClock { elapsed_s: duration_s / 2.0, duration_s }, &mut target);
            let expected = match path {
                TargetPath::Step => [rate * 0.05, rate * 0.025],
                TargetPath::Linear => pace,
            };
            assert!((target.qdot[knee] - expected[0]).abs() < 1e-9 && (target.qdot[heading] - expected[1]).abs() < 1e-9, "{path:?} halfway: {:?}", [target.qdot[knee], target.qdot[heading]]);
        }
    }

    #[test]
    fn woodbury_solve_matches_the_dense_normal_equations() {
        let g = SMatrix::<f64, TOE_ROWS, JOINTS>::from_fn(|i, k| ((i * 7 + k * 3) as f64 * 0.37).sin() * 0.6);
        let w = SVector::<f64, TOE_ROWS>::from_fn(|i, _| (i as f64 * 1.3).cos());
        let d = SVector::<f64, JOINTS>::from_fn(|k, _| (k as f64 * 0.7).sin());
        let dense = (SMatrix::<f64, JOINTS, JOINTS>::identity() + g.transpose() * g).cholesky().unwrap().solve(&(d + g.transpose() * w));
        let free = solve_boxed(&g, &w, &d, &[-1e9; JOINTS], &[1e9; JOINTS]);
        for k in 0..JOINTS {
            assert!((free[k] - dense[k]).abs() < 1e-10, "rate {k}: {} vs {}", free[k], dense[k]);
        }
        // Bounding one rate: the others minimise the objective with it fixed at its bound.
        let (mut lower, upper) = ([-1e9; JOINTS], [1e9; JOINTS]);
        lower[4] = dense[4] + 0.5;
        let bounded = solve_boxed(&g, &w, &d, &lower, &upper);
        assert!((bounded[4] - lower[4]).abs() < 1e-12);
        let objective = |x: &[f64; JOINTS]| {
            let x = SVector::<f64, JOINTS>::from_column_slice(x);
            (g * x - w).norm_squared() + (x - d).norm_squared()
        };
        for k in (0..JOINTS).filter(|&k| k != 4) {
            for step in [-1e-4, 1e-4] {
                let mut moved = bounded;
                moved[k] += step;
                assert!(objective(&moved) >= objective(&bounded) - 1e-12, "rate {k} can still improve");
            }
        }
    }
}
