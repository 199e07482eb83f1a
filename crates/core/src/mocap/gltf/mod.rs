//! glTF 2.0 output: a motion as a skinned skeleton with its animation and a figure of one
//! octahedron per bone, as binary glTF (`.glb`) or as JSON with its buffer embedded
//! (`.gltf`). The file format is the `gltf-json` crate's (and `gltf`'s GLB container);
//! this module decides what goes in it. See docs/gltf.md.

mod mesh;
mod write;

pub use write::{check_metres, metres_per_unit, write, Format, MAX_BUFFER_BYTES};
