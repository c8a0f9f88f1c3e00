//! `dynatrack demo`: the whole pipeline on data it makes itself. A walking motion from
//! normative gait curves (training: 8 s at 1.2 m/s; test: 3 s at 1.1 m/s from another phase,
//! rendered with a person of jittered shape) and a 2 s passive fall off a 0.5 m ledge (§4.8 of
//! the paper: an impact the walking exemplars know nothing of), both as silhouettes in a 4-view
//! and a 1-view rig with background-subtraction noise, each tracked with the physics prior and
//! with the annealed filter with the smooth prior (the fall also with the passive prior), each
//! with its outputs and `report.html` (`<sequence>/<method>/`); a comparison table at the end.

use crate::output::{write, Outputs};
use anyhow::{Context, Result};
use body::Figure;
use synth::normative_walk;
use synth::{synthesize, Noise, SynthOptions};
use eval::score::track_and_score;
use track::TrackRequest;
use mocap::{load_motions, ImportOptions, Motion};
use physics::{rollout, Passive, PhysicsConfig, PhysicsModel, Scene, Simulator, State};
use std::fmt::Write;
use std::path::PathBuf;
use track::{Filter, Prior, TrackConfig};
use vision::{rig, Sequence};

/// Overlays of every this many frames in the demo's reports.
const OVERLAY_EVERY: usize = 15;

/// A method of the demo: its name in the table, its folder, its prior and filter.
type Method = (&'static str, &'static str, Prior, Filter);
const PHYSICS_PF: Method = ("physics PF", "physics-pf", Prior::Physics, Filter::Pf);
const PASSIVE_PF: Method = ("passive PF", "passive-pf", Prior::Passive, Filter::Pf);
const SMOOTH_APF5: Method = ("smooth APF 5", "smooth-apf5", Prior::Smooth, Filter::Apf { layers: 5 });

/// The scene of the demo's fall: a 0.5 m ledge, its edge at x = 0, the rigs' centre.
const LEDGE: &str = "ledge:0.5";

/// Options of `dynatrack demo`.
#[derive(clap::Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    /// Train and test on real motion capture from this folder instead (CMU subject 2:
    /// `cmu-asfamc/02`, trained on 02_02, tested on 02_01).
    #[arg(long)]
    mocap: Option<PathBuf>,
    /// Particles per filter (per layer for the annealed filter) [default: the paper's, 250 with
    /// 4 views and 1000 with one].
    #[arg(long)]
    particles: Option<usize>,
}

/// Runs the command.
pub fn run(args: DemoArgs) -> Result<()> {
    if let Some(n) = args.particles {
        body::bounds::count("--particles", n, 1, body::bounds::MAX_PARTICLES)?;
    }
    let mut outputs = Outputs::new(&args.mocap);
    let out = outputs.folder(&args.out)?;
    let (training, test) = match &args.mocap {
        Some(dir) => {
            let options = ImportOptions::default();
            let train = load_motions(&[dir.join("02_02.amc")], &options)?;
            let test = load_motions(&[dir.join("02_01.amc")], &options)?.remove(0);
            (train, test)
        }
        None => {
            let figure = Figure::default();
            // The test walk crosses the middle of the rigs' capture area.
            (vec![normative_walk(&figure, 8.0, 1.2, 0.0, 60.0)?], normative_walk(&figure, 3.0, 1.1, 0.37, 60.0)?.centered())
        }
    };
    println!("training motions: {} ({:.1} s); test motion {:.1} s at {:.2} m/s", training.len(), training.iter().map(Motion::duration_s).sum::<f64>(), test.duration_s(), test.mean_horizontal_speed_m_s());
    write(&out.join("walk.motion.json"), test.to_json().as_bytes())?;

    // A passive fall off a ledge, simulated.
    let ledge = Scene::resolve(LEDGE)?;
    let model = PhysicsModel::new(test.figure(), &ledge, &PhysicsConfig::default())?;
    let mut simulator = Simulator::new(&model)?;
    let mut start = State::at_rest(ledge.standing_pose(test.figure(), -0.15, 0.0));
    start.qdot[0] = 1.0;
    let fall = rollout(&mut simulator, &start, 60, 1.0 / 30.0, &mut Passive, |_| {})?;
    let fall_motion = Motion::new(test.figure().clone(), 30.0, fall.states.iter().map(|s| s.q).collect())?;
    write(&out.join("ledge-fall.motion.json"), fall_motion.to_json().as_bytes())?;
    println!("ledge fall: {} impact frames, pelvis from {:.2} m to {:.2} m", fall.impacts, start.q[2], fall.final_root_height_m());

    let mut table = String::from("| sequence | method | abs error (mm) | rel error (mm) | frames/s |\n|---|---|---|---|---|\n");
    // The walks with the physics prior and the smooth APF; the fall also with the passive prior,
    // which the walking exemplars (and so the physics prior's active policy) know nothing of.
    let walk_methods = [PHYSICS_PF, SMOOTH_APF5];
    let fall_methods = [PHYSICS_PF, PASSIVE_PF, SMOOTH_APF5];
    let sequences = [
        ("walk-4view", &test, "ring4", "flat", &walk_methods[..]),
        ("walk-1view", &test, "mono", "flat", &walk_methods[..]),
        ("ledge-4view", &fall_motion, "ring4", LEDGE, &fall_methods[..]),
        ("ledge-1view", &fall_motion, "mono", LEDGE, &fall_methods[..]),
    ];
    for (name, motion, rig_name, scene, methods) in sequences {
        let dir = out.join(name);
        std::fs::create_dir(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let options = SynthOptions { fps: 30.0, shape_jitter: 0.05, noise: Noise::Low, seed: 7, scene: scene.into() };
        let cameras = rig(rig_name).unwrap_or_default();
        synthesize(motion, &cameras, &options, &dir, |_, _| {})?;
        let sequence = Sequence::load(&dir)?;
        for &(method, slug, prior, filter) in methods {
            let mut config = TrackConfig::new(prior, filter, cameras.len());
            if let Some(n) = args.particles {
                config.particles = n;
            }
            let request = TrackRequest { config, training: training.clone(), figure: None, start: None };
            let outcome = track_and_score(&sequence, &request, |_| {})?;
            // The track's outputs and report, as `dynatrack track` writes them.
            let track_dir = dir.join(slug);
            std::fs::create_dir(&track_dir).with_context(|| format!("cannot create {}", track_dir.display()))?;
            report::write_track_outputs(&track_dir, &format!("{name}: {method}"), &sequence, &outcome, &request.config, OVERLAY_EVERY)?;
            let (abs, rel) = (outcome.abs_mm().unwrap_or((f64::NAN, 0.0)), outcome.rel_mm().unwrap_or((f64::NAN, 0.0)));
            let line = format!("| {name} | {method} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.1} |", abs.0, abs.1, rel.0, rel.1, outcome.run.frames_per_s());
            println!("{line}");
            let _ = writeln!(table, "{line}");
        }
    }
    write(&out.join("results.md"), table.as_bytes())?;
    outputs.publish()?;
    println!("wrote {}", args.out.display());
    Ok(())
}
