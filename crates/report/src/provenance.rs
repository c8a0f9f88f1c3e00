//! Where a track came from: the command line, the program's version, the sequence, the training
//! motions, the figure, the initial pose's source, the scene and every setting (the resolved
//! `TrackConfig`). A track writes it as `provenance.json`, from which `eval` takes the scene.

use body::Dimensions;
use physics::Scene;
use track::{FigureSource, StartSource, TrackConfig};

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
    /// Every tracker setting, resolved.
    pub config: TrackConfig,
}

impl Provenance {
    /// The provenance of a track tracked by `invocation` in `scene` with `config`, its figure
    /// `figure` from `figure_source` and its start from `start_source`.
    pub fn new(invocation: &Invocation, figure: &body::Figure, figure_source: FigureSource, start_source: StartSource, scene: &Scene, config: &TrackConfig) -> Self {
        let figure_source = match figure_source {
            FigureSource::Given => "given (--figure)",
            FigureSource::Keypoints => "fitted to the sequence's keypoints",
            FigureSource::Training => "the first training motion's",
            FigureSource::Default => "the default adult",
        };
        let initial_pose = match start_source {
            StartSource::Given => "given (--init)",
            StartSource::GroundTruth => "the sequence's ground truth at its first frame",
            StartSource::Keypoints => "fitted to the keypoints triangulated in the sequence's first frames",
        };
        Provenance {
            invocation: invocation.clone(),
            figure_source: figure_source.into(),
            figure: figure.dimensions().clone(),
            initial_pose: initial_pose.into(),
            scene: scene.clone(),
            config: config.clone(),
        }
    }
}
