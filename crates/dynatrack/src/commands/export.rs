//! `dynatrack export`: a motion as BVH (for Blender and other tools) or as joint-track CSV.

use crate::output::write_atomically;
use anyhow::Result;
use mocap::{write_bvh, write_tracks, Motion};
use std::path::PathBuf;

/// Options of `dynatrack export`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("format").required(true).args(["bvh", "csv"])))]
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
    let motion = Motion::load(&args.motion)?;
    if let Some(path) = &args.bvh {
        write_atomically(path, write_bvh(&motion).as_bytes())?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.csv {
        write_atomically(path, write_tracks(&motion).as_bytes())?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
