//! Physical plausibility of a motion in a known scene, over the figure's markers and its soles
//! (the toe and heel markers), in units that do not depend on the frame rate. Every metric is
//! measured on the markers resampled at 30 Hz ([`MarkerSamples`]): a track and its truth are
//! compared at the same rate whatever theirs, dropped frames included, and the jitter of a 60 Hz
//! capture is not inflated by the finer differences (the third difference of tremor grows with
//! the cube of the rate).
//!
//! - Contact: a sole point is in contact from one frame to the next when it is within
//!   [`CONTACT_HEIGHT_M`] of the surface in both and moves vertically slower than
//!   [`CONTACT_VERTICAL_SPEED_M_S`], for at least [`MIN_CONTACT_S`] on end: the contact labels
//!   of the physics-based capture literature, which we follow after PhysCap (Shimada, Golyanik,
//!   Xu and Theobalt, "PhysCap: Physically Plausible Monocular 3D Motion Capture in Real Time",
//!   SIGGRAPH Asia 2020: a foot point near the ground and nearly still), with a duration added:
//!   a swinging toe skims the ground for a moment at the low point of its swing, level and fast,
//!   a planted one stays. The thresholds are ours. A
//!   track with ground truth takes the truth's contacts at its own frame times (the contact labels
//!   are known: a foot should stay where the person planted it), else its own.
//! - Flight (s): the time in ballistic phases, frames in which no sole point is within
//!   [`CONTACT_HEIGHT_M`] of the surface while the pelvis accelerates downwards by more than
//!   [`FREE_FALL_SHARE`] of gravity over [`FREE_FALL_WINDOW_S`] (the body in free fall: running,
//!   jumping); the truth's flight when there is a truth.
//! - Penetration (mm): per frame, the depth of the deepest marker below the surface under it.
//! - Floating (mm): per frame outside flight, how far the lowest sole point is above the surface
//!   beyond [`CONTACT_HEIGHT_M`]: how high the body hovers with no foot on the ground.
//! - Foot skate (m/s): over every contact of a sole point, the horizontal distance from where the
//!   point is when the contact starts to where it is when it ends, summed, over the contacts'
//!   summed duration: how fast a planted foot slides. (A planted foot trembling in place is
//!   jitter, not skate: measured frame to frame, the tremor of a 60 Hz motion-capture fit alone
//!   made 0.07 m/s.) Held to the truth's contacts, a track also "skates" by its own errors: a
//!   foot planted a frame late, or a planted foot whose estimate wanders by a few centimetres,
//!   slides by them. So the skate over the motion's own contacts is reported too, with the share
//!   of the time it stands on one (the literature's sliding of the feet the estimate itself
//!   plants; a motion that never plants a foot has no own skate, and its stance share says so).
//! - Jitter (m/s³): the magnitude of the third time derivative of every marker's position (third
//!   differences of the samples), averaged over markers and samples.
//!
//! The thresholds were chosen on motion capture fitted to the figure (CMU 02_01 and SNU's 16_15)
//! and checked on others (see the tests and the README): with them most captured walks skate at
//! 0.01-0.04 m/s (CMU 02_02, whose fitted feet float, 0.06). Fitted jogs rarely hold a contact
//! for 0.1 s, so their skate goes unmeasured.

use body::markers::SOLES;
use body::{Figure, Q};
use nalgebra::Vector3;
use physics::{Scene, GRAVITY_M_S2};

/// A sole point this close to the surface may be in contact, m.
pub const CONTACT_HEIGHT_M: f64 = 0.03;

/// A sole point in contact moves vertically slower than this, m/s.
pub const CONTACT_VERTICAL_SPEED_M_S: f64 = 0.15;

/// A contact lasts at least this long, s.
pub const MIN_CONTACT_S: f64 = 0.1;

/// The body is in free fall when its pelvis accelerates downwards by more than this share of
/// gravity.
pub const FREE_FALL_SHARE: f64 = 0.5;

/// Every metric is measured on the motion resampled at this step, the tracked sequences' 30 Hz,
/// s.
pub const EVALUATION_STEP_S: f64 = 1.0 / 30.0;

/// The pelvis's vertical acceleration is measured over this time on either side of a sample, s.
pub const FREE_FALL_WINDOW_S: f64 = 0.05;

/// The sole points (toe and heel markers, left then right).
const SOLE_POINTS: [usize; 4] = [SOLES[0][0], SOLES[0][1], SOLES[1][0], SOLES[1][1]];

/// The plausibility metrics of a motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Plausibility {
    /// Mean deepest penetration, mm.
    pub penetration_mm: f64,
    /// Mean floating height outside flight, mm.
    pub float_mm: f64,
    /// Time in flight, s.
    pub flight_s: f64,
    /// Mean horizontal slide of sole points in contact, m/s (over the truth's contacts when there
    /// is a truth, else the motion's own).
    pub skate_m_per_s: f64,
    /// Mean horizontal slide of sole points over the motion's own contacts, m/s (the same as
    /// `skate_m_per_s` when there is no truth).
    #[serde(default)]
    pub own_skate_m_per_s: f64,
    /// Share of the time some sole point is in one of the motion's own contacts (0-1).
    #[serde(default)]
    pub own_stance_share: f64,
    /// Mean magnitude of the markers' third time derivative, m/s³.
    pub jitter_m_per_s3: f64,
}

impl Plausibility {
    /// The mean of every metric over `values` (all zero when there are none).
    pub fn mean(values: &[Plausibility]) -> Plausibility {
        let n = values.len().max(1) as f64;
        let sum = |metric: fn(&Plausibility) -> f64| values.iter().map(metric).sum::<f64>() / n;
        Plausibility {
            penetration_mm: sum(|p| p.penetration_mm),
            float_mm: sum(|p| p.float_mm),
            flight_s: sum(|p| p.flight_s),
            skate_m_per_s: sum(|p| p.skate_m_per_s),
            own_skate_m_per_s: sum(|p| p.own_skate_m_per_s),
            own_stance_share: sum(|p| p.own_stance_share),
            jitter_m_per_s3: sum(|p| p.jitter_m_per_s3),
        }
    }
}

/// The figure's markers every [`EVALUATION_STEP_S`] over a motion's time span: the motion
/// resampled at the tracked sequences' rate by linear interpolation, so that motions of any frame
/// rate, with dropped frames or not, are measured alike.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerSamples {
    /// Per sample, the figure's markers, m.
    markers: Vec<Vec<Vector3<f64>>>,
}

impl MarkerSamples {
    /// Samples of markers (per frame, the figure's markers) at `times_s` (increasing).
    pub fn new(markers: &[Vec<Vector3<f64>>], times_s: &[f64]) -> MarkerSamples {
        let Some((&first, &last)) = times_s.first().zip(times_s.last()) else { return MarkerSamples { markers: Vec::new() } };
        let count = ((last - first) / EVALUATION_STEP_S + 1e-6).floor() as usize + 1;
        let markers = (0..count)
            .map(|k| {
                let t = first + k as f64 * EVALUATION_STEP_S;
                let after = times_s.partition_point(|&u| u < t).clamp(1.min(times_s.len() - 1), times_s.len() - 1);
                let before = after.saturating_sub(1);
                let share = if after == before { 0.0 } else { ((t - times_s[before]) / (times_s[after] - times_s[before])).clamp(0.0, 1.0) };
                markers[before].iter().zip(&markers[after]).map(|(a, b)| a + (b - a) * share).collect()
            })
            .collect();
        MarkerSamples { markers }
    }

    /// Samples of the markers of poses of `figure` at `times_s` (increasing).
    pub fn of_poses(figure: &Figure, poses: &[Q], times_s: &[f64]) -> MarkerSamples {
        MarkerSamples::new(&poses.iter().map(|q| figure.marker_positions(q)).collect::<Vec<_>>(), times_s)
    }
}

/// Where the feet are planted and when the body flies, over samples of a motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Contacts {
    /// Per sole point ([`SOLE_POINTS`]), its contacts as ranges of samples `first..=last`.
    contacts: [Vec<(usize, usize)>; 4],
    /// Per sample, whether the body is in flight.
    flight: Vec<bool>,
}

impl Contacts {
    /// The contacts and flight of a motion's samples in `scene`.
    pub fn detect(samples: &MarkerSamples, scene: &Scene) -> Contacts {
        let markers = &samples.markers;
        let height = |p: &Vector3<f64>| p.z - scene.support_height_m(p.x, p.y);
        let min_steps = (MIN_CONTACT_S / EVALUATION_STEP_S).round() as usize;
        let contacts = SOLE_POINTS.map(|s| {
            let touching = |f: usize| {
                let (a, b) = (&markers[f][s], &markers[f + 1][s]);
                height(a) < CONTACT_HEIGHT_M && height(b) < CONTACT_HEIGHT_M && (b.z - a.z).abs() < CONTACT_VERTICAL_SPEED_M_S * EVALUATION_STEP_S
            };
            let mut runs = Vec::new();
            let mut start = None;
            for f in 0..markers.len() {
                match (start, f + 1 < markers.len() && touching(f)) {
                    (None, true) => start = Some(f),
                    (Some(first), false) => {
                        if f - first >= min_steps {
                            runs.push((first, f));
                        }
                        start = None;
                    }
                    _ => {}
                }
            }
            runs
        });
        let window = (FREE_FALL_WINDOW_S / EVALUATION_STEP_S).round().max(1.0) as usize;
        let flight = (0..markers.len())
            .map(|f| {
                if markers.len() <= 2 * window {
                    return false;
                }
                let airborne = SOLE_POINTS.iter().all(|&s| height(&markers[f][s]) >= CONTACT_HEIGHT_M);
                // Near the ends, the acceleration of the nearest sample where it can be measured.
                let c = f.clamp(window, markers.len() - 1 - window);
                let h = window as f64 * EVALUATION_STEP_S;
                let acceleration = (markers[c + window][0].z - 2.0 * markers[c][0].z + markers[c - window][0].z) / (h * h);
                airborne && acceleration < -FREE_FALL_SHARE * GRAVITY_M_S2
            })
            .collect();
        Contacts { contacts, flight }
    }

    /// How fast the sole points slide over these contacts: the horizontal distance from each
    /// contact's start to its end, summed, over the contacts' summed duration, m/s (0 without
    /// contacts).
    fn skate_m_per_s(&self, samples: &MarkerSamples) -> f64 {
        let (mut slide_m, mut contact_steps) = (0.0, 0usize);
        for (&s, runs) in SOLE_POINTS.iter().zip(&self.contacts) {
            for &(first, last) in runs {
                slide_m += (samples.markers[last][s] - samples.markers[first][s]).xy().norm();
                contact_steps += last - first;
            }
        }
        if contact_steps == 0 {
            0.0
        } else {
            slide_m / (contact_steps as f64 * EVALUATION_STEP_S)
        }
    }

    /// The share of the steps from one sample to the next in which some sole point is in contact.
    fn stance_share(&self) -> f64 {
        let [left, right] = self.foot_stance();
        let steps = left.len();
        if steps == 0 {
            return 0.0;
        }
        left.iter().zip(&right).filter(|(l, r)| **l || **r).count() as f64 / steps as f64
    }

    /// Per foot (left, right), per step from sample k to k + 1, whether its toe or its heel is
    /// in contact.
    pub fn foot_stance(&self) -> [Vec<bool>; 2] {
        let steps = self.flight.len().saturating_sub(1);
        std::array::from_fn(|foot| (0..steps).map(|k| self.contacts[2 * foot..2 * foot + 2].iter().flatten().any(|&(first, last)| first <= k && k < last)).collect())
    }
}

/// The metrics of a motion's samples in `scene`, with its `own` contacts and those it is `held`
/// to (the truth's, detected on samples of the same times, or its own again), whose flight
/// counts.
pub fn plausibility(samples: &MarkerSamples, scene: &Scene, own: &Contacts, held: &Contacts) -> Plausibility {
    let markers = &samples.markers;
    if markers.is_empty() {
        return Plausibility::default();
    }
    let height = |p: &Vector3<f64>| p.z - scene.support_height_m(p.x, p.y);
    let mean = |values: &mut dyn Iterator<Item = f64>| {
        let (sum, count) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
        if count == 0 {
            0.0
        } else {
            sum / count as f64
        }
    };
    let penetration = mean(&mut markers.iter().map(|m| m.iter().map(|p| (-height(p)).max(0.0)).fold(0.0, f64::max)));
    let float = mean(&mut markers.iter().zip(&held.flight).filter(|(_, &flying)| !flying).map(|(m, _)| {
        let lowest = SOLE_POINTS.iter().map(|&s| height(&m[s])).fold(f64::INFINITY, f64::min);
        (lowest - CONTACT_HEIGHT_M).max(0.0)
    }));
    let flight_steps = held.flight.iter().filter(|&&flying| flying).count();
    let jitter = mean(&mut markers.windows(4).flat_map(|w| (0..w[0].len()).map(move |m| (w[3][m] - 3.0 * w[2][m] + 3.0 * w[1][m] - w[0][m]).norm())));
    Plausibility {
        penetration_mm: 1000.0 * penetration,
        float_mm: 1000.0 * float,
        flight_s: flight_steps as f64 * EVALUATION_STEP_S,
        skate_m_per_s: held.skate_m_per_s(samples),
        own_skate_m_per_s: own.skate_m_per_s(samples),
        own_stance_share: own.stance_share(),
        jitter_m_per_s3: jitter / EVALUATION_STEP_S.powi(3),
    }
}

/// The metrics of poses of `figure` at `times_s` in `scene`, with their own contacts.
pub fn plausibility_of(figure: &Figure, poses: &[Q], times_s: &[f64], scene: &Scene) -> Plausibility {
    let samples = MarkerSamples::of_poses(figure, poses, times_s);
    let own = Contacts::detect(&samples, scene);
    plausibility(&samples, scene, &own, &own)
}

/// The metrics of a track (poses of `figure`) and of its truth (`truth_poses` of `truth_figure`,
/// at the same `times_s`), both held to the truth's contacts: `(track, truth)`.
pub fn plausibility_against(figure: &Figure, poses: &[Q], truth_figure: &Figure, truth_poses: &[Q], times_s: &[f64], scene: &Scene) -> (Plausibility, Plausibility) {
    let truth = MarkerSamples::of_poses(truth_figure, truth_poses, times_s);
    let contacts = Contacts::detect(&truth, scene);
    let track = MarkerSamples::of_poses(figure, poses, times_s);
    let own = Contacts::detect(&track, scene);
    (plausibility(&track, scene, &own, &contacts), plausibility(&truth, scene, &contacts, &contacts))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frame times at `fps` over `seconds`.
    fn times(fps: f64, seconds: f64) -> Vec<f64> {
        (0..=(seconds * fps).round() as usize).map(|f| f as f64 / fps).collect()
    }

    /// The neutral pose moved by `offset(t)` (root translation, m) at every time.
    fn moved(figure: &Figure, times_s: &[f64], offset: impl Fn(f64) -> [f64; 3]) -> Vec<Q> {
        times_s
            .iter()
            .map(|&t| {
                let mut q = figure.neutral_pose();
                for (k, d) in offset(t).into_iter().enumerate() {
                    q[k] += d;
                }
                q
            })
            .collect()
    }

    #[test]
    fn standing_still_on_the_ground_is_clean() {
        let figure = Figure::default();
        let t = times(30.0, 1.0);
        let p = plausibility_of(&figure, &moved(&figure, &t, |_| [0.0; 3]), &t, &Scene::flat());
        assert!(p.penetration_mm == 0.0 && p.float_mm == 0.0 && p.flight_s == 0.0 && p.skate_m_per_s == 0.0 && p.jitter_m_per_s3 < 1e-6, "{p:?}");
        assert!(p.own_skate_m_per_s == 0.0 && p.own_stance_share == 1.0, "{p:?}");
    }

    #[test]
    fn sinking_floating_and_falling_bodies_have_their_magnitudes() {
        let (figure, scene) = (Figure::default(), Scene::flat());
        let t = times(30.0, 1.0);
        // 2 cm under the ground: the soles are the deepest markers.
        let sunk = plausibility_of(&figure, &moved(&figure, &t, |_| [0.0, 0.0, -0.02]), &t, &scene);
        assert!((sunk.penetration_mm - 20.0).abs() < 1e-6 && sunk.float_mm == 0.0, "{sunk:?}");
        // Hovering 10 cm up: 70 mm beyond the contact height, and no flight (nothing falls).
        let hovering = plausibility_of(&figure, &moved(&figure, &t, |_| [0.0, 0.0, 0.1]), &t, &scene);
        assert!((hovering.float_mm - 70.0).abs() < 1e-6 && hovering.flight_s == 0.0 && hovering.skate_m_per_s == 0.0, "{hovering:?}");
        assert_eq!(hovering.own_stance_share, 0.0, "{hovering:?}");
        // Dropped from 1 m for 0.4 s: in free fall all the way, not floating (13 samples of 1/30 s).
        let drop = times(60.0, 0.4);
        let falling = plausibility_of(&figure, &moved(&figure, &drop, |t| [0.0, 0.0, 1.0 - 0.5 * GRAVITY_M_S2 * t * t]), &drop, &scene);
        assert!(falling.float_mm == 0.0 && (falling.flight_s - 13.0 / 30.0).abs() < 1e-9, "{falling:?}");
        assert!(falling.jitter_m_per_s3 < 1e-6, "a parabola has no jerk: {falling:?}");
    }

    #[test]
    fn a_skating_body_slides_at_its_speed_whatever_the_frame_rate() {
        let (figure, scene) = (Figure::default(), Scene::flat());
        for fps in [30.0, 60.0, 100.0] {
            let t = times(fps, 1.0);
            let skating = plausibility_of(&figure, &moved(&figure, &t, |t| [0.4 * t, 0.0, 0.0]), &t, &scene);
            assert!((skating.skate_m_per_s - 0.4).abs() < 1e-9 && skating.jitter_m_per_s3 < 1e-6, "{fps} Hz: {skating:?}");
            assert_eq!(skating.own_skate_m_per_s, skating.skate_m_per_s, "{fps} Hz: {skating:?}");
        }
    }

    #[test]
    fn a_track_is_held_to_the_contacts_of_its_truth() {
        let (figure, scene) = (Figure::default(), Scene::flat());
        let t = times(30.0, 1.0);
        let planted = moved(&figure, &t, |_| [0.0; 3]);
        // Sliding 0.3 m/s with a tremor of 1 cm up and down every frame: too restless to be in
        // contact by itself, but the truth stood still, so the slide counts.
        let restless = moved(&figure, &t, |t| [0.3 * t, 0.0, 0.01 * ((30.0 * t).round() as usize % 2) as f64]);
        assert_eq!(plausibility_of(&figure, &restless, &t, &scene).skate_m_per_s, 0.0);
        let (track, truth) = plausibility_against(&figure, &restless, &figure, &planted, &t, &scene);
        assert!((track.skate_m_per_s - 0.3).abs() < 1e-9 && truth.skate_m_per_s == 0.0, "{track:?} {truth:?}");
        // By its own contacts it stands on none, so it has no own skate.
        assert!(track.own_skate_m_per_s == 0.0 && track.own_stance_share == 0.0, "{track:?}");
        // A track that swings its feet for half a second and plants them 0.3 m on, holding them
        // still, slides against the truth's contacts and not on its own.
        let late = moved(&figure, &t, |t| if t < 0.5 { [0.6 * t, 0.0, 0.1] } else { [0.3, 0.0, 0.0] });
        let (late, _) = plausibility_against(&figure, &late, &figure, &planted, &t, &scene);
        assert!((late.skate_m_per_s - 0.3).abs() < 1e-9 && late.own_skate_m_per_s == 0.0, "{late:?}");
        assert!((late.own_stance_share - 0.5).abs() < 0.05, "{late:?}");
        assert!(track.jitter_m_per_s3 > 100.0, "{track:?}");
    }

    #[test]
    fn dropped_frames_are_interpolated_and_means_averaged() {
        let (figure, scene) = (Figure::default(), Scene::flat());
        let t: Vec<f64> = times(30.0, 1.0).into_iter().enumerate().filter(|(f, _)| f % 3 != 1).map(|(_, t)| t).collect();
        let skating = plausibility_of(&figure, &moved(&figure, &t, |t| [0.4 * t, 0.0, 0.0]), &t, &scene);
        assert!((skating.skate_m_per_s - 0.4).abs() < 1e-9, "{skating:?}");
        let p = Plausibility { penetration_mm: 1.0, float_mm: 2.0, flight_s: 3.0, skate_m_per_s: 4.0, own_skate_m_per_s: 1.0, own_stance_share: 0.5, jitter_m_per_s3: 5.0 };
        assert_eq!(Plausibility::mean(&[p, Plausibility::default()]).skate_m_per_s, 2.0);
    }
}
