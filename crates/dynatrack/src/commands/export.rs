//! `dynatrack export`: a motion as BVH (for Blender and other tools), joint-track CSV, OpenSim's
//! `.trc` markers and `.mot` joint angles, or C3D markers.

use crate::output::{write, Outputs};
use anyhow::Result;
use mocap::{write_bvh, write_c3d, write_mot, write_tracks, write_trc, Motion, Tracks};
use std::path::{Path, PathBuf};

/// Options of `dynatrack export`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("format").required(true).multiple(true).args(["bvh", "csv", "trc", "mot", "c3d"])))]
pub struct ExportArgs {
    /// The motion (`*.motion.json`).
    motion: PathBuf,
    /// Write BVH (y up, metres) to this file.
    #[arg(long)]
    bvh: Option<PathBuf>,
    /// Write the 15 evaluation markers as joint-track CSV to this file.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Write every marker as OpenSim TRC (y up, mm) to this file.
    #[arg(long)]
    trc: Option<PathBuf>,
    /// Write the joint angles as an OpenSim `.mot` (degrees; root translations in metres) to this file.
    #[arg(long)]
    mot: Option<PathBuf>,
    /// Write every marker as C3D (z up, mm) to this file.
    #[arg(long)]
    c3d: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: ExportArgs) -> Result<()> {
    let mut outputs = Outputs::new([&args.motion]);
    let targets: Vec<&PathBuf> = [&args.bvh, &args.csv, &args.trc, &args.mot, &args.c3d].into_iter().flatten().collect();
    let staged: Vec<Option<PathBuf>> = [&args.bvh, &args.csv, &args.trc, &args.mot, &args.c3d].into_iter().map(|t| t.as_deref().map(|path| outputs.file(path)).transpose()).collect::<Result<_>>()?;
    let motion = Motion::load(&args.motion)?;
    let [bvh, csv, trc, mot, c3d] = <[Option<PathBuf>; 5]>::try_from(staged).map_err(|_| anyhow::anyhow!("five formats"))?;
    if let Some(staging) = &bvh {
        write(staging, write_bvh(&motion).as_bytes())?;
    }
    if let Some(staging) = &csv {
        write(staging, write_tracks(&motion).as_bytes())?;
    }
    if let (Some(staging), Some(target)) = (&trc, &args.trc) {
        write(staging, write_trc(&Tracks::of_motion(&motion), &file_name(target)).as_bytes())?;
    }
    if let Some(staging) = &mot {
        write(staging, write_mot(motion.frames(), &motion.times_s(), &file_name(&args.motion)).as_bytes())?;
    }
    if let Some(staging) = &c3d {
        write(staging, &write_c3d(&Tracks::of_motion(&motion))?)?;
    }
    outputs.publish()?;
    for path in targets {
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// The last component of a path, for the names that TRC and `.mot` headers carry.
fn file_name(path: &Path) -> String {
    path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}
