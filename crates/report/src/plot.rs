//! Plots as inline SVG, drawn with `plotters`: axes with ticks, labels with units, and the legend
//! in a column right of the plotting area, clear of the data. [`line_plot`] draws series against
//! a shared x; [`bar_plot`] draws one value (with a ± whisker) per named category.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// Width of a plot, px.
const WIDTH: u32 = 760;
/// Height of a plot, px.
const HEIGHT: u32 = 300;
/// Width of the legend column right of the plotting area, px.
const LEGEND_WIDTH: u32 = 170;
/// Font size of tick labels and the legend, px.
const FONT_PX: u32 = 13;

/// A line of a plot.
pub struct Series<'a> {
    /// Its name in the legend.
    pub name: &'a str,
    /// One value per x (non-finite values leave a gap).
    pub values: &'a [f64],
    /// Its colour, `#rrggbb`.
    pub colour: &'a str,
    /// Dashed (a reference, such as the ground truth) rather than solid.
    pub dashed: bool,
}

/// The `#rrggbb` colours the reports give their series in turn.
pub const PALETTE: [&str; 8] = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"];

/// An SVG plot of `series` against `xs` (increasing), axes labelled `x_label` and `y_label` (with
/// their units).
pub fn line_plot(xs: &[f64], series: &[Series], x_label: &str, y_label: &str) -> String {
    let (x0, x1) = padded_range(xs.iter().copied(), 0.0);
    let (y0, y1) = padded_range(series.iter().flat_map(|s| s.values.iter().copied()), 0.05);
    let legend: Vec<(&str, &str, bool)> = series.iter().map(|s| (s.name, s.colour, s.dashed)).collect();
    svg(&legend, |area| {
        let mut chart = chart_builder(area).build_cartesian_2d(x0..x1, y0..y1)?;
        chart.configure_mesh().x_desc(x_label).y_desc(y_label).label_style(("sans-serif", FONT_PX)).light_line_style(WHITE).draw()?;
        for s in series {
            let style = ShapeStyle { color: colour(s.colour).to_rgba(), filled: false, stroke_width: 2 };
            for run in finite_runs(xs, s.values) {
                if s.dashed {
                    chart.draw_series(DashedLineSeries::new(run, 6, 4, style))?;
                } else {
                    chart.draw_series(LineSeries::new(run, style))?;
                }
            }
        }
        Ok(())
    })
}

/// An SVG bar chart: one bar per `(category, value, ± whisker)`, in `colour`, named `name` in the
/// legend, the value axis labelled `y_label` (with its unit).
pub fn bar_plot(bars: &[(&str, f64, f64)], name: &str, colour: &str, y_label: &str) -> String {
    let top = bars.iter().map(|(_, v, e)| v + e).filter(|v| v.is_finite()).fold(0.0, f64::max).max(1e-9) * 1.05;
    let fill = self::colour(colour);
    svg(&[(name, colour, false)], |area| {
        // plotters' segments of `0..n` run to n inclusive: n bars take `0..n - 1`.
        let mut chart = chart_builder(area).build_cartesian_2d((0..bars.len().max(2) - 1).into_segmented(), 0.0..top)?;
        chart
            .configure_mesh()
            .y_desc(y_label)
            .label_style(("sans-serif", FONT_PX))
            .light_line_style(WHITE)
            .x_labels(bars.len())
            .x_label_formatter(&|x| match x {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => bars.get(*i).map_or(String::new(), |b| b.0.to_string()),
                SegmentValue::Last => String::new(),
            })
            .draw()?;
        chart.draw_series(bars.iter().enumerate().map(|(i, (_, v, _))| {
            let mut bar = Rectangle::new([(SegmentValue::Exact(i), 0.0), (SegmentValue::Exact(i + 1), *v)], fill.filled());
            bar.set_margin(0, 0, 16, 16);
            bar
        }))?;
        chart.draw_series(bars.iter().enumerate().filter(|(_, (_, _, e))| *e > 0.0).map(|(i, (_, v, e))| PathElement::new(vec![(SegmentValue::CenterOf(i), v - e), (SegmentValue::CenterOf(i), v + e)], BLACK)))?;
        Ok(())
    })
}

/// The plot's SVG: `draw` fills the plotting area, the legend entries `(name, colour, dashed)`
/// go in the column right of it. A drawing error (none is expected when writing to a string)
/// becomes a paragraph saying so.
fn svg(legend: &[(&str, &str, bool)], draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<(), Box<dyn std::error::Error>>) -> String {
    let mut text = String::new();
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE)?;
        let (plot, key) = root.split_horizontally(WIDTH - LEGEND_WIDTH);
        draw(&plot)?;
        for (i, (name, colour, dashed)) in legend.iter().enumerate() {
            let y = 24 + 20 * i as i32;
            let style = ShapeStyle { color: self::colour(colour).to_rgba(), filled: false, stroke_width: 2 };
            if *dashed {
                key.draw(&DashedPathElement::new(vec![(8, y), (36, y)], 6, 4, style))?;
            } else {
                key.draw(&PathElement::new(vec![(8, y), (36, y)], style))?;
            }
            key.draw(&Text::new(name.to_string(), (42, y - FONT_PX as i32 / 2), ("sans-serif", FONT_PX)))?;
        }
        root.present()?;
        Ok(())
    })();
    match result {
        Ok(()) => text + "\n",
        Err(e) => format!("<p>the plot could not be drawn: {}</p>\n", crate::html::escape(&e.to_string())),
    }
}

/// The chart layout every plot shares: margins and the tick-label areas.
fn chart_builder<'a, 'b>(area: &'a DrawingArea<SVGBackend<'b>, Shift>) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut builder = ChartBuilder::on(area);
    builder.margin(12).x_label_area_size(44).y_label_area_size(64);
    builder
}

/// The finite range of `values`, widened by `pad` of its span on each side (a unit range
/// around a single value, and 0-1 when there is none).
fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 0.5, hi + 0.5);
    }
    (lo - pad * (hi - lo), hi + pad * (hi - lo))
}

/// The runs of consecutive points `(x, y)` with finite y.
fn finite_runs(xs: &[f64], ys: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (&x, &y) in xs.iter().zip(ys) {
        match runs.last_mut() {
            Some(run) if y.is_finite() => run.push((x, y)),
            Some(run) if !run.is_empty() => runs.push(Vec::new()),
            _ => {}
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// A `#rrggbb` colour (black when it is not one).
fn colour(hex: &str) -> RGBColor {
    let channel = |i: usize| hex.get(i..i + 2).and_then(|c| u8::from_str_radix(c, 16).ok()).unwrap_or(0);
    RGBColor(channel(1), channel(3), channel(5))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_plot_has_tick_labels_axis_labels_and_its_legend_right_of_the_data() {
        let xs: Vec<f64> = (0..50).map(|i| i as f64 / 25.0).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 40.0 + 10.0 * x).collect();
        let svg = line_plot(&xs, &[Series { name: "absolute", values: &ys, colour: "#d62728", dashed: false }], "time (s)", "error (mm)");
        assert!(svg.starts_with("<svg"), "{svg}");
        assert!(svg.contains("time (s)") && svg.contains("error (mm)"));
        assert!(svg.matches("<text").count() > 8, "tick labels on both axes");
        let legend = svg.find(">\nabsolute\n</text>").expect("the legend's entry");
        let x: f64 = svg[..legend].rsplit("<text x=\"").next().unwrap().split('"').next().unwrap().parse().unwrap();
        assert!(x > (WIDTH - LEGEND_WIDTH) as f64, "the legend at x = {x} is right of the plotting area");
    }

    #[test]
    fn gaps_and_ranges() {
        assert_eq!(finite_runs(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0]), vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
        assert_eq!(padded_range([f64::NAN].into_iter(), 0.1), (0.0, 1.0));
        assert_eq!(padded_range([2.0, 2.0].into_iter(), 0.1), (1.5, 2.5));
        assert_eq!(colour("#1f77b4"), RGBColor(0x1f, 0x77, 0xb4));
    }

    #[test]
    fn a_bar_plot_names_every_category() {
        let svg = bar_plot(&[("physics", 40.0, 2.0), ("pf-smooth", 90.0, 5.0)], "absolute error", "#1f77b4", "error (mm)");
        assert!(svg.contains("physics") && svg.contains("pf-smooth") && svg.contains("error (mm)"), "{svg}");
    }
}
