//! `dynatrack import`: motion capture (BVH, ASF/AMC, joint-track CSV, C3D markers) fitted to the figure.

use crate::output::{write, Outputs};
use crate::progress::progress;
use anyhow::{bail, Result};
use mocap::{import, FitError, ImportOptions, LengthUnit, UpAxis};
use std::path::PathBuf;

/// Options of `dynatrack import`.
#[derive(clap::Args)]
pub struct ImportArgs {
    /// The motion-capture file: `.bvh`, `.amc`, `.csv` (joint tracks), `.c3d` (markers named as the
    /// figure's) or `.txt` (a DeepMimic motion).
    input: PathBuf,
    /// The skeleton of an `.amc` motion (its ASF) or of a DeepMimic `.txt` motion (its character
    /// file) [default: `<subject>.asf` beside `<subject>_<take>.amc`;
    /// `../characters/humanoid3d.txt` from a DeepMimic motion's folder].
    #[arg(long, alias = "asf")]
    skeleton: Option<PathBuf>,
    /// Resample the fitted motion to this many frames per second.
    #[arg(long)]
    fps: Option<f64>,
    /// The file's up axis [default: y for BVH, ASF/AMC and DeepMimic, z for CSV and C3D].
    #[arg(long, value_parser = ["y", "z"])]
    up: Option<String>,
    /// The file's length unit: m, cm, mm, in or cmu [default: detected from the skeleton's height].
    #[arg(long)]
    units: Option<String>,
    /// A JSON mapping from fitting targets (`lhip`, `lkne`, …, `neck`, `head_top`) to the file's joint names.
    #[arg(long)]
    map: Option<PathBuf>,
    /// The fitted motion (`*.motion.json`).
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct FigureSummary {
    height_m: f64,
    mass_kg: f64,
}

#[derive(serde::Serialize)]
struct ImportSummary {
    frames: usize,
    fps: f64,
    duration_s: f64,
    fit_error_mm: FitError,
    mean_speed_m_s: f64,
    figure: FigureSummary,
    source_height_m: f64,
    metres_per_unit: f64,
    warnings: Vec<String>,
    frames_per_s: f64,
}

/// The import options of `--skeleton`, `--fps`, `--up` (`y` or `z`), `--units` and `--map`,
/// each checked.
pub fn import_options(skeleton: Option<PathBuf>, fps: Option<f64>, up: Option<&str>, units: Option<&str>, map: Option<PathBuf>) -> Result<ImportOptions> {
    let unit = match units {
        None => None,
        Some(name) => match LengthUnit::parse(name) {
            Some(unit) => Some(unit),
            None => bail!("--units `{}` is not one of m, cm, mm, in, cmu", body::quote::excerpt(name)),
        },
    };
    if let Some(fps) = fps {
        body::bounds::positive("--fps", fps, body::bounds::MAX_FPS)?;
    }
    let up = match up {
        None => None,
        Some("y") => Some(UpAxis::Y),
        Some("z") => Some(UpAxis::Z),
        Some(other) => bail!("--up `{}` is not y or z", body::quote::excerpt(other)),
    };
    Ok(ImportOptions { skeleton, fps, up, unit, mapping: map })
}

/// Runs the command.
pub fn run(args: ImportArgs) -> Result<()> {
    let options = import_options(args.skeleton.clone(), args.fps, args.up.as_deref(), args.units.as_deref(), args.map.clone())?;
    let mut outputs = Outputs::new([Some(&args.input), args.skeleton.as_ref(), args.map.as_ref()].into_iter().flatten());
    let out = outputs.file(&args.out)?;
    let bar = progress(0, "fitting", args.json);
    let started = std::time::Instant::now();
    let imported = import(&args.input, &options, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    let motion = &imported.motion;
    write(&out, motion.to_json().as_bytes())?;
    outputs.publish()?;
    let summary = ImportSummary {
        frames: motion.len(),
        fps: motion.fps(),
        duration_s: motion.duration_s(),
        fit_error_mm: imported.fit_error,
        mean_speed_m_s: motion.mean_horizontal_speed_m_s(),
        figure: FigureSummary { height_m: motion.figure().height_m(), mass_kg: motion.figure().mass_kg() },
        source_height_m: imported.source_height_m,
        metres_per_unit: imported.metres_per_unit,
        warnings: imported.warnings.clone(),
        frames_per_s: motion.len() as f64 / seconds.max(1e-9),
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(());
    }
    for warning in &summary.warnings {
        eprintln!("warning: {}: {warning}", args.input.display());
    }
    println!(
        "{}: {} frames at {} fps ({:.2} s), figure {:.2} m / {:.0} kg (skeleton {:.2} m), fit error mean {:.1} mm, p95 {:.1} mm, max {:.1} mm, mean speed {:.2} m/s; fitted {:.0} frames/s",
        args.input.display(),
        summary.frames,
        summary.fps,
        summary.duration_s,
        summary.figure.height_m,
        summary.figure.mass_kg,
        summary.source_height_m,
        summary.fit_error_mm.mean,
        summary.fit_error_mm.p95,
        summary.fit_error_mm.max,
        summary.mean_speed_m_s,
        summary.frames_per_s
    );
    println!("wrote {}", args.out.display());
    Ok(())
}
