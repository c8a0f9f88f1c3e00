//! `dynatrack figure`: the figure of a person, its summary, and its JSON file.

use crate::output::{write, Outputs};
use anyhow::Result;
use body::{Dimensions, Figure, Segment, DOF_COUNT, DOF_NAMES, SEGMENT_COUNT};
use std::path::PathBuf;

/// Options of `dynatrack figure`.
#[derive(clap::Args)]
pub struct FigureArgs {
    /// Standing height, metres [default: 1.75].
    #[arg(long)]
    height: Option<f64>,
    /// Body mass, kilograms [default: 75].
    #[arg(long)]
    mass: Option<f64>,
    /// Write the figure as JSON to this file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the MuJoCo model (MJCF) of the figure on this scene, for MuJoCo's own viewer.
    #[arg(long)]
    mjcf: Option<PathBuf>,
    /// Scene of the MJCF model: `flat`, `stairs[:COUNT:RISE:RUN]`, `ledge[:HEIGHT]` or a JSON file.
    #[arg(long, default_value = "flat")]
    scene: String,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// The summary printed by `dynatrack figure`.
#[derive(serde::Serialize)]
struct FigureSummary {
    segments: usize,
    dofs: usize,
    dof_names: Vec<&'static str>,
    height_m: f64,
    mass_kg: f64,
    markers: Vec<&'static str>,
    segment_masses_kg: serde_json::Map<String, serde_json::Value>,
}

/// Runs the command.
pub fn run(args: FigureArgs) -> Result<()> {
    let dimensions = Dimensions::for_person(
        args.height.unwrap_or(body::DEFAULT_HEIGHT_M),
        args.mass.unwrap_or(body::DEFAULT_MASS_KG),
    )?;
    let figure = Figure::new(dimensions)?;
    let mut outputs = Outputs::new([&args.scene]);
    let out = args.out.as_deref().map(|path| outputs.file(path)).transpose()?;
    let mjcf = args.mjcf.as_deref().map(|path| outputs.file(path)).transpose()?;
    if let Some(staging) = &out {
        write(staging, figure.to_json().as_bytes())?;
    }
    if let Some(staging) = &mjcf {
        let scene = physics::Scene::resolve(&args.scene)?;
        let model = physics::PhysicsModel::new(&figure, &scene, &physics::PhysicsConfig::default())?;
        write(staging, model.mjcf().as_bytes())?;
    }
    outputs.publish()?;
    let summary = FigureSummary {
        segments: SEGMENT_COUNT,
        dofs: DOF_COUNT,
        dof_names: DOF_NAMES.to_vec(),
        height_m: figure.height_m(),
        mass_kg: figure.mass_kg(),
        markers: figure.markers().iter().map(|m| m.name).collect(),
        segment_masses_kg: Segment::ALL
            .iter()
            .map(|&s| (s.name().to_string(), serde_json::json!(figure.mass_properties(s).mass_kg)))
            .collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(());
    }
    println!("figure: {} segments, {} DOFs, {:.3} m, {:.1} kg", summary.segments, summary.dofs, summary.height_m, summary.mass_kg);
    for segment in Segment::ALL {
        let joint = segment.joint();
        let first = joint.first_dof;
        let names = &DOF_NAMES[first..first + joint.dof_count()];
        println!("  {:<12} {:>5.2} kg  {:<7} {}", segment.name(), figure.mass_properties(segment).mass_kg, joint.name, names.join(" "));
    }
    println!("markers: {}", summary.markers.join(" "));
    for path in args.out.iter().chain(&args.mjcf) {
        println!("wrote {}", path.display());
    }
    Ok(())
}
