//! BVH: our reader and writer (no maintained library reads real files correctly and
//! safely enough; see docs/mocap.md for the quirks handled).

pub mod read;
pub mod write;

pub use read::{read, read_from, Limits};
pub use write::{write, Writer};
