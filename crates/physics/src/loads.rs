//! The forces of a simulated step, for the kinetics of a motion: the scene's contact forces on
//! each foot and on the rest of the figure, with their centres of pressure, and the servos'
//! torques, each the mean over the step's MuJoCo time steps (so that the impulse over the step
//! is exact), read by [`crate::Simulator::step_with_loads`].
//!
//! - A contact's force is MuJoCo's constraint force (`mj_contactForce`, in the contact's frame:
//!   normal, then the two tangents), rotated into world axes by the contact frame and signed as
//!   the scene's force on the figure. A contact belongs to a foot when its geom is that foot's
//!   box (the box of each shank, [`crate::FOOT_SEGMENTS`]); every other contact of the figure
//!   with the scene (a shank's capsule, a hand, the pelvis in a fall) goes to [`Loads::rest`].
//!   Contacts between segments are internal forces and left out.
//! - The centre of pressure of a part is the mean of its contact points (MuJoCo's, midway between
//!   the two surfaces) weighted by their normal forces and time; the torque is the moment of the
//!   part's contact forces about that point, so that the mean force applied there with that
//!   torque is exactly the mean load of the contacts. On flat ground its vertical component is
//!   the free moment and the horizontal ones are small (the points lie within the penetration
//!   depth of the floor).
//! - The servo torques are MuJoCo's actuator forces at the start of each time step
//!   (`actuator_force`: kv · (q̇_d − q̇), within the strength bounds of
//!   [`crate::JointStrength`]); MuJoCo integrates the servos' damping implicitly, so the torque
//!   acting over a time step is slightly smaller where the joint speeds up towards q̇_d. They are
//!   zero in a passive step.

use crate::simulation::PhysicsModel;
use crate::ContactPart;
use body::JOINT_DOF_COUNT;
use mujoco_rs::prelude::*;
use nalgebra::Vector3;

/// The scene's mean load on one part of the figure over a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactLoad {
    /// The resultant force, world axes, N.
    pub force_n: Vector3<f64>,
    /// The centre of pressure, world, m; `None` when the part bore no load.
    pub centre_of_pressure_m: Option<Vector3<f64>>,
    /// The moment of the contact forces about the centre of pressure, world axes, N·m.
    pub torque_n_m: Vector3<f64>,
}

/// The mean loads of a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loads {
    /// On the left and the right foot.
    pub feet: [ContactLoad; 2],
    /// On every other part of the figure.
    pub rest: ContactLoad,
    /// The joint servos' torques, in the order of the joint DOFs (`DOF_NAMES[ROOT_DOF_COUNT..]`),
    /// N·m.
    pub joint_torques_nm: [f64; JOINT_DOF_COUNT],
    /// The balance servos' torques about the pelvis's own x, y and z axes (an external torque on
    /// the pelvis, footnote 2 of the paper; zero with balance off), N·m.
    pub balance_torques_nm: [f64; 3],
    /// The residual force on the pelvis ([`crate::ServoTarget::root_force_n`]), world axes, N:
    /// zero unless a re-simulation held the body near an estimate.
    pub residual_force_n: Vector3<f64>,
}

impl Loads {
    /// The vertical force of the scene on the whole figure (feet and rest), N.
    pub fn vertical_force_n(&self) -> f64 {
        self.feet.iter().chain([&self.rest]).map(|load| load.force_n.z).sum()
    }
}

/// A part's contacts summed over time steps, each term times the time step's length.
#[derive(Clone, Copy, Debug, Default)]
struct ContactSum {
    /// Σ F h, N·s.
    impulse: Vector3<f64>,
    /// Σ p × F h, about the world origin, N·m·s.
    moment: Vector3<f64>,
    /// Σ N h of the normal forces, N·s.
    normal: f64,
    /// Σ N p h, N·m·s.
    pressed_point: Vector3<f64>,
}

impl ContactSum {
    /// Adds force `force` (normal component `normal_n`) at `point` for `h` seconds.
    fn add(&mut self, point: &Vector3<f64>, force: &Vector3<f64>, normal_n: f64, h: f64) {
        self.impulse += force * h;
        self.moment += point.cross(force) * h;
        self.normal += normal_n * h;
        self.pressed_point += point * (normal_n * h);
    }

    /// The mean load over `duration_s`.
    fn mean(&self, duration_s: f64) -> ContactLoad {
        let force_n = self.impulse / duration_s;
        let moment = self.moment / duration_s;
        let centre_of_pressure_m = (self.normal > 0.0).then(|| self.pressed_point / self.normal);
        let torque_n_m = centre_of_pressure_m.map_or(moment, |c| moment - c.cross(&force_n));
        ContactLoad { force_n, centre_of_pressure_m, torque_n_m }
    }
}

/// The loads of a step's time steps, summed as they are simulated.
#[derive(Clone, Debug, Default)]
pub(crate) struct LoadSum {
    feet: [ContactSum; 2],
    rest: ContactSum,
    /// Σ actuator force · h, joint servos then balance servos, N·m·s.
    actuation: [f64; JOINT_DOF_COUNT + 3],
    /// Σ residual force · h, N·s.
    residual: Vector3<f64>,
    duration_s: f64,
}

impl LoadSum {
    /// Adds the loads of the time step of length `h_s` just simulated in `data` (after
    /// `mj_step2`: its contacts, constraint forces and actuator forces are the time step's).
    pub(crate) fn add_time_step(&mut self, model: &PhysicsModel, data: &MjData<Box<MjModel>>, h_s: f64) {
        self.duration_s += h_s;
        for (id, contact) in data.contact().iter().enumerate() {
            let on_figure = |k: usize| matches!(model.geom_part[contact.geom[k] as usize], ContactPart::Segment(_));
            // The contact normal points from geom 0 to geom 1, and the normal force pushes geom 1
            // along it: the scene's force on the figure is along the frame as the figure is geom 1.
            let (figure_geom, sign) = match (on_figure(0), on_figure(1)) {
                (true, false) => (contact.geom[0] as usize, -1.0),
                (false, true) => (contact.geom[1] as usize, 1.0),
                _ => continue,
            };
            let local = data.contact_force(id);
            let axis = |k: usize| Vector3::new(contact.frame[3 * k], contact.frame[3 * k + 1], contact.frame[3 * k + 2]);
            let force = sign * (axis(0) * local[0] + axis(1) * local[1] + axis(2) * local[2]);
            let point = Vector3::new(contact.pos[0], contact.pos[1], contact.pos[2]);
            let part = match model.foot_geoms.iter().position(|&g| g == figure_geom) {
                Some(foot) => &mut self.feet[foot],
                None => &mut self.rest,
            };
            part.add(&point, &force, local[0], h_s);
        }
        for (sum, force) in self.actuation.iter_mut().zip(data.actuator_force()) {
            *sum += force * h_s;
        }
        let applied = data.qfrc_applied();
        self.residual += Vector3::new(applied[0], applied[1], applied[2]) * h_s;
    }

    /// The mean loads over the time steps added (at least one).
    pub(crate) fn mean(&self) -> Loads {
        let d = self.duration_s;
        Loads {
            feet: self.feet.map(|part| part.mean(d)),
            rest: self.rest.mean(d),
            joint_torques_nm: std::array::from_fn(|k| self.actuation[k] / d),
            balance_torques_nm: std::array::from_fn(|k| self.actuation[JOINT_DOF_COUNT + k] / d),
            residual_force_n: self.residual / d,
        }
    }
}
