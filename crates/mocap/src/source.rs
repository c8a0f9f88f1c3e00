//! A source skeleton and its motion as read from a file, before fitting: named points (joint
//! centres and end points) with their rest positions, and their world positions in every frame,
//! in metres with z up. Also the unit and up-axis conventions of the readers.

use crate::MocapError;
use nalgebra::Vector3;

/// Which source axis points up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpAxis {
    /// y up (BVH and ASF/AMC by default).
    Y,
    /// z up (joint-track CSV by default, and the figure's world).
    Z,
}

impl UpAxis {
    /// A source point in the figure's z-up world: y-up data is turned +90° about x, so
    /// `(x, y, z)` becomes `(x, −z, y)` (a right-handed frame stays right-handed).
    #[inline]
    pub fn to_z_up(self, p: Vector3<f64>) -> Vector3<f64> {
        match self {
            UpAxis::Y => Vector3::new(p.x, -p.z, p.y),
            UpAxis::Z => p,
        }
    }

    /// A point of the figure's z-up world in this convention: the inverse of
    /// [`UpAxis::to_z_up`], so for y up `(x, y, z)` becomes `(x, z, −y)`.
    #[inline]
    pub fn from_z_up(self, p: Vector3<f64>) -> Vector3<f64> {
        match self {
            UpAxis::Y => Vector3::new(p.x, p.z, -p.y),
            UpAxis::Z => p,
        }
    }
}

/// Length unit of a source file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LengthUnit {
    /// Metres.
    Metres,
    /// Centimetres.
    Centimetres,
    /// Millimetres.
    Millimetres,
    /// Inches.
    Inches,
    /// CMU's units: 1/0.45 inch (5.644 cm), as in CMU's ASF files (`length 0.45`) and their BVH
    /// conversions.
    Cmu,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Metres => 1.0,
            LengthUnit::Centimetres => 0.01,
            LengthUnit::Millimetres => 0.001,
            LengthUnit::Inches => 0.0254,
            LengthUnit::Cmu => 0.0254 / 0.45,
        }
    }

    /// The unit by name (`m`, `cm`, `mm`, `in`, `cmu`).
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "m" | "metres" | "meters" => Some(LengthUnit::Metres),
            "cm" => Some(LengthUnit::Centimetres),
            "mm" => Some(LengthUnit::Millimetres),
            "in" | "inches" => Some(LengthUnit::Inches),
            "cmu" => Some(LengthUnit::Cmu),
            _ => None,
        }
    }

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::Metres => "m",
            LengthUnit::Centimetres => "cm",
            LengthUnit::Millimetres => "mm",
            LengthUnit::Inches => "in",
            LengthUnit::Cmu => "cmu",
        }
    }

    /// The unit that makes a skeleton of `height` file units a standing adult (1.0-2.3 m), tried
    /// in the order metres, CMU units, inches, centimetres, millimetres.
    pub fn detect(height: f64) -> Option<Self> {
        [LengthUnit::Metres, LengthUnit::Cmu, LengthUnit::Inches, LengthUnit::Centimetres, LengthUnit::Millimetres]
            .into_iter()
            .find(|unit| (1.0..=2.3).contains(&(height * unit.metres())))
    }
}

/// A source skeleton's named points and their motion, metres, z up.
#[derive(Clone, Debug)]
pub struct SourceMotion {
    /// Point names: joints by their file names, end points as `<joint>_end`.
    pub names: Vec<String>,
    /// Rest (all rotations zero) position of every point, m.
    pub rest: Vec<Vector3<f64>>,
    /// Frames per second.
    pub fps: f64,
    /// World position of every point in every frame, m.
    pub frames: Vec<Vec<Vector3<f64>>>,
    /// Metres per length unit of the file.
    pub metres_per_unit: f64,
    /// Notes for the user (a unit detected, an extra frame row ignored).
    pub warnings: Vec<String>,
}

impl SourceMotion {
    /// Index of a point by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Standing height of the rest pose: the highest point above the lowest, m.
    pub fn rest_height_m(&self) -> f64 {
        let (low, high) = self.rest.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.z), h.max(p.z)));
        high - low
    }

    /// Adds a `head_end` point (the top of the head) to a skeleton whose head has no end site of
    /// its own but eyes (Daz/Poser's, as in cgspeed's Daz-friendly CMU release: `head` with
    /// children `leftEye` and `rightEye`), when it has no `head_end` yet (the importer asks only
    /// when no built-in head-top name is there); returns whether it did.
    /// The top is rigid with the head, placed by the head joint and the two eyes in every frame:
    /// straight above the head joint in the rest pose, at twice the eyes' height above it (the
    /// eyes halfway up the skull from the joint that carries it, the artists' canon). On CMU
    /// 08_11 that makes the head 0.23 m from the base of the neck (de Leva's adult male: 0.24).
    pub fn add_head_top_from_eyes(&mut self) -> bool {
        let (Some(head), Some(left), Some(right)) = (self.index("head"), self.index("leftEye"), self.index("rightEye")) else { return false };
        if self.index("head_end").is_some() {
            return false;
        }
        // The head's frame from its three points: across the eyes, towards them, and normal to both.
        let basis = |p: &[Vector3<f64>]| -> Option<[Vector3<f64>; 3]> {
            let across = (p[left] - p[right]).try_normalize(1e-9)?;
            let towards = p[left] + p[right] - 2.0 * p[head];
            let towards = (towards - across * across.dot(&towards)).try_normalize(1e-9)?;
            Some([across, towards, across.cross(&towards)])
        };
        let Some(rest_basis) = basis(&self.rest) else { return false };
        let eye_height = 0.5 * (self.rest[left].z + self.rest[right].z) - self.rest[head].z;
        if eye_height <= 0.0 {
            return false;
        }
        let top = Vector3::z() * (2.0 * eye_height);
        let local = rest_basis.map(|axis| axis.dot(&top));
        let placed = |p: &[Vector3<f64>]| basis(p).map(|b| p[head] + b[0] * local[0] + b[1] * local[1] + b[2] * local[2]).unwrap_or(p[head] + top);
        let rest_top = placed(&self.rest);
        self.rest.push(rest_top);
        for frame in &mut self.frames {
            let frame_top = placed(frame);
            frame.push(frame_top);
        }
        self.names.push("head_end".into());
        true
    }
}

/// Picks the length unit: the one asked for, or one detected from the rest height in file
/// units (with a warning saying so).
pub fn choose_unit(asked: Option<LengthUnit>, rest_height_file_units: f64, source: &std::path::Path, warnings: &mut Vec<String>) -> Result<LengthUnit, MocapError> {
    if let Some(unit) = asked {
        return Ok(unit);
    }
    let unit = LengthUnit::detect(rest_height_file_units).ok_or_else(|| MocapError::UnknownUnit { path: source.to_path_buf(), height_file_units: rest_height_file_units })?;
    warnings.push(format!(
        "length unit detected as `{}` (skeleton {:.2} m tall); give the unit to override",
        unit.name(),
        rest_height_file_units * unit.metres()
    ));
    Ok(unit)
}

/// A frame rate from a rounded frame time (`.0083333` s is 120 fps, a C3D's 30 Hz in 32-bit
/// floats is 30): the nearest whole rate when within 0.01 of it.
pub(crate) fn nice_rate(fps: f64) -> f64 {
    if (fps - fps.round()).abs() < 0.01 {
        fps.round()
    } else {
        fps
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    #[test]
    fn a_head_with_eyes_gets_its_top_and_carries_it_as_it_turns() {
        let names = ["neck", "head", "leftEye", "rightEye"].map(String::from).to_vec();
        // The head joint 0.07 m above the neck; the eyes 0.08 m above it and 0.08 m in front (+y).
        let rest = vec![Vector3::zeros(), Vector3::new(0.0, 0.0, 0.07), Vector3::new(0.04, 0.08, 0.15), Vector3::new(-0.04, 0.08, 0.15)];
        // A frame with the head pitched 90° forward about its joint (x), all moved by 1 m in x.
        let pitch = Rotation3::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
        let moved: Vec<Vector3<f64>> = rest.iter().map(|p| Vector3::new(1.0, 0.0, 0.0) + if p.z > 0.0 { rest[1] + pitch * (p - rest[1]) } else { *p }).collect();
        let mut source = SourceMotion { names, rest, fps: 60.0, frames: vec![moved], metres_per_unit: 1.0, warnings: Vec::new() };
        assert!(source.add_head_top_from_eyes());
        let top = source.index("head_end").expect("a head top");
        assert!((source.rest[top] - Vector3::new(0.0, 0.0, 0.07 + 0.16)).norm() < 1e-12, "rest {:?}", source.rest[top]);
        // Pitched forward, the top points along +y from the head joint.
        assert!((source.frames[0][top] - Vector3::new(1.0, 0.16, 0.07)).norm() < 1e-12, "moved {:?}", source.frames[0][top]);
        // Once is enough; and a skeleton without eyes gets none.
        assert!(!source.add_head_top_from_eyes());
        let mut no_eyes = SourceMotion { names: vec!["head".into()], rest: vec![Vector3::zeros()], fps: 60.0, frames: vec![], metres_per_unit: 1.0, warnings: Vec::new() };
        assert!(!no_eyes.add_head_top_from_eyes());
    }
}
