//! The HTML report of a track, one self-contained page of sections, each a function of the
//! [`ReportInput`]: a summary (with any warning of a collapsed track), the 3D view, the
//! silhouette overlap per view, the errors over time and per joint (with ground truth), the key
//! joint angles in degrees, the plausibility beside the ground truth's, the vertical ground
//! reaction per foot (the kinetics of the estimate re-simulated), the overlays and the
//! provenance.
//! A section is added by writing its function and listing it in [`html_report`].

use crate::plot::{line_plot, Series, PALETTE};
use crate::provenance::Provenance;
use crate::viewer::{motion_viewer, ViewedTrack};
use body::markers::EVAL_MARKER_NAMES;
use body::skeleton::dof_index;
use eval::plausibility::Plausibility;
use eval::quality::{SilhouetteOverlap, COLLAPSE_FRAMES, COLLAPSE_IOU, COLLAPSE_SHARE_OF_MEDIAN};
use eval::score::ScoredTrack;

/// What a report shows.
pub struct ReportInput<'a> {
    /// Title, e.g. the sequence's folder.
    pub title: &'a str,
    /// The track, scored.
    pub scored: &'a ScoredTrack,
    /// The estimate's silhouette overlap with the observed masks.
    pub overlap: &'a SilhouetteOverlap,
    /// Where the track came from.
    pub provenance: &'a Provenance,
    /// The overlay images written beside the report.
    pub overlays: &'a [Overlay],
    /// The loads of the estimate re-simulated.
    pub kinetics: &'a control::Kinetics,
}

/// An overlay image of one view at one frame.
pub struct Overlay {
    /// The image, relative to the report.
    pub path: String,
    /// The view's camera name.
    pub view: String,
    /// The frame.
    pub frame: usize,
    /// The frame's time, s.
    pub time_s: f64,
}

/// One side of a key joint angle: the side, its DOF, and the sign that makes flexion positive (a
/// negative `*hip_y` or `*elb_y` swings the limb forward, a positive `*knee_y` bends the knee;
/// see `body::skeleton`).
type Side = (&'static str, &'static str, f64);

/// The key joint angles plotted in degrees, each with its left and right side.
const KEY_ANGLES: [(&str, [Side; 2]); 3] = [
    ("hip flexion", [("left", "lhip_y", -1.0), ("right", "rhip_y", -1.0)]),
    ("knee flexion", [("left", "lknee_y", 1.0), ("right", "rknee_y", 1.0)]),
    ("elbow flexion", [("left", "lelb_y", -1.0), ("right", "relb_y", -1.0)]),
];

/// `text` with the characters HTML gives a meaning escaped.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The report as a self-contained HTML page.
pub fn html_report(input: &ReportInput) -> Result<String, serde_json::Error> {
    let sections = [
        summary_section(input),
        viewer_section(input)?,
        overlap_section(input),
        error_section(input),
        marker_error_section(input),
        joint_angle_section(input),
        plausibility_section(input),
        kinetics_section(input.kinetics),
        overlay_section(input),
        provenance_section(input.provenance)?,
    ];
    Ok(format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>dynatrack: {0}</title>\n<style>{STYLE}</style></head><body>\n<h1>dynatrack track: {0}</h1>\n{1}</body></html>\n",
        escape(input.title),
        sections.concat()
    ))
}

/// The page's style sheet.
const STYLE: &str = "body{font-family:sans-serif;margin:2em;max-width:62em}td,th{padding:0.2em 0.8em;text-align:left;vertical-align:top}figure{display:inline-block;margin:2px}figure img{width:320px}figcaption{font-size:0.85em;color:#444}pre{background:#f4f4f4;padding:1em;overflow-x:auto}.warning{background:#fde8e8;border:1px solid #d62728;padding:0.6em 1em}canvas{border:1px solid #ccc;touch-action:none}td.num{text-align:right}";

/// Frames, speed, mean errors with ground truth, the median overlap per view and a warning for
/// every collapse.
fn summary_section(input: &ReportInput) -> String {
    let scored = input.scored;
    let mut html = String::from("<h2>Summary</h2>\n");
    for collapse in &input.overlap.collapses {
        html.push_str(&format!("<p class=\"warning\">Warning: the track may be lost: {}.</p>\n", escape(&collapse.to_string())));
    }
    html.push_str(&format!("<table>\n<tr><th>frames</th><td>{}</td></tr><tr><th>speed</th><td>{:.1} frames/s</td></tr>\n", scored.run.track.poses.len(), scored.run.frames_per_s()));
    if let (Some((am, asd)), Some((rm, rsd))) = (scored.abs_mm(), scored.rel_mm()) {
        html.push_str(&format!("<tr><th>absolute error</th><td>{am:.1} ± {asd:.1} mm</td></tr><tr><th>pelvis-relative error</th><td>{rm:.1} ± {rsd:.1} mm</td></tr>\n"));
    }
    let medians: Vec<String> = input.overlap.views.iter().zip(input.overlap.medians()).map(|(v, m)| format!("{} {m:.2}", escape(v))).collect();
    html.push_str(&format!("<tr><th>median silhouette overlap (IoU)</th><td>{}</td></tr>\n</table>\n", medians.join(", ")));
    html
}

/// The silhouette overlap of every view over time, and the collapse rule.
fn overlap_section(input: &ReportInput) -> String {
    let overlap = input.overlap;
    let series: Vec<Series> = overlap.views.iter().zip(&overlap.iou).zip(PALETTE.iter().cycle()).map(|((view, iou), colour)| Series { name: view, values: iou, colour, dashed: false }).collect();
    format!(
        "<h2>Silhouette overlap</h2>\n<p>Intersection over union of the estimate's rendered silhouette and the observed mask, per view and frame: a quality signal that needs no ground truth. A view is reported lost where its overlap stays below {COLLAPSE_IOU} or below {COLLAPSE_SHARE_OF_MEDIAN} × its median for {COLLAPSE_FRAMES} or more consecutive frames.</p>\n{}",
        line_plot(&input.scored.run.track.times_s, &series, "time (s)", "silhouette overlap (IoU)")
    )
}

/// The absolute and pelvis-relative errors over time (with ground truth).
fn error_section(input: &ReportInput) -> String {
    let Some(errors) = &input.scored.errors else { return String::new() };
    let series = [
        Series { name: "absolute", values: &errors.absolute_mm, colour: PALETTE[0], dashed: false },
        Series { name: "pelvis-relative", values: &errors.relative_mm, colour: PALETTE[1], dashed: false },
    ];
    format!("<h2>Error over time</h2>\n{}", line_plot(&input.scored.run.track.times_s, &series, "time (s)", "mean 15-marker error (mm)"))
}

/// Each evaluation marker's mean errors (with ground truth).
fn marker_error_section(input: &ReportInput) -> String {
    let Some(errors) = &input.scored.marker_errors else { return String::new() };
    let rows: String = EVAL_MARKER_NAMES
        .iter()
        .zip(errors.absolute_mm.iter().zip(&errors.relative_mm))
        .map(|(name, (a, r))| format!("<tr><th>{name}</th><td class=\"num\">{a:.1}</td><td class=\"num\">{r:.1}</td></tr>\n"))
        .collect();
    format!("<h2>Error per joint</h2>\n<p>Mean distance of each evaluation marker to the ground truth's over the frames.</p>\n<table>\n<tr><th>marker</th><th>absolute (mm)</th><th>pelvis-relative (mm)</th></tr>\n{rows}</table>\n")
}

/// The key joint angles over time in degrees, the ground truth's dashed beside them.
fn joint_angle_section(input: &ReportInput) -> String {
    let run = &input.scored.run;
    let times = &run.track.times_s;
    let truth_poses: Option<Vec<body::Q>> = run.truth.as_ref().map(|truth| times.iter().map(|&t| truth.pose_at(t)).collect());
    let angle_deg = |poses: &[body::Q], dof: usize, sign: f64| -> Vec<f64> { poses.iter().map(|q| sign * q[dof].to_degrees()).collect() };
    let mut html = String::from("<h2>Joint angles</h2>\n<p>Flexion positive, degrees; the ground truth dashed in the same colour.</p>\n");
    for (title, sides) in KEY_ANGLES {
        let mut curves: Vec<(String, Vec<f64>, &str, bool)> = Vec::new();
        for ((side, dof_name, sign), colour) in sides.iter().zip(PALETTE) {
            let Some(dof) = dof_index(dof_name) else { continue };
            curves.push((format!("{side} estimate"), angle_deg(&run.track.poses, dof, *sign), colour, false));
            if let Some(truth) = &truth_poses {
                curves.push((format!("{side} truth"), angle_deg(truth, dof, *sign), colour, true));
            }
        }
        let series: Vec<Series> = curves.iter().map(|(name, values, colour, dashed)| Series { name, values, colour, dashed: *dashed }).collect();
        html.push_str(&format!("<h3>{title}</h3>\n{}", line_plot(times, &series, "time (s)", &format!("{title} (°)"))));
    }
    html
}

/// The plausibility metrics, the ground truth's beside them as the reference.
fn plausibility_section(input: &ReportInput) -> String {
    let scored = input.scored;
    let columns: Vec<&Plausibility> = std::iter::once(&scored.plausibility).chain(scored.truth_plausibility.as_ref()).collect();
    let mut html = String::from("<h2>Plausibility</h2>\n<table>\n<tr><th></th><th>track</th>");
    if scored.truth_plausibility.is_some() {
        html.push_str("<th>ground truth, at the track's frame times</th>");
    }
    html.push_str("</tr>\n");
    type Row = (&'static str, fn(&Plausibility) -> String);
    let rows: [Row; 7] = [
        ("ground penetration", |p| format!("{:.1} mm", p.penetration_mm)),
        ("floating", |p| format!("{:.1} mm", p.float_mm)),
        ("flight", |p| format!("{:.2} s", p.flight_s)),
        ("foot skate", |p| format!("{:.3} m/s", p.skate_m_per_s)),
        ("foot skate on its own contacts", |p| format!("{:.3} m/s", p.own_skate_m_per_s)),
        ("time standing on its own contacts", |p| format!("{:.0} %", 100.0 * p.own_stance_share)),
        ("jitter", |p| format!("{:.0} m/s³", p.jitter_m_per_s3)),
    ];
    for (name, cell) in rows {
        html.push_str(&format!("<tr><th>{name}</th>{}</tr>\n", columns.iter().map(|p| format!("<td>{}</td>", cell(p))).collect::<String>()));
    }
    html.push_str("</table>\n");
    html
}

/// The vertical ground reaction on each foot over time, in body weights.
fn kinetics_section(kinetics: &control::Kinetics) -> String {
    if kinetics.frames.is_empty() {
        return String::new();
    }
    let times: Vec<f64> = kinetics.frames.iter().map(|f| f.mid_s()).collect();
    let [left, right] = [0, 1].map(|foot| kinetics.frames.iter().map(|f| f.loads.feet[foot].force_n.z / kinetics.weight_n).collect::<Vec<f64>>());
    let series = [
        Series { name: "left foot", values: &left, colour: PALETTE[0], dashed: false },
        Series { name: "right foot", values: &right, colour: PALETTE[1], dashed: false },
    ];
    format!(
        "<h2>Vertical ground reaction</h2>\n<p>The scene's vertical force on each foot over the body weight, each frame's mean, in the estimate re-simulated (<code>track.forces.mot</code>).</p>\n{}",
        line_plot(&times, &series, "time (s)", "vertical force / body weight")
    )
}

/// The estimate (and the ground truth) playing in 3D.
fn viewer_section(input: &ReportInput) -> Result<String, serde_json::Error> {
    let run = &input.scored.run;
    let times = &run.track.times_s;
    let truth_poses: Option<Vec<body::Q>> = run.truth.as_ref().map(|truth| times.iter().map(|&t| truth.pose_at(t)).collect());
    let mut tracks = vec![ViewedTrack { name: "estimate", colour: PALETTE[0], figure: &run.figure, poses: &run.track.poses }];
    if let (Some(truth), Some(poses)) = (&run.truth, &truth_poses) {
        tracks.push(ViewedTrack { name: "ground truth", colour: PALETTE[7], figure: truth.figure(), poses });
    }
    Ok(format!("<h2>3D view</h2>\n{}", motion_viewer(times, &tracks, &run.scene)?))
}

/// The overlay images, each captioned with its view, frame and time.
fn overlay_section(input: &ReportInput) -> String {
    if input.overlays.is_empty() {
        return String::new();
    }
    // Overlays over recorded video are JPEGs (`outputs::write_overlays`), over masks PNGs.
    let legend = if input.overlays.iter().any(|o| o.path.ends_with(".jpg")) {
        "The estimate over the recorded video: its silhouette tinted red, its skeleton yellow, the detected keypoints green."
    } else {
        "Observed silhouette grey, the estimated figure red, both orange."
    };
    let mut html = format!("<h2>Overlays</h2>\n<p>{legend}</p>\n");
    for o in input.overlays {
        let caption = format!("view {}, frame {}, {:.2} s", o.view, o.frame, o.time_s);
        html.push_str(&format!("<figure><img src=\"{0}\" alt=\"{1}\"><figcaption>{1}</figcaption></figure>\n", escape(&o.path), escape(&caption)));
    }
    html
}

/// The command line, version, sequence, training motions, figure, initial pose, scene, noise and
/// every setting.
fn provenance_section(p: &Provenance) -> Result<String, serde_json::Error> {
    let invocation = &p.invocation;
    let training = if invocation.training.is_empty() { "none".to_string() } else { format!("{} from {}", invocation.training_motions, invocation.training.join(", ")) };
    let rows = [
        ("command line", invocation.command_line.join(" ")),
        ("version", invocation.version.clone()),
        ("sequence", invocation.sequence.clone()),
        ("training motions", training),
        ("figure", p.figure_source.clone()),
        ("initial pose", p.initial_pose.clone()),
    ];
    let mut html = String::from("<h2>Provenance</h2>\n<table>\n");
    for (name, value) in rows {
        html.push_str(&format!("<tr><th>{name}</th><td><code>{}</code></td></tr>\n", escape(&value)));
    }
    html.push_str("</table>\n");
    for (name, json) in [("Figure dimensions", serde_json::to_string_pretty(&p.figure)?), ("Scene", serde_json::to_string_pretty(&p.scene)?), ("Noise σ per frame (m, rad)", serde_json::to_string_pretty(&p.noise_sigma)?), ("Settings (the resolved configuration)", serde_json::to_string_pretty(&p.config)?)] {
        html.push_str(&format!("<h3>{name}</h3>\n<pre>{}</pre>\n", escape(&json)));
    }
    Ok(html)
}
