//! Opening image files (PNG, BMP, JPEG), the one way every image is read: a regular file only (a FIFO would
//! block, a device never end), its format guessed from its bytes, its size checked against
//! [`body::bounds::image_size`] from the header, before any pixel is decoded.

use crate::VisionError;
use image::{DynamicImage, ImageDecoder, ImageReader};
use std::path::Path;

/// The decoder of `path`'s image, its size checked.
fn decoder(path: &Path) -> Result<impl ImageDecoder, VisionError> {
    let metadata = std::fs::metadata(path).map_err(|e| VisionError::io(path, e))?;
    if !metadata.is_file() {
        return Err(VisionError::io(path, "not a regular file"));
    }
    let failed = |e: image::ImageError| VisionError::io(path, body::quote::parser_message(&e.to_string()));
    let reader = ImageReader::open(path).map_err(|e| VisionError::io(path, e))?.with_guessed_format().map_err(|e| VisionError::io(path, e))?;
    let decoder = reader.into_decoder().map_err(failed)?;
    let (width, height) = decoder.dimensions();
    body::bounds::image_size("image size", width, height).map_err(|e| VisionError::format(path, e.to_string()))?;
    Ok(decoder)
}

/// The width and height an image's header states, px.
pub(crate) fn image_size(path: &Path) -> Result<(u32, u32), VisionError> {
    Ok(decoder(path)?.dimensions())
}

/// The decoded image.
pub(crate) fn decode(path: &Path) -> Result<DynamicImage, VisionError> {
    DynamicImage::from_decoder(decoder(path)?).map_err(|e| VisionError::io(path, body::quote::parser_message(&e.to_string())))
}

/// A colour image file (PNG, BMP or JPEG) as 8-bit RGB.
pub fn load_rgb(path: &Path) -> Result<image::RgbImage, VisionError> {
    Ok(decode(path)?.to_rgb8())
}

/// JPEG quality of the recorded images a sequence keeps (0-100).
const JPEG_QUALITY: u8 = 85;

/// Writes an image as a JPEG (quality 85).
pub fn save_jpeg(image: &image::RgbImage, path: &Path) -> Result<(), VisionError> {
    let file = std::fs::File::create(path).map_err(|e| VisionError::io(path, e))?;
    let mut encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(std::io::BufWriter::new(file), JPEG_QUALITY);
    encoder.encode_image(image).map_err(|e| VisionError::io(path, e))
}
