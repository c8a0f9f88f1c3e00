//! `dynatrack cameras`: calibration files (Bouguet `.cal`, OpenCV YAML, Qualisys `.qca.txt`,
//! Pose2Sim `.toml`, the project's JSON) converted into the project's camera JSON, or into a
//! Pose2Sim `Calib.toml`.

use crate::output::{write, Outputs};
use anyhow::Result;
use std::path::PathBuf;
use vision::{cameras_to_json, cameras_to_pose2sim_toml, load_calibration, parse_image_size};

/// Options of `dynatrack cameras`.
#[derive(clap::Args)]
pub struct CamerasArgs {
    /// Calibration files: `.cal` (one camera each, named after the file), an `intri.yml` and
    /// `extri.yml` pair, a Qualisys `.qca.txt`, a Pose2Sim `.toml`, or camera `.json` files.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Image size, `WIDTHxHEIGHT`, of the cameras whose files do not state it (`.cal`, YAML):
    /// required for those.
    #[arg(long)]
    size: Option<String>,
    /// The file to write: the project's camera JSON, or a Pose2Sim calibration when it ends in `.toml`.
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: CamerasArgs) -> Result<()> {
    let size = args.size.as_deref().map(|s| parse_image_size(s, "--size")).transpose().map_err(anyhow::Error::msg)?;
    let mut outputs = Outputs::new(&args.files);
    let out = outputs.file(&args.out)?;
    let cameras = load_calibration(&args.files, size)?;
    let toml = args.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let text = if toml { cameras_to_pose2sim_toml(&cameras) } else { cameras_to_json(&cameras) };
    write(&out, text.as_bytes())?;
    outputs.publish()?;
    if args.json {
        let names: Vec<&str> = cameras.iter().map(|c| c.name.as_str()).collect();
        println!("{}", serde_json::json!({ "cameras": names.len(), "names": names }));
    } else {
        for c in &cameras {
            let centre = c.center();
            println!("{}: {}x{}, f = ({:.1}, {:.1}) px, centre at ({:.3}, {:.3}, {:.3}) m", c.name, c.width, c.height, c.fx, c.fy, centre.x, centre.y, centre.z);
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
