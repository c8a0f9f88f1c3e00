//! Control policies and their switching (§3.2.1): active (q_d from the exemplar regression) or
//! passive (no q_d, no motor force); the next policy is drawn from `p(A | v, e)`, which ignores
//! the current policy: `p(A | e = 0) = 0.9` and `p(A | e = 1) = 0` (never active right after an
//! impact, e being the impact event of the physics step).

use rand::Rng;

/// A control policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Policy {
    /// Actuated: the exemplar prior followed by the hybrid controller (the paper's A).
    Active,
    /// Unactuated: no motor forces at all (the paper's P).
    Passive,
}

/// The switching probabilities.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwitchingConfig {
    /// p(A | e = 0).
    pub p_active: f64,
    /// p(A | e = 1).
    pub p_active_after_impact: f64,
}

impl Default for SwitchingConfig {
    fn default() -> Self {
        SwitchingConfig { p_active: 0.9, p_active_after_impact: 0.0 }
    }
}

/// Draws the next policy given whether the last step had an impact.
pub fn next_policy(config: &SwitchingConfig, impact: bool, rng: &mut impl Rng) -> Policy {
    let p = if impact { config.p_active_after_impact } else { config.p_active };
    if rng.gen_bool(p.clamp(0.0, 1.0)) {
        Policy::Active
    } else {
        Policy::Passive
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn passive_after_impacts_and_mostly_active_otherwise() {
        let config = SwitchingConfig::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        assert!((0..1000).all(|_| next_policy(&config, true, &mut rng) == Policy::Passive));
        let active = (0..20000).filter(|_| next_policy(&config, false, &mut rng) == Policy::Active).count();
        let share = active as f64 / 20000.0;
        assert!((share - 0.9).abs() < 0.01, "{share}");
    }
}
