//! One HTML page comparing tracks of the same sequences by several methods (`dynatrack demo`'s
//! `index.html`, `dynatrack bench`'s `results.html`): per sequence (or group of runs), the
//! ground truth's plausibility and every method's absolute and pelvis-relative 15-marker errors
//! (mm, §4.1 of the paper), plausibility (mm, s, m/s, m/s³) and speed, each linked to its own
//! report when it has one, with its first overlay.

use crate::html::escape;
use eval::plausibility::Plausibility;

/// One track in the comparison.
pub struct ComparisonRow {
    /// The sequence (or group of runs), e.g. `walk-4view`.
    pub sequence: String,
    /// The method, e.g. `physics APF 3`.
    pub method: String,
    /// Its report, relative to the page, when it has one.
    pub report: Option<String>,
    /// Its first overlay image, relative to the page.
    pub overlay: Option<String>,
    /// Mean and standard deviation of the absolute error, mm.
    pub abs_mm: Option<(f64, f64)>,
    /// Mean and standard deviation of the pelvis-relative error, mm.
    pub rel_mm: Option<(f64, f64)>,
    /// Mean distance of the figure's projected joints to the detected keypoints, px (sequences
    /// with keypoints: real video, where there is no ground truth).
    pub reprojection_px: Option<f64>,
    /// The track's plausibility.
    pub plausibility: Plausibility,
    /// The ground truth's plausibility at the track's frame times.
    pub truth_plausibility: Option<Plausibility>,
    /// Frames per second of the run.
    pub frames_per_s: f64,
}

/// The plausibility cells of a row: penetration, floating, flight, skate (held to the truth's
/// contacts where there is one, then on the motion's own), jitter.
fn plausibility_cells(p: &Plausibility) -> String {
    format!(
        "<td>{:.1}</td><td>{:.1}</td><td>{:.2}</td><td>{:.3}</td><td>{:.3}</td><td>{:.0}</td>",
        p.penetration_mm, p.float_mm, p.flight_s, p.skate_m_per_s, p.own_skate_m_per_s, p.jitter_m_per_s3
    )
}

/// The page, titled `title`, `intro` (HTML) above the tables; rows of one sequence in a row.
pub fn comparison_page(title: &str, intro: &str, rows: &[ComparisonRow]) -> String {
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title>\n<style>body{{font-family:sans-serif;margin:2em;max-width:75em}}td,th{{padding:0.2em 0.7em;text-align:left}}tr.truth{{color:#555;font-style:italic}}img{{width:200px}}</style></head><body>\n<h1>{0}</h1>\n{intro}\n",
        escape(title)
    );
    let mut sequences: Vec<&str> = Vec::new();
    for row in rows {
        if !sequences.contains(&row.sequence.as_str()) {
            sequences.push(&row.sequence);
        }
    }
    let header = "<tr><th>method</th><th>abs error (mm)</th><th>rel error (mm)</th><th>reprojection (px)</th><th>penetration (mm)</th><th>floating (mm)</th><th>flight (s)</th><th>foot skate (m/s)</th><th>foot skate, own contacts (m/s)</th><th>jitter (m/s³)</th><th>frames/s</th><th>overlay</th></tr>\n";
    let mean_std = |v: Option<(f64, f64)>| v.map_or("–".into(), |(m, s)| format!("{m:.1} ± {s:.1}"));
    for sequence in sequences {
        let of_sequence: Vec<&ComparisonRow> = rows.iter().filter(|r| r.sequence == sequence).collect();
        html.push_str(&format!("<h2>{}</h2>\n<table>\n{header}", escape(sequence)));
        if let Some(truth) = of_sequence.iter().find_map(|r| r.truth_plausibility) {
            html.push_str(&format!("<tr class=\"truth\"><td>ground truth</td><td>0</td><td>0</td><td></td>{}<td></td><td></td></tr>\n", plausibility_cells(&truth)));
        }
        for row in of_sequence {
            let overlay = row.overlay.as_ref().map_or(String::new(), |o| format!("<a href=\"{0}\"><img src=\"{0}\" alt=\"overlay\"></a>", escape(o)));
            let method = match &row.report {
                Some(report) => format!("<a href=\"{}\">{}</a>", escape(report), escape(&row.method)),
                None => escape(&row.method),
            };
            html.push_str(&format!(
                "<tr><td>{method}</td><td>{}</td><td>{}</td><td>{}</td>{}<td>{:.1}</td><td>{overlay}</td></tr>\n",
                mean_std(row.abs_mm),
                mean_std(row.rel_mm),
                row.reprojection_px.map_or("–".into(), |px| format!("{px:.1}")),
                plausibility_cells(&row.plausibility),
                row.frames_per_s
            ));
        }
        html.push_str("</table>\n");
    }
    html.push_str("</body></html>\n");
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plausibility(skate: f64) -> Plausibility {
        Plausibility { penetration_mm: 1.0, float_mm: 2.0, flight_s: 0.0, skate_m_per_s: skate, own_skate_m_per_s: skate, own_stance_share: 0.9, jitter_m_per_s3: 100.0 }
    }

    #[test]
    fn every_sequence_gets_its_table_with_the_truth_first_and_every_method_linked() {
        let row = |sequence: &str, method: &str, abs: f64| ComparisonRow {
            sequence: sequence.into(),
            method: method.into(),
            report: Some(format!("{sequence}/{method}/report.html")),
            overlay: None,
            abs_mm: Some((abs, 1.0)),
            rel_mm: Some((abs - 2.0, 1.0)),
            reprojection_px: None,
            plausibility: plausibility(0.25),
            truth_plausibility: Some(plausibility(0.04)),
            frames_per_s: 10.0,
        };
        let page = comparison_page("demo <1>", "<p>intro</p>", &[
            row("walk", "a", 40.0),
            row("walk", "b", 50.0),
            row("fall", "a", 90.0),
            ComparisonRow { reprojection_px: Some(38.25), abs_mm: None, rel_mm: None, truth_plausibility: None, ..row("video", "c", 0.0) },
        ]);
        assert!(page.contains("<title>demo &lt;1&gt;</title>"));
        assert_eq!(page.matches("<h2>").count(), 3);
        assert_eq!(page.matches("class=\"truth\"").count(), 2);
        let walk = page.find("<h2>walk</h2>").unwrap();
        let (truth, b) = (page[walk..].find("0.040").unwrap(), page[walk..].find("walk/b/report.html").unwrap());
        assert!(truth < b, "the truth's row comes first");
        assert!(page.contains("<td>50.0 ± 1.0</td><td>48.0 ± 1.0</td><td>–</td><td>1.0</td><td>2.0</td><td>0.00</td><td>0.250</td><td>0.250</td><td>100</td><td>10.0</td>"));
        // A real video's row: no ground truth, its reprojection against the keypoints.
        assert!(page.contains("<td>–</td><td>–</td><td>38.2</td><td>1.0</td>"), "{page}");
    }
}
