//! `dynatrack cameras`: calibration files (Bouguet `.cal`, OpenCV YAML, the project's JSON)
//! converted into the project's camera JSON.

use crate::output::{write, Outputs};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use vision::{cameras_to_json, load_bouguet_cal, load_cameras_json, load_opencv_yaml, Camera};

/// Options of `dynatrack cameras`.
#[derive(clap::Args)]
pub struct CamerasArgs {
    /// Calibration files: `.cal` (one camera each, named after the file), an `intri.yml` and
    /// `extri.yml` pair, or camera `.json` files.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Image size of cameras whose files do not state it, `WIDTHxHEIGHT`.
    #[arg(long, default_value = "640x480")]
    size: String,
    /// The camera JSON to write.
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: CamerasArgs) -> Result<()> {
    let (width, height) = args
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .with_context(|| format!("--size `{}` is not WIDTHxHEIGHT", body::quote::excerpt(&args.size)))?;
    body::bounds::image_size("--size", width, height)?;
    let mut outputs = Outputs::new(&args.files);
    let out = outputs.file(&args.out)?;
    let mut cameras: Vec<Camera> = Vec::new();
    let (mut intri, mut extri) = (None, None);
    for file in &args.files {
        let name = file.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        let stem = file.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name.ends_with(".cal") {
            cameras.push(load_bouguet_cal(file, &stem, width, height)?);
        } else if name.ends_with(".json") {
            cameras.extend(load_cameras_json(file)?);
        } else if name.contains("intri") && (name.ends_with(".yml") || name.ends_with(".yaml")) {
            intri = Some(file.clone());
        } else if name.contains("extri") && (name.ends_with(".yml") || name.ends_with(".yaml")) {
            extri = Some(file.clone());
        } else {
            bail!("{}: not a calibration file (.cal, intri.yml/extri.yml or .json)", file.display());
        }
    }
    match (intri, extri) {
        (Some(i), Some(e)) => cameras.extend(load_opencv_yaml(&i, &e, width, height)?),
        (None, None) => {}
        (Some(i), None) => bail!("{}: OpenCV intrinsics need their extri.yml too", i.display()),
        (None, Some(e)) => bail!("{}: OpenCV extrinsics need their intri.yml too", e.display()),
    }
    vision::check_unique_names(&cameras).map_err(anyhow::Error::msg)?;
    write(&out, cameras_to_json(&cameras).as_bytes())?;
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
