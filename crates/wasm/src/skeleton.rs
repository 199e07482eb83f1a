//! A skeleton's joints as flat JS arrays (shared by `Clip` and `Model`).

use cpgmotion_core::Skeleton;

/// Joint names, in file order.
pub fn joint_names(skeleton: &Skeleton) -> Vec<String> {
    skeleton.joints.iter().map(|j| j.name.clone()).collect()
}

/// Parent index of each joint, -1 for the root.
pub fn parents(skeleton: &Skeleton) -> Vec<i32> {
    skeleton.joints.iter().map(|j| j.parent.map_or(-1, |p| p as i32)).collect()
}

/// Each joint's offset from its parent, shape (n_joints * 3), file units.
pub fn offsets(skeleton: &Skeleton) -> Vec<f64> {
    skeleton.joints.iter().flat_map(|j| j.offset).collect()
}
