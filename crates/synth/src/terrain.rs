//! A level walk carried onto a scene's surface (stairs, a ledge), for the stairs experiment of
//! the paper's §4.7: a test motion on terrain that the level-ground training motions never show.
//!
//! Each foot's standing phases are found in the level walk (a sole point that stays put, within
//! [`STANCE_SPEED_M_S`]); each standing phase is raised to the surface under that foot, and each
//! swing goes from one raised height to the next along a smooth step, lifted in the middle by the
//! height it climbs so that the toe clears the edge. The pelvis (and the whole upper body) is
//! raised by the lower of the two feet's heights, so that no leg has to reach further than in
//! the level walk. The figure is then fitted to the moved markers (inverse kinematics, the knees
//! free), frame by frame from the raised level pose, and lifted where a sole point of the fit
//! went into the surface.

use crate::SynthError;
use body::markers::{marker_index, HEELS, LEFT_TOE, RIGHT_TOE, SOLES};
use body::Figure;
use mocap::fit::IkProblem;
use mocap::Motion;
use nalgebra::Vector3;
use physics::Scene;

/// A sole point moving slower than this (horizontally) is standing, m/s.
pub const STANCE_SPEED_M_S: f64 = 0.2;

/// Gauss-Newton iterations of the fit per frame.
const FIT_ITERATIONS: usize = 30;

/// Pull of the fit towards the previous frame's pose (per DOF, squared), m² per rad².
const FIT_SMOOTHNESS: f64 = 1e-4;

/// `walk` (on level ground at z = 0) moved onto the surface of `scene`.
pub fn onto_scene(walk: &Motion, scene: &Scene) -> Result<Motion, SynthError> {
    let figure = walk.figure();
    let frames = walk.frames();
    if frames.len() < 3 {
        return Err(SynthError::ShortWalk { frames: frames.len() });
    }
    let dt = 1.0 / walk.fps();
    let markers: Vec<Vec<Vector3<f64>>> = frames.iter().map(|q| figure.marker_positions(q)).collect();
    let feet: [Vec<f64>; 2] = std::array::from_fn(|foot| foot_heights(&markers, SOLES[foot], scene, dt));
    let (mut q, mut moved) = (frames[0], Vec::with_capacity(frames.len()));
    let (problem, followed) = ik_problem(figure)?;
    for (f, level) in frames.iter().enumerate() {
        let body_raise = feet[0][f].min(feet[1][f]);
        let observed: Vec<Option<Vector3<f64>>> = followed
            .iter()
            .map(|&(marker, foot)| Some(markers[f][marker] + Vector3::new(0.0, 0.0, foot.map_or(body_raise, |foot| feet[foot][f]))))
            .collect();
        let previous = q;
        if f == 0 {
            q = *level;
            q[2] += body_raise;
        }
        problem.solve(&observed, &mut q, &previous, FIT_ITERATIONS, FIT_SMOOTHNESS);
        // Without ankles a fitted foot can pitch differently from the level walk's: lift the
        // figure out of the surface where a sole point went into it.
        let markers = figure.marker_positions(&q);
        let deepest = SOLES.as_flattened().iter().map(|&m| markers[m].z - scene.support_height_m(markers[m].x, markers[m].y)).fold(0.0, f64::min);
        q[2] -= deepest;
        moved.push(q);
    }
    Motion::new(figure.clone(), walk.fps(), moved).map_err(SynthError::from)
}

/// A marker the fit follows: its index, and the foot it moves with (None: the upper body).
type Followed = (usize, Option<usize>);

/// The fit of the figure to its markers, the knees left out (free to bend), and the marker each
/// point of the problem follows.
fn ik_problem(figure: &Figure) -> Result<(IkProblem<'_>, Vec<Followed>), SynthError> {
    let index = |name: &str| marker_index(name).ok_or_else(|| SynthError::NoMarker { name: name.into() });
    let foot_markers = [[index("lank")?, LEFT_TOE, HEELS[0]], [index("rank")?, RIGHT_TOE, HEELS[1]]];
    let knees = [index("lkne")?, index("rkne")?];
    let (points, followed) = figure
        .markers()
        .iter()
        .enumerate()
        .filter(|(m, _)| !knees.contains(m))
        .map(|(m, marker)| ((marker.segment, marker.offset), (m, foot_markers.iter().position(|foot| foot.contains(&m)))))
        .unzip();
    Ok((IkProblem::new(figure, points), followed))
}

/// How far one foot is raised at each frame (m): its standing phases to the surface under them,
/// its swings between them along a smooth step lifted by the height climbed.
fn foot_heights(markers: &[Vec<Vector3<f64>>], soles: [usize; 2], scene: &Scene, dt: f64) -> Vec<f64> {
    let n = markers.len();
    let speed = |f: usize, m: usize| {
        let (a, b) = (markers[f.saturating_sub(1)][m], markers[(f + 1).min(n - 1)][m]);
        (b - a).xy().norm() / (dt * ((f + 1).min(n - 1) - f.saturating_sub(1)) as f64)
    };
    let standing: Vec<bool> = (0..n).map(|f| soles.iter().any(|&m| speed(f, m) < STANCE_SPEED_M_S)).collect();
    // Standing phases: (first frame, last frame, height of the surface under the sole).
    let mut phases: Vec<(usize, usize, f64)> = Vec::new();
    let mut f = 0;
    while f < n {
        if !standing[f] {
            f += 1;
            continue;
        }
        let start = f;
        while f + 1 < n && standing[f + 1] {
            f += 1;
        }
        let middle = (start + f) / 2;
        let surface = soles.iter().map(|&m| scene.support_height_m(markers[middle][m].x, markers[middle][m].y)).fold(f64::NEG_INFINITY, f64::max);
        phases.push((start, f, surface - scene.ground.height_m));
        f += 1;
    }
    let Some(&(_, _, first)) = phases.first() else {
        // A foot that never stands (a run's flight throughout): the surface under its start.
        let surface = soles.iter().map(|&m| scene.support_height_m(markers[0][m].x, markers[0][m].y)).fold(f64::NEG_INFINITY, f64::max);
        return vec![surface - scene.ground.height_m; n];
    };
    let mut heights = vec![first; n];
    for (k, &(start, end, height)) in phases.iter().enumerate() {
        heights[start..=end].fill(height);
        let next = phases.get(k + 1);
        let swing_end = next.map_or(n, |&(s, _, _)| s);
        let next_height = next.map_or(height, |&(_, _, h)| h);
        for (f, slot) in heights.iter_mut().enumerate().take(swing_end).skip(end + 1) {
            let s = (f - end) as f64 / (swing_end - end) as f64;
            let smooth = s * s * (3.0 - 2.0 * s);
            *slot = height + (next_height - height) * smooth + (next_height - height).abs() * (std::f64::consts::PI * s).sin();
        }
    }
    heights
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::normative_walk;

    #[test]
    fn a_level_walk_climbs_stairs_standing_on_the_treads() {
        let figure = Figure::default();
        let walk = normative_walk(&figure, 3.0, 1.1, 0.0, 30.0).unwrap();
        let stairs = Scene::stairs(3, 0.12, 0.6, 0.8);
        let climb = onto_scene(&walk, &stairs).unwrap();
        assert_eq!(climb.len(), walk.len());
        let soles = SOLES.as_flattened();
        let mut lowest_gaps = Vec::new();
        for q in climb.frames() {
            let markers = figure.marker_positions(q);
            let gaps: Vec<f64> = soles.iter().map(|&m| markers[m].z - stairs.support_height_m(markers[m].x, markers[m].y)).collect();
            let deepest = gaps.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(deepest > -1e-9, "a sole point {:.1} mm inside the stairs", -1e3 * deepest);
            lowest_gaps.push(deepest);
        }
        // Something stands on a surface most of the time (the level walk always has a foot down).
        let supported = lowest_gaps.iter().filter(|&&g| g < 0.02).count() as f64 / lowest_gaps.len() as f64;
        assert!(supported > 0.8, "a foot is on a surface in only {:.0} % of the frames", 100.0 * supported);
        // The walk ends on the landing, 0.36 m up.
        let rise = climb.frames()[climb.len() - 1][2] - walk.frames()[walk.len() - 1][2];
        assert!((rise - 0.36).abs() < 0.03, "the pelvis rose by {rise:.3} m");
    }
}
