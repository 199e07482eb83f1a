//! cpgmotion-core: the single source of truth for cpgmotion's motion.
//!
//! Pure Rust with no operating-system dependency (it builds for
//! `wasm32-unknown-unknown`); the Python and browser fronts are thin bindings over it.
//! See the repository's ARCHITECTURE.md for the map of the modules and the determinism
//! rules.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod conversion;
pub mod cpg;
pub mod error;
pub mod fit;
pub mod front;
pub mod math;
pub mod mocap;
pub mod model;
pub mod player;
pub mod random;
pub mod signals;

pub use error::{Error, ErrorKind, Result};
