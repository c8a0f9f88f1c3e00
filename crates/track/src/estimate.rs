//! The estimate of a frame: the expected pose of the weighted particles, the root's translation
//! averaged (m) and every angle averaged on the circle (rad), unwrapped near the first
//! particle's.

use crate::resampling::ParticleSet;
use body::Q;

impl ParticleSet {
    /// The expected pose: weighted means, angles averaged on the circle.
    pub fn expected_pose(&self) -> Q {
        let (particles, weights) = (self.particles(), self.weights());
        std::array::from_fn(|d| {
            if d < 3 {
                particles.iter().zip(weights).map(|(p, w)| w * p.motion.state.q[d]).sum()
            } else {
                let (s, c) = particles.iter().zip(weights).fold((0.0, 0.0), |(s, c), (p, w)| (s + w * p.motion.state.q[d].sin(), c + w * p.motion.state.q[d].cos()));
                let mean = s.atan2(c);
                body::euler::unwrap_near(mean, particles[0].motion.state.q[d])
            }
        })
    }
}
