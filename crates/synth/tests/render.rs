//! A synthetic sequence reads back as a sequence the likelihood can score.

use body::Figure;
use synth::{synthesize, Noise, SynthOptions};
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
    let options = SynthOptions { fps: 30.0, shape_jitter: 0.1, noise: Noise::High, seed: 4, scene: "flat".into(), keypoints: None };
    let summary = synthesize(&motion, &rig("ring4").unwrap(), &options, &out, |_, _| {}).unwrap();
    assert!(summary.dropped > 0 && summary.frames + summary.dropped == 31, "{summary:?}");
    let sequence = Sequence::load(&out).unwrap();
    assert_eq!(sequence.len(), summary.frames);
    assert!(sequence.times_s.windows(2).any(|w| w[1] - w[0] > 1.5 / 30.0), "no uneven frame times");
    let truth = Motion::load(&sequence.path(sequence.ground_truth.as_ref().unwrap().motion.as_ref().unwrap())).unwrap();
    assert_eq!(truth.len(), 31);
    let likelihood = SilhouetteLikelihood::new(&sequence.cameras, LikelihoodConfig::default());
    let mut scratch = likelihood.scratch();
    // The truth matches the silhouettes of its own frame time: at several frames (some after a
    // dropped one), moving it 2 cm either way along either horizontal axis (half a frame's
    // travel of this 1.2 m/s motion) scores worse, despite the noise and the jittered shape
    // (measured: by 0.85-4.7 in log-likelihood). Frame times labelled a frame late put the
    // truth 4 cm off its silhouettes, and one of these shifts beats it (a 10 cm shift did not).
    for f in [2, 5, 10, sequence.len() - 1] {
        let observation = likelihood.observe(&sequence.masks(f).unwrap(), None);
        let q = truth.pose_at(sequence.times_s[f]);
        let at_truth = likelihood.log_likelihood(truth.figure(), &q, &observation, &mut scratch);
        for (dof, shift) in [(0, 0.02), (0, -0.02), (1, 0.02), (1, -0.02)] {
            let mut shifted = q;
            shifted[dof] += shift;
            let off = likelihood.log_likelihood(truth.figure(), &shifted, &observation, &mut scratch);
            assert!(at_truth > off, "frame {f}, root dof {dof} moved {shift} m: {at_truth} vs {off}");
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}
