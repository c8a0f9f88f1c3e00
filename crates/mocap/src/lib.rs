//! Motion capture in and out: [`Motion`] (the figure's poses over time, `*.motion.json`); readers
//! of BVH, ASF/AMC, joint-track CSV and DeepMimic motions into a [`SourceMotion`]; fitting the figure's dimensions
//! and poses to them ([`import`]); writers of BVH, joint-track CSV, OpenSim's `.trc` markers and
//! `.mot` tables (joint angles, loads), and C3D (also read, as joint tracks).

mod asf;
mod bvh;
mod c3d;
mod deepmimic;
mod error;
pub mod fit;
mod import;
mod mot;
mod motion;
mod source;
mod tracks;
mod trc;

pub use asf::read_asf_amc;
pub use bvh::{read_bvh, write_bvh};
pub use c3d::{read_c3d, write_c3d};
pub use deepmimic::read_deepmimic;
pub use error::MocapError;
pub use fit::{floor_height_m, floor_plane, FitError, FloorPlane, Imported};
pub use import::{import, load_motions, ImportOptions, CMU_AMC_FPS};
pub use mot::{write_mot, write_mot_table};
pub use motion::{interpolate_pose, with_learned_sole, Motion};
pub use source::{LengthUnit, SourceMotion, UpAxis};
pub use tracks::{fit_tracks, read_tracks, write_tracks, write_tracks_at, Tracks};
pub use trc::write_trc;
