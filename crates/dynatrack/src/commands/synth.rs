//! `dynatrack synth`: a synthetic benchmark sequence rendered from a motion.

use crate::output::Outputs;
use crate::progress::progress;
use anyhow::{bail, Result};
use synth::{synthesize, Noise, SynthOptions};
use mocap::Motion;
use std::path::PathBuf;
use vision::{load_cameras_json, rig};

/// Largest `--shape-jitter`: a segment scaled by half again or by half.
const MAX_SHAPE_JITTER: f64 = 0.5;

/// Largest `--keypoints-px`.
const MAX_KEYPOINT_PX: f64 = 100.0;

/// Options of `dynatrack synth`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("views").required(true).args(["cameras", "rig"])))]
pub struct SynthArgs {
    /// The motion to render (`*.motion.json`).
    #[arg(long)]
    motion: PathBuf,
    /// Cameras (the project's camera JSON).
    #[arg(long)]
    cameras: Option<PathBuf>,
    /// A built-in rig: `ring4` (4 cameras around a 3 m × 3 m area, 2.5 m high, 640×480) or `mono`.
    #[arg(long)]
    rig: Option<String>,
    /// Scene: `flat`, `stairs[:…]`, `ledge[:…]` or a scene JSON file.
    #[arg(long, default_value = "flat")]
    scene: String,
    /// Carry the motion (a walk on level ground) onto the scene's surface first: each standing
    /// foot raised to the surface under it, swings lifted over the edges, the knees bent to
    /// reach (the stairs experiment of the paper's §4.7).
    #[arg(long)]
    onto_scene: bool,
    /// Frame rate of the video, frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Relative spread of the rendered person's segment lengths and breadths.
    #[arg(long, default_value_t = 0.0)]
    shape_jitter: f64,
    /// Background-subtraction damage: none, low or high (high also drops frames).
    #[arg(long, value_enum, default_value = "none")]
    noise: Noise,
    /// Also render the 2D keypoints a detector would give (`keypoints/CAM.json`, BlazePose's
    /// layout), each coordinate with this standard deviation of error, px.
    #[arg(long, value_name = "PX")]
    keypoints_px: Option<f64>,
    /// With `--keypoints-px`: the probability that a view's frame has its left and right
    /// keypoints exchanged (a detector's swap).
    #[arg(long, default_value_t = 0.01, requires = "keypoints_px")]
    keypoint_swaps: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The sequence folder to write.
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: SynthArgs) -> Result<()> {
    let mut outputs = Outputs::new([Some(args.motion.as_path()), args.cameras.as_deref(), Some(std::path::Path::new(&args.scene))].into_iter().flatten());
    let out = outputs.folder(&args.out)?;
    body::bounds::positive("--fps", args.fps, body::bounds::MAX_FPS)?;
    body::bounds::within("--shape-jitter", args.shape_jitter, 0.0, MAX_SHAPE_JITTER)?;
    let mut motion = Motion::load(&args.motion)?;
    if args.onto_scene {
        motion = synth::onto_scene(&motion, &physics::Scene::resolve(&args.scene)?)?;
    }
    let cameras = match (&args.cameras, &args.rig) {
        (Some(path), _) => load_cameras_json(path)?,
        (None, Some(name)) => match rig(name) {
            Some(cameras) => cameras,
            None => bail!("--rig `{name}` is not ring4 or mono"),
        },
        (None, None) => bail!("give --cameras FILE or --rig ring4|mono"),
    };
    if let Some(px) = args.keypoints_px {
        body::bounds::within("--keypoints-px", px, 0.0, MAX_KEYPOINT_PX)?;
        body::bounds::within("--keypoint-swaps", args.keypoint_swaps, 0.0, 1.0)?;
    }
    let keypoints = args.keypoints_px.map(|sigma_px| synth::KeypointNoise { sigma_px, swap_probability: args.keypoint_swaps });
    let options = SynthOptions { fps: args.fps, shape_jitter: args.shape_jitter, noise: args.noise, seed: args.seed, scene: args.scene.clone(), keypoints };
    let bar = progress(0, "rendering", args.json);
    let summary = synthesize(&motion, &cameras, &options, &out, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    outputs.publish()?;
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "rendered {} frames ({} dropped) in {} views, {:.2} s, person {:.2} m tall; wrote {}",
            summary.frames, summary.dropped, summary.views, summary.duration_s, summary.height_m, args.out.display()
        );
    }
    Ok(())
}
