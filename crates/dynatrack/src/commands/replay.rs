//! `dynatrack replay`: the active policy simulated from a motion's first frame and compared with
//! the motion (does the prior replay what it was trained on?).

use crate::output::{write, Outputs};
use crate::progress::progress;
use super::track::PriorSettings;
use anyhow::Result;
use body::bounds;
use control::{active_rollout, ControllerConfig, ControllerKind, ExemplarDatabase, PoseController, RegressionConfig};
use eval::metrics::{marker_errors_mm, mean_std};
use mocap::{load_motions, ImportOptions, Motion};
use physics::{PhysicsConfig, PhysicsModel, Scene, Simulator, State};
use std::path::PathBuf;

/// Options of `dynatrack replay`.
#[derive(clap::Args)]
pub struct ReplayArgs {
    /// The motion to replay (`*.motion.json`, `.bvh` or `.amc`).
    motion: PathBuf,
    /// Training motions of the exemplar prior (files or folders).
    #[arg(long, num_args = 1.., required = true)]
    train: Vec<PathBuf>,
    /// The skeleton of `.amc` (ASF) or DeepMimic `.txt` (character) training files [default:
    /// found beside each file, as `import` does].
    #[arg(long, alias = "asf")]
    skeleton: Option<PathBuf>,
    /// Simulated duration, seconds [default: the motion's duration].
    #[arg(long)]
    seconds: Option<f64>,
    /// The controller: hybrid (joints and toes) or joint (joints only).
    #[arg(long, value_enum, default_value = "hybrid")]
    controller: ControllerKind,
    /// Probability that a frame's desired pose is the followed exemplar's instead of the kernel
    /// blend of the paper's eq. 3 (0: always the blend; 1: always followed) [default: the
    /// tracker's, 0.3]. The mixture is drawn from a fixed random stream.
    #[arg(long)]
    follow_share: Option<f64>,
    /// Mirror every training motion left to right too.
    #[arg(long)]
    mirror: bool,
    /// Share of the body's turning beyond the exemplars' that a desired pose carries on, in
    /// [0, 1] [default: 0, the paper's regression; the tracker's is 0.75].
    #[arg(long)]
    turn_carry: Option<f64>,
    #[command(flatten)]
    settings: PriorSettings,
    /// Stand on the sole learned from the training motions instead of the foot boxes' flat
    /// bottoms (as the tracker's `learn_sole = true`).
    #[arg(long)]
    learned_sole: bool,
    /// Frame rate of the prior, frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Scene: `flat`, `stairs[:…]`, `ledge[:…]` or a scene JSON file.
    #[arg(long, default_value = "flat")]
    scene: String,
    /// Also write the replayed motion (`*.motion.json`, at `--fps`) to this file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct ReplaySummary {
    fell: bool,
    seconds: f64,
    frames: usize,
    rel_error_mm: f64,
    abs_error_mm: f64,
    rel_error_std_mm: f64,
    abs_error_std_mm: f64,
    impacts: usize,
    /// Horizontal distance the root covered, m.
    distance_m: f64,
    /// The motion's, over its duration, m.
    motion_distance_m: f64,
    exemplars: usize,
    us_per_frame: f64,
}

/// Height below which the pelvis counts as fallen, m.
const FALLEN_PELVIS_M: f64 = 0.5;

/// Runs the command.
pub fn run(args: ReplayArgs) -> Result<()> {
    let options = ImportOptions { skeleton: args.skeleton.clone(), ..ImportOptions::default() };
    let mut outputs = Outputs::new(std::iter::once(&args.motion).chain(&args.train).chain(&args.skeleton).chain(&args.settings.config).map(PathBuf::as_path).chain([std::path::Path::new(&args.scene)]));
    let tracker = args.settings.resolve()?;
    let out = args.out.as_deref().map(|path| outputs.file(path)).transpose()?;
    let motion: Motion = load_motions(std::slice::from_ref(&args.motion), &options)?.remove(0);
    let training = load_motions(&args.train, &options)?;
    let seconds = args.seconds.unwrap_or(motion.duration_s().max(1.0 / args.fps));
    let frames = bounds::frames_of("--seconds", seconds, "--fps", args.fps)?;
    let frame_s = 1.0 / args.fps;
    let learned_sole = args.learned_sole || tracker.as_ref().is_some_and(|c| c.learn_sole);
    let figure = if learned_sole { mocap::with_learned_sole(motion.figure().clone(), &training) } else { motion.figure().clone() };
    let defaults = tracker.as_ref().map_or_else(RegressionConfig::default, |c| c.regression);
    let follow_share = bounds::within("--follow-share", args.follow_share.unwrap_or(defaults.follow_share), 0.0, 1.0)?;
    let turn_carry = bounds::within("--turn-carry", args.turn_carry.unwrap_or(defaults.turn_carry), 0.0, 1.0)?;
    let database = ExemplarDatabase::build(&training, frame_s, RegressionConfig { follow_share, mirror: args.mirror || defaults.mirror, turn_carry, ..defaults }, &figure)?;
    let scene = Scene::resolve(&args.scene)?;
    let model = PhysicsModel::new(&figure, &scene, &tracker.as_ref().map_or_else(PhysicsConfig::default, |c| c.physics.clone()))?;
    let mut simulator = Simulator::new(&model)?;
    let mut controller = PoseController::new(&figure, &scene, tracker.as_ref().map_or_else(ControllerConfig::default, |c| c.controller), args.controller);
    let start = State { q: motion.frames()[0], qdot: motion.velocity(0) };
    let bar = progress(frames as u64, "replaying", args.json);
    let started = std::time::Instant::now();
    let rollout = active_rollout(&mut simulator, &database, &mut controller, &start, frames, 1, |f| bar.set_position(f as u64))?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    // Errors against the motion where it exists.
    let (mut absolute, mut relative) = (Vec::new(), Vec::new());
    for (f, state) in rollout.states.iter().enumerate() {
        let t = f as f64 * frame_s;
        if t > motion.duration_s() + 1e-9 {
            break;
        }
        let (a, r) = marker_errors_mm(&figure, &state.q, &figure, &motion.pose_at(t));
        absolute.push(a);
        relative.push(r);
    }
    if let Some(out) = &out {
        let replayed = Motion::new(figure.clone(), args.fps, rollout.states.iter().map(|s| s.q).collect())?;
        write(out, replayed.to_json().as_bytes())?;
        outputs.publish()?;
    }
    let (abs_mean, abs_std) = mean_std(&absolute);
    let (rel_mean, rel_std) = mean_std(&relative);
    let summary = ReplaySummary {
        fell: rollout.min_root_height_m() < FALLEN_PELVIS_M,
        seconds: frames as f64 * frame_s,
        frames,
        rel_error_mm: rel_mean,
        abs_error_mm: abs_mean,
        rel_error_std_mm: rel_std,
        abs_error_std_mm: abs_std,
        impacts: rollout.impacts,
        distance_m: (rollout.states.last().map_or(start.q, |s| s.q)[0] - start.q[0]).hypot(rollout.states.last().map_or(start.q, |s| s.q)[1] - start.q[1]),
        motion_distance_m: motion.mean_horizontal_speed_m_s() * motion.duration_s(),
        exemplars: database.len(),
        us_per_frame: wall * 1e6 / frames as f64,
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "replayed {:.2} s ({} frames, {} exemplars, {:.0} µs/frame): {}, covered {:.2} m (the motion {:.2} m in {:.2} s), error vs the motion {:.1} mm absolute, {:.1} mm pelvis-relative",
            summary.seconds,
            frames,
            summary.exemplars,
            summary.us_per_frame,
            if summary.fell { "FELL" } else { "stayed up" },
            summary.distance_m,
            summary.motion_distance_m,
            motion.duration_s(),
            summary.abs_error_mm,
            summary.rel_error_mm
        );
        if let Some(path) = &args.out {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
