//! ASF/AMC (Acclaim, as used by the CMU database) into a [`SourceMotion`].
//!
//! Conventions (CMU): `:units length L` means file lengths are inches / L; angles in degrees
//! unless `angle rad`. Each bone has a `direction` and `length` in the skeleton's rest frame and
//! an `axis ax ay az ORDER` giving its local frame C (rotations applied in the order named, so
//! `XYZ` is `C = Rz·Ry·Rx`). AMC gives each bone's motion rotation L over its `dof` list in the
//! same way (applied in the listed order). A bone's world rotation is
//! `W = W_parent · C · L · C⁻¹`; it starts at its parent's end and ends at
//! `start + W · direction · length`. The root's `order` names its channels (translation and
//! rotation); its `axis` names the order of its rotation. Points are the bones' start points
//! (named as the bone) and end points (`<bone>_end`), plus `root`.

use body::bounds;
use body::quote::excerpt;
use crate::source::{LengthUnit, SourceMotion, UpAxis};
use crate::MocapError;
use body::euler::axis_rotation;
use body::Axis;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Dof {
    Translation(usize),
    Rotation(Axis),
}

#[derive(Debug)]
struct Bone {
    name: String,
    parent: Option<usize>,
    direction: Vector3<f64>,
    length: f64,
    axis: Matrix3<f64>,
    dofs: Vec<Dof>,
}

fn parse_axis_letter(c: char) -> Option<Axis> {
    match c.to_ascii_uppercase() {
        'X' => Some(Axis::X),
        'Y' => Some(Axis::Y),
        'Z' => Some(Axis::Z),
        _ => None,
    }
}

/// Rotation of angles applied in `order` (first letter first): `R_last · … · R_first`.
/// Whether `axes` is an order of X, Y and Z (each once).
fn is_axis_order(axes: &[Axis]) -> bool {
    axes.len() == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2]
}

fn ordered_rotation(order: &[Axis], angles_rad: &[f64]) -> Matrix3<f64> {
    order.iter().zip(angles_rad).fold(Matrix3::identity(), |r, (&axis, &angle)| axis_rotation(axis, angle) * r)
}

fn parse_dof(name: &str) -> Option<Dof> {
    Some(match name.to_ascii_lowercase().as_str() {
        "tx" => Dof::Translation(0),
        "ty" => Dof::Translation(1),
        "tz" => Dof::Translation(2),
        "rx" => Dof::Rotation(Axis::X),
        "ry" => Dof::Rotation(Axis::Y),
        "rz" => Dof::Rotation(Axis::Z),
        _ => return None,
    })
}

struct Skeleton {
    bones: Vec<Bone>,
    /// Metres per file length unit.
    length_m: f64,
    degrees: bool,
    root_dofs: Vec<Dof>,
    root_axis: Matrix3<f64>,
    root_position: Vector3<f64>,
}

fn numbers(words: &[&str], path: &Path, line: usize, count: usize) -> Result<Vec<f64>, MocapError> {
    let values: Option<Vec<f64>> = words.iter().take(count).map(|w| w.parse::<f64>().ok().filter(|v| v.abs() <= bounds::MAX_COORDINATE)).collect();
    match values {
        Some(v) if v.len() == count => Ok(v),
        _ => Err(MocapError::format(path, format!("line {line}: expected {count} numbers"))),
    }
}

fn parse_asf(text: &str, path: &Path) -> Result<Skeleton, MocapError> {
    let mut section = String::new();
    let mut length_scale = 1.0;
    let mut degrees = true;
    let mut root_dofs = Vec::new();
    let mut root_axis_order: Vec<Axis> = vec![Axis::X, Axis::Y, Axis::Z];
    let mut root_position = Vector3::zeros();
    let mut root_orientation = [0.0; 3];
    let mut bones: Vec<Bone> = Vec::new();
    let mut current: Option<Bone> = None;
    let mut hierarchy: Vec<(usize, String, Vec<String>)> = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let words: Vec<&str> = content.split_whitespace().collect();
        if let Some(name) = words[0].strip_prefix(':') {
            section = name.to_ascii_lowercase();
            continue;
        }
        match section.as_str() {
            "units" => match words[0] {
                "length" => length_scale = numbers(&words[1..], path, line, 1)?[0],
                "angle" => degrees = !words.get(1).is_some_and(|w| w.starts_with("rad")),
                _ => {}
            },
            "root" => match words[0] {
                "order" => {
                    root_dofs = words[1..]
                        .iter()
                        .map(|w| parse_dof(w).ok_or_else(|| MocapError::format(path, format!("line {line}: unknown root channel `{}`", excerpt(w)))))
                        .collect::<Result<_, _>>()?
                }
                "axis" => {
                    let letters = words.get(1).copied().unwrap_or("XYZ");
                    root_axis_order = letters.chars().map(parse_axis_letter).collect::<Option<Vec<_>>>().filter(|a| is_axis_order(a)).ok_or_else(|| {
                        MocapError::format(path, format!("line {line}: root axis `{}` is not an order of X, Y, Z", excerpt(letters)))
                    })?;
                }
                "position" => root_position = Vector3::from_vec(numbers(&words[1..], path, line, 3)?),
                "orientation" => root_orientation.copy_from_slice(&numbers(&words[1..], path, line, 3)?),
                _ => {}
            },
            "bonedata" => match words[0] {
                "begin" => {
                    current = Some(Bone {
                        name: String::new(),
                        parent: None,
                        direction: Vector3::zeros(),
                        length: 0.0,
                        axis: Matrix3::identity(),
                        dofs: Vec::new(),
                    })
                }
                "end" => {
                    let bone = current.take().ok_or_else(|| MocapError::format(path, format!("line {line}: `end` without `begin`")))?;
                    if bone.name.is_empty() {
                        return Err(MocapError::format(path, format!("line {line}: a bone has no name")));
                    }
                    if bones.len() >= bounds::MAX_JOINTS {
                        return Err(MocapError::format(path, format!("line {line}: more than {} bones", bounds::MAX_JOINTS)));
                    }
                    bones.push(bone);
                }
                keyword => {
                    let bone = current.as_mut().ok_or_else(|| MocapError::format(path, format!("line {line}: `{}` outside a bone", excerpt(keyword))))?;
                    match keyword {
                        "name" => bone.name = words.get(1).unwrap_or(&"").to_string(),
                        "direction" => bone.direction = Vector3::from_vec(numbers(&words[1..], path, line, 3)?),
                        "length" => bone.length = numbers(&words[1..], path, line, 1)?[0],
                        "axis" => {
                            let angles = numbers(&words[1..], path, line, 3)?;
                            let order = words.get(4).copied().unwrap_or("XYZ");
                            let axes = order.chars().map(parse_axis_letter).collect::<Option<Vec<_>>>().filter(|a| is_axis_order(a)).ok_or_else(|| {
                                MocapError::format(path, format!("line {line}: axis order `{}` is not an order of X, Y, Z", excerpt(order)))
                            })?;
                            let unit = if degrees { std::f64::consts::PI / 180.0 } else { 1.0 };
                            let by_axis = |a: Axis| angles[match a {
                                Axis::X => 0,
                                Axis::Y => 1,
                                Axis::Z => 2,
                            }] * unit;
                            let ordered: Vec<f64> = axes.iter().map(|&a| by_axis(a)).collect();
                            bone.axis = ordered_rotation(&axes, &ordered);
                        }
                        "dof" => {
                            bone.dofs = words[1..]
                                .iter()
                                .map(|w| parse_dof(w).ok_or_else(|| MocapError::format(path, format!("line {line}: unknown dof `{}`", excerpt(w)))))
                                .collect::<Result<_, _>>()?
                        }
                        _ => {}
                    }
                }
            },
            "hierarchy" if words[0] != "begin" && words[0] != "end" => {
                hierarchy.push((line, words[0].to_string(), words[1..].iter().map(|s| s.to_string()).collect()));
            }
            _ => {}
        }
    }
    if bones.is_empty() {
        return Err(MocapError::format(path, "no :bonedata bones"));
    }
    let index: HashMap<String, usize> = bones.iter().enumerate().map(|(i, b)| (b.name.clone(), i)).collect();
    for (line, parent, children) in &hierarchy {
        let parent_index = if parent == "root" {
            None
        } else {
            Some(*index.get(parent).ok_or_else(|| MocapError::format(path, format!("line {line}: unknown bone `{}` in :hierarchy", excerpt(parent))))?)
        };
        for child in children {
            let c = *index.get(child).ok_or_else(|| MocapError::format(path, format!("line {line}: unknown bone `{}` in :hierarchy", excerpt(child))))?;
            bones[c].parent = parent_index;
        }
    }
    let unit = if degrees { std::f64::consts::PI / 180.0 } else { 1.0 };
    let root_angles: Vec<f64> = root_axis_order
        .iter()
        .map(|&a| root_orientation[match a {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }] * unit)
        .collect();
    let root_axis = ordered_rotation(&root_axis_order, &root_angles);
    // Bones must come after their parents for a single forward pass: breadth first from the
    // bones on the root (linear in the bones, whatever the depth).
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); bones.len()];
    for (i, bone) in bones.iter().enumerate() {
        if let Some(p) = bone.parent {
            children[p].push(i);
        }
    }
    let mut order: Vec<usize> = (0..bones.len()).filter(|&i| bones[i].parent.is_none()).collect();
    let mut next = 0;
    while next < order.len() {
        let more = children[order[next]].clone();
        order.extend(more);
        next += 1;
    }
    if order.len() < bones.len() {
        return Err(MocapError::format(path, ":hierarchy has a cycle"));
    }
    let mut remap = vec![0; bones.len()];
    for (new, &old) in order.iter().enumerate() {
        remap[old] = new;
    }
    let mut slots: Vec<Option<Bone>> = bones.into_iter().map(Some).collect();
    let mut sorted: Vec<Bone> = order.iter().filter_map(|&old| slots[old].take()).collect();
    for bone in &mut sorted {
        bone.parent = bone.parent.map(|p| remap[p]);
    }
    Ok(Skeleton {
        bones: sorted,
        length_m: 0.0254 / length_scale,
        degrees,
        root_dofs,
        root_axis,
        root_position,
    })
}

impl Skeleton {
    /// Start and end points of every bone and the root position, in file units, for the given
    /// root translation and rotation and per-bone motion rotations L.
    fn points(&self, root_translation: Vector3<f64>, root_rotation: Matrix3<f64>, motion: &[Matrix3<f64>], out: &mut Vec<Vector3<f64>>) {
        out.clear();
        let root_world = self.root_axis * root_rotation * self.root_axis.transpose();
        let mut world: Vec<Matrix3<f64>> = Vec::with_capacity(self.bones.len());
        let mut ends: Vec<Vector3<f64>> = Vec::with_capacity(self.bones.len());
        for (i, bone) in self.bones.iter().enumerate() {
            let (parent_rotation, start) = match bone.parent {
                None => (root_world, root_translation),
                Some(p) => (world[p], ends[p]),
            };
            let rotation = parent_rotation * bone.axis * motion[i] * bone.axis.transpose();
            world.push(rotation);
            ends.push(start + rotation * bone.direction * bone.length);
            out.push(start);
        }
        out.extend(ends);
        out.push(root_translation);
    }

    fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.bones.iter().map(|b| b.name.clone()).collect();
        names.extend(self.bones.iter().map(|b| format!("{}_end", b.name)));
        names.push("root".to_string());
        names
    }
}

/// Reads an ASF skeleton and an AMC motion at `fps` (CMU: 120) frames per second. Lengths come
/// in the ASF's own unit unless `unit` overrides it; `up` is the files' up axis.
pub fn read_asf_amc(asf: &Path, amc: &Path, fps: f64, unit: Option<LengthUnit>, up: UpAxis) -> Result<SourceMotion, MocapError> {
    let asf_text = body::bounds::read_text(asf).map_err(|e| MocapError::io(asf, e))?;
    let skeleton = parse_asf(&asf_text, asf)?;
    let amc_text = body::bounds::read_text(amc).map_err(|e| MocapError::io(amc, e))?;
    let index: HashMap<&str, usize> = skeleton.bones.iter().enumerate().map(|(i, b)| (b.name.as_str(), i)).collect();
    let angle = if skeleton.degrees { std::f64::consts::PI / 180.0 } else { 1.0 };
    let identity = vec![Matrix3::identity(); skeleton.bones.len()];
    let mut rest = Vec::new();
    skeleton.points(skeleton.root_position, Matrix3::identity(), &identity, &mut rest);
    let rest_z_up: Vec<Vector3<f64>> = rest.iter().map(|p| up.to_z_up(*p)).collect();
    let metres = unit.map_or(skeleton.length_m, LengthUnit::metres);
    let mut frames = Vec::new();
    let mut motion = identity.clone();
    let mut root = (skeleton.root_position, Matrix3::identity());
    let mut in_frame = false;
    let mut points = Vec::new();
    // The bone lines of the first frame; every frame must list as many (a truncated file ends
    // in half a frame).
    let (mut listed, mut expected): (usize, Option<usize>) = (0, None);
    let mut flush = |root: &(Vector3<f64>, Matrix3<f64>), motion: &[Matrix3<f64>], frames: &mut Vec<Vec<Vector3<f64>>>, listed: usize, expected: &mut Option<usize>, line: usize| {
        if *expected.get_or_insert(listed) != listed {
            return Err(MocapError::format(amc, format!("line {line}: frame {} lists {listed} bones, the first frame {} (truncated?)", frames.len() + 1, expected.unwrap_or(0))));
        }
        if frames.len() >= bounds::MAX_FRAMES {
            return Err(MocapError::format(amc, format!("line {line}: more than {} frames", bounds::MAX_FRAMES)));
        }
        skeleton.points(root.0, root.1, motion, &mut points);
        frames.push(points.iter().map(|p| up.to_z_up(*p) * metres).collect());
        Ok(())
    };
    let mut last_line = 0;
    for (n, raw) in amc_text.lines().enumerate() {
        let line = n + 1;
        last_line = line;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') || content.starts_with(':') {
            continue;
        }
        let words: Vec<&str> = content.split_whitespace().collect();
        if words.len() == 1 && words[0].parse::<u64>().is_ok() {
            if in_frame {
                flush(&root, &motion, &mut frames, listed, &mut expected, line)?;
            }
            in_frame = true;
            listed = 0;
            continue;
        }
        if !in_frame {
            return Err(MocapError::format(amc, format!("line {line}: `{}` before the first frame number", excerpt(words[0]))));
        }
        let values: Vec<f64> = words[1..]
            .iter()
            .map(|w| w.parse::<f64>().ok().filter(|v| v.abs() <= bounds::MAX_COORDINATE))
            .collect::<Option<_>>()
            .ok_or_else(|| MocapError::format(amc, format!("line {line}: a value of `{}` is not a number", excerpt(words[0]))))?;
        let dofs = if words[0] == "root" {
            &skeleton.root_dofs
        } else {
            let bone = *index.get(words[0]).ok_or_else(|| MocapError::format(amc, format!("line {line}: unknown bone `{}`", excerpt(words[0]))))?;
            &skeleton.bones[bone].dofs
        };
        if values.len() != dofs.len() {
            return Err(MocapError::format(amc, format!("line {line}: `{}` has {} values, its dof list has {}", excerpt(words[0]), values.len(), dofs.len())));
        }
        let mut order = Vec::new();
        let mut angles = Vec::new();
        let mut translation = skeleton.root_position;
        for (dof, value) in dofs.iter().zip(&values) {
            match *dof {
                Dof::Translation(axis) => translation[axis] = *value,
                Dof::Rotation(axis) => {
                    order.push(axis);
                    angles.push(value * angle);
                }
            }
        }
        let rotation = ordered_rotation(&order, &angles);
        listed += 1;
        if words[0] == "root" {
            root = (translation, rotation);
        } else {
            motion[index[words[0]]] = rotation;
        }
    }
    if in_frame {
        flush(&root, &motion, &mut frames, listed, &mut expected, last_line)?;
    }
    if frames.is_empty() {
        return Err(MocapError::format(amc, "no frames"));
    }
    Ok(SourceMotion {
        names: skeleton.names(),
        rest: rest_z_up.iter().map(|p| p * metres).collect(),
        fps,
        frames,
        metres_per_unit: metres,
        warnings: Vec::new(),
    })
}
