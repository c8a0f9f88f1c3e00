//! The settings of a tracking run with the paper's defaults (§4: 250 particles with several
//! views, 1000 with one; ρ = 0.5; p(A) = 0.9; the regression's w, k and kernel width; c_α, c_β),
//! loadable from TOML and checked against their ranges. Lengths in m, angles in rad, times in s.

use crate::Prior;
use control::{ControllerConfig, RegressionConfig, ResimulationConfig, SwitchingConfig};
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

impl Filter {
    /// Layers per frame (the particle filter's one).
    pub fn layers(&self) -> usize {
        match self {
            Filter::Pf => 1,
            Filter::Apf { layers } => *layers,
        }
    }

    /// The filter a prior runs with on `views` views unless told otherwise: with several views
    /// the annealed filter with 3 layers for the physics prior (beyond the paper, whose physics
    /// prior runs in a plain particle filter: its simulated particles are diffused and
    /// reweighted by the annealed likelihood over two more layers), else the particle filter.
    /// Chosen on the development walks of `scripts/cross-subject.sh` (CMU 02_01 and 16_11, 4
    /// views, 250 particles, seeds 1-3): the plain filter 52.4 and 54.3 mm, 3 layers 46.7 and
    /// 46.1, 5 layers 44.1 and 46.9 (and slower); reported on the held-out motions in the
    /// README. With one view (1000 particles) the annealing did not pay: 52.2 against 46.6 mm
    /// on the one-view walk of `scripts/results.sh` (seeds 1-3), 43.2 against 38.3 in the demo.
    pub fn default_for(prior: Prior, views: usize) -> Filter {
        match prior {
            Prior::Physics if views > 1 => Filter::Apf { layers: 3 },
            _ => Filter::Pf,
        }
    }

    /// The filter of a short name: `pf`, or `apf<layers>` (`apf3`; the layer count is the
    /// caller's to bound).
    pub fn from_name(name: &str) -> Option<Filter> {
        match name {
            "pf" => Some(Filter::Pf),
            apf => Some(Filter::Apf { layers: apf.strip_prefix("apf")?.parse().ok()? }),
        }
    }
}

/// Every setting of a tracking run, with the paper's defaults; loadable from TOML (every field
/// optional, sections `likelihood`, `switching`, `controller`, `regression`, `physics`, `resimulation`): a run's
/// settings are [`TrackConfig::resolve`]d from a file, the view count and command-line values.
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
    /// Probability that a particle's prediction proposes its left and right sides exchanged
    /// ([`body::skeleton::sides_exchanged`]: its limbs mirrored through its own sagittal plane,
    /// the root's place, heading and velocity kept), each frame, for every prior: a kinematic
    /// jump between the poses a silhouette cannot tell apart (Sminchisescu and Triggs 2003), so
    /// that a filter whose legs or arms took the wrong sides can recover. Only the prediction
    /// proposes (an annealed filter's first layer), and the images accept or refuse: a
    /// Metropolis-Hastings move on the likelihood, so a jump from the right sides is refused
    /// where the views tell them apart. 0: no jumps (the paper). [`TRACKER_SIDE_JUMP_SHARE`] by
    /// default.
    pub side_jump_share: f64,
    /// Probability that a particle's prediction proposes itself turned about the vertical
    /// through its root ([`body::skeleton::turned`]) by an angle drawn from a normal of standard
    /// deviation [`TrackConfig::turn_jump_rad`], each frame, for every prior, accepted or refused
    /// by the images as a side jump is (with both, one proposal does both): so that a filter
    /// whose heading fell behind a turn sharper than its noise and exemplars propose can catch
    /// up. 0: none (the paper). [`TRACKER_TURN_JUMP_SHARE`] by default with several views, 0 with
    /// one.
    pub turn_jump_share: f64,
    /// Standard deviation of a turn jump's angle, rad. [`TRACKER_TURN_JUMP_RAD`] by default.
    pub turn_jump_rad: f64,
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
    /// Whether the feet's soles are learned from the training motions
    /// ([`mocap::with_learned_sole`]: the surface that meets the floor where those motions' feet
    /// do), for every prior but the passive one; otherwise the foot boxes' flat bottoms (the
    /// default: across people the learned sole tracked no better, see the README's figure).
    pub learn_sole: bool,
    /// Margin by which learned joint limits are widened, rad.
    pub limits_margin_rad: f64,
    /// The exemplar regression (mocap and physics priors): the paper's, with the fallback for
    /// poses unlike every exemplar, the turn carry and, with several views, the posture pull
    /// ([`RegressionConfig::tracker`]) unless a file sets its fields.
    pub regression: RegressionConfig,
    /// The physics.
    pub physics: PhysicsConfig,
    /// The re-simulation of the estimate (`--estimate simulated`, and the kinetics).
    pub resimulation: ResimulationConfig,
}

impl Default for TrackConfig {
    fn default() -> Self {
        TrackConfig::new(Prior::Physics, Filter::Pf, 4)
    }
}

impl TrackConfig {
    /// Whether annealing layer `layer` (from 0) is weighed at the coarse resolution: one of the
    /// first `likelihood.coarse_layers`, and never the last (the particle filter's one).
    pub fn coarse_layer(&self, layer: usize) -> bool {
        layer < self.likelihood.coarse_layers && layer + 1 < self.filter.layers()
    }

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
            side_jump_share: TRACKER_SIDE_JUMP_SHARE,
            turn_jump_share: if views > 1 { TRACKER_TURN_JUMP_SHARE } else { 0.0 },
            turn_jump_rad: TRACKER_TURN_JUMP_RAD,
            likelihood: LikelihoodConfig { temperature: default_temperature(prior, views), ..LikelihoodConfig::default() },
            switching: SwitchingConfig::default(),
            controller: ControllerConfig::default(),
            learn_limits: true,
            learn_sole: false,
            limits_margin_rad: LEARNED_LIMITS_MARGIN_RAD,
            regression: RegressionConfig::tracker(views),
            physics: PhysicsConfig::default(),
            resimulation: ResimulationConfig::default(),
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
        within("side_jump_share", self.side_jump_share, 0.0, 1.0)?;
        within("turn_jump_share", self.turn_jump_share, 0.0, 1.0)?;
        within("turn_jump_rad", self.turn_jump_rad, 0.0, std::f64::consts::PI)?;
        self.likelihood.validate("likelihood")?;
        within("switching.p_active", self.switching.p_active, 0.0, 1.0)?;
        within("switching.p_active_after_impact", self.switching.p_active_after_impact, 0.0, 1.0)?;
        self.controller.validate("controller")?;
        positive("physics.timestep_s", self.physics.timestep_s, 0.02)?;
        positive("physics.servo_gain_s", self.physics.servo_gain_s, 1e3)?;
        positive("physics.impact_speed_m_s", self.physics.impact_speed_m_s, 1e3)?;
        let [full, none] = self.physics.balance_support_m;
        within("physics.balance_support_m[0]", full, 0.0, 100.0)?;
        within("physics.balance_support_m[1]", none, full, 100.0)?;
        within("physics.joint_damping", self.physics.joint_damping, 0.0, 1e6)?;
        within("physics.joint_armature", self.physics.joint_armature, 0.0, 1e6)?;
        within("limits_margin_rad", self.limits_margin_rad, 0.0, std::f64::consts::PI)?;
        self.regression.validate("regression")?;
        self.resimulation.validate("resimulation")?;
        Ok(())
    }
}

/// The tracker's [`TrackConfig::side_jump_share`], with any number of views. Across people the
/// annealed filters' worst seeds were tracks whose legs and arms had taken the wrong sides: on
/// CMU 16_11 (seed 3, 69.1 mm against 43.8-48.4) the joints' sides exchanged were 30 % nearer
/// the truth on 23 of 122 frames, on none in the good seeds. Chosen by the mean ratio of the
/// error to that without jumps over the development motions of the cross-subject protocol
/// (physics prior, 250 particles; mm): in 4 views with the APF 3 (seeds 1-6) CMU 02_01, 16_11,
/// subject 16's turn s16_19, 16_11 carried onto three steps (`scripts/stairs-16_11.json`) and
/// subject 16's jog s16_35 (trained on the other subjects' jogs); in one view with the PF and
/// 1000 particles (seeds 1-3) 02_01 and 16_11. Without jumps 41.7, 49.6, 79.6, 59.0, 57.7 and
/// 80.9, 133.7. Session 18's jumps, always taken, at 0.1: 42.2, 45.3, 67.4, 54.7, 58.1 (ratio
/// 0.94) and 95.2, 90.1 (0.93); they were the default with several views only (one view had
/// none). Accepted by the likelihood ratio: at 0.1 41.7, 46.1, 69.4, 56.3, 56.8 (0.95); at 0.25
/// 42.3, 44.7, 73.7, 47.3, 59.7 (0.94) and 87.9, 80.9 (0.85); at 0.5 42.4, 44.7, 70.7, 54.4,
/// 53.7 (0.93) and 93.1, 88.6 (0.91). Over all seven 0.25 is the lowest (0.91; 0.5 0.93, session
/// 18's 0.94). Of the jumps proposed at 0.25, 1-9 % are accepted in 4 views and 19-24 % in
/// one, where the sides are the harder to tell apart. Each proposal costs one more likelihood
/// evaluation (in the coarse first layer of the annealed filter): about 1 ms more a frame (6 %
/// of the likelihood's time) for the 4-view physics APF 3.
pub const TRACKER_SIDE_JUMP_SHARE: f64 = 0.25;

/// The tracker's [`TrackConfig::turn_jump_share`], with [`TRACKER_TURN_JUMP_RAD`]. With the side
/// jumps alone, seeds of the development turn s16_19 fell behind its 90° turn (seed 5: the heading
/// 0.9 rad behind the truth's, 88 mm beside 65-79; the yaw noise is 0.045 rad a frame, the turn
/// up to 0.06). Chosen with the side jumps at [`TRACKER_SIDE_JUMP_SHARE`] on the development
/// motions and by the criterion of the side jumps' share (the mean ratio to no jumps at all;
/// mm, in its order): without turn jumps 42.3, 44.7, 73.7, 47.3, 59.7 and 87.9, 80.9 (0.91); a
/// share of 0.1 with 0.2 rad 42.6, 45.2, 72.9, 46.5, 57.0 and 83.5, 80.5 (0.89); 0.25 with 0.2
/// rad 41.5, 45.4, 68.4, 49.3, 55.5 and 101.6, 82.6 (0.92); 0.25 with 0.1 rad 41.5, 44.4, 71.7,
/// 40.7, 57.6 and 96.6, 80.4 (0.90); 0.1 with 0.4 rad 42.2, 45.7, 68.5, 58.6, 52.3 and 108.3,
/// 72.1 (0.94). The differences are within the spread over seeds (s16_19 at 0.1 and 0.2 rad
/// still has a seed at 96 mm; at 0.25 and 0.2 rad none above 72, but one view loses). Angles
/// from a heavier-tailed law, a Cauchy of scale 0.2 rad (about one proposal in eight beyond 1
/// rad, so that a heading a quarter turn behind can be caught up in one jump), did not rescue
/// s16_19's lost seed 4 (120.1 → 124.8 mm; the track walks on straight while the truth turns
/// 90° at up to 190°/s) and cost elsewhere (seeds 1-3, mm: 02_01 41.6 → 42.5, 16_11 43.5 →
/// 42.8, 16_11 on stairs 48.0 → 57.9, s16_35 58.0 → 52.9; s16_19 over seeds 1-6 72.7 → 75.0).
///
/// With several views only: with one view the tracker has none. Measured again with one view
/// after the start was lifted out of the floor (`Simulator::lifted_out_of_scene`; the physics PF,
/// 1000 particles, seeds 1-6; mm): with the turn jumps 100.7 ± 13.7 on 02_01 and 89.8 ± 22.3 on
/// 16_11, without them 82.3 ± 5.6 and 78.4 ± 7.8; the mocap PF level (seeds 1-3: 68.8 and 60.5
/// with, 69.6 and 60.2 without). Checked on motions held out of every choice, in the `mono` rig
/// (their whole sequences, seeds 1-3, the physics PF): s16_15 435.7 → 345.3, s16_17 94.1 → 90.6,
/// the jog s16_36 160.6 → 132.7.
pub const TRACKER_TURN_JUMP_SHARE: f64 = 0.1;

/// The likelihood's temperature for `prior` on `views` views unless a file sets it: the
/// likelihood's own (0.05, [`LikelihoodConfig::default`]) but for the physics prior with one
/// view, which tracked better and with less spread over seeds at twice that
/// ([`ONE_VIEW_PHYSICS_TEMPERATURE`]).
pub fn default_temperature(prior: Prior, views: usize) -> f64 {
    match prior {
        Prior::Physics if views == 1 => ONE_VIEW_PHYSICS_TEMPERATURE,
        _ => LikelihoodConfig::default().temperature,
    }
}

/// The physics prior's likelihood temperature with one view. Chosen on the one-view development
/// walks of `scripts/cross-subject.sh` (CMU 02_01 and 16_11, the physics PF, 1000 particles;
/// mm): at 0.025 133.3 and 119.3 (seeds 1-3), at 0.05 73.1 ± 4.9 and 74.3 ± 15.0 (seeds 1-6),
/// at 0.1 71.1 ± 2.6 and 65.2 ± 3.3 (seeds 1-6), at 0.2 83.7 and 68.9 (seeds 1-3). The other
/// filters keep 0.05: on the same walks the mocap PF went 74.5 and 76.6 → 85.1 and 70.1 at 0.1,
/// 113.1 and 94.4 at 0.2, and the physics APF 3 in 4 views (its annealing exponents are capped
/// at 1) on the five development motions 4.6 % worse on average at 0.1, a seed of the turn
/// s16_19 lost (seeds 1-3).
pub const ONE_VIEW_PHYSICS_TEMPERATURE: f64 = 0.1;

/// The tracker's [`TrackConfig::turn_jump_rad`] (see [`TRACKER_TURN_JUMP_SHARE`]).
pub const TRACKER_TURN_JUMP_RAD: f64 = 0.2;

/// Margin by which joint limits learned from training motions are widened, rad.
pub const LEARNED_LIMITS_MARGIN_RAD: f64 = 0.2;

/// What can be wrong with the settings of a run.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The settings file is not TOML of [`TrackConfig`]'s fields (the error has the span).
    #[error(transparent)]
    Toml(#[from] toml::de::Error),
    /// A setting past its range or bound.
    #[error(transparent)]
    Bounds(#[from] body::OutOfBounds),
}

/// Values given on a command line: each overrides the file's and the defaults only when given.
#[derive(Clone, Copy, Debug, Default)]
pub struct Overrides {
    /// The motion model.
    pub prior: Option<Prior>,
    /// The filter.
    pub filter: Option<Filter>,
    /// Particles.
    pub particles: Option<usize>,
    /// Random seed.
    pub seed: Option<u64>,
}

/// The settings whose defaults depend on the number of views or on the prior, as a file gives
/// them.
#[derive(serde::Deserialize)]
struct Dependent {
    particles: Option<usize>,
    filter: Option<Filter>,
    turn_jump_share: Option<f64>,
    likelihood: Option<DependentLikelihood>,
    regression: Option<DependentRegression>,
}

/// The regression's settings whose tracker defaults are not [`RegressionConfig::default`]'s, as
/// a file gives them.
#[derive(serde::Deserialize)]
struct DependentRegression {
    unfamiliar_distance: Option<f64>,
    unfamiliar_hold_share: Option<f64>,
    turn_carry: Option<f64>,
    posture_pull_s: Option<f64>,
}

/// The likelihood's settings whose defaults depend on the images' size or on the prior and the
/// views, as a file gives them.
#[derive(serde::Deserialize)]
struct DependentLikelihood {
    downscale: Option<u32>,
    temperature: Option<f64>,
}

impl TrackConfig {
    /// The settings of a run on a sequence of `views` views whose images are at most
    /// `largest_side_px` on a side: the paper's defaults for that many views
    /// ([`TrackConfig::new`]) with the downscale for that size ([`vision::downscale_for`]), then
    /// every field the TOML text `file` sets, then every override given; a filter neither gives
    /// is the prior's ([`Filter::default_for`]), and so is a likelihood temperature the file does
    /// not give ([`default_temperature`]); checked ([`TrackConfig::validate`]).
    pub fn resolve(file: Option<&str>, views: usize, largest_side_px: u32, overrides: Overrides) -> Result<TrackConfig, ConfigError> {
        let mut defaults = TrackConfig::new(Prior::Physics, Filter::Pf, views);
        defaults.likelihood.downscale = vision::downscale_for(largest_side_px);
        let (mut config, file_filter, file_temperature) = match file {
            None => (defaults, None, None),
            Some(text) => {
                // Every field the file leaves out is filled from `Default` (4 views, 640×480),
                // then the ones that depend on the views or the image size it leaves out are put
                // back to the defaults for this sequence, and the regression's fallback, turn
                // carry and posture pull to the tracker's (`RegressionConfig`'s own default is the
                // paper's).
                let mut from_file: TrackConfig = toml::from_str(text)?;
                let given: Dependent = toml::from_str(text)?;
                let likelihood = given.likelihood.as_ref();
                from_file.likelihood.downscale = likelihood.and_then(|l| l.downscale).unwrap_or(defaults.likelihood.downscale);
                let temperature = likelihood.and_then(|l| l.temperature);
                let regression = given.regression.as_ref();
                from_file.regression.unfamiliar_distance = regression.and_then(|r| r.unfamiliar_distance).unwrap_or(defaults.regression.unfamiliar_distance);
                from_file.regression.unfamiliar_hold_share = regression.and_then(|r| r.unfamiliar_hold_share).unwrap_or(defaults.regression.unfamiliar_hold_share);
                from_file.regression.turn_carry = regression.and_then(|r| r.turn_carry).unwrap_or(defaults.regression.turn_carry);
                from_file.regression.posture_pull_s = regression.and_then(|r| r.posture_pull_s).unwrap_or(defaults.regression.posture_pull_s);
                let (particles, turn_jump_share) = (given.particles.unwrap_or(defaults.particles), given.turn_jump_share.unwrap_or(defaults.turn_jump_share));
                (TrackConfig { particles, turn_jump_share, ..from_file }, given.filter, temperature)
            }
        };
        config.prior = overrides.prior.unwrap_or(config.prior);
        config.filter = overrides.filter.or(file_filter).unwrap_or(Filter::default_for(config.prior, views));
        config.likelihood.temperature = file_temperature.unwrap_or(default_temperature(config.prior, views));
        config.particles = overrides.particles.unwrap_or(config.particles);
        config.seed = overrides.seed.unwrap_or(config.seed);
        config.validate()?;
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_without_particles_gets_the_defaults_of_its_view_count() {
        let resolve = |views| TrackConfig::resolve(Some("rho = 0.4\n"), views, 640, Overrides::default()).unwrap();
        let (one, four) = (resolve(1), resolve(4));
        assert_eq!((one.particles, four.particles), (1000, 250));
        assert_eq!((one.rho, four.rho), (0.4, 0.4));
        assert_eq!((one.turn_jump_share, four.turn_jump_share), (0.0, TRACKER_TURN_JUMP_SHARE));
        let given = TrackConfig::resolve(Some("turn_jump_share = 0.3\n"), 1, 640, Overrides::default()).unwrap();
        assert_eq!(given.turn_jump_share, 0.3);
        assert_eq!(TrackConfig::resolve(None, 1, 640, Overrides::default()).unwrap().particles, 1000);
    }

    #[test]
    fn the_physics_prior_with_one_view_gets_its_own_temperature_unless_the_file_sets_it() {
        let temperature = |file, views, prior| TrackConfig::resolve(file, views, 640, Overrides { prior, ..Overrides::default() }).unwrap().likelihood.temperature;
        let paper = LikelihoodConfig::default().temperature;
        assert_eq!(temperature(None, 1, None), ONE_VIEW_PHYSICS_TEMPERATURE);
        assert_eq!(temperature(None, 4, None), paper);
        assert_eq!(temperature(None, 1, Some(Prior::Mocap)), paper);
        assert_eq!(temperature(Some("rho = 0.4\n"), 1, None), ONE_VIEW_PHYSICS_TEMPERATURE);
        assert_eq!(temperature(Some("prior = \"mocap\"\n"), 1, None), paper);
        assert_eq!(temperature(Some("[likelihood]\ntemperature = 0.3\n"), 1, None), 0.3);
        assert_eq!(temperature(Some("[likelihood]\ntemperature = 0.3\n"), 4, Some(Prior::Mocap)), 0.3);
        assert_eq!(TrackConfig::new(Prior::Physics, Filter::Pf, 1).likelihood.temperature, ONE_VIEW_PHYSICS_TEMPERATURE);
        assert_ne!(ONE_VIEW_PHYSICS_TEMPERATURE, paper);
    }

    #[test]
    fn the_downscale_follows_the_image_size_unless_the_file_sets_it() {
        let downscale = |file, side| TrackConfig::resolve(file, 4, side, Overrides::default()).unwrap().likelihood.downscale;
        assert_eq!((downscale(None, 640), downscale(None, 1920), downscale(None, 320)), (2, 4, 1));
        assert_eq!(downscale(Some("[likelihood]\ntemperature = 0.1\n"), 1920), 4);
        assert_eq!(downscale(Some("[likelihood]\ndownscale = 3\n"), 1920), 3);
    }

    #[test]
    fn a_regression_section_keeps_the_trackers_fallback_unless_it_sets_it() {
        let regression = |file| TrackConfig::resolve(file, 4, 640, Overrides::default()).unwrap().regression;
        let tracker = RegressionConfig::tracker(4);
        assert!(tracker.unfamiliar_distance > 0.0 && tracker.unfamiliar_hold_share > 0.0 && tracker.turn_carry > 0.0 && tracker.posture_pull_s > 0.0);
        assert_eq!(regression(None), tracker);
        assert_eq!(regression(Some("[regression]\nk = 6\n")), RegressionConfig { k: 6, ..tracker });
        let off = regression(Some("[regression]\nunfamiliar_distance = 0\n"));
        assert_eq!((off.unfamiliar_distance, off.unfamiliar_hold_share), (0.0, tracker.unfamiliar_hold_share));
        assert_eq!(regression(Some("[regression]\nturn_carry = 0\n")), RegressionConfig { turn_carry: 0.0, ..tracker });
        assert_eq!(regression(Some("[regression]\nposture_pull_s = 0\n")), RegressionConfig { posture_pull_s: 0.0, ..tracker });
        // With one view the posture is the exemplars' (no pull) unless a file asks for one.
        let one_view = |file| TrackConfig::resolve(file, 1, 640, Overrides::default()).unwrap().regression.posture_pull_s;
        assert_eq!((one_view(None), one_view(Some("[regression]\nk = 6\n"))), (0.0, 0.0));
        assert_eq!(one_view(Some("[regression]\nposture_pull_s = 0.5\n")), 0.5);
        let error = TrackConfig::resolve(Some("[regression]\nunfamiliar_hold_share = 1.5\n"), 4, 640, Overrides::default()).unwrap_err();
        assert!(error.to_string().contains("regression.unfamiliar_hold_share"), "{error}");
    }

    #[test]
    fn the_command_line_overrides_only_what_it_gives() {
        let file = Some("seed = 7\nparticles = 64\nprior = \"smooth\"\n[regression]\nk = 6\n");
        let kept = TrackConfig::resolve(file, 1, 640, Overrides::default()).unwrap();
        assert_eq!((kept.seed, kept.particles, kept.prior, kept.regression.k), (7, 64, Prior::Smooth, 6));
        assert_eq!(kept.regression.w, RegressionConfig::default().w);
        let overridden = TrackConfig::resolve(file, 1, 640, Overrides { seed: Some(2), prior: Some(Prior::Mocap), ..Overrides::default() }).unwrap();
        assert_eq!((overridden.seed, overridden.particles, overridden.prior, overridden.regression.k), (2, 64, Prior::Mocap, 6));
    }

    #[test]
    fn the_filter_defaults_to_the_priors_unless_given() {
        let resolve = |file, filter| TrackConfig::resolve(file, 4, 640, Overrides { filter, ..Overrides::default() }).unwrap().filter;
        assert_eq!(resolve(None, None), Filter::Apf { layers: 3 });
        assert_eq!(TrackConfig::resolve(None, 1, 640, Overrides::default()).unwrap().filter, Filter::Pf);
        assert_eq!(resolve(Some("prior = \"mocap\"\n"), None), Filter::Pf);
        assert_eq!(resolve(Some("[filter]\nkind = \"pf\"\n"), None), Filter::Pf);
        assert_eq!(resolve(None, Some(Filter::Apf { layers: 5 })), Filter::Apf { layers: 5 });
        let mocap = TrackConfig::resolve(None, 4, 640, Overrides { prior: Some(Prior::Mocap), ..Overrides::default() }).unwrap();
        assert_eq!(mocap.filter, Filter::Pf);
    }

    #[test]
    fn resolved_settings_are_checked() {
        let error = TrackConfig::resolve(Some("[likelihood]\ndownscale = 0\n"), 4, 640, Overrides::default()).unwrap_err();
        assert!(error.to_string().contains("likelihood.downscale = 0"), "{error}");
        let error = TrackConfig::resolve(None, 4, 640, Overrides { particles: Some(0), ..Overrides::default() }).unwrap_err();
        assert!(error.to_string().contains("particles = 0"), "{error}");
    }
}
