//! `dynatrack export`: a motion as BVH (for Blender and other tools) or as joint-track CSV.

use crate::output::{write, Outputs};
use anyhow::Result;
use mocap::{write_bvh, write_tracks, Motion};
use std::path::PathBuf;

/// Options of `dynatrack export`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("format").required(true).multiple(true).args(["bvh", "csv"])))]
pub struct ExportArgs {
    /// The motion (`*.motion.json`).
    motion: PathBuf,
    /// Write BVH (y up, metres) to this file.
    #[arg(long)]
    bvh: Option<PathBuf>,
    /// Write the 15 evaluation markers as joint-track CSV to this file.
    #[arg(long)]
    csv: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: ExportArgs) -> Result<()> {
    let mut outputs = Outputs::new([&args.motion]);
    let bvh = args.bvh.as_deref().map(|path| outputs.file(path)).transpose()?;
    let csv = args.csv.as_deref().map(|path| outputs.file(path)).transpose()?;
    let motion = Motion::load(&args.motion)?;
    if let Some(staging) = &bvh {
        write(staging, write_bvh(&motion).as_bytes())?;
    }
    if let Some(staging) = &csv {
        write(staging, write_tracks(&motion).as_bytes())?;
    }
    outputs.publish()?;
    for path in args.bvh.iter().chain(&args.csv) {
        println!("wrote {}", path.display());
    }
    Ok(())
}
