//! OpenSim's motion files (`.mot`): tables of values over time, such as the figure's joint
//! angles ([`write_mot`]) or the loads of a simulation ([`write_mot_table`]).
//!
//! Layout: the table's name, `version=1`, `nRows=N`, `nColumns=M`, `inDegrees=yes` (or `no`),
//! `endheader`, then the `time` column and the table's columns, tab-separated; time in seconds.
//! Joint angles ([`write_mot`]): one column per DOF named as the figure's DOFs (`root_tx …
//! rknee_y`, see [`body::DOF_NAMES`]), rotations in degrees, the root's translations in metres.
//! The values are the figure's own coordinates: the root translation is in its z-up world
//! (`root_tz` is the pelvis height), and every angle is an intrinsic Euler angle of its joint in
//! the figure's order.

use body::{Q, DOF_NAMES};
use std::fmt::Write;

/// Poses at `times_s` as `.mot` text, its header naming the motion `name`.
pub fn write_mot(poses: &[Q], times_s: &[f64], name: &str) -> String {
    let rows: Vec<Vec<f64>> = poses
        .iter()
        .map(|q| q.iter().enumerate().map(|(dof, &value)| if body::skeleton::is_translation_dof(dof) { value } else { value.to_degrees() }).collect())
        .collect();
    write_mot_table(name, true, &DOF_NAMES, times_s, &rows)
}

/// A table as `.mot` text, its header naming it `name` and saying whether its angles are in
/// degrees (`in_degrees`): the `time` column of `times_s`, then `columns`, one row of values per
/// time (as many as the columns).
pub fn write_mot_table(name: &str, in_degrees: bool, columns: &[impl AsRef<str>], times_s: &[f64], rows: &[Vec<f64>]) -> String {
    let degrees = if in_degrees { "yes" } else { "no" };
    let mut text = format!("{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees={degrees}\nendheader\ntime", rows.len(), columns.len() + 1);
    for column in columns {
        let _ = write!(text, "\t{}", column.as_ref());
    }
    text.push('\n');
    for (row, t) in rows.iter().zip(times_s) {
        let _ = write!(text, "{t:.6}");
        for value in row {
            let _ = write!(text, "\t{value:.6}");
        }
        text.push('\n');
    }
    text
}
