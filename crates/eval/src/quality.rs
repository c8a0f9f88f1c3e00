//! A track's quality without ground truth: the silhouette overlap (intersection over union) of
//! the estimate's rendered silhouette with the observed mask, per frame and view, at the
//! cameras' full resolution, and where it collapses.
//!
//! A view's overlap has collapsed when it stays below [`COLLAPSE_IOU`], or below
//! [`COLLAPSE_SHARE_OF_MEDIAN`] of the view's own median, for at least [`COLLAPSE_FRAMES`]
//! consecutive frames: the estimate has left the person it tracked in that view.

use body::{Figure, Q};
use vision::{Mask, Sequence, VisionError};

/// Overlap below which a frame counts towards a collapse, whatever the view's median.
pub const COLLAPSE_IOU: f64 = 0.3;
/// Share of the view's median overlap below which a frame counts towards a collapse.
pub const COLLAPSE_SHARE_OF_MEDIAN: f64 = 0.5;
/// Consecutive low frames that make a collapse.
pub const COLLAPSE_FRAMES: usize = 5;

/// The silhouette overlap of every view at every frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SilhouetteOverlap {
    /// The views' camera names.
    pub views: Vec<String>,
    /// Intersection over union per view, per frame, in [0, 1].
    pub iou: Vec<Vec<f64>>,
    /// The runs of frames where a view's overlap collapsed.
    pub collapses: Vec<Collapse>,
}

/// A run of consecutive frames in one view with the overlap collapsed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Collapse {
    /// The view's camera name.
    pub view: String,
    /// The first frame of the run.
    pub first_frame: usize,
    /// The number of frames in the run.
    pub frames: usize,
}

impl std::fmt::Display for Collapse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "view {}: silhouette overlap below {COLLAPSE_IOU} or below {COLLAPSE_SHARE_OF_MEDIAN} × its median for {} frames from frame {}",
            self.view, self.frames, self.first_frame
        )
    }
}

impl SilhouetteOverlap {
    /// The median overlap of every view.
    pub fn medians(&self) -> Vec<f64> {
        self.iou.iter().map(|v| median(v)).collect()
    }
}

/// Intersection over union of two masks of the same size (1 when both are empty).
pub fn iou(a: &Mask, b: &Mask) -> f64 {
    let both = a.overlap(b) as f64;
    let union = a.count() as f64 + b.count() as f64 - both;
    if union == 0.0 {
        1.0
    } else {
        both / union
    }
}

/// The overlap of `poses` of `figure` (one per frame of `sequence`) with the sequence's masks.
pub fn silhouette_overlap(sequence: &Sequence, figure: &Figure, poses: &[Q]) -> Result<SilhouetteOverlap, VisionError> {
    let views: Vec<String> = sequence.cameras.iter().map(|c| c.name.clone()).collect();
    let mut overlap = vec![Vec::with_capacity(poses.len()); views.len()];
    let mut shapes = vision::PlacedShapes::default();
    for (f, q) in poses.iter().enumerate() {
        shapes.place(figure, &figure.forward(q));
        for ((mask, camera), per_view) in sequence.masks(f)?.iter().zip(&sequence.cameras).zip(&mut overlap) {
            let mut model = Mask::new(camera.width, camera.height);
            vision::render_placed(&shapes, camera, &mut model);
            per_view.push(iou(mask, &model));
        }
    }
    let collapses = views.iter().zip(&overlap).flat_map(|(view, iou)| collapses(iou).into_iter().map(|(first_frame, frames)| Collapse { view: view.clone(), first_frame, frames })).collect();
    Ok(SilhouetteOverlap { views, iou: overlap, collapses })
}

/// The runs (first frame, length) of one view's overlaps that count as collapses.
fn collapses(iou: &[f64]) -> Vec<(usize, usize)> {
    let threshold = COLLAPSE_IOU.max(COLLAPSE_SHARE_OF_MEDIAN * median(iou));
    let mut runs = Vec::new();
    let mut start = None;
    for (f, &v) in iou.iter().chain(std::iter::once(&f64::INFINITY)).enumerate() {
        match (v < threshold, start) {
            (true, None) => start = Some(f),
            (false, Some(s)) => {
                if f - s >= COLLAPSE_FRAMES {
                    runs.push((s, f - s));
                }
                start = None;
            }
            _ => {}
        }
    }
    runs
}

/// The median of `values` (0 when empty).
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => 0.0,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_of_low_overlaps_collapses_only_when_long_enough() {
        let mut iou = vec![0.8; 30];
        iou[3..6].fill(0.2); // 3 frames: not enough
        iou[10..17].fill(0.35); // 7 frames below half the median 0.8
        assert_eq!(collapses(&iou), vec![(10, 7)]);
        let lost: Vec<f64> = (0..20).map(|f| if f < 8 { 0.7 } else { 0.1 }).collect();
        assert_eq!(collapses(&lost), vec![(8, 12)], "a run to the last frame counts");
    }

    #[test]
    fn iou_of_masks() {
        let (mut a, mut b) = (Mask::new(10, 10), Mask::new(10, 10));
        assert_eq!(iou(&a, &b), 1.0);
        a.set_span(0, 0, 4); // 4 pixels
        b.set_span(0, 2, 6); // 4 pixels, 2 shared
        assert!((iou(&a, &b) - 2.0 / 6.0).abs() < 1e-12);
    }
}
