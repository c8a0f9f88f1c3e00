//! Motion capture in and out: [`Motion`] (the figure's poses over time, `*.motion.json`), and
//! the readers, fitting and writers of BVH, ASF/AMC and joint-track CSV.

mod error;
mod motion;

pub use error::MocapError;
pub use motion::{interpolate_pose, Motion};
