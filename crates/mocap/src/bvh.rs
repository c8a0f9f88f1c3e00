//! BVH: reading any hierarchy (any channel layout and rotation order per joint, position
//! channels on any joint) into a [`SourceMotion`], and writing a fitted [`Motion`] as BVH.
//!
//! Reading: a joint's local transform is its `OFFSET` plus its position channels, then its
//! rotation channels composed in the order listed (each about the axis as moved by the previous
//! ones, the BVH convention); angles in degrees. End sites become points named `<joint>_end`.
//!
//! Writing: y up (as Blender's importer expects by default: Forward −Z, Up Y), metres. The
//! hierarchy is the figure's segments plus `l_foot`/`r_foot` at the ankles and `l_hand`/`r_hand`
//! at the wrists (zero rotations: the figure's feet and hands are rigid), with end sites at the
//! toe tips, hand tips and the top of the head. The root has 6 channels (`Xposition Yposition
//! Zposition`, then 3 rotations) and every other joint 3 rotation channels, the layout Blender,
//! MotionBuilder and assimp import (Blender rejects a joint with 1 or 2 rotation channels). A
//! joint's channels are the figure's Euler angles in the figure's order, renamed for y up (x
//! stays x, the figure's y is BVH −Z, its z is BVH Y), followed by zero channels for the axes
//! the joint lacks (a knee is `Zrotation Xrotation Yrotation` with only the first non-zero), so
//! a BVH reader composes exactly the figure's rotations.

use crate::source::{choose_unit, nice_rate, LengthUnit, SourceMotion, UpAxis};
use crate::{MocapError, Motion};
use body::bounds;
use body::euler::axis_rotation;
use body::quote::excerpt;
use body::skeleton::Segment;
use body::Axis;
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write;
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Channel {
    Position(usize),
    Rotation(Axis),
}

#[derive(Debug)]
struct Joint {
    name: String,
    parent: Option<usize>,
    offset: Vector3<f64>,
    channels: Vec<Channel>,
    first_channel: usize,
    end_site: Option<Vector3<f64>>,
}

struct Tokens<'a> {
    items: Vec<(usize, &'a str)>,
    next: usize,
    path: &'a Path,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str, path: &'a Path) -> Self {
        let items = text.lines().enumerate().flat_map(|(n, line)| line.split_whitespace().map(move |t| (n + 1, t))).collect();
        Tokens { items, next: 0, path }
    }

    fn line(&self) -> usize {
        self.items.get(self.next.min(self.items.len().saturating_sub(1))).map_or(0, |t| t.0)
    }

    fn error(&self, message: impl std::fmt::Display) -> MocapError {
        MocapError::format(self.path, format!("line {}: {message}", self.line()))
    }

    fn word(&mut self) -> Result<&'a str, MocapError> {
        let token = self.items.get(self.next).map(|t| t.1).ok_or_else(|| self.error("unexpected end of file"))?;
        self.next += 1;
        Ok(token)
    }

    fn keyword(&mut self, expected: &str) -> Result<(), MocapError> {
        let word = self.word()?;
        if word.eq_ignore_ascii_case(expected) {
            Ok(())
        } else {
            self.next -= 1;
            Err(self.error(format!("expected `{expected}`, found `{}`", excerpt(word))))
        }
    }

    /// A header number (`Frames:`, `Frame Time:`): any finite value, its bound checked by the caller.
    fn header_number(&mut self) -> Result<f64, MocapError> {
        let word = self.word()?;
        word.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
            self.next -= 1;
            self.error(format!("`{}` is not a number", excerpt(word)))
        })
    }

    fn number(&mut self) -> Result<f64, MocapError> {
        let word = self.word()?;
        word.parse::<f64>().ok().filter(|v| v.abs() <= bounds::MAX_COORDINATE).ok_or_else(|| {
            self.next -= 1;
            self.error(format!("`{}` is not a number of magnitude at most {}", excerpt(word), bounds::MAX_COORDINATE))
        })
    }

    fn vector(&mut self) -> Result<Vector3<f64>, MocapError> {
        Ok(Vector3::new(self.number()?, self.number()?, self.number()?))
    }
}

fn parse_channel(name: &str) -> Option<Channel> {
    Some(match name.to_ascii_lowercase().as_str() {
        "xposition" => Channel::Position(0),
        "yposition" => Channel::Position(1),
        "zposition" => Channel::Position(2),
        "xrotation" => Channel::Rotation(Axis::X),
        "yrotation" => Channel::Rotation(Axis::Y),
        "zrotation" => Channel::Rotation(Axis::Z),
        _ => return None,
    })
}

/// Reads one joint's name, `{`, `OFFSET` and `CHANNELS` (its children and `}` come after).
fn parse_joint_header(tokens: &mut Tokens, parent: Option<usize>, channel_count: usize) -> Result<Joint, MocapError> {
    let name = tokens.word()?.to_string();
    tokens.keyword("{")?;
    tokens.keyword("OFFSET")?;
    let offset = tokens.vector()?;
    tokens.keyword("CHANNELS")?;
    let count = tokens.number()?;
    if count.fract() != 0.0 || !(0.0..=6.0).contains(&count) {
        return Err(tokens.error(format!("joint `{}` declares {count} channels (0-6 allowed)", excerpt(&name))));
    }
    let mut channels = Vec::new();
    for _ in 0..count as usize {
        let word = tokens.word()?;
        channels.push(parse_channel(word).ok_or_else(|| tokens.error(format!("`{}` is not a BVH channel", excerpt(word))))?);
    }
    Ok(Joint { name, parent, offset, channels, first_channel: channel_count, end_site: None })
}

/// Reads the hierarchy from the root's name on, iteratively (a stack of open joints, so that
/// no nesting depth can overflow the call stack), within [`bounds::MAX_JOINTS`] joints and
/// [`bounds::MAX_NESTING`] levels; returns the joints and the number of channels.
fn parse_hierarchy(tokens: &mut Tokens) -> Result<(Vec<Joint>, usize), MocapError> {
    let mut joints = vec![parse_joint_header(tokens, None, 0)?];
    let mut channel_count = joints[0].channels.len();
    let mut open = vec![0];
    while let Some(&index) = open.last() {
        let word = tokens.word()?;
        match word.to_ascii_uppercase().as_str() {
            "JOINT" => {
                if joints.len() >= bounds::MAX_JOINTS {
                    return Err(tokens.error(format!("more than {} joints", bounds::MAX_JOINTS)));
                }
                if open.len() >= bounds::MAX_NESTING {
                    return Err(tokens.error(format!("joints nested more than {} deep", bounds::MAX_NESTING)));
                }
                let joint = parse_joint_header(tokens, Some(index), channel_count)?;
                channel_count += joint.channels.len();
                open.push(joints.len());
                joints.push(joint);
            }
            "END" => {
                tokens.keyword("Site")?;
                tokens.keyword("{")?;
                tokens.keyword("OFFSET")?;
                joints[index].end_site = Some(tokens.vector()?);
                tokens.keyword("}")?;
            }
            "}" => {
                open.pop();
            }
            _ => {
                tokens.next -= 1;
                return Err(tokens.error(format!("expected JOINT, End Site or `}}`, found `{}`", excerpt(word))));
            }
        }
    }
    Ok((joints, channel_count))
}

/// A parsed BVH file: its hierarchy, frame time and channel values.
struct BvhFile {
    joints: Vec<Joint>,
    frame_time_s: f64,
    rows: Vec<Vec<f64>>,
    warnings: Vec<String>,
}

fn parse(text: &str, path: &Path) -> Result<BvhFile, MocapError> {
    let mut tokens = Tokens::new(text, path);
    tokens.keyword("HIERARCHY")?;
    tokens.keyword("ROOT")?;
    let (joints, channel_count) = parse_hierarchy(&mut tokens)?;
    tokens.keyword("MOTION")?;
    tokens.keyword("Frames:")?;
    let frames = tokens.header_number()?;
    if frames.fract() != 0.0 || frames < 1.0 {
        return Err(tokens.error(format!("`Frames: {frames}` must be a positive whole number")));
    }
    if frames > bounds::MAX_FRAMES as f64 {
        return Err(tokens.error(format!("`Frames: {frames}` is past the bound of {} frames", bounds::MAX_FRAMES)));
    }
    tokens.keyword("Frame")?;
    tokens.keyword("Time:")?;
    let frame_time_s = tokens.header_number()?;
    if !(frame_time_s > 0.0 && frame_time_s <= bounds::MAX_SECONDS && 1.0 / frame_time_s <= bounds::MAX_FPS) {
        return Err(tokens.error(format!("the frame time {frame_time_s} s must be from {} s (the bound of {} fps) to {} s", 1.0 / bounds::MAX_FPS, bounds::MAX_FPS, bounds::MAX_SECONDS)));
    }
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut warnings = Vec::new();
    let mut by_line: Vec<(usize, Vec<&str>)> = Vec::new();
    for &(line, token) in &tokens.items[tokens.next..] {
        match by_line.last_mut() {
            Some((l, values)) if *l == line => values.push(token),
            _ => by_line.push((line, vec![token])),
        }
    }
    for (line, values) in &by_line {
        if values.len() != channel_count {
            return Err(MocapError::format(
                path,
                format!("line {line}: frame {} has {} values, the hierarchy declares {channel_count} channels", rows.len(), values.len()),
            ));
        }
        let row = values
            .iter()
            .map(|v| v.parse::<f64>().ok().filter(|x| x.abs() <= bounds::MAX_COORDINATE))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| MocapError::format(path, format!("line {line}: a value of frame {} is not a number of magnitude at most {}", rows.len(), bounds::MAX_COORDINATE)))?;
        rows.push(row);
    }
    let declared = frames as usize;
    if rows.len() < declared {
        return Err(MocapError::format(path, format!("truncated: `Frames: {declared}` but only {} frame rows", rows.len())));
    }
    if rows.len() > declared {
        warnings.push(format!("{} frame rows beyond the declared {declared} ignored", rows.len() - declared));
        rows.truncate(declared);
    }
    Ok(BvhFile { joints, frame_time_s, rows, warnings })
}

/// World positions of every joint and end site for one row of channel values (file units).
fn pose_points(joints: &[Joint], row: Option<&[f64]>, points: &mut Vec<Vector3<f64>>) {
    points.clear();
    let mut world: Vec<(Matrix3<f64>, Vector3<f64>)> = Vec::with_capacity(joints.len());
    let mut ends = Vec::new();
    for joint in joints {
        let mut translation = joint.offset;
        let mut rotation = Matrix3::identity();
        if let Some(row) = row {
            for (k, channel) in joint.channels.iter().enumerate() {
                let value = row[joint.first_channel + k];
                match *channel {
                    Channel::Position(axis) => translation[axis] += value,
                    Channel::Rotation(axis) => rotation *= axis_rotation(axis, value.to_radians()),
                }
            }
        }
        let (parent_rotation, parent_origin) = joint.parent.map_or((Matrix3::identity(), Vector3::zeros()), |p| world[p]);
        let origin = parent_origin + parent_rotation * translation;
        let orientation = parent_rotation * rotation;
        world.push((orientation, origin));
        points.push(origin);
        if let Some(end) = joint.end_site {
            ends.push(origin + orientation * end);
        }
    }
    points.extend(ends);
}

/// Reads a BVH file: lengths in `unit` (detected from the rest height when `None`), with `up`
/// the file's up axis.
pub fn read_bvh(path: &Path, unit: Option<LengthUnit>, up: UpAxis) -> Result<SourceMotion, MocapError> {
    let text = body::bounds::read_text(path).map_err(|e| MocapError::io(path, e))?;
    let file = parse(&text, path)?;
    let mut names: Vec<String> = file.joints.iter().map(|j| j.name.clone()).collect();
    names.extend(file.joints.iter().filter(|j| j.end_site.is_some()).map(|j| format!("{}_end", j.name)));
    let mut points = Vec::new();
    pose_points(&file.joints, None, &mut points);
    let rest_file: Vec<Vector3<f64>> = points.iter().map(|p| up.to_z_up(*p)).collect();
    let (low, high) = rest_file.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.z), h.max(p.z)));
    let mut warnings = file.warnings;
    let unit = choose_unit(unit, high - low, path, &mut warnings)?;
    let scale = unit.metres();
    let frames = file
        .rows
        .iter()
        .map(|row| {
            pose_points(&file.joints, Some(row), &mut points);
            points.iter().map(|p| up.to_z_up(*p) * scale).collect()
        })
        .collect();
    Ok(SourceMotion {
        names,
        rest: rest_file.iter().map(|p| p * scale).collect(),
        fps: nice_rate(1.0 / file.frame_time_s),
        frames,
        metres_per_unit: scale,
        warnings,
    })
}

/// The written channel of one of the figure's rotation axes, and the sign of its angle.
fn y_up_channel(axis: Axis) -> (&'static str, f64) {
    match axis {
        Axis::X => ("Xrotation", 1.0),
        Axis::Y => ("Zrotation", -1.0),
        Axis::Z => ("Yrotation", 1.0),
    }
}

/// One written channel: its BVH name and where its value comes from.
#[derive(Clone, Copy)]
struct WrittenChannel {
    name: &'static str,
    /// The figure's DOF and the sign it takes in the y-up file; `None` for a rotation the
    /// figure does not have at this joint (always zero).
    dof: Option<(usize, f64)>,
}

impl WrittenChannel {
    /// The channel's value in a pose: metres for positions, degrees for rotations.
    fn value(self, q: &body::Q) -> f64 {
        match self.dof {
            Some((dof, sign)) if body::skeleton::is_translation_dof(dof) => sign * q[dof],
            Some((dof, sign)) => sign * q[dof].to_degrees(),
            None => 0.0,
        }
    }
}

struct WrittenJoint {
    name: String,
    parent: Option<usize>,
    offset: Vector3<f64>,
    channels: Vec<WrittenChannel>,
    end_site: Option<Vector3<f64>>,
}

/// The root's position channels: `Xposition Yposition Zposition` of the y-up file are the
/// figure's `root_tx`, `root_tz` and `−root_ty`.
const ROOT_POSITIONS: [WrittenChannel; 3] = [
    WrittenChannel { name: "Xposition", dof: Some((0, 1.0)) },
    WrittenChannel { name: "Yposition", dof: Some((2, 1.0)) },
    WrittenChannel { name: "Zposition", dof: Some((1, -1.0)) },
];

/// Three rotation channels for a joint with `first` its first rotational DOF and `axes` its
/// rotation axes: the figure's axes in the figure's order, then the axes it lacks as zero
/// channels. `R_a · R_b · R_c(0) = R_a · R_b`, so the composition is the figure's rotation, and
/// every joint carries the 3 rotation channels that importers such as Blender's require.
fn rotation_channels(first: usize, axes: &[Axis]) -> Vec<WrittenChannel> {
    let own = axes.iter().enumerate().map(|(k, &axis)| {
        let (name, sign) = y_up_channel(axis);
        WrittenChannel { name, dof: Some((first + k, sign)) }
    });
    let missing = [Axis::X, Axis::Y, Axis::Z].into_iter().filter(|a| !axes.contains(a)).map(|axis| WrittenChannel { name: y_up_channel(axis).0, dof: None });
    own.chain(missing).collect()
}

fn written_hierarchy(motion: &Motion) -> Vec<WrittenJoint> {
    use Segment::*;
    let figure = motion.figure();
    let d = figure.dimensions();
    let mut joints: Vec<WrittenJoint> = Vec::new();
    let mut index_of = std::collections::HashMap::new();
    for segment in Segment::ALL {
        let joint = segment.joint();
        let mut channels = if segment == Pelvis { ROOT_POSITIONS.to_vec() } else { Vec::new() };
        channels.extend(rotation_channels(joint.first_rotation_dof(), joint.axes));
        joints.push(WrittenJoint {
            name: segment.name().to_string(),
            parent: segment.parent().map(|p| index_of[&p]),
            offset: if segment == Pelvis { Vector3::zeros() } else { figure.joint_offset(segment) },
            channels,
            end_site: (segment == Head).then(|| Vector3::new(0.0, 0.0, d.head_length_m)),
        });
        index_of.insert(segment, joints.len() - 1);
        let (extra, offset, end) = match segment {
            LShank | RShank => (
                if segment == LShank { "l_foot" } else { "r_foot" },
                Vector3::new(0.0, 0.0, -d.shank_length_m),
                Vector3::new(d.foot_length_m - d.heel_length_m, 0.0, -d.ankle_height_m),
            ),
            LForearm | RForearm => (
                if segment == LForearm { "l_hand" } else { "r_hand" },
                Vector3::new(0.0, 0.0, -d.forearm_length_m),
                Vector3::new(0.0, 0.0, -d.hand_length_m),
            ),
            _ => continue,
        };
        joints.push(WrittenJoint {
            name: extra.to_string(),
            parent: Some(joints.len() - 1),
            offset,
            channels: rotation_channels(0, &[]),
            end_site: Some(end),
        });
    }
    joints
}

/// The motion as BVH text (y up, metres, degrees).
pub fn write_bvh(motion: &Motion) -> String {
    let joints = written_hierarchy(motion);
    let mut text = String::from("HIERARCHY\n");
    fn write_joint(text: &mut String, joints: &[WrittenJoint], index: usize, depth: usize) {
        let indent = "\t".repeat(depth);
        let joint = &joints[index];
        let keyword = if joint.parent.is_none() { "ROOT" } else { "JOINT" };
        let o = UpAxis::Y.from_z_up(joint.offset);
        let _ = writeln!(text, "{indent}{keyword} {}\n{indent}{{\n{indent}\tOFFSET {:.6} {:.6} {:.6}", joint.name, o.x, o.y, o.z);
        let names: Vec<&str> = joint.channels.iter().map(|c| c.name).collect();
        let _ = writeln!(text, "{indent}\tCHANNELS {} {}", names.len(), names.join(" "));
        for child in (0..joints.len()).filter(|&c| joints[c].parent == Some(index)) {
            write_joint(text, joints, child, depth + 1);
        }
        if let Some(end) = joint.end_site {
            let e = UpAxis::Y.from_z_up(end);
            let _ = writeln!(text, "{indent}\tEnd Site\n{indent}\t{{\n{indent}\t\tOFFSET {:.6} {:.6} {:.6}\n{indent}\t}}", e.x, e.y, e.z);
        }
        let _ = writeln!(text, "{indent}}}");
    }
    write_joint(&mut text, &joints, 0, 0);
    let _ = writeln!(text, "MOTION\nFrames: {}\nFrame Time: {:.8}", motion.len(), 1.0 / motion.fps());
    for q in motion.frames() {
        let values: Vec<String> = joints.iter().flat_map(|j| &j.channels).map(|c| format!("{:.6}", c.value(q))).collect();
        let _ = writeln!(text, "{}", values.join(" "));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use body::Figure;

    #[test]
    fn every_joint_composes_the_figures_rotation() {
        let figure = Figure::default();
        let mut q = figure.neutral_pose();
        for (dof, v) in q.iter_mut().enumerate().skip(3) {
            *v += 0.4 * ((dof as f64) * 2.3).cos();
        }
        let motion = Motion::new(figure, 30.0, vec![q]).unwrap();
        let path = Path::new("written.bvh");
        let file = parse(&write_bvh(&motion), path).unwrap();
        // The y-up file's frame in the figure's: columns are the file's axes in z-up coordinates.
        let c = Matrix3::from_columns(&[Vector3::x(), UpAxis::Y.to_z_up(Vector3::y()), UpAxis::Y.to_z_up(Vector3::z())]);
        for segment in Segment::ALL {
            let joint = file.joints.iter().find(|j| j.name == segment.name()).unwrap();
            let mut written = Matrix3::identity();
            for (k, channel) in joint.channels.iter().enumerate() {
                if let Channel::Rotation(axis) = *channel {
                    written *= axis_rotation(axis, file.rows[0][joint.first_channel + k].to_radians());
                }
            }
            let spec = segment.joint();
            let first = spec.first_rotation_dof();
            let own = body::euler::euler_rotation(spec.axes, &q[first..first + spec.axes.len()]);
            let error = (c * written * c.transpose() - own).norm();
            assert!(error < 1e-5, "{}: rotation differs by {error}", segment.name());
        }
    }

    #[test]
    fn written_bvh_reads_back_to_the_figure_markers() {
        let figure = Figure::default();
        let mut q = figure.neutral_pose();
        for (dof, v) in q.iter_mut().enumerate().skip(3) {
            *v += 0.2 * ((dof as f64) * 1.7).sin();
        }
        q[0] = 0.3;
        q[1] = -0.2;
        let motion = Motion::new(figure.clone(), 30.0, vec![q]).unwrap();
        let text = write_bvh(&motion);
        let path = std::env::temp_dir().join(format!("dynatrack-bvh-{}.bvh", std::process::id()));
        std::fs::write(&path, &text).unwrap();
        let source = read_bvh(&path, Some(LengthUnit::Metres), UpAxis::Y).unwrap();
        std::fs::remove_file(&path).unwrap();
        let frames = figure.forward(&q);
        let at = |name: &str| source.frames[0][source.index(name).unwrap()];
        let check = |name: &str, expected: Vector3<f64>| assert!((at(name) - expected).norm() < 1e-5, "{name}: {} vs {expected}", at(name));
        for segment in Segment::ALL {
            check(segment.name(), frames.origin[segment.index()]);
        }
        let markers = figure.marker_positions(&q);
        check("l_foot_end", markers[body::markers::LEFT_TOE]);
        check("r_hand", markers[body::markers::marker_index("rwri").unwrap()]);
    }
}
