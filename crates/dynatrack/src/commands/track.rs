//! `dynatrack track`: a sequence tracked with a motion prior and a particle filter.

use crate::output::{progress, write_atomically};
use anyhow::{bail, Context, Result};
use body::Figure;
use control::{ExemplarDatabase, RegressionConfig};
use eval::metrics::{marker_errors_mm, mean_std};
use mocap::{load_motions, write_bvh, write_tracks_at, ImportOptions, Motion};
use physics::{Scene, State};
use std::path::{Path, PathBuf};
use track::{default_sigma, sigma_from_training, Filter, Prior, TrackConfig, Tracker};
use vision::Sequence;

/// Options of `dynatrack track`.
#[derive(clap::Args)]
pub struct TrackArgs {
    /// The sequence folder (with `sequence.json`).
    sequence: PathBuf,
    /// Motion prior.
    #[arg(long, default_value = "physics", value_parser = ["physics", "smooth", "constvel", "mocap"])]
    prior: String,
    /// Filter: pf (particle filter) or apf (annealed particle filter).
    #[arg(long, default_value = "pf", value_parser = ["pf", "apf"])]
    filter: String,
    /// Annealing layers of the apf filter.
    #[arg(long, default_value_t = 5)]
    layers: usize,
    /// Particles (per layer for apf) [default: 250 with several views, 1000 with one].
    #[arg(long)]
    particles: Option<usize>,
    /// Training motions (files or folders) for the mocap and physics priors and the noise.
    #[arg(long, num_args = 1..)]
    train: Vec<PathBuf>,
    /// The ASF skeleton of `.amc` training files [default: beside each file].
    #[arg(long)]
    asf: Option<PathBuf>,
    /// Initial pose `MOTION.motion.json[:FRAME]` [default: the sequence's ground truth at its first frame].
    #[arg(long)]
    init: Option<String>,
    /// The tracker's figure (JSON) [default: the first training motion's, else the default adult].
    #[arg(long)]
    figure: Option<PathBuf>,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct Stat {
    mean: f64,
    std: f64,
}

#[derive(serde::Serialize)]
struct TrackSummary {
    frames: usize,
    seconds: f64,
    frames_per_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    abs_mm: Option<Stat>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rel_mm: Option<Stat>,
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
}

fn scene_of(sequence: &Sequence) -> Result<Scene> {
    match &sequence.scene {
        None => Ok(Scene::flat()),
        Some(serde_json::Value::String(name)) => Ok(Scene::resolve(name)?),
        Some(value) => serde_json::from_value(value.clone()).with_context(|| format!("{}: field `scene`", sequence.dir.join("sequence.json").display())),
    }
}

fn initial_state(args: &TrackArgs, sequence: &Sequence) -> Result<State> {
    let (motion, time) = if let Some(init) = &args.init {
        let (path, frame) = match init.rsplit_once(':') {
            Some((p, f)) if !f.is_empty() && f.chars().all(|c| c.is_ascii_digit()) => (p, f.parse::<usize>()?),
            _ => (init.as_str(), 0),
        };
        let motion = Motion::load(Path::new(path))?;
        if frame >= motion.len() {
            bail!("{path}: frame {frame} is past the last frame ({})", motion.len() - 1);
        }
        let t = frame as f64 / motion.fps();
        (motion, t)
    } else {
        let Some(truth) = sequence.ground_truth.as_ref().and_then(|g| g.motion.as_ref()) else {
            bail!("{}: no initialization: pass --init MOTION[:FRAME] or give the sequence a ground-truth motion", args.sequence.display());
        };
        (Motion::load(&sequence.path(truth))?, sequence.times_s[0])
    };
    let frame = ((time * motion.fps()).round() as usize).min(motion.len() - 1);
    Ok(State { q: motion.pose_at(time), qdot: motion.velocity(frame) })
}

/// Runs the command.
pub fn run(args: TrackArgs) -> Result<()> {
    let sequence = Sequence::load(&args.sequence)?;
    let scene = scene_of(&sequence)?;
    let prior = match args.prior.as_str() {
        "smooth" => Prior::Smooth,
        "constvel" => Prior::ConstVel,
        "mocap" => Prior::Mocap,
        _ => Prior::Physics,
    };
    let filter = if args.filter == "apf" { Filter::Apf { layers: args.layers } } else { Filter::Pf };
    let mut config = TrackConfig::new(prior, filter, sequence.cameras.len());
    config.seed = args.seed;
    if let Some(n) = args.particles {
        config.particles = n;
    }
    let start = initial_state(&args, &sequence)?;
    let training = if args.train.is_empty() { Vec::new() } else { load_motions(&args.train, &ImportOptions { asf: args.asf.clone(), ..ImportOptions::default() })? };
    let figure = match (&args.figure, training.first()) {
        (Some(path), _) => Figure::load(path)?,
        (None, Some(motion)) => motion.figure().clone(),
        (None, None) => Figure::default(),
    };
    let nominal = {
        let mut gaps: Vec<f64> = sequence.times_s.windows(2).map(|w| w[1] - w[0]).collect();
        gaps.sort_by(|a, b| a.total_cmp(b));
        gaps.get(gaps.len() / 2).copied().unwrap_or(1.0 / 30.0)
    };
    let database = if training.is_empty() { None } else { Some(ExemplarDatabase::build(&training, nominal, RegressionConfig::default())?) };
    let sigma = if training.is_empty() {
        let scale = (nominal * 30.0).sqrt();
        default_sigma().map(|s| s * scale)
    } else {
        sigma_from_training(prior, &training, nominal, database.as_ref())
    };
    let tracker = Tracker::new(&sequence, &figure, &scene, config.clone(), database.as_ref(), sigma)?;
    let bar = progress(sequence.len() as u64, "tracking", args.json);
    let started = std::time::Instant::now();
    let track = tracker.run(start, |f| bar.set_position(f as u64))?;
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();

    let truth = match sequence.ground_truth.as_ref().and_then(|g| g.motion.as_ref()) {
        Some(path) => Some(Motion::load(&sequence.path(path))?),
        None => None,
    };
    let metrics = truth.as_ref().map(|truth| {
        let (abs, rel): (Vec<f64>, Vec<f64>) =
            track.poses.iter().zip(&track.times_s).map(|(q, &t)| marker_errors_mm(&figure, q, truth.figure(), &truth.pose_at(t))).unzip();
        let ((am, asd), (rm, rsd)) = (mean_std(&abs), mean_std(&rel));
        Metrics { times_s: track.times_s.clone(), abs_mm: abs, rel_mm: rel, abs_mean_mm: am, abs_std_mm: asd, rel_mean_mm: rm, rel_std_mm: rsd }
    });

    // Outputs go to a staging folder renamed at the end: nothing half-written.
    let staging = args.out.with_extension("partial");
    std::fs::create_dir_all(&staging).with_context(|| format!("cannot create {}", staging.display()))?;
    let motion = Motion::new(figure.clone(), 1.0 / nominal, track.poses.clone())?;
    write_atomically(&staging.join("track.motion.json"), motion.to_json().as_bytes())?;
    write_atomically(&staging.join("track.bvh"), write_bvh(&motion).as_bytes())?;
    write_atomically(&staging.join("track.joints.csv"), write_tracks_at(&figure, &track.poses, &track.times_s).as_bytes())?;
    if let Some(m) = &metrics {
        write_atomically(&staging.join("metrics.json"), serde_json::to_string_pretty(m)?.as_bytes())?;
    }
    if args.out.exists() {
        std::fs::remove_dir_all(&args.out).with_context(|| format!("cannot replace {}", args.out.display()))?;
    }
    std::fs::rename(&staging, &args.out).with_context(|| format!("cannot write {}", args.out.display()))?;

    let summary = TrackSummary {
        frames: track.poses.len(),
        seconds,
        frames_per_s: track.poses.len() as f64 / seconds.max(1e-9),
        abs_mm: metrics.as_ref().map(|m| Stat { mean: m.abs_mean_mm, std: m.abs_std_mm }),
        rel_mm: metrics.as_ref().map(|m| Stat { mean: m.rel_mean_mm, std: m.rel_std_mm }),
        timing: track.timing,
        config,
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!("tracked {} frames in {:.1} s ({:.1} frames/s)", summary.frames, seconds, summary.frames_per_s);
        if let (Some(a), Some(r)) = (&summary.abs_mm, &summary.rel_mm) {
            print!(": error {:.1} ± {:.1} mm absolute, {:.1} ± {:.1} mm pelvis-relative", a.mean, a.std, r.mean, r.std);
        }
        println!("\nwrote {}", args.out.display());
    }
    Ok(())
}
