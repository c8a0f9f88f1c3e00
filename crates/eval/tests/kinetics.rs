//! The kinetics of a captured walk re-simulated obey physics: the ground carries the body weight
//! on average (within 5 %, with the re-anchorings' jumps of momentum included), and the feet the
//! simulation loads are the feet the simulated walk plants (its kinematic contacts, as the
//! plausibility metrics detect them) most of the time.

use control::{resimulate, ControllerConfig, ResimulationConfig, ResimulationWorker, TargetPath};
use eval::plausibility::plausibility_of;
use eval::kinetics::stance_agreement;
use mocap::{import, ImportOptions};
use physics::{PhysicsConfig, PhysicsModel, Scene};

#[test]
fn a_resimulated_walk_carries_its_weight_on_the_feet_it_plants() {
    let options = ImportOptions { fps: Some(30.0), ..ImportOptions::default() };
    let walk = import(&testdata::fixture("mocap/cmu-asfamc/02/02_01.amc"), &options, |_, _| {}).unwrap().motion;
    let scene = Scene::flat();
    // On the foot box's flat bottom and on the sole learned from the walk itself (the tracker's).
    for (name, figure) in [("flat", walk.figure().clone()), ("learned sole", mocap::with_learned_sole(walk.figure().clone(), std::slice::from_ref(&walk)))] {
        let figure = &figure;
        let model = PhysicsModel::new(figure, &scene, &ResimulationConfig::default().physics(&PhysicsConfig::default())).unwrap();
        let mut workers = ResimulationWorker::pool(&model, ResimulationConfig::default().controller(ControllerConfig::default()), 2).unwrap();
        let times_s = walk.times_s();
        let simulated = resimulate(&mut workers, &ResimulationConfig::default(), walk.frames(), &times_s, 1).unwrap();
        let summary = simulated.kinetics.summary();
        let agreement = stance_agreement(&simulated.kinetics, figure, &simulated.poses, &times_s, &scene);
        let with_capture = stance_agreement(&simulated.kinetics, figure, walk.frames(), &times_s, &scene);
        eprintln!(
            "02_01 re-simulated ({name}), {} frames, re-anchored at {:?}: {summary:?}; stance agreement with the simulated poses' contacts {agreement:?}, with the capture's {with_capture:?}",
            times_s.len(),
            simulated.reanchored_frames
        );
        assert!((summary.vertical_grf_over_weight_mean - 1.0).abs() < 0.05, "{name}: {summary:?}");
        assert!(agreement.left > 0.7 && agreement.right > 0.7, "{name}: {agreement:?}");
        // A walk: each foot in stance for a good part of the time, and nothing but the feet touching.
        let stance = summary.stance_fraction;
        assert!(stance.left > 0.25 && stance.right > 0.25 && summary.other_contact_fraction == 0.0, "{name}: {summary:?}");
    }
}

#[test]
fn following_a_walk_through_each_frame_shakes_its_feet_less_than_stepping_to_each_pose() {
    let options = ImportOptions { fps: Some(30.0), ..ImportOptions::default() };
    let walk = import(&testdata::fixture("mocap/cmu-asfamc/02/02_01.amc"), &options, |_, _| {}).unwrap().motion;
    let scene = Scene::flat();
    let figure = mocap::with_learned_sole(walk.figure().clone(), std::slice::from_ref(&walk));
    let model = PhysicsModel::new(&figure, &scene, &ResimulationConfig::default().physics(&PhysicsConfig::default())).unwrap();
    let times_s = walk.times_s();
    let [step, linear] = [TargetPath::Step, TargetPath::Linear].map(|target_path| {
        let config = ResimulationConfig { target_path, ..ResimulationConfig::default() };
        let mut workers = ResimulationWorker::pool(&model, config.controller(ControllerConfig::default()), 2).unwrap();
        let simulated = resimulate(&mut workers, &config, walk.frames(), &times_s, 1).unwrap();
        plausibility_of(&figure, &simulated.poses, &times_s, &scene)
    });
    eprintln!("02_01 re-simulated, the target stepped: {step:?}; moved linearly: {linear:?}");
    assert!(linear.jitter_m_per_s3 < 0.8 * step.jitter_m_per_s3, "{step:?} {linear:?}");
    assert!(linear.own_skate_m_per_s < step.own_skate_m_per_s, "{step:?} {linear:?}");
}
