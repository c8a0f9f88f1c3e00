//! `dynatrack simulate`: the figure simulated in a scene from a starting pose.

use crate::output::{write, Outputs};
use crate::progress::progress;
use anyhow::{bail, Context, Result};
use body::{bounds, Figure};
use control::{active_rollout, ControllerConfig, ControllerKind, ExemplarDatabase, Policy, PoseController, RegressionConfig};
use mocap::{load_motions, ImportOptions, Motion};
use physics::{rollout, Passive, PhysicsConfig, PhysicsModel, Scene, Simulator, State};
use std::path::{Path, PathBuf};

/// Options of `dynatrack simulate`.
#[derive(clap::Args)]
pub struct SimulateArgs {
    /// Scene: `flat`, `stairs[:COUNT:RISE:RUN]`, `ledge[:HEIGHT]` or a scene JSON file.
    #[arg(long, default_value = "flat")]
    scene: String,
    /// Starting pose: `standing` (the default figure at rest at the origin) or
    /// `MOTION.motion.json[:FRAME]` (that frame's pose and velocity, frame 0 by default).
    #[arg(long, default_value = "standing")]
    init: String,
    /// Raise the starting pose by this much, metres.
    #[arg(long, default_value_t = 0.0)]
    drop: f64,
    /// Simulated duration, seconds.
    #[arg(long)]
    seconds: f64,
    /// Control policy.
    #[arg(long, value_enum, default_value = "passive")]
    policy: Policy,
    /// Training motions of the active policy (files or folders).
    #[arg(long, num_args = 1..)]
    train: Vec<PathBuf>,
    /// The skeleton of `.amc` (ASF) or DeepMimic `.txt` (character) training files [default:
    /// found beside each file, as `import` does].
    #[arg(long, alias = "asf")]
    skeleton: Option<PathBuf>,
    /// Frame rate of the output motion (and of the active policy), frames per second.
    #[arg(long, default_value_t = 60.0)]
    fps: f64,
    /// The output motion (`*.motion.json`).
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct SimulateSummary {
    frames: usize,
    seconds: f64,
    impacts: usize,
    max_penetration_mm: f64,
    min_root_height_m: f64,
    final_root_height_m: f64,
    wall_seconds: f64,
    us_per_frame: f64,
}

/// Highest `--drop`, m (a fall from 100 m is past anything the figure's contacts model).
const MAX_DROP_M: f64 = 100.0;

/// The figure and starting state named by `--init`.
fn initial_state(init: &str, scene: &Scene) -> Result<(Figure, State)> {
    if init == "standing" {
        let figure = Figure::default();
        let q = scene.standing_pose(&figure, 0.0, 0.0);
        return Ok((figure, State::at_rest(q)));
    }
    let (motion, state) = super::motion_frame(init)?;
    Ok((motion.figure().clone(), state))
}

/// Runs the command.
pub fn run(args: SimulateArgs) -> Result<()> {
    let frames = bounds::frames_of("--seconds", args.seconds, "--fps", args.fps)?;
    bounds::within("--drop", args.drop, 0.0, MAX_DROP_M)?;
    let init_file = (args.init != "standing").then(|| PathBuf::from(super::motion_path(&args.init)));
    let mut outputs = Outputs::new(args.train.iter().chain(&args.skeleton).chain(&init_file).map(PathBuf::as_path).chain([Path::new(&args.scene)]));
    let out = outputs.file(&args.out)?;
    let scene = Scene::resolve(&args.scene)?;
    let (figure, mut start) = initial_state(&args.init, &scene)?;
    start.q[2] += args.drop;
    let model = PhysicsModel::new(&figure, &scene, &PhysicsConfig::default())?;
    let mut simulator = Simulator::new(&model)?;
    let database = match (args.policy, args.train.is_empty()) {
        (Policy::Active, false) => {
            let training = load_motions(&args.train, &ImportOptions { skeleton: args.skeleton.clone(), ..ImportOptions::default() })?;
            Some(ExemplarDatabase::build(&training, 1.0 / args.fps, RegressionConfig::default(), &figure)?)
        }
        _ => None,
    };
    let bar = progress(frames as u64, "simulating", args.json);
    let started = std::time::Instant::now();
    let result = match args.policy {
        Policy::Passive => rollout(&mut simulator, &start, frames, 1.0 / args.fps, &mut Passive, |f| bar.set_position(f as u64))
            .with_context(|| format!("simulating from {}", args.init))?,
        Policy::Active => {
            let Some(database) = &database else { bail!("--policy active needs training motions (--train FILES)") };
            let mut controller = PoseController::new(&figure, &scene, ControllerConfig::default(), ControllerKind::Hybrid);
            active_rollout(&mut simulator, database, &mut controller, &start, frames, 1, |f| bar.set_position(f as u64))
                .with_context(|| format!("simulating from {}", args.init))?
        }
    };
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let motion = Motion::new(figure, args.fps, result.states.iter().map(|s| s.q).collect())?;
    write(&out, motion.to_json().as_bytes())?;
    outputs.publish()?;
    let summary = SimulateSummary {
        frames: motion.len(),
        seconds: motion.duration_s(),
        impacts: result.impacts,
        max_penetration_mm: result.max_penetration_m * 1000.0,
        min_root_height_m: result.min_root_height_m(),
        final_root_height_m: result.final_root_height_m(),
        wall_seconds: wall,
        us_per_frame: wall * 1e6 / frames as f64,
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "simulated {:.2} s ({} frames) in {:.2} s ({:.0} µs/frame): {} impact frames, deepest penetration {:.1} mm, root height min {:.3} m, final {:.3} m",
            summary.seconds, summary.frames, wall, summary.us_per_frame, summary.impacts, summary.max_penetration_mm,
            summary.min_root_height_m, summary.final_root_height_m
        );
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
