//! `dynatrack silhouettes`: foreground masks of raw frames by background subtraction.

use crate::output::Outputs;
use crate::progress::progress;
use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use vision::{subtract_background, BackgroundModel, SubtractionConfig};

/// Options of `dynatrack silhouettes`.
#[derive(clap::Args)]
pub struct SilhouettesArgs {
    /// Folder of frames (PNG or BMP), taken in name order.
    #[arg(long)]
    frames: PathBuf,
    /// An image of the empty background, or `median` for the per-pixel median of the frames.
    #[arg(long, default_value = "median")]
    background: String,
    /// Foreground threshold on the largest per-channel difference, 0-255.
    #[arg(long, default_value_t = SubtractionConfig::default().threshold)]
    threshold: u8,
    /// Folder to write the masks to (PNG, same names).
    #[arg(long)]
    out: PathBuf,
}

/// Runs the command.
pub fn run(args: SilhouettesArgs) -> Result<()> {
    let mut outputs = Outputs::new([args.frames.as_path(), std::path::Path::new(&args.background)]);
    let out = outputs.folder(&args.out)?;
    let mut frames: Vec<PathBuf> = std::fs::read_dir(&args.frames)
        .with_context(|| format!("cannot read {}", args.frames.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref(), Some("png" | "bmp")))
        .collect();
    frames.sort();
    if frames.is_empty() {
        bail!("{}: no PNG or BMP frames", args.frames.display());
    }
    let background = if args.background == "median" { BackgroundModel::Median } else { BackgroundModel::Image(PathBuf::from(&args.background)) };
    let config = SubtractionConfig { threshold: args.threshold, ..SubtractionConfig::default() };
    let masks = subtract_background(&frames, &background, &config)?;
    let bar = progress(masks.len() as u64, "writing masks", false);
    for (frame, mask) in frames.iter().zip(&masks) {
        let name = frame.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        mask.save_png(&out.join(format!("{name}.png")))?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    outputs.publish()?;
    println!("wrote {} masks to {}", masks.len(), args.out.display());
    Ok(())
}
