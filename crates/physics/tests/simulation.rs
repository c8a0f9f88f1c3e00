//! The figure in MuJoCo: state in and out, falls, landings, servos, limits, validity, divergence.

use body::skeleton::dof_index;
use body::{Figure, Segment, DOF_COUNT};
use physics::{ContactPart, Controller, Passive, PhysicsConfig, PhysicsModel, Scene, ServoTarget, Simulator, State, StepClock};
use rayon::prelude::*;

fn model(scene: Scene) -> PhysicsModel {
    PhysicsModel::new(&Figure::default(), &scene, &PhysicsConfig::default()).unwrap()
}

fn dof(name: &str) -> usize {
    dof_index(name).unwrap()
}

/// Holds constant desired coordinate velocities.
struct ConstantVelocity(ServoTarget);

impl Controller for ConstantVelocity {
    fn control(&mut self, _: &State, _: StepClock, target: &mut ServoTarget) -> bool {
        *target = self.0;
        true
    }
}

#[test]
fn set_then_get_is_exact() {
    let model = model(Scene::flat());
    let mut sim = Simulator::new(&model).unwrap();
    let mut state = State::at_rest(model.figure().neutral_pose());
    for (i, (q, v)) in state.q.iter_mut().zip(state.qdot.iter_mut()).enumerate() {
        *q += 0.05 * (i as f64 * 1.3).sin();
        *v = 0.7 * (i as f64 * 0.9).cos();
    }
    sim.set_state(&state);
    let back = sim.state();
    for i in 0..DOF_COUNT {
        assert!((back.q[i] - state.q[i]).abs() < 1e-12, "q[{i}]");
        assert!((back.qdot[i] - state.qdot[i]).abs() < 1e-12, "qdot[{i}]");
    }
}

#[test]
fn passive_drop_lands_with_an_impact_and_comes_to_rest() {
    let model = model(Scene::flat());
    let figure = model.figure();
    let mut sim = Simulator::new(&model).unwrap();
    let mut q = figure.neutral_pose();
    q[2] += 0.5;
    sim.set_state(&State::at_rest(q));
    let limits = figure.limits();
    let (mut impacts, mut max_penetration) = (0, 0.0f64);
    let mut worst_limit_excess = 0.0f64;
    let frame = 1.0 / 60.0;
    for _ in 0..(4.0 / frame) as usize {
        let report = sim.step(frame, &mut Passive).unwrap();
        impacts += report.impact as usize;
        max_penetration = max_penetration.max(report.max_penetration_m);
        let state = sim.state();
        for d in body::ROOT_DOF_COUNT..DOF_COUNT {
            let excess = (limits.lower[d] - state.q[d]).max(state.q[d] - limits.upper[d]);
            worst_limit_excess = worst_limit_excess.max(excess);
        }
    }
    assert!(impacts > 0, "no impact event");
    assert!(max_penetration < 0.010, "penetrated {max_penetration} m");
    assert!(worst_limit_excess < 0.02, "joint limits exceeded by {worst_limit_excess} rad");
    let rest = sim.state();
    let speed = rest.qdot.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(speed < 0.1, "still moving at |q̇| = {speed}");
    let lowest = figure.marker_positions(&rest.q).iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    assert!(lowest.abs() < 0.05, "lowest marker at {lowest} m");
}

#[test]
fn the_ground_stops_a_dropped_body_with_its_momentum_and_then_carries_its_weight() {
    // Dropped from 0.5 m at rest and at rest again 4 s later: the ground's vertical impulse is
    // gravity's over the 4 s, none of it before the feet arrive (0.32 s of free fall), and at
    // rest the ground carries the weight.
    let model = model(Scene::flat());
    let weight_n = model.figure().mass_kg() * physics::GRAVITY_M_S2;
    let mut sim = Simulator::new(&model).unwrap();
    let mut q = model.figure().neutral_pose();
    q[2] += 0.5;
    sim.set_state(&State::at_rest(q));
    let frame = 1.0 / 60.0;
    let loads: Vec<physics::Loads> = (0..240).map(|_| sim.step_with_loads(frame, &mut Passive).unwrap().1).collect();
    let vertical: Vec<f64> = loads.iter().map(|l| l.vertical_force_n() / weight_n).collect();
    assert!(vertical[..18].iter().all(|&v| v == 0.0), "a force in free fall: {:?}", &vertical[..18]);
    let mean = vertical.iter().sum::<f64>() / vertical.len() as f64;
    assert!((mean - 1.0).abs() < 0.01, "mean vertical ground force {mean:.4} of the weight");
    let resting = vertical[210..].iter().sum::<f64>() / 30.0;
    assert!((resting - 1.0).abs() < 0.01, "at rest the ground carries {resting:.4} of the weight");
    for l in &loads {
        for part in l.feet.iter().chain([&l.rest]) {
            let pushes_up = part.force_n.z >= 0.0;
            let on_the_floor = part.centre_of_pressure_m.is_none_or(|c| c.z.abs() < 0.01);
            assert!(pushes_up && on_the_floor, "{part:?}");
        }
        assert!(l.joint_torques_nm.iter().chain(&l.balance_torques_nm).all(|&t| t == 0.0), "a passive body's servos pushed");
    }
}

#[test]
fn contact_approach_speeds_are_the_touching_points_velocities() {
    // A figure 2 mm into the ground, moving down and turning: each contact's approach speed is
    // the downward velocity of its point, as the figure's own kinematics gives it.
    let model = model(Scene::flat());
    let figure = model.figure();
    let mut sim = Simulator::new(&model).unwrap();
    let mut q = figure.neutral_pose();
    q[2] -= 0.002;
    let mut qdot = [0.0; DOF_COUNT];
    qdot[2] = -1.5;
    qdot[4] = 0.8;
    qdot[5] = -1.1;
    qdot[dof("lknee_y")] = 2.0;
    qdot[dof("rhip_y")] = -1.0;
    sim.set_state(&State { q, qdot });
    let report = sim.step(model.config().timestep_s, &mut Passive).unwrap();
    let frames = figure.forward(&q);
    let velocities = frames.segment_velocities(&qdot);
    let contacts = sim.scene_contacts();
    assert!(contacts.len() >= 2, "only {} contacts", contacts.len());
    for contact in contacts {
        let i = contact.segment.index();
        let expected = -(velocities[i].linear + velocities[i].angular.cross(&(contact.position - frames.origin[i]))).z;
        assert!((contact.approach_speed_m_s - expected).abs() < 1e-9, "{}: {} vs {expected} m/s", contact.segment.name(), contact.approach_speed_m_s);
    }
    assert!(report.impact, "a 1.5 m/s landing is an impact");
}

#[test]
fn same_inputs_give_identical_outputs_on_one_and_two_threads() {
    let model = model(Scene::flat());
    let starts: Vec<State> = (0..8)
        .map(|i| {
            let mut q = model.figure().neutral_pose();
            q[2] += 0.1 + 0.02 * i as f64;
            q[dof("lhip_y")] = -0.05 * i as f64;
            State::at_rest(q)
        })
        .collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            starts
                .par_iter()
                .map_init(
                    || Simulator::new(&model).unwrap(),
                    |sim, start| {
                        sim.set_state(start);
                        for _ in 0..30 {
                            sim.step(1.0 / 60.0, &mut Passive).unwrap();
                        }
                        sim.state()
                    },
                )
                .collect::<Vec<_>>()
        })
    };
    let one = run(1);
    let two = run(2);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.q.map(f64::to_bits), b.q.map(f64::to_bits));
        assert_eq!(a.qdot.map(f64::to_bits), b.qdot.map(f64::to_bits));
    }
}

#[test]
fn velocity_servo_in_the_air_reaches_its_target() {
    let model = model(Scene::flat());
    let mut sim = Simulator::new(&model).unwrap();
    let mut q = model.figure().neutral_pose();
    q[2] += 20.0;
    sim.set_state(&State::at_rest(q));
    let mut target = ServoTarget::default();
    target.qdot[dof("lelb_y")] = -1.0;
    target.qdot[dof("rknee_y")] = 1.5;
    let mut controller = ConstantVelocity(target);
    sim.step(0.1, &mut controller).unwrap();
    let state = sim.state();
    assert!((state.qdot[dof("lelb_y")] + 1.0).abs() < 0.05, "elbow at {}", state.qdot[dof("lelb_y")]);
    assert!((state.qdot[dof("rknee_y")] - 1.5).abs() < 0.05, "knee at {}", state.qdot[dof("rknee_y")]);
}

#[test]
fn the_balance_servo_has_its_bound_on_the_feet_and_none_in_the_air() {
    let model = model(Scene::flat());
    let mut sim = Simulator::new(&model).unwrap();
    let support_at = |sim: &mut Simulator, lift_m: f64| {
        let mut q = model.figure().neutral_pose();
        q[2] += lift_m;
        sim.set_state(&State::at_rest(q));
        sim.step(1.0 / 300.0, &mut Passive).unwrap();
        sim.balance_support()
    };
    let [full, none] = PhysicsConfig::default().balance_support_m;
    assert_eq!(support_at(&mut sim, 0.0), 1.0);
    assert!((support_at(&mut sim, 0.5 * (full + none)) - 0.5).abs() < 0.05);
    assert_eq!(support_at(&mut sim, none + 0.01), 0.0);

    // In the air the servo cannot turn the body (no external torque); with its support ignored
    // it would.
    let spin = |config: PhysicsConfig| {
        let model = PhysicsModel::new(&Figure::default(), &Scene::flat(), &config).unwrap();
        let mut sim = Simulator::new(&model).unwrap();
        let mut q = model.figure().neutral_pose();
        q[2] += 20.0;
        sim.set_state(&State::at_rest(q));
        let mut target = ServoTarget::default();
        target.qdot[dof("root_rz")] = 1.0;
        sim.step(0.2, &mut ConstantVelocity(target)).unwrap();
        sim.state().qdot[dof("root_rz")]
    };
    let in_air = spin(PhysicsConfig::default());
    let held_anyway = spin(PhysicsConfig { balance_support_m: [100.0, 100.0], ..PhysicsConfig::default() });
    assert!(in_air.abs() < 1e-3, "yaw rate {in_air} rad/s in the air");
    assert!(held_anyway > 0.5, "yaw rate {held_anyway} rad/s with the support ignored");
}

#[test]
fn a_figure_over_a_ledge_falls_to_the_ground() {
    let height = 0.5;
    let model = model(Scene::ledge(height));
    let mut sim = Simulator::new(&model).unwrap();
    let mut q = model.figure().neutral_pose();
    q[0] = 0.15;
    q[2] += height;
    // Walking off the edge at 1 m/s.
    let mut qdot = [0.0; DOF_COUNT];
    qdot[0] = 1.0;
    sim.set_state(&State { q, qdot });
    for _ in 0..(4.0 * 60.0) as usize {
        sim.step(1.0 / 60.0, &mut Passive).unwrap();
    }
    let end = sim.state();
    let markers = model.figure().marker_positions(&end.q);
    assert!(end.q[0] > 0.0, "pelvis stayed over the ledge at x = {}", end.q[0]);
    assert!(end.q[2] < height, "pelvis at {} m", end.q[2]);
    let highest = markers.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    assert!(highest < height, "a marker is still {highest} m high");
}

#[test]
fn validity_names_the_penetrating_segments() {
    let model = model(Scene::flat());
    let mut sim = Simulator::new(&model).unwrap();
    let neutral = model.figure().neutral_pose();
    assert_eq!(sim.penetrations(&neutral, 0.005), vec![]);

    let mut sunk = neutral;
    sunk[2] -= 0.05;
    let found = sim.penetrations(&sunk, 0.005);
    let names: Vec<String> = found.iter().map(|p| p.to_string()).collect();
    for shank in [Segment::LShank, Segment::RShank] {
        assert!(
            found.iter().any(|p| [&p.first, &p.second].contains(&&ContactPart::Segment(shank))
                && [&p.first, &p.second].contains(&&ContactPart::Scene("ground".into()))),
            "{names:?}"
        );
    }

    let mut crossed = neutral;
    crossed[dof("lsho_z")] = -1.5;
    crossed[dof("lelb_y")] = -2.0;
    let found = sim.penetrations(&crossed, 0.005);
    assert!(
        found.iter().any(|p| [&p.first, &p.second].contains(&&ContactPart::Segment(Segment::LForearm))
            && [&p.first, &p.second].contains(&&ContactPart::Segment(Segment::Torso))),
        "{:?}",
        found.iter().map(|p| p.to_string()).collect::<Vec<_>>()
    );
}

#[test]
fn a_pose_in_the_floor_is_lifted_onto_it_and_one_clear_of_it_is_left_alone() {
    let flat = model(Scene::flat());
    let mut sim = Simulator::new(&flat).unwrap();
    let neutral = flat.figure().neutral_pose();
    assert_eq!(sim.lifted_out_of_scene(&neutral), (neutral, 0.0));
    // One foot 3 cm into the floor and the body leaning: raised until nothing overlaps, by the
    // deepest overlap, every angle kept.
    let mut sunk = neutral;
    sunk[2] -= 0.03;
    sunk[dof("lhip_x")] = 0.1;
    sunk[dof("root_ry")] = 0.05;
    let deepest = sim.penetrations(&sunk, 0.0).iter().map(|p| p.depth_m).fold(0.0, f64::max);
    let (lifted, lift_m) = sim.lifted_out_of_scene(&sunk);
    assert!(deepest > 0.03 && (lift_m - deepest).abs() < 1e-3, "lifted {lift_m} m for {deepest} m");
    assert_eq!(sim.penetrations(&lifted, 1e-4), vec![]);
    assert!(lifted.iter().zip(&sunk).enumerate().all(|(d, (a, b))| d == 2 || a == b));
    // Standing at ground level where a 15 cm step is: raised onto the step.
    let stairs = model(Scene::stairs(1, 0.15, 1.0, -0.5));
    let mut sim = Simulator::new(&stairs).unwrap();
    let (lifted, lift_m) = sim.lifted_out_of_scene(&neutral);
    assert!((lift_m - 0.15).abs() < 1e-3, "lifted {lift_m} m onto a 0.15 m step");
    assert_eq!(sim.penetrations(&lifted, 1e-4), vec![]);
}

#[test]
fn a_diverging_setup_is_an_error_not_a_panic() {
    let config = PhysicsConfig {
        servo_gain_s: 1e6,
        strength: physics::JointStrength {
            spine_nm: 1e12,
            neck_nm: 1e12,
            clavicle_nm: 1e12,
            shoulder_nm: 1e12,
            elbow_nm: 1e12,
            hip_nm: 1e12,
            knee_nm: 1e12,
            balance_nm: 1e12,
        },
        ..PhysicsConfig::default()
    };
    let model = PhysicsModel::new(&Figure::default(), &Scene::flat(), &config).unwrap();
    let mut sim = Simulator::new(&model).unwrap();
    sim.set_state(&State::at_rest(model.figure().neutral_pose()));
    let mut target = ServoTarget::default();
    for (i, v) in target.qdot.iter_mut().enumerate().skip(3) {
        *v = if i % 2 == 0 { 5.0 } else { -5.0 };
    }
    let mut controller = ConstantVelocity(target);
    let result = (0..60).try_for_each(|_| sim.step(1.0 / 60.0, &mut controller).map(|_| ()));
    assert!(matches!(result, Err(physics::PhysicsError::Diverged { .. })), "{result:?}");
}
