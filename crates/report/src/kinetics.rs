//! A track's kinetics ([`control::Kinetics`]: the loads of its re-simulated estimate) as OpenSim
//! `.mot` tables beside `track.trc` and `track.mot`, one row per frame after the first, at the
//! middle of the interval from the previous frame whose mean loads it holds.
//!
//! - `track.forces.mot`, in the layout of OpenSim's external loads (`inDegrees=no`): for each of
//!   `L` (left foot), `R` (right foot) and `other` (every other part of the figure touching the
//!   scene), `{P}_ground_force_vx vy vz` (the scene's force on it, N), `{P}_ground_force_px py pz`
//!   (its centre of pressure, m; 0 without contact) and `{P}_ground_torque_x y z` (the moment
//!   about the centre of pressure, N·m), then `residual_force_vx vy vz` (the residual force on
//!   the pelvis that held the re-simulated body near the estimate, N: an external help no human
//!   has, see `control::ResimulationConfig`), then `L_contact` and `R_contact` (1 when the foot
//!   is in contact, else 0). An `ExternalForce` takes `force_identifier` `L_ground_force_v`,
//!   `point_identifier` `L_ground_force_p` and `torque_identifier` `L_ground_torque_`, all
//!   expressed in ground. Axes and positions are OpenSim's y-up ones, as in `track.trc`: X
//!   forward, Y up, Z to the figure's right (a figure vector `(x, y, z)` is written `(x, z, −y)`).
//! - `track.torques.mot`: the servo torques, `{dof}_moment` for every joint DOF (N·m, about the
//!   DOF's hinge axis, as OpenSim's inverse dynamics names them), then `balance_x_moment`,
//!   `balance_y_moment` and `balance_z_moment`: the balance servo's torque on the pelvis about its
//!   own axes (footnote 2 of the paper; an external torque no human has).

use control::Kinetics;
use mocap::{write_mot_table, UpAxis};
use nalgebra::Vector3;
use physics::{ContactLoad, BALANCE_SERVOS};

/// The parts whose loads `track.forces.mot` holds, by column prefix: the left foot, the right
/// foot, the rest of the figure.
const PARTS: [&str; 3] = ["L", "R", "other"];

/// The frames' times: the middle of each interval, s.
fn times_s(kinetics: &Kinetics) -> Vec<f64> {
    kinetics.frames.iter().map(|f| f.mid_s()).collect()
}

/// `track.forces.mot` of `kinetics`, its header naming it `name`.
pub fn forces_mot(kinetics: &Kinetics, name: &str) -> String {
    let mut columns = Vec::new();
    for part in PARTS {
        for quantity in ["ground_force_v", "ground_force_p", "ground_torque_"] {
            columns.extend(["x", "y", "z"].map(|axis| format!("{part}_{quantity}{axis}")));
        }
    }
    columns.extend(["x", "y", "z"].map(|axis| format!("residual_force_v{axis}")));
    columns.extend(["L_contact".to_string(), "R_contact".to_string()]);
    let opensim = |v: &Vector3<f64>| UpAxis::Y.from_z_up(*v);
    let rows: Vec<Vec<f64>> = kinetics
        .frames
        .iter()
        .map(|frame| {
            let loads = &frame.loads;
            let parts: [&ContactLoad; 3] = [&loads.feet[0], &loads.feet[1], &loads.rest];
            let mut row = Vec::with_capacity(columns.len());
            for part in parts {
                let point = part.centre_of_pressure_m.unwrap_or_else(Vector3::zeros);
                for v in [&part.force_n, &point, &part.torque_n_m] {
                    row.extend(opensim(v).iter());
                }
            }
            row.extend(opensim(&loads.residual_force_n).iter());
            row.extend(frame.contact.map(f64::from));
            row
        })
        .collect();
    write_mot_table(name, false, &columns, &times_s(kinetics), &rows)
}

/// `track.torques.mot` of `kinetics`, its header naming it `name`.
pub fn torques_mot(kinetics: &Kinetics, name: &str) -> String {
    let joints = body::DOF_NAMES[body::ROOT_DOF_COUNT..].iter().chain(&BALANCE_SERVOS);
    let columns: Vec<String> = joints.map(|dof| format!("{dof}_moment")).collect();
    let rows: Vec<Vec<f64>> = kinetics.frames.iter().map(|f| f.loads.joint_torques_nm.iter().chain(&f.loads.balance_torques_nm).copied().collect()).collect();
    write_mot_table(name, false, &columns, &times_s(kinetics), &rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use physics::Loads;

    /// The values of a `.mot` table's rows after its header, by column name.
    fn column(text: &str, name: &str) -> Vec<f64> {
        let mut lines = text.lines().skip_while(|l| *l != "endheader").skip(1);
        let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
        let k = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
        lines.map(|l| l.split('\t').nth(k).unwrap().parse().unwrap()).collect()
    }

    #[test]
    fn the_tables_hold_the_loads_in_opensim_axes_at_the_intervals_middles() {
        let mut kinetics = Kinetics::new(75.0);
        let mut loads = Loads::default();
        // The left foot pushed up by 700 N and forward by 50 N at 0.1 m left of the origin.
        loads.feet[0].force_n = Vector3::new(50.0, 0.0, 700.0);
        loads.feet[0].centre_of_pressure_m = Some(Vector3::new(0.2, 0.1, 0.0));
        loads.joint_torques_nm[3] = -12.5;
        // A residual force pulling the pelvis to its left (figure +y, OpenSim −z).
        loads.residual_force_n = Vector3::new(0.0, 30.0, 0.0);
        kinetics.push(0.0, 0.1, loads);
        kinetics.push(0.1, 0.2, Loads::default());
        let forces = forces_mot(&kinetics, "f");
        assert!(forces.starts_with("f\nversion=1\nnRows=2\nnColumns=33\ninDegrees=no\nendheader\n"), "{forces}");
        assert_eq!(column(&forces, "time"), [0.05, 0.15]);
        assert_eq!(column(&forces, "L_ground_force_vx"), [50.0, 0.0]);
        assert_eq!(column(&forces, "L_ground_force_vy"), [700.0, 0.0]);
        assert_eq!(column(&forces, "L_ground_force_pz"), [-0.1, 0.0]);
        assert_eq!(column(&forces, "L_contact"), [1.0, 0.0]);
        assert_eq!(column(&forces, "R_contact"), [0.0, 0.0]);
        assert_eq!(column(&forces, "other_ground_torque_z"), [0.0, 0.0]);
        assert_eq!(column(&forces, "residual_force_vz"), [-30.0, 0.0]);
        assert_eq!(column(&forces, "residual_force_vy"), [0.0, 0.0]);
        let torques = torques_mot(&kinetics, "t");
        assert_eq!(column(&torques, &format!("{}_moment", body::DOF_NAMES[body::ROOT_DOF_COUNT + 3])), [-12.5, 0.0]);
        assert_eq!(column(&torques, "balance_z_moment"), [0.0, 0.0]);
    }
}
