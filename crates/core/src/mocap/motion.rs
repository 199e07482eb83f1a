//! The motion type every reader produces: a skeleton (joints, offsets, channels in file
//! order) and a frame-major table of channel values. Lengths are in the file's units,
//! angles in degrees, as in BVH.

use crate::error::{Error, Result, Short};

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// X.
    X,
    /// Y.
    Y,
    /// Z.
    Z,
}

impl Axis {
    /// Index 0, 1, 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The upper-case letter.
    pub fn letter(self) -> char {
        ['X', 'Y', 'Z'][self.index()]
    }
}

/// One animated degree of freedom of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Translation along an axis (file units).
    Position(Axis),
    /// Rotation about an axis (degrees).
    Rotation(Axis),
}

impl Channel {
    /// The BVH name, e.g. `Xposition`, `Zrotation`.
    pub fn bvh_name(self) -> String {
        match self {
            Channel::Position(a) => format!("{}position", a.letter()),
            Channel::Rotation(a) => format!("{}rotation", a.letter()),
        }
    }

    /// Parses a BVH channel name, in any case.
    pub fn parse_bvh(name: &str) -> Option<Channel> {
        let lower = name.to_ascii_lowercase();
        let axis = match lower.as_bytes().first()? {
            b'x' => Axis::X,
            b'y' => Axis::Y,
            b'z' => Axis::Z,
            _ => return None,
        };
        match &lower[1..] {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }
}

/// Why `name` cannot be a joint's name, or `None` if it can: the BVH writer puts a name
/// on its `ROOT`/`JOINT` line and the reader takes the words up to `{` joined by single
/// spaces, so a name must be non-empty, of at most [`MAX_JOINT_NAME_BYTES`], with no
/// control character (NUL, tab, newline...), no brace and no space at its ends or twice
/// in a row. Every reader refuses other names where they enter, so every take reads back.
pub fn joint_name_problem(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("a joint name is empty".into());
    }
    if name.len() > MAX_JOINT_NAME_BYTES {
        return Some(format!("a joint name of {} bytes (the limit is {MAX_JOINT_NAME_BYTES})", name.len()));
    }
    if let Some(c) = name.chars().find(|c| c.is_control() || matches!(c, '{' | '}')) {
        return Some(format!("joint name {:?} holds {:?}, which a BVH file cannot carry in a name", name, c));
    }
    if name.starts_with(' ') || name.ends_with(' ') || name.contains("  ") {
        return Some(format!("joint name {name:?} has a space at an end or two in a row (a BVH name cannot)"));
    }
    None
}

/// Longest joint name, bytes.
pub const MAX_JOINT_NAME_BYTES: usize = 256;

/// One joint of a skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name, unique in the skeleton.
    pub name: String,
    /// Index of the parent; `None` for the root. Parents come before children.
    pub parent: Option<usize>,
    /// Offset from the parent in its frame (file units).
    pub offset: [f64; 3],
    /// Animated channels, in file order (rotations apply in this order, intrinsically).
    pub channels: Vec<Channel>,
    /// Offset of the End Site, for a leaf that has one.
    pub end_site: Option<[f64; 3]>,
}

/// The joints of a motion, parents first.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// Joints; joint 0 is the root.
    pub joints: Vec<Joint>,
}

impl Skeleton {
    /// Total number of channels, the width of a frame.
    pub fn n_channels(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// Index of the first channel of each joint within a frame.
    pub fn channel_starts(&self) -> Vec<usize> {
        let mut start = 0;
        self.joints
            .iter()
            .map(|j| {
                let s = start;
                start += j.channels.len();
                s
            })
            .collect()
    }

    /// Index of the joint called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Children of joint `i`, in order.
    pub fn children(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints.iter().enumerate().filter(move |(_, j)| j.parent == Some(i)).map(|(c, _)| c)
    }
}

/// A captured motion: a skeleton and `frames` rows of channel values.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// The skeleton.
    pub skeleton: Skeleton,
    /// Seconds per frame.
    pub frame_time: f64,
    /// Channel values, frame-major: shape (frames, skeleton.n_channels()).
    pub values: Vec<f64>,
}

impl Motion {
    /// Checks that the table matches the skeleton and every value is finite.
    pub fn new(skeleton: Skeleton, frame_time: f64, values: Vec<f64>) -> Result<Motion> {
        let width = skeleton.n_channels();
        if !(frame_time.is_finite() && frame_time > 0.0) {
            return Err(Error::Invalid(format!("frame time {} must be finite and > 0", Short(frame_time))));
        }
        if width == 0 && !values.is_empty() || width > 0 && values.len() % width != 0 {
            return Err(Error::Invalid(format!("{} values do not fill frames of {width} channels", values.len())));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::Invalid(format!("value {i} is not finite")));
        }
        Ok(Motion { skeleton, frame_time, values })
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        match self.skeleton.n_channels() {
            0 => 0,
            w => self.values.len() / w,
        }
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time
    }

    /// The values of frame `f`, shape (n_channels,).
    pub fn frame(&self, f: usize) -> &[f64] {
        let w = self.skeleton.n_channels();
        &self.values[f * w..(f + 1) * w]
    }

    /// Frames `range` of the motion as a motion of its own (clamped to the clip).
    pub fn slice(&self, range: std::ops::Range<usize>) -> Motion {
        let w = self.skeleton.n_channels();
        let (a, b) = (range.start.min(self.frames()), range.end.min(self.frames()));
        Motion {
            skeleton: self.skeleton.clone(),
            frame_time: self.frame_time,
            values: self.values[a * w..b.max(a) * w].to_vec(),
        }
    }
}
