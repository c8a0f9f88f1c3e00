//! The HTML report of a track: its configuration, errors over time (an inline SVG plot), physical
//! plausibility, speed, the vertical ground reaction per foot, and the overlay images written
//! beside it.

use eval::plausibility::Plausibility;
use eval::score::Errors;

/// What a report shows.
pub struct ReportInput<'a> {
    /// Title, e.g. the sequence's folder.
    pub title: &'a str,
    /// Frame times, s.
    pub times_s: &'a [f64],
    /// Absolute and pelvis-relative errors per frame, mm, when there is ground truth.
    pub errors: Option<&'a Errors>,
    /// Plausibility metrics.
    pub plausibility: &'a Plausibility,
    /// The ground truth's plausibility at the same frame times, when there is a truth.
    pub truth_plausibility: Option<&'a Plausibility>,
    /// Frames per second of the run.
    pub frames_per_s: f64,
    /// The configuration, as pretty JSON.
    pub config_json: &'a str,
    /// Overlay images, relative to the report.
    pub overlays: &'a [String],
    /// The loads of the estimate re-simulated.
    pub kinetics: &'a control::Kinetics,
}

/// `text` with the characters HTML gives a meaning escaped.
pub(crate) fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// An SVG line plot of series (name, values, colour) against `xs` (increasing).
pub fn line_plot(xs: &[f64], series: &[(&str, &[f64], &str)], x_label: &str, y_label: &str) -> String {
    let (w, h, m) = (720.0, 300.0, 50.0);
    let max_t = xs.last().copied().unwrap_or(1.0).max(1e-9);
    let min_t = xs.first().copied().unwrap_or(0.0);
    let max_y = series.iter().flat_map(|(_, v, _)| v.iter()).cloned().filter(|v| v.is_finite()).fold(1.0, f64::max);
    let x = |t: f64| m + (w - 2.0 * m) * (t - min_t) / (max_t - min_t).max(1e-9);
    let y = |v: f64| h - m - (h - 2.0 * m) * v / max_y;
    let mut svg = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
    svg.push_str(&format!(
        "<line x1=\"{m}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/><line x1=\"{m}\" y1=\"{m}\" x2=\"{m}\" y2=\"{}\" stroke=\"black\"/>\n",
        h - m,
        w - m,
        h - m,
        h - m
    ));
    svg.push_str(&format!("<text x=\"{}\" y=\"{}\">{x_label}</text><text x=\"5\" y=\"20\">{y_label}, max {max_y:.0}</text>\n", w / 2.0 - 60.0, h - 10.0));
    for (i, (name, values, colour)) in series.iter().enumerate() {
        let points: Vec<String> = xs.iter().zip(values.iter()).map(|(t, v)| format!("{:.1},{:.1}", x(*t), y(*v))).collect();
        svg.push_str(&format!("<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\" points=\"{}\"/>\n", points.join(" ")));
        svg.push_str(&format!("<text x=\"{}\" y=\"{}\" fill=\"{colour}\">{name}</text>\n", w - m - 90.0, m + 15.0 * i as f64));
    }
    svg.push_str("</svg>\n");
    svg
}

/// The report as a self-contained HTML page.
pub fn html_report(input: &ReportInput) -> String {
    let p = input.plausibility;
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>dynatrack: {0}</title>\n<style>body{{font-family:sans-serif;margin:2em;max-width:60em}}td,th{{padding:0.2em 0.8em;text-align:left}}img{{width:320px;margin:2px}}pre{{background:#f4f4f4;padding:1em}}</style></head><body>\n<h1>dynatrack track: {0}</h1>\n",
        escape(input.title)
    );
    html.push_str("<h2>Summary</h2>\n<table>\n");
    html.push_str(&format!("<tr><th>frames</th><td>{}</td></tr><tr><th>speed</th><td>{:.1} frames/s</td></tr>\n", input.times_s.len(), input.frames_per_s));
    if let Some(errors) = input.errors {
        let ((am, asd), (rm, rsd)) = (errors.absolute(), errors.relative());
        html.push_str(&format!("<tr><th>absolute error</th><td>{am:.1} ± {asd:.1} mm</td></tr><tr><th>pelvis-relative error</th><td>{rm:.1} ± {rsd:.1} mm</td></tr>\n"));
    }
    html.push_str("</table>\n<h2>Plausibility</h2>\n<table>\n<tr><th></th><th>track</th>");
    let columns: Vec<&Plausibility> = std::iter::once(p).chain(input.truth_plausibility).collect();
    if input.truth_plausibility.is_some() {
        html.push_str("<th>ground truth, at the track's frame times</th>");
    }
    html.push_str("</tr>\n");
    let rows: [(&str, fn(&Plausibility) -> String); 5] = [
        ("ground penetration", |p| format!("{:.1} mm", p.penetration_mm)),
        ("floating", |p| format!("{:.1} mm", p.float_mm)),
        ("flight", |p| format!("{:.2} s", p.flight_s)),
        ("foot skate", |p| format!("{:.3} m/s", p.skate_m_per_s)),
        ("jitter", |p| format!("{:.0} m/s³", p.jitter_m_per_s3)),
    ];
    for (name, cell) in rows {
        html.push_str(&format!("<tr><th>{name}</th>{}</tr>\n", columns.iter().map(|p| format!("<td>{}</td>", cell(p))).collect::<String>()));
    }
    html.push_str("</table>\n");
    if let Some(errors) = input.errors {
        html.push_str("<h2>Error over time</h2>\n");
        html.push_str(&line_plot(input.times_s, &[("absolute", &errors.absolute_mm, "#d62728"), ("pelvis-relative", &errors.relative_mm, "#1f77b4")], "time (s)", "15-marker error (mm)"));
    }
    if !input.kinetics.frames.is_empty() {
        let frames = &input.kinetics.frames;
        let times: Vec<f64> = frames.iter().map(|f| f.mid_s()).collect();
        let [left, right] = [0, 1].map(|foot| frames.iter().map(|f| f.loads.feet[foot].force_n.z / input.kinetics.weight_n).collect::<Vec<f64>>());
        html.push_str("<h2>Vertical ground reaction</h2>\n<p>Per foot, over the body weight: the estimate re-simulated (<code>track.forces.mot</code>).</p>\n");
        html.push_str(&line_plot(&times, &[("left foot", &left, "#2ca02c"), ("right foot", &right, "#9467bd")], "time (s)", "vertical force / body weight"));
    }
    if !input.overlays.is_empty() {
        html.push_str("<h2>Overlays</h2>\n<p>Observed silhouette grey, the estimated figure red, both orange.</p>\n");
        for image in input.overlays {
            html.push_str(&format!("<img src=\"{0}\" alt=\"{0}\">\n", escape(image)));
        }
    }
    html.push_str(&format!("<h2>Configuration</h2>\n<pre>{}</pre>\n</body></html>\n", escape(input.config_json)));
    html
}
