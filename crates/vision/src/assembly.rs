//! A sequence folder from calibrated recordings (what `dynatrack sequence` does): the recordings
//! matched to the calibration's cameras, each observed through BlazePose ([`observe_recording`]:
//! person masks and keypoints), their time offsets (given, or estimated from the keypoints'
//! agreement through the calibration: [`estimate_offsets`]), the frames every view sees at the
//! sequence's rate, the floor, and the folder written: masks, keypoints, the recorded images of
//! the frames kept (JPEG, for overlays) and `sequence.json`.

use crate::{
    estimate_offsets, keypoint_track_to_json, load_calibration, lower_world, lowest_foot_height, observe_recording, save_jpeg, Camera, Floor, FrameSource, Keypoint,
    PoseModels, Sequence, SequenceView, ViewObservations, VisionError,
};
use std::path::{Path, PathBuf};

/// Largest amount by which a video may be smaller than its calibration's image and still match:
/// codecs store images in 16-pixel blocks and crop the last block at the right and bottom (the
/// principal point is unchanged by such a crop).
pub const CODEC_CROP_PX: u32 = 16;

/// Where the ground plane z = 0 of a sequence is (named `calibration` and `feet`:
/// [`clap::ValueEnum`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FloorFrom {
    /// The calibration's world frame (z up).
    Calibration,
    /// The lowest triangulated heels and toes of the sequence.
    Feet,
}

/// The recordings of one sequence and how to make it.
#[derive(Clone, Debug)]
pub struct Recordings {
    /// One per camera: video files or folders of frames. A recording named after a camera
    /// (`cam01.mp4`, folder `cam01`) is that camera's; otherwise they are matched in order.
    pub videos: Vec<PathBuf>,
    /// Calibration files (see [`load_calibration`]).
    pub calibration: Vec<PathBuf>,
    /// The BlazePose models' folder.
    pub models: PathBuf,
    /// Frames `[A, B)` of the first recording (the others shifted by their offsets); None: all.
    pub frames: Option<(usize, usize)>,
    /// The sequence's rate, frames/s: the recordings' (None, for videos) or a whole fraction of
    /// it; required for folders of frames, whose rate it then is.
    pub fps: Option<f64>,
    /// The recordings' offsets against the first, frames (recording v's frame `t + offset` shows
    /// the first's frame `t`); None: estimated.
    pub offsets: Option<Vec<i64>>,
    /// Largest offset searched when estimating, frames.
    pub max_offset: usize,
    /// Where the floor is.
    pub floor: FloorFrom,
}

impl Recordings {
    /// `videos` with `calibration`, every other setting at its default (the models shipped, all
    /// frames at the recordings' rate, offsets estimated within 30 frames, the calibration's
    /// floor).
    pub fn new(videos: Vec<PathBuf>, calibration: Vec<PathBuf>) -> Self {
        Recordings { videos, calibration, models: crate::default_models_dir(), frames: None, fps: None, offsets: None, max_offset: 30, floor: FloorFrom::Calibration }
    }
}

/// What became of one recording.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AssembledView {
    /// The camera's name.
    pub camera: String,
    /// The recording's image size, px.
    pub size: [u32; 2],
    /// Whether the recording is smaller than its calibration by a codec's crop.
    pub cropped_from_calibration: bool,
    /// Its offset against the first recording, frames.
    pub offset_frames: i64,
    /// The median two-view error at the offset estimated, px (None when given).
    pub offset_median_error_px: Option<f64>,
    /// Frames observed.
    pub frames_observed: usize,
    /// Of those, frames without a person.
    pub frames_without_person: usize,
    /// Frames on which the person detector ran.
    pub detector_runs: usize,
    /// Frames observed per second of decoding and observing.
    pub frames_per_s: f64,
}

/// The sequence made.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Assembly {
    /// Frames kept.
    pub frames: usize,
    /// The sequence's rate, frames/s.
    pub fps: f64,
    /// Whether the offsets were estimated.
    pub offsets_estimated: bool,
    /// The floor.
    pub floor: Floor,
    /// Each recording's, in order.
    pub views: Vec<AssembledView>,
}

/// Makes the sequence of `recordings` in the folder `dir` (which must not hold one already),
/// calling `progress(view, frames observed of it, frames to observe if known)` as each
/// recording is observed. Errors name the recording, the frame or the setting.
pub fn assemble_sequence(recordings: &Recordings, dir: &Path, mut progress: impl FnMut(usize, usize, Option<usize>)) -> Result<Assembly, VisionError> {
    let Recordings { videos, calibration, models, frames: range, fps, offsets: given_offsets, max_offset, floor } = recordings;
    let invalid = |message: String| VisionError::Invalid(message);
    let first_video = videos.first().ok_or_else(|| invalid("no recordings".into()))?;
    let first_calibration = calibration.first().ok_or_else(|| invalid("no calibration files".into()))?;
    if let Some(offsets) = given_offsets {
        if offsets.len() != videos.len() {
            return Err(invalid(format!("{} offsets for {} recordings", offsets.len(), videos.len())));
        }
    }
    if let Some(folder) = videos.iter().find(|v| v.is_dir()).filter(|_| fps.is_none()) {
        return Err(VisionError::NoFrameRate { recording: folder.clone() });
    }
    // A size for the calibration formats that hold none: the first recording's, checked below.
    let first_size = FrameSource::open(first_video)?.next_frame()?.map(|image| (image.width(), image.height())).ok_or_else(|| VisionError::format(first_video, "no frames"))?;
    let cameras = match_cameras(videos, load_calibration(calibration, Some(first_size))?, first_calibration)?;

    // Frames read from each recording: the range, widened by the largest offset searched.
    let margin = given_offsets.as_ref().map_or(*max_offset, |offsets| offsets.iter().map(|o| o.unsigned_abs() as usize).max().unwrap_or(0));
    let (first, end) = match range {
        Some((a, b)) => (a.saturating_sub(margin), Some(b + margin)),
        None => (0, None),
    };
    // Every frame observed is kept as a JPEG until the frames kept are known.
    let observed_images = |camera: &Camera| dir.join("observed").join(&camera.name);
    let mut views: Vec<ViewObservations> = Vec::new();
    for (v, (video, camera)) in videos.iter().zip(&cameras).enumerate() {
        let mut models = PoseModels::load(models)?;
        let images = observed_images(camera);
        std::fs::create_dir_all(&images).map_err(|e| VisionError::io(&images, e))?;
        views.push(observe_recording(video, &mut models, first, end, |at, image| {
            progress(v, at + 1, end.map(|e| e - first));
            save_jpeg(image, &images.join(format!("{at:06}.jpg")))
        })?);
    }
    let fitted: Vec<(Camera, bool)> = cameras.iter().zip(&views).zip(videos).map(|((camera, view), video)| fit_camera(camera, view.size, video)).collect::<Result<_, _>>()?;

    // The recordings' rate, and the step between sequence frames.
    let source_rate = match (views[0].rate, fps) {
        (Some(rate), _) => rate,
        (None, Some(fps)) => *fps,
        (None, None) => return Err(VisionError::NoFrameRate { recording: first_video.clone() }),
    };
    if let Some((v, rate)) = views.iter().enumerate().find_map(|(v, view)| view.rate.filter(|r| (r - source_rate).abs() > 1e-6 * source_rate).map(|r| (v, r))) {
        return Err(invalid(format!("{}: {rate} frames/s, but {} is {source_rate} frames/s: the recordings must share one rate", videos[v].display(), first_video.display())));
    }
    let rate = fps.unwrap_or(source_rate);
    let step = source_rate / rate;
    if step < 1.0 - 1e-9 || (step - step.round()).abs() > 1e-6 {
        return Err(invalid(format!("a sequence rate of {rate} frames/s must be the recordings' {source_rate} frames/s divided by a whole number")));
    }
    let step = step.round() as usize;

    // Offsets, in frames of the recordings, and the median two-view error reached (estimated).
    let (offsets, agreements): (Vec<i64>, Vec<Option<f64>>) = match given_offsets {
        Some(offsets) => (offsets.clone(), vec![None; offsets.len()]),
        None => {
            let tracks: Vec<_> = views.iter().map(|v| v.keypoints.clone()).collect();
            let cameras: Vec<Camera> = fitted.iter().map(|(c, _)| c.clone()).collect();
            let mut offsets = Vec::new();
            let mut agreements = Vec::new();
            for (found, video) in estimate_offsets(&cameras, &tracks, *max_offset).into_iter().zip(videos) {
                let (lag, error) = found.ok_or_else(|| VisionError::NoOffset { recording: video.clone() })?;
                offsets.push(lag);
                agreements.push(Some(error));
            }
            (offsets, agreements)
        }
    };

    // The first recording's frames kept: in the range, on the step, seen by every view.
    let (from, to) = range.unwrap_or((0, views[0].keypoints.len()));
    let index = |v: usize, t: usize| -> Option<usize> {
        let at = usize::try_from(t as i64 + offsets[v]).ok()?.checked_sub(first)?;
        (at < views[v].keypoints.len()).then_some(at)
    };
    // Each frame kept: its frame in the first recording, and its position among each view's
    // observed frames.
    let kept: Vec<(usize, Vec<usize>)> = (from..to).step_by(step).filter_map(|t| Some((t, (0..views.len()).map(|v| index(v, t)).collect::<Option<Vec<_>>>()?))).collect();
    if kept.is_empty() {
        let frames = range.map_or("the recordings".into(), |(a, b)| format!("frames {a}:{b}"));
        return Err(invalid(format!("no frame of {frames} is in every recording once the offsets ({offsets:?}) are applied")));
    }

    // The floor.
    let cameras: Vec<Camera> = fitted.iter().map(|(c, _)| c.clone()).collect();
    let frame_keypoints: Vec<Vec<Option<&Vec<Keypoint>>>> = kept.iter().map(|(_, at)| at.iter().zip(&views).map(|(&at, view)| view.keypoints[at].as_ref()).collect()).collect();
    let lowest = lowest_foot_height(&cameras, &frame_keypoints);
    let (cameras, floor) = match (floor, lowest) {
        (FloorFrom::Feet, Some(height)) => (lower_world(&cameras, height), Floor { source: "feet".into(), lowest_foot_m: Some(0.0) }),
        (FloorFrom::Feet, None) => return Err(VisionError::FeetNotSeen),
        (FloorFrom::Calibration, _) => (cameras, Floor { source: "calibration".into(), lowest_foot_m: lowest }),
    };

    // The folder.
    let create = |folder: &Path| std::fs::create_dir_all(folder).map_err(|e| VisionError::io(folder, e));
    let mut sequence_views = Vec::new();
    for (v, camera) in cameras.iter().enumerate() {
        create(&dir.join("masks").join(&camera.name))?;
        create(&dir.join("images").join(&camera.name))?;
        create(&dir.join("keypoints"))?;
        let (mut masks, mut images, mut track) = (Vec::new(), Vec::new(), Vec::new());
        for (i, (_, at)) in kept.iter().enumerate() {
            let at = at[v];
            let mask = PathBuf::from(format!("masks/{}/{i:06}.png", camera.name));
            views[v].masks[at].save_png(&dir.join(&mask))?;
            masks.push(mask);
            track.push(views[v].keypoints[at].clone());
            let image = PathBuf::from(format!("images/{}/{i:06}.jpg", camera.name));
            let observed = observed_images(&fitted[v].0).join(format!("{at:06}.jpg"));
            std::fs::rename(&observed, dir.join(&image)).map_err(|e| VisionError::io(&observed, e))?;
            images.push(image);
        }
        let keypoints = PathBuf::from(format!("keypoints/{}.json", camera.name));
        std::fs::write(dir.join(&keypoints), keypoint_track_to_json(&track)).map_err(|e| VisionError::io(&dir.join(&keypoints), e))?;
        sequence_views.push(SequenceView { camera: camera.name.clone(), masks, images: Some(images), keypoints: Some(keypoints), time_offset_s: offsets[v] as f64 / source_rate });
    }
    let observed = dir.join("observed");
    std::fs::remove_dir_all(&observed).map_err(|e| VisionError::io(&observed, e))?;
    let times_s: Vec<f64> = kept.iter().map(|(t, _)| (t - kept[0].0) as f64 / source_rate).collect();
    let sequence = Sequence { dir: dir.to_path_buf(), cameras: cameras.clone(), views: sequence_views, times_s, scene: Some(serde_json::json!("flat")), floor: Some(floor.clone()), ground_truth: None };
    sequence.save()?;

    let views = views
        .iter()
        .zip(&cameras)
        .enumerate()
        .map(|(v, (view, camera))| AssembledView {
            camera: camera.name.clone(),
            size: [view.size.0, view.size.1],
            cropped_from_calibration: fitted[v].1,
            offset_frames: offsets[v],
            offset_median_error_px: agreements[v],
            frames_observed: view.keypoints.len(),
            frames_without_person: view.keypoints.iter().filter(|k| k.is_none()).count(),
            detector_runs: view.detections,
            frames_per_s: view.keypoints.len() as f64 / view.seconds.max(1e-9),
        })
        .collect();
    Ok(Assembly { frames: kept.len(), fps: rate, offsets_estimated: given_offsets.is_none(), floor, views })
}

/// The cameras of the recordings, in their order: by name where every recording is named after
/// a camera, else in the calibration's order (`calibration` names the file in errors).
fn match_cameras(videos: &[PathBuf], cameras: Vec<Camera>, calibration: &Path) -> Result<Vec<Camera>, VisionError> {
    let stem = |p: &PathBuf| {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        name.split('.').next().unwrap_or_default().to_string()
    };
    let by_name: Option<Vec<Camera>> = videos.iter().map(|v| cameras.iter().find(|c| c.name == stem(v)).cloned()).collect();
    if let Some(matched) = by_name {
        return Ok(matched);
    }
    match cameras.len().cmp(&videos.len()) {
        std::cmp::Ordering::Less => Err(VisionError::format(calibration, format!("{} cameras for {} recordings", cameras.len(), videos.len()))),
        std::cmp::Ordering::Greater => Err(VisionError::format(calibration, format!("{} cameras for {} recordings: name each recording after its camera to choose", cameras.len(), videos.len()))),
        std::cmp::Ordering::Equal => Ok(cameras),
    }
}

/// The camera for a recording of `size`: the calibration's own when the sizes agree, or within a
/// codec's crop of the right and bottom edges (the flag says which).
fn fit_camera(camera: &Camera, size: (u32, u32), video: &Path) -> Result<(Camera, bool), VisionError> {
    let fits = |calibrated: u32, recorded: u32| recorded <= calibrated && calibrated - recorded < CODEC_CROP_PX;
    if (camera.width, camera.height) == size {
        return Ok((camera.clone(), false));
    }
    if fits(camera.width, size.0) && fits(camera.height, size.1) {
        return Ok((Camera { width: size.0, height: size.1, ..camera.clone() }, true));
    }
    Err(VisionError::format(video, format!("the video is {}x{} but camera {} is calibrated for {}x{}", size.0, size.1, camera.name, camera.width, camera.height)))
}
