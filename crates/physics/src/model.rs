//! The MuJoCo model of a figure in a scene, generated as MJCF in memory.
//!
//! The root is a free joint (a quaternion in MuJoCo, so a body lying flat is regular); every
//! other joint is a chain of hinges within one body, listed in the figure's Euler order, so
//! MuJoCo's hinge coordinates are exactly the figure's Euler angles and MuJoCo's DOF order is the
//! figure's. Each joint DOF has a velocity servo (a MuJoCo `velocity` actuator: force
//! `kv · (q̇_d − q̇)`, integrated implicitly, bounded by `forcerange`, the plausible human
//! maxima of [`JointStrength`]); with balance on, three more servo the root's body-frame angular
//! velocity (footnote 2 of the paper).

use body::{collision_exempt, CollisionShape, Figure, Segment, DOF_NAMES, ROOT_DOF_COUNT};
use std::fmt::Write;

use crate::scene::Scene;

/// Peak joint torques, N·m, for a 75 kg adult; scaled linearly with body mass. Rounded up from
/// isometric peak torques of young adults (knee extension about 250, hip extension about 300,
/// trunk extension about 300, elbow flexion about 80, shoulder flexion about 110, neck about
/// 50 N·m) so the figure can recover from a stumble.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointStrength {
    /// Spine, N·m.
    pub spine_nm: f64,
    /// Neck, N·m.
    pub neck_nm: f64,
    /// Clavicles, N·m.
    pub clavicle_nm: f64,
    /// Shoulders, N·m.
    pub shoulder_nm: f64,
    /// Elbows, N·m.
    pub elbow_nm: f64,
    /// Hips, N·m.
    pub hip_nm: f64,
    /// Knees, N·m.
    pub knee_nm: f64,
    /// The root-orientation servo ("simple balancing", footnote 2 of the paper: an external
    /// torque on the pelvis, which the paper writes as a constraint), N·m. 600 by default,
    /// twice the trunk's strength. Chosen among 150, 300, 600 and 1200 on the development motions
    /// of `scripts/cross-subject.sh` by the mean ratio of the error to that at 300 (the physics
    /// prior's default filters, seeds 1-3; mm). In 4 views (APF 3, 250 particles) 02_01, 16_11,
    /// 16_11 on stairs, the turn s16_19 and the jog s16_35: at 300 41.6, 43.5, 48.0, 62.8, 58.0;
    /// at 600 38.5, 43.0, 50.9, 65.5, 50.5; at 1200 38.5, 44.3, 53.2, 66.8, 51.7. With one view
    /// (PF, 1000 particles, seeds 1-6) 02_01 and 16_11: at 300 82.3 and 78.4; at 600 82.7 and
    /// 71.5; at 1200 75.1 and 75.2; at 150 (seeds 1-3) 97.6 and 235.9. Ratios: 0.97 at 600, 0.98
    /// at 1200. Over seeds 1-6 the turn s16_19 went from 72.7 ± 21.3 (a seed lost in the turn,
    /// 120 mm) to 66.2 ± 2.4 at 600. The development replays (the tracker's regression) stopped
    /// falling: 02_01 trained on its own subject fell at every follow share at 300 and at none
    /// at 600. What it cost: a body toppling off a ledge (the demo's fall, seeds 1-3) was held
    /// upright longer, 47.5 → 56.6 mm in 4 views and 128.8 → 190.0 with one. Balancing only in
    /// the time steps with a foot in contact gave the fall back in 4 views (39.5 mm) but not with
    /// one (221.9), and cost every development motion (02_01 38.5 → 44.0, s16_19 65.5 → 81.7,
    /// the one-view walks 82.7 → 342.9 and 71.5 → 136.1); the bound faded by the feet's height
    /// above their support instead ([`PhysicsConfig::balance_support_m`]) gives the fall 52.9
    /// and 143.1 mm and leaves the 4-view walks as they are.
    pub balance_nm: f64,
}

impl Default for JointStrength {
    fn default() -> Self {
        JointStrength {
            spine_nm: 300.0,
            neck_nm: 60.0,
            clavicle_nm: 120.0,
            shoulder_nm: 150.0,
            elbow_nm: 100.0,
            hip_nm: 300.0,
            knee_nm: 250.0,
            balance_nm: 600.0,
        }
    }
}

impl JointStrength {
    /// The force bound of a joint DOF for a body of `mass_kg`, N·m.
    pub fn limit_nm(&self, dof: usize, mass_kg: f64) -> f64 {
        let name = DOF_NAMES[dof];
        let base = match &name[..name.find('_').unwrap_or(name.len())] {
            "spine" => self.spine_nm,
            "neck" => self.neck_nm,
            "lclav" | "rclav" => self.clavicle_nm,
            "lsho" | "rsho" => self.shoulder_nm,
            "lelb" | "relb" => self.elbow_nm,
            "lhip" | "rhip" => self.hip_nm,
            "lknee" | "rknee" => self.knee_nm,
            _ => self.balance_nm,
        };
        base * mass_kg / body::DEFAULT_MASS_KG
    }
}

/// Settings of the simulation.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Longest physics time step, s (a step of Δt is split into equal steps no longer than this).
    /// 1/300 s keeps landings within 1 cm of penetration (see [`mjcf`]; a 0.5 m drop sinks in
    /// by 7.5 mm); 1/120 s is stable but lets a 3 m/s impact sink in by 2.5 cm. Tracking the CMU
    /// walk and jog (4 views, 250 particles) over seeds 1-4: 1/300 s gives 35.6 and 99.7 mm,
    /// 1/360 s 46.9 and 104.3 mm (one walk seed lost the figure for a while), 1/240 s 39.1 and
    /// 118 mm; 1/300 s is also 15 % faster than 1/360 s (10 instead of 12 steps a 1/30 s frame).
    pub timestep_s: f64,
    /// Largest gain of each velocity servo, as a multiple of its force bound, s/rad. Before each
    /// time step the gain is lowered to `force bound / |q̇_d − q̇|` where that is smaller, so the
    /// servo force never exceeds the bound while MuJoCo still integrates it implicitly (a
    /// saturated servo on a light segment would otherwise overshoot by `h · F / I` per step).
    pub servo_gain_s: f64,
    /// Peak joint torques.
    pub strength: JointStrength,
    /// Whether the root orientation is servoed towards the controller's target (footnote 2).
    pub balance: bool,
    /// Heights of the feet above the surface under them, m, over which the balance servo's bound
    /// fades: whole while a foot's lowest point is within the first of the surface, none once
    /// both feet are above the second, linear between (each time step, from the feet's shapes;
    /// see [`crate::Simulator::balance_support`]). The servo is an external torque on the pelvis
    /// (footnote 2), which only a supporting surface could supply: a body that has walked off a
    /// ledge cannot hold itself upright in the air, nor one lying on the ground with its feet up.
    /// 0.15 and 0.35 m by default, above the feet's flight in a jog (the lower ankle at most
    /// 12-16 cm above its lowest in the shared data's jogs, 7 cm in the walk 02_01). Chosen among
    /// [0.02, 0.08], [0.10, 0.30], [0.15, 0.35] and [0.20, 0.40] on the development motions of
    /// `scripts/cross-subject.sh` by the mean ratio of the error to that without the fade (the
    /// physics prior's default filters, seeds 1-3 in 4 views and 1-6 in one; mm): without it,
    /// in 4 views 02_01 38.5, 16_11 43.0, 16_11 on stairs 50.9, the turn s16_19 65.5, the jog
    /// s16_35 50.5, in one view 02_01 82.7 and 16_11 71.5, and the demo's ledge fall (the APF 3,
    /// seeds 1-3) 56.6 in 4 views and 190.0 in one. At [0.02, 0.08] 39.9, 44.4, 46.0, 67.4, 60.9,
    /// 81.8 and 74.4 (ratio 1.03), the fall 44.9 and 169.1; at [0.10, 0.30] 38.5, 43.0, 39.6,
    /// 65.5, 63.6, 83.1 and 72.1 (1.01), the fall 47.8 and 133.1; at [0.15, 0.35] 38.5, 43.0,
    /// 38.1, 65.5, 55.3, 80.3 and 70.8 (0.97), the fall 52.9 and 143.1; at [0.20, 0.40] 38.5,
    /// 43.0, 52.7, 65.5, 50.7, 81.8 and 75.3 (1.01), the fall 55.3 and 183.0. The 4-view walks
    /// do not change at all from 0.10 up: no particle of theirs leaves its support that far.
    pub balance_support_m: [f64; 2],
    /// A contact whose approach speed exceeds this is an impact (§3.2: 1 m/s), m/s.
    pub impact_speed_m_s: f64,
    /// Passive damping of every joint, N·m·s/rad (soft tissue; also acts in the passive policy).
    pub joint_damping: f64,
    /// Rotor inertia added to every joint DOF, kg·m² (numerical stability near gimbal lock).
    pub joint_armature: f64,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        PhysicsConfig {
            timestep_s: 1.0 / 300.0,
            servo_gain_s: 1.0,
            strength: JointStrength::default(),
            balance: true,
            balance_support_m: [0.15, 0.35],
            impact_speed_m_s: 1.0,
            joint_damping: 0.5,
            joint_armature: 0.01,
        }
    }
}

/// Gravity in the simulation, pointing down the world's z axis, m/s².
pub const GRAVITY_M_S2: f64 = 9.81;

/// Name of the MuJoCo geom of a scene box.
pub fn scene_box_name(index: usize) -> String {
    format!("scene_box{index}")
}

/// The collision shapes of `segment` (in the order of [`Figure::collision_shapes`]), each with
/// the name of its MuJoCo geom (and of its mesh, for a convex hull).
fn named_shapes(figure: &Figure, segment: Segment) -> impl Iterator<Item = (String, &CollisionShape)> {
    let shapes = figure.collision_shapes().iter().filter(move |s| s.segment == segment);
    shapes.enumerate().map(move |(n, s)| (format!("{}_{n}", segment.name()), &s.shape))
}

/// The segments that carry the feet, left then right: each shank's box or convex solid is its foot.
pub const FOOT_SEGMENTS: [Segment; 2] = [Segment::LShank, Segment::RShank];

/// Names of the MuJoCo geoms of the feet, left then right: the box or convex solid among each
/// shank's collision shapes, or `None` for a figure without one.
pub(crate) fn foot_geom_names(figure: &Figure) -> Option<[String; 2]> {
    let foot = |shank: Segment| {
        named_shapes(figure, shank).find(|(_, s)| matches!(s, CollisionShape::Box { .. } | CollisionShape::ConvexHull { .. })).map(|(name, _)| name)
    };
    Some([foot(FOOT_SEGMENTS[0])?, foot(FOOT_SEGMENTS[1])?])
}

/// Name of the site at the pelvis origin that the balance servos act on.
pub const ROOT_SITE: &str = "root";

/// Names of the balance servos, about the pelvis x, y, z axes.
pub const BALANCE_SERVOS: [&str; 3] = ["balance_x", "balance_y", "balance_z"];

/// MuJoCo's force range sits this factor above the strength, as a safety net: the adaptive gain
/// keeps the force within the strength itself, and a clamped actuator loses its implicit damping.
const FORCE_RANGE_SLACK: f64 = 1.01;

/// Joint limits start pushing back this far inside the range, rad.
const LIMIT_MARGIN_RAD: f64 = 0.01;

/// Name of the ground geom.
pub const GROUND_GEOM: &str = "ground";

fn vec3(v: &nalgebra::Vector3<f64>) -> String {
    format!("{} {} {}", v.x, v.y, v.z)
}

fn axis_vector(axis: body::Axis) -> &'static str {
    match axis {
        body::Axis::X => "1 0 0",
        body::Axis::Y => "0 1 0",
        body::Axis::Z => "0 0 1",
    }
}

fn write_geom(xml: &mut String, indent: &str, shape: &CollisionShape, name: &str) {
    match shape {
        CollisionShape::Capsule { start, end, radius } => {
            if (end - start).norm() < 1e-6 {
                let _ = writeln!(xml, r#"{indent}<geom name="{name}" type="sphere" pos="{}" size="{radius}"/>"#, vec3(start));
            } else {
                let _ = writeln!(
                    xml,
                    r#"{indent}<geom name="{name}" type="capsule" fromto="{} {}" size="{radius}"/>"#,
                    vec3(start),
                    vec3(end)
                );
            }
        }
        CollisionShape::Box { center, half_extents } => {
            let _ = writeln!(xml, r#"{indent}<geom name="{name}" type="box" pos="{}" size="{}"/>"#, vec3(center), vec3(half_extents));
        }
        CollisionShape::ConvexHull { .. } => {
            let _ = writeln!(xml, r#"{indent}<geom name="{name}" type="mesh" mesh="{name}"/>"#);
        }
    }
}

fn write_body(xml: &mut String, figure: &Figure, config: &PhysicsConfig, segment: Segment, depth: usize) {
    let indent = "  ".repeat(depth);
    let inner = "  ".repeat(depth + 1);
    let joint = segment.joint();
    let offset = if segment == Segment::Pelvis {
        nalgebra::Vector3::new(0.0, 0.0, figure.dimensions().standing_root_height_m())
    } else {
        figure.joint_offset(segment)
    };
    let _ = writeln!(xml, r#"{indent}<body name="{}" pos="{}">"#, segment.name(), vec3(&offset));
    if segment == Segment::Pelvis {
        let _ = writeln!(xml, r#"{inner}<freejoint name="root"/>"#);
        let _ = writeln!(xml, r#"{inner}<site name="{ROOT_SITE}" pos="0 0 0"/>"#);
    } else {
        let limits = figure.limits();
        for (k, &axis) in joint.axes.iter().enumerate() {
            let dof = joint.first_rotation_dof() + k;
            let _ = writeln!(
                xml,
                r#"{inner}<joint name="{}" type="hinge" axis="{}" range="{} {}" damping="{}" armature="{}"/>"#,
                DOF_NAMES[dof],
                axis_vector(axis),
                limits.lower[dof],
                limits.upper[dof],
                config.joint_damping,
                config.joint_armature
            );
        }
    }
    let mass = figure.mass_properties(segment);
    let i = &mass.inertia;
    let _ = writeln!(
        xml,
        r#"{inner}<inertial pos="{}" mass="{}" fullinertia="{} {} {} {} {} {}"/>"#,
        vec3(&mass.center_of_mass),
        mass.mass_kg,
        i[(0, 0)],
        i[(1, 1)],
        i[(2, 2)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 2)]
    );
    for (name, shape) in named_shapes(figure, segment) {
        write_geom(xml, &inner, shape, &name);
    }
    for child in Segment::ALL.iter().filter(|s| s.parent() == Some(segment)) {
        write_body(xml, figure, config, *child, depth + 1);
    }
    let _ = writeln!(xml, "{indent}</body>");
}

/// The MJCF text of a figure in a scene. Loaded by [`crate::PhysicsModel`]; also written by
/// `dynatrack figure --mjcf` for MuJoCo's own viewer.
pub fn mjcf(figure: &Figure, scene: &Scene, config: &PhysicsConfig) -> String {
    let mut xml = String::new();
    let _ = writeln!(xml, r#"<mujoco model="dynatrack">"#);
    let _ = writeln!(xml, r#"  <compiler angle="radian" autolimits="true"/>"#);
    let _ = writeln!(
        xml,
        r#"  <option timestep="{}" integrator="implicitfast" gravity="0 0 -{GRAVITY_M_S2}" cone="pyramidal"/>"#,
        config.timestep_s
    );
    // Contacts and joint limits as stiff as the time step allows (MuJoCo needs a time constant
    // of at least two steps; that removes an approach in one step) and nearly hard (impedance
    // 0.99-0.999). Contacts are found once they overlap, so a body arriving at v sinks in by
    // about v·h before it stops: 7.5 mm for a 0.5 m drop (3.1 m/s) at h = 1/300 s. Limits become
    // active `LIMIT_MARGIN_RAD` before they are reached for the same reason.
    let stiff = 2.0 * config.timestep_s;
    let _ = writeln!(
        xml,
        r#"  <default><geom condim="3" friction="{} 0.005 0.0001" solref="{stiff} 1" solimp="0.99 0.999 0.001" rgba="0.8 0.6 0.5 1"/><joint solreflimit="{stiff} 1" solimplimit="0.99 0.999 0.001" margin="{LIMIT_MARGIN_RAD}"/></default>"#,
        scene.ground.friction
    );
    // The convex solids' points, one mesh each, named as their geoms (MuJoCo collides the
    // convex hull of a mesh's vertices).
    let _ = writeln!(xml, "  <asset>");
    for (name, shape) in Segment::ALL.into_iter().flat_map(|segment| named_shapes(figure, segment)) {
        if let CollisionShape::ConvexHull { points } = shape {
            let vertices: Vec<String> = points.iter().map(vec3).collect();
            let _ = writeln!(xml, r#"    <mesh name="{name}" vertex="{}"/>"#, vertices.join("  "));
        }
    }
    let _ = writeln!(xml, "  </asset>");
    let _ = writeln!(xml, "  <worldbody>");
    let _ = writeln!(xml, r#"    <light pos="0 0 4" dir="0 0 -1" directional="true"/>"#);
    let _ = writeln!(
        xml,
        r#"    <geom name="{GROUND_GEOM}" type="plane" pos="0 0 {}" size="0 0 1" friction="{} 0.005 0.0001" rgba="0.5 0.55 0.6 1"/>"#,
        scene.ground.height_m, scene.ground.friction
    );
    for (index, b) in scene.boxes.iter().enumerate() {
        let _ = writeln!(
            xml,
            r#"    <geom name="{}" type="box" pos="{} {} {}" size="{} {} {}" euler="0 0 {}" friction="{} 0.005 0.0001" rgba="0.6 0.6 0.55 1"/>"#,
            scene_box_name(index),
            b.center_m[0],
            b.center_m[1],
            b.center_m[2],
            b.half_extents_m[0],
            b.half_extents_m[1],
            b.half_extents_m[2],
            b.yaw_rad,
            b.friction
        );
    }
    write_body(&mut xml, figure, config, Segment::Pelvis, 2);
    let _ = writeln!(xml, "  </worldbody>");
    let _ = writeln!(xml, "  <contact>");
    for (ia, &a) in Segment::ALL.iter().enumerate() {
        for &b in &Segment::ALL[ia + 1..] {
            if collision_exempt(a, b) {
                let _ = writeln!(xml, r#"    <exclude body1="{}" body2="{}"/>"#, a.name(), b.name());
            }
        }
    }
    let _ = writeln!(xml, "  </contact>");
    let _ = writeln!(xml, "  <actuator>");
    for (dof, name) in DOF_NAMES.iter().enumerate().skip(ROOT_DOF_COUNT) {
        let limit = config.strength.limit_nm(dof, figure.mass_kg());
        let kv = config.servo_gain_s * limit;
        let _ = writeln!(xml, r#"    <velocity name="{name}" joint="{name}" kv="{kv}" forcerange="{} {}"/>"#, -limit * FORCE_RANGE_SLACK, limit * FORCE_RANGE_SLACK);
    }
    if config.balance {
        let limit = config.strength.limit_nm(3, figure.mass_kg());
        let kv = config.servo_gain_s * limit;
        for (axis, name) in BALANCE_SERVOS.iter().enumerate() {
            let mut gear = [0.0; 6];
            gear[3 + axis] = 1.0;
            let gear = gear.map(|g| g.to_string()).join(" ");
            let _ = writeln!(
                xml,
                r#"    <velocity name="{name}" site="{ROOT_SITE}" gear="{gear}" kv="{kv}" forcerange="{} {}"/>"#,
                -limit * FORCE_RANGE_SLACK,
                limit * FORCE_RANGE_SLACK
            );
        }
    }
    let _ = writeln!(xml, "  </actuator>");
    let _ = writeln!(xml, "</mujoco>");
    xml
}
