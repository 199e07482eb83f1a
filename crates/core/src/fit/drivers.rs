//! Which controller drives each joint (beyond the paper, which drives seven hinges;
//! docs/fitting.md step 2): the leg chain from that side's hip, or its knee for the shin,
//! foot and toes; the arm chain from that side's shoulder; the pelvis, spine, neck, head
//! and the root from the pelvis.
//! A joint without a role takes its nearest ancestor's (fingers follow the wrist, the
//! constant `LHipJoint` between pelvis and thigh follows the pelvis).

use crate::mocap::roles::{Role, RoleMap};
use crate::mocap::Skeleton;

/// The humanoid controller that drives joints of `role`.
pub fn controller_of_role(role: Role) -> &'static str {
    use Role::*;
    match role {
        HipL => "hip_l",
        HipR => "hip_r",
        KneeL | AnkleL | ToeL => "knee_l",
        KneeR | AnkleR | ToeR => "knee_r",
        ClavicleL | ShoulderL | ElbowL | WristL => "shoulder_l",
        ClavicleR | ShoulderR | ElbowR | WristR => "shoulder_r",
        Pelvis | Spine | Chest | Neck | Head => "pelvis",
    }
}

/// The driving controller's name for every joint, shape (n_joints,).
pub fn joint_drivers(skeleton: &Skeleton, roles: &RoleMap) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::with_capacity(skeleton.joints.len());
    for (j, joint) in skeleton.joints.iter().enumerate() {
        let driver = match (roles.role_of(j), joint.parent) {
            (Some(role), _) => controller_of_role(role),
            // Parents come first, so theirs is known.
            (None, Some(parent)) => out[parent],
            (None, None) => "pelvis",
        };
        out.push(driver);
    }
    out
}
