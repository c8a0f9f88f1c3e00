//! Overlay images: the estimated figure drawn over what a view saw. Over a recorded image (a
//! sequence built from video) the figure's silhouette is tinted red with a red outline, its
//! skeleton (the 19 markers joined as limbs) drawn in yellow and the detected keypoints marked
//! green, so a reader sees at once whether the track sits on the person; without an image the
//! mask and the silhouette are shown as [`vision::Mask::overlay`] colours them. The montage puts
//! several views' overlays of several frames in one picture.

use body::markers::{marker_index, LIMBS};
use image::{imageops, Rgb, RgbImage};
use nalgebra::Vector2;
use vision::{Camera, Keypoint, Mask};

/// Share of the figure's colour in its tinted pixels.
const TINT: f32 = 0.45;
const FIGURE: Rgb<u8> = Rgb([230, 30, 30]);
const SKELETON: Rgb<u8> = Rgb([255, 220, 0]);
const DETECTED: Rgb<u8> = Rgb([40, 230, 60]);
/// Keypoints at or below this visibility are not drawn.
const MIN_VISIBILITY: f64 = 0.5;

/// `image` with the figure over it: `model` its silhouette in this view (the image's size),
/// `markers` its 19 markers' positions (m, `Figure::marker_positions`), `keypoints` the view's
/// detections of this frame (full-resolution px), if any.
pub fn overlay_on_image(image: &RgbImage, model: &Mask, camera: &Camera, markers: &[nalgebra::Vector3<f64>], keypoints: Option<&[Keypoint]>) -> RgbImage {
    let mut out = image.clone();
    let (w, h) = (out.width(), out.height());
    let inside = |x: i64, y: i64| x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h && model.get(x as u32, y as u32);
    for y in 0..h {
        for x in 0..w {
            if !model.get(x, y) {
                continue;
            }
            let (xi, yi) = (x as i64, y as i64);
            let edge = !(inside(xi - 1, yi) && inside(xi + 1, yi) && inside(xi, yi - 1) && inside(xi, yi + 1));
            let pixel = out.get_pixel_mut(x, y);
            *pixel = if edge { FIGURE } else { blend(*pixel, FIGURE, TINT) };
        }
    }
    // Line widths and dot sizes scale with the image (limbs 4.5 px wide, detections 7.5 px in
    // radius on a 1080-px side).
    let scale = (w.min(h) as f64 / 360.0).max(1.0);
    let projected: Vec<Option<Vector2<f64>>> = markers.iter().map(|m| camera.project(m)).collect();
    for (a, b) in LIMBS {
        let (Some(Some(pa)), Some(Some(pb))) = (marker_index(a).map(|i| projected[i]), marker_index(b).map(|i| projected[i])) else { continue };
        draw_line(&mut out, pa, pb, 1.5 * scale, SKELETON);
    }
    for p in keypoints.unwrap_or(&[]).iter().filter(|k| k.visibility > MIN_VISIBILITY) {
        draw_disc(&mut out, Vector2::new(p.x, p.y), 2.5 * scale, DETECTED);
    }
    out
}

/// `a` moved a share `t` towards `b`.
fn blend(a: Rgb<u8>, b: Rgb<u8>, t: f32) -> Rgb<u8> {
    Rgb(std::array::from_fn(|c| (a[c] as f32 * (1.0 - t) + b[c] as f32 * t).round() as u8))
}

/// A line `width` px wide from `a` to `b` (px), clipped to the image.
fn draw_line(image: &mut RgbImage, a: Vector2<f64>, b: Vector2<f64>, width: f64, colour: Rgb<u8>) {
    let steps = ((b - a).norm().ceil() as usize).clamp(1, 20_000);
    for s in 0..=steps {
        draw_disc(image, a + (b - a) * (s as f64 / steps as f64), width / 2.0, colour);
    }
}

/// A filled disc of radius `r` px about `centre` (px), clipped to the image.
fn draw_disc(image: &mut RgbImage, centre: Vector2<f64>, r: f64, colour: Rgb<u8>) {
    let (w, h) = (image.width() as i64, image.height() as i64);
    let reach = r.ceil() as i64;
    let (cx, cy) = (centre.x.round() as i64, centre.y.round() as i64);
    for y in (cy - reach).max(0)..=(cy + reach).min(h - 1) {
        for x in (cx - reach).max(0)..=(cx + reach).min(w - 1) {
            if ((x as f64 - centre.x).powi(2) + (y as f64 - centre.y).powi(2)) <= r * r {
                image.put_pixel(x as u32, y as u32, colour);
            }
        }
    }
}

/// One picture of `rows` (each a list of images, e.g. a view's overlays of several frames),
/// every tile scaled to `tile_height` px high, tiles separated by 4 black pixels.
pub fn montage(rows: &[Vec<RgbImage>], tile_height: u32) -> RgbImage {
    const GAP: u32 = 4;
    let scaled: Vec<Vec<RgbImage>> = rows
        .iter()
        .map(|row| {
            row.iter()
                .map(|tile| {
                    let width = ((tile.width() as f64 * tile_height as f64 / tile.height().max(1) as f64).round() as u32).max(1);
                    imageops::resize(tile, width, tile_height, imageops::FilterType::Triangle)
                })
                .collect()
        })
        .collect();
    let row_width = |row: &Vec<RgbImage>| row.iter().map(|t| t.width() + GAP).sum::<u32>();
    let width = scaled.iter().map(row_width).max().unwrap_or(0).max(1);
    let height = (scaled.len() as u32 * (tile_height + GAP)).max(1);
    let mut out = RgbImage::new(width, height);
    for (r, row) in scaled.iter().enumerate() {
        let mut x = 0;
        for tile in row {
            imageops::replace(&mut out, tile, x as i64, (r as u32 * (tile_height + GAP)) as i64);
            x += tile.width() + GAP;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_figure_is_drawn_where_it_projects_and_the_montage_tiles_fit() {
        let figure = body::Figure::default();
        let camera = &vision::rig("ring4").unwrap()[0];
        let markers = figure.marker_positions(&figure.neutral_pose());
        let mut model = Mask::new(camera.width, camera.height);
        vision::render_silhouette(&figure, &figure.forward(&figure.neutral_pose()), camera, &mut model);
        let grey = RgbImage::from_pixel(camera.width, camera.height, Rgb([100, 100, 100]));
        let head = camera.project(&markers[marker_index("head").unwrap()]).unwrap();
        let keypoints = vec![Keypoint { x: 20.0, y: 20.0, visibility: 0.9 }, Keypoint { x: 60.0, y: 20.0, visibility: 0.1 }];
        let out = overlay_on_image(&grey, &model, camera, &markers, Some(&keypoints));
        // The head marker lies on the skeleton, a visible keypoint is drawn, an unseen one not,
        // and a pixel far from the figure is untouched.
        assert_eq!(*out.get_pixel(head.x.round() as u32, head.y.round() as u32), SKELETON);
        assert_eq!(*out.get_pixel(20, 20), DETECTED);
        assert_eq!(*out.get_pixel(60, 20), Rgb([100, 100, 100]));
        let tinted = (0..camera.height).flat_map(|y| (0..camera.width).map(move |x| (x, y))).filter(|&(x, y)| model.get(x, y) && *out.get_pixel(x, y) == blend(Rgb([100, 100, 100]), FIGURE, TINT)).count();
        assert!(tinted > model.count() as usize / 3, "{tinted} of {} silhouette pixels tinted", model.count());
        let picture = montage(&[vec![out.clone(), out.clone()], vec![out]], 120);
        assert_eq!((picture.width(), picture.height()), (2 * (160 + 4), 2 * (120 + 4)));
    }
}
