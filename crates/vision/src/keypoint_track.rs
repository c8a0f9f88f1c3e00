//! A view's 2D keypoints over a sequence's frames, as JSON (`keypoints/CAM.json` in a sequence
//! folder): `{"names": [33 names], "frames": [null or [[x, y, visibility], …], …]}`, pixels of
//! the view's image, `null` for a frame where no person was found.

use crate::{Keypoint, VisionError, KEYPOINT_NAMES};
use std::path::Path;

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct KeypointFile {
    names: Vec<String>,
    frames: Vec<Option<Vec<[f64; 3]>>>,
}

/// A view's keypoints, frame by frame (None where no person was found).
pub type KeypointTrack = Vec<Option<Vec<Keypoint>>>;

/// The track as JSON text.
pub fn keypoint_track_to_json(track: &KeypointTrack) -> String {
    let file = KeypointFile {
        names: KEYPOINT_NAMES.iter().map(|n| n.to_string()).collect(),
        frames: track.iter().map(|f| f.as_ref().map(|points| points.iter().map(|k| [k.x, k.y, k.visibility]).collect())).collect(),
    };
    serde_json::to_string(&file).expect("numbers and names are JSON")
}

/// Reads a track written by [`keypoint_track_to_json`]; `frames` is the number it must hold.
pub fn load_keypoint_track(path: &Path, frames: usize) -> Result<KeypointTrack, VisionError> {
    let text = body::bounds::read_text(path).map_err(|e| VisionError::io(path, e))?;
    let deserializer = &mut serde_json::Deserializer::from_str(&text);
    let file: KeypointFile = serde_path_to_error::deserialize(deserializer).map_err(|e| VisionError::format(path, body::quote::field_error(&e)))?;
    if file.names != KEYPOINT_NAMES {
        return Err(VisionError::format(path, format!("field `names`: expected MediaPipe's {} keypoint names in order", KEYPOINT_NAMES.len())));
    }
    if file.frames.len() != frames {
        return Err(VisionError::format(path, format!("field `frames`: {} frames for {frames} frame times", file.frames.len())));
    }
    file.frames
        .into_iter()
        .enumerate()
        .map(|(f, frame)| {
            frame
                .map(|points| {
                    if points.len() != KEYPOINT_NAMES.len() || points.iter().flatten().any(|v| !v.is_finite() || v.abs() > body::bounds::MAX_COORDINATE) {
                        return Err(VisionError::format(path, format!("field `frames[{f}]`: expected {} finite [x, y, visibility] triples", KEYPOINT_NAMES.len())));
                    }
                    Ok(points.into_iter().map(|[x, y, visibility]| Keypoint { x, y, visibility }).collect())
                })
                .transpose()
        })
        .collect()
}
