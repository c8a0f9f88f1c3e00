//! Presentation of a track (§4 of the paper's results): the HTML report ([`html`]) with its
//! plots ([`plot`], inline SVG) and its 3D view ([`viewer`]), the track's provenance
//! ([`provenance`]), the files a track writes ([`outputs`]: motion, BVH, CSV, OpenSim, metrics in
//! mm, silhouette overlap, provenance, overlays; the kinetics as OpenSim tables, [`kinetics`]),
//! the overlay images themselves ([`overlay`]: the figure over a recorded image, a montage) and
//! one page comparing the tracks of several methods ([`comparison`]).

pub mod comparison;
pub mod html;
pub mod kinetics;
pub mod outputs;
pub mod overlay;
pub mod plot;
pub mod provenance;
pub mod viewer;

pub use comparison::{comparison_page, ComparisonRow};
pub use html::{html_report, Overlay, ReportInput};
pub use outputs::write_track_outputs;
pub use plot::{bar_plot, line_plot, Series};
pub use provenance::{Invocation, Provenance};

/// What can go wrong writing a track's outputs.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A folder could not be made.
    #[error("cannot create folder {}", path.display())]
    Folder {
        /// The folder.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("cannot write {}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// An overlay image could not be written.
    #[error("cannot write {}", path.display())]
    Image {
        /// The image file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: image::ImageError,
    },
    /// The track as a motion, or BVH, CSV or OpenSim text.
    #[error(transparent)]
    Mocap(#[from] mocap::MocapError),
    /// Reading the sequence's masks.
    #[error(transparent)]
    Vision(#[from] vision::VisionError),
    /// The metrics or the settings as JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}
