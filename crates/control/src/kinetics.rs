//! The kinetics of a simulated motion, frame by frame: the loads of every frame's physics steps
//! (the scene's force on each foot with its centre of pressure and torque, on the rest of the
//! figure, and the servo torques: [`physics::loads`], the mean over the frame's MuJoCo time
//! steps), whether each foot is in contact, and a summary over the motion in units of body
//! weight. [`crate::resimulate`] records them for an estimate re-simulated: they are the forces
//! that make the simulated body move as it does, not measured ones, and a re-anchoring (the body
//! put back onto the estimate) changes its momentum with no force.

use body::{DOF_NAMES, ROOT_DOF_COUNT};
use physics::{Loads, GRAVITY_M_S2};

/// A foot is in contact (stance) during a frame when the scene pushes it up by more than this
/// share of the body weight on average over the frame (2 %: about 15 N for 75 kg; a toe brushing
/// the floor in swing bears less).
pub const CONTACT_WEIGHT_SHARE: f64 = 0.02;

/// Whether each foot (left, right) is in contact under `loads` for a body of weight `weight_n`
/// ([`CONTACT_WEIGHT_SHARE`]).
pub fn feet_in_contact(loads: &Loads, weight_n: f64) -> [bool; 2] {
    loads.feet.map(|foot| foot.force_n.z > CONTACT_WEIGHT_SHARE * weight_n)
}

/// Something of each foot.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct PerFoot<T> {
    /// The left foot's.
    pub left: T,
    /// The right foot's.
    pub right: T,
}

impl<T> PerFoot<T> {
    /// From the left and the right foot's, in that order.
    pub fn new([left, right]: [T; 2]) -> Self {
        PerFoot { left, right }
    }
}

/// The kinetics of one frame: the loads from the previous frame to this one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameKinetics {
    /// When the interval starts (the previous frame's time), s.
    pub start_s: f64,
    /// When it ends (this frame's time), s.
    pub end_s: f64,
    /// The mean loads over the interval.
    pub loads: Loads,
    /// Whether each foot (left, right) is in contact ([`CONTACT_WEIGHT_SHARE`]).
    pub contact: [bool; 2],
}

impl FrameKinetics {
    /// The middle of the interval, s: the time its mean loads stand for.
    pub fn mid_s(&self) -> f64 {
        0.5 * (self.start_s + self.end_s)
    }
}

/// The kinetics of a motion of a body of weight `weight_n`: one [`FrameKinetics`] per frame
/// after the first.
#[derive(Clone, Debug, PartialEq)]
pub struct Kinetics {
    /// The body weight, N.
    pub weight_n: f64,
    /// Per frame after the first, its loads.
    pub frames: Vec<FrameKinetics>,
}

/// The kinetics of a motion in a few numbers (the `kinetics` of `track --json`). Means and
/// shares are over time (frames weighted by their duration).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct KineticsSummary {
    /// Mean vertical force of the scene on the figure (feet and every other part) over the body
    /// weight; 1 when the body ends as fast as it started and was never re-anchored.
    pub vertical_grf_over_weight_mean: f64,
    /// The largest frame's vertical force over the body weight.
    pub vertical_grf_over_weight_peak: f64,
    /// Share of the time each foot is in contact.
    pub stance_fraction: PerFoot<f64>,
    /// Share of the time both feet are in contact.
    pub double_support_fraction: f64,
    /// Share of the time neither foot is in contact.
    pub no_foot_contact_fraction: f64,
    /// Share of the time some other part of the figure (a shank, an arm, the trunk) bears a load
    /// from the scene.
    pub other_contact_fraction: f64,
    /// The largest frame's joint servo torque in magnitude, N·m.
    pub peak_joint_torque_nm: f64,
    /// The joint DOF of that torque.
    pub peak_joint_torque_dof: &'static str,
    /// Mean magnitude of the residual force on the pelvis over the body weight: the external
    /// help the motion needed (0 for a pure simulation; see [`crate::ResimulationConfig`]).
    pub residual_force_over_weight_mean: f64,
    /// Mean magnitude of the balance servo's torque on the pelvis (each frame's mean torque),
    /// N·m: the other external help, footnote 2's (0 with balance off; see
    /// `physics::PhysicsConfig::balance_support_m`).
    pub balance_torque_nm_mean: f64,
}

impl Kinetics {
    /// No frames yet, for a body of mass `mass_kg`.
    pub fn new(mass_kg: f64) -> Self {
        Kinetics { weight_n: mass_kg * GRAVITY_M_S2, frames: Vec::new() }
    }

    /// Adds the frame from `start_s` to `end_s` with its mean loads.
    pub fn push(&mut self, start_s: f64, end_s: f64, loads: Loads) {
        let contact = feet_in_contact(&loads, self.weight_n);
        self.frames.push(FrameKinetics { start_s, end_s, loads, contact });
    }

    /// The summary over every frame (its means NaN without frames).
    pub fn summary(&self) -> KineticsSummary {
        let duration_s: f64 = self.frames.iter().map(|f| f.end_s - f.start_s).sum();
        // Sums fold from 0 (a sum of no f64 is −0).
        let share = |holds: &dyn Fn(&FrameKinetics) -> bool| self.frames.iter().filter(|f| holds(f)).fold(0.0, |sum, f| sum + f.end_s - f.start_s) / duration_s;
        let mean = |value: &dyn Fn(&FrameKinetics) -> f64| self.frames.iter().map(|f| value(f) * (f.end_s - f.start_s)).sum::<f64>() / duration_s;
        let vertical = |f: &FrameKinetics| f.loads.vertical_force_n() / self.weight_n;
        let (mut peak_torque, mut peak_dof) = (0.0f64, 0);
        for f in &self.frames {
            for (k, torque) in f.loads.joint_torques_nm.iter().enumerate() {
                if torque.abs() > peak_torque {
                    (peak_torque, peak_dof) = (torque.abs(), k);
                }
            }
        }
        KineticsSummary {
            vertical_grf_over_weight_mean: mean(&vertical),
            vertical_grf_over_weight_peak: self.frames.iter().map(vertical).fold(f64::NAN, f64::max),
            stance_fraction: PerFoot::new([0, 1].map(|foot| share(&|f| f.contact[foot]))),
            double_support_fraction: share(&|f| f.contact == [true, true]),
            no_foot_contact_fraction: share(&|f| f.contact == [false, false]),
            other_contact_fraction: share(&|f| f.loads.rest.centre_of_pressure_m.is_some()),
            peak_joint_torque_nm: peak_torque,
            peak_joint_torque_dof: DOF_NAMES[ROOT_DOF_COUNT + peak_dof],
            residual_force_over_weight_mean: mean(&|f| f.loads.residual_force_n.norm() / self.weight_n),
            balance_torque_nm_mean: mean(&|f| f.loads.balance_torques_nm.iter().map(|t| t * t).sum::<f64>().sqrt()),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{resimulate, ResimulationWorker};
    use body::markers::SOLES;
    use body::Figure;
    use physics::{PhysicsConfig, PhysicsModel, Scene};

    #[test]
    fn a_standing_body_stands_on_both_feet_with_its_weight_under_them() {
        let (figure, scene) = (Figure::default(), Scene::flat());
        let model = PhysicsModel::new(&figure, &scene, &crate::ResimulationConfig::default().physics(&PhysicsConfig::default())).unwrap();
        let mut workers = ResimulationWorker::pool(&model, crate::ResimulationConfig::default().controller(crate::ControllerConfig::default()), 1).unwrap();
        let times_s: Vec<f64> = (0..61).map(|f| f as f64 / 30.0).collect();
        let estimate = vec![figure.neutral_pose(); times_s.len()];
        let standing = resimulate(&mut workers, &crate::ResimulationConfig::default(), &estimate, &times_s, 1).unwrap();
        assert!(standing.reanchored_frames.is_empty());
        let kinetics = &standing.kinetics;
        let summary = kinetics.summary();
        assert_eq!(kinetics.frames.len(), 60);
        assert!((summary.vertical_grf_over_weight_mean - 1.0).abs() < 0.01, "{summary:?}");
        let always = |share: f64| (share - 1.0).abs() < 1e-9;
        assert!(always(summary.stance_fraction.left) && always(summary.stance_fraction.right) && always(summary.double_support_fraction), "{summary:?}");
        assert!(summary.other_contact_fraction == 0.0, "{summary:?}");
        // Standing upright needs little of the balance servo, but it holds the body.
        assert!(summary.balance_torque_nm_mean > 0.0 && summary.balance_torque_nm_mean < 5.0, "{summary:?}");
        let markers = figure.marker_positions(&figure.neutral_pose());
        for frame in &kinetics.frames[15..] {
            for (foot, load) in frame.loads.feet.iter().enumerate() {
                let share = load.force_n.z / kinetics.weight_n;
                assert!((0.35..0.65).contains(&share), "foot {foot} carries {share:.3} of the weight");
                let cop = load.centre_of_pressure_m.unwrap();
                let [toe, heel] = SOLES[foot].map(|m| markers[m]);
                let (along, across) = ((cop - heel).xy().dot(&(toe - heel).xy().normalize()), (cop - heel).xy().perp(&(toe - heel).xy().normalize()));
                assert!(cop.z.abs() < 0.01 && (-0.03..(toe - heel).xy().norm() + 0.03).contains(&along) && across.abs() < 0.06, "foot {foot}: {cop:?}");
                assert!(load.torque_n_m.xy().norm() < 2.0, "foot {foot}: {:?}", load.torque_n_m);
            }
        }
    }
}
