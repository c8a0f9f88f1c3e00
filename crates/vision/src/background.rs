//! Background subtraction for raw frames: a per-pixel background (an empty-background image, or
//! the temporal median of the frames), a threshold on the largest per-channel difference, and
//! morphological clean-up (an opening removes speckle, a closing fills pinholes).

use crate::image_file::load_rgb;
use crate::mask::Mask;
use crate::VisionError;
use std::path::PathBuf;

/// Where the background comes from.
#[derive(Clone, Debug)]
pub enum BackgroundModel {
    /// An image of the empty scene.
    Image(PathBuf),
    /// The per-pixel median of (up to 25 of) the frames themselves.
    Median,
}

/// Frames used for a median background, spread over the sequence.
pub const MEDIAN_FRAMES: usize = 25;

/// Settings of background subtraction.
#[derive(Clone, Copy, Debug)]
pub struct SubtractionConfig {
    /// A pixel is foreground when some channel differs from the background by more than this
    /// (0-255). 30 is above sensor noise and compression artefacts of ordinary video and below
    /// the contrast of clothing against a wall.
    pub threshold: u8,
    /// Radius of the opening (speckle removal), px.
    pub open_radius: u32,
    /// Radius of the closing (hole filling), px.
    pub close_radius: u32,
}

impl Default for SubtractionConfig {
    fn default() -> Self {
        SubtractionConfig { threshold: 30, open_radius: 1, close_radius: 2 }
    }
}

/// The mask grown by a square of radius `r`, px.
pub fn dilate(mask: &Mask, r: u32) -> Mask {
    morph(mask, r, true)
}

/// The mask shrunk by a square of radius `r`, px.
pub fn erode(mask: &Mask, r: u32) -> Mask {
    morph(mask, r, false)
}

/// Dilation (`grow = true`) or erosion by a square of radius `r`, separably.
fn morph(mask: &Mask, r: u32, grow: bool) -> Mask {
    if r == 0 {
        return mask.clone();
    }
    let (w, h) = (mask.width(), mask.height());
    let pass = |source: &Mask, horizontal: bool| {
        let mut out = Mask::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let (lo, hi, at) = if horizontal { (x.saturating_sub(r), (x + r).min(w - 1), y) } else { (y.saturating_sub(r), (y + r).min(h - 1), x) };
                let mut any = !grow;
                for k in lo..=hi {
                    let v = if horizontal { source.get(k, at) } else { source.get(at, k) };
                    if grow && v {
                        any = true;
                        break;
                    }
                    if !grow && !v {
                        any = false;
                        break;
                    }
                }
                if any {
                    out.set(x, y);
                }
            }
        }
        out
    };
    pass(&pass(mask, true), false)
}

/// Opening then closing of a mask.
pub fn clean_up(mask: &Mask, config: &SubtractionConfig) -> Mask {
    let opened = dilate(&erode(mask, config.open_radius), config.open_radius);
    erode(&dilate(&opened, config.close_radius), config.close_radius)
}

/// Foreground masks of `frames` against a background.
pub fn subtract_background(frames: &[PathBuf], background: &BackgroundModel, config: &SubtractionConfig) -> Result<Vec<Mask>, VisionError> {
    let first = frames.first().ok_or_else(|| VisionError::Invalid("no frames".into()))?;
    let reference = load_rgb(first)?;
    let (w, h) = reference.dimensions();
    let background = match background {
        BackgroundModel::Image(path) => {
            let image = load_rgb(path)?;
            if image.dimensions() != (w, h) {
                return Err(VisionError::format(path, format!("background is {}x{}, the frames are {w}x{h}", image.width(), image.height())));
            }
            image
        }
        BackgroundModel::Median => {
            let count = frames.len().min(MEDIAN_FRAMES);
            let sample: Vec<image::RgbImage> = (0..count).map(|k| load_rgb(&frames[k * frames.len() / count])).collect::<Result<_, _>>()?;
            let mut median = image::RgbImage::new(w, h);
            let mut values = Vec::with_capacity(count);
            for (x, y, pixel) in median.enumerate_pixels_mut() {
                for c in 0..3 {
                    values.clear();
                    values.extend(sample.iter().filter(|s| s.dimensions() == (w, h)).map(|s| s.get_pixel(x, y).0[c]));
                    values.sort_unstable();
                    pixel.0[c] = values.get(values.len() / 2).copied().unwrap_or(0);
                }
            }
            median
        }
    };
    frames
        .iter()
        .map(|path| {
            let image = load_rgb(path)?;
            if image.dimensions() != (w, h) {
                return Err(VisionError::format(path, format!("frame is {}x{}, the first frame is {w}x{h}", image.width(), image.height())));
            }
            let mut mask = Mask::new(w, h);
            for (x, y, pixel) in image.enumerate_pixels() {
                let b = background.get_pixel(x, y).0;
                let difference = (0..3).map(|c| pixel.0[c].abs_diff(b[c])).max().unwrap_or(0);
                if difference > config.threshold {
                    mask.set(x, y);
                }
            }
            Ok(clean_up(&mask, config))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subtraction_finds_the_object_and_removes_speckle() {
        let dir = std::env::temp_dir().join(format!("dynatrack-bg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut paths = Vec::new();
        for f in 0..5u32 {
            let mut image = image::RgbImage::from_pixel(40, 30, image::Rgb([100, 110, 120]));
            for y in 10..20 {
                for x in (5 + 5 * f)..(12 + 5 * f) {
                    image.put_pixel(x, y, image::Rgb([200, 40, 40]));
                }
            }
            image.put_pixel(35, 3, image::Rgb([255, 255, 255]));
            let path = dir.join(format!("frame{f}.png"));
            image.save(&path).unwrap();
            paths.push(path);
        }
        let masks = subtract_background(&paths, &BackgroundModel::Median, &SubtractionConfig::default()).unwrap();
        assert_eq!(masks.len(), 5);
        assert!(masks[2].get(18, 15));
        assert!(!masks[2].get(35, 3), "speckle survived");
        assert!(!masks[2].get(2, 15));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
