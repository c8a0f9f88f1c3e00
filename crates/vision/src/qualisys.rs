//! Qualisys calibration files (`.qca.txt`, XML), read with Pose2Sim's conventions
//! (`Pose2Sim/calibration.py`, `calib_qca_fun`):
//!
//! - `fov_video` gives the image: `left..=right` × `top..=bottom` pixels;
//! - `intrinsic` is in sensor units of 1/64 px: `fx = focalLengthU / 64`,
//!   `cx = centerPointU / 64 − left` (and so for v); the distortion coefficients are divided by
//!   64 as well, as Pose2Sim does (radial 1-3, tangential 1-2; Qualisys's tangential 1 is p1);
//! - `transform` holds the rotation `r11..r33` (rows: world axes in the camera's Qualisys frame)
//!   and the camera centre `x, y, z` in millimetres; the Qualisys camera looks down its −z
//!   with y up, so a half turn about x makes it OpenCV's (z forward, y down).
//!
//! Only video cameras (`model` "none", "Miqus Video", "Miqus Video UnderWater") are read, in the
//! file's order, named by their `serial`. The world stays Qualisys's: z up, metres here.

use crate::{Camera, VisionError};
use body::quote::excerpt;
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// Qualisys sensor units per pixel.
const SENSOR_UNITS_PER_PIXEL: f64 = 64.0;

/// Camera models whose frames are video (marker-only cameras are skipped).
const VIDEO_MODELS: [&str; 3] = ["none", "Miqus Video", "Miqus Video UnderWater"];

/// Reads the video cameras of a Qualisys `.qca.txt` calibration.
pub fn load_qualisys(path: &Path) -> Result<Vec<Camera>, VisionError> {
    let text = body::bounds::read_text(path).map_err(|e| VisionError::io(path, e))?;
    let document = roxmltree::Document::parse(&text).map_err(|e| VisionError::format(path, format!("not Qualisys XML: {e}")))?;
    let mut cameras = Vec::new();
    for node in document.descendants().filter(|n| n.has_tag_name("camera") && n.parent().is_some_and(|p| p.has_tag_name("cameras"))) {
        if !node.attribute("model").is_some_and(|m| VIDEO_MODELS.contains(&m)) {
            continue;
        }
        let name = node.attribute("serial").unwrap_or_default().to_string();
        let camera = read_camera(&node, &name).map_err(|e| VisionError::format(path, format!("camera `{}`: {e}", excerpt(&name))))?;
        camera.validate().map_err(|e| VisionError::format(path, e))?;
        cameras.push(camera);
    }
    if cameras.is_empty() {
        return Err(VisionError::format(path, "no video camera (`<cameras><camera model=\"none\" …>`)"));
    }
    crate::check_unique_names(&cameras).map_err(|e| VisionError::format(path, e))?;
    Ok(cameras)
}

/// One `<camera>` element.
fn read_camera(node: &roxmltree::Node, name: &str) -> Result<Camera, String> {
    let child = |tag: &str| node.children().find(|c| c.has_tag_name(tag)).ok_or_else(|| format!("no `<{tag}>`"));
    let number = |element: &roxmltree::Node, key: &str| -> Result<f64, String> {
        let tag = element.tag_name().name();
        let value = element.attribute(key).ok_or_else(|| format!("`<{tag}>` has no `{key}`"))?;
        value.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("`<{tag} {key}>` = `{}` is not a number", excerpt(value)))
    };
    let fov = child("fov_video")?;
    let (left, right, top, bottom) = (number(&fov, "left")?, number(&fov, "right")?, number(&fov, "top")?, number(&fov, "bottom")?);
    let size = |low: f64, high: f64| -> Result<u32, String> {
        let pixels = high - low + 1.0;
        (pixels >= 1.0 && pixels <= u32::MAX as f64 && pixels.fract() == 0.0).then_some(pixels as u32).ok_or_else(|| format!("`<fov_video>` spans {pixels} pixels"))
    };
    let intrinsic = child("intrinsic")?;
    let sensor = |key: &str| number(&intrinsic, key).map(|v| v / SENSOR_UNITS_PER_PIXEL);
    let transform = child("transform")?;
    let mut rows = [0.0; 9];
    for (slot, key) in rows.iter_mut().zip(["r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"]) {
        *slot = number(&transform, key)?;
    }
    let centre_mm = Vector3::new(number(&transform, "x")?, number(&transform, "y")?, number(&transform, "z")?);
    let half_turn_about_x = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    let rotation = half_turn_about_x * Matrix3::from_row_slice(&rows);
    Ok(Camera {
        name: name.to_string(),
        width: size(left, right)?,
        height: size(top, bottom)?,
        fx: sensor("focalLengthU")?,
        fy: sensor("focalLengthV")?,
        cx: sensor("centerPointU")? - left,
        cy: sensor("centerPointV")? - top,
        skew: 0.0,
        dist: [sensor("radialDistortion1")?, sensor("radialDistortion2")?, sensor("tangentalDistortion1")?, sensor("tangentalDistortion2")?, sensor("radialDistortion3")?],
        translation: -(rotation * centre_mm) / 1000.0,
        rotation,
    })
}
