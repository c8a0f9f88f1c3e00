//! `dynatrack track`: a sequence tracked with a motion prior and a particle filter.

use crate::output::{write, Outputs};
use crate::progress::progress;
use anyhow::{Context, Result};
use body::{bounds, Figure};
use eval::metrics::{mean_std, MeanStd};
use eval::tracking::{track_sequence, TrackOutcome, TrackRequest};
use mocap::{load_motions, write_bvh, write_mot, write_tracks_at, write_trc, ImportOptions, Motion, Tracks};
use std::path::PathBuf;
use track::{Filter, Prior, TrackConfig};
use vision::Sequence;

/// Options of `dynatrack track`.
#[derive(clap::Args)]
pub struct TrackArgs {
    /// The sequence folder (with `sequence.json`).
    sequence: PathBuf,
    /// Motion prior: physics (Algorithm 1), passive (the simulation without motor forces or
    /// training, §4.8), smooth, constvel or mocap (kinematic) [default: physics, or the config
    /// file's].
    #[arg(long, value_parser = Prior::NAMES)]
    prior: Option<String>,
    /// Filter: pf (particle filter) or apf (annealed particle filter) [default: pf, or the config file's].
    #[arg(long, value_parser = ["pf", "apf"])]
    filter: Option<String>,
    /// Annealing layers of the apf filter.
    #[arg(long, default_value_t = 5)]
    layers: usize,
    /// A TOML file of tracker settings (see the README); command-line options override it.
    #[arg(long)]
    config: Option<PathBuf>,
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
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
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
    /// The figure's joints against the sequence's detected keypoints, px (with keypoints).
    #[serde(skip_serializing_if = "Option::is_none")]
    reprojection_px: Option<vision::Reprojection>,
    timing: track::Timing,
    config: TrackConfig,
}

#[derive(serde::Serialize)]
struct Metrics {
    times_s: Vec<f64>,
    abs_mm: Vec<f64>,
    rel_mm: Vec<f64>,
    abs_mean_mm: f64,
    abs_std_mm: f64,
    rel_mean_mm: f64,
    rel_std_mm: f64,
    plausibility: eval::plausibility::Plausibility,
}

/// Runs the command.
pub fn run(args: TrackArgs) -> Result<()> {
    let init_file = args.init.as_deref().map(|spec| PathBuf::from(super::motion_path(spec)));
    let inputs = [&args.sequence].into_iter().chain(&args.config).chain(&args.train).chain(&args.skeleton).chain(&args.figure).chain(&init_file);
    let mut outputs = Outputs::new(inputs);
    let out = outputs.folder(&args.out)?;
    let sequence = Sequence::load(&args.sequence)?;
    let mut config = match &args.config {
        Some(path) => {
            let text = body::bounds::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
            toml::from_str::<TrackConfig>(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), toml_error(&text, &e)))?
        }
        None => TrackConfig::new(Prior::Physics, Filter::Pf, sequence.cameras.len()),
    };
    if let Some(prior) = &args.prior {
        config.prior = Prior::from_name(prior).ok_or_else(|| anyhow::anyhow!("--prior {prior}: not one of {}", Prior::NAMES.join(", ")))?;
    }
    match args.filter.as_deref() {
        Some("apf") => config.filter = Filter::Apf { layers: args.layers },
        Some(_) => config.filter = Filter::Pf,
        None => {}
    }
    config.seed = args.seed;
    if let Some(n) = args.particles {
        config.particles = bounds::count("--particles", n, 1, bounds::MAX_PARTICLES)?;
    }
    bounds::count("--layers", args.layers, 1, bounds::MAX_LAYERS)?;
    config.validate().map_err(|e| anyhow::anyhow!("{}: {e}", args.config.as_deref().map_or("settings".into(), |p| p.display().to_string())))?;
    let training = if args.train.is_empty() { Vec::new() } else { load_motions(&args.train, &ImportOptions { skeleton: args.skeleton.clone(), ..ImportOptions::default() })? };
    let request = TrackRequest {
        config: config.clone(),
        training,
        figure: args.figure.as_deref().map(Figure::load).transpose()?,
        start: args.init.as_deref().map(|spec| super::motion_frame(spec).map(|(_, state)| state)).transpose()?,
    };
    let bar = progress(sequence.len() as u64, "tracking", args.json);
    let outcome = track_sequence(&sequence, &request, |f| bar.set_position(f as u64))?;
    bar.finish_and_clear();
    write_track_outputs(&out, &args.sequence.display().to_string(), &sequence, &outcome, &config, args.overlay_every)?;
    outputs.publish()?;
    let track = &outcome.track;

    let summary = TrackSummary {
        frames: track.poses.len(),
        seconds: outcome.seconds,
        frames_per_s: outcome.frames_per_s(),
        abs_mm: outcome.abs_mm().map(MeanStd::from),
        rel_mm: outcome.rel_mm().map(MeanStd::from),
        plausibility: outcome.plausibility,
        reprojection_px: vision::track_reprojection(&sequence, &outcome.figure, &track.poses)?,
        timing: track.timing,
        config,
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!("tracked {} frames in {:.1} s ({:.1} frames/s)", summary.frames, summary.seconds, summary.frames_per_s);
        if let (Some(a), Some(r)) = (&summary.abs_mm, &summary.rel_mm) {
            print!(": error {:.1} ± {:.1} mm absolute, {:.1} ± {:.1} mm pelvis-relative", a.mean, a.std, r.mean, r.std);
        }
        if let Some(r) = &summary.reprojection_px {
            let views: Vec<String> = r.views.iter().map(|v| format!("{} {:.1}/{:.1}", v.camera, v.mean, v.p95)).collect();
            print!("\nreprojection against the keypoints: mean {:.1} px, 95th percentile {:.1} px ({})", r.mean, r.p95, views.join(", "));
        }
        let p = &summary.plausibility;
        println!(
            "\nplausibility: penetration {:.1} mm, floating {:.1} mm, foot skate {:.1} mm/frame, jitter {:.2} mm/frame³\nwrote {}",
            p.penetration_mm, p.float_mm, p.skate_mm_per_frame, p.jitter, args.out.display()
        );
    }
    Ok(())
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

/// Writes a track's outputs into the folder `dir` (a staging folder of [`Outputs`], or one
/// inside it): the motion, BVH, joint-track CSV, OpenSim's `track.trc` markers and `track.mot`
/// joint angles, `metrics.json` with ground truth, overlays of every `overlay_every`-th frame
/// (0: none) and `report.html` titled `title`.
pub fn write_track_outputs(dir: &std::path::Path, title: &str, sequence: &Sequence, outcome: &TrackOutcome, config: &TrackConfig, overlay_every: usize) -> Result<()> {
    let (track, figure) = (&outcome.track, &outcome.figure);
    let metrics = outcome.errors_mm.as_ref().map(|(abs, rel)| {
        let ((am, asd), (rm, rsd)) = (mean_std(abs), mean_std(rel));
        Metrics {
            times_s: track.times_s.clone(),
            abs_mm: abs.clone(),
            rel_mm: rel.clone(),
            abs_mean_mm: am,
            abs_std_mm: asd,
            rel_mean_mm: rm,
            rel_std_mm: rsd,
            plausibility: outcome.plausibility,
        }
    });

    let motion = Motion::new(figure.clone(), 1.0 / sequence.nominal_frame_s(), track.poses.clone())?;
    write(&dir.join("track.motion.json"), motion.to_json().as_bytes())?;
    write(&dir.join("track.bvh"), write_bvh(&motion).as_bytes())?;
    write(&dir.join("track.joints.csv"), write_tracks_at(figure, &track.poses, &track.times_s).as_bytes())?;
    let markers = Tracks::of_poses(figure, &track.poses, &track.times_s);
    write(&dir.join("track.trc"), write_trc(&markers, "track.trc").as_bytes())?;
    write(&dir.join("track.mot"), write_mot(&track.poses, &track.times_s, "track").as_bytes())?;
    if let Some(m) = &metrics {
        write(&dir.join("metrics.json"), serde_json::to_string_pretty(m)?.as_bytes())?;
    }
    let mut overlays = Vec::new();
    if overlay_every > 0 {
        std::fs::create_dir_all(dir.join("overlays"))?;
        let mut raster = vision::RasterScratch::default();
        for f in (0..sequence.len()).step_by(overlay_every) {
            let frames = figure.forward(&track.poses[f]);
            for (mask, camera) in sequence.masks(f)?.iter().zip(&sequence.cameras) {
                let mut model = vision::Mask::new(camera.width, camera.height);
                vision::render_silhouette(figure, &frames, camera, &mut model, &mut raster);
                let name = format!("overlays/{}_{f:06}.png", camera.name);
                let path = dir.join(&name);
                mask.overlay(&model).save(&path).with_context(|| format!("cannot write {}", path.display()))?;
                overlays.push(name);
            }
        }
    }
    let config_json = serde_json::to_string_pretty(config)?;
    let report = eval::report::html_report(&eval::report::ReportInput {
        title,
        times_s: &track.times_s,
        errors_mm: outcome.errors_mm.as_ref().map(|(a, r)| (a.as_slice(), r.as_slice())),
        plausibility: &outcome.plausibility,
        frames_per_s: outcome.frames_per_s(),
        config_json: &config_json,
        overlays: &overlays,
    });
    write(&dir.join("report.html"), report.as_bytes())?;
    Ok(())
}
