//! Rolling a simulation out over many frames, as `dynatrack simulate` and the prediction
//! experiments do, with a summary of what happened.

use crate::{Controller, PhysicsError, Simulator, State};

/// The frames of a rollout and what happened along it.
#[derive(Clone, Debug, PartialEq)]
pub struct Rollout {
    /// The state at the start of every frame and after the last one.
    pub states: Vec<State>,
    /// Number of frames during which an impact event fired.
    pub impacts: usize,
    /// Deepest penetration into the scene, m.
    pub max_penetration_m: f64,
}

impl Rollout {
    /// Lowest root (pelvis) height over the rollout, m.
    pub fn min_root_height_m(&self) -> f64 {
        self.states.iter().map(|s| s.q[2]).fold(f64::INFINITY, f64::min)
    }

    /// Root height at the end, m.
    pub fn final_root_height_m(&self) -> f64 {
        self.states.last().map_or(f64::NAN, |s| s.q[2])
    }
}

/// Simulates `frames` frames of `frame_s` seconds from `start`, calling `controller` before every
/// physics time step, and `progress(frame)` after every frame.
pub fn rollout(
    simulator: &mut Simulator<'_>,
    start: &State,
    frames: usize,
    frame_s: f64,
    controller: &mut dyn Controller,
    mut progress: impl FnMut(usize),
) -> Result<Rollout, PhysicsError> {
    simulator.set_state(start);
    let mut states = Vec::with_capacity(frames + 1);
    states.push(*start);
    let (mut impacts, mut max_penetration_m) = (0, 0.0f64);
    for frame in 0..frames {
        let report = simulator.step(frame_s, controller)?;
        impacts += usize::from(report.impact);
        max_penetration_m = max_penetration_m.max(report.max_penetration_m);
        states.push(simulator.state());
        progress(frame + 1);
    }
    Ok(Rollout { states, impacts, max_penetration_m })
}
