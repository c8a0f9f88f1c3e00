//! `dynatrack eval`: a track's errors against ground truth, or its reprojection against a
//! sequence's detected keypoints (real video has no ground truth: views held out of the tracking
//! are the check), and its physical plausibility.

use anyhow::{bail, Context, Result};
use body::markers::EVAL_MARKER_COUNT;
use eval::compare::{errors_against, Truth};
use eval::metrics::MeanStd;
use eval::plausibility::{plausibility_against, plausibility_of, Plausibility};
use mocap::{read_c3d, read_tracks, Motion, UpAxis};
use physics::Scene;
use std::path::PathBuf;

/// Options of `dynatrack eval`.
#[derive(clap::Args)]
pub struct EvalArgs {
    /// A track: a `dynatrack track` output folder (its frame times from `track.joints.csv`) or a
    /// `*.motion.json`.
    track: PathBuf,
    /// Ground truth: a `*.motion.json`, a 15-marker joint-track CSV or a C3D file of the markers (z up).
    #[arg(long, required_unless_present = "keypoints")]
    truth: Option<PathBuf>,
    /// A sequence with detected keypoints (from `sequence`): the track's joints projected into
    /// each of its views against them, px, per view. Views the track was not made with (`track
    /// --views`) measure its 3D accuracy where there is no ground truth.
    #[arg(long)]
    keypoints: Option<PathBuf>,
    /// Scene for the plausibility metrics: `flat`, `stairs[:…]`, `ledge[:…]` or a scene JSON file
    /// [default: the scene recorded in the track folder's `provenance.json`, else that of the
    /// sequence whose folder holds the truth or the keypoints, else flat].
    #[arg(long)]
    scene: Option<String>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// What `dynatrack eval --json` prints.
#[derive(serde::Serialize)]
pub struct EvalSummary {
    /// Frames of the track.
    pub frames: usize,
    /// Absolute 15-marker error against the truth, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub abs_mm: Option<MeanStd>,
    /// Pelvis-relative error against the truth, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rel_mm: Option<MeanStd>,
    /// The track against the keypoints of `--keypoints`, px.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reprojection_px: Option<vision::Reprojection>,
    /// Where the scene came from: `--scene`, the track's `provenance.json`, the truth's sequence, or the default flat ground.
    pub scene_from: String,
    /// The track's plausibility.
    pub plausibility: Plausibility,
    /// The truth's own, at the track's frame times (a motion truth only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth_plausibility: Option<Plausibility>,
}

/// Runs the command.
pub fn run(args: EvalArgs) -> Result<()> {
    let summary = evaluate(&args.track, args.truth.as_deref(), args.keypoints.as_deref(), args.scene.as_deref())?;
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        let errors = summary.abs_mm.as_ref().zip(summary.rel_mm.as_ref());
        println!("{}", super::quality_lines(&format!("{} frames", summary.frames), errors, summary.reprojection_px.as_ref(), &summary.plausibility, summary.truth_plausibility.as_ref()));
        println!("scene: {}", summary.scene_from);
    }
    Ok(())
}

/// The summary of `dynatrack eval TRACK [--truth TRUTH] [--keypoints SEQUENCE] [--scene SCENE]`:
/// `track` a track folder or a `*.motion.json`, as the command's options say.
pub fn evaluate(track: &std::path::Path, truth: Option<&std::path::Path>, keypoints: Option<&std::path::Path>, scene_name: Option<&str>) -> Result<EvalSummary> {
    let (motion, times_s) = if track.is_dir() {
        let motion = Motion::load(&track.join("track.motion.json"))?;
        let csv = track.join("track.joints.csv");
        let times = if csv.is_file() { read_tracks(&csv, UpAxis::Z, None)?.times_s } else { (0..motion.len()).map(|f| f as f64 / motion.fps()).collect() };
        (motion, times)
    } else {
        let motion = Motion::load(track)?;
        let times = (0..motion.len()).map(|f| f as f64 / motion.fps()).collect();
        (motion, times)
    };
    if times_s.len() != motion.len() {
        bail!("{}: {} frame times for {} poses", track.display(), times_s.len(), motion.len());
    }
    let truth_file = truth;
    let truth = truth.map(load_truth).transpose()?;
    let errors = match &truth {
        Some(truth) => {
            let markers: Vec<_> = motion.frames().iter().map(|q| motion.figure().marker_positions(q).into_iter().take(EVAL_MARKER_COUNT).collect()).collect();
            Some(errors_against(&markers, &times_s, truth)?)
        }
        None => None,
    };
    let reprojection_px = match keypoints {
        Some(dir) => {
            let sequence = vision::Sequence::load(dir)?;
            let (first, last) = (times_s[0], times_s[times_s.len() - 1]);
            if sequence.times_s[0] < first - 1e-6 || sequence.times_s[sequence.len() - 1] > last + 1e-6 {
                bail!("{}: its frames ({:.3}-{:.3} s) reach beyond the track's ({first:.3}-{last:.3} s)", dir.display(), sequence.times_s[0], sequence.times_s[sequence.len() - 1]);
            }
            let poses: Vec<body::Q> = sequence.times_s.iter().map(|&t| motion.pose_at(t)).collect();
            let found = vision::track_reprojection(&sequence, motion.figure(), &poses)?;
            Some(found.with_context(|| format!("{}: no detected keypoints to compare with", dir.display()))?)
        }
        None => None,
    };
    let (scene, scene_from) = scene(track, truth_file, keypoints, scene_name)?;
    let (plausibility, truth_plausibility) = match &truth {
        Some(Truth::Motion(truth)) => {
            let truth_poses: Vec<_> = times_s.iter().map(|&t| truth.pose_at(t)).collect();
            let (track, truth) = plausibility_against(motion.figure(), motion.frames(), truth.figure(), &truth_poses, &times_s, &scene);
            (track, Some(truth))
        }
        _ => (plausibility_of(motion.figure(), motion.frames(), &times_s, &scene), None),
    };
    Ok(EvalSummary {
        frames: motion.len(),
        abs_mm: errors.as_ref().map(|e| MeanStd::from(e.absolute())),
        rel_mm: errors.as_ref().map(|e| MeanStd::from(e.relative())),
        reprojection_px,
        scene_from,
        plausibility,
        truth_plausibility,
    })
}

/// Ground truth by its file's extension: a joint-track CSV, a C3D of the markers, else a motion.
fn load_truth(path: &std::path::Path) -> Result<Truth> {
    let name = path.to_string_lossy().to_ascii_lowercase();
    Ok(if name.ends_with(".csv") {
        Truth::Tracks(read_tracks(path, UpAxis::Z, None)?)
    } else if name.ends_with(".c3d") {
        Truth::Tracks(read_c3d(path, UpAxis::Z, None)?)
    } else {
        Truth::Motion(Motion::load(path)?)
    })
}

/// The scene of the plausibility metrics and where it came from: `--scene`, else the track
/// folder's `provenance.json`, else the sequence whose folder holds the truth, else flat ground.
fn scene(track: &std::path::Path, truth: Option<&std::path::Path>, keypoints: Option<&std::path::Path>, name: Option<&str>) -> Result<(Scene, String)> {
    if let Some(name) = name {
        return Ok((Scene::resolve(name)?, format!("--scene {name}")));
    }
    let provenance = track.join("provenance.json");
    if provenance.is_file() {
        let text = body::bounds::read_text(&provenance).with_context(|| format!("cannot read {}", provenance.display()))?;
        let value: serde_json::Value = serde_json::from_str(&text).with_context(|| format!("{}: not JSON", provenance.display()))?;
        let source = format!("{}: field `scene`", provenance.display());
        return Ok((Scene::from_value(value["scene"].clone(), &source)?, format!("recorded in {}", provenance.display())));
    }
    let beside = truth.and_then(|truth| truth.parent()).or(keypoints);
    if let Some(folder) = beside.filter(|f| f.join("sequence.json").is_file()) {
        let sequence = vision::Sequence::load(folder)?;
        return Ok((track::sequence_scene(&sequence)?, format!("the sequence {}", folder.display())));
    }
    Ok((Scene::flat(), "flat ground (the default)".into()))
}
