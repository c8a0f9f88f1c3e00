//! Synthetic benchmark sequences: a motion rendered as silhouettes in calibrated views, with the
//! body shape and the flaws of real background subtraction that make a benchmark honest.
//!
//! - Shape: the rendered person is the motion's figure with every segment length and limb
//!   breadth scaled by its own factor drawn from `[1 − jitter, 1 + jitter]`, carried onto the
//!   motion ([`crate::retarget`]: raised or lowered so that its floor is the motion's, its root's
//!   path corrected so that its planted feet do not slide); the ground truth is that person's
//!   markers (the tracker does not know the shape).
//! - Noise `low`: per frame, speckle (0.05 % of pixels flipped to foreground), 3 holes (discs of
//!   2-4 px radius cleared inside the silhouette), the boundary eroded or dilated by 1 px (even
//!   odds, or left alone), and with probability 1/2 a shadow blob on the ground under the feet.
//! - Noise `high`: speckle 0.3 %, 8 holes of 3-7 px, erosion or dilation by up to 2 px, a shadow
//!   blob always, and about 10 % of the frames dropped (the first two are kept), so frame times
//!   are uneven as with a cheap camera.

use crate::SynthError;
use body::{Dimensions, Figure};
use mocap::{write_tracks, Motion};
use physics::Scene;
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use vision::{dilate, erode, render_placed, Camera, GroundTruth, Mask, PlacedShapes, Sequence, SequenceView};

/// How much background-subtraction damage to add (named `none`, `low` and `high`:
/// [`clap::ValueEnum`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Noise {
    /// Clean silhouettes.
    None,
    /// Mild damage.
    Low,
    /// Heavy damage and dropped frames.
    High,
}

/// Mixed into the seed of the keypoints' generator.
const KEYPOINT_SEED_MIX: u64 = 0x6b65_7970_6f69_6e74;

/// Settings of a synthetic sequence.
#[derive(Clone, Debug)]
pub struct SynthOptions {
    /// Frame rate of the rendered video (the motion is resampled), frames per second.
    pub fps: f64,
    /// Shape jitter: relative spread of segment lengths and breadths.
    pub shape_jitter: f64,
    /// Damage to the silhouettes.
    pub noise: Noise,
    /// Random seed.
    pub seed: u64,
    /// Scene name or file, recorded in the sequence (shadows fall on its surface).
    pub scene: String,
    /// 2D keypoints rendered beside the silhouettes (`keypoints/CAM.json`), with this noise.
    pub keypoints: Option<crate::KeypointNoise>,
}

/// What was written.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SynthSummary {
    /// Frames written.
    pub frames: usize,
    /// Frames dropped.
    pub dropped: usize,
    /// Views.
    pub views: usize,
    /// Duration, s.
    pub duration_s: f64,
    /// Height of the rendered person, m.
    pub height_m: f64,
}

/// The motion's figure with lengths and breadths each scaled by a factor in `[1 − j, 1 + j]`.
pub fn jittered_figure(figure: &Figure, jitter: f64, rng: &mut impl Rng) -> Result<Figure, SynthError> {
    if jitter == 0.0 {
        return Ok(figure.clone());
    }
    if !(0.0..0.5).contains(&jitter) {
        return Err(SynthError::ShapeJitter { jitter });
    }
    let mut d: Dimensions = figure.dimensions().clone();
    let mut factor = || rng.gen_range(1.0 - jitter..=1.0 + jitter);
    for length in [
        &mut d.thigh_length_m,
        &mut d.shank_length_m,
        &mut d.upper_arm_length_m,
        &mut d.forearm_length_m,
        &mut d.torso_length_m,
        &mut d.clavicle_length_m,
    ] {
        *length *= factor();
    }
    let w = &mut d.widths;
    for breadth in [
        &mut w.pelvis_half_width_m,
        &mut w.waist_half_width_m,
        &mut w.chest_half_width_m,
        &mut w.chest_half_depth_m,
        &mut w.upper_arm_radius_m,
        &mut w.elbow_radius_m,
        &mut w.wrist_radius_m,
        &mut w.thigh_radius_m,
        &mut w.knee_radius_m,
        &mut w.ankle_radius_m,
        &mut w.head_half_width_m,
    ] {
        *breadth *= factor();
    }
    Ok(Figure::new(d)?.with_limits(figure.limits().clone()))
}

fn disc(mask: &mut Mask, cx: f64, cy: f64, radius: f64, set: bool, scratch: &mut Mask) {
    scratch.clear();
    let (y0, y1) = ((cy - radius).floor().max(0.0) as i64, (cy + radius).ceil().min(mask.height() as f64 - 1.0) as i64);
    for y in y0..=y1 {
        let half = (radius * radius - (y as f64 - cy).powi(2)).max(0.0).sqrt();
        scratch.set_span(y as u32, (cx - half).ceil() as i64, (cx + half).floor() as i64 + 1);
    }
    if set {
        mask.union_with(scratch);
    } else {
        mask.subtract(scratch);
    }
}

/// A shadow: a flat ellipse on the ground under the feet, rendered as foreground.
fn shadow(mask: &mut Mask, camera: &Camera, center: nalgebra::Vector3<f64>, radii: (f64, f64), scratch: &mut Mask) {
    let points: Vec<nalgebra::Vector2<f64>> = (0..24)
        .filter_map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 24.0;
            camera.project(&(center + nalgebra::Vector3::new(radii.0 * a.cos(), radii.1 * a.sin(), 0.0)))
        })
        .collect();
    if points.len() < 3 {
        return;
    }
    scratch.clear();
    for y in 0..mask.height() {
        let yf = y as f64;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (i, a) in points.iter().enumerate() {
            let b = &points[(i + 1) % points.len()];
            if (a.y <= yf && b.y >= yf) || (b.y <= yf && a.y >= yf) {
                let x = if (b.y - a.y).abs() < 1e-12 { a.x } else { a.x + (yf - a.y) * (b.x - a.x) / (b.y - a.y) };
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        if lo <= hi {
            scratch.set_span(y, lo.ceil() as i64, hi.floor() as i64 + 1);
        }
    }
    mask.union_with(scratch);
}

/// Damages a clean silhouette the way background subtraction does.
fn damage(mask: &mut Mask, noise: Noise, camera: &Camera, feet: nalgebra::Vector3<f64>, rng: &mut impl Rng, scratch: &mut Mask) {
    let (speckle, holes, hole_radius, max_morph, shadow_odds) = match noise {
        Noise::None => return,
        Noise::Low => (0.0005, 3, (2.0, 4.0), 1, 0.5),
        Noise::High => (0.003, 8, (3.0, 7.0), 2, 1.0),
    };
    let radius = rng.gen_range(0..=max_morph) as u32;
    if radius > 0 {
        *mask = if rng.gen_bool(0.5) { dilate(mask, radius) } else { erode(mask, radius) };
    }
    let foreground: Vec<(u32, u32)> = (0..mask.height()).flat_map(|y| (0..mask.width()).map(move |x| (x, y))).filter(|&(x, y)| mask.get(x, y)).collect();
    for _ in 0..holes {
        if foreground.is_empty() {
            break;
        }
        let (x, y) = foreground[rng.gen_range(0..foreground.len())];
        disc(mask, x as f64, y as f64, rng.gen_range(hole_radius.0..hole_radius.1), false, scratch);
    }
    if rng.gen_bool(shadow_odds) {
        shadow(mask, camera, feet + nalgebra::Vector3::new(rng.gen_range(-0.1..0.1), rng.gen_range(-0.1..0.1), 0.001), (rng.gen_range(0.15..0.3), rng.gen_range(0.06..0.12)), scratch);
    }
    let flips = (speckle * (mask.width() * mask.height()) as f64) as usize;
    for _ in 0..flips {
        mask.set(rng.gen_range(0..mask.width()), rng.gen_range(0..mask.height()));
    }
}

/// Renders `motion` in `cameras` into the sequence folder `dir` (created if missing; a command
/// passes its staging folder and publishes it after), with `progress(frame, total)`.
pub fn synthesize(motion: &Motion, cameras: &[Camera], options: &SynthOptions, dir: &Path, mut progress: impl FnMut(usize, usize)) -> Result<SynthSummary, SynthError> {
    let scene = Scene::resolve(&options.scene)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(options.seed);
    let person = jittered_figure(motion.figure(), options.shape_jitter, &mut rng)?;
    let resampled = motion.resampled(options.fps)?;
    let poses = crate::retarget::carry_onto(motion.figure(), &person, resampled.frames(), 1.0 / options.fps, &scene);
    let mut kept: Vec<usize> = (0..resampled.len()).collect();
    if options.noise == Noise::High {
        kept.retain(|&f| f < 2 || !rng.gen_bool(0.1));
    }
    let mut views: Vec<SequenceView> = cameras.iter().map(|c| SequenceView { camera: c.name.clone(), masks: Vec::new(), images: None, keypoints: None, time_offset_s: 0.0 }).collect();
    for camera in cameras {
        std::fs::create_dir_all(dir.join(&camera.name)).map_err(|e| vision::VisionError::io(dir, e))?;
    }
    let mut scratch = Mask::new(1, 1);
    // The keypoints draw from their own generator, so adding them leaves the masks as they were.
    let mut keypoint_rng = rand_chacha::ChaCha8Rng::seed_from_u64(options.seed ^ KEYPOINT_SEED_MIX);
    let mut keypoints: Vec<vision::KeypointTrack> = vec![Vec::new(); cameras.len()];
    let mut shapes = PlacedShapes::default();
    for (n, &f) in kept.iter().enumerate() {
        let q = poses[f];
        shapes.place(&person, &person.forward(&q));
        let markers = person.marker_positions(&q);
        let feet = 0.5 * (markers[body::markers::marker_index("lank").unwrap_or(11)] + markers[body::markers::marker_index("rank").unwrap_or(14)]);
        let ground = nalgebra::Vector3::new(feet.x, feet.y, scene.support_height_m(feet.x, feet.y));
        for (view, camera) in views.iter_mut().zip(cameras) {
            let mut mask = Mask::new(camera.width, camera.height);
            if (scratch.width(), scratch.height()) != (camera.width, camera.height) {
                scratch = Mask::new(camera.width, camera.height);
            }
            render_placed(&shapes, camera, &mut mask);
            damage(&mut mask, options.noise, camera, ground, &mut rng, &mut scratch);
            let relative = PathBuf::from(format!("{}/{f:06}.png", camera.name));
            mask.save_png(&dir.join(&relative))?;
            view.masks.push(relative);
        }
        if let Some(noise) = &options.keypoints {
            for (track, camera) in keypoints.iter_mut().zip(cameras) {
                track.push(Some(crate::render_keypoints(&person, &q, camera, noise, &mut keypoint_rng)));
            }
        }
        progress(n + 1, kept.len());
    }
    if options.keypoints.is_some() {
        std::fs::create_dir_all(dir.join("keypoints")).map_err(|e| vision::VisionError::io(dir, e))?;
        for ((view, track), camera) in views.iter_mut().zip(&keypoints).zip(cameras) {
            let relative = PathBuf::from(format!("keypoints/{}.json", camera.name));
            std::fs::write(dir.join(&relative), vision::keypoint_track_to_json(track)).map_err(|e| vision::VisionError::io(dir, e))?;
            view.keypoints = Some(relative);
        }
    }
    let times_s: Vec<f64> = kept.iter().map(|&f| f as f64 / options.fps).collect();
    // The truth is the rendered person at every frame of the nominal rate, dropped or not.
    let truth = Motion::new(person.clone(), options.fps, poses)?;
    std::fs::write(dir.join("truth.motion.json"), truth.to_json()).map_err(|e| vision::VisionError::io(dir, e))?;
    std::fs::write(dir.join("truth.joints.csv"), write_tracks(&truth)).map_err(|e| vision::VisionError::io(dir, e))?;
    let scene_value = serde_json::from_str::<serde_json::Value>(&scene.to_json()).unwrap_or(serde_json::Value::Null);
    let sequence = Sequence {
        dir: dir.to_path_buf(),
        cameras: cameras.to_vec(),
        views,
        times_s,
        scene: Some(scene_value),
        floor: None,
        ground_truth: Some(GroundTruth { motion: Some("truth.motion.json".into()), joints: Some("truth.joints.csv".into()) }),
    };
    sequence.save()?;
    Ok(SynthSummary {
        frames: kept.len(),
        dropped: resampled.len() - kept.len(),
        views: cameras.len(),
        duration_s: resampled.duration_s(),
        height_m: person.height_m(),
    })
}
