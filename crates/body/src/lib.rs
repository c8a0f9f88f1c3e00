//! The articulated figure of the paper's §3.1: 13 rigid segments and 31 DOFs (root 6, spine 2,
//! neck 3, each clavicle 2, shoulder 3, elbow 1, hip 3, knee 1), parametrized by a person's
//! [`Dimensions`], with mass properties from de Leva (1996), collision and visual shapes, joint
//! limits, evaluation and foot markers, forward kinematics and analytic Jacobians.
//!
//! [`skeleton`] is the single statement of the joint axes, Euler orders and DOF names; every
//! other crate takes its conventions from there. Build a [`Figure`] from dimensions, then call
//! [`Figure::forward`] on a pose `q` ([`Q`]) for segment frames, markers and Jacobians.
//!
//! [`bounds`] states the resource bounds of the whole project and [`quote`] how input is quoted
//! in error messages; every crate takes both from here, as it takes its normal draws from
//! [`random`].

pub mod bounds;
mod dimensions;
mod error;
pub mod euler;
mod figure;
mod kinematics;
mod limits;
pub mod markers;
mod mass;
pub mod quote;
pub mod random;
mod shapes;
pub mod skeleton;
mod sole;

pub use bounds::OutOfBounds;
pub use dimensions::{Dimensions, Widths, DEFAULT_HEIGHT_M, DEFAULT_MASS_KG};
pub use error::{BodyError, FileError};
pub use figure::{collision_exempt, Figure, FigureFile};
pub use kinematics::{Frames, PointJacobian, SegmentVelocity, Q};
pub use limits::{JointLimits, LimitViolation};
pub use markers::Marker;
pub use mass::MassProperties;
pub use shapes::{Attached, CollisionShape, VisualShape};
pub use sole::{Sole, SOLE_SAMPLES};
pub use skeleton::{Axis, Segment, DOF_COUNT, DOF_NAMES, JOINT_DOF_COUNT, ROOT_DOF_COUNT, SEGMENT_COUNT};
