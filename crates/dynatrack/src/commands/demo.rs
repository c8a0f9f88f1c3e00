//! `dynatrack demo`: the whole pipeline on real motion capture, from the repository's fixtures
//! (`fixtures/mocap`, or `--mocap DIR` laid out alike). CMU subject 2's walk 02_01 (2 s) is held
//! out; the priors are trained on the subject's other walk 02_02 and on subject 16's walks in two
//! skeletons (16_11 and the SNU course's retargeting of 16_15). The walk is rendered with a person
//! of jittered shape in a 4-view and a 1-view rig with background-subtraction noise and tracked
//! by every method the README compares: the physics prior with the annealed filter of 3 layers
//! (its default with several views) and with the paper's plain filter (its default with one), and the kinematic mocap and smooth priors
//! with the plain filter and the annealed one of 5 layers. And a fall the tracker's simulator did
//! not make: a figure 8 % longer and 20 kg heavier than the tracker's, at a 1 ms physics step
//! (the tracker's is 1/300 s), walking off a 0.5 m ledge without motor forces (§4.8 of the paper:
//! an impact the walking exemplars know nothing of), tracked with the physics, passive and
//! annealed kinematic priors. When the shared data is there, the Pose2Sim demo's 4 real videos
//! too: a sequence built from them and tracked from its keypoints (`track_video`). Every
//! track has its outputs and `report.html`
//! (`<sequence>/<method>/`); `index.html` compares them all and `results.md` is the table.

use crate::output::{write, Outputs};
use anyhow::{bail, Context, Result};
use eval::resimulation::resimulated;
use eval::score::track_and_score;
use mocap::{load_motions, ImportOptions, Motion};
use physics::{rollout, Passive, PhysicsConfig, PhysicsModel, Scene, Simulator, State};
use report::{comparison_page, ComparisonRow};
use std::fmt::Write;
use std::path::PathBuf;
use synth::{synthesize, Noise, SynthOptions};
use track::{Filter, Prior, TrackConfig, TrackRequest};
use vision::{rig, Sequence};

/// Overlays of every this many frames in the demo's reports.
const OVERLAY_EVERY: usize = 15;

/// A method of the demo: its name in the table, its folder, its prior and filter.
type Method = (&'static str, &'static str, Prior, Filter);
const PHYSICS_APF3: Method = ("physics APF 3", "physics-apf3", Prior::Physics, Filter::Apf { layers: 3 });
const PHYSICS_PF: Method = ("physics PF", "physics-pf", Prior::Physics, Filter::Pf);
const MOCAP_PF: Method = ("mocap PF", "mocap-pf", Prior::Mocap, Filter::Pf);
const MOCAP_APF5: Method = ("mocap APF 5", "mocap-apf5", Prior::Mocap, Filter::Apf { layers: 5 });
const SMOOTH_PF: Method = ("smooth PF", "smooth-pf", Prior::Smooth, Filter::Pf);
const SMOOTH_APF5: Method = ("smooth APF 5", "smooth-apf5", Prior::Smooth, Filter::Apf { layers: 5 });
const PASSIVE_PF: Method = ("passive PF", "passive-pf", Prior::Passive, Filter::Pf);

/// The scene of the demo's fall: a 0.5 m ledge, its edge at x = 0, the rigs' centre.
const LEDGE: &str = "ledge:0.5";

/// The test walk and the training motions, in the fixtures' layout.
const TEST: &str = "cmu-asfamc/02/02_01.amc";
const TRAINING: [&str; 3] = ["cmu-asfamc/02/02_02.amc", "bvh/16_11.bvh", "bvh/16_15_snu.bvh"];

/// How the fall's figure differs from the tracker's: lengths ×1.08, 20 kg heavier, simulated
/// at a 1 ms step.
const FALL_LENGTH_SCALE: f64 = 1.08;
const FALL_EXTRA_MASS_KG: f64 = 20.0;
const FALL_TIMESTEP_S: f64 = 0.001;

/// Options of `dynatrack demo`.
#[derive(clap::Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    /// The motion capture: a folder laid out as the repository's `fixtures/mocap`
    /// (`cmu-asfamc/02/02_01.amc`, `02_02.amc`, `bvh/16_11.bvh`, `bvh/16_15_snu.bvh`).
    #[arg(long, default_value = "fixtures/mocap")]
    mocap: PathBuf,
    /// Particles per filter (per layer for the annealed filter) [default: the paper's, 250 with
    /// 4 views and 1000 with one].
    #[arg(long)]
    particles: Option<usize>,
    /// Real video to track too: a folder laid out as the shared data's Pose2Sim demo
    /// (`videos/cam01.mp4` … `cam04.mp4`, `calibration/Calib.qca.txt`) [default: the one in
    /// `$DYNATRACK_DATA` or `../shared/data`, when there is one].
    #[arg(long)]
    video: Option<PathBuf>,
}

/// The methods the demo tracks real video with.
const VIDEO_METHODS: [Method; 2] = [SMOOTH_APF5, PHYSICS_APF3];

/// The Pose2Sim demo's folder under the shared data, if it is there.
fn default_video() -> Option<PathBuf> {
    let data = std::env::var_os("DYNATRACK_DATA").map_or_else(|| PathBuf::from("../shared/data"), PathBuf::from);
    Some(data.join("real/pose2sim-4view-video")).filter(|dir| dir.join("calibration/Calib.qca.txt").is_file())
}

/// Runs the command.
pub fn run(args: DemoArgs) -> Result<()> {
    if let Some(n) = args.particles {
        body::bounds::count("--particles", n, 1, body::bounds::MAX_PARTICLES)?;
    }
    if !args.mocap.join(TEST).is_file() {
        bail!("{}: no {TEST} here; run the demo from the repository's folder or name the fixtures' mocap folder with --mocap", args.mocap.display());
    }
    let mut outputs = Outputs::new([&args.mocap]);
    let out = outputs.folder(&args.out)?;
    let options = ImportOptions::default();
    let test = load_motions(&[args.mocap.join(TEST)], &options)?.remove(0).centered();
    let training_files = TRAINING.map(|f| args.mocap.join(f));
    let training = load_motions(&training_files, &options)?;
    println!(
        "test: CMU 02_01, {:.1} s at {:.2} m/s; training: {} motions of subjects 2 and 16 ({:.1} s)",
        test.duration_s(),
        test.mean_horizontal_speed_m_s(),
        training.len(),
        training.iter().map(Motion::duration_s).sum::<f64>()
    );
    write(&out.join("walk.motion.json"), test.to_json().as_bytes())?;

    // A passive fall off a ledge by another figure at another physics step.
    let ledge = Scene::resolve(LEDGE)?;
    let dimensions = test.figure().dimensions();
    let faller = body::Figure::new(dimensions.scaled(FALL_LENGTH_SCALE, 1.0, dimensions.mass_kg + FALL_EXTRA_MASS_KG))?;
    let model = PhysicsModel::new(&faller, &ledge, &PhysicsConfig { timestep_s: FALL_TIMESTEP_S, ..PhysicsConfig::default() })?;
    let mut simulator = Simulator::new(&model)?;
    let mut start = State::at_rest(ledge.standing_pose(&faller, -0.15, 0.0));
    start.qdot[0] = 1.0;
    let fall = rollout(&mut simulator, &start, 60, 1.0 / 30.0, &mut Passive, |_| {})?;
    let fall_motion = Motion::new(faller.clone(), 30.0, fall.states.iter().map(|s| s.q).collect())?;
    write(&out.join("ledge-fall.motion.json"), fall_motion.to_json().as_bytes())?;
    println!("ledge fall ({:.2} m, {:.0} kg, 1 ms steps): {} impact frames, pelvis from {:.2} m to {:.2} m", faller.height_m(), faller.dimensions().mass_kg, fall.impacts, start.q[2], fall.final_root_height_m());

    let mut table = String::from("| sequence | method | abs error (mm) | rel error (mm) | penetration (mm) | foot skate (m/s) | frames/s |\n|---|---|---|---|---|---|---|\n");
    let mut rows = Vec::new();
    let walk_methods = [PHYSICS_APF3, PHYSICS_PF, MOCAP_PF, MOCAP_APF5, SMOOTH_PF, SMOOTH_APF5];
    let fall_methods = [PHYSICS_APF3, PASSIVE_PF, MOCAP_APF5, SMOOTH_APF5];
    let sequences = [
        ("walk-4view", &test, "ring4", "flat", &walk_methods[..]),
        ("walk-1view", &test, "mono", "flat", &walk_methods[..]),
        ("ledge-4view", &fall_motion, "ring4", LEDGE, &fall_methods[..]),
        ("ledge-1view", &fall_motion, "mono", LEDGE, &fall_methods[..]),
    ];
    for (name, motion, rig_name, scene, methods) in sequences {
        let dir = out.join(name);
        std::fs::create_dir(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let options = SynthOptions { fps: 30.0, shape_jitter: 0.05, noise: Noise::Low, seed: 7, scene: scene.into(), keypoints: None };
        let cameras = rig(rig_name).unwrap_or_default();
        synthesize(motion, &cameras, &options, &dir, |_, _| {})?;
        let sequence = Sequence::load(&dir)?;
        let invocation = super::invocation(&args.out.join(name), &training_files, training.len());
        for &(method, slug, prior, filter) in methods {
            let mut config = TrackConfig::new(prior, filter, cameras.len());
            if let Some(n) = args.particles {
                config.particles = n;
            }
            // The fall is tracked with the test walk's figure: the tracker does not know the
            // faller's size, as it does not know the walker's jittered shape.
            let request = TrackRequest { config, training: training.clone(), figure: Some(test.figure().clone()), start: None };
            let outcome = track_and_score(&sequence, &request, |_| {})?;
            let track_dir = dir.join(slug);
            std::fs::create_dir(&track_dir).with_context(|| format!("cannot create {}", track_dir.display()))?;
            let kinetics = resimulated(&outcome, &request.config)?.kinetics;
            super::write_track(&track_dir, &format!("{name}: {method}"), &sequence, &outcome, &kinetics, &request.config, &invocation, OVERLAY_EVERY)?;
            let (abs, rel) = (outcome.abs_mm(), outcome.rel_mm());
            let cell = |v: Option<(f64, f64)>| v.map_or("–".into(), |(m, s)| format!("{m:.1} ± {s:.1}"));
            let p = outcome.plausibility;
            let line = format!("| {name} | {method} | {} | {} | {:.1} | {:.3} | {:.1} |", cell(abs), cell(rel), p.penetration_mm, p.skate_m_per_s, outcome.run.frames_per_s());
            println!("{line}");
            let _ = writeln!(table, "{line}");
            rows.push(ComparisonRow {
                sequence: name.into(),
                method: method.into(),
                report: Some(format!("{name}/{slug}/report.html")),
                overlay: sequence.cameras.first().map(|c| format!("{name}/{slug}/overlays/{}_{:06}.png", c.name, 0)),
                abs_mm: abs,
                rel_mm: rel,
                reprojection_px: None,
                plausibility: p,
                truth_plausibility: outcome.truth_plausibility,
                frames_per_s: outcome.run.frames_per_s(),
            });
        }
    }
    match args.video.clone().or_else(default_video) {
        Some(video) => {
            let mut video_rows = track_video(&video, &out.join("video-4view"), &training, &training_files, args.particles)?;
            for row in &video_rows {
                let reprojection = row.reprojection_px.map_or("–".into(), |px| format!("– (reprojection {px:.1} px)"));
                let line = format!("| video-4view | {} | {reprojection} | – | {:.1} | {:.3} | {:.1} |", row.method, row.plausibility.penetration_mm, row.plausibility.skate_m_per_s, row.frames_per_s);
                let _ = writeln!(table, "{line}");
            }
            rows.append(&mut video_rows);
        }
        None => println!("real video: skipped (no Pose2Sim demo in $DYNATRACK_DATA or ../shared/data; name one with --video)"),
    }
    write(&out.join("results.md"), table.as_bytes())?;
    let intro = "<p>CMU subject 2's walk 02_01 (2 s, held out), the priors trained on 02_02 and on subject 16's walks in two skeletons; rendered in 4 views and in 1 view with a person of jittered shape and background-subtraction noise. The ledge fall was simulated by another figure (8 % longer, 20 kg heavier) at a 1 ms physics step. The real video (when the shared data is there) is the Pose2Sim demo's 4 views, one person balancing and lunging, started from its keypoints; with no ground truth, its check is the reprojection of the figure's joints against the detected keypoints. Errors are the 15-marker distances of the paper's §4.1; the ground truth's own plausibility is the first row of each table.</p>";
    write(&out.join("index.html"), comparison_page("dynatrack demo: every method on real motion capture", intro, &rows).as_bytes())?;
    outputs.publish()?;
    println!("wrote {} (open {}/index.html)", args.out.display(), args.out.display());
    Ok(())
}

/// Real video end to end: a sequence built from the Pose2Sim demo's 4 videos in `video` (masks,
/// keypoints, offsets, floor) into `dir`, tracked from its keypoints by [`VIDEO_METHODS`]; the
/// rows of the comparison page, with the reprojection against the keypoints.
fn track_video(video: &std::path::Path, dir: &std::path::Path, training: &[Motion], training_files: &[PathBuf], particles: Option<usize>) -> Result<Vec<ComparisonRow>> {
    let videos: Vec<PathBuf> = (1..=4).map(|c| video.join(format!("videos/cam0{c}.mp4"))).collect();
    let calib = video.join("calibration/Calib.qca.txt");
    let seq = dir.join("sequence");
    println!("real video: {} (4 views)", video.display());
    super::sequence::run(super::sequence::SequenceArgs::of_videos(videos, calib, seq.clone()))?;
    let sequence = Sequence::load(&seq)?;
    let invocation = super::invocation(&seq, training_files, training.len());
    let mut rows = Vec::new();
    for (method, slug, prior, filter) in VIDEO_METHODS {
        let overrides = track::Overrides { prior: Some(prior), filter: Some(filter), particles, seed: None };
        let config = TrackConfig::resolve(None, sequence.cameras.len(), sequence.largest_side_px(), overrides)?;
        let request = TrackRequest { config, training: training.to_vec(), figure: None, start: None };
        let outcome = track_and_score(&sequence, &request, |_| {})?;
        let track_dir = dir.join(slug);
        std::fs::create_dir(&track_dir).with_context(|| format!("cannot create {}", track_dir.display()))?;
        let kinetics = resimulated(&outcome, &request.config)?.kinetics;
        super::write_track(&track_dir, &format!("video-4view: {method}"), &sequence, &outcome, &kinetics, &request.config, &invocation, OVERLAY_EVERY)?;
        let reprojection = vision::track_reprojection(&sequence, &outcome.run.figure, &outcome.run.track.poses)?;
        let p = outcome.plausibility;
        println!(
            "| video-4view | {method} | reprojection {} px | penetration {:.1} mm | skate {:.3} m/s | {:.1} frames/s |",
            reprojection.as_ref().map_or("–".into(), |r| format!("{:.1}", r.mean)),
            p.penetration_mm,
            p.skate_m_per_s,
            outcome.run.frames_per_s()
        );
        rows.push(ComparisonRow {
            sequence: "video-4view".into(),
            method: method.into(),
            report: Some(format!("video-4view/{slug}/report.html")),
            overlay: Some(format!("video-4view/{slug}/overlays/montage.png")),
            abs_mm: None,
            rel_mm: None,
            reprojection_px: reprojection.map(|r| r.mean),
            plausibility: p,
            truth_plausibility: None,
            frames_per_s: outcome.run.frames_per_s(),
        });
    }
    Ok(rows)
}
