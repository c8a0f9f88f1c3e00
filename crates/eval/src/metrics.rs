//! Pose error metrics of the paper's §4.1: the mean distance over the 15 evaluation markers
//! between an estimate and the truth, absolute and relative to the pelvis, in millimetres.

use body::markers::EVAL_MARKER_COUNT;
use body::{Figure, Q};

/// Absolute and pelvis-relative distance of each evaluation marker between two poses (each of
/// its own figure), m.
pub fn marker_distances_m(estimate_figure: &Figure, estimate: &Q, truth_figure: &Figure, truth: &Q) -> [(f64, f64); EVAL_MARKER_COUNT] {
    let (a, b) = (estimate_figure.marker_positions(estimate), truth_figure.marker_positions(truth));
    let (pa, pb) = (a[0], b[0]);
    std::array::from_fn(|m| ((a[m] - b[m]).norm(), ((a[m] - pa) - (b[m] - pb)).norm()))
}

/// Absolute and pelvis-relative mean 15-marker distance between two poses (each of its own
/// figure), mm.
pub fn marker_errors_mm(estimate_figure: &Figure, estimate: &Q, truth_figure: &Figure, truth: &Q) -> (f64, f64) {
    let (absolute, relative) = marker_distances_m(estimate_figure, estimate, truth_figure, truth).iter().fold((0.0, 0.0), |(a, r), (da, dr)| (a + da, r + dr));
    (1000.0 * absolute / EVAL_MARKER_COUNT as f64, 1000.0 * relative / EVAL_MARKER_COUNT as f64)
}

/// A mean and a standard deviation, as reported.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanStd {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
}

impl From<(f64, f64)> for MeanStd {
    fn from((mean, std): (f64, f64)) -> Self {
        MeanStd { mean, std }
    }
}

/// Mean and standard deviation of values.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64;
    (mean, variance.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_of_a_pose_and_a_shifted_copy() {
        let figure = Figure::default();
        let q = figure.neutral_pose();
        assert_eq!(marker_errors_mm(&figure, &q, &figure, &q), (0.0, 0.0));
        let mut shifted = q;
        shifted[0] += 0.1;
        let (absolute, relative) = marker_errors_mm(&figure, &shifted, &figure, &q);
        assert!((absolute - 100.0).abs() < 1e-9 && relative.abs() < 1e-9);
        assert_eq!(mean_std(&[1.0, 3.0]), (2.0, 1.0));
    }
}
