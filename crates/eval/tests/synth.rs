//! A synthetic sequence reads back as a sequence the likelihood can score.

use body::Figure;
use eval::synth::{synthesize, Noise, SynthOptions};
use mocap::Motion;
use vision::{rig, LikelihoodConfig, Sequence, SilhouetteLikelihood};

fn stepping_motion() -> Motion {
    let figure = Figure::default();
    let frames = (0..31)
        .map(|f| {
            let mut q = figure.neutral_pose();
            let phase = f as f64 / 30.0 * std::f64::consts::TAU;
            q[0] = 0.04 * f as f64;
            q[body::skeleton::dof_index("lhip_y").unwrap()] = -0.4 * phase.sin();
            q[body::skeleton::dof_index("rhip_y").unwrap()] = 0.4 * phase.sin();
            q
        })
        .collect();
    Motion::new(figure, 30.0, frames).unwrap()
}

#[test]
fn high_noise_sequence_drops_frames_and_scores_the_truth_best() {
    let motion = stepping_motion();
    let out = std::env::temp_dir().join(format!("dynatrack-synth-{}", std::process::id()));
    let options = SynthOptions { fps: 30.0, shape_jitter: 0.1, noise: Noise::High, seed: 4, scene: "flat".into() };
    let summary = synthesize(&motion, &rig("ring4").unwrap(), &options, &out, |_, _| {}).unwrap();
    assert!(summary.dropped > 0 && summary.frames + summary.dropped == 31, "{summary:?}");
    let sequence = Sequence::load(&out).unwrap();
    assert_eq!(sequence.len(), summary.frames);
    assert!(sequence.times_s.windows(2).any(|w| w[1] - w[0] > 1.5 / 30.0), "no uneven frame times");
    let truth = Motion::load(&sequence.path(sequence.ground_truth.as_ref().unwrap().motion.as_ref().unwrap())).unwrap();
    assert_eq!(truth.len(), 31);
    let likelihood = SilhouetteLikelihood::new(&sequence.cameras, LikelihoodConfig::default());
    let mut scratch = likelihood.scratch();
    let f = 5;
    let observation = sequence.observation(f, likelihood.config().downscale).unwrap();
    let q = truth.pose_at(sequence.times_s[f]);
    let at_truth = likelihood.log_likelihood(truth.figure(), &q, &observation, &mut scratch);
    let mut shifted = q;
    shifted[1] += 0.1;
    let off = likelihood.log_likelihood(truth.figure(), &shifted, &observation, &mut scratch);
    assert!(at_truth > off, "{at_truth} vs {off}");
    std::fs::remove_dir_all(&out).unwrap();
}
