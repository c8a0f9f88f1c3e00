//! What the tracker sees: calibrated [`Camera`]s (the project's JSON, Bouguet `.cal`, OpenCV
//! YAML, Qualisys `.qca.txt`, Pose2Sim `Calib.toml`), binary [`Mask`]s (silhouettes) and background subtraction, the figure's silhouette
//! rasterized into a view ([`render_silhouette`]), a person's 2D keypoints and mask by BlazePose
//! ([`PoseTracker`]) and keypoints triangulated across views ([`triangulate`]), the bidirectional silhouette likelihood and
//! its two-frame coupled form ([`SilhouetteLikelihood`]), and sequence folders ([`Sequence`]), made from
//! calibrated recordings by [`assemble_sequence`].
//! Knows nothing of physics.

mod assembly;
mod background;
mod blazepose;
mod calibration;
mod camera;
mod error;
mod image_file;
mod keypoint_likelihood;
mod keypoint_track;
mod likelihood;
mod mask;
mod pose2sim_toml;
mod qualisys;
mod raster;
mod recording;
mod reprojection;
mod rig;
mod sequence;
mod sync;
mod triangulate;
mod video;

pub use assembly::{assemble_sequence, AssembledView, Assembly, FloorFrom, Recordings, CODEC_CROP_PX};
pub use blazepose::{default_models_dir, onnxruntime_library, Keypoint, PoseModels, PoseObservation, PoseTracker, Region, KEYPOINT_NAMES, MARKER_KEYPOINTS};
pub use background::{clean_up, dilate, erode, subtract_background, BackgroundModel, SubtractionConfig};
pub use calibration::{load_calibration, parse_image_size};
pub use camera::{cameras_from_json_value, check_unique_names, cameras_to_json, load_bouguet_cal, load_cameras_json, load_opencv_yaml, Camera};
pub use error::VisionError;
pub use image_file::{load_rgb, save_jpeg};
pub use likelihood::{downscale_for, LikelihoodConfig, LikelihoodScratch, Observation, SilhouetteLikelihood, COVERAGE_LEVELS, WORKING_SIDE_PX};
pub use mask::Mask;
pub use pose2sim_toml::{cameras_to_pose2sim_toml, load_pose2sim_toml};
pub use qualisys::load_qualisys;
pub use raster::{reference_silhouette, render_placed, render_silhouette, PlacedShapes};
pub use recording::{lower_world, lowest_foot_height, observe_recording, triangulate_keypoint, triangulate_markers, ViewObservations, FOOT_KEYPOINTS};
pub use reprojection::{mean_p95, reprojection_errors_px, track_reprojection, Reprojection, ViewReprojection};
pub use rig::{look_at, rig};
pub use keypoint_likelihood::{keypoint_cost, DetectedMarkers};
pub use keypoint_track::{keypoint_track_to_json, load_keypoint_track, KeypointTrack};
pub use sequence::{Floor, GroundTruth, Sequence, SequenceView};
pub use sync::estimate_offsets;
pub use triangulate::triangulate;
pub use video::{ffmpeg_program, FrameSource};
