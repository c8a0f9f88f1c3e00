//! Segment masses, centres of mass and inertia tensors, from de Leva (1996), "Adjustments to
//! Zatsiorsky-Seluyanov's segment inertia parameters", J. Biomech. 29(9), Table 4, male values:
//! mass as a fraction of the total, centre of mass as a fraction of the segment length from its
//! proximal end point, and radii of gyration (sagittal, transverse, longitudinal) as fractions of
//! the length. Our segments join some of de Leva's (forearm + hand, shank + foot) and split the
//! trunk into its lower part (pelvis) and the middle and upper parts (torso); parts are combined
//! with the parallel-axis theorem. The clavicles, absent from the table, take 1 % of the body
//! mass each out of the upper trunk, as slender rods.

use crate::dimensions::Dimensions;
use crate::skeleton::{Segment, SEGMENT_COUNT};
use nalgebra::{Matrix3, Vector3};

/// A segment's mass properties, in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the segment frame, m.
    pub center_of_mass: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in segment axes, kg·m².
    pub inertia: Matrix3<f64>,
}

/// One of de Leva's segments placed in one of ours.
struct Part {
    mass_fraction: f64,
    /// Proximal end point in our segment frame, m.
    proximal: Vector3<f64>,
    /// Distal end point in our segment frame, m.
    distal: Vector3<f64>,
    /// Centre of mass, fraction of the length from the proximal point.
    com_fraction: f64,
    /// Radii of gyration about the segment's x, y, z axes, fractions of the length.
    gyration: [f64; 3],
}

impl Part {
    fn properties(&self, total_mass: f64) -> MassProperties {
        let length = (self.distal - self.proximal).norm();
        let mass = self.mass_fraction * total_mass;
        let com = self.proximal + (self.distal - self.proximal) * self.com_fraction;
        let inertia = Matrix3::from_diagonal(&Vector3::from(self.gyration.map(|r| mass * (r * length).powi(2))));
        MassProperties { mass_kg: mass, center_of_mass: com, inertia }
    }
}

/// Combines parts rigidly fixed to one segment (parallel-axis theorem).
fn combine(parts: &[MassProperties]) -> MassProperties {
    let mass: f64 = parts.iter().map(|p| p.mass_kg).sum();
    let com = parts.iter().map(|p| p.center_of_mass * p.mass_kg).sum::<Vector3<f64>>() / mass;
    let inertia = parts
        .iter()
        .map(|p| {
            let d = p.center_of_mass - com;
            p.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass_kg
        })
        .sum();
    MassProperties { mass_kg: mass, center_of_mass: com, inertia }
}

const CLAVICLE_MASS_FRACTION: f64 = 0.01;

fn z(v: f64) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, v)
}

/// The mass properties of every segment, in [`Segment::ALL`] order; they sum to the body mass.
pub fn mass_properties(d: &Dimensions) -> [MassProperties; SEGMENT_COUNT] {
    use Segment::*;
    let m = d.mass_kg;
    // Trunk sub-segments, top to bottom: upper (cervicale to xiphoid) 15.96 %, middle (xiphoid
    // to omphalion) 16.33 %, lower (omphalion to hip centres) 11.17 %; our lumbar joint is at the
    // omphalion and the base of the neck at the cervicale.
    let upper_trunk_length = d.torso_length_m * 242.1 / (242.1 + 215.5);
    let xiphoid_z = d.torso_length_m - upper_trunk_length;
    let torso = combine(&[
        Part {
            mass_fraction: 0.1596 - 2.0 * CLAVICLE_MASS_FRACTION,
            proximal: z(d.torso_length_m),
            distal: z(xiphoid_z),
            com_fraction: 0.5066,
            gyration: [0.505, 0.320, 0.465],
        }
        .properties(m),
        Part { mass_fraction: 0.1633, proximal: z(xiphoid_z), distal: z(0.0), com_fraction: 0.4502, gyration: [0.482, 0.383, 0.468] }
            .properties(m),
    ]);
    let pelvis = Part {
        mass_fraction: 0.1117,
        proximal: z(d.pelvis_length_m),
        distal: z(0.0),
        com_fraction: 0.6115,
        gyration: [0.615, 0.551, 0.587],
    }
    .properties(m);
    let head = Part {
        mass_fraction: 0.0694,
        proximal: z(d.head_length_m),
        distal: z(0.0),
        com_fraction: 0.5002,
        gyration: [0.303, 0.315, 0.261],
    }
    .properties(m);
    let clavicle = |side: f64| {
        Part {
            mass_fraction: CLAVICLE_MASS_FRACTION,
            proximal: Vector3::zeros(),
            distal: Vector3::new(0.0, side * d.clavicle_length_m, 0.0),
            com_fraction: 0.5,
            gyration: [0.29, 0.05, 0.29],
        }
        .properties(m)
    };
    let upper_arm = Part {
        mass_fraction: 0.0271,
        proximal: Vector3::zeros(),
        distal: z(-d.upper_arm_length_m),
        com_fraction: 0.5772,
        gyration: [0.285, 0.269, 0.158],
    }
    .properties(m);
    let forearm = combine(&[
        Part { mass_fraction: 0.0162, proximal: Vector3::zeros(), distal: z(-d.forearm_length_m), com_fraction: 0.4574, gyration: [0.276, 0.265, 0.121] }
            .properties(m),
        Part {
            mass_fraction: 0.0061,
            proximal: z(-d.forearm_length_m),
            distal: z(-(d.forearm_length_m + d.hand_length_m)),
            com_fraction: 0.7900,
            gyration: [0.628, 0.513, 0.401],
        }
        .properties(m),
    ]);
    let thigh = Part { mass_fraction: 0.1416, proximal: Vector3::zeros(), distal: z(-d.thigh_length_m), com_fraction: 0.4095, gyration: [0.329, 0.329, 0.149] }
        .properties(m);
    let sole_z = -d.shank_length_m - d.ankle_height_m;
    let shank = combine(&[
        Part { mass_fraction: 0.0433, proximal: Vector3::zeros(), distal: z(-d.shank_length_m), com_fraction: 0.4395, gyration: [0.251, 0.246, 0.102] }
            .properties(m),
        // The foot's long axis is x: its longitudinal radius is about x.
        Part {
            mass_fraction: 0.0137,
            proximal: Vector3::new(-d.heel_length_m, 0.0, sole_z + 0.5 * d.ankle_height_m),
            distal: Vector3::new(d.foot_length_m - d.heel_length_m, 0.0, sole_z + 0.5 * d.ankle_height_m),
            com_fraction: 0.4415,
            gyration: [0.124, 0.245, 0.257],
        }
        .properties(m),
    ]);
    let by_segment = |segment: Segment| match segment {
        Pelvis => pelvis.clone(),
        Torso => torso.clone(),
        Head => head.clone(),
        LClavicle => clavicle(1.0),
        RClavicle => clavicle(-1.0),
        LUpperArm | RUpperArm => upper_arm.clone(),
        LForearm | RForearm => forearm.clone(),
        LThigh | RThigh => thigh.clone(),
        LShank | RShank => shank.clone(),
    };
    Segment::ALL.map(by_segment)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masses_sum_to_the_body_mass_and_inertias_are_physical() {
        let d = Dimensions::default();
        let props = mass_properties(&d);
        let total: f64 = props.iter().map(|p| p.mass_kg).sum();
        assert!((total - d.mass_kg).abs() < 1e-9, "{total}");
        for (segment, p) in Segment::ALL.iter().zip(&props) {
            let eig = p.inertia.symmetric_eigen().eigenvalues;
            let (a, b, c) = (eig[0], eig[1], eig[2]);
            assert!(a > 0.0 && b > 0.0 && c > 0.0, "{segment:?}");
            // Triangle inequality of principal moments.
            assert!(a + b >= c - 1e-12 && a + c >= b - 1e-12 && b + c >= a - 1e-12, "{segment:?} {eig}");
        }
        // The thigh is about 14 % of the body, its centre of mass 41 % down from the hip.
        let thigh = &props[Segment::LThigh.index()];
        assert!((thigh.mass_kg / d.mass_kg - 0.1416).abs() < 1e-12);
        assert!((thigh.center_of_mass.z + 0.4095 * d.thigh_length_m).abs() < 1e-12);
    }
}
