//! The files a track writes (§4 of the paper's results): the motion (`track.motion.json`), BVH,
//! the joint-track CSV, OpenSim's `.trc` markers and `.mot` joint angles, the kinetics
//! (`track.forces.mot`, `track.torques.mot`), `metrics.json` (errors in mm) with ground truth, `quality.json` (the silhouette overlap), `provenance.json`, overlay
//! images (over the recorded video where the sequence keeps it, with a montage) and
//! `report.html`.

use crate::html::{html_report, Overlay, ReportInput};
use crate::kinetics::{forces_mot, torques_mot};
use crate::overlay::{montage, overlay_on_image};
use crate::provenance::Provenance;
use crate::ReportError;
use control::Kinetics;
use eval::quality::SilhouetteOverlap;
use eval::score::{MarkerErrors, ScoredTrack};
use mocap::{write_bvh, write_mot, write_tracks_at, write_trc, Motion, Tracks};
use std::path::Path;
use vision::Sequence;

/// `metrics.json`: per-frame errors (mm) at the track's times, their means and standard
/// deviations, each marker's mean errors, and the plausibility metrics.
#[derive(serde::Serialize)]
struct Metrics {
    times_s: Vec<f64>,
    abs_mm: Vec<f64>,
    rel_mm: Vec<f64>,
    abs_mean_mm: f64,
    abs_std_mm: f64,
    rel_mean_mm: f64,
    rel_std_mm: f64,
    /// Each evaluation marker's mean errors.
    markers: MarkerErrors,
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
/// and `track.torques.mot`, `metrics.json` with ground truth, `quality.json` (`overlap`),
/// `provenance.json`, overlays of every `overlay_every`-th frame (0: none) and `report.html`
/// titled `title`.
#[allow(clippy::too_many_arguments)] // each is one of the outputs' sources; a struct of them would only rename them
pub fn write_track_outputs(
    dir: &Path,
    title: &str,
    sequence: &Sequence,
    outcome: &ScoredTrack,
    kinetics: &Kinetics,
    overlap: &SilhouetteOverlap,
    provenance: &Provenance,
    overlay_every: usize,
) -> Result<(), ReportError> {
    let (track, figure) = (&outcome.run.track, &outcome.run.figure);
    let metrics = outcome.errors.as_ref().zip(outcome.marker_errors.as_ref()).map(|(errors, markers)| {
        let ((am, asd), (rm, rsd)) = (errors.absolute(), errors.relative());
        Metrics {
            times_s: track.times_s.clone(),
            abs_mm: errors.absolute_mm.clone(),
            rel_mm: errors.relative_mm.clone(),
            abs_mean_mm: am,
            abs_std_mm: asd,
            rel_mean_mm: rm,
            rel_std_mm: rsd,
            markers: markers.clone(),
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
    write(&dir.join("quality.json"), serde_json::to_string_pretty(overlap)?.as_bytes())?;
    write(&dir.join("provenance.json"), serde_json::to_string_pretty(provenance)?.as_bytes())?;
    let overlays = if overlay_every > 0 { write_overlays(dir, sequence, figure, track, overlay_every)? } else { Vec::new() };
    let report = html_report(&ReportInput { title, scored: outcome, overlap, provenance, overlays: &overlays, kinetics })?;
    write(&dir.join("report.html"), report.as_bytes())?;
    Ok(())
}

/// Frames of the montage of a sequence with recorded images.
const MONTAGE_FRAMES: usize = 5;
/// Height of a montage tile, px.
const MONTAGE_TILE_PX: u32 = 320;

/// Writes an overlay of every view for every `every`-th frame: `overlays/<camera>_<frame>.jpg`,
/// the figure over the recorded image where the sequence keeps one (with the detected
/// keypoints), else `overlays/<camera>_<frame>.png`, over the mask; and, with recorded images, `overlays/montage.png` (views in rows, 5 frames spread over
/// the sequence in columns). Returns the overlays (the montage is not one of them).
fn write_overlays(dir: &Path, sequence: &Sequence, figure: &body::Figure, track: &track::Track, every: usize) -> Result<Vec<Overlay>, ReportError> {
    create_folder(&dir.join("overlays"))?;
    let save = |image: &image::RgbImage, name: &str| -> Result<(), ReportError> {
        let path = dir.join(name);
        image.save(&path).map_err(|source| ReportError::Image { path: path.clone(), source })
    };
    let keypoints = sequence.keypoints()?;
    let frames: Vec<usize> = (0..sequence.len()).step_by(every).collect();
    let shown = MONTAGE_FRAMES.min(frames.len());
    let montage_frames: Vec<usize> = (0..shown).map(|i| frames[if shown > 1 { i * (frames.len() - 1) / (shown - 1) } else { 0 }]).collect();
    let mut rows: Vec<Vec<image::RgbImage>> = vec![Vec::new(); sequence.cameras.len()];
    let mut names = Vec::new();
    let mut shapes = vision::PlacedShapes::default();
    for &f in &frames {
        shapes.place(figure, &figure.forward(&track.poses[f]));
        let markers = figure.marker_positions(&track.poses[f]);
        let masks = sequence.masks(f)?;
        for (v, (mask, camera)) in masks.iter().zip(&sequence.cameras).enumerate() {
            let mut model = vision::Mask::new(camera.width, camera.height);
            vision::render_placed(&shapes, camera, &mut model);
            let seen = keypoints.as_ref().and_then(|tracks| tracks[v][f].as_deref());
            // Over a recorded photograph a JPEG (a tenth of a PNG's size); over a mask a PNG.
            let (image, name) = match sequence.image(v, f)? {
                Some(recorded) => {
                    let image = overlay_on_image(&recorded, &model, camera, &markers, seen);
                    let name = format!("overlays/{}_{f:06}.jpg", camera.name);
                    vision::save_jpeg(&image, &dir.join(&name))?;
                    (image, name)
                }
                None => {
                    let image = mask.overlay(&model);
                    let name = format!("overlays/{}_{f:06}.png", camera.name);
                    save(&image, &name)?;
                    (image, name)
                }
            };
            names.push(Overlay { path: name, view: camera.name.clone(), frame: f, time_s: track.times_s[f] });
            if sequence.views[v].images.is_some() && montage_frames.contains(&f) {
                rows[v].push(image);
            }
        }
    }
    if rows.iter().any(|row| !row.is_empty()) {
        save(&montage(&rows, MONTAGE_TILE_PX), "overlays/montage.png")?;
    }
    Ok(names)
}
