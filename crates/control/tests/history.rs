//! A simulator's step depends only on the state it is given: not on what it simulated before
//! (a passive step, another particle, another step length). Regression test for the first active
//! step after a passive one, which used to run with actuation still switched off in MuJoCo's
//! first stage.

use control::*;
use physics::*;

#[test]
fn a_step_does_not_depend_on_earlier_ones() {
    let figure = body::Figure::default();
    let frames = (0..200)
        .map(|f| {
            let t = f as f64 / 30.0;
            let mut q = figure.neutral_pose();
            q[0] = t;
            for (d, v) in q.iter_mut().enumerate().skip(6) {
                *v = 0.2 * (4.0 * t + d as f64).sin();
            }
            q
        })
        .collect();
    let training = vec![mocap::Motion::new(figure.clone(), 30.0, frames).unwrap()];
    let database = ExemplarDatabase::build(&training, 1.0 / 30.0, RegressionConfig::default(), &figure).unwrap();
    let scene = Scene::flat();
    let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default()).unwrap();
    let state_at = |f: usize| State { q: training[0].frames()[f], qdot: training[0].velocity(f) };
    let (a, b) = (state_at(20), state_at(90));
    let fresh = || (Simulator::new(&model).unwrap(), PoseController::new(&figure, &scene, ControllerConfig::default(), ControllerKind::Hybrid), QueryScratch::default());
    let active = |sim: &mut Simulator, controller: &mut PoseController, scratch: &mut QueryScratch, s: &State, dt: f64| {
        sim.set_state(s);
        controller.set_target(&database.predict(&s.q, &s.qdot, 0.0, scratch));
        sim.step(dt, controller).unwrap();
        sim.state()
    };
    let (mut sim, mut controller, mut scratch) = fresh();
    let clean = active(&mut sim, &mut controller, &mut scratch, &b, 1.0 / 30.0);
    let bits = |s: &State| s.q.map(f64::to_bits);
    // After another particle, after a passive step, after a step of another length.
    let (mut sim, mut controller, mut scratch) = fresh();
    active(&mut sim, &mut controller, &mut scratch, &a, 1.0 / 30.0);
    assert_eq!(bits(&active(&mut sim, &mut controller, &mut scratch, &b, 1.0 / 30.0)), bits(&clean));
    let (mut sim, mut controller, mut scratch) = fresh();
    sim.set_state(&a);
    sim.step(1.0 / 30.0, &mut Passive).unwrap();
    assert_eq!(bits(&active(&mut sim, &mut controller, &mut scratch, &b, 1.0 / 30.0)), bits(&clean));
    let (mut sim, mut controller, mut scratch) = fresh();
    active(&mut sim, &mut controller, &mut scratch, &a, 1.0 / 45.0);
    assert_eq!(bits(&active(&mut sim, &mut controller, &mut scratch, &b, 1.0 / 30.0)), bits(&clean));
}
