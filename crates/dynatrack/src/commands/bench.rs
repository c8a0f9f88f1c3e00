//! `dynatrack bench`: every method on every sequence, over seeds.

use crate::output::{write, Outputs};
use crate::progress::progress;
use anyhow::{bail, Result};
use body::bounds;
use experiments::bench::{bench, bench_markdown, bench_svg, Method, MethodResult};
use mocap::{load_motions, ImportOptions};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use vision::Sequence;

/// Options of `dynatrack bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Sequence folders.
    #[arg(required = true)]
    sequences: Vec<PathBuf>,
    /// Training motions (files or folders).
    #[arg(long, num_args = 1.., required = true)]
    train: Vec<PathBuf>,
    /// Methods, comma-separated: `physics`, `pf-<prior>`, `apf<layers>-<prior>`.
    #[arg(long, default_value = "physics,pf-smooth,pf-mocap,apf5-smooth,apf5-mocap")]
    methods: String,
    /// Seeds per sequence.
    #[arg(long, default_value_t = 3)]
    seeds: usize,
    /// Particles [default: 250 with several views, 1000 with one].
    #[arg(long)]
    particles: Option<usize>,
    /// Output folder (results.json, results.md, errors.svg, results.html).
    #[arg(long)]
    out: PathBuf,
    /// Print the results as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: BenchArgs) -> Result<()> {
    let methods = checked_methods(&args.methods, args.seeds, args.particles)?;
    let mut outputs = Outputs::new(args.sequences.iter().chain(&args.train));
    let out = outputs.folder(&args.out)?;
    let sequences: Vec<Sequence> = args.sequences.iter().map(|dir| Sequence::load(dir)).collect::<Result<_, _>>()?;
    let training = load_motions(&args.train, &ImportOptions::default())?;
    let bar = progress(0, "benchmarking", args.json);
    let results = bench(&sequences, &training, &methods, args.seeds, args.particles, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    write_results(outputs, &out, &results, &methods, &args.sequences, args.seeds)?;
    if args.json {
        println!("{}", serde_json::json!({ "methods": results }));
    } else {
        print!("{}", bench_markdown(&results, &methods));
        println!("wrote {}", args.out.display());
    }
    Ok(())
}

/// Writes the results into the staging folder `out` of `outputs` and publishes them:
/// `results.json` (`{"methods": …}`), `results.md`, `errors.svg` and `results.html`, for
/// `sequences` (folders) over `seeds` seeds.
pub fn write_results(outputs: Outputs, out: &Path, results: &BTreeMap<String, MethodResult>, methods: &[(String, Method)], sequences: &[PathBuf], seeds: usize) -> Result<()> {
    let report = serde_json::json!({ "methods": results });
    write(&out.join("results.json"), serde_json::to_string_pretty(&report)?.as_bytes())?;
    write(&out.join("results.md"), bench_markdown(results, methods).as_bytes())?;
    write(&out.join("errors.svg"), bench_svg(results, methods).as_bytes())?;
    write(&out.join("results.html"), bench_page(results, methods, sequences, seeds).as_bytes())?;
    outputs.publish()
}

/// The methods of `--methods` (comma-separated names), each parsed and its layers within their
/// bound, after `--seeds` and `--particles` are checked against theirs.
pub fn checked_methods(names: &str, seeds: usize, particles: Option<usize>) -> Result<Vec<(String, Method)>> {
    let mut methods = Vec::new();
    for name in names.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        let Some(method) = Method::parse(name) else { bail!("--methods: `{name}` is not physics, pf-<prior> or apf<layers>-<prior>") };
        methods.push((name.to_string(), method));
    }
    bounds::count("--seeds", seeds, 1, bounds::MAX_SEEDS)?;
    if let Some(n) = particles {
        bounds::count("--particles", n, 1, bounds::MAX_PARTICLES)?;
    }
    for (name, method) in &methods {
        if let track::Filter::Apf { layers } = method.filter {
            bounds::count(&format!("--methods {name}: layers"), layers, 1, bounds::MAX_LAYERS)?;
        }
    }
    Ok(methods)
}

/// `results.html`: every method's means over all runs on one page (`report::comparison_page`),
/// under the bar chart of the absolute errors.
fn bench_page(results: &BTreeMap<String, MethodResult>, methods: &[(String, Method)], sequences: &[PathBuf], seeds: usize) -> String {
    let sequences: Vec<String> = sequences.iter().map(|s| s.display().to_string()).collect();
    let group = format!("{} sequences × {seeds} seeds", sequences.len());
    let rows: Vec<report::ComparisonRow> = methods
        .iter()
        .filter_map(|(name, _)| {
            let r = results.get(name)?;
            Some(report::ComparisonRow {
                sequence: group.clone(),
                method: name.clone(),
                report: None,
                overlay: None,
                abs_mm: Some((r.abs_mm.mean, r.abs_mm.std)),
                rel_mm: Some((r.rel_mm.mean, r.rel_mm.std)),
                reprojection_px: None,
                plausibility: r.plausibility,
                truth_plausibility: Some(r.truth_plausibility),
                frames_per_s: r.frames_per_s,
            })
        })
        .collect();
    let intro = format!(
        "<p>Sequences: {}. Means and standard deviations over runs (each run's mean error); the ground truth's plausibility at the runs' frame times is the first row. Per sequence: <code>results.md</code>.</p>\n{}",
        report::html::escape(&sequences.join(", ")),
        bench_svg(results, methods)
    );
    report::comparison_page("dynatrack bench: every method over seeds", &intro, &rows)
}
