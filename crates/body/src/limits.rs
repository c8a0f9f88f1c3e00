//! Joint limits: documented biomechanical defaults for every rotational DOF below the root, or
//! limits learned from training poses with a margin (§3.1 of the paper), and the check that says
//! which DOF a pose violates. The root is unbounded.
//!
//! Defaults, in radians, for the left side (the right side mirrors them: rotations about x and z
//! change sign in a mirror through the sagittal plane, rotations about y do not), with the sign
//! conventions of [`crate::skeleton`]: spine flexion (+y) 1.2 / extension 0.4, lateral bend
//! ±0.5; neck flexion 1.0 / extension 0.8, bend ±0.7, turn ±1.3; clavicle retraction and
//! protraction ±0.4, elevation 0.5 / depression 0.25; shoulder abduction 3.0 / adduction 0.4,
//! axial rotation ±1.6, flexion (−y) 3.1 / extension 1.0; elbow flexion (−y) 2.7, hyperextension
//! 0.05; hip flexion (−y) 2.1 / extension 0.5, abduction 0.9 / adduction 0.5, rotation ±0.8; knee
//! flexion (+y) 2.6, hyperextension 0.05. These follow the ranges of motion of healthy adults
//! (e.g. the AAOS tables), rounded outwards so that sport and dance poses stay inside.

use crate::skeleton::{DOF_COUNT, DOF_NAMES, ROOT_DOF_COUNT};
use crate::BodyError;
use std::collections::BTreeMap;

/// Lower and upper bounds of every DOF, radians (the root's are infinite).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower bound per DOF.
    pub lower: [f64; DOF_COUNT],
    /// Upper bound per DOF.
    pub upper: [f64; DOF_COUNT],
}

/// A DOF outside its range.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitViolation {
    /// Index of the DOF in `q`.
    pub dof: usize,
    /// Its name.
    pub name: &'static str,
    /// The value, rad.
    pub value: f64,
    /// The allowed range, rad.
    pub range: [f64; 2],
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} = {:.3} rad is outside [{:.3}, {:.3}]", self.name, self.value, self.range[0], self.range[1])
    }
}

/// Left-side defaults: (DOF name, lower, upper), rad.
const LEFT_AND_CENTRE_DEFAULTS: [(&str, f64, f64); 15] = [
    ("spine_y", -0.4, 1.2),
    ("spine_x", -0.5, 0.5),
    ("neck_y", -0.8, 1.0),
    ("neck_x", -0.7, 0.7),
    ("neck_z", -1.3, 1.3),
    ("lclav_z", -0.4, 0.4),
    ("lclav_x", -0.25, 0.5),
    ("lsho_x", -0.4, 3.0),
    ("lsho_z", -1.6, 1.6),
    ("lsho_y", -3.1, 1.0),
    ("lelb_y", -2.7, 0.05),
    ("lhip_y", -2.1, 0.5),
    ("lhip_x", -0.5, 0.9),
    ("lhip_z", -0.8, 0.8),
    ("lknee_y", -0.05, 2.6),
];

impl Default for JointLimits {
    fn default() -> Self {
        let mut limits = JointLimits::unbounded();
        for (name, lower, upper) in LEFT_AND_CENTRE_DEFAULTS {
            limits.set(name, lower, upper);
            if let (true, Some(dof)) = (name.starts_with('l'), crate::skeleton::dof_index(name)) {
                let (mirrored, sign) = crate::skeleton::mirrored_dof(dof);
                let (mirror_lower, mirror_upper) = if sign < 0.0 { (-upper, -lower) } else { (lower, upper) };
                limits.lower[mirrored] = mirror_lower;
                limits.upper[mirrored] = mirror_upper;
            }
        }
        limits
    }
}

impl JointLimits {
    /// No limits at all.
    pub fn unbounded() -> Self {
        JointLimits { lower: [f64::NEG_INFINITY; DOF_COUNT], upper: [f64::INFINITY; DOF_COUNT] }
    }

    fn set(&mut self, name: &str, lower: f64, upper: f64) {
        if let Some(dof) = crate::skeleton::dof_index(name) {
            self.lower[dof] = lower;
            self.upper[dof] = upper;
        }
    }

    /// Limits learned from training poses: each joint DOF's range over the poses widened by
    /// `margin_rad` on both sides. Fails on an empty set of poses.
    pub fn learned<'a>(poses: impl IntoIterator<Item = &'a [f64; DOF_COUNT]>, margin_rad: f64) -> Result<Self, BodyError> {
        let mut limits = JointLimits { lower: [f64::INFINITY; DOF_COUNT], upper: [f64::NEG_INFINITY; DOF_COUNT] };
        let mut count = 0usize;
        for q in poses {
            count += 1;
            for dof in ROOT_DOF_COUNT..DOF_COUNT {
                limits.lower[dof] = limits.lower[dof].min(q[dof]);
                limits.upper[dof] = limits.upper[dof].max(q[dof]);
            }
        }
        if count == 0 {
            return Err(BodyError::field("limits", "cannot learn joint limits from no poses"));
        }
        for dof in 0..DOF_COUNT {
            if dof < ROOT_DOF_COUNT {
                limits.lower[dof] = f64::NEG_INFINITY;
                limits.upper[dof] = f64::INFINITY;
            } else {
                limits.lower[dof] -= margin_rad;
                limits.upper[dof] += margin_rad;
            }
        }
        Ok(limits)
    }

    /// These limits narrowed to what training poses use (§3.1 and §4.1 of the paper): each joint
    /// DOF's range over `poses` and their mirror images (so both sides get the same range)
    /// widened by `margin_rad`, within these limits, and widened again to hold `keep` (a pose that
    /// must stay valid, such as the tracker's start). Fails on an empty set of poses.
    pub fn narrowed_to<'a>(&self, poses: impl IntoIterator<Item = &'a [f64; DOF_COUNT]>, margin_rad: f64, keep: &[f64; DOF_COUNT]) -> Result<Self, BodyError> {
        let poses: Vec<[f64; DOF_COUNT]> = poses.into_iter().flat_map(|q| [*q, crate::skeleton::mirrored_pose(q)]).collect();
        let learned = JointLimits::learned(&poses, margin_rad)?;
        let mut out = self.clone();
        for dof in ROOT_DOF_COUNT..DOF_COUNT {
            out.lower[dof] = learned.lower[dof].max(self.lower[dof]).min(keep[dof]);
            out.upper[dof] = learned.upper[dof].min(self.upper[dof]).max(keep[dof]);
        }
        Ok(out)
    }

    /// Every DOF of `q` outside its range by more than `tolerance_rad`.
    pub fn violations(&self, q: &[f64; DOF_COUNT], tolerance_rad: f64) -> Vec<LimitViolation> {
        (ROOT_DOF_COUNT..DOF_COUNT)
            .filter(|&dof| q[dof] < self.lower[dof] - tolerance_rad || q[dof] > self.upper[dof] + tolerance_rad)
            .map(|dof| LimitViolation { dof, name: DOF_NAMES[dof], value: q[dof], range: [self.lower[dof], self.upper[dof]] })
            .collect()
    }

    /// `q` with every joint DOF clamped into its range.
    pub fn clamp(&self, q: &mut [f64; DOF_COUNT]) {
        for dof in ROOT_DOF_COUNT..DOF_COUNT {
            q[dof] = q[dof].clamp(self.lower[dof], self.upper[dof]);
        }
    }

    /// The joint DOFs' ranges by name, as stored in figure files.
    pub fn to_map(&self) -> BTreeMap<String, [f64; 2]> {
        (ROOT_DOF_COUNT..DOF_COUNT).map(|dof| (DOF_NAMES[dof].to_string(), [self.lower[dof], self.upper[dof]])).collect()
    }

    /// Limits from a name → range map; every joint DOF must be present, with lower ≤ upper.
    pub fn from_map(map: &BTreeMap<String, [f64; 2]>) -> Result<Self, BodyError> {
        let mut limits = JointLimits::unbounded();
        for name in map.keys() {
            match crate::skeleton::dof_index(name) {
                Some(dof) if dof >= ROOT_DOF_COUNT => {}
                _ => return Err(BodyError::field(format!("limits.{name}"), "is not a joint DOF of the figure")),
            }
        }
        for dof in ROOT_DOF_COUNT..DOF_COUNT {
            let name = DOF_NAMES[dof];
            let [lower, upper] = *map.get(name).ok_or_else(|| BodyError::field(format!("limits.{name}"), "is missing"))?;
            if !(lower.is_finite() && upper.is_finite() && lower <= upper) {
                return Err(BodyError::field(format!("limits.{name}"), format!("[{lower}, {upper}] is not a range")));
            }
            limits.lower[dof] = lower;
            limits.upper[dof] = upper;
        }
        Ok(limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::dof_index;

    #[test]
    fn defaults_are_mirrored_and_contain_zero() {
        let limits = JointLimits::default();
        for dof in ROOT_DOF_COUNT..DOF_COUNT {
            assert!(limits.lower[dof] <= 0.0 && limits.upper[dof] >= 0.0, "{}", DOF_NAMES[dof]);
        }
        let l = dof_index("lsho_x").unwrap();
        let r = dof_index("rsho_x").unwrap();
        assert_eq!(limits.lower[r], -limits.upper[l]);
        let lk = dof_index("lknee_y").unwrap();
        let rk = dof_index("rknee_y").unwrap();
        assert_eq!(limits.lower[rk], limits.lower[lk]);
    }

    #[test]
    fn violation_names_the_dof() {
        let limits = JointLimits::default();
        let mut q = [0.0; DOF_COUNT];
        q[dof_index("rknee_y").unwrap()] = -0.5;
        let v = limits.violations(&q, 0.0);
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].name, "rknee_y");
        assert!(v[0].to_string().contains("rknee_y"));
        assert!(limits.violations(&[0.0; DOF_COUNT], 0.0).is_empty());
    }

    #[test]
    fn learned_limits_span_the_poses_with_margin() {
        let mut a = [0.0; DOF_COUNT];
        let mut b = [0.0; DOF_COUNT];
        a[10] = -0.2;
        b[10] = 0.3;
        let limits = JointLimits::learned([&a, &b], 0.1).unwrap();
        assert!((limits.lower[10] + 0.3).abs() < 1e-12 && (limits.upper[10] - 0.4).abs() < 1e-12);
        assert!(limits.lower[3].is_infinite());
        assert!(JointLimits::learned(std::iter::empty(), 0.1).is_err());
        let back = JointLimits::from_map(&limits.to_map()).unwrap();
        assert_eq!(back, limits);
    }

    #[test]
    fn narrowed_limits_cover_both_sides_stay_anatomical_and_hold_the_kept_pose() {
        let defaults = JointLimits::default();
        let (lhip, rhip, lknee, spine) = (dof_index("lhip_x").unwrap(), dof_index("rhip_x").unwrap(), dof_index("lknee_y").unwrap(), dof_index("spine_y").unwrap());
        let mut a = [0.0; DOF_COUNT];
        let mut b = [0.0; DOF_COUNT];
        a[lhip] = 0.1;
        b[lhip] = 0.3;
        a[lknee] = 0.2;
        b[lknee] = 2.55;
        let keep = {
            let mut q = [0.0; DOF_COUNT];
            q[spine] = 0.9;
            q
        };
        let limits = defaults.narrowed_to([&a, &b], 0.1, &keep).unwrap();
        // The left hip's range over the poses and the right's mirror images, widened by 0.1.
        assert!((limits.lower[lhip] - (-0.1)).abs() < 1e-12 && (limits.upper[lhip] - 0.4).abs() < 1e-12, "{} {}", limits.lower[lhip], limits.upper[lhip]);
        assert!((limits.lower[rhip] - (-0.4)).abs() < 1e-12 && (limits.upper[rhip] - 0.1).abs() < 1e-12, "{} {}", limits.lower[rhip], limits.upper[rhip]);
        // Never beyond the anatomical limit (2.55 + 0.1 > 2.6).
        assert_eq!(limits.upper[lknee], defaults.upper[lknee]);
        // Widened to hold the kept pose, which no training pose reaches.
        assert_eq!(limits.upper[spine], 0.9);
        assert!(limits.violations(&keep, 0.0).is_empty() && limits.violations(&a, 0.0).is_empty());
        assert!(limits.lower[3].is_infinite());
    }
}
