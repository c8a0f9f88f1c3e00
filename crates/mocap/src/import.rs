//! Importing motion capture into a fitted [`Motion`]: read the source (BVH, ASF/AMC, joint-track
//! CSV, C3D markers or a DeepMimic motion, by extension), measure the figure on it, solve every frame's pose, and
//! report how well the figure fits.

use crate::asf::read_asf_amc;
use crate::bvh::read_bvh;
use crate::c3d::read_c3d;
use crate::deepmimic::read_deepmimic;
use crate::fit::{dimensions_from_rest, fit_poses, floor_height_m, floor_plane, initial_pose, FitError, IkProblem, IkSettings, Imported, Mapping, Side, Target};
use crate::source::{LengthUnit, SourceMotion, UpAxis};
use crate::tracks::{fit_tracks, read_tracks};
use crate::{MocapError, Motion};
use body::euler::{root_euler_from_quaternion, root_quaternion};
use body::Figure;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// Frame rate of CMU's AMC files, which do not state theirs.
pub const CMU_AMC_FPS: f64 = 120.0;

/// How to read a source file.
#[derive(Clone, Debug, Default)]
pub struct ImportOptions {
    /// The skeleton: the ASF of an AMC motion (default: `<subject>.asf` beside
    /// `<subject>_<take>.amc`), the character file of a DeepMimic motion (default:
    /// `../characters/humanoid3d.txt` from the motion's folder).
    pub skeleton: Option<PathBuf>,
    /// Resample the fitted motion to this rate, frames per second.
    pub fps: Option<f64>,
    /// The file's up axis (default: y for BVH, ASF/AMC and DeepMimic, z for CSV).
    pub up: Option<UpAxis>,
    /// The file's length unit (default: detected from the skeleton's height, or the ASF's own).
    pub unit: Option<LengthUnit>,
    /// A mapping file from fitting targets to source joint names.
    pub mapping: Option<PathBuf>,
}

/// The ASF beside an AMC file: `02.asf` for `02_01.amc`.
fn default_asf(amc: &Path) -> Result<PathBuf, MocapError> {
    let stem = amc.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let subject = stem.split('_').next().unwrap_or(&stem);
    let candidate = amc.with_file_name(format!("{subject}.asf"));
    if candidate.exists() {
        Ok(candidate)
    } else {
        Err(MocapError::NoCompanion { motion: amc.to_path_buf(), what: "skeleton", expected: candidate })
    }
}

/// The character of a DeepMimic motion: `characters/humanoid3d.txt` beside its `motions` folder.
fn default_character(motion: &Path) -> Result<PathBuf, MocapError> {
    let candidate = motion.parent().and_then(Path::parent).unwrap_or(Path::new(".")).join("characters").join("humanoid3d.txt");
    if candidate.exists() {
        Ok(candidate)
    } else {
        Err(MocapError::NoCompanion { motion: motion.to_path_buf(), what: "character", expected: candidate })
    }
}

/// Reads and fits a motion-capture file; `progress(done, total)` reports fitted frames. Every
/// error names the file.
pub fn import(path: &Path, options: &ImportOptions, progress: impl FnMut(usize, usize)) -> Result<Imported, MocapError> {
    import_file(path, options, progress).map_err(|e| match e {
        MocapError::Invalid(message) if !message.starts_with(&path.display().to_string()) => MocapError::format(path, message),
        MocapError::Bounds(bound) => MocapError::format(path, bound.to_string()),
        e @ (MocapError::NoSourceJoint { .. } | MocapError::Figure(_)) => MocapError::InFile { path: path.display().to_string(), source: Box::new(e) },
        other => other,
    })
}

fn import_file(path: &Path, options: &ImportOptions, mut progress: impl FnMut(usize, usize)) -> Result<Imported, MocapError> {
    let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let imported = match extension.as_str() {
        "bvh" => {
            let source = read_bvh(path, options.unit, options.up.unwrap_or(UpAxis::Y))?;
            on_the_floor(fit_source(source, options, &mut progress)?)?
        }
        "amc" => {
            let asf = match &options.skeleton {
                Some(asf) => asf.clone(),
                None => default_asf(path)?,
            };
            let source = read_asf_amc(&asf, path, CMU_AMC_FPS, options.unit, options.up.unwrap_or(UpAxis::Y))?;
            on_the_floor(fit_source(source, options, &mut progress)?)?
        }
        "txt" => {
            let character = match &options.skeleton {
                Some(character) => character.clone(),
                None => default_character(path)?,
            };
            let source = read_deepmimic(&character, path, options.up.unwrap_or(UpAxis::Y))?;
            on_the_floor(fit_source(source, options, &mut progress)?)?
        }
        "csv" => {
            let tracks = read_tracks(path, options.up.unwrap_or(UpAxis::Z), options.unit)?;
            fit_tracks(&tracks, &mut progress)?
        }
        "c3d" => {
            let tracks = read_c3d(path, options.up.unwrap_or(UpAxis::Z), options.unit)?;
            fit_tracks(&tracks, &mut progress)?
        }
        _ => {
            return Err(MocapError::Invalid(format!("{}: unknown format `.{extension}` (expected .bvh, .amc, .csv, .c3d or a DeepMimic .txt)", path.display())))
        }
    };
    match options.fps {
        Some(fps) => Ok(Imported { motion: imported.motion.resampled(fps)?, ..imported }),
        None => Ok(imported),
    }
}

/// A floor nearer z = 0 than this, and rising by less than this under the motion, is left as it is, m.
const FLOOR_TOLERANCE_M: f64 = 0.01;

/// A fitted BVH, ASF/AMC or DeepMimic motion put on the floor at z = 0: its floor
/// ([`floor_plane`]) tilted level by a rotation of the whole motion about a horizontal axis under
/// its middle, then moved up or down. Such floors are rarely at exactly zero, nor level against
/// the capture's vertical axis (CMU subject 2's rise 15-20 mm per metre), and a few centimetres of
/// penetration or floating would start any simulation with a jolt, leave a simulated body below a
/// capture that rises, and give exemplars root heights that drift along the walk. A floor within
/// 1 cm of zero whose tilt raises it by less than 1 cm under the motion is left alone (so a
/// motion exported by dynatrack reads back unchanged), and joint tracks are taken as they are
/// (their coordinates are the world's; see [`crate::tracks`] for their feet).
fn on_the_floor(imported: Imported) -> Result<Imported, MocapError> {
    let motion = &imported.motion;
    let figure = motion.figure();
    let plane = floor_plane(figure, motion.frames());
    let roots: Vec<Vector3<f64>> = motion.frames().iter().map(|q| Vector3::new(q[0], q[1], q[2])).collect();
    let middle = roots.iter().fold(Vector3::zeros(), |sum, r| sum + r) / roots.len() as f64;
    let pivot = Vector3::new(middle.x, middle.y, plane.height_at(middle.x, middle.y));
    let tilt_rise_m = roots.iter().map(|r| (plane.height_at(r.x, r.y) - pivot.z).abs()).fold(0.0, f64::max);
    if tilt_rise_m < FLOOR_TOLERANCE_M && floor_height_m(figure, motion.frames()).abs() < FLOOR_TOLERANCE_M {
        return Ok(imported);
    }
    // Levelled by the rotation taking the floor's normal to the vertical about the point of the
    // floor under the root's mean position, then moved so that its floor (the 10th percentile of
    // the lowest sole points, as for a level one) is at z = 0.
    let normal = Vector3::new(-plane.slope[0], -plane.slope[1], 1.0);
    let level = nalgebra::UnitQuaternion::rotation_between(&normal, &Vector3::z()).unwrap_or_else(nalgebra::UnitQuaternion::identity);
    let levelled: Vec<_> = motion
        .frames()
        .iter()
        .map(|q| {
            let mut q = *q;
            let root = level * (Vector3::new(q[0], q[1], q[2]) - pivot) + pivot;
            let euler = [q[3], q[4], q[5]];
            q[..3].copy_from_slice(root.as_slice());
            q[3..6].copy_from_slice(&root_euler_from_quaternion(&(level * root_quaternion(euler)), euler));
            q
        })
        .collect();
    let floor = floor_height_m(figure, &levelled);
    let frames = levelled.into_iter().map(|mut q| {
        q[2] -= floor;
        q
    });
    let moved = Motion::new(figure.clone(), motion.fps(), frames.collect())?;
    let mut warnings = imported.warnings;
    let tilt = plane.tilt_rad();
    warnings.push(if tilt > 0.0 {
        format!("levelled a floor tilted by {:.2}° and moved it {:+.1} mm vertically to put it at z = 0", tilt.to_degrees(), -floor * 1000.0)
    } else {
        format!("moved {:+.1} mm vertically to put the floor at z = 0", -floor * 1000.0)
    });
    Ok(Imported { motion: moved, warnings, ..imported })
}

fn fit_source(mut source: SourceMotion, options: &ImportOptions, progress: &mut dyn FnMut(usize, usize)) -> Result<Imported, MocapError> {
    if !Target::HeadTop.found_in(&source) && source.add_head_top_from_eyes() {
        source.warnings.push("the head has no end site: its top placed from the head joint and the eyes (twice their height above the joint)".into());
    }
    let mapping = Mapping::resolve(&source, options.mapping.as_deref())?;
    let (dimensions, placeholder_head) = dimensions_from_rest(&source, &mapping)?;
    let figure = Figure::new(dimensions)?;
    let mut points: Vec<_> = mapping.pairs.iter().map(|(t, _)| t.figure_point(&figure)).collect();
    if let Some(measured) = placeholder_head {
        // The source's head top stands for a point that far up the figure's head.
        for ((target, _), point) in mapping.pairs.iter().zip(&mut points) {
            if *target == Target::HeadTop {
                point.1 = Vector3::new(0.0, 0.0, measured);
            }
        }
        source.warnings.push(format!(
            "the head ends {:.1} cm above the base of the neck, shorter than an adult's: the figure's head is {:.1} cm, the default adult's for this body",
            measured * 100.0,
            figure.dimensions().head_length_m * 100.0
        ));
    }
    let observations: Vec<Vec<Option<Vector3<f64>>>> =
        source.frames.iter().map(|frame| mapping.pairs.iter().map(|(_, i)| Some(frame[*i])).collect()).collect();
    let problem = IkProblem::new(&figure, points);
    let first = &source.frames[0];
    let point = |t: Target| mapping.pairs.iter().find(|(x, _)| *x == t).map(|(_, i)| first[*i]).unwrap_or_default();
    let (left, right) = (point(Target::Hip(Side::Left)), point(Target::Hip(Side::Right)));
    let start = initial_pose(&figure, 0.5 * (left + right), left, right);
    let total = observations.len();
    let poses = fit_poses(&problem, &observations, start, IkSettings::default(), |f| progress(f, total));
    let mut distances: Vec<f64> = poses.iter().zip(&observations).flat_map(|(q, o)| problem.residuals(q, o)).collect();
    let fit_error = FitError::from_distances_m(&mut distances);
    Ok(Imported {
        motion: Motion::new(figure, source.fps, poses)?,
        fit_error,
        source_height_m: source.rest_height_m(),
        metres_per_unit: source.metres_per_unit,
        warnings: source.warnings,
    })
}

/// Motions from files and folders: `*.motion.json` read as they are, `.bvh`, `.amc` and DeepMimic
/// `.txt` imported (skeletons found as in [`import`], or `options.skeleton`); a folder contributes every such file
/// in it, in name order.
pub fn load_motions(paths: &[PathBuf], options: &ImportOptions) -> Result<Vec<Motion>, MocapError> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut inside: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(|e| MocapError::io(path, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    let name = p.to_string_lossy().to_ascii_lowercase();
                    name.ends_with(".motion.json") || name.ends_with(".bvh") || name.ends_with(".amc")
                })
                .collect();
            inside.sort();
            files.extend(inside);
        } else if path.exists() {
            files.push(path.clone());
        } else {
            return Err(MocapError::Io(body::FileError::new(path, "no such file or folder")));
        }
    }
    if files.is_empty() {
        return Err(MocapError::Invalid("no training motions (give .motion.json, .bvh or .amc files, or folders of them)".into()));
    }
    files
        .iter()
        .map(|file| {
            if file.to_string_lossy().to_ascii_lowercase().ends_with(".json") {
                Motion::load(file)
            } else {
                import(file, &ImportOptions { fps: None, ..options.clone() }, |_, _| {}).map(|i| i.motion)
            }
        })
        .collect()
}
