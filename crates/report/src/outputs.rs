//! The files a track writes (§4 of the paper's results): the motion (`track.motion.json`), BVH,
//! the joint-track CSV, OpenSim's `.trc` markers and `.mot` joint angles, the kinetics
//! (`track.forces.mot`, `track.torques.mot`), `metrics.json` (errors in mm) with ground truth,
//! overlay images and `report.html`.

use crate::html::{html_report, ReportInput};
use crate::kinetics::{forces_mot, torques_mot};
use crate::ReportError;
use control::Kinetics;
use eval::score::ScoredTrack;
use mocap::{write_bvh, write_mot, write_tracks_at, write_trc, Motion, Tracks};
use std::path::Path;
use track::TrackConfig;
use vision::Sequence;

/// `metrics.json`: per-frame errors (mm) at the track's times, their means and standard
/// deviations, and the plausibility metrics.
#[derive(serde::Serialize)]
struct Metrics {
    times_s: Vec<f64>,
    abs_mm: Vec<f64>,
    rel_mm: Vec<f64>,
    abs_mean_mm: f64,
    abs_std_mm: f64,
    rel_mean_mm: f64,
    rel_std_mm: f64,
    plausibility: eval::plausibility::Plausibility,
    truth_plausibility: Option<eval::plausibility::Plausibility>,
}

/// Makes the folder `folder` and its parents.
fn create_folder(folder: &Path) -> Result<(), ReportError> {
    std::fs::create_dir_all(folder).map_err(|source| ReportError::Folder { path: folder.into(), source })
}

/// Writes `contents` to `path` (a file inside a staging folder), making its folder.
fn write(path: &Path, contents: &[u8]) -> Result<(), ReportError> {
    if let Some(folder) = path.parent() {
        create_folder(folder)?;
    }
    std::fs::write(path, contents).map_err(|source| ReportError::Write { path: path.into(), source })
}

/// Writes a track's outputs into the folder `dir` (the command line's staging folder, or one
/// inside it): the motion, BVH, joint-track CSV, OpenSim's `track.trc` markers and `track.mot`
/// joint angles, `kinetics` (the track's, from its estimate re-simulated) as `track.forces.mot`
/// and `track.torques.mot`, `metrics.json` with ground truth, overlays of every
/// `overlay_every`-th frame (0: none) and `report.html` titled `title`.
pub fn write_track_outputs(dir: &Path, title: &str, sequence: &Sequence, outcome: &ScoredTrack, kinetics: &Kinetics, config: &TrackConfig, overlay_every: usize) -> Result<(), ReportError> {
    let (track, figure) = (&outcome.run.track, &outcome.run.figure);
    let metrics = outcome.errors.as_ref().map(|errors| {
        let ((am, asd), (rm, rsd)) = (errors.absolute(), errors.relative());
        Metrics {
            times_s: track.times_s.clone(),
            abs_mm: errors.absolute_mm.clone(),
            rel_mm: errors.relative_mm.clone(),
            abs_mean_mm: am,
            abs_std_mm: asd,
            rel_mean_mm: rm,
            rel_std_mm: rsd,
            plausibility: outcome.plausibility,
            truth_plausibility: outcome.truth_plausibility,
        }
    });

    let motion = Motion::new(figure.clone(), 1.0 / sequence.nominal_frame_s(), track.poses.clone())?;
    write(&dir.join("track.motion.json"), motion.to_json().as_bytes())?;
    write(&dir.join("track.bvh"), write_bvh(&motion).as_bytes())?;
    write(&dir.join("track.joints.csv"), write_tracks_at(figure, &track.poses, &track.times_s).as_bytes())?;
    let markers = Tracks::of_poses(figure, &track.poses, &track.times_s);
    write(&dir.join("track.trc"), write_trc(&markers, "track.trc").as_bytes())?;
    write(&dir.join("track.mot"), write_mot(&track.poses, &track.times_s, "track").as_bytes())?;
    write(&dir.join("track.forces.mot"), forces_mot(kinetics, "track.forces").as_bytes())?;
    write(&dir.join("track.torques.mot"), torques_mot(kinetics, "track.torques").as_bytes())?;
    if let Some(m) = &metrics {
        write(&dir.join("metrics.json"), serde_json::to_string_pretty(m)?.as_bytes())?;
    }
    let mut overlays = Vec::new();
    if overlay_every > 0 {
        create_folder(&dir.join("overlays"))?;
        let mut raster = vision::RasterScratch::default();
        for f in (0..sequence.len()).step_by(overlay_every) {
            let frames = figure.forward(&track.poses[f]);
            for (mask, camera) in sequence.masks(f)?.iter().zip(&sequence.cameras) {
                let mut model = vision::Mask::new(camera.width, camera.height);
                vision::render_silhouette(figure, &frames, camera, &mut model, &mut raster);
                let name = format!("overlays/{}_{f:06}.png", camera.name);
                let path = dir.join(&name);
                mask.overlay(&model).save(&path).map_err(|source| ReportError::Image { path: path.clone(), source })?;
                overlays.push(name);
            }
        }
    }
    let config_json = serde_json::to_string_pretty(config)?;
    let report = html_report(&ReportInput {
        title,
        times_s: &track.times_s,
        errors: outcome.errors.as_ref(),
        plausibility: &outcome.plausibility,
        truth_plausibility: outcome.truth_plausibility.as_ref(),
        frames_per_s: outcome.run.frames_per_s(),
        config_json: &config_json,
        overlays: &overlays,
        kinetics,
    });
    write(&dir.join("report.html"), report.as_bytes())?;
    Ok(())
}
