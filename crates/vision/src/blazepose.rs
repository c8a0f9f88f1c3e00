//! A person's 2D keypoints and mask in an image, by MediaPipe's BlazePose (`models/blazepose/`:
//! the person detector and the full landmark model, as ONNX), run through ONNX Runtime.
//!
//! Why ONNX Runtime (the `ort` crate, its library loaded at run time from
//! `third_party/onnxruntime`, which `scripts/install-onnxruntime.sh` installs from PyPI) and not
//! the pure-Rust `tract-onnx`: measured on this machine (2 shared cores, one thread each), `ort`
//! builds in 23 s and runs the landmark model in 58 ms and the detector in 33 ms; `tract-onnx`
//! 0.23 took 44 minutes (10.6 of CPU) to build in release and ran the landmark model about three
//! times slower under the same load (README, "Vision front end", has the table). The models are checked against `models/blazepose/SHA256SUMS` when loaded.
//!
//! Per image, [`PoseTracker::observe`] carries the region of interest from the previous frame's
//! landmarks (their hip centre and scale point) and runs the detector only at the start or when
//! the landmark model's pose flag says the person was lost.

use crate::{Mask, VisionError};
use image::RgbImage;
use nalgebra::{Matrix2, Vector2};
use ort::session::Session;
use ort::value::Tensor;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// MediaPipe's 33 body keypoints, in its order.
pub const KEYPOINT_NAMES: [&str; 33] = [
    "nose", "left_eye_inner", "left_eye", "left_eye_outer", "right_eye_inner", "right_eye", "right_eye_outer", "left_ear", "right_ear",
    "mouth_left", "mouth_right", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist",
    "left_pinky", "right_pinky", "left_index", "right_index", "left_thumb", "right_thumb", "left_hip", "right_hip", "left_knee",
    "right_knee", "left_ankle", "right_ankle", "left_heel", "right_heel", "left_foot_index", "right_foot_index",
];

/// The figure's markers (`body::markers` names) as BlazePose keypoints: each marker is the mean
/// of its keypoints (the pelvis between the hips, the thorax between the shoulders, the head
/// between the ears).
pub const MARKER_KEYPOINTS: [(&str, &[usize]); 19] = [
    ("pelvis", &[23, 24]),
    ("thorax", &[11, 12]),
    ("head", &[7, 8]),
    ("lsho", &[11]),
    ("lelb", &[13]),
    ("lwri", &[15]),
    ("rsho", &[12]),
    ("relb", &[14]),
    ("rwri", &[16]),
    ("lhip", &[23]),
    ("lkne", &[25]),
    ("lank", &[27]),
    ("rhip", &[24]),
    ("rkne", &[26]),
    ("rank", &[28]),
    ("ltoe", &[31]),
    ("lheel", &[29]),
    ("rtoe", &[32]),
    ("rheel", &[30]),
];

/// The checksums the models must have (`sha256sum` format), embedded when this crate is built.
const CHECKSUMS: &str = include_str!("../../../models/blazepose/SHA256SUMS");
const DETECTOR_FILE: &str = "pose_detection.onnx";
const LANDMARK_FILE: &str = "pose_landmark_full.onnx";
/// Side of the detector's square input, px.
const DETECTOR_SIDE: usize = 224;
/// Side of the landmark model's square input, px.
const LANDMARK_SIDE: usize = 256;
/// Landmarks the model gives (33 body keypoints, then the hip centre and scale point, then 4 auxiliary).
const LANDMARK_ROWS: usize = 39;
/// Values a landmark row holds: x, y, z, visibility logit, presence logit.
const LANDMARK_VALUES: usize = 5;
/// A detection is kept when its score's sigmoid exceeds this.
const DETECTION_THRESHOLD: f32 = 0.5;
/// Detections overlapping the best one by more than this IoU are merged into it (weighted).
const MERGE_IOU: f32 = 0.3;
/// The person is lost when the landmark model's pose flag falls below this.
const PRESENCE_THRESHOLD: f32 = 0.5;
/// Region of interest: this many times twice the hip-centre to scale-point distance a side.
const ROI_SCALE: f64 = 1.25;

/// The models' folder in this repository.
pub fn default_models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/blazepose")
}

/// ONNX Runtime's library: `$ORT_DYLIB_PATH`, or the one the project installed.
pub fn onnxruntime_library() -> PathBuf {
    std::env::var_os("ORT_DYLIB_PATH")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../third_party/onnxruntime/lib/libonnxruntime.so"))
}

/// One detected keypoint.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Keypoint {
    /// Image column, px (pixel centres at whole numbers).
    pub x: f64,
    /// Image row, px.
    pub y: f64,
    /// Probability that the point is visible (not occluded) and in the image, 0-1.
    pub visibility: f64,
}

/// A rotated square region of the image: where the landmark model looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// Centre, image px.
    pub centre: Vector2<f64>,
    /// Side, image px.
    pub size: f64,
    /// Rotation of the crop's axes in the image, rad (0 = upright, positive clockwise on screen).
    pub rotation: f64,
}

impl Region {
    /// The region MediaPipe aligns on a hip centre and a scale point (image px).
    fn aligned(hip: Vector2<f64>, scale_point: Vector2<f64>) -> Region {
        let d = scale_point - hip;
        Region { centre: hip, size: 2.0 * d.norm() * ROI_SCALE, rotation: std::f64::consts::FRAC_PI_2 - (-d.y).atan2(d.x) }
    }

    /// The image point of a crop point given as fractions of the side, `(-0.5, -0.5)` the crop's
    /// top-left corner.
    fn to_image(self, crop: Vector2<f64>) -> Vector2<f64> {
        self.centre + self.size * self.rotation_matrix() * crop
    }

    /// The crop fractions of an image point.
    fn to_crop(self, image: Vector2<f64>) -> Vector2<f64> {
        self.rotation_matrix().transpose() * (image - self.centre) / self.size
    }

    fn rotation_matrix(&self) -> Matrix2<f64> {
        let (s, c) = self.rotation.sin_cos();
        Matrix2::new(c, -s, s, c)
    }
}

/// What BlazePose sees of the person in one image.
#[derive(Clone, Debug)]
pub struct PoseObservation {
    /// The 33 keypoints, in [`KEYPOINT_NAMES`] order.
    pub keypoints: Vec<Keypoint>,
    /// The person's mask, the image's size.
    pub mask: Mask,
    /// The landmark model's probability that a person is in its region.
    pub presence: f64,
    /// Whether the detector ran for this image (the region was not carried from the last one).
    pub detected: bool,
}

/// The two models, loaded.
pub struct PoseModels {
    detector: Session,
    landmarks: Session,
    anchors: Vec<Vector2<f32>>,
}

/// Reads a model file after checking it against [`CHECKSUMS`].
fn checked_model(dir: &Path, name: &str) -> Result<Vec<u8>, VisionError> {
    let path = dir.join(name);
    let bytes = std::fs::read(&path).map_err(|e| VisionError::io(&path, e))?;
    let expected = CHECKSUMS
        .lines()
        .find_map(|line| line.split_once("  ").filter(|(_, file)| file.trim() == name).map(|(sum, _)| sum.to_string()))
        .ok_or_else(|| VisionError::Invalid(format!("models/blazepose/SHA256SUMS lists no {name}")))?;
    let actual: String = Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect();
    if actual != expected {
        return Err(VisionError::format(&path, format!("sha256 {actual} is not the {expected} of models/blazepose/SHA256SUMS (a changed or truncated model)")));
    }
    Ok(bytes)
}

fn ort_error(what: &str, e: impl std::fmt::Display) -> VisionError {
    VisionError::Invalid(format!("{what}: {e}"))
}

impl PoseModels {
    /// Loads the detector and landmark model from `dir` (checked against their checksums) into
    /// ONNX Runtime, one thread each.
    pub fn load(dir: &Path) -> Result<PoseModels, VisionError> {
        let library = onnxruntime_library();
        if !library.exists() {
            return Err(VisionError::io(&library, "no ONNX Runtime library (run `bash scripts/install-onnxruntime.sh`, or set ORT_DYLIB_PATH)"));
        }
        // ONNX Runtime allows one environment a process: made by the first load, shared after.
        static ENVIRONMENT: std::sync::Mutex<Option<ort::environment::Environment>> = std::sync::Mutex::new(None);
        let mut shared = ENVIRONMENT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if shared.is_none() {
            let made = ort::init_from(&library).map_err(|e| ort_error(&library.display().to_string(), e))?.build().map_err(|e| ort_error("ONNX Runtime", e))?;
            *shared = Some(made);
        }
        let environment = shared.as_ref().expect("made above");
        let session = |name: &str| -> Result<Session, VisionError> {
            let bytes = checked_model(dir, name)?;
            let failed = |e: ort::Error| ort_error(&dir.join(name).display().to_string(), e);
            Session::builder(environment)
                .map_err(failed)?
                .with_intra_threads(1)
                .map_err(|e| failed(e.into()))?
                .commit_from_memory(&bytes)
                .map_err(failed)
        };
        Ok(PoseModels { detector: session(DETECTOR_FILE)?, landmarks: session(LANDMARK_FILE)?, anchors: detector_anchors() })
    }

    /// The best person detection in the image, as the region of interest for the landmark
    /// model, or None.
    fn detect(&mut self, image: &RgbImage) -> Result<Option<Region>, VisionError> {
        let (width, height) = (image.width() as f64, image.height() as f64);
        let scale = DETECTOR_SIDE as f64 / width.max(height);
        let (w, h) = ((width * scale).round().max(1.0) as u32, (height * scale).round().max(1.0) as u32);
        let small = image::imageops::resize(image, w, h, image::imageops::FilterType::Triangle);
        let (pad_x, pad_y) = ((DETECTOR_SIDE as u32 - w) / 2, (DETECTOR_SIDE as u32 - h) / 2);
        let mut input = vec![0f32; DETECTOR_SIDE * DETECTOR_SIDE * 3];
        for (x, y, pixel) in small.enumerate_pixels() {
            let at = (((y + pad_y) as usize) * DETECTOR_SIDE + (x + pad_x) as usize) * 3;
            for c in 0..3 {
                input[at + c] = pixel[c] as f32 / 127.5 - 1.0;
            }
        }
        let tensor = Tensor::from_array(([1usize, DETECTOR_SIDE, DETECTOR_SIDE, 3], input)).map_err(|e| ort_error("detector input", e))?;
        let outputs = self.detector.run(ort::inputs![tensor]).map_err(|e| ort_error("detector", e))?;
        let (_, first) = outputs[0].try_extract_tensor::<f32>().map_err(|e| ort_error("detector boxes", e))?;
        let (_, second) = outputs[1].try_extract_tensor::<f32>().map_err(|e| ort_error("detector scores", e))?;
        // Boxes (12 values an anchor) and scores (one), told apart by their sizes.
        let (boxes, scores) = if first.len() == 12 * self.anchors.len() { (first, second) } else { (second, first) };
        if boxes.len() != 12 * self.anchors.len() || scores.len() != self.anchors.len() {
            return Err(VisionError::Invalid(format!("{DETECTOR_FILE}: outputs of unexpected sizes ({}, {})", first.len(), second.len())));
        }
        let detections = decode_detections(boxes, scores, &self.anchors);
        let Some(best) = merge_best(&detections) else { return Ok(None) };
        // Letterbox fractions back to image pixels.
        let to_image = |p: Vector2<f32>| Vector2::new((p.x as f64 * DETECTOR_SIDE as f64 - pad_x as f64) / scale, (p.y as f64 * DETECTOR_SIDE as f64 - pad_y as f64) / scale);
        Ok(Some(Region::aligned(to_image(best.keypoints[0]), to_image(best.keypoints[1]))))
    }

    /// Runs the landmark model on a region: the keypoints, the next frame's region, the mask
    /// and the pose flag.
    fn landmarks(&mut self, image: &RgbImage, region: &Region) -> Result<(PoseObservation, Region), VisionError> {
        let mut input = vec![0f32; LANDMARK_SIDE * LANDMARK_SIDE * 3];
        for v in 0..LANDMARK_SIDE {
            for u in 0..LANDMARK_SIDE {
                let crop = Vector2::new((u as f64 + 0.5) / LANDMARK_SIDE as f64 - 0.5, (v as f64 + 0.5) / LANDMARK_SIDE as f64 - 0.5);
                let p = region.to_image(crop);
                let rgb = bilinear_rgb(image, p.x, p.y);
                let at = (v * LANDMARK_SIDE + u) * 3;
                for c in 0..3 {
                    input[at + c] = rgb[c] / 255.0;
                }
            }
        }
        let tensor = Tensor::from_array(([1usize, LANDMARK_SIDE, LANDMARK_SIDE, 3], input)).map_err(|e| ort_error("landmark input", e))?;
        let outputs = self.landmarks.run(ort::inputs![tensor]).map_err(|e| ort_error("landmark model", e))?;
        let (_, rows) = outputs[0].try_extract_tensor::<f32>().map_err(|e| ort_error("landmarks", e))?;
        let (_, flag) = outputs[1].try_extract_tensor::<f32>().map_err(|e| ort_error("pose flag", e))?;
        let (_, segmentation) = outputs[2].try_extract_tensor::<f32>().map_err(|e| ort_error("segmentation", e))?;
        if rows.len() != LANDMARK_ROWS * LANDMARK_VALUES || segmentation.len() != LANDMARK_SIDE * LANDMARK_SIDE || flag.is_empty() {
            return Err(VisionError::Invalid(format!("{LANDMARK_FILE}: outputs of unexpected sizes ({}, {}, {})", rows.len(), flag.len(), segmentation.len())));
        }
        let point = |i: usize| {
            let row = &rows[i * LANDMARK_VALUES..(i + 1) * LANDMARK_VALUES];
            region.to_image(Vector2::new(row[0] as f64 / LANDMARK_SIDE as f64 - 0.5, row[1] as f64 / LANDMARK_SIDE as f64 - 0.5))
        };
        let keypoints = (0..KEYPOINT_NAMES.len())
            .map(|i| {
                let p = point(i);
                Keypoint { x: p.x, y: p.y, visibility: sigmoid(rows[i * LANDMARK_VALUES + 3] as f64) }
            })
            .collect();
        let mask = crop_mask_to_image(segmentation, region, image.width(), image.height());
        let next = Region::aligned(point(33), point(34));
        Ok((PoseObservation { keypoints, mask, presence: flag[0] as f64, detected: false }, next))
    }
}

/// Follows one person through the frames of one view.
pub struct PoseTracker {
    region: Option<Region>,
}

impl Default for PoseTracker {
    fn default() -> Self {
        PoseTracker::new()
    }
}

impl PoseTracker {
    /// A tracker that will detect the person in its first image.
    pub fn new() -> PoseTracker {
        PoseTracker { region: None }
    }

    /// The person in the next image, or None when none is found (the detector then runs again
    /// on the next image).
    pub fn observe(&mut self, models: &mut PoseModels, image: &RgbImage) -> Result<Option<PoseObservation>, VisionError> {
        let mut detected = false;
        for _ in 0..2 {
            let region = match self.region {
                Some(region) => region,
                None => {
                    detected = true;
                    match models.detect(image)? {
                        Some(region) => region,
                        None => return Ok(None),
                    }
                }
            };
            let (mut observation, next) = models.landmarks(image, &region)?;
            if observation.presence >= PRESENCE_THRESHOLD as f64 {
                self.region = Some(next);
                observation.detected = detected;
                return Ok(Some(observation));
            }
            self.region = None;
            if detected {
                break;
            }
        }
        Ok(None)
    }
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// A detection in letterbox fractions.
struct Detection {
    score: f32,
    /// Box min and max corners.
    min: Vector2<f32>,
    max: Vector2<f32>,
    /// Keypoint 0 the hip centre, 1 the scale point, then 2 more.
    keypoints: [Vector2<f32>; 4],
}

/// The SSD anchor centres of the detector (fractions of its input): feature maps of 28, 14 and
/// 7 cells a side with 2, 2 and 6 anchors a cell, row by row.
fn detector_anchors() -> Vec<Vector2<f32>> {
    let mut anchors = Vec::with_capacity(2254);
    for (cells, per_cell) in [(28usize, 2usize), (14, 2), (7, 6)] {
        for y in 0..cells {
            for x in 0..cells {
                let centre = Vector2::new((x as f32 + 0.5) / cells as f32, (y as f32 + 0.5) / cells as f32);
                anchors.extend(std::iter::repeat_n(centre, per_cell));
            }
        }
    }
    anchors
}

/// The detections whose score passes [`DETECTION_THRESHOLD`].
fn decode_detections(boxes: &[f32], scores: &[f32], anchors: &[Vector2<f32>]) -> Vec<Detection> {
    let side = DETECTOR_SIDE as f32;
    anchors
        .iter()
        .zip(scores)
        .zip(boxes.chunks_exact(12))
        .filter_map(|((anchor, &logit), raw)| {
            let score = 1.0 / (1.0 + (-logit.clamp(-100.0, 100.0)).exp());
            (score > DETECTION_THRESHOLD).then(|| {
                let at = |i: usize| Vector2::new(raw[i] / side, raw[i + 1] / side) + anchor;
                let centre = at(0);
                let half = Vector2::new(raw[2], raw[3]) / side / 2.0;
                Detection { score, min: centre - half, max: centre + half, keypoints: [at(4), at(6), at(8), at(10)] }
            })
        })
        .collect()
}

fn iou(a: &Detection, b: &Detection) -> f32 {
    let overlap = (a.max.inf(&b.max) - a.min.sup(&b.min)).map(|v| v.max(0.0));
    let area = |d: &Detection| (d.max.x - d.min.x) * (d.max.y - d.min.y);
    let intersection = overlap.x * overlap.y;
    intersection / (area(a) + area(b) - intersection).max(f32::EPSILON)
}

/// The best detection merged, by score-weighted averaging, with those overlapping it (MediaPipe's
/// weighted non-maximum suppression, for the one person kept).
fn merge_best(detections: &[Detection]) -> Option<Detection> {
    let best = detections.iter().max_by(|a, b| a.score.total_cmp(&b.score))?;
    let cluster: Vec<&Detection> = detections.iter().filter(|d| iou(d, best) > MERGE_IOU).collect();
    let total: f32 = cluster.iter().map(|d| d.score).sum();
    let mean = |f: &dyn Fn(&Detection) -> Vector2<f32>| cluster.iter().map(|d| f(d) * d.score).sum::<Vector2<f32>>() / total;
    Some(Detection {
        score: best.score,
        min: mean(&|d| d.min),
        max: mean(&|d| d.max),
        keypoints: [mean(&|d| d.keypoints[0]), mean(&|d| d.keypoints[1]), mean(&|d| d.keypoints[2]), mean(&|d| d.keypoints[3])],
    })
}

/// The image's colour at a point, bilinear, the border replicated.
fn bilinear_rgb(image: &RgbImage, x: f64, y: f64) -> [f32; 3] {
    let (w, h) = (image.width() as i64, image.height() as i64);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
    let pixel = |xi: i64, yi: i64| image.get_pixel(xi.clamp(0, w - 1) as u32, yi.clamp(0, h - 1) as u32).0;
    let (x0, y0) = (x0 as i64, y0 as i64);
    let (a, b, c, d) = (pixel(x0, y0), pixel(x0 + 1, y0), pixel(x0, y0 + 1), pixel(x0 + 1, y0 + 1));
    std::array::from_fn(|k| {
        let top = a[k] as f32 * (1.0 - fx) + b[k] as f32 * fx;
        let bottom = c[k] as f32 * (1.0 - fx) + d[k] as f32 * fx;
        top * (1.0 - fy) + bottom * fy
    })
}

/// The crop's mask logits resampled (bilinear) onto the whole image: foreground where the logit
/// is positive (probability above one half).
fn crop_mask_to_image(logits: &[f32], region: &Region, width: u32, height: u32) -> Mask {
    let mut mask = Mask::new(width, height);
    let side = LANDMARK_SIDE as f64;
    let logit = |u: i64, v: i64| logits[(v.clamp(0, LANDMARK_SIDE as i64 - 1) as usize) * LANDMARK_SIDE + u.clamp(0, LANDMARK_SIDE as i64 - 1) as usize];
    // The image rows and columns the rotated square can cover.
    let reach = region.size * std::f64::consts::FRAC_1_SQRT_2;
    let (x0, x1) = (((region.centre.x - reach).floor().max(0.0)) as u32, ((region.centre.x + reach).ceil().min(width as f64 - 1.0)).max(0.0) as u32);
    let (y0, y1) = (((region.centre.y - reach).floor().max(0.0)) as u32, ((region.centre.y + reach).ceil().min(height as f64 - 1.0)).max(0.0) as u32);
    for y in y0..=y1.min(height.saturating_sub(1)) {
        for x in x0..=x1.min(width.saturating_sub(1)) {
            let crop = region.to_crop(Vector2::new(x as f64, y as f64));
            if crop.x.abs() >= 0.5 || crop.y.abs() >= 0.5 {
                continue;
            }
            let (u, v) = ((crop.x + 0.5) * side - 0.5, (crop.y + 0.5) * side - 0.5);
            let (u0, v0) = (u.floor(), v.floor());
            let (fu, fv) = ((u - u0) as f32, (v - v0) as f32);
            let (u0, v0) = (u0 as i64, v0 as i64);
            let top = logit(u0, v0) * (1.0 - fu) + logit(u0 + 1, v0) * fu;
            let bottom = logit(u0, v0 + 1) * (1.0 - fu) + logit(u0 + 1, v0 + 1) * fu;
            if top * (1.0 - fv) + bottom * fv > 0.0 {
                mask.set(x, y);
            }
        }
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchors_cover_the_three_feature_maps() {
        let anchors = detector_anchors();
        assert_eq!(anchors.len(), 2254);
        assert_eq!(anchors[0], Vector2::new(0.5 / 28.0, 0.5 / 28.0));
        assert_eq!(anchors[2253], Vector2::new(6.5 / 7.0, 6.5 / 7.0));
    }

    #[test]
    fn an_upright_region_is_unrotated_and_maps_crop_points_back() {
        let region = Region::aligned(Vector2::new(500.0, 900.0), Vector2::new(500.0, 500.0));
        assert!(region.rotation.abs() < 1e-12);
        assert!((region.size - 1000.0).abs() < 1e-9);
        // The crop's top centre is above the hip; a body lying with its head to the right turns
        // the crop's up to the image's right.
        assert!((region.to_image(Vector2::new(0.0, -0.5)) - Vector2::new(500.0, 400.0)).norm() < 1e-9);
        let lying = Region::aligned(Vector2::new(500.0, 900.0), Vector2::new(900.0, 900.0));
        assert!((lying.to_image(Vector2::new(0.0, -0.5)) - Vector2::new(1000.0, 900.0)).norm() < 1e-9);
        let p = Vector2::new(0.2, -0.1);
        assert!((lying.to_crop(lying.to_image(p)) - p).norm() < 1e-12);
    }

    #[test]
    fn checksums_refuse_a_changed_model() {
        let dir = std::env::temp_dir().join(format!("dynatrack-models-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(DETECTOR_FILE), b"not a model").unwrap();
        let err = checked_model(&dir, DETECTOR_FILE).unwrap_err().to_string();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(err.contains("pose_detection.onnx") && err.contains("SHA256SUMS"), "{err}");
        assert!(checked_model(&default_models_dir(), LANDMARK_FILE).is_ok());
    }
}
