//! From recordings to what the tracker observes: each view's frames through BlazePose (masks and
//! keypoints), and the ground plane from the feet.

use crate::{triangulate, Camera, MARKER_KEYPOINTS, FrameSource, Keypoint, KeypointTrack, Mask, PoseModels, PoseTracker, VisionError};
use nalgebra::{Vector2, Vector3};
use std::path::Path;
use std::time::Instant;

/// MediaPipe's heel and toe keypoints (left heel, right heel, left toe, right toe).
pub const FOOT_KEYPOINTS: [usize; 4] = [29, 30, 31, 32];
/// Keypoints below this visibility are not triangulated.
const MIN_VISIBILITY: f64 = 0.5;

/// One view's recording, observed frame by frame.
pub struct ViewObservations {
    /// Size of the recording's images, px.
    pub size: (u32, u32),
    /// The video's frame rate as its container states it, frames/s (None for image folders).
    pub rate: Option<f64>,
    /// Per frame read, the keypoints (None where no person was found).
    pub keypoints: KeypointTrack,
    /// Per frame read, the person's mask (empty where none was found).
    pub masks: Vec<Mask>,
    /// Frames on which the detector ran (the first, and after each loss).
    pub detections: usize,
    /// Time spent decoding and observing, s.
    pub seconds: f64,
}

/// Observes frames `first..end` of a recording (a video or a folder of images; `end` None for
/// all), calling `each` after every frame with its position among those observed (0 for frame
/// `first`) and its image; an error of `each` stops the reading. An error names the recording
/// and the frame; all frames must share one size.
pub fn observe_recording(
    path: &Path,
    models: &mut PoseModels,
    first: usize,
    end: Option<usize>,
    mut each: impl FnMut(usize, &image::RgbImage) -> Result<(), VisionError>,
) -> Result<ViewObservations, VisionError> {
    let start = Instant::now();
    let mut source = FrameSource::open(path)?;
    let mut tracker = PoseTracker::new();
    let (mut keypoints, mut masks, mut detections, mut size) = (Vec::new(), Vec::new(), 0, None);
    let mut index = 0;
    while end.is_none_or(|end| index < end) {
        let Some(image) = source.next_frame()? else { break };
        let frame_size = (image.width(), image.height());
        if *size.get_or_insert(frame_size) != frame_size {
            return Err(VisionError::format(path, format!("frame {index} is {}x{}, the first was {}x{}", frame_size.0, frame_size.1, size.unwrap().0, size.unwrap().1)));
        }
        if index >= first {
            let observation = tracker.observe(models, &image).map_err(|e| VisionError::format(path, format!("frame {index}: {}", e.message())))?;
            match observation {
                Some(o) => {
                    detections += usize::from(o.detected);
                    keypoints.push(Some(o.keypoints));
                    masks.push(o.mask);
                }
                None => {
                    detections += 1;
                    keypoints.push(None);
                    masks.push(Mask::new(frame_size.0, frame_size.1));
                }
            }
            each(index - first, &image)?;
        }
        index += 1;
    }
    let Some(size) = size.filter(|_| index > first) else {
        return Err(VisionError::format(path, format!("no frames from frame {first} on ({index} in all)")));
    };
    if keypoints.iter().all(Option::is_none) {
        return Err(VisionError::format(path, format!("no person found in any of its {} frames", keypoints.len())));
    }
    Ok(ViewObservations { size, rate: source.rate, keypoints, masks, detections, seconds: start.elapsed().as_secs_f64() })
}

/// A keypoint triangulated from every view where it is visible enough (weighted by its
/// visibility), or None where fewer than two views see it.
pub fn triangulate_keypoint(cameras: &[Camera], views: &[Option<&Vec<Keypoint>>], k: usize) -> Option<Vector3<f64>> {
    triangulate(cameras.iter().zip(views).filter_map(|(camera, points)| {
        let p = points.as_ref()?.get(k)?;
        (p.visibility > MIN_VISIBILITY).then(|| (camera, Vector2::new(p.x, p.y), p.visibility))
    }))
}

/// The figure's markers triangulated from one frame's keypoints (see [`MARKER_KEYPOINTS`]): per
/// marker, in that list's order, its position (m) or None where a keypoint it needs is seen in
/// fewer than two views.
pub fn triangulate_markers(cameras: &[Camera], views: &[Option<&Vec<Keypoint>>]) -> Vec<Option<Vector3<f64>>> {
    MARKER_KEYPOINTS
        .iter()
        .map(|(_, keypoints)| {
            let points: Option<Vec<Vector3<f64>>> = keypoints.iter().map(|&k| triangulate_keypoint(cameras, views, k)).collect();
            points.map(|p| p.iter().sum::<Vector3<f64>>() / p.len() as f64)
        })
        .collect()
}

/// The height of the lowest feet over a sequence (the 1st percentile of the triangulated heel
/// and toe keypoints' heights, which ignores a stray triangulation), m; None when the feet are
/// never seen in two views. `frames[f][v]` are view `v`'s keypoints at frame `f`.
pub fn lowest_foot_height(cameras: &[Camera], frames: &[Vec<Option<&Vec<Keypoint>>>]) -> Option<f64> {
    let mut heights: Vec<f64> = frames.iter().flat_map(|views| FOOT_KEYPOINTS.iter().filter_map(|&k| triangulate_keypoint(cameras, views, k)).map(|p| p.z)).collect();
    if heights.is_empty() {
        return None;
    }
    heights.sort_by(f64::total_cmp);
    Some(heights[heights.len() / 100])
}

/// The cameras of a world lowered by `height` m (the plane z = `height` becomes z = 0).
pub fn lower_world(cameras: &[Camera], height: f64) -> Vec<Camera> {
    cameras.iter().map(|c| Camera { translation: c.translation + c.rotation * Vector3::new(0.0, 0.0, height), ..c.clone() }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig;

    #[test]
    fn feet_on_a_raised_floor_set_it_and_lowering_the_world_puts_them_at_zero() {
        let cameras = rig("ring4").unwrap();
        let foot = Vector3::new(0.1, 0.2, 0.3);
        let seen: Vec<Vec<Keypoint>> = cameras
            .iter()
            .map(|c| {
                let p = c.project(&foot).unwrap();
                vec![Keypoint { x: p.x, y: p.y, visibility: 1.0 }; 33]
            })
            .collect();
        let frame: Vec<Option<&Vec<Keypoint>>> = seen.iter().map(Some).collect();
        let height = lowest_foot_height(&cameras, std::slice::from_ref(&frame)).unwrap();
        assert!((height - 0.3).abs() < 1e-9, "{height}");
        let lowered = lower_world(&cameras, height);
        let again = lowest_foot_height(&lowered, &[frame]).unwrap();
        assert!(again.abs() < 1e-9, "{again}");
    }
}
