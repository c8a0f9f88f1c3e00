//! `dynatrack track`: a sequence tracked with a motion prior and a particle filter.

use crate::output::Outputs;
use crate::progress::progress;
use anyhow::{bail, Context, Result};
use body::{bounds, Figure};
use eval::metrics::MeanStd;
use eval::kinetics::KineticsReport;
use control::Kinetics;
use eval::resimulation::resimulated;
use eval::score::{track_and_score, ScoredTrack};
use mocap::{load_motions, ImportOptions};
use std::path::PathBuf;
use track::{ConfigError, Filter, Overrides, Prior, TrackConfig, TrackRequest};
use vision::Sequence;

/// Options of `dynatrack track`.
#[derive(clap::Args)]
pub struct TrackArgs {
    /// The sequence folder (with `sequence.json`).
    sequence: PathBuf,
    /// Motion prior: physics (Algorithm 1), passive (the simulation without motor forces or
    /// training, §4.8), smooth, constvel or mocap (kinematic) [default: physics, or the config
    /// file's].
    #[arg(long, value_enum)]
    prior: Option<Prior>,
    /// Filter: pf (particle filter) or apf (annealed particle filter) [default: the config
    /// file's, else apf with 3 layers for the physics prior with several views, pf otherwise].
    #[arg(long, value_enum)]
    filter: Option<FilterKind>,
    /// Annealing layers of `--filter apf`.
    #[arg(long, default_value_t = 5)]
    layers: usize,
    /// A TOML file of tracker settings (see the README); command-line options override it.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Any tracker setting, as the config file names it (`KEY=VALUE`, repeatable; a dotted key
    /// for a section's: `--set likelihood.keypoint_weight=0` `--set regression.k=6`); over the
    /// config file; `--prior`, `--filter`, `--particles` and `--seed` still win.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Particles (per layer for apf) [default: 250 with several views, 1000 with one].
    #[arg(long)]
    particles: Option<usize>,
    /// Training motions (files or folders) for the mocap and physics priors and the noise.
    #[arg(long, num_args = 1..)]
    train: Vec<PathBuf>,
    /// The skeleton of `.amc` (ASF) or DeepMimic `.txt` (character) training files [default:
    /// found beside each file, as `import` does].
    #[arg(long, alias = "asf")]
    skeleton: Option<PathBuf>,
    /// Initial pose `MOTION.motion.json[:FRAME]` [default: the sequence's ground truth at its first frame].
    #[arg(long)]
    init: Option<String>,
    /// The tracker's figure (JSON) [default: the first training motion's, else the default adult].
    #[arg(long)]
    figure: Option<PathBuf>,
    /// Track with these views only (camera names, comma-separated), e.g. to hold one out and
    /// check the track against its keypoints with `eval --keypoints` [default: all].
    #[arg(long, value_delimiter = ',')]
    views: Vec<String>,
    /// Random seed [default: 1, or the config file's].
    #[arg(long)]
    seed: Option<u64>,
    /// The output track: mean (the particles' weighted mean pose at every frame) or simulated
    /// (the mean re-simulated, the controller following it through the physics from the first
    /// frame, held near it by a residual force on the pelvis and re-anchored to it where the body
    /// still drifts more than 0.1 m: a simulation between re-anchorings; `[resimulation]` in
    /// --config sets both).
    #[arg(long, value_enum, default_value = "mean")]
    estimate: Estimate,
    /// Write an overlay image of every view for every k-th frame (0: none).
    #[arg(long, default_value_t = 10)]
    overlay_every: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// The filters by name; `apf` takes its layers from `--layers`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum FilterKind {
    /// The particle filter.
    Pf,
    /// The annealed particle filter.
    Apf,
}

/// What a track outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Estimate {
    /// The particles' weighted mean pose at every frame.
    Mean,
    /// The mean re-simulated: one physically valid motion between re-anchorings.
    Simulated,
}

/// The request to track with `config` and `training`, the figure of the file `figure` and the
/// start `init` (`MOTION.motion.json[:FRAME]`) when given.
pub fn track_request(config: TrackConfig, training: Vec<mocap::Motion>, figure: Option<&std::path::Path>, init: Option<&str>) -> Result<TrackRequest> {
    Ok(TrackRequest {
        config,
        training,
        figure: figure.map(Figure::load).transpose()?,
        start: init.map(|spec| super::motion_frame(spec).map(|(_, state)| state)).transpose()?,
    })
}

/// A track's output: the estimate written, and the kinetics of the mean re-simulated (written
/// whichever estimate is).
pub struct TrackOutput {
    /// The estimate: the mean, or the mean re-simulated.
    pub outcome: ScoredTrack,
    /// The re-simulation's loads frame by frame.
    pub kinetics: Kinetics,
    /// Their summary.
    pub report: KineticsReport,
    /// With the simulated estimate, how often it was re-anchored to the mean.
    pub reanchors: Option<usize>,
    /// The time the re-simulation took, s.
    pub resimulation_s: f64,
}

/// A tracked mean (`outcome`) made the output `estimate`, with the kinetics of its re-simulation.
pub fn chosen_estimate(outcome: ScoredTrack, config: &TrackConfig, estimate: Estimate) -> Result<TrackOutput> {
    let simulation = resimulated(&outcome, config)?;
    let report = KineticsReport::of(&simulation);
    let reanchors = (estimate == Estimate::Simulated).then_some(simulation.reanchored_frames.len());
    let outcome = match estimate {
        Estimate::Simulated => simulation.scored,
        Estimate::Mean => outcome,
    };
    Ok(TrackOutput { outcome, kinetics: simulation.kinetics, report, reanchors, resimulation_s: simulation.resimulation_s })
}

#[derive(serde::Serialize)]
struct TrackSummary {
    frames: usize,
    seconds: f64,
    frames_per_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    abs_mm: Option<MeanStd>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rel_mm: Option<MeanStd>,
    plausibility: eval::plausibility::Plausibility,
    #[serde(skip_serializing_if = "Option::is_none")]
    truth_plausibility: Option<eval::plausibility::Plausibility>,
    estimate: Estimate,
    /// Frames at which the simulated estimate was re-anchored to the mean (simulated only).
    #[serde(skip_serializing_if = "Option::is_none")]
    reanchors: Option<usize>,
    /// The loads of the mean re-simulated (with either estimate).
    kinetics: KineticsReport,
    /// The figure's joints against the sequence's detected keypoints, px (with keypoints).
    #[serde(skip_serializing_if = "Option::is_none")]
    reprojection_px: Option<vision::Reprojection>,
    quality: QualitySummary,
    timing: track::Timing,
    /// The jumps proposed and accepted.
    jumps: track::Jumps,
    /// The time the mean's re-simulation took (with either estimate; with `simulated` it is part
    /// of `seconds`), s.
    resimulation_s: f64,
    config: TrackConfig,
}

/// The track's quality without ground truth: the median silhouette overlap (IoU) of every view
/// and the runs of frames where it collapsed (`eval::quality`).
#[derive(serde::Serialize)]
struct QualitySummary {
    median_iou: std::collections::BTreeMap<String, f64>,
    collapses: Vec<eval::quality::Collapse>,
}

/// Runs the command.
pub fn run(args: TrackArgs) -> Result<()> {
    let init_file = args.init.as_deref().map(|spec| PathBuf::from(super::motion_path(spec)));
    let inputs = [&args.sequence].into_iter().chain(&args.config).chain(&args.train).chain(&args.skeleton).chain(&args.figure).chain(&init_file);
    let mut outputs = Outputs::new(inputs);
    let out = outputs.folder(&args.out)?;
    let sequence = Sequence::load(&args.sequence)?;
    let sequence = if args.views.is_empty() { sequence } else { sequence.with_views(&args.views)? };
    if let Some(n) = args.particles {
        bounds::count("--particles", n, 1, bounds::MAX_PARTICLES)?;
    }
    bounds::count("--layers", args.layers, 1, bounds::MAX_LAYERS)?;
    let filter = args.filter.map(|kind| match kind {
        FilterKind::Pf => Filter::Pf,
        FilterKind::Apf => Filter::Apf { layers: args.layers },
    });
    let overrides = Overrides { prior: args.prior, filter, particles: args.particles, seed: args.seed };
    let config = settings_from_args(args.config.as_deref(), &args.set, sequence.cameras.len(), sequence.largest_side_px(), overrides)?;
    let training = if args.train.is_empty() { Vec::new() } else { load_motions(&args.train, &ImportOptions { skeleton: args.skeleton.clone(), ..ImportOptions::default() })? };
    let invocation = super::invocation(&args.sequence, &args.train, training.len());
    let request = track_request(config.clone(), training, args.figure.as_deref(), args.init.as_deref())?;
    let bar = progress(sequence.len() as u64, "tracking", args.json);
    let outcome = track_and_score(&sequence, &request, |f| bar.set_position(f as u64))?;
    bar.finish_and_clear();
    // The kinetics are always those of the mean re-simulated, whichever estimate is written.
    let TrackOutput { outcome, kinetics: loads, report: kinetics, reanchors, resimulation_s } = chosen_estimate(outcome, &config, args.estimate)?;
    let overlap = super::write_track(&out, &args.sequence.display().to_string(), &sequence, &outcome, &loads, &config, &invocation, args.overlay_every)?;
    outputs.publish()?;
    let track = &outcome.run.track;

    let summary = TrackSummary {
        frames: track.poses.len(),
        seconds: outcome.run.seconds,
        frames_per_s: outcome.run.frames_per_s(),
        abs_mm: outcome.abs_mm().map(MeanStd::from),
        rel_mm: outcome.rel_mm().map(MeanStd::from),
        plausibility: outcome.plausibility,
        truth_plausibility: outcome.truth_plausibility,
        estimate: args.estimate,
        reanchors,
        kinetics,
        reprojection_px: vision::track_reprojection(&sequence, &outcome.run.figure, &track.poses)?,
        quality: QualitySummary { median_iou: overlap.views.iter().cloned().zip(overlap.medians()).collect(), collapses: overlap.collapses.clone() },
        timing: track.timing,
        jumps: track.jumps,
        resimulation_s,
        config,
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        let errors = summary.abs_mm.as_ref().zip(summary.rel_mm.as_ref());
        println!("{}", super::quality_lines(&format!("tracked {} frames in {:.1} s ({:.1} frames/s)", summary.frames, summary.seconds, summary.frames_per_s), errors, summary.reprojection_px.as_ref(), &summary.plausibility, summary.truth_plausibility.as_ref()));
        if let Some(n) = summary.reanchors {
            println!("simulated estimate: re-anchored to the mean {n} times");
        }
        let k = &summary.kinetics;
        println!(
            "kinetics (the mean re-simulated, {} re-anchorings): vertical ground reaction {:.3} of the body weight on average, peak {:.2}; stance left {:.0} %, right {:.0} %; residual force on the pelvis {:.2} of the body weight and balance torque {:.0} N·m on average",
            k.reanchors,
            k.summary.vertical_grf_over_weight_mean,
            k.summary.vertical_grf_over_weight_peak,
            100.0 * k.summary.stance_fraction.left,
            100.0 * k.summary.stance_fraction.right,
            k.summary.residual_force_over_weight_mean,
            k.summary.balance_torque_nm_mean
        );
        let medians: Vec<String> = summary.quality.median_iou.iter().map(|(view, m)| format!("{view} {m:.2}")).collect();
        println!("median silhouette overlap (IoU): {}", medians.join(", "));
        for collapse in &summary.quality.collapses {
            println!("warning: the track may be lost: {collapse}");
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}

/// The tracker's settings for `sequence`: `text` (TOML, named `settings` in errors) over the
/// defaults, under `overrides` (`TrackConfig::resolve`), with a TOML error on one line.
pub fn resolve_config(text: Option<&str>, settings: &str, sequence: &Sequence, overrides: Overrides) -> Result<TrackConfig> {
    resolve_for(text, settings, sequence.cameras.len(), sequence.largest_side_px(), overrides)
}

/// [`resolve_config`] for `views` views of images at most `largest_side_px` on a side.
fn resolve_for(text: Option<&str>, settings: &str, views: usize, largest_side_px: u32, overrides: Overrides) -> Result<TrackConfig> {
    TrackConfig::resolve(text, views, largest_side_px, overrides).map_err(|e| match e {
        ConfigError::Toml(e) => anyhow::anyhow!("{settings}: {}", toml_error(text.unwrap_or_default(), &e)),
        ConfigError::Bounds(e) => anyhow::anyhow!("{settings}: {e}"),
    })
}

/// The tracker's settings of a command's `--config FILE` and `--set KEY=VALUE`s for `views` views
/// of images at most `largest_side_px` on a side, under `overrides`; errors name the file (and
/// `--set`) they come from.
pub(crate) fn settings_from_args(config: Option<&std::path::Path>, set: &[String], views: usize, largest_side_px: u32, overrides: Overrides) -> Result<TrackConfig> {
    let text = config.map(|path| body::bounds::read_text(path).with_context(|| format!("cannot read {}", path.display()))).transpose()?;
    let text = with_settings(text, set)?;
    let label = match (config, set.is_empty()) {
        (Some(path), true) => path.display().to_string(),
        (Some(path), false) => format!("{} with --set", path.display()),
        (None, false) => "--set".into(),
        (None, true) => "settings".into(),
    };
    resolve_for(text.as_deref(), &label, views, largest_side_px, overrides)
}

/// The config file's text with each `--set KEY=VALUE` applied (the value as TOML, else as a
/// string: `--set prior=smooth`), as TOML text; None when neither is given.
fn with_settings(file: Option<String>, settings: &[String]) -> Result<Option<String>> {
    if settings.is_empty() {
        return Ok(file);
    }
    let mut table: toml::Table = match &file {
        Some(text) => toml::from_str(text).map_err(|e| anyhow::anyhow!("{}", toml_error(text, &e)))?,
        None => toml::Table::new(),
    };
    for setting in settings {
        let quoted = body::quote::excerpt(setting);
        let Some((key, value)) = setting.split_once('=') else { bail!("--set `{quoted}` is not KEY=VALUE") };
        let path: Vec<&str> = key.trim().split('.').collect();
        if path.iter().any(|part| part.is_empty() || !part.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')) {
            bail!("--set `{quoted}`: the key must be a setting's name, its sections joined by dots (e.g. likelihood.downscale)");
        }
        let value = value.trim();
        let parsed = toml::from_str::<toml::Table>(&format!("value = {value}")).ok().and_then(|mut t| t.remove("value")).unwrap_or_else(|| toml::Value::String(value.into()));
        let (last, sections) = path.split_last().expect("a key has a part");
        let mut at = &mut table;
        for section in sections {
            let entry = at.entry(section.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            at = entry.as_table_mut().with_context(|| format!("--set `{quoted}`: `{section}` is a setting, not a section"))?;
        }
        at.insert(last.to_string(), parsed);
    }
    Ok(Some(toml::to_string(&table)?))
}

/// The tracker's settings for a command that runs its priors without images (`replay`,
/// `predict`), as `track` takes them.
#[derive(clap::Args)]
pub struct PriorSettings {
    /// Tracker settings (TOML, as `track --config`): the priors then take their `regression`,
    /// `controller`, `physics` and `learn_sole` (the defaults of a tracker of several views for
    /// what the file leaves out: its regression's fallback, turn carry and posture pull); the
    /// command's own options still win. Without `--config` or `--set`, the paper's regression.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// A setting of `--config`'s, as the file names it (`KEY=VALUE`, repeatable, as `track
    /// --set`: `--set controller.target_path=linear`); over the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl PriorSettings {
    /// The physics prior's settings as a tracker of 4 views of 640×480 images takes them (the
    /// regression's posture pull is a several-view default), or None when neither `--config`
    /// nor `--set` is given.
    pub(crate) fn resolve(&self) -> Result<Option<TrackConfig>> {
        if self.config.is_none() && self.set.is_empty() {
            return Ok(None);
        }
        settings_from_args(self.config.as_deref(), &self.set, 4, 640, Overrides { prior: Some(track::Prior::Physics), ..Overrides::default() }).map(Some)
    }
}

/// A TOML error on one line: the line of the input it points at and the parser's message, with
/// no quoted input.
fn toml_error(text: &str, error: &toml::de::Error) -> String {
    let message = body::quote::parser_message(error.message());
    match error.span() {
        Some(span) => format!("line {}: {message}", text[..span.start.min(text.len())].matches('\n').count() + 1),
        None => message,
    }
}
