//! `dynatrack sequence`: a sequence folder from calibrated recordings (videos or folders of
//! frames), made by [`vision::assemble_sequence`]: each view's person masks and 2D keypoints by
//! BlazePose, the views' time offsets (estimated from the keypoints' agreement through the
//! calibration, or given), the cameras, the floor, and the recorded images of the frames kept
//! (for overlays).

use crate::output::Outputs;
use crate::progress::progress;
use anyhow::{bail, Result};
use std::path::PathBuf;
use vision::{assemble_sequence, default_models_dir, FloorFrom, Recordings};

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
    #[arg(long, value_enum, default_value = "calibration")]
    floor: FloorFrom,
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
        SequenceArgs { videos, calib: vec![calib], out, fps: None, frames: None, offsets: None, max_offset: 30, floor: FloorFrom::Calibration, models: default_models_dir(), json: false }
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

/// Runs the command.
pub fn run(args: SequenceArgs) -> Result<()> {
    let inputs: Vec<&std::path::Path> = args.videos.iter().chain(&args.calib).map(PathBuf::as_path).chain([args.models.as_path()]).collect();
    let mut outputs = Outputs::new(inputs);
    let staged = outputs.folder(&args.out)?;
    let offsets: Option<Vec<i64>> = args
        .offsets
        .as_deref()
        .map(|text| text.split(',').map(|v| v.trim().parse::<i64>().map_err(|_| anyhow::anyhow!("--offsets `{}`: `{}` is not a whole number of frames", body::quote::excerpt(text), body::quote::excerpt(v)))).collect())
        .transpose()?;
    if let Some(fps) = args.fps {
        body::bounds::positive("--fps", fps, 1000.0)?;
    }
    let recordings = Recordings {
        videos: args.videos.clone(),
        calibration: args.calib.clone(),
        models: args.models.clone(),
        frames: args.frames.as_deref().map(parse_range).transpose()?,
        fps: args.fps,
        offsets,
        max_offset: args.max_offset,
        floor: args.floor,
    };
    let mut bar: Option<(usize, indicatif::ProgressBar)> = None;
    let assembly = assemble_sequence(&recordings, &staged, |view, observed, total| {
        if bar.as_ref().is_none_or(|(v, _)| *v != view) {
            if let Some((_, done)) = bar.take() {
                done.finish_and_clear();
            }
            bar = Some((view, progress(total.unwrap_or(0) as u64, &format!("observing {}", args.videos[view].display()), args.json)));
        }
        if let Some((_, current)) = &bar {
            current.set_position(observed as u64);
        }
    })?;
    if let Some((_, done)) = bar {
        done.finish_and_clear();
    }
    outputs.publish()?;

    if args.json {
        println!("{}", serde_json::to_string(&assembly)?);
    } else {
        for view in &assembly.views {
            let crop = if view.cropped_from_calibration { " (within a codec's crop of the calibration's size)" } else { "" };
            let how = match view.offset_median_error_px {
                Some(e) => format!("estimated, median two-view error {e:.1} px"),
                None => "given".into(),
            };
            println!(
                "{}: {}x{}{crop}, offset {} frames ({how}), {} frames observed ({} without a person, detector run {} times), {:.1} frames/s",
                view.camera, view.size[0], view.size[1], view.offset_frames, view.frames_observed, view.frames_without_person, view.detector_runs, view.frames_per_s
            );
        }
        let lowest = assembly.floor.lowest_foot_m.map_or("never seen in two views".into(), |h| format!("lowest feet at {h:.3} m"));
        println!("floor from the {}: {lowest}", assembly.floor.source);
        println!("wrote {} frames at {} frames/s to {}", assembly.frames, assembly.fps, args.out.display());
    }
    Ok(())
}
