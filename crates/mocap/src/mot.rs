//! OpenSim's motion files (`.mot`): the figure's joint angles over time.
//!
//! Layout: the motion's name, `version=1`, `nRows=N`, `nColumns=M`, `inDegrees=yes`,
//! `endheader`, then the `time` column and one column per DOF named as the figure's DOFs
//! (`root_tx … rknee_y`, see [`body::DOF_NAMES`]), tab-separated. Rotations in degrees, the
//! root's translations in metres, time in seconds. The values are the figure's own
//! coordinates: the root translation is in its z-up world (`root_tz` is the pelvis height), and
//! every angle is an intrinsic Euler angle of its joint in the figure's order.

use body::{Q, DOF_NAMES};
use std::fmt::Write;

/// Poses at `times_s` as `.mot` text, its header naming the motion `name`.
pub fn write_mot(poses: &[Q], times_s: &[f64], name: &str) -> String {
    let mut text = format!("{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=yes\nendheader\ntime", poses.len(), DOF_NAMES.len() + 1);
    for dof in DOF_NAMES {
        let _ = write!(text, "\t{dof}");
    }
    text.push('\n');
    for (q, t) in poses.iter().zip(times_s) {
        let _ = write!(text, "{t:.6}");
        for (dof, value) in q.iter().enumerate() {
            let value = if body::skeleton::is_translation_dof(dof) { *value } else { value.to_degrees() };
            let _ = write!(text, "\t{value:.6}");
        }
        text.push('\n');
    }
    text
}
