//! The resource bounds of the whole project, stated once: every input that sets a count, a
//! rate, a duration, a size or a nesting depth is checked against these before any work starts,
//! so that no input can make a command allocate without end, run for hours or overflow its stack.
//! A value outside its bound is an [`OutOfBounds`] error that names the input and the limit.
//! README.md's table of bounds lists the same numbers.

use crate::quote::{excerpt, number};

/// Frames of any motion, sequence or simulation (a day at 10 Hz, 4.6 hours at 60 Hz).
pub const MAX_FRAMES: usize = 1_000_000;
/// Frame rate of any motion, video or simulation output, frames per second.
pub const MAX_FPS: f64 = 1000.0;
/// Duration of any simulation or replay, s (one hour).
pub const MAX_SECONDS: f64 = 3600.0;
/// Particles of a filter (per annealing layer).
pub const MAX_PARTICLES: usize = 100_000;
/// Annealing layers of the annealed particle filter.
pub const MAX_LAYERS: usize = 100;
/// Seeds of a benchmark (per sequence and method).
pub const MAX_SEEDS: usize = 1000;
/// Width or height of a camera image or mask, pixels.
pub const MAX_IMAGE_SIDE_PX: u32 = 16_384;
/// Pixels of one camera image or mask (a 64-megapixel image).
pub const MAX_IMAGE_PIXELS: u64 = 64 << 20;
/// Downscale factor of the likelihood's working resolution.
pub const MAX_DOWNSCALE: u32 = 16;
/// Horizons of the prediction experiment.
pub const MAX_HORIZONS: usize = 1000;
/// The longest prediction horizon, s.
pub const MAX_HORIZON_S: f64 = 10.0;
/// Joints of a motion-capture skeleton (BVH, ASF, DeepMimic).
pub const MAX_JOINTS: usize = 100_000;
/// Nesting depth of a motion-capture hierarchy (BVH `JOINT` inside `JOINT`, ASF hierarchy).
pub const MAX_NESTING: usize = 10_000;
/// Largest magnitude of a pose value (a root translation in m, an angle in rad): past it a
/// motion is garbage and its arithmetic loses all precision.
pub const MAX_POSE_VALUE: f64 = 1e4;
/// Largest magnitude of a coordinate or angle in a motion-capture file, in the file's own
/// units (10 km in millimetres).
pub const MAX_COORDINATE: f64 = 1e7;
/// Largest magnitude of a scene coordinate or extent, m.
pub const MAX_SCENE_M: f64 = 1e4;
/// Smallest half extent of a scene box, m (MuJoCo rejects degenerate geometry).
pub const MIN_BOX_HALF_EXTENT_M: f64 = 1e-4;
/// Boxes of a scene.
pub const MAX_SCENE_BOXES: usize = 10_000;
/// Size of any text input (motion capture, JSON, CSV, TOML, calibration), bytes.
pub const MAX_TEXT_FILE_BYTES: u64 = 1 << 30;

/// A value outside its bound.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{what} = {value} is out of bounds: it must be {rule}")]
pub struct OutOfBounds {
    /// The input: an option (`--fps`), a field (`likelihood.downscale`) or a header (`Frames:`).
    pub what: String,
    /// The value given, as written.
    pub value: String,
    /// The bound, e.g. `1 to 100000`.
    pub rule: String,
}

impl OutOfBounds {
    fn new(what: &str, value: impl std::fmt::Display, rule: String) -> Self {
        OutOfBounds { what: what.to_string(), value: excerpt(&value.to_string()), rule }
    }
}

/// `value` if it is a whole count in `min..=max`.
pub fn count(what: &str, value: usize, min: usize, max: usize) -> Result<usize, OutOfBounds> {
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(OutOfBounds::new(what, value, format!("{min} to {max}")))
    }
}

/// `value` if it is finite and in `(0, max]`.
pub fn positive(what: &str, value: f64, max: f64) -> Result<f64, OutOfBounds> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(value)
    } else {
        Err(OutOfBounds::new(what, number(value), format!("a number above 0 and at most {max}")))
    }
}

/// `value` if it is finite and in `[min, max]`.
pub fn within(what: &str, value: f64, min: f64, max: f64) -> Result<f64, OutOfBounds> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(OutOfBounds::new(what, number(value), format!("a number from {min} to {max}")))
    }
}

/// The frame count of `seconds` at `fps` (at least one frame), if both and the count are within
/// their bounds.
pub fn frames_of(seconds_what: &str, seconds: f64, fps_what: &str, fps: f64) -> Result<usize, OutOfBounds> {
    positive(seconds_what, seconds, MAX_SECONDS)?;
    positive(fps_what, fps, MAX_FPS)?;
    let frames = (seconds * fps).round().max(1.0);
    if frames > MAX_FRAMES as f64 {
        return Err(OutOfBounds::new(&format!("{seconds_what} × {fps_what}"), format!("{frames} frames"), format!("at most {MAX_FRAMES} frames")));
    }
    Ok(frames as usize)
}

/// `width` × `height` if each side is 1 to [`MAX_IMAGE_SIDE_PX`] and the pixels at most
/// [`MAX_IMAGE_PIXELS`].
pub fn image_size(what: &str, width: u32, height: u32) -> Result<(u32, u32), OutOfBounds> {
    let side = 1..=MAX_IMAGE_SIDE_PX;
    if side.contains(&width) && side.contains(&height) && u64::from(width) * u64::from(height) <= MAX_IMAGE_PIXELS {
        Ok((width, height))
    } else {
        Err(OutOfBounds::new(what, format!("{width}x{height}"), format!("1 to {MAX_IMAGE_SIDE_PX} pixels a side and at most {MAX_IMAGE_PIXELS} pixels")))
    }
}

/// Reads a text input: a regular file (a FIFO or device would block or never end) of at most
/// [`MAX_TEXT_FILE_BYTES`]; the error says which bound it broke.
pub fn read_text(path: &std::path::Path) -> std::io::Result<String> {
    let metadata = std::fs::metadata(path)?;
    if !metadata.is_file() {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"));
    }
    if metadata.len() > MAX_TEXT_FILE_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("{} bytes, past the bound of {MAX_TEXT_FILE_BYTES} bytes for a text input", metadata.len()),
        ));
    }
    std::fs::read_to_string(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_name_the_input_and_the_limit() {
        assert_eq!(count("--particles", 250, 1, MAX_PARTICLES), Ok(250));
        let error = count("--particles", usize::MAX, 1, MAX_PARTICLES).unwrap_err().to_string();
        assert!(error.contains("--particles = 18446744073709551615") && error.contains("1 to 100000"), "{error}");
        assert!(positive("--fps", f64::NAN, MAX_FPS).is_err());
        assert!(positive("--fps", 0.0, MAX_FPS).is_err());
        assert!(positive("--fps", 1e9, MAX_FPS).unwrap_err().to_string().contains("at most 1000"));
        assert_eq!(frames_of("--seconds", 2.0, "--fps", 60.0), Ok(120));
        assert!(frames_of("--seconds", 3600.0, "--fps", 1000.0).unwrap_err().to_string().contains("1000000 frames"));
        assert!(image_size("camera C1", 100_000, 100_000).is_err());
        assert!(within("alpha", 0.5, 0.0, 1.0).is_ok());
    }
}
