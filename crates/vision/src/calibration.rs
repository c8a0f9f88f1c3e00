//! Calibration files of any supported format, told apart by their names: Bouguet `.cal` (one
//! camera each, named after the file), OpenCV `intri.yml` + `extri.yml` pairs, Qualisys
//! `.qca.txt`, Pose2Sim `.toml` and the project's `.json`. Bouguet and OpenCV files hold no image
//! size: the caller gives one, or reading them is an error (never a silent default).

use crate::{check_unique_names, load_bouguet_cal, load_cameras_json, load_opencv_yaml, load_pose2sim_toml, load_qualisys, Camera, VisionError};
use std::path::{Path, PathBuf};

/// An image size `WIDTHxHEIGHT`, px, within [`body::bounds::image_size`].
pub fn parse_image_size(text: &str, what: &str) -> Result<(u32, u32), String> {
    let (width, height) = text
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .ok_or_else(|| format!("{what} `{}` is not WIDTHxHEIGHT", body::quote::excerpt(text)))?;
    body::bounds::image_size(what, width, height).map_err(|e| e.to_string())?;
    Ok((width, height))
}

/// The cameras of `files`; `size` is the image size of those whose format states none.
pub fn load_calibration(files: &[PathBuf], size: Option<(u32, u32)>) -> Result<Vec<Camera>, VisionError> {
    let needs_size = |file: &Path| {
        size.ok_or_else(|| VisionError::format(file, "this format holds no image size: give it (--size WIDTHxHEIGHT)"))
    };
    let mut cameras: Vec<Camera> = Vec::new();
    let (mut intri, mut extri) = (None, None);
    for file in files {
        let name = file.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        let stem = file.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let yaml = name.ends_with(".yml") || name.ends_with(".yaml");
        if name.ends_with(".cal") {
            let (width, height) = needs_size(file)?;
            cameras.push(load_bouguet_cal(file, &stem, width, height)?);
        } else if name.ends_with(".json") {
            cameras.extend(load_cameras_json(file)?);
        } else if name.ends_with(".qca.txt") {
            cameras.extend(load_qualisys(file)?);
        } else if name.ends_with(".toml") {
            cameras.extend(load_pose2sim_toml(file)?);
        } else if yaml && name.contains("intri") {
            intri = Some(file.as_path());
        } else if yaml && name.contains("extri") {
            extri = Some(file.as_path());
        } else {
            return Err(VisionError::format(file, "not a calibration file (.cal, intri.yml/extri.yml, .qca.txt, .toml or .json)"));
        }
    }
    match (intri, extri) {
        (Some(i), Some(e)) => {
            let (width, height) = needs_size(i)?;
            cameras.extend(load_opencv_yaml(i, e, width, height)?);
        }
        (None, None) => {}
        (Some(i), None) => return Err(VisionError::format(i, "OpenCV intrinsics need their extri.yml too")),
        (None, Some(e)) => return Err(VisionError::format(e, "OpenCV extrinsics need their intri.yml too")),
    }
    check_unique_names(&cameras).map_err(VisionError::Invalid)?;
    Ok(cameras)
}
