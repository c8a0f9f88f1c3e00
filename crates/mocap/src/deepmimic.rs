//! DeepMimic motions: a character file (`characters/humanoid3d.txt`, JSON: the skeleton's joints
//! with their parents, types and offsets, and each body's shape) and a motion file
//! (`motions/humanoid3d_*.txt`, JSON: `Frames`, each `[dt, root position (3), root quaternion
//! wxyz (4), then per joint in ID order a quaternion wxyz (spherical), one angle about the joint's
//! z axis (revolute) or nothing (fixed)]`), in metres with y up, read into a [`SourceMotion`].
//!
//! Points: every joint centre by forward kinematics, named as the joint; and end points
//! `<joint>_end` of the leaf bodies that have one: the tip of the sole of a box foot (its front
//! bottom edge, +x and −y in the body's frame), the top of a sphere head (its centre plus its
//! radius along its offset from the joint).

use body::bounds;
use body::quote::excerpt;
use crate::source::{SourceMotion, UpAxis};
use crate::MocapError;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
struct CharacterFile {
    #[serde(rename = "Skeleton")]
    skeleton: Skeleton,
    #[serde(rename = "BodyDefs", default)]
    bodies: Vec<Body>,
}

#[derive(Deserialize)]
struct Skeleton {
    #[serde(rename = "Joints")]
    joints: Vec<Joint>,
}

#[derive(Deserialize)]
#[serde(rename_all = "PascalCase")]
struct Joint {
    #[serde(rename = "ID")]
    id: usize,
    name: String,
    #[serde(rename = "Type")]
    kind: String,
    parent: i64,
    attach_x: f64,
    attach_y: f64,
    attach_z: f64,
    #[serde(default)]
    attach_theta_x: f64,
    #[serde(default)]
    attach_theta_y: f64,
    #[serde(default)]
    attach_theta_z: f64,
}

#[derive(Deserialize)]
#[serde(rename_all = "PascalCase")]
struct Body {
    name: String,
    shape: String,
    attach_x: f64,
    attach_y: f64,
    attach_z: f64,
    param0: f64,
    param1: f64,
}

#[derive(Deserialize)]
struct MotionFile {
    #[serde(rename = "Frames")]
    frames: Vec<Vec<f64>>,
}

/// Numbers a joint reads from a frame.
fn joint_values(joint: &Joint, path: &Path) -> Result<usize, MocapError> {
    match joint.kind.as_str() {
        "none" => Ok(7),
        "spherical" => Ok(4),
        "revolute" => Ok(1),
        "fixed" => Ok(0),
        other => Err(MocapError::format(path, format!("joint `{}`: unsupported type `{}` (spherical, revolute, fixed)", excerpt(&joint.name), excerpt(other)))),
    }
}

/// Reads a DeepMimic motion over its character; `up` is the files' up axis (y for DeepMimic).
pub fn read_deepmimic(character_path: &Path, motion_path: &Path, up: UpAxis) -> Result<SourceMotion, MocapError> {
    let text = body::bounds::read_text(character_path).map_err(|e| MocapError::io(character_path, e))?;
    let character: CharacterFile = serde_json::from_str(&text).map_err(|e| MocapError::format(character_path, format!("not a DeepMimic character: {}", body::quote::json_error(&e))))?;
    let joints = character.skeleton.joints;
    bounds::count("joints", joints.len(), 1, bounds::MAX_JOINTS).map_err(|e| MocapError::format(character_path, e.to_string()))?;
    for (index, joint) in joints.iter().enumerate() {
        if joint.id != index || (index == 0) != (joint.parent < 0) || joint.parent >= index as i64 {
            return Err(MocapError::format(character_path, format!("joint `{}`: joints must be listed by ID, each after its parent, the root first", excerpt(&joint.name))));
        }
        if joint.attach_theta_x != 0.0 || joint.attach_theta_y != 0.0 || joint.attach_theta_z != 0.0 {
            return Err(MocapError::format(character_path, format!("joint `{}`: rotated joint frames (AttachTheta) are not supported", excerpt(&joint.name))));
        }
    }
    if joints.first().map(|j| j.kind.as_str()) != Some("none") {
        return Err(MocapError::format(character_path, "the first joint must be the root (type `none`)"));
    }
    let text = body::bounds::read_text(motion_path).map_err(|e| MocapError::io(motion_path, e))?;
    let motion: MotionFile = serde_json::from_str(&text).map_err(|e| MocapError::format(motion_path, format!("not a DeepMimic motion: {}", body::quote::json_error(&e))))?;
    // Numbers each joint reads from a frame, and where they start (after the frame's duration).
    let counts: Vec<usize> = joints.iter().map(|j| joint_values(j, character_path)).collect::<Result<_, _>>()?;
    let starts: Vec<usize> = counts.iter().scan(1, |at, &n| Some(std::mem::replace(at, *at + n))).collect();
    let values = 1 + counts.iter().sum::<usize>();
    if motion.frames.len() < 2 {
        return Err(MocapError::format(motion_path, "a motion needs at least 2 frames"));
    }
    bounds::count("frames", motion.frames.len(), 2, bounds::MAX_FRAMES).map_err(|e| MocapError::format(motion_path, e.to_string()))?;
    for (f, frame) in motion.frames.iter().enumerate() {
        if frame.len() != values {
            return Err(MocapError::format(motion_path, format!("frame {f}: {} numbers, the character needs {values}", frame.len())));
        }
        if let Some(bad) = frame.iter().position(|v| v.is_nan() || v.abs() > bounds::MAX_COORDINATE) {
            return Err(MocapError::format(motion_path, format!("frame {f}: value {bad} is not a number of magnitude at most {}", bounds::MAX_COORDINATE)));
        }
    }
    // The last frame's duration is often 0 (nothing follows it); the others give the rate.
    let durations: Vec<f64> = motion.frames[..motion.frames.len() - 1].iter().map(|f| f[0]).collect();
    let frame_s = durations.iter().sum::<f64>() / durations.len() as f64;
    if !(frame_s > 0.0) || durations.iter().any(|d| (d - frame_s).abs() > 0.01 * frame_s) {
        return Err(MocapError::format(motion_path, "frame durations must be positive and equal"));
    }
    if !(frame_s <= bounds::MAX_SECONDS && 1.0 / frame_s <= bounds::MAX_FPS) {
        return Err(MocapError::format(motion_path, format!("the frame duration {frame_s} s must be from {} s (the bound of {} fps) to {} s", 1.0 / bounds::MAX_FPS, bounds::MAX_FPS, bounds::MAX_SECONDS)));
    }
    let offset = |j: &Joint| Vector3::new(j.attach_x, j.attach_y, j.attach_z);
    // End points: (name, joint, offset in the joint's frame).
    let mut ends = Vec::new();
    for (index, joint) in joints.iter().enumerate() {
        let leaf = !joints.iter().any(|j| j.parent == index as i64);
        let Some(body) = character.bodies.iter().find(|b| b.name == joint.name).filter(|_| leaf) else { continue };
        let center = Vector3::new(body.attach_x, body.attach_y, body.attach_z);
        let end = match body.shape.as_str() {
            "box" => Some(center + Vector3::new(0.5 * body.param0, -0.5 * body.param1, 0.0)),
            "sphere" if center.norm() > 1e-9 => Some(center + center.normalize() * 0.5 * body.param0),
            _ => None,
        };
        if let Some(end) = end {
            ends.push((format!("{}_end", joint.name), index, end));
        }
    }
    let pose = |frame: &[f64]| -> Vec<Vector3<f64>> {
        let mut rotation = vec![UnitQuaternion::identity(); joints.len()];
        let mut position = vec![Vector3::zeros(); joints.len()];
        for (index, (joint, &at)) in joints.iter().zip(&starts).enumerate() {
            let quaternion = |at: usize| UnitQuaternion::from_quaternion(Quaternion::new(frame[at], frame[at + 1], frame[at + 2], frame[at + 3]));
            let local = match joint.kind.as_str() {
                "none" => {
                    position[0] = Vector3::new(frame[at], frame[at + 1], frame[at + 2]);
                    quaternion(at + 3)
                }
                "spherical" => quaternion(at),
                "revolute" => UnitQuaternion::from_axis_angle(&Vector3::z_axis(), frame[at]),
                _ => UnitQuaternion::identity(),
            };
            if index > 0 {
                let parent = joint.parent as usize;
                position[index] = position[parent] + rotation[parent] * offset(joint);
                rotation[index] = rotation[parent] * local;
            } else {
                rotation[0] = local;
            }
        }
        let mut points = position.clone();
        points.extend(ends.iter().map(|(_, joint, end)| position[*joint] + rotation[*joint] * end));
        points.into_iter().map(|p| up.to_z_up(p)).collect()
    };
    // The rest pose: the root at the origin, every rotation the identity.
    let mut rest_frame = vec![0.0; values];
    rest_frame[4] = 1.0;
    for (joint, &at) in joints.iter().zip(&starts) {
        if joint.kind == "spherical" {
            rest_frame[at] = 1.0;
        }
    }
    let mut names: Vec<String> = joints.iter().map(|j| j.name.clone()).collect();
    names.extend(ends.iter().map(|(name, _, _)| name.clone()));
    Ok(SourceMotion {
        names,
        rest: pose(&rest_frame),
        fps: 1.0 / frame_s,
        frames: motion.frames.iter().map(|f| pose(f)).collect(),
        metres_per_unit: 1.0,
        warnings: Vec::new(),
    })
}
