//! Sequence folders: what the tracker reads. A folder holds `sequence.json`:
//!
//! ```json
//! {
//!   "cameras": [ {camera, as in the camera JSON}, ... ],
//!   "views": [ {"camera": "C1", "masks": ["C1/000000.png", ...],
//!               "keypoints": "keypoints/C1.json", "time_offset_s": 0.0167}, ... ],
//!   "times_s": [0.0, 0.0333, ...],
//!   "scene": "flat",
//!   "floor": {"source": "calibration", "lowest_foot_m": 0.04},
//!   "ground_truth": {"motion": "truth.motion.json", "joints": "truth.joints.csv"}
//! }
//! ```
//!
//! Paths are relative to the folder; every view has one mask per frame time (frames may be
//! missing from the video, so times may be uneven); `scene` is a scene name or a scene JSON
//! object, left to the caller; `ground_truth` is optional. Sequences built from recordings
//! (`dynatrack sequence`) add per view its detected 2D keypoints (a [`crate::KeypointTrack`]
//! file) and its time offset (the view's recording time of frame time `t` is
//! `t + time_offset_s`: the views were aligned when the masks were written), the recording's
//! image of every frame (`images`, beside `masks`), and how the ground plane z = 0 was found
//! (`floor`).

use crate::camera::{cameras_from_json_value, cameras_to_json, Camera};
use crate::keypoint_track::{load_keypoint_track, KeypointTrack};
use crate::mask::Mask;
use crate::VisionError;
use rayon::prelude::*;
use body::bounds;
use body::quote::excerpt;
use std::path::{Component, Path, PathBuf};

/// One view of a sequence: a camera and its silhouettes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SequenceView {
    /// Name of the view's camera.
    pub camera: String,
    /// Mask files, one per frame, relative to the folder.
    pub masks: Vec<PathBuf>,
    /// The recording's images (JPEG or PNG), one per frame, relative to the folder, for sequences
    /// built from recordings: what overlays are drawn on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub images: Option<Vec<PathBuf>>,
    /// The view's 2D keypoints file, relative to the folder, if it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub keypoints: Option<PathBuf>,
    /// The view's recording time minus the sequence's, s.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub time_offset_s: f64,
}

fn is_zero(value: &f64) -> bool {
    *value == 0.0
}

/// How a sequence's ground plane (z = 0) was found.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Floor {
    /// `calibration` (the calibration's world frame, z up, kept) or `feet` (the world lowered so
    /// that the lowest triangulated foot keypoint of the sequence is on it).
    pub source: String,
    /// Height of the lowest triangulated foot keypoint above z = 0 in the sequence's world, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lowest_foot_m: Option<f64>,
}

/// Ground-truth files of a sequence, relative to the folder.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundTruth {
    /// A `*.motion.json`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<PathBuf>,
    /// A joint-track CSV of the 15 markers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<PathBuf>,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SequenceFile {
    cameras: serde_json::Value,
    views: Vec<SequenceView>,
    times_s: Vec<f64>,
    #[serde(default)]
    scene: Option<serde_json::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    floor: Option<Floor>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ground_truth: Option<GroundTruth>,
}

/// A sequence: cameras, views with their mask files, frame times, scene and ground truth.
#[derive(Clone, Debug)]
pub struct Sequence {
    /// The folder.
    pub dir: PathBuf,
    /// The cameras, one per view, in view order.
    pub cameras: Vec<Camera>,
    /// The views.
    pub views: Vec<SequenceView>,
    /// Time of every frame, s (increasing).
    pub times_s: Vec<f64>,
    /// Scene name or scene JSON object.
    pub scene: Option<serde_json::Value>,
    /// How the ground plane was found, for sequences built from recordings.
    pub floor: Option<Floor>,
    /// Ground truth, if any.
    pub ground_truth: Option<GroundTruth>,
}

/// Checks that a path from `sequence.json` stays inside the sequence folder: relative, with no
/// `..`.
fn confined(relative: &Path) -> Result<(), String> {
    let escapes = relative.components().any(|c| !matches!(c, Component::Normal(_) | Component::CurDir));
    if escapes || relative.as_os_str().is_empty() {
        return Err(format!("`{}` must be a path inside the sequence folder (relative, without `..`)", excerpt(&relative.display().to_string())));
    }
    Ok(())
}

impl Sequence {
    /// Reads `dir/sequence.json` and checks, before any work, that it holds together: camera
    /// names are unique and every view's camera exists, every view has one mask per frame, each
    /// a path inside the folder (no `..`, not absolute) to a PNG or BMP whose header states the
    /// camera's image size, times are finite and increase, within [`bounds::MAX_FRAMES`]
    /// frames; ground-truth paths stay inside the folder too.
    pub fn load(dir: &Path) -> Result<Sequence, VisionError> {
        let path = dir.join("sequence.json");
        let text = body::bounds::read_text(&path).map_err(|e| VisionError::io(&path, e))?;
        let deserializer = &mut serde_json::Deserializer::from_str(&text);
        let file: SequenceFile = serde_path_to_error::deserialize(deserializer)
            .map_err(|e| VisionError::format(&path, body::quote::field_error(&e)))?;
        let all_cameras = cameras_from_json_value(serde_json::json!({ "cameras": file.cameras }), &path)?;
        if file.views.is_empty() {
            return Err(VisionError::format(&path, "no views"));
        }
        if all_cameras.len() != file.views.len() {
            return Err(VisionError::format(&path, format!("{} cameras for {} views: each view needs its own camera", all_cameras.len(), file.views.len())));
        }
        let mut cameras = Vec::new();
        for (v, view) in file.views.iter().enumerate() {
            let camera = all_cameras
                .iter()
                .find(|c| c.name == view.camera)
                .ok_or_else(|| VisionError::format(&path, format!("field `views[{v}].camera`: no camera named `{}`", excerpt(&view.camera))))?;
            cameras.push(camera.clone());
            if view.masks.len() != file.times_s.len() {
                return Err(VisionError::format(&path, format!("field `views[{v}].masks`: {} masks for {} frame times", view.masks.len(), file.times_s.len())));
            }
            for (f, mask) in view.masks.iter().enumerate() {
                confined(mask).map_err(|e| VisionError::format(&path, format!("field `views[{v}].masks[{f}]`: {e}")))?;
            }
            if let Some(images) = &view.images {
                if images.len() != file.times_s.len() {
                    return Err(VisionError::format(&path, format!("field `views[{v}].images`: {} images for {} frame times", images.len(), file.times_s.len())));
                }
                for (f, image) in images.iter().enumerate() {
                    confined(image).map_err(|e| VisionError::format(&path, format!("field `views[{v}].images[{f}]`: {e}")))?;
                }
            }
            if let Some(keypoints) = &view.keypoints {
                confined(keypoints).map_err(|e| VisionError::format(&path, format!("field `views[{v}].keypoints`: {e}")))?;
            }
            if !view.time_offset_s.is_finite() || view.time_offset_s.abs() > bounds::MAX_COORDINATE {
                return Err(VisionError::format(&path, format!("field `views[{v}].time_offset_s` must be a number of magnitude at most {}", bounds::MAX_COORDINATE)));
            }
        }
        bounds::count("frames", file.times_s.len(), 1, bounds::MAX_FRAMES).map_err(|e| VisionError::format(&path, format!("field `times_s`: {e}")))?;
        if file.times_s.iter().any(|t| !t.is_finite()) || file.times_s.windows(2).any(|w| w[1] <= w[0]) {
            return Err(VisionError::format(&path, "field `times_s` must be a non-empty increasing list"));
        }
        if let Some(truth) = &file.ground_truth {
            for (field, relative) in [("motion", &truth.motion), ("joints", &truth.joints)] {
                if let Some(relative) = relative {
                    confined(relative).map_err(|e| VisionError::format(&path, format!("field `ground_truth.{field}`: {e}")))?;
                }
            }
        }
        // Every mask's header, before any frame is tracked (a bad one found at frame 900 would
        // waste the run).
        for (view, camera) in file.views.iter().zip(&cameras) {
            for (f, relative) in view.masks.iter().enumerate() {
                let mask = dir.join(relative);
                let size = crate::image_file::image_size(&mask).map_err(|e| VisionError::format(&mask, format!("mask of view {} frame {f}: {}", excerpt(&view.camera), e.message())))?;
                if size != (camera.width, camera.height) {
                    return Err(VisionError::format(&mask, format!("mask is {}x{}, camera {} is {}x{}", size.0, size.1, excerpt(&camera.name), camera.width, camera.height)));
                }
            }
        }
        Ok(Sequence { dir: dir.to_path_buf(), cameras, views: file.views, times_s: file.times_s, scene: file.scene, floor: file.floor, ground_truth: file.ground_truth })
    }

    /// The sequence seen by the named views only (in the order named), e.g. to track with some
    /// views and hold the others out; an error names a view the sequence does not have.
    pub fn with_views(&self, names: &[String]) -> Result<Sequence, VisionError> {
        let mut selected = Sequence { cameras: Vec::new(), views: Vec::new(), ..self.clone() };
        for name in names {
            let v = self.views.iter().position(|view| &view.camera == name).ok_or_else(|| {
                let known: Vec<&str> = self.views.iter().map(|view| view.camera.as_str()).collect();
                VisionError::format(&self.dir.join("sequence.json"), format!("no view `{}` (the views are {})", excerpt(name), known.join(", ")))
            })?;
            selected.cameras.push(self.cameras[v].clone());
            selected.views.push(self.views[v].clone());
        }
        if selected.views.is_empty() {
            return Err(VisionError::format(&self.dir.join("sequence.json"), "no view selected"));
        }
        Ok(selected)
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// Whether the sequence has no frames (never true for a loaded one).
    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }

    /// The median time between frames (the video's nominal frame duration), s; 1/30 s for a
    /// single frame.
    pub fn nominal_frame_s(&self) -> f64 {
        let mut gaps: Vec<f64> = self.times_s.windows(2).map(|w| w[1] - w[0]).collect();
        gaps.sort_by(|a, b| a.total_cmp(b));
        gaps.get(gaps.len() / 2).copied().unwrap_or(1.0 / 30.0)
    }

    /// A ground-truth file's full path.
    pub fn path(&self, relative: &Path) -> PathBuf {
        self.dir.join(relative)
    }

    /// The full-resolution masks of frame `f`, checked against the cameras' image sizes.
    pub fn masks(&self, f: usize) -> Result<Vec<Mask>, VisionError> {
        // The views are read in parallel; the error reported is the first view's, as read in turn.
        let masks: Vec<Result<Mask, VisionError>> = self.views
            .par_iter()
            .zip(&self.cameras)
            .map(|(view, camera)| {
                let path = self.dir.join(&view.masks[f]);
                let mask = Mask::load(&path)?;
                if (mask.width(), mask.height()) != (camera.width, camera.height) {
                    return Err(VisionError::format(
                        &path,
                        format!("mask is {}x{}, camera {} is {}x{}", mask.width(), mask.height(), camera.name, camera.width, camera.height),
                    ));
                }
                Ok(mask)
            })
            .collect();
        masks.into_iter().collect()
    }

    /// View `v`'s recorded image of frame `f` (None when the sequence keeps no images), checked
    /// against its camera's size.
    pub fn image(&self, v: usize, f: usize) -> Result<Option<image::RgbImage>, VisionError> {
        let Some(images) = &self.views[v].images else { return Ok(None) };
        let path = self.dir.join(&images[f]);
        let image = crate::load_rgb(&path)?;
        let camera = &self.cameras[v];
        if (image.width(), image.height()) != (camera.width, camera.height) {
            return Err(VisionError::format(&path, format!("image is {}x{}, camera {} is {}x{}", image.width(), image.height(), camera.name, camera.width, camera.height)));
        }
        Ok(Some(image))
    }

    /// Every view's 2D keypoints over the frames, in view order, or None when some view has none.
    pub fn keypoints(&self) -> Result<Option<Vec<KeypointTrack>>, VisionError> {
        self.views
            .iter()
            .map(|view| view.keypoints.as_ref().map(|relative| load_keypoint_track(&self.dir.join(relative), self.len())).transpose())
            .collect::<Result<Option<Vec<_>>, _>>()
    }

    /// Each view's keypoints at frame `f` from `keypoints` (the sequence's
    /// [`Sequence::keypoints`], read once by the caller for the whole run).
    pub fn keypoints_at(keypoints: &[KeypointTrack], f: usize) -> Vec<Option<&Vec<crate::Keypoint>>> {
        keypoints.iter().map(|track| track[f].as_ref()).collect()
    }

    /// The larger side of the largest of its cameras' images, px.
    pub fn largest_side_px(&self) -> u32 {
        self.cameras.iter().map(|c| c.width.max(c.height)).max().unwrap_or(crate::WORKING_SIDE_PX)
    }

    /// Writes `dir/sequence.json` (the masks are the caller's to write).
    pub fn save(&self) -> Result<(), VisionError> {
        let cameras: serde_json::Value = serde_json::from_str::<serde_json::Value>(&cameras_to_json(&self.cameras))
            .map_err(|e| VisionError::Invalid(e.to_string()))?["cameras"]
            .clone();
        let file = SequenceFile {
            cameras,
            views: self.views.clone(),
            times_s: self.times_s.clone(),
            scene: self.scene.clone(),
            floor: self.floor.clone(),
            ground_truth: self.ground_truth.clone(),
        };
        let path = self.dir.join("sequence.json");
        let text = serde_json::to_string_pretty(&file).map_err(|e| VisionError::Invalid(e.to_string()))?;
        std::fs::write(&path, text).map_err(|e| VisionError::io(&path, e))
    }
}
