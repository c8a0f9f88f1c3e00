//! Where a track came from: the command line, the program's version, the sequence, the training
//! motions, the figure, the initial pose's source, the scene, the noise the filter ran with and
//! every setting (the resolved `TrackConfig`). A track writes it as `provenance.json`, from which
//! `eval` takes the scene.

use body::Dimensions;
use physics::Scene;
use std::collections::BTreeMap;
use track::{FigureSource, StartSource, TrackConfig, TrackOutcome};

/// What the command that tracked knows and the outcome does not.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Invocation {
    /// The command line, program first.
    pub command_line: Vec<String>,
    /// The program's version (crate version, and `git describe` of its source when known).
    pub version: String,
    /// The sequence folder.
    pub sequence: String,
    /// The training motions' files or folders, as given.
    pub training: Vec<String>,
    /// The number of training motions they held.
    pub training_motions: usize,
}

/// A track's provenance, as `provenance.json` holds it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Provenance {
    /// The command line, the version, the sequence and the training (its fields stand at the
    /// top level of `provenance.json`).
    #[serde(flatten)]
    pub invocation: Invocation,
    /// Where the tracker's figure came from.
    pub figure_source: String,
    /// The tracker's figure's dimensions, m.
    pub figure: Dimensions,
    /// Where the initial state came from.
    pub initial_pose: String,
    /// The scene the track was tracked and scored in.
    pub scene: Scene,
    /// The noise σ of each DOF, by name, per frame at the sequence's nominal rate (m for the
    /// root's translation, rad for the angles), before `noise_scale`: measured on the training
    /// motions (the 95 % quantile of the prior's one-frame prediction errors), or the defaults.
    pub noise_sigma: BTreeMap<&'static str, f64>,
    /// Every tracker setting, resolved.
    pub config: TrackConfig,
}

impl Provenance {
    /// The provenance of the track `run`, tracked by `invocation` with `config`.
    pub fn new(invocation: &Invocation, run: &TrackOutcome, config: &TrackConfig) -> Self {
        let figure_source = match run.figure_source {
            FigureSource::Given => "given (--figure)",
            FigureSource::Keypoints => "fitted to the sequence's keypoints",
            FigureSource::Training => "the first training motion's",
            FigureSource::Default => "the default adult",
        };
        let initial_pose = match run.start_source {
            StartSource::Given => "given (--init)",
            StartSource::GroundTruth => "the sequence's ground truth at its first frame",
            StartSource::Keypoints => "fitted to the keypoints triangulated in the sequence's first frames",
        };
        Provenance {
            invocation: invocation.clone(),
            figure_source: figure_source.into(),
            figure: run.figure.dimensions().clone(),
            initial_pose: if run.start_lift_m > 0.0 { format!("{initial_pose}, raised {:.1} mm out of the scene", run.start_lift_m * 1000.0) } else { initial_pose.into() },
            scene: run.scene.clone(),
            noise_sigma: body::DOF_NAMES.iter().copied().zip(run.sigma).collect(),
            config: config.clone(),
        }
    }
}
