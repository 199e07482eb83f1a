//! Bounds on what a motion-capture file may ask for, shared by every reader: beyond
//! them a file is refused with an error instead of exhausting memory or the stack.

/// Largest file a front reads (a clip, an ASF or AMC file, a model), bytes: 512 MiB,
/// about 20 times the largest CMU conversion. Checked before any byte is read.
pub const MAX_FILE_BYTES: u64 = 512 << 20;

/// Longest line a streaming reader holds, bytes: 16 MiB (a frame of 10,000 joints of
/// six channels at 20 characters a value is 1.2 MB). Memory for a clip is its values,
/// not its text.
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// Words a BVH hierarchy may have per joint allowed ([`Limits::max_joints`]): a joint
/// with a name of a few words, six channels and an End Site has about 25.
pub const HEADER_WORDS_PER_JOINT: usize = 64;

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
