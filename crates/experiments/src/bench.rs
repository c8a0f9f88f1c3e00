//! Comparing methods as the paper's §4.1 insists: every method on every sequence with the same
//! particles, likelihood, noise model and constraints; mean and standard deviation over seeds
//! (and sequences) of the errors, plausibility and speed.

use crate::ExperimentError;
use eval::metrics::{mean_std, MeanStd};
use eval::plausibility::Plausibility;
use eval::score::track_and_score;
use mocap::Motion;
use track::{Filter, Prior, TrackConfig, TrackRequest};
use vision::Sequence;

/// A method: a prior and a filter, named like `physics`, `pf-smooth` or `apf5-mocap`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Method {
    /// The prior.
    pub prior: Prior,
    /// The filter.
    pub filter: Filter,
}

impl Method {
    /// Parses a method name: `physics` (the physics prior with the particle filter), or
    /// `pf-<prior>` / `apf<layers>-<prior>` with a prior's command-line name.
    pub fn parse(name: &str) -> Option<Method> {
        if name == "physics" {
            return Some(Method { prior: Prior::Physics, filter: Filter::Pf });
        }
        let (filter, prior) = name.split_once('-')?;
        let prior: Prior = prior.parse().ok()?;
        // An annealed filter of no layers is no method.
        let filter = Filter::from_name(filter).filter(|f| *f != Filter::Apf { layers: 0 })?;
        Some(Method { prior, filter })
    }
}

/// One method's aggregate.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct MethodResult {
    /// Absolute error over runs (each run's mean), mm.
    pub abs_mm: MeanStd,
    /// Pelvis-relative error over runs, mm.
    pub rel_mm: MeanStd,
    /// Mean plausibility over runs.
    pub plausibility: Plausibility,
    /// Mean plausibility of the ground truth at the runs' frame times (the reference).
    pub truth_plausibility: Plausibility,
    /// Mean speed over runs.
    pub frames_per_s: f64,
    /// Number of runs (sequences × seeds).
    pub runs: usize,
    /// Absolute error per sequence (by folder name) over its seeds, mm.
    pub sequences: std::collections::BTreeMap<String, MeanStd>,
}

/// A sequence's name in the results: its folder's.
pub fn sequence_name(sequence: &Sequence) -> String {
    sequence.dir.file_name().map_or_else(|| sequence.dir.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// One run of the benchmark: a method on a sequence with one seed, as [`aggregate`] takes it
/// (and the Python package's batch runs pass it between processes, as JSON).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BenchRun {
    /// The method's name.
    pub method: String,
    /// The sequence's name (its folder's, [`sequence_name`]).
    pub sequence: String,
    /// The seed.
    pub seed: u64,
    /// Mean absolute error of the run, mm (None without ground truth).
    pub abs_mm: Option<f64>,
    /// Mean pelvis-relative error of the run, mm (None without ground truth).
    pub rel_mm: Option<f64>,
    /// Speed of the run, frames per second of wall time.
    pub frames_per_s: f64,
    /// Plausibility of the track.
    pub plausibility: Plausibility,
    /// Plausibility of the ground truth at the track's frame times (None without one).
    pub truth_plausibility: Option<Plausibility>,
}

/// Runs `method` (named `name`) on `sequence` with `seed` and `particles` particles (None: the
/// paper's default for the view count), trained on `training`.
pub fn bench_run(sequence: &Sequence, training: &[Motion], name: &str, method: Method, seed: u64, particles: Option<usize>) -> Result<BenchRun, ExperimentError> {
    let mut config = TrackConfig::new(method.prior, method.filter, sequence.cameras.len());
    config.seed = seed;
    if let Some(n) = particles {
        config.particles = n;
    }
    let request = TrackRequest { config, training: training.to_vec(), figure: None, start: None };
    let outcome = track_and_score(sequence, &request, |_| {})?;
    Ok(BenchRun {
        method: name.to_string(),
        sequence: sequence_name(sequence),
        seed,
        abs_mm: outcome.abs_mm().map(|a| a.0),
        rel_mm: outcome.rel_mm().map(|r| r.0),
        frames_per_s: outcome.run.frames_per_s(),
        plausibility: outcome.plausibility,
        truth_plausibility: outcome.truth_plausibility,
    })
}

/// Every method's aggregate of `runs`, which come in the benchmark's order (method by method;
/// within a method, sequence by sequence, each sequence's seeds in turn): the means and
/// standard deviations are summed in that order, so the same runs give the same numbers
/// bit for bit wherever they ran.
pub fn aggregate(runs: &[BenchRun]) -> std::collections::BTreeMap<String, MethodResult> {
    let mut results = std::collections::BTreeMap::new();
    let mut methods: Vec<&str> = Vec::new();
    for run in runs {
        if !methods.contains(&run.method.as_str()) {
            methods.push(&run.method);
        }
    }
    for name in methods {
        let runs: Vec<&BenchRun> = runs.iter().filter(|r| r.method == name).collect();
        let (mut abs, mut rel) = (Vec::new(), Vec::new());
        let mut per_sequence = std::collections::BTreeMap::new();
        // Consecutive runs of one sequence are its seeds.
        for group in runs.chunk_by(|a, b| a.sequence == b.sequence) {
            let sequence_abs: Vec<f64> = group.iter().filter_map(|r| r.abs_mm.zip(r.rel_mm).map(|(a, _)| a)).collect();
            for run in group {
                if let (Some(a), Some(r)) = (run.abs_mm, run.rel_mm) {
                    abs.push(a);
                    rel.push(r);
                }
            }
            if !sequence_abs.is_empty() {
                per_sequence.insert(group[0].sequence.clone(), mean_std(&sequence_abs).into());
            }
        }
        let speed: Vec<f64> = runs.iter().map(|r| r.frames_per_s).collect();
        let plausibility: Vec<Plausibility> = runs.iter().map(|r| r.plausibility).collect();
        let truth_plausibility: Vec<Plausibility> = runs.iter().filter_map(|r| r.truth_plausibility).collect();
        results.insert(
            name.to_string(),
            MethodResult {
                abs_mm: mean_std(&abs).into(),
                rel_mm: mean_std(&rel).into(),
                plausibility: Plausibility::mean(&plausibility),
                truth_plausibility: Plausibility::mean(&truth_plausibility),
                frames_per_s: mean_std(&speed).0,
                runs: speed.len(),
                sequences: per_sequence,
            },
        );
    }
    results
}

/// Runs every method on every sequence for `seeds` seeds with `particles` particles (None: the
/// paper's default for the view count), one [`bench_run`] after the other in the benchmark's
/// order, and [`aggregate`]s them; `progress(done, total)` after every run.
pub fn bench(
    sequences: &[Sequence],
    training: &[Motion],
    methods: &[(String, Method)],
    seeds: usize,
    particles: Option<usize>,
    mut progress: impl FnMut(usize, usize),
) -> Result<std::collections::BTreeMap<String, MethodResult>, ExperimentError> {
    let total = sequences.len() * methods.len() * seeds;
    let mut runs = Vec::with_capacity(total);
    for (name, method) in methods {
        for sequence in sequences {
            for seed in 1..=seeds as u64 {
                runs.push(bench_run(sequence, training, name, *method, seed, particles)?);
                progress(runs.len(), total);
            }
        }
    }
    Ok(aggregate(&runs))
}

/// The plausibility columns of a results row: penetration, floating, flight, foot skate, jitter.
pub fn plausibility_cells(p: &Plausibility) -> String {
    format!("{:.1} | {:.1} | {:.2} | {:.3} | {:.0}", p.penetration_mm, p.float_mm, p.flight_s, p.skate_m_per_s, p.jitter_m_per_s3)
}

/// The results as a markdown table, in the order of `methods`, ending with the ground truth's
/// plausibility at the same frame times.
pub fn bench_markdown(results: &std::collections::BTreeMap<String, MethodResult>, methods: &[(String, Method)]) -> String {
    let mut text = String::from("| method | abs (mm) | rel (mm) | penetration (mm) | floating (mm) | flight (s) | foot skate (m/s) | jitter (m/s³) | frames/s |\n|---|---|---|---|---|---|---|---|---|\n");
    for (name, _) in methods {
        if let Some(r) = results.get(name) {
            text.push_str(&format!("| {name} | {:.1} ± {:.1} | {:.1} ± {:.1} | {} | {:.1} |\n", r.abs_mm.mean, r.abs_mm.std, r.rel_mm.mean, r.rel_mm.std, plausibility_cells(&r.plausibility), r.frames_per_s));
        }
    }
    if let Some(r) = methods.iter().find_map(|(name, _)| results.get(name)) {
        text.push_str(&format!("| ground truth | | | {} | |\n", plausibility_cells(&r.truth_plausibility)));
    }
    text.push_str(&per_sequence_markdown(results, methods));
    text
}

/// The absolute error of every method on every sequence, and how much lower the physics prior's
/// is than each other method's (`1 − physics / other`), as a markdown table.
fn per_sequence_markdown(results: &std::collections::BTreeMap<String, MethodResult>, methods: &[(String, Method)]) -> String {
    let names: std::collections::BTreeSet<&String> = results.values().flat_map(|r| r.sequences.keys()).collect();
    if names.is_empty() {
        return String::new();
    }
    let present: Vec<&String> = methods.iter().map(|(n, _)| n).filter(|n| results.contains_key(*n)).collect();
    let mut text = format!("\n| sequence | {} |\n|---|{}\n", present.iter().map(|n| format!("{n} abs (mm)")).collect::<Vec<_>>().join(" | "), "---|".repeat(present.len()));
    for sequence in names {
        let physics = results.get("physics").and_then(|r| r.sequences.get(sequence)).map(|e| e.mean);
        let cells: Vec<String> = present
            .iter()
            .map(|name| match results[*name].sequences.get(sequence) {
                Some(e) => match physics.filter(|_| name.as_str() != "physics") {
                    Some(p) => format!("{:.1} ± {:.1} ({:+.0} %)", e.mean, e.std, 100.0 * (p / e.mean - 1.0)),
                    None => format!("{:.1} ± {:.1}", e.mean, e.std),
                },
                None => "–".into(),
            })
            .collect();
        text.push_str(&format!("| {sequence} | {} |\n", cells.join(" | ")));
    }
    if results.contains_key("physics") {
        text.push_str("\n(In parentheses: the physics prior's error relative to that method's.)\n");
    }
    text
}

/// A bar chart of the methods' absolute errors (with ±1 standard deviation over runs), as SVG.
pub fn bench_svg(results: &std::collections::BTreeMap<String, MethodResult>, methods: &[(String, Method)]) -> String {
    let bars: Vec<(&str, f64, f64)> = methods.iter().filter_map(|(name, _)| results.get(name).map(|r| (name.as_str(), r.abs_mm.mean, r.abs_mm.std))).collect();
    report::bar_plot(&bars, "mean ± std over runs", report::plot::PALETTE[1], "absolute 15-marker error (mm)")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(walk: f64, jog: f64) -> MethodResult {
        let sequences = [("walk4".to_string(), MeanStd { mean: walk, std: 1.0 }), ("jog4".to_string(), MeanStd { mean: jog, std: 2.0 })].into_iter().collect();
        let overall = MeanStd { mean: 0.5 * (walk + jog), std: 0.0 };
        MethodResult { abs_mm: overall, rel_mm: overall, plausibility: Plausibility::default(), truth_plausibility: Plausibility::default(), frames_per_s: 1.0, runs: 2, sequences }
    }

    fn run(method: &str, sequence: &str, seed: u64, abs_mm: Option<f64>) -> BenchRun {
        let plausibility = Plausibility { penetration_mm: seed as f64, ..Plausibility::default() };
        BenchRun { method: method.into(), sequence: sequence.into(), seed, abs_mm, rel_mm: abs_mm.map(|a| a / 2.0), frames_per_s: 10.0 * seed as f64, plausibility, truth_plausibility: Some(Plausibility::default()) }
    }

    #[test]
    fn the_aggregate_is_per_method_and_per_sequence_over_the_runs_with_errors() {
        let runs = [run("physics", "walk4", 1, Some(40.0)), run("physics", "walk4", 2, Some(50.0)), run("physics", "jog4", 1, None), run("pf-smooth", "walk4", 1, Some(90.0))];
        let results = aggregate(&runs);
        let physics = &results["physics"];
        assert_eq!((physics.runs, physics.abs_mm.mean, physics.rel_mm.mean), (3, 45.0, 22.5));
        assert_eq!(physics.sequences.keys().collect::<Vec<_>>(), ["walk4"], "a sequence without ground truth has no error");
        assert_eq!(physics.sequences["walk4"].mean, 45.0);
        assert!((physics.frames_per_s - 40.0 / 3.0).abs() < 1e-12 && (physics.plausibility.penetration_mm - 4.0 / 3.0).abs() < 1e-12);
        assert_eq!((results["pf-smooth"].runs, results["pf-smooth"].abs_mm.mean), (1, 90.0));
        let text = serde_json::to_string(&runs[0]).unwrap();
        assert_eq!(serde_json::from_str::<BenchRun>(&text).unwrap(), runs[0], "a run crosses processes as JSON unchanged");
    }

    #[test]
    fn the_markdown_compares_every_method_with_the_physics_prior_per_sequence() {
        let methods: Vec<(String, Method)> = ["physics", "pf-smooth"].iter().map(|n| (n.to_string(), Method::parse(n).unwrap())).collect();
        let results = [("physics".to_string(), result(40.0, 90.0)), ("pf-smooth".to_string(), result(100.0, 90.0))].into_iter().collect();
        let text = bench_markdown(&results, &methods);
        assert!(text.contains("| walk4 | 40.0 ± 1.0 | 100.0 ± 1.0 (-60 %) |"), "{text}");
        assert!(text.contains("| jog4 | 90.0 ± 2.0 | 90.0 ± 2.0 (+0 %) |"), "{text}");
    }
}
