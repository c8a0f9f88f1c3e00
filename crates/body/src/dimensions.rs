//! A person's dimensions: total mass, segment lengths between joint centres, and limb widths.
//!
//! The default adult is de Leva's (1996, Table 1) young adult male: 1.741 m stature, 73 kg,
//! with segment lengths between joint centres from that table (upper arm 281.7 mm, forearm
//! 268.9 mm, hand 86.2 mm, thigh 422.2 mm, shank 434.0 mm, foot 258.1 mm, head and neck 242.9 mm,
//! trunk from the hip centres to the base of the neck 603.3 mm, of which the lower trunk, hip
//! centres to omphalion, is 145.7 mm), scaled so that the standing
//! figure is 1.75 m tall, and given 75 kg. Widths (shoulder, hip and limb breadths) are typical
//! adult values; they matter for collisions and silhouettes, not for the mass distribution,
//! which comes from [`crate::mass`].

use crate::BodyError;

/// Limb and trunk breadths, in metres (radii and half extents of the shapes).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Widths {
    /// Half of the pelvis breadth (left-right), m.
    pub pelvis_half_width_m: f64,
    /// Half of the pelvis depth (front-back), m.
    pub pelvis_half_depth_m: f64,
    /// Half of the waist breadth, at the lumbar joint, m.
    pub waist_half_width_m: f64,
    /// Half of the waist depth, m.
    pub waist_half_depth_m: f64,
    /// Half of the chest breadth, under the shoulders, m.
    pub chest_half_width_m: f64,
    /// Half of the chest depth, m.
    pub chest_half_depth_m: f64,
    /// Radius of the neck, m.
    pub neck_radius_m: f64,
    /// Half of the head breadth, m.
    pub head_half_width_m: f64,
    /// Half of the head depth, m.
    pub head_half_depth_m: f64,
    /// Half of the head height (chin to vertex), m.
    pub head_half_height_m: f64,
    /// Radius of the upper arm at the shoulder, m.
    pub upper_arm_radius_m: f64,
    /// Radius of the arm at the elbow, m.
    pub elbow_radius_m: f64,
    /// Radius of the forearm at the wrist, m.
    pub wrist_radius_m: f64,
    /// Half of the hand breadth, m.
    pub hand_half_width_m: f64,
    /// Radius of the thigh at the hip, m.
    pub thigh_radius_m: f64,
    /// Radius of the leg at the knee, m.
    pub knee_radius_m: f64,
    /// Radius of the shank at the ankle, m.
    pub ankle_radius_m: f64,
}

/// A person's dimensions. Lengths are between joint centres, in metres.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dimensions {
    /// Total body mass, kg.
    pub mass_kg: f64,
    /// Lateral distance of each hip centre from the pelvis origin, m.
    pub hip_half_width_m: f64,
    /// Height of the lumbar (spine) joint above the hip centres, m.
    pub pelvis_length_m: f64,
    /// Height of the base of the neck above the lumbar joint, m.
    pub torso_length_m: f64,
    /// Height of the shoulder centres below the base of the neck, m.
    pub shoulder_drop_m: f64,
    /// Lateral distance of each sternoclavicular joint from the spine, m.
    pub sternoclavicular_half_width_m: f64,
    /// Sternoclavicular joint to shoulder centre, m.
    pub clavicle_length_m: f64,
    /// Base of the neck to the top of the head, m.
    pub head_length_m: f64,
    /// Shoulder centre to elbow centre, m.
    pub upper_arm_length_m: f64,
    /// Elbow centre to wrist centre, m.
    pub forearm_length_m: f64,
    /// Wrist centre to the tip of the hand, m.
    pub hand_length_m: f64,
    /// Hip centre to knee centre, m.
    pub thigh_length_m: f64,
    /// Knee centre to ankle centre, m.
    pub shank_length_m: f64,
    /// Ankle centre above the sole, m.
    pub ankle_height_m: f64,
    /// Back of the heel behind the ankle centre, m.
    pub heel_length_m: f64,
    /// Back of the heel to the tip of the toes, m.
    pub foot_length_m: f64,
    /// Foot breadth, m.
    pub foot_width_m: f64,
    /// Limb and trunk breadths.
    pub widths: Widths,
}

/// Standing height of the default adult, m.
pub const DEFAULT_HEIGHT_M: f64 = 1.75;
/// Mass of the default adult, kg.
pub const DEFAULT_MASS_KG: f64 = 75.0;

impl Default for Dimensions {
    fn default() -> Self {
        // de Leva (1996) male lengths, m; standing, they sum to 1.7721 m with a 0.07 m ankle.
        let leva = Dimensions {
            mass_kg: DEFAULT_MASS_KG,
            hip_half_width_m: 0.088,
            pelvis_length_m: 0.1457,
            torso_length_m: 0.6033 - 0.1457,
            shoulder_drop_m: 0.055,
            sternoclavicular_half_width_m: 0.020,
            clavicle_length_m: 0.160,
            head_length_m: 0.2429,
            upper_arm_length_m: 0.2817,
            forearm_length_m: 0.2689,
            hand_length_m: 0.0862,
            thigh_length_m: 0.4222,
            shank_length_m: 0.4340,
            ankle_height_m: 0.070,
            heel_length_m: 0.055,
            foot_length_m: 0.2581,
            foot_width_m: 0.095,
            widths: Widths {
                pelvis_half_width_m: 0.160,
                pelvis_half_depth_m: 0.105,
                waist_half_width_m: 0.140,
                waist_half_depth_m: 0.095,
                chest_half_width_m: 0.165,
                chest_half_depth_m: 0.110,
                neck_radius_m: 0.055,
                head_half_width_m: 0.078,
                head_half_depth_m: 0.098,
                head_half_height_m: 0.115,
                upper_arm_radius_m: 0.048,
                elbow_radius_m: 0.038,
                wrist_radius_m: 0.028,
                hand_half_width_m: 0.045,
                thigh_radius_m: 0.080,
                knee_radius_m: 0.052,
                ankle_radius_m: 0.036,
            },
        };
        let standing = leva.height_m();
        leva.scaled(DEFAULT_HEIGHT_M / standing, 1.0, DEFAULT_MASS_KG)
    }
}

impl Dimensions {
    /// The default adult scaled to a standing height and a mass. Lengths scale with height;
    /// breadths with `sqrt(mass / height)` relative to the default (a body's volume grows with
    /// breadth² × height), so a heavier person of the same height is wider.
    pub fn for_person(height_m: f64, mass_kg: f64) -> Result<Self, BodyError> {
        if !(height_m.is_finite() && (0.5..=2.6).contains(&height_m)) {
            return Err(BodyError::field("height_m", format!("{height_m} is not a human height (0.5-2.6 m)")));
        }
        if !(mass_kg.is_finite() && (10.0..=300.0).contains(&mass_kg)) {
            return Err(BodyError::field("mass_kg", format!("{mass_kg} is not a human mass (10-300 kg)")));
        }
        let default = Dimensions::default();
        let length_scale = height_m / default.height_m();
        let width_scale = ((mass_kg / default.mass_kg) / length_scale).sqrt();
        Ok(default.scaled(length_scale, width_scale / length_scale, mass_kg))
    }

    /// These dimensions with every length multiplied by `length_scale`, every breadth by
    /// `length_scale · width_factor`, and the given mass.
    pub fn scaled(&self, length_scale: f64, width_factor: f64, mass_kg: f64) -> Self {
        let l = length_scale;
        let w = length_scale * width_factor;
        let s = &self.widths;
        Dimensions {
            mass_kg,
            hip_half_width_m: self.hip_half_width_m * w,
            pelvis_length_m: self.pelvis_length_m * l,
            torso_length_m: self.torso_length_m * l,
            shoulder_drop_m: self.shoulder_drop_m * l,
            sternoclavicular_half_width_m: self.sternoclavicular_half_width_m * w,
            clavicle_length_m: self.clavicle_length_m * w,
            head_length_m: self.head_length_m * l,
            upper_arm_length_m: self.upper_arm_length_m * l,
            forearm_length_m: self.forearm_length_m * l,
            hand_length_m: self.hand_length_m * l,
            thigh_length_m: self.thigh_length_m * l,
            shank_length_m: self.shank_length_m * l,
            ankle_height_m: self.ankle_height_m * l,
            heel_length_m: self.heel_length_m * l,
            foot_length_m: self.foot_length_m * l,
            foot_width_m: self.foot_width_m * w,
            widths: Widths {
                pelvis_half_width_m: s.pelvis_half_width_m * w,
                pelvis_half_depth_m: s.pelvis_half_depth_m * w,
                waist_half_width_m: s.waist_half_width_m * w,
                waist_half_depth_m: s.waist_half_depth_m * w,
                chest_half_width_m: s.chest_half_width_m * w,
                chest_half_depth_m: s.chest_half_depth_m * w,
                neck_radius_m: s.neck_radius_m * w,
                head_half_width_m: s.head_half_width_m * l,
                head_half_depth_m: s.head_half_depth_m * l,
                head_half_height_m: s.head_half_height_m * l,
                upper_arm_radius_m: s.upper_arm_radius_m * w,
                elbow_radius_m: s.elbow_radius_m * w,
                wrist_radius_m: s.wrist_radius_m * w,
                hand_half_width_m: s.hand_half_width_m * w,
                thigh_radius_m: s.thigh_radius_m * w,
                knee_radius_m: s.knee_radius_m * w,
                ankle_radius_m: s.ankle_radius_m * w,
            },
        }
    }

    /// Standing height in the zero pose: sole to the top of the head, m.
    pub fn height_m(&self) -> f64 {
        self.standing_root_height_m() + self.pelvis_length_m + self.torso_length_m + self.head_length_m
    }

    /// Height of the pelvis origin (hip centres) above the soles in the zero pose, m.
    pub fn standing_root_height_m(&self) -> f64 {
        self.ankle_height_m + self.shank_length_m + self.thigh_length_m
    }

    /// Every field with its name, for validation and reports.
    pub fn named_fields(&self) -> Vec<(&'static str, f64)> {
        let s = &self.widths;
        vec![
            ("mass_kg", self.mass_kg),
            ("hip_half_width_m", self.hip_half_width_m),
            ("pelvis_length_m", self.pelvis_length_m),
            ("torso_length_m", self.torso_length_m),
            ("shoulder_drop_m", self.shoulder_drop_m),
            ("sternoclavicular_half_width_m", self.sternoclavicular_half_width_m),
            ("clavicle_length_m", self.clavicle_length_m),
            ("head_length_m", self.head_length_m),
            ("upper_arm_length_m", self.upper_arm_length_m),
            ("forearm_length_m", self.forearm_length_m),
            ("hand_length_m", self.hand_length_m),
            ("thigh_length_m", self.thigh_length_m),
            ("shank_length_m", self.shank_length_m),
            ("ankle_height_m", self.ankle_height_m),
            ("heel_length_m", self.heel_length_m),
            ("foot_length_m", self.foot_length_m),
            ("foot_width_m", self.foot_width_m),
            ("widths.pelvis_half_width_m", s.pelvis_half_width_m),
            ("widths.pelvis_half_depth_m", s.pelvis_half_depth_m),
            ("widths.waist_half_width_m", s.waist_half_width_m),
            ("widths.waist_half_depth_m", s.waist_half_depth_m),
            ("widths.chest_half_width_m", s.chest_half_width_m),
            ("widths.chest_half_depth_m", s.chest_half_depth_m),
            ("widths.neck_radius_m", s.neck_radius_m),
            ("widths.head_half_width_m", s.head_half_width_m),
            ("widths.head_half_depth_m", s.head_half_depth_m),
            ("widths.head_half_height_m", s.head_half_height_m),
            ("widths.upper_arm_radius_m", s.upper_arm_radius_m),
            ("widths.elbow_radius_m", s.elbow_radius_m),
            ("widths.wrist_radius_m", s.wrist_radius_m),
            ("widths.hand_half_width_m", s.hand_half_width_m),
            ("widths.thigh_radius_m", s.thigh_radius_m),
            ("widths.knee_radius_m", s.knee_radius_m),
            ("widths.ankle_radius_m", s.ankle_radius_m),
        ]
    }

    /// Checks that every value is finite and positive, and the foot fits behind and ahead of
    /// the ankle; the error names the field.
    pub fn validate(&self) -> Result<(), BodyError> {
        for (name, value) in self.named_fields() {
            if !(value.is_finite() && value > 0.0) {
                return Err(BodyError::field(name, format!("{value} must be a positive number")));
            }
        }
        if self.heel_length_m >= self.foot_length_m {
            return Err(BodyError::field("heel_length_m", "must be shorter than foot_length_m"));
        }
        if self.widths.head_half_height_m * 2.0 > self.head_length_m {
            return Err(BodyError::field("widths.head_half_height_m", "the head does not fit in head_length_m"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_adult_is_the_documented_height_and_mass() {
        let d = Dimensions::default();
        assert!((d.height_m() - DEFAULT_HEIGHT_M).abs() < 1e-12);
        assert_eq!(d.mass_kg, DEFAULT_MASS_KG);
        d.validate().unwrap();
    }

    #[test]
    fn person_scaling_hits_height_and_widens_with_mass() {
        let light = Dimensions::for_person(1.60, 50.0).unwrap();
        let heavy = Dimensions::for_person(1.60, 90.0).unwrap();
        assert!((light.height_m() - 1.60).abs() < 1e-12);
        assert!((heavy.height_m() - 1.60).abs() < 1e-12);
        assert!(heavy.widths.thigh_radius_m > light.widths.thigh_radius_m * 1.3);
        assert!(Dimensions::for_person(7.0, 70.0).is_err());
        assert!(Dimensions::for_person(1.7, f64::NAN).is_err());
    }
}
