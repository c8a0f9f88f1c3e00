//! Simulating one particle: a [`PhysicsModel`] (the compiled MuJoCo model of a figure in a
//! scene, shared by all threads) and a [`Simulator`] per thread (its own MuJoCo data buffer).
//!
//! State goes in and out as the figure's (q, q̇): the root's Euler angles and their rates are
//! converted to and from MuJoCo's free-joint quaternion and body-frame angular velocity; every
//! other coordinate maps one to one. A step of Δt runs whole MuJoCo time steps and calls the
//! [`Controller`] before each one with the current state (§3.2.3), so it can re-plan.
//!
//! The servos (see [`crate::model`]) follow the controller's desired velocities q̇_d; with the
//! balance servo on, the root's angular velocity follows the target's root rates (footnote 2 of
//! the paper). A passive step applies no motor force: each simulator owns a copy of the compiled
//! model (a few hundred kB) so that it can switch actuation off, and set the time step so that a
//! step lasts exactly the requested duration, without touching other threads.

use crate::loads::{LoadSum, Loads};
use crate::model::{foot_geom_names, mjcf, scene_box_name, PhysicsConfig, GROUND_GEOM};
use crate::scene::Scene;
use crate::PhysicsError;
use body::euler::{euler_rate_matrix, euler_rates_from_angular_velocity, root_euler_from_quaternion, root_quaternion, ROOT_AXES};
use body::{Figure, Segment, DOF_COUNT, JOINT_DOF_COUNT, Q, ROOT_DOF_COUNT};
use mujoco_rs::prelude::*;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// A dynamic pose: generalized coordinates and their velocities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Coordinates, m and rad.
    pub q: Q,
    /// Their time derivatives, m/s and rad/s.
    pub qdot: Q,
}

impl State {
    /// A pose at rest.
    pub fn at_rest(q: Q) -> Self {
        State { q, qdot: [0.0; DOF_COUNT] }
    }
}

/// What a controller asks of the servos for the next time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoTarget {
    /// Desired coordinate velocities q̇_d (eq. 9): entries 6.. for the joint DOFs, 3..6 the
    /// root Euler rates for the balance servo; the root translation (0..3) has no servo.
    pub qdot: Q,
    /// A residual force on the pelvis, world axes, at the pelvis's origin, N: an external help
    /// that no body has, zero for every prior; only a re-simulation that holds a simulated body
    /// near an estimate sets it (see `control::resimulate`), and its loads report it.
    pub root_force_n: Vector3<f64>,
}

impl Default for ServoTarget {
    fn default() -> Self {
        ServoTarget { qdot: [0.0; DOF_COUNT], root_force_n: Vector3::zeros() }
    }
}

/// Where a time step falls within the [`Simulator::step`] call that takes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepClock {
    /// Time from the start of the call to the start of this time step, s (0 for its first).
    pub elapsed_s: f64,
    /// The call's whole duration, s.
    pub duration_s: f64,
}

/// Chooses the servo targets before every time step.
pub trait Controller {
    /// Fills `target` for the state the figure is in now, `clock` into the step call, and
    /// returns true, or returns false to apply no motor force in this step (passive motion).
    fn control(&mut self, state: &State, clock: StepClock, target: &mut ServoTarget) -> bool;
}

/// The passive policy: no motor force at all.
pub struct Passive;

impl Controller for Passive {
    fn control(&mut self, _: &State, _: StepClock, _: &mut ServoTarget) -> bool {
        false
    }
}

/// What a contact touches.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactPart {
    /// A segment of the figure.
    Segment(Segment),
    /// A geom of the scene (`ground` or `scene_boxN`).
    Scene(String),
}

impl std::fmt::Display for ContactPart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ContactPart::Segment(s) => write!(f, "{}", s.name()),
            ContactPart::Scene(name) => write!(f, "scene {name}"),
        }
    }
}

/// A contact between the figure and the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneContact {
    /// The figure's segment in contact.
    pub segment: Segment,
    /// Contact point, m.
    pub position: Vector3<f64>,
    /// Penetration depth (positive when overlapping), m.
    pub depth_m: f64,
    /// Speed at which the segment approaches the scene along the contact normal, m/s.
    pub approach_speed_m_s: f64,
}

/// What happened during one call of [`Simulator::step`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Whether any contact with the scene approached faster than the impact threshold (§3.2).
    pub impact: bool,
    /// Fastest approach of a scene contact, m/s.
    pub max_approach_speed_m_s: f64,
    /// Deepest penetration into the scene seen before any time step, m.
    pub max_penetration_m: f64,
    /// Number of MuJoCo time steps taken.
    pub time_steps: usize,
}

/// A compiled figure-in-scene model, shared (read-only) by every thread's [`Simulator`].
pub struct PhysicsModel {
    model: MjModel,
    figure: Figure,
    scene: Scene,
    config: PhysicsConfig,
    /// What each MuJoCo geom belongs to.
    pub(crate) geom_part: Vec<ContactPart>,
    /// The MuJoCo geoms of the feet, left then right.
    pub(crate) foot_geoms: [usize; 2],
    /// Force bound of every actuator (joint servos, then balance servos), N·m.
    actuator_force_limit: Vec<f64>,
}

impl PhysicsModel {
    /// Compiles the model of `figure` in `scene`.
    pub fn new(figure: &Figure, scene: &Scene, config: &PhysicsConfig) -> Result<Self, PhysicsError> {
        if !(config.timestep_s > 0.0 && config.timestep_s <= 0.02) {
            return Err(PhysicsError::Config(format!("timestep_s = {} must be in (0, 0.02]", config.timestep_s)));
        }
        crate::messages::install();
        let xml = mjcf(figure, scene, config);
        let model = MjModel::from_xml_string(&xml).map_err(|e| PhysicsError::Model(e.to_string()))?;
        let body_segment = |body_id: usize| Segment::ALL.iter().copied().find(|&s| segment_body(s) == body_id);
        let geom_part = model
            .geom_bodyid()
            .iter()
            .enumerate()
            .map(|(geom, &body_id)| match body_segment(body_id as usize) {
                Some(segment) => ContactPart::Segment(segment),
                None if geom == 0 => ContactPart::Scene(GROUND_GEOM.to_string()),
                None => ContactPart::Scene(scene_box_name(geom - 1)),
            })
            .collect();
        let foot_geoms = foot_geom_names(figure)
            .and_then(|names| {
                let [left, right] = names.map(|name| model.name_to_id(MjtObjBase::mjOBJ_GEOM, &name));
                Some([left?, right?])
            })
            .ok_or_else(|| PhysicsError::Model("the figure has no foot box under a shank".into()))?;
        let mut actuator_force_limit: Vec<f64> =
            (ROOT_DOF_COUNT..DOF_COUNT).map(|dof| config.strength.limit_nm(dof, figure.mass_kg())).collect();
        if config.balance {
            actuator_force_limit.extend([config.strength.limit_nm(3, figure.mass_kg()); 3]);
        }
        Ok(PhysicsModel {
            model,
            figure: figure.clone(),
            scene: scene.clone(),
            config: config.clone(),
            geom_part,
            foot_geoms,
            actuator_force_limit,
        })
    }

    /// The figure simulated.
    pub fn figure(&self) -> &Figure {
        &self.figure
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The settings.
    pub fn config(&self) -> &PhysicsConfig {
        &self.config
    }

    /// The model's MJCF text, for MuJoCo's own viewer.
    pub fn mjcf(&self) -> String {
        mjcf(&self.figure, &self.scene, &self.config)
    }
}

/// One thread's simulator: its own MuJoCo data on a shared model.
pub struct Simulator<'m> {
    model: &'m PhysicsModel,
    data: MjData<Box<MjModel>>,
    root_euler: [f64; 3],
    contacts: Vec<SceneContact>,
}

const ROOT_QPOS: usize = 7;

/// MuJoCo's body id of the pelvis (body 0 is the world).
const FIGURE_ROOT_BODY: usize = 1;

/// MuJoCo's body id of a segment: the MJCF lists the bodies depth first, which is the order of
/// [`Segment::ALL`].
fn segment_body(segment: Segment) -> usize {
    FIGURE_ROOT_BODY + segment.index()
}

impl<'m> Simulator<'m> {
    /// A simulator on `model`.
    pub fn new(model: &'m PhysicsModel) -> Result<Self, PhysicsError> {
        let data = MjData::try_new(Box::new(model.model.clone())).map_err(|e| PhysicsError::Model(e.to_string()))?;
        Ok(Simulator { model, data, root_euler: [0.0; 3], contacts: Vec::new() })
    }

    /// The model this simulator runs.
    pub fn model(&self) -> &'m PhysicsModel {
        self.model
    }

    /// Sets the dynamic pose exactly and clears all other simulation state (time, solver warm
    /// start, forces, warnings), so that a step depends only on the state given.
    pub fn set_state(&mut self, state: &State) {
        let q = &state.q;
        let euler = [q[3], q[4], q[5]];
        let orientation = root_quaternion(euler);
        let qpos = self.data.qpos_mut();
        qpos[..3].copy_from_slice(&q[..3]);
        qpos[3..7].copy_from_slice(&[orientation.w, orientation.i, orientation.j, orientation.k]);
        qpos[ROOT_QPOS..].copy_from_slice(&q[ROOT_DOF_COUNT..]);
        let angular_world = euler_rate_matrix(ROOT_AXES, euler) * Vector3::new(state.qdot[3], state.qdot[4], state.qdot[5]);
        let angular_local = orientation.inverse_transform_vector(&angular_world);
        let qvel = self.data.qvel_mut();
        qvel[..3].copy_from_slice(&state.qdot[..3]);
        qvel[3..6].copy_from_slice(angular_local.as_slice());
        qvel[ROOT_DOF_COUNT..].copy_from_slice(&state.qdot[ROOT_DOF_COUNT..]);
        self.data.qacc_warmstart_mut().fill(0.0);
        self.data.ctrl_mut().fill(0.0);
        self.data.qfrc_applied_mut().fill(0.0);
        self.data.set_time(0.0);
        // SAFETY: plain counters of this data buffer, which this simulator owns exclusively.
        unsafe {
            for warning in self.data.ffi_mut().warning.iter_mut() {
                warning.number = 0;
            }
        }
        self.root_euler = euler;
        self.contacts.clear();
    }

    /// The current dynamic pose; root Euler angles continue from the last state set or read.
    pub fn state(&mut self) -> State {
        let qpos = self.data.qpos();
        let orientation = UnitQuaternion::from_quaternion(Quaternion::new(qpos[3], qpos[4], qpos[5], qpos[6]));
        let euler = root_euler_from_quaternion(&orientation, self.root_euler);
        let mut q = [0.0; DOF_COUNT];
        q[..3].copy_from_slice(&qpos[..3]);
        q[3..6].copy_from_slice(&euler);
        q[ROOT_DOF_COUNT..].copy_from_slice(&qpos[ROOT_QPOS..]);
        let qvel = self.data.qvel();
        let angular_world = orientation.transform_vector(&Vector3::new(qvel[3], qvel[4], qvel[5]));
        let rates = euler_rates_from_angular_velocity(euler, &angular_world);
        let mut qdot = [0.0; DOF_COUNT];
        qdot[..3].copy_from_slice(&qvel[..3]);
        qdot[3..6].copy_from_slice(&rates);
        qdot[ROOT_DOF_COUNT..].copy_from_slice(&qvel[ROOT_DOF_COUNT..]);
        self.root_euler = euler;
        State { q, qdot }
    }

    /// Contacts with the scene before the last time step of the last [`Simulator::step`].
    pub fn scene_contacts(&self) -> &[SceneContact] {
        &self.contacts
    }

    /// Simulates `duration_s` in equal time steps no longer than the configured one, calling
    /// `controller` before every time step. A diverging simulation is an error for this
    /// particle; the state is then meaningless until the next [`Simulator::set_state`].
    pub fn step(&mut self, duration_s: f64, controller: &mut dyn Controller) -> Result<StepReport, PhysicsError> {
        self.advance(duration_s, controller, None)
    }

    /// [`Simulator::step`], also returning the loads of the step (contact forces on the feet and
    /// the rest of the figure, servo torques), each the mean over its time steps (see
    /// [`crate::loads`]).
    pub fn step_with_loads(&mut self, duration_s: f64, controller: &mut dyn Controller) -> Result<(StepReport, Loads), PhysicsError> {
        let mut loads = LoadSum::default();
        let report = self.advance(duration_s, controller, Some(&mut loads))?;
        Ok((report, loads.mean()))
    }

    /// Simulates `duration_s` as [`Simulator::step`] says, adding every time step's loads to
    /// `loads` when given.
    fn advance(&mut self, duration_s: f64, controller: &mut dyn Controller, mut loads: Option<&mut LoadSum>) -> Result<StepReport, PhysicsError> {
        if !(duration_s > 0.0 && duration_s.is_finite()) {
            return Err(PhysicsError::Config(format!("step duration {duration_s} s must be positive")));
        }
        let max_h = self.model.config.timestep_s;
        let time_steps = ((duration_s / max_h) - 1e-9).ceil().max(1.0) as usize;
        let h = duration_s / time_steps as f64;
        self.data.model_opt_mut().timestep = h;
        let mut report = StepReport { time_steps, ..StepReport::default() };
        let mut target = ServoTarget::default();
        for k in 0..time_steps {
            // Actuation is set before MuJoCo computes anything of the step, so that the whole
            // step sees the same actuators (a first active step after a passive one included).
            let state = self.state();
            let active = controller.control(&state, StepClock { elapsed_s: k as f64 * h, duration_s }, &mut target);
            self.set_actuation(active);
            let root_force = if active {
                self.set_servo_targets(&state, &target);
                target.root_force_n
            } else {
                Vector3::zeros()
            };
            self.data.qfrc_applied_mut()[..3].copy_from_slice(root_force.as_slice());
            self.data.step1();
            self.scan_scene_contacts(&mut report);
            if active {
                self.fade_balance();
            }
            self.data.step2();
            self.check_finite()?;
            if let Some(loads) = loads.as_deref_mut() {
                loads.add_time_step(self.model, &self.data, h);
            }
        }
        Ok(report)
    }

    fn set_actuation(&mut self, active: bool) {
        let flag = MjtDisableBit::mjDSBL_ACTUATION as i32;
        let options = self.data.model_opt_mut();
        if active {
            options.disableflags &= !flag;
        } else {
            options.disableflags |= flag;
            // The implicit integrator would still see the servos' damping −kv: zero the gains
            // too, so that a passive step is passive and does not depend on earlier steps.
            // SAFETY: only gain values of this simulator's own model copy change.
            let model = unsafe { self.data.model_mut() };
            for a in 0..self.model.actuator_force_limit.len() {
                // SAFETY: as above.
                unsafe { model.actuator_gainprm_mut()[a][0] = 0.0 };
                model.actuator_biasprm_mut()[a][2] = 0.0;
            }
        }
    }

    fn set_servo_targets(&mut self, state: &State, target: &ServoTarget) {
        let mut desired = [0.0; JOINT_DOF_COUNT + 3];
        let mut current = [0.0; JOINT_DOF_COUNT + 3];
        desired[..JOINT_DOF_COUNT].copy_from_slice(&target.qdot[ROOT_DOF_COUNT..]);
        current[..JOINT_DOF_COUNT].copy_from_slice(&state.qdot[ROOT_DOF_COUNT..]);
        let actuators = self.model.actuator_force_limit.len();
        if actuators > JOINT_DOF_COUNT {
            let euler = [state.q[3], state.q[4], state.q[5]];
            let rate_matrix = euler_rate_matrix(ROOT_AXES, euler);
            let orientation = root_quaternion(euler);
            let to_local = |rates: &[f64]| orientation.inverse_transform_vector(&(rate_matrix * Vector3::new(rates[0], rates[1], rates[2])));
            desired[JOINT_DOF_COUNT..].copy_from_slice(to_local(&target.qdot[3..6]).as_slice());
            current[JOINT_DOF_COUNT..].copy_from_slice(to_local(&state.qdot[3..6]).as_slice());
        }
        self.data.ctrl_mut().copy_from_slice(&desired[..actuators]);
        let gain_s = self.model.config.servo_gain_s;
        // SAFETY: only gain values of this simulator's own model copy change; no size, index or
        // address does.
        let model = unsafe { self.data.model_mut() };
        for (a, &limit) in self.model.actuator_force_limit.iter().enumerate() {
            let error = (desired[a] - current[a]).abs();
            let gain = (gain_s * limit).min(limit / error.max(1e-12));
            // SAFETY: as above.
            unsafe { model.actuator_gainprm_mut()[a][0] = gain };
            model.actuator_biasprm_mut()[a][2] = -gain;
        }
    }

    /// The share of the balance servo's bound that the feet's support allows now (1 with a foot
    /// on a surface, 0 with both in the air, [`PhysicsConfig::balance_support_m`]): from the
    /// lowest point of each foot's shape (the corners of its bounding box, placed by the last
    /// kinematics) above the highest surface under the foot's middle.
    pub fn balance_support(&self) -> f64 {
        let model = self.data.model();
        let (positions, orientations, boxes) = (self.data.geom_xpos(), self.data.geom_xmat(), model.geom_aabb());
        let scene = &self.model.scene;
        let height_m = self
            .model
            .foot_geoms
            .iter()
            .map(|&g| {
                let (x, r, b) = (&positions[g], &orientations[g], &boxes[g]);
                // The box's centre in world coordinates; `geom_xmat` is row-major.
                let centre: [f64; 3] = std::array::from_fn(|i| x[i] + (0..3).map(|j| r[3 * i + j] * b[j]).sum::<f64>());
                let lowest = centre[2] - (0..3).map(|j| (r[6 + j] * b[3 + j]).abs()).sum::<f64>();
                lowest - scene.support_height_m(centre[0], centre[1])
            })
            .fold(f64::INFINITY, f64::min);
        let [full, none] = self.model.config.balance_support_m;
        if none > full {
            ((none - height_m) / (none - full)).clamp(0.0, 1.0)
        } else {
            f64::from(height_m <= full)
        }
    }

    /// Scales the balance servos' gains (set for this time step by
    /// [`Simulator::set_servo_targets`]) by [`Simulator::balance_support`], and so their force and
    /// its bound; nothing to do without balance servos.
    fn fade_balance(&mut self) {
        if !self.model.config.balance {
            return;
        }
        let share = self.balance_support();
        if share >= 1.0 {
            return;
        }
        // SAFETY: only gain values of this simulator's own model copy change.
        let model = unsafe { self.data.model_mut() };
        for a in JOINT_DOF_COUNT..JOINT_DOF_COUNT + 3 {
            // SAFETY: as above.
            unsafe { model.actuator_gainprm_mut()[a][0] *= share };
            model.actuator_biasprm_mut()[a][2] *= share;
        }
    }

    fn scan_scene_contacts(&mut self, report: &mut StepReport) {
        self.contacts.clear();
        // MuJoCo's body velocities after `mj_step1`: `cvel` is each body's (ω, v) at the figure's
        // subtree centre of mass (the root body's), in world axes.
        let cvel = self.data.cvel();
        let reference = self.data.subtree_com()[FIGURE_ROOT_BODY];
        let reference = Vector3::new(reference[0], reference[1], reference[2]);
        for contact in self.data.contact() {
            let parts = [&self.model.geom_part[contact.geom[0] as usize], &self.model.geom_part[contact.geom[1] as usize]];
            let (segment, sign) = match parts {
                [ContactPart::Segment(s), ContactPart::Scene(_)] => (*s, 1.0),
                [ContactPart::Scene(_), ContactPart::Segment(s)] => (*s, -1.0),
                _ => continue,
            };
            let position = Vector3::new(contact.pos[0], contact.pos[1], contact.pos[2]);
            let normal = Vector3::new(contact.frame[0], contact.frame[1], contact.frame[2]);
            let v = &cvel[segment_body(segment)];
            let point_velocity = Vector3::new(v[3], v[4], v[5]) + Vector3::new(v[0], v[1], v[2]).cross(&(position - reference));
            // The normal points from geom 0 to geom 1: a segment listed first approaches along it.
            let approach = sign * point_velocity.dot(&normal);
            let depth = -contact.dist;
            report.max_penetration_m = report.max_penetration_m.max(depth);
            report.max_approach_speed_m_s = report.max_approach_speed_m_s.max(approach);
            if approach > self.model.config.impact_speed_m_s {
                report.impact = true;
            }
            self.contacts.push(SceneContact { segment, position, depth_m: depth, approach_speed_m_s: approach });
        }
    }

    fn check_finite(&self) -> Result<(), PhysicsError> {
        let warnings = &self.data.ffi().warning;
        let unstable = [MjtWarning::mjWARN_BADQACC, MjtWarning::mjWARN_BADQPOS, MjtWarning::mjWARN_BADQVEL]
            .iter()
            .any(|&w| warnings[w as usize].number > 0);
        let finite = self.data.qpos().iter().chain(self.data.qvel()).all(|v| v.is_finite());
        if unstable || !finite {
            return Err(PhysicsError::Diverged { time_s: self.data.time() });
        }
        Ok(())
    }

    /// Every penetration of pose `q` deeper than `tolerance_m`: between segments that are not
    /// exempt from self-collision, and between a segment and the scene (§3.1).
    pub fn penetrations(&mut self, q: &Q, tolerance_m: f64) -> Vec<Penetration> {
        self.set_state(&State::at_rest(*q));
        // Only the geometry is needed: the kinematics and the collision detection, not the rest
        // of `mj_fwdPosition` (the mass matrix and its factorisation, the constraints).
        self.data.kinematics();
        self.data.collision();
        self.data
            .contact()
            .iter()
            .filter(|c| -c.dist > tolerance_m)
            .map(|c| Penetration {
                first: self.model.geom_part[c.geom[0] as usize].clone(),
                second: self.model.geom_part[c.geom[1] as usize].clone(),
                depth_m: -c.dist,
            })
            .collect()
    }

    /// Pose `q` raised straight up until no segment overlaps the scene, and the lift, m (0 when
    /// none did). A start whose angles come from another person (the ground truth's on the
    /// tracker's legs) can put a foot centimetres into the floor, and the contacts would throw
    /// the body out of it in the first step.
    pub fn lifted_out_of_scene(&mut self, q: &Q) -> (Q, f64) {
        let mut lifted = *q;
        for _ in 0..LIFT_ROUNDS {
            let depth_m = self.penetrations(&lifted, 0.0).iter().filter(|p| matches!(p.second, ContactPart::Scene(_)) || matches!(p.first, ContactPart::Scene(_))).map(|p| p.depth_m).fold(0.0, f64::max);
            if depth_m <= 0.0 {
                break;
            }
            lifted[2] += depth_m;
        }
        (lifted, lifted[2] - q[2])
    }
}

/// Most rounds of [`Simulator::lifted_out_of_scene`]: each lifts by the deepest overlap, which
/// on flat ground clears every one at once and on steps may uncover another.
const LIFT_ROUNDS: usize = 4;

/// Two parts overlapping in a pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Penetration {
    /// One part.
    pub first: ContactPart,
    /// The other.
    pub second: ContactPart,
    /// Overlap, m.
    pub depth_m: f64,
}

impl std::fmt::Display for Penetration {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} penetrates {} by {:.1} mm", self.first, self.second, self.depth_m * 1000.0)
    }
}
