//! Rolling the active policy out: every frame, q_d proposed by the exemplars at the frame's start
//! state ([`ExemplarDatabase::propose`]), then the controller following it through the physics
//! for the frame.

use crate::{ControlError, ExemplarDatabase, PoseController, QueryScratch};
use physics::{Rollout, Simulator, State};

/// Simulates `frames` frames of the active policy from `start` (frames as long as the
/// database's), drawing the proposals' mixture from a random stream seeded by `seed`, calling
/// `progress(frame)` after each.
pub fn active_rollout(
    simulator: &mut Simulator<'_>,
    database: &ExemplarDatabase,
    controller: &mut PoseController<'_>,
    start: &State,
    frames: usize,
    seed: u64,
    mut progress: impl FnMut(usize),
) -> Result<Rollout, ControlError> {
    let mut scratch = QueryScratch::default();
    let mut cursor = None;
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
    simulator.set_state(start);
    let mut states = vec![*start];
    let (mut impacts, mut max_penetration_m) = (0, 0.0f64);
    let mut state = *start;
    for frame in 0..frames {
        let ground = controller.ground_m(&state.q);
        controller.set_target(&database.propose(&state.q, &state.qdot, ground, &mut cursor, &mut rng, &mut scratch));
        let report = simulator.step(database.frame_s(), controller)?;
        impacts += usize::from(report.impact);
        max_penetration_m = max_penetration_m.max(report.max_penetration_m);
        state = simulator.state();
        states.push(state);
        progress(frame + 1);
    }
    Ok(Rollout { states, impacts, max_penetration_m })
}
