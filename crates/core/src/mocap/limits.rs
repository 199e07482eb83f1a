//! Bounds on what a motion-capture file may ask for, shared by every reader: beyond
//! them a file is refused with an error instead of exhausting memory or the stack.

/// Bounds on what a file may ask for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Deepest nesting of joints (bones below the root).
    pub max_depth: usize,
    /// Most joints (bones).
    pub max_joints: usize,
    /// Most frames.
    pub max_frames: usize,
    /// Most channel values (frames x channels).
    pub max_values: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { max_depth: 256, max_joints: 10_000, max_frames: 10_000_000, max_values: 1 << 28 }
    }
}
