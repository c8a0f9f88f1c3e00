//! One module per subcommand.
pub mod bench;
pub mod cameras;
pub mod demo;
pub mod evaluate;
pub mod export;
pub mod figure;
pub mod import;
pub mod predict;
pub mod replay;
pub mod sequence;
pub mod silhouettes;
pub mod simulate;
pub mod synth;
pub mod track;

/// The program's version as the reports record it: the crate's, and `git describe` of the
/// source it was built from.
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (", env!("DYNATRACK_GIT_DESCRIBE"), ")");

/// This run's invocation for a track of `sequence` trained on `training` (files or folders as
/// given), which held `training_motions` motions.
pub fn invocation(sequence: &std::path::Path, training: &[std::path::PathBuf], training_motions: usize) -> report::Invocation {
    report::Invocation {
        command_line: std::env::args().collect(),
        version: VERSION.into(),
        sequence: sequence.display().to_string(),
        training: training.iter().map(|p| p.display().to_string()).collect(),
        training_motions,
    }
}

/// Writes a track's outputs and report into `dir` (`report::write_track_outputs`) with its
/// kinetics (of its mean re-simulated), silhouette overlap and provenance, and returns the
/// overlap.
#[allow(clippy::too_many_arguments)] // the outputs' sources, each used once; a struct would only rename them
pub fn write_track(
    dir: &std::path::Path,
    title: &str,
    sequence: &vision::Sequence,
    scored: &eval::score::ScoredTrack,
    kinetics: &control::Kinetics,
    config: &::track::TrackConfig,
    invocation: &report::Invocation,
    overlay_every: usize,
) -> anyhow::Result<eval::quality::SilhouetteOverlap> {
    let run = &scored.run;
    let overlap = eval::quality::silhouette_overlap(sequence, &run.figure, &run.track.poses)?;
    let provenance = report::Provenance::new(invocation, run, config);
    report::write_track_outputs(dir, title, sequence, scored, kinetics, &overlap, &provenance, overlay_every)?;
    Ok(overlap)
}

/// The motion and frame of a `MOTION.motion.json[:FRAME]` argument (frame 0 by default), with
/// the state (pose and velocity) at that frame.
pub fn motion_frame(spec: &str) -> anyhow::Result<(mocap::Motion, physics::State)> {
    let path = motion_path(spec);
    let frame = match &spec[path.len()..] {
        "" => 0,
        digits => digits[1..].parse::<usize>().map_err(|e| anyhow::anyhow!("{spec}: frame `{}`: {e}", body::quote::excerpt(&digits[1..])))?,
    };
    let motion = mocap::Motion::load(std::path::Path::new(path))?;
    if frame >= motion.len() {
        anyhow::bail!("{path}: frame {frame} is past the last frame ({})", motion.len() - 1);
    }
    let state = physics::State { q: motion.frames()[frame], qdot: motion.velocity(frame) };
    Ok((motion, state))
}

/// The motion file of a `MOTION.motion.json[:FRAME]` argument.
pub fn motion_path(spec: &str) -> &str {
    match spec.rsplit_once(':') {
        Some((path, frame)) if !frame.is_empty() && frame.chars().all(|c| c.is_ascii_digit()) => path,
        _ => spec,
    }
}

/// What a track's summary says of its quality, one fact a line: the errors against ground truth
/// (after `lead`, e.g. "98 frames"), the reprojection against keypoints, the plausibility and the
/// truth's own.
pub fn quality_lines(
    lead: &str,
    errors: Option<(&eval::metrics::MeanStd, &eval::metrics::MeanStd)>,
    reprojection: Option<&vision::Reprojection>,
    plausibility: &eval::plausibility::Plausibility,
    truth_plausibility: Option<&eval::plausibility::Plausibility>,
) -> String {
    let mut text = lead.to_string();
    if let Some((a, r)) = errors {
        text += &format!(": error {:.1} ± {:.1} mm absolute, {:.1} ± {:.1} mm pelvis-relative", a.mean, a.std, r.mean, r.std);
    }
    if let Some(r) = reprojection {
        text += &format!("\n{}", reprojection_line(r));
    }
    text += &format!("\nplausibility: {}", plausibility_line(plausibility));
    if let Some(truth) = truth_plausibility {
        text += &format!("\nthe truth's at the same times: {}", plausibility_line(truth));
    }
    text
}

/// Reprojection against detected keypoints on one line: overall, then per view (mean/p95), px.
pub fn reprojection_line(r: &vision::Reprojection) -> String {
    let views: Vec<String> = r.views.iter().map(|v| format!("{} {:.1}/{:.1}", v.camera, v.mean, v.p95)).collect();
    format!("reprojection against the keypoints: mean {:.1} px, 95th percentile {:.1} px ({})", r.mean, r.p95, views.join(", "))
}

/// Plausibility metrics on one line, in their units.
pub fn plausibility_line(p: &eval::plausibility::Plausibility) -> String {
    format!(
        "penetration {:.1} mm, floating {:.1} mm, flight {:.2} s, foot skate {:.3} m/s (on its own contacts {:.3} m/s, standing on them {:.0} % of the time), jitter {:.0} m/s³",
        p.penetration_mm, p.float_mm, p.flight_s, p.skate_m_per_s, p.own_skate_m_per_s, 100.0 * p.own_stance_share, p.jitter_m_per_s3
    )
}
