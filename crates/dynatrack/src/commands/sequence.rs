//! `dynatrack sequence`: a sequence folder from calibrated recordings (videos or folders of
//! frames): each view's person masks and 2D keypoints by BlazePose, the views' time offsets
//! (estimated from the keypoints' agreement through the calibration, or given), the cameras, the
//! floor, and the recorded images of the frames kept (for overlays).

use crate::output::{write, Outputs};
use crate::progress::progress;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use vision::{
    default_models_dir, estimate_offsets, keypoint_track_to_json, load_calibration, lower_world, lowest_foot_height, observe_recording, Camera, Floor,
    Keypoint, PoseModels, Sequence, SequenceView, ViewObservations,
};

/// Largest amount by which a video may be smaller than its calibration's image and still match:
/// codecs store images in 16-pixel blocks and crop the last block at the right and bottom (the
/// principal point is unchanged by such a crop).
const CODEC_CROP_PX: u32 = 16;

/// Options of `dynatrack sequence`.
#[derive(clap::Args)]
pub struct SequenceArgs {
    /// The recordings, one per camera: video files (any codec ffmpeg decodes) or folders of
    /// JPEG/PNG/BMP frames (taken in name order). A recording named after a camera (`cam01.mp4`,
    /// folder `cam01`) is that camera's; otherwise they are matched to the cameras in order.
    #[arg(long, required = true, num_args = 1..)]
    videos: Vec<PathBuf>,
    /// Calibration files (Qualisys `.qca.txt`, Pose2Sim `.toml`, camera `.json`, Bouguet `.cal`,
    /// OpenCV `intri.yml` + `extri.yml`); formats without an image size take the recordings'.
    #[arg(long, required = true, num_args = 1..)]
    calib: Vec<PathBuf>,
    /// The sequence folder to write.
    #[arg(long)]
    out: PathBuf,
    /// Frame rate of the sequence, frames/s: the recordings' (the default for videos) or a
    /// whole fraction of it. Required for folders of frames, whose rate it then is.
    #[arg(long)]
    fps: Option<f64>,
    /// Frames `A:B` (from A, before B) of the first recording's; the others' are shifted by
    /// their offsets. Default: all.
    #[arg(long)]
    frames: Option<String>,
    /// The recordings' offsets against the first, frames, comma-separated (e.g. `0,-1,7,1`):
    /// recording v's frame `t + offset` shows the first's frame `t`. Default: estimated, as the
    /// lag at which the body's keypoints agree best with the first recording's through the
    /// calibration.
    #[arg(long, allow_hyphen_values = true)]
    offsets: Option<String>,
    /// Largest offset searched when estimating, frames.
    #[arg(long, default_value_t = 30)]
    max_offset: usize,
    /// Where the ground plane z = 0 is: `calibration` (the calibration's world frame, z up) or
    /// `feet` (lowered or raised to the lowest triangulated heels and toes of the sequence).
    #[arg(long, default_value = "calibration", value_parser = ["calibration", "feet"])]
    floor: String,
    /// The BlazePose models' folder.
    #[arg(long, default_value_os_t = default_models_dir())]
    models: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

impl SequenceArgs {
    /// The options of a sequence of `videos` with `calib` written to `out`, every other option
    /// at its default (the demo's).
    pub fn of_videos(videos: Vec<PathBuf>, calib: PathBuf, out: PathBuf) -> SequenceArgs {
        SequenceArgs { videos, calib: vec![calib], out, fps: None, frames: None, offsets: None, max_offset: 30, floor: "calibration".into(), models: default_models_dir(), json: false }
    }
}

/// `A:B` as a frame range.
fn parse_range(text: &str) -> Result<(usize, usize)> {
    let range = text.split_once(':').and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)));
    match range {
        Some((a, b)) if a < b => Ok((a, b)),
        _ => bail!("--frames `{}` is not A:B with A < B (frame numbers)", body::quote::excerpt(text)),
    }
}

/// The cameras of the recordings, in their order.
fn match_cameras(videos: &[PathBuf], cameras: Vec<Camera>, calib: &Path) -> Result<Vec<Camera>> {
    let stem = |p: &PathBuf| {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        name.split('.').next().unwrap_or_default().to_string()
    };
    let by_name: Option<Vec<Camera>> = videos.iter().map(|v| cameras.iter().find(|c| c.name == stem(v)).cloned()).collect();
    if let Some(matched) = by_name {
        return Ok(matched);
    }
    if cameras.len() < videos.len() {
        bail!("{}: {} cameras for {} recordings", calib.display(), cameras.len(), videos.len());
    }
    if cameras.len() > videos.len() {
        bail!("{}: {} cameras for {} recordings: name each recording after its camera to choose", calib.display(), cameras.len(), videos.len());
    }
    Ok(cameras)
}

/// The camera for a recording of `size`: the calibration's own when the sizes agree, or within a
/// codec's crop of the right and bottom edges.
fn fit_camera(camera: &Camera, size: (u32, u32), video: &Path) -> Result<(Camera, bool)> {
    let fits = |calibrated: u32, recorded: u32| recorded <= calibrated && calibrated - recorded < CODEC_CROP_PX;
    if (camera.width, camera.height) == size {
        return Ok((camera.clone(), false));
    }
    if fits(camera.width, size.0) && fits(camera.height, size.1) {
        return Ok((Camera { width: size.0, height: size.1, ..camera.clone() }, true));
    }
    bail!("{}: the video is {}x{} but camera {} is calibrated for {}x{}", video.display(), size.0, size.1, camera.name, camera.width, camera.height)
}

/// Runs the command.
pub fn run(args: SequenceArgs) -> Result<()> {
    let inputs: Vec<&Path> = args.videos.iter().chain(&args.calib).map(PathBuf::as_path).chain([args.models.as_path()]).collect();
    let mut outputs = Outputs::new(inputs);
    let staged = outputs.folder(&args.out)?;
    let range = args.frames.as_deref().map(parse_range).transpose()?;
    let given_offsets: Option<Vec<i64>> = args
        .offsets
        .as_deref()
        .map(|text| text.split(',').map(|v| v.trim().parse::<i64>().map_err(|_| anyhow::anyhow!("--offsets `{}`: `{}` is not a whole number of frames", body::quote::excerpt(text), body::quote::excerpt(v)))).collect())
        .transpose()?;
    if let Some(offsets) = &given_offsets {
        if offsets.len() != args.videos.len() {
            bail!("--offsets has {} values for {} recordings", offsets.len(), args.videos.len());
        }
    }
    if let Some(fps) = args.fps {
        body::bounds::positive("--fps", fps, 1000.0)?;
    }
    if let Some(folder) = args.videos.iter().find(|v| v.is_dir()).filter(|_| args.fps.is_none()) {
        bail!("{}: a folder of frames has no frame rate: give --fps", folder.display());
    }
    // A size for the calibration formats that hold none: the first recording's, checked below.
    let first_size = vision::FrameSource::open(&args.videos[0])?.next_frame()?.map(|image| (image.width(), image.height())).with_context(|| format!("{}: no frames", args.videos[0].display()))?;
    let calibration = load_calibration(&args.calib, Some(first_size))?;
    let cameras = match_cameras(&args.videos, calibration, &args.calib[0])?;

    // Frames read from each recording: the range, widened by the largest offset searched.
    let margin = given_offsets.as_ref().map_or(args.max_offset, |offsets| offsets.iter().map(|o| o.unsigned_abs() as usize).max().unwrap_or(0));
    let (first, end) = match range {
        Some((a, b)) => (a.saturating_sub(margin), Some(b + margin)),
        None => (0, None),
    };
    // Every frame observed is kept as a JPEG in the staging folder until the frames kept are known.
    let observed_images = |camera: &Camera| staged.join("observed").join(&camera.name);
    let mut views: Vec<ViewObservations> = Vec::new();
    for (video, camera) in args.videos.iter().zip(&cameras) {
        let mut models = PoseModels::load(&args.models)?;
        let bar = progress(end.map_or(0, |e| (e - first) as u64), &format!("observing {}", video.display()), args.json);
        let dir = observed_images(camera);
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        views.push(observe_recording(video, &mut models, first, end, |at, image| {
            bar.inc(1);
            vision::save_jpeg(image, &dir.join(format!("{at:06}.jpg")))
        })?);
        bar.finish_and_clear();
    }
    let mut fitted = Vec::new();
    for ((camera, view), video) in cameras.iter().zip(&views).zip(&args.videos) {
        fitted.push(fit_camera(camera, view.size, video)?);
    }

    // The recordings' rate, and the step between sequence frames.
    let rates: Vec<Option<f64>> = views.iter().map(|v| v.rate).collect();
    let source_rate = match (rates[0], args.fps) {
        (Some(rate), _) => rate,
        (None, Some(fps)) => fps,
        (None, None) => bail!("{}: a folder of frames has no frame rate: give --fps", args.videos[0].display()),
    };
    if let Some((v, rate)) = rates.iter().enumerate().find_map(|(v, r)| r.filter(|r| (r - source_rate).abs() > 1e-6 * source_rate).map(|r| (v, r))) {
        bail!("{}: {rate} frames/s, but {} is {source_rate} frames/s: the recordings must share one rate", args.videos[v].display(), args.videos[0].display());
    }
    let rate = args.fps.unwrap_or(source_rate);
    let step = source_rate / rate;
    if step < 1.0 - 1e-9 || (step - step.round()).abs() > 1e-6 {
        bail!("--fps {rate}: must be the recordings' {source_rate} frames/s divided by a whole number");
    }
    let step = step.round() as usize;

    // Offsets, in frames of the recordings, and the median two-view error reached (estimated).
    let (offsets, agreements): (Vec<i64>, Vec<Option<f64>>) = match &given_offsets {
        Some(offsets) => (offsets.clone(), vec![None; offsets.len()]),
        None => {
            let tracks: Vec<_> = views.iter().map(|v| v.keypoints.clone()).collect();
            let cameras: Vec<Camera> = fitted.iter().map(|(c, _)| c.clone()).collect();
            let mut offsets = Vec::new();
            let mut agreements = Vec::new();
            for (found, video) in estimate_offsets(&cameras, &tracks, args.max_offset).into_iter().zip(&args.videos) {
                let (lag, error) = found.with_context(|| format!("{}: its keypoints overlap the first recording's too little to estimate its offset: give --offsets", video.display()))?;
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
    let kept: Vec<usize> = (from..to).step_by(step).filter(|&t| (0..views.len()).all(|v| index(v, t).is_some())).collect();
    if kept.is_empty() {
        bail!("no frame of {} is in every recording once the offsets ({offsets:?}) are applied", args.frames.as_deref().unwrap_or("the recordings"));
    }

    // The floor.
    let cameras: Vec<Camera> = fitted.iter().map(|(c, _)| c.clone()).collect();
    let frame_keypoints: Vec<Vec<Option<&Vec<Keypoint>>>> = kept.iter().map(|&t| (0..views.len()).map(|v| views[v].keypoints[index(v, t).unwrap()].as_ref()).collect()).collect();
    let lowest = lowest_foot_height(&cameras, &frame_keypoints);
    let (cameras, floor) = match (args.floor.as_str(), lowest) {
        ("feet", Some(height)) => (lower_world(&cameras, height), Floor { source: "feet".into(), lowest_foot_m: Some(0.0) }),
        ("feet", None) => bail!("--floor feet: the heels and toes are never seen in two views"),
        _ => (cameras, Floor { source: "calibration".into(), lowest_foot_m: lowest }),
    };

    // The folder.
    let mut sequence_views = Vec::new();
    for (v, camera) in cameras.iter().enumerate() {
        let dir = staged.join("masks").join(&camera.name);
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let mut masks = Vec::new();
        let mut track = Vec::new();
        for (i, &t) in kept.iter().enumerate() {
            let at = index(v, t).unwrap();
            let relative = PathBuf::from(format!("masks/{}/{i:06}.png", camera.name));
            views[v].masks[at].save_png(&staged.join(&relative))?;
            masks.push(relative);
            track.push(views[v].keypoints[at].clone());
        }
        let image_dir = staged.join("images").join(&camera.name);
        std::fs::create_dir_all(&image_dir).with_context(|| format!("cannot create {}", image_dir.display()))?;
        let mut images = Vec::new();
        for (i, &t) in kept.iter().enumerate() {
            let relative = PathBuf::from(format!("images/{}/{i:06}.jpg", camera.name));
            let observed = observed_images(&fitted[v].0).join(format!("{:06}.jpg", index(v, t).unwrap()));
            std::fs::rename(&observed, staged.join(&relative)).with_context(|| format!("cannot move {} into the sequence", observed.display()))?;
            images.push(relative);
        }
        let keypoints = PathBuf::from(format!("keypoints/{}.json", camera.name));
        std::fs::create_dir_all(staged.join("keypoints")).context("cannot create the keypoints folder")?;
        write(&staged.join(&keypoints), keypoint_track_to_json(&track).as_bytes())?;
        sequence_views.push(SequenceView { camera: camera.name.clone(), masks, images: Some(images), keypoints: Some(keypoints), time_offset_s: offsets[v] as f64 / source_rate });
    }
    let observed = staged.join("observed");
    std::fs::remove_dir_all(&observed).with_context(|| format!("cannot remove {}", observed.display()))?;
    let times_s: Vec<f64> = kept.iter().map(|&t| (t - kept[0]) as f64 / source_rate).collect();
    let sequence = Sequence { dir: staged.clone(), cameras: cameras.clone(), views: sequence_views, times_s, scene: Some(serde_json::json!("flat")), floor: Some(floor.clone()), ground_truth: None };
    sequence.save()?;
    outputs.publish()?;

    let throughput: Vec<f64> = views.iter().map(|v| v.keypoints.len() as f64 / v.seconds.max(1e-9)).collect();
    if args.json {
        let per_view: Vec<serde_json::Value> = views
            .iter()
            .zip(&cameras)
            .enumerate()
            .map(|(v, (view, camera))| {
                serde_json::json!({
                    "camera": camera.name,
                    "size": [view.size.0, view.size.1],
                    "cropped_from_calibration": fitted[v].1,
                    "offset_frames": offsets[v],
                    "offset_median_error_px": agreements[v],
                    "frames_observed": view.keypoints.len(),
                    "frames_without_person": view.keypoints.iter().filter(|k| k.is_none()).count(),
                    "detector_runs": view.detections,
                    "frames_per_s": throughput[v],
                })
            })
            .collect();
        println!("{}", serde_json::json!({ "frames": kept.len(), "fps": rate, "offsets_estimated": given_offsets.is_none(), "floor": floor, "views": per_view }));
    } else {
        for (v, (view, camera)) in views.iter().zip(&cameras).enumerate() {
            let crop = if fitted[v].1 { " (within a codec's crop of the calibration's size)" } else { "" };
            let how = match agreements[v] {
                Some(e) => format!("estimated, median two-view error {e:.1} px"),
                None => "given".into(),
            };
            println!(
                "{}: {}x{}{crop}, offset {} frames ({how}), {} frames observed ({} without a person, detector run {} times), {:.1} frames/s",
                camera.name, view.size.0, view.size.1, offsets[v], view.keypoints.len(), view.keypoints.iter().filter(|k| k.is_none()).count(), view.detections, throughput[v]
            );
        }
        let lowest = floor.lowest_foot_m.map_or("never seen in two views".into(), |h| format!("lowest feet at {h:.3} m"));
        println!("floor from the {}: {lowest}", floor.source);
        println!("wrote {} frames at {rate} frames/s to {}", kept.len(), args.out.display());
    }
    Ok(())
}
