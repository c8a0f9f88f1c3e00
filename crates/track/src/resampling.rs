//! The weighted particles of the filter over [q, q̇, policy] (Algorithm 1 of the paper): their
//! normalisation from log-likelihoods (tempered by the annealing exponent β) and low-variance
//! (systematic) resampling.

use crate::motion::MotionState;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// One particle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Particle {
    /// Its dynamic pose and policy.
    pub motion: MotionState,
    /// False for a pose that penetrates itself or the scene: it gets no weight.
    pub valid: bool,
}

/// Particles with normalised weights (summing to 1).
pub(crate) struct ParticleSet {
    particles: Vec<Particle>,
    weights: Vec<f64>,
}

impl ParticleSet {
    /// `count` copies of `particle`, equally weighted.
    pub fn new(particle: Particle, count: usize) -> Self {
        ParticleSet { particles: vec![particle; count], weights: uniform(count) }
    }

    /// The particles.
    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }

    /// The weights.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Replaces the particles by `moved` weighted by `exp(β · log w)` from `log_weights`; when
    /// every weight is zero (every particle invalid) they are kept, equally weighted.
    pub fn reweigh(&mut self, moved: Vec<Particle>, log_weights: &[f64], beta: f64) {
        let max = log_weights.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        self.weights = if max.is_finite() {
            let raw: Vec<f64> = log_weights.iter().map(|w| (beta * (w - max)).exp()).collect();
            let total: f64 = raw.iter().sum();
            raw.iter().map(|w| w / total).collect()
        } else {
            uniform(moved.len())
        };
        self.particles = moved;
    }

    /// Low-variance (systematic) resampling by the weights; the result is equally weighted.
    pub fn resample(&mut self, rng: &mut ChaCha8Rng) {
        let n = self.particles.len();
        let step = 1.0 / n as f64;
        let mut position = rng.gen_range(0.0..step);
        let mut cumulative = self.weights[0];
        let mut i = 0;
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            while position > cumulative && i + 1 < n {
                i += 1;
                cumulative += self.weights[i];
            }
            out.push(self.particles[i]);
            position += step;
        }
        self.particles = out;
        self.weights = uniform(n);
    }
}

/// `n` equal weights.
fn uniform(n: usize) -> Vec<f64> {
    vec![1.0 / n as f64; n]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Prior, Stream};
    use physics::State;

    #[test]
    fn systematic_resampling_follows_the_weights() {
        let particles: Vec<Particle> = (0..4)
            .map(|i| {
                let mut q = [0.0; body::DOF_COUNT];
                q[0] = i as f64;
                Particle { motion: MotionState::start(Prior::Smooth, State::at_rest(q)), valid: true }
            })
            .collect();
        let mut set = ParticleSet::new(particles[0], 4);
        set.reweigh(particles, &[f64::NEG_INFINITY, 0.0, 0.0, f64::NEG_INFINITY], 1.0);
        set.resample(&mut Stream::Particle { layer: 1, index: 1 }.rng(1, 1));
        let count = |x: f64| set.particles().iter().filter(|p| p.motion.state.q[0] == x).count();
        assert_eq!((count(1.0), count(2.0)), (2, 2));
    }

    #[test]
    fn invalid_particles_everywhere_keep_equal_weights() {
        let particle = Particle { motion: MotionState::start(Prior::Smooth, State::at_rest([0.0; body::DOF_COUNT])), valid: false };
        let mut set = ParticleSet::new(particle, 3);
        set.reweigh(vec![particle; 3], &[f64::NEG_INFINITY; 3], 1.0);
        assert_eq!(set.weights(), &[1.0 / 3.0; 3]);
    }
}
