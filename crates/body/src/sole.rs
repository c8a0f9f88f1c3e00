//! The sole of each foot: the surface of the foot that meets the floor.
//!
//! The figure has no ankle (the paper's 13 segments), so each foot is rigid with its shank and
//! turns with it through stance. A person's foot and ankle together roll over a curved surface
//! fixed to the shank, their roll-over shape (the centre of pressure in shank coordinates traces
//! a rocker; Hansen and Meier, Clinical Biomechanics 2010: a radius of about 22 % of stature, in
//! children as in adults). A flat box under a rigid foot meets the floor on its edges instead.
//! [`Sole`] is that surface as heights above the foot box's flat bottom along the foot (flat by
//! default: the box); [`Sole::learned`] finds it from motions as the envelope of the floor in
//! shank coordinates, the surface that touches the floor wherever those motions' feet are lowest.
//! What it changes in tracking and re-simulation is measured in the README (The figure).

use crate::dimensions::Dimensions;
use crate::BodyError;
use crate::figure::Figure;
use crate::kinematics::Q;
use crate::skeleton::Segment;
use nalgebra::Vector3;

/// Number of points along the foot, from the back of the heel to the tip of the toes, at which
/// the sole's height is given.
pub const SOLE_SAMPLES: usize = 9;

/// Shanks leaning further than this from the vertical (rad, 40°) are not standing on their foot
/// and do not shape the sole: in a fall or a kneel the floor's line in shank coordinates says
/// nothing about a foot's underside.
const UPRIGHT_RAD: f64 = 0.7;

/// The sole's height is the k-th highest floor line of the motions at each point, k this share
/// of the shank samples (at least 3), so that a frame or two of a capture's foot through the
/// floor does not shape it.
const ENVELOPE_QUANTILE: f64 = 0.005;

/// The sole rises at most to this far below the ankle (m) and drops at most this many foot
/// lengths below the box's bottom; beyond either the motions' floor is not where their feet
/// are.
const TOP_CLEARANCE_M: f64 = 0.005;
const MAX_DROP_FOOT_LENGTHS: f64 = 0.3;

/// The sole of both feet, in each shank's frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sole {
    /// Height of the sole above the foot box's flat bottom (`ankle_height_m` below the ankle),
    /// in foot lengths, at [`SOLE_SAMPLES`] points evenly spaced from the back of the heel to the
    /// tip of the toes; negative below it.
    pub rise: [f64; SOLE_SAMPLES],
}

impl Default for Sole {
    /// The flat bottom of the foot box.
    fn default() -> Self {
        Sole { rise: [0.0; SOLE_SAMPLES] }
    }
}

/// Position along the foot of each sample point in the shank frame, m.
fn sample_x(d: &Dimensions) -> [f64; SOLE_SAMPLES] {
    std::array::from_fn(|i| -d.heel_length_m + d.foot_length_m * i as f64 / (SOLE_SAMPLES - 1) as f64)
}

/// Height of the foot box's flat bottom in the shank frame, m.
fn bottom_z(d: &Dimensions) -> f64 {
    -d.shank_length_m - d.ankle_height_m
}

/// The heights a sole may have, in foot lengths: at most [`MAX_DROP_FOOT_LENGTHS`] below the foot
/// box's bottom and [`TOP_CLEARANCE_M`] below the ankle.
fn rise_range(d: &Dimensions) -> std::ops::RangeInclusive<f64> {
    -MAX_DROP_FOOT_LENGTHS..=(d.ankle_height_m - TOP_CLEARANCE_M) / d.foot_length_m
}

impl Sole {
    /// Checks that every height is finite and within the bounds [`Sole::learned`] keeps to: at
    /// most 0.3 foot lengths below the foot box's bottom and 5 mm below the ankle (a NaN is in no
    /// range).
    pub fn validate(&self, d: &Dimensions) -> Result<(), BodyError> {
        let range = rise_range(d);
        match self.rise.iter().position(|r| !range.contains(r)) {
            Some(i) => Err(BodyError::field(
                format!("sole.rise[{i}]"),
                format!("is {}; a sole height is between {MAX_DROP_FOOT_LENGTHS} foot lengths below the foot box's bottom and {:.3} above it", self.rise[i], range.end()),
            )),
            None => Ok(()),
        }
    }

    /// Whether this is the flat bottom of the foot box.
    pub fn is_flat(&self) -> bool {
        self.rise.iter().all(|&r| r == 0.0)
    }

    /// The sole that the feet of `figure` rest on in `poses`: at each point along the foot, the
    /// height in shank coordinates that the floor (z = 0) reaches in the poses where it comes
    /// highest there (a high quantile of them, both feet pooled, shanks within 40° of the
    /// vertical). None without an upright shank among the poses.
    pub fn learned<'a>(figure: &Figure, poses: impl IntoIterator<Item = &'a Q>) -> Option<Sole> {
        let d = figure.dimensions();
        let xs = sample_x(d);
        let bottom = bottom_z(d);
        let mut heights: Vec<Vec<f64>> = vec![Vec::new(); SOLE_SAMPLES];
        for q in poses {
            let frames = figure.forward(q);
            for shank in [Segment::LShank, Segment::RShank] {
                let world = frames.world_from_segment(shank);
                let up = world.rotation.inverse() * Vector3::z();
                if up.x.hypot(up.y).atan2(up.z) > UPRIGHT_RAD {
                    continue;
                }
                // The floor in shank coordinates on the foot's centre line: up·p + height = 0.
                let height = world.translation.vector.z;
                for (samples, x) in heights.iter_mut().zip(xs) {
                    samples.push((-height - up.x * x) / up.z - bottom);
                }
            }
        }
        let n = heights[0].len();
        if n == 0 {
            return None;
        }
        let k = ((n as f64 * ENVELOPE_QUANTILE).ceil() as usize).max(3).min(n);
        let range = rise_range(d);
        let rise = std::array::from_fn(|i| {
            let (_, kth_highest, _) = heights[i].select_nth_unstable_by(k - 1, |a, b| b.total_cmp(a));
            (*kth_highest / d.foot_length_m).clamp(*range.start(), *range.end())
        });
        Some(Sole { rise })
    }

    /// The point of the sole on the foot's centre line at sample `i` (0: the back of the heel,
    /// `SOLE_SAMPLES - 1`: the tip of the toes), in the shank frame, m.
    pub fn point(&self, d: &Dimensions, i: usize) -> Vector3<f64> {
        Vector3::new(sample_x(d)[i], 0.0, bottom_z(d) + self.rise[i] * d.foot_length_m)
    }

    /// The corners of one foot's collision solid in its shank's frame: the sole's points on both
    /// edges of the foot, and the top of the foot box (the ankle's height) at the heel and the
    /// toes; the solid is their convex hull, m.
    pub fn hull_points(&self, d: &Dimensions) -> Vec<Vector3<f64>> {
        let half_width = 0.5 * d.foot_width_m;
        let (xs, top) = (sample_x(d), -d.shank_length_m);
        let mut points = Vec::with_capacity(2 * SOLE_SAMPLES + 4);
        for side in [-half_width, half_width] {
            points.extend((0..SOLE_SAMPLES).map(|i| self.point(d, i) + Vector3::new(0.0, side, 0.0)));
            points.extend([xs[0], xs[SOLE_SAMPLES - 1]].map(|x| Vector3::new(x, side, top)));
        }
        points
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::dof_index;

    fn standing(figure: &Figure, pitch_rad: f64, lift_m: f64) -> Q {
        let mut q = figure.neutral_pose();
        // Leaning the whole body forward about the root leans both shanks by the same angle.
        q[dof_index("root_ry").unwrap()] = pitch_rad;
        q[2] += lift_m;
        q
    }

    #[test]
    fn the_learned_sole_is_the_floor_where_it_comes_highest() {
        let figure = Figure::default();
        let d = figure.dimensions().clone();
        // Upright on the floor, the flat bottom: a flat sole at zero.
        let flat = Sole::learned(&figure, &[standing(&figure, 0.0, 0.0); 4]).unwrap();
        assert!(flat.rise.iter().all(|r| r.abs() < 1e-9), "{:?}", flat.rise);
        // Standing 2 cm lower (through the floor) raises the sole by 2 cm everywhere.
        let sunk = Sole::learned(&figure, &[standing(&figure, 0.0, -0.02); 4]).unwrap();
        assert!(sunk.rise.iter().all(|r| (r * d.foot_length_m - 0.02).abs() < 1e-9), "{:?}", sunk.rise);
        // Leaning forward and backward with the feet on the floor: the envelope of the two
        // tilted floors is highest at the heel and the toes and rises on both sides of the
        // ankle, a rocker.
        let mut poses = Vec::new();
        for pitch in [-0.2_f64, 0.2] {
            let mut q = standing(&figure, pitch, 0.0);
            let frames = figure.forward(&q);
            let lowest = Sole::default()
                .hull_points(&d)
                .iter()
                .map(|p| frames.point(Segment::LShank, p).z)
                .fold(f64::INFINITY, f64::min);
            q[2] -= lowest;
            poses.extend([q; 3]);
        }
        let rocker = Sole::learned(&figure, &poses).unwrap();
        let ankle = (d.heel_length_m / d.foot_length_m * (SOLE_SAMPLES - 1) as f64).round() as usize;
        assert!(rocker.rise[0] > rocker.rise[ankle] && rocker.rise[SOLE_SAMPLES - 1] > rocker.rise[ankle], "{:?}", rocker.rise);
        // A shank lying flat says nothing about the sole.
        assert!(Sole::learned(&figure, &[standing(&figure, 1.2, 0.3)]).is_none());
    }

    #[test]
    fn a_sole_out_of_bounds_is_named() {
        let d = Dimensions::default();
        assert!(Sole::default().validate(&d).is_ok());
        let mut sole = Sole::default();
        sole.rise[3] = f64::NAN;
        assert!(sole.validate(&d).unwrap_err().to_string().contains("sole.rise[3]"));
        sole.rise[3] = -0.5;
        assert!(sole.validate(&d).is_err());
    }

    #[test]
    fn the_flat_sole_is_the_foot_box() {
        let d = Dimensions::default();
        let points = Sole::default().hull_points(&d);
        let (lo, hi) = points.iter().fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        assert!((hi.x - lo.x - d.foot_length_m).abs() < 1e-12 && (hi.y - lo.y - d.foot_width_m).abs() < 1e-12);
        assert!((hi.z - lo.z - d.ankle_height_m).abs() < 1e-12 && (hi.z + d.shank_length_m).abs() < 1e-12);
    }
}
