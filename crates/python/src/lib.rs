//! dynatrack's Python bindings: the `dynatrack._native` extension module, which the pure-Python
//! package `dynatrack` (`python/dynatrack/`) wraps. Every function calls the same library
//! functions as the command line (`crates/dynatrack`'s commands, `experiments::bench`,
//! `eval::score`), runs with the GIL released, and turns an error into
//! `dynatrack.DynatrackError` with the command line's one-line message.
//!
//! Structured results cross as JSON text (the package parses it), poses and markers as numpy
//! arrays: poses (N, 31) in `body::DOF_NAMES` order (m, rad), markers (N, 15, 3) in metres, z up.

use body::markers::EVAL_MARKER_COUNT;
use body::{Figure, Q, DOF_COUNT, DOF_NAMES};
use dynatrack::commands;
use dynatrack::commands::track::Estimate;
use experiments::bench::{aggregate, bench, bench_run, BenchRun};
use mocap::{load_motions, ImportOptions};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use std::path::PathBuf;
use vision::Sequence;

/// A pose array, a marker array, the frame times (s) and a JSON object of the rest.
type Frames<'py> = (Bound<'py, PyAny>, Bound<'py, PyAny>, Vec<f64>, String);

/// `error` as `dynatrack.DynatrackError` with its one-line message.
fn py_error(py: Python<'_>, error: anyhow::Error) -> PyErr {
    let message = dynatrack::message::one_line(&error);
    match py.import("dynatrack._errors").and_then(|m| m.getattr("DynatrackError")).and_then(|class| class.call1((message,))) {
        Ok(exception) => PyErr::from_value(exception),
        Err(e) => e,
    }
}

/// Runs `work` with the GIL released, on a pool of `threads` threads for the tracker's parallel
/// loops (None: rayon's global pool, one thread per core), and raises its error.
fn run<T: Send>(py: Python<'_>, threads: Option<usize>, work: impl FnOnce() -> anyhow::Result<T> + Send) -> PyResult<T> {
    let result = py.detach(|| match threads {
        None => work(),
        Some(n) => {
            body::bounds::count("threads", n, 1, 1024)?;
            rayon::ThreadPoolBuilder::new().num_threads(n).build()?.install(work)
        }
    });
    result.map_err(|e| py_error(py, e))
}

/// `poses` as a float64 array of shape (N, 31).
fn pose_array<'py>(py: Python<'py>, poses: &[Q]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = poses.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat).reshape([poses.len(), DOF_COUNT])?.into_any())
}

/// The 15 evaluation markers of `figure` at every pose, m (z up), as an array of shape (N, 15, 3).
fn marker_array<'py>(py: Python<'py>, figure: &Figure, poses: &[Q]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = poses.iter().flat_map(|q| figure.marker_positions(q).into_iter().take(EVAL_MARKER_COUNT).flat_map(|p| [p.x, p.y, p.z])).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([poses.len(), EVAL_MARKER_COUNT, 3])?.into_any())
}

/// The names of the 31 pose values, in the order of a pose array's columns.
#[pyfunction]
fn dof_names() -> Vec<&'static str> {
    DOF_NAMES.to_vec()
}

/// Fits the figure to a motion-capture file as `dynatrack import` does; returns the poses, the
/// markers, the frame times and a JSON object with `fps`, `figure` and the import's summary.
#[pyfunction]
#[pyo3(signature = (path, fps=None, skeleton=None, up=None, units=None, map=None))]
fn import_motion<'py>(py: Python<'py>, path: PathBuf, fps: Option<f64>, skeleton: Option<PathBuf>, up: Option<String>, units: Option<String>, map: Option<PathBuf>) -> PyResult<Frames<'py>> {
    let imported = run(py, None, || {
        let options = commands::import::import_options(skeleton, fps, up.as_deref(), units.as_deref(), map)?;
        Ok(mocap::import(&path, &options, |_, _| {})?)
    })?;
    let motion = &imported.motion;
    let rest = serde_json::json!({
        "fps": motion.fps(),
        "figure": motion.figure().to_file(),
        "fit_error_mm": imported.fit_error,
        "source_height_m": imported.source_height_m,
        "metres_per_unit": imported.metres_per_unit,
        "warnings": imported.warnings,
    });
    Ok((pose_array(py, motion.frames())?, marker_array(py, motion.figure(), motion.frames())?, motion.times_s(), rest.to_string()))
}

/// Reads a `*.motion.json` as `Motion::load` does; returns what [`import_motion`] does
/// (without the import's summary).
#[pyfunction]
fn load_motion<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Frames<'py>> {
    let motion = run(py, None, || Ok(mocap::Motion::load(&path)?))?;
    let rest = serde_json::json!({ "fps": motion.fps(), "figure": motion.figure().to_file() });
    Ok((pose_array(py, motion.frames())?, marker_array(py, motion.figure(), motion.frames())?, motion.times_s(), rest.to_string()))
}

/// The filter of a name: `pf`, `apf` (5 layers, as `track --filter apf`) or `apf<layers>`.
fn parse_filter(name: &str) -> anyhow::Result<track::Filter> {
    let filter = match name {
        "apf" => track::Filter::Apf { layers: 5 },
        other => track::Filter::from_name(other).ok_or_else(|| anyhow::anyhow!("filter `{}` is not pf, apf or apf<layers>", body::quote::excerpt(other)))?,
    };
    if let track::Filter::Apf { layers } = filter {
        body::bounds::count("filter: layers", layers, 1, body::bounds::MAX_LAYERS)?;
    }
    Ok(filter)
}

/// Tracks a sequence folder as `dynatrack track` does (the mean estimate, or with `estimate`
/// `simulated` its re-simulation; `figure`, `views` and `init` as `track`'s), with the settings of
/// `config` (a TOML file) or `settings` (a JSON object of the same keys) under `prior`,
/// `filter`, `particles` and `seed`; writes the track's folder to `out` when given (as `track
/// --out`, overlays every 10th frame). Returns the poses, the markers, the frame times and a
/// JSON object with `metrics` (`abs_mm`, `rel_mm`), `plausibility`, `truth_plausibility`,
/// `timing`, `jumps` (proposed, accepted), `seconds`, `frames_per_s`, `figure`, `config`, `reanchors` (the simulated
/// estimate's), `kinetics` (the mean re-simulated's, as `track --json`'s) and `resimulation_s`
/// (the re-simulation's time).
#[pyfunction]
#[pyo3(signature = (sequence, prior=None, filter=None, particles=None, train=Vec::new(), seed=None, config=None, settings=None, out=None, threads=None, estimate=None, figure=None, views=Vec::new(), init=None))]
#[allow(clippy::too_many_arguments)] // the Python function's keyword arguments
fn track_sequence<'py>(
    py: Python<'py>,
    sequence: PathBuf,
    prior: Option<String>,
    filter: Option<String>,
    particles: Option<usize>,
    train: Vec<PathBuf>,
    seed: Option<u64>,
    config: Option<PathBuf>,
    settings: Option<String>,
    out: Option<PathBuf>,
    threads: Option<usize>,
    estimate: Option<String>,
    figure: Option<PathBuf>,
    views: Vec<String>,
    init: Option<String>,
) -> PyResult<Frames<'py>> {
    let (output, config) = run(py, threads, || {
        if let Some(n) = particles {
            body::bounds::count("particles", n, 1, body::bounds::MAX_PARTICLES)?;
        }
        let prior = prior.as_deref().map(|p| p.parse::<track::Prior>().map_err(|_| anyhow::anyhow!("prior `{}` is not physics, passive, smooth, constvel or mocap", body::quote::excerpt(p)))).transpose()?;
        let filter = filter.as_deref().map(parse_filter).transpose()?;
        let estimate = match estimate.as_deref() {
            None => Estimate::Mean,
            Some(name) => <Estimate as clap::ValueEnum>::from_str(name, false).map_err(|_| anyhow::anyhow!("estimate `{}` is not mean or simulated", body::quote::excerpt(name)))?,
        };
        let init_file = init.as_deref().map(|spec| PathBuf::from(commands::motion_path(spec)));
        let inputs = [&sequence].into_iter().chain(&config).chain(&train).chain(&figure).chain(&init_file);
        let mut outputs = dynatrack::output::Outputs::new(inputs);
        let dir = out.as_deref().map(|out| outputs.folder(out)).transpose()?;
        let loaded = Sequence::load(&sequence)?;
        let loaded = if views.is_empty() { loaded } else { loaded.with_views(&views)? };
        let (text, label) = match (&config, &settings) {
            (Some(path), _) => (Some(body::bounds::read_text(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?), path.display().to_string()),
            (None, Some(json)) => {
                let value: serde_json::Value = serde_json::from_str(json)?;
                let table = toml::Value::try_from(value).map_err(|e| anyhow::anyhow!("config: {e}"))?;
                (Some(toml::to_string(&table).map_err(|e| anyhow::anyhow!("config: {e}"))?), "config".to_string())
            }
            (None, None) => (None, "settings".to_string()),
        };
        let overrides = track::Overrides { prior, filter, particles, seed };
        let config = commands::track::resolve_config(text.as_deref(), &label, &loaded, overrides)?;
        let training = if train.is_empty() { Vec::new() } else { load_motions(&train, &ImportOptions::default())? };
        let invocation = commands::invocation(&sequence, &train, training.len());
        let request = commands::track::track_request(config.clone(), training, figure.as_deref(), init.as_deref())?;
        let mean = eval::score::track_and_score(&loaded, &request, |_| {})?;
        let output = commands::track::chosen_estimate(mean, &config, estimate)?;
        if let Some(dir) = dir {
            commands::write_track(&dir, &sequence.display().to_string(), &loaded, &output.outcome, &output.kinetics, &config, &invocation, 10)?;
            outputs.publish()?;
        }
        Ok((output, config))
    })?;
    let (outcome, reanchors, kinetics) = (&output.outcome, output.reanchors, &output.report);
    let run_ = &outcome.run;
    let rest = serde_json::json!({
        "metrics": {
            "abs_mm": outcome.abs_mm().map(eval::metrics::MeanStd::from),
            "rel_mm": outcome.rel_mm().map(eval::metrics::MeanStd::from),
        },
        "plausibility": outcome.plausibility,
        "truth_plausibility": outcome.truth_plausibility,
        "timing": run_.track.timing,
        "jumps": run_.track.jumps,
        "seconds": run_.seconds,
        "frames_per_s": run_.frames_per_s(),
        "figure": run_.figure.to_file(),
        "config": config,
        "reanchors": reanchors,
        "kinetics": kinetics,
        "resimulation_s": output.resimulation_s,
    });
    Ok((pose_array(py, &run_.track.poses)?, marker_array(py, &run_.figure, &run_.track.poses)?, run_.track.times_s.clone(), rest.to_string()))
}

/// `dynatrack eval TRACK [--truth] [--keypoints] [--scene] --json`'s summary, as JSON.
#[pyfunction]
#[pyo3(signature = (track, truth=None, keypoints=None, scene=None))]
fn evaluate(py: Python<'_>, track: PathBuf, truth: Option<PathBuf>, keypoints: Option<PathBuf>, scene: Option<String>) -> PyResult<String> {
    run(py, None, || Ok(serde_json::to_string(&commands::evaluate::evaluate(&track, truth.as_deref(), keypoints.as_deref(), scene.as_deref())?)?))
}

/// The method names of `methods` (comma-separated), checked as `bench --methods` checks them,
/// with `seeds` and `particles` checked against their bounds.
#[pyfunction]
#[pyo3(signature = (methods, seeds, particles=None))]
fn bench_methods(py: Python<'_>, methods: String, seeds: usize, particles: Option<usize>) -> PyResult<Vec<String>> {
    run(py, None, || Ok(commands::bench::checked_methods(&methods, seeds, particles)?.into_iter().map(|(name, _)| name).collect()))
}

/// `dynatrack bench SEQUENCES --train TRAIN --methods METHODS --seeds SEEDS [--particles] --json`
/// in this process, run after run (on every core): `{"methods": …}` as JSON.
#[pyfunction]
#[pyo3(signature = (sequences, train, methods, seeds, particles=None))]
fn bench_all(py: Python<'_>, sequences: Vec<PathBuf>, train: Vec<PathBuf>, methods: String, seeds: usize, particles: Option<usize>) -> PyResult<String> {
    run(py, None, || {
        let methods = commands::bench::checked_methods(&methods, seeds, particles)?;
        let sequences: Vec<Sequence> = sequences.iter().map(|dir| Sequence::load(dir)).collect::<Result<_, _>>()?;
        let training = load_motions(&train, &ImportOptions::default())?;
        let results = bench(&sequences, &training, &methods, seeds, particles, |_, _| {})?;
        Ok(serde_json::json!({ "methods": results }).to_string())
    })
}

/// One run of the benchmark (`experiments::bench::bench_run`): `method` on the sequence folder
/// `sequence` with `seed`, trained on `train`, as the JSON of a `BenchRun`.
#[pyfunction]
#[pyo3(signature = (sequence, train, method, seed, particles=None, threads=None))]
fn bench_one(py: Python<'_>, sequence: PathBuf, train: Vec<PathBuf>, method: String, seed: u64, particles: Option<usize>, threads: Option<usize>) -> PyResult<String> {
    run(py, threads, || {
        let (name, parsed) = commands::bench::checked_methods(&method, 1, particles)?.into_iter().next().ok_or_else(|| anyhow::anyhow!("--methods: no method given"))?;
        let loaded = Sequence::load(&sequence)?;
        let training = load_motions(&train, &ImportOptions::default())?;
        let record = bench_run(&loaded, &training, &name, parsed, seed, particles)?;
        Ok(serde_json::to_string(&record)?)
    })
}

/// The benchmark's aggregate (`experiments::bench::aggregate`) of runs given as a JSON array of
/// `BenchRun`s in the benchmark's order: `{"methods": …}` as JSON, as `bench --json` prints it.
#[pyfunction]
fn bench_aggregate(py: Python<'_>, runs: String) -> PyResult<String> {
    run(py, None, || {
        let runs: Vec<BenchRun> = serde_json::from_str(&runs)?;
        Ok(serde_json::json!({ "methods": aggregate(&runs) }).to_string())
    })
}

/// Checks that `out` can take a benchmark's results folder (as `bench --out` does before the
/// runs: a new folder or one dynatrack wrote, not an input among `inputs`).
#[pyfunction]
fn bench_check_out(py: Python<'_>, out: PathBuf, inputs: Vec<PathBuf>) -> PyResult<()> {
    run(py, None, || dynatrack::output::Outputs::new(&inputs).folder(&out).map(|_| ()))
}

/// Writes a benchmark's results folder `out` as `bench --out` does (`results.json`, `.md`,
/// `errors.svg`, `results.html`) from `report` (`{"methods": …}` as JSON) of `methods` on
/// `sequences` over `seeds` seeds, trained on `train`.
#[pyfunction]
fn bench_write(py: Python<'_>, out: PathBuf, sequences: Vec<PathBuf>, train: Vec<PathBuf>, methods: String, seeds: usize, report: String) -> PyResult<()> {
    run(py, None, || {
        let methods = commands::bench::checked_methods(&methods, seeds, None)?;
        let mut report: serde_json::Value = serde_json::from_str(&report)?;
        let results = serde_json::from_value(report["methods"].take())?;
        let mut outputs = dynatrack::output::Outputs::new(sequences.iter().chain(&train));
        let dir = outputs.folder(&out)?;
        commands::bench::write_results(outputs, &dir, &results, &methods, &sequences, seeds)
    })
}

/// The `dynatrack._native` module. MuJoCo's fatal errors end the process as they end the
/// command line (one line on stderr, staging files removed).
#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    physics::set_fatal_error_hook(dynatrack::output::abort);
    module.add("VERSION", commands::VERSION)?;
    module.add_function(wrap_pyfunction!(dof_names, module)?)?;
    module.add_function(wrap_pyfunction!(import_motion, module)?)?;
    module.add_function(wrap_pyfunction!(load_motion, module)?)?;
    module.add_function(wrap_pyfunction!(track_sequence, module)?)?;
    module.add_function(wrap_pyfunction!(evaluate, module)?)?;
    module.add_function(wrap_pyfunction!(bench_methods, module)?)?;
    module.add_function(wrap_pyfunction!(bench_all, module)?)?;
    module.add_function(wrap_pyfunction!(bench_one, module)?)?;
    module.add_function(wrap_pyfunction!(bench_aggregate, module)?)?;
    module.add_function(wrap_pyfunction!(bench_check_out, module)?)?;
    module.add_function(wrap_pyfunction!(bench_write, module)?)?;
    Ok(())
}

