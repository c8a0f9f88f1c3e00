//! `dynatrack predict`: the prediction experiment of the paper's §4.2.

use crate::output::{write, Outputs};
use crate::progress::progress;
use super::track::PriorSettings;
use anyhow::{bail, Result};
use body::bounds;
use body::quote::excerpt;
use experiments::prediction::{markdown, prediction_experiment, svg_plot, PredictionOptions};
use mocap::{load_motions, ImportOptions};
use std::path::PathBuf;

/// Options of `dynatrack predict`.
#[derive(clap::Args)]
pub struct PredictArgs {
    /// Training motions of the exemplar prior (files or folders).
    #[arg(long, num_args = 1.., required = true)]
    train: Vec<PathBuf>,
    /// Test motions whose frames are the starting poses (files or folders).
    #[arg(long, num_args = 1.., required = true)]
    test: Vec<PathBuf>,
    /// Horizons `FIRST:LAST:STEP`, seconds.
    #[arg(long, default_value = "0.05:0.5:0.05")]
    horizons: String,
    /// Noise standard deviations of the noise experiment (at 0.25 s), comma-separated.
    #[arg(long, default_value = "0,0.01,0.02,0.04,0.08")]
    noise_levels: String,
    /// Use every n-th frame (at 60 Hz) of the test motions as a start.
    #[arg(long, default_value_t = 10)]
    stride: usize,
    /// Stand on the sole learned from the training motions instead of the foot boxes' flat
    /// bottoms (as the tracker's `learn_sole = true`).
    #[arg(long)]
    learned_sole: bool,
    #[command(flatten)]
    settings: PriorSettings,
    /// Output folder (results.json, results.md, plots).
    #[arg(long)]
    out: PathBuf,
    /// Print the results as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Largest noise standard deviation of the noise experiment (rad, or m for the root).
const MAX_NOISE_LEVEL: f64 = 1.0;

/// The horizons of `FIRST:LAST:STEP`, s: positive, increasing, at most
/// [`bounds::MAX_HORIZON_S`] and [`bounds::MAX_HORIZONS`] of them.
fn horizons(spec: &str) -> Result<Vec<f64>> {
    let parts: Vec<f64> = spec.split(':').map(str::parse::<f64>).collect::<Result<_, _>>().map_err(|_| anyhow::anyhow!("--horizons `{}` is not FIRST:LAST:STEP", excerpt(spec)))?;
    let [first, last, step] = parts[..] else { bail!("--horizons `{}` is not FIRST:LAST:STEP", excerpt(spec)) };
    bounds::positive("--horizons FIRST", first, bounds::MAX_HORIZON_S)?;
    bounds::within("--horizons LAST", last, first, bounds::MAX_HORIZON_S)?;
    bounds::positive("--horizons STEP", step, bounds::MAX_HORIZON_S)?;
    let count = ((last - first) / step + 1e-9).floor() + 1.0;
    if count > bounds::MAX_HORIZONS as f64 {
        bail!("--horizons `{}` gives {count} horizons, past the bound of {}", excerpt(spec), bounds::MAX_HORIZONS);
    }
    Ok((0..count as usize).map(|k| first + k as f64 * step).collect())
}

/// Runs the command.
pub fn run(args: PredictArgs) -> Result<()> {
    let horizons_s = horizons(&args.horizons)?;
    let noise_levels: Vec<f64> = args.noise_levels.split(',').map(|v| v.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| anyhow::anyhow!("--noise-levels `{}` is not a list of numbers", excerpt(&args.noise_levels)))?;
    bounds::count("--noise-levels (count)", noise_levels.len(), 1, bounds::MAX_HORIZONS)?;
    for level in &noise_levels {
        bounds::within("--noise-levels", *level, 0.0, MAX_NOISE_LEVEL)?;
    }
    bounds::count("--stride", args.stride, 1, bounds::MAX_FRAMES)?;
    let mut outputs = Outputs::new(args.train.iter().chain(&args.test).chain(&args.settings.config));
    let settings = args.settings.resolve()?;
    let out = outputs.folder(&args.out)?;
    let options = ImportOptions::default();
    let training = load_motions(&args.train, &options)?;
    let tests = load_motions(&args.test, &options)?;
    let bar = progress(0, "predicting", args.json);
    let report = prediction_experiment(&training, &tests, &PredictionOptions { horizons_s, noise_levels, start_stride: args.stride, learn_sole: args.learned_sole, settings, ..PredictionOptions::default() }, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    for (name, errors) in &report.priors {
        if !errors.rel_mm.iter().chain(&errors.abs_mm).all(|e| e.is_finite()) {
            bail!("the {name} prior's prediction errors are not numbers: the test motions give no usable starts at some horizon");
        }
    }
    write(&out.join("results.json"), serde_json::to_string_pretty(&report)?.as_bytes())?;
    write(&out.join("results.md"), markdown(&report).as_bytes())?;
    write(&out.join("relative.svg"), svg_plot(&report, false).as_bytes())?;
    write(&out.join("absolute.svg"), svg_plot(&report, true).as_bytes())?;
    outputs.publish()?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", markdown(&report));
        if let (Some(active), Some(constvel)) = (report.priors.get("active"), report.priors.get("constvel")) {
            println!("active vs constant velocity: {:+.0} % relative error over {} starts", 100.0 * (active.rel_mean_mm / constvel.rel_mean_mm - 1.0), report.starts);
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
