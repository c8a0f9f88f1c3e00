//! The settings of a tracking run with the paper's defaults (§4: 250 particles with several
//! views, 1000 with one; ρ = 0.5; p(A) = 0.9; the regression's w, k and kernel width; c_α, c_β),
//! loadable from TOML and checked against their ranges. Lengths in m, angles in rad, times in s.

use crate::Prior;
use control::{ControllerConfig, RegressionConfig, SwitchingConfig};
use physics::PhysicsConfig;
use vision::LikelihoodConfig;

/// The filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Filter {
    /// A particle filter.
    Pf,
    /// An annealed particle filter with this many layers.
    Apf {
        /// Layers.
        layers: usize,
    },
}

/// Every setting of a tracking run, with the paper's defaults; loadable from TOML (every field
/// optional, sections `likelihood`, `switching`, `controller`, `regression`, `physics`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackConfig {
    /// Motion model.
    pub prior: Prior,
    /// Filter.
    pub filter: Filter,
    /// Particles (per layer for the annealed filter): 250 with several views, 1000 with one.
    pub particles: usize,
    /// Random seed.
    pub seed: u64,
    /// Multiplier of the trained noise.
    pub noise_scale: f64,
    /// Share ρ of the noise variance added to the desired pose (physics prior).
    pub rho: f64,
    /// Survival rate the annealing exponents aim at (Deutscher and Reid: 0.5).
    pub survival_rate: f64,
    /// The likelihood.
    pub likelihood: LikelihoodConfig,
    /// Policy switching.
    pub switching: SwitchingConfig,
    /// The controller.
    pub controller: ControllerConfig,
    /// Whether the joint limits are learned from the training motions (§3.1, §4.1 of the paper),
    /// within the anatomical defaults, for every prior but the passive one; otherwise the
    /// defaults alone.
    pub learn_limits: bool,
    /// Margin by which learned joint limits are widened, rad.
    pub limits_margin_rad: f64,
    /// The exemplar regression (mocap and physics priors).
    pub regression: RegressionConfig,
    /// The physics.
    pub physics: PhysicsConfig,
}

impl Default for TrackConfig {
    fn default() -> Self {
        TrackConfig::new(Prior::Physics, Filter::Pf, 4)
    }
}

impl TrackConfig {
    /// Defaults for a prior, a filter and a number of views.
    pub fn new(prior: Prior, filter: Filter, views: usize) -> Self {
        TrackConfig {
            prior,
            filter,
            particles: if views > 1 { 250 } else { 1000 },
            seed: 1,
            noise_scale: 1.0,
            rho: 0.5,
            survival_rate: 0.5,
            likelihood: LikelihoodConfig::default(),
            switching: SwitchingConfig::default(),
            controller: ControllerConfig::default(),
            learn_limits: true,
            limits_margin_rad: LEARNED_LIMITS_MARGIN_RAD,
            regression: RegressionConfig::default(),
            physics: PhysicsConfig::default(),
        }
    }

    /// Checks every setting against its range and the project's bounds; the error names the
    /// setting as in the TOML file (`particles`, `likelihood.downscale`, …).
    pub fn validate(&self) -> Result<(), body::OutOfBounds> {
        use body::bounds::{count, positive, within, MAX_LAYERS, MAX_PARTICLES};
        count("particles", self.particles, 1, MAX_PARTICLES)?;
        if let Filter::Apf { layers } = self.filter {
            count("filter.layers", layers, 1, MAX_LAYERS)?;
        }
        within("noise_scale", self.noise_scale, 0.0, 100.0)?;
        within("rho", self.rho, 0.0, 1.0)?;
        positive("survival_rate", self.survival_rate, 1.0)?;
        self.likelihood.validate("likelihood")?;
        within("switching.p_active", self.switching.p_active, 0.0, 1.0)?;
        within("switching.p_active_after_impact", self.switching.p_active_after_impact, 0.0, 1.0)?;
        within("controller.c_alpha", self.controller.c_alpha, 0.0, 1.0)?;
        within("controller.c_beta", self.controller.c_beta, 0.0, 1.0)?;
        positive("controller.reference_step_s", self.controller.reference_step_s, 1.0)?;
        positive("physics.timestep_s", self.physics.timestep_s, 0.02)?;
        positive("physics.servo_gain_s", self.physics.servo_gain_s, 1e3)?;
        positive("physics.impact_speed_m_s", self.physics.impact_speed_m_s, 1e3)?;
        within("physics.joint_damping", self.physics.joint_damping, 0.0, 1e6)?;
        within("physics.joint_armature", self.physics.joint_armature, 0.0, 1e6)?;
        within("limits_margin_rad", self.limits_margin_rad, 0.0, std::f64::consts::PI)?;
        self.regression.validate("regression")?;
        Ok(())
    }
}

/// Margin by which joint limits learned from training motions are widened, rad.
pub const LEARNED_LIMITS_MARGIN_RAD: f64 = 0.2;

