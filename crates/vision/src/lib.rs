//! What the tracker sees: calibrated [`Camera`]s (the project's JSON, Bouguet `.cal`, OpenCV
//! YAML), binary [`Mask`]s (silhouettes) and background subtraction, the figure's silhouette
//! rasterized into a view ([`render_silhouette`]), the bidirectional silhouette likelihood and
//! its two-frame coupled form ([`SilhouetteLikelihood`]), and sequence folders ([`Sequence`]).
//! Knows nothing of physics.

mod background;
mod camera;
mod error;
mod image_file;
mod likelihood;
mod mask;
mod raster;
mod rig;
mod sequence;

pub use background::{clean_up, dilate, erode, subtract_background, BackgroundModel, SubtractionConfig};
pub use camera::{cameras_from_json_value, check_unique_names, cameras_to_json, load_bouguet_cal, load_cameras_json, load_opencv_yaml, Camera};
pub use error::VisionError;
pub use likelihood::{LikelihoodConfig, LikelihoodScratch, Observation, SilhouetteLikelihood};
pub use mask::Mask;
pub use raster::{reference_silhouette, render_silhouette, RasterScratch, CAP_POINTS, RIM_POINTS};
pub use rig::{look_at, rig};
pub use sequence::{GroundTruth, Sequence, SequenceView};
