//! Motion capture in and out: the motion type, BVH reading and writing, glTF writing,
//! and forward kinematics.

pub mod asf_amc;
pub mod bvh;
pub mod gltf;
pub mod kinematics;
pub mod limits;
pub mod motion;
pub mod roles;
pub mod synthetic_walk;
pub mod units;

pub use kinematics::{all_world_positions, world_positions};
pub use limits::Limits;
pub use motion::{Axis, Channel, Joint, Motion, Skeleton};
