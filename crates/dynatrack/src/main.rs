//! `dynatrack`: the command line. Every command is a thin call into the library crates; errors
//! come out as one line naming the file, frame or field, with a non-zero exit.

use dynatrack::{commands, message, output};

use clap::{Parser, Subcommand};

/// Physically plausible 3D human motion from calibrated video.
#[derive(Parser)]
#[command(name = "dynatrack", version = commands::VERSION, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build the 31-DOF figure for a person, print its summary and write it as JSON.
    Figure(commands::figure::FigureArgs),
    /// Fit the figure to motion capture (BVH, ASF/AMC, joint-track CSV or C3D) and write the motion.
    Import(commands::import::ImportArgs),
    /// Write a motion as BVH, joint-track CSV, OpenSim .trc/.mot or C3D.
    Export(commands::export::ExportArgs),
    /// Convert calibration files (Bouguet .cal, OpenCV YAML, Qualisys .qca.txt, Pose2Sim .toml) into the project's camera JSON or a Calib.toml.
    Cameras(commands::cameras::CamerasArgs),
    /// Build a sequence folder from calibrated videos or folders of frames: person masks and 2D keypoints by BlazePose, time offsets, cameras, floor.
    Sequence(commands::sequence::SequenceArgs),
    /// Foreground masks of raw frames by background subtraction.
    Silhouettes(commands::silhouettes::SilhouettesArgs),
    /// Render a synthetic benchmark sequence (silhouettes in calibrated views) from a motion.
    Synth(commands::synth::SynthArgs),
    /// Every method on every sequence over seeds: errors, plausibility and speed.
    Bench(commands::bench::BenchArgs),
    /// Run the whole pipeline on data it makes itself (what `make demo` runs).
    Demo(commands::demo::DemoArgs),
    /// The prediction experiment: five priors predicting ahead from ground-truth poses.
    Predict(commands::predict::PredictArgs),
    /// A track's errors against ground truth (motion, joint-track CSV or C3D) and its plausibility.
    Eval(commands::evaluate::EvalArgs),
    /// Track a sequence with a motion prior and a particle filter.
    Track(commands::track::TrackArgs),
    /// Simulate the active policy from a motion's first frame and compare with the motion.
    Replay(commands::replay::ReplayArgs),
    /// Simulate the figure in a scene from a starting pose and write the motion.
    Simulate(commands::simulate::SimulateArgs),
}

fn main() {
    let cli = Cli::parse();
    physics::set_fatal_error_hook(output::abort);
    if let Err(error) = output::install_signal_handlers() {
        eprintln!("error: {}", message::one_line(&error));
        std::process::exit(1);
    }
    let result = match cli.command {
        Command::Figure(args) => commands::figure::run(args),
        Command::Simulate(args) => commands::simulate::run(args),
        Command::Import(args) => commands::import::run(args),
        Command::Cameras(args) => commands::cameras::run(args),
        Command::Sequence(args) => commands::sequence::run(args),
        Command::Silhouettes(args) => commands::silhouettes::run(args),
        Command::Synth(args) => commands::synth::run(args),
        Command::Replay(args) => commands::replay::run(args),
        Command::Track(args) => commands::track::run(args),
        Command::Demo(args) => commands::demo::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Eval(args) => commands::evaluate::run(args),
        Command::Predict(args) => commands::predict::run(args),
        Command::Export(args) => commands::export::run(args),
    };
    if let Err(error) = result {
        eprintln!("error: {}", message::one_line(&error));
        std::process::exit(1);
    }
}
