//! Step 4, the axis: the pelvis, the spine between it and the chest (the arm hub), the
//! neck and the head along the head chain (3ds Max Biped hangs the arms from the joint
//! named neck: then that is the neck, and the joint below it the chest).

use super::trunk::Trunk;
use super::Body;
use crate::mocap::roles::names::Kind;
use crate::mocap::roles::{Role, RoleMap};

impl Body<'_> {
    pub(super) fn put_axis(&self, map: &mut RoleMap, trunk: &Trunk) {
        let set = |map: &mut RoleMap, role: Role, joint: Option<usize>| {
            if let Some(j) = joint.filter(|&j| map.role_of(j).is_none()) {
                map.set(role, Some(j));
            }
        };
        set(map, Role::Pelvis, trunk.pelvis);
        let Some(arms) = &trunk.arms else { return };
        let spine = self.spine_path(arms.hub, trunk.pelvis);
        let head_chain = arms.head.map(|h| self.head_chain(h)).unwrap_or_default();
        let head = head_chain.last().copied();
        let mut neck = head_chain.first().copied().filter(|&n| Some(n) != head);
        let mut chest = Some(arms.hub);
        // 3ds Max Biped: the arms hang from the joint named neck, right below the head.
        if neck.is_none() && self.hints[arms.hub].kind == Kind::Neck && spine.len() >= 2 {
            neck = Some(arms.hub);
            chest = spine.last().copied();
        }
        set(map, Role::Spine, spine.first().copied().filter(|&s| Some(s) != chest));
        set(map, Role::Chest, chest);
        set(map, Role::Neck, neck);
        set(map, Role::Head, head);
    }

    /// Joints strictly between the pelvis (or, if the pelvis is not below it, the root)
    /// and the chest, from the bottom, helpers left out.
    fn spine_path(&self, chest: usize, pelvis: Option<usize>) -> Vec<usize> {
        let mut path = self.path_from_root(chest);
        path.pop();
        if let Some(i) = pelvis.and_then(|p| path.iter().position(|&j| j == p)) {
            path.drain(..=i);
        }
        path.retain(|&j| !self.is_helper(j));
        path
    }

    /// From the neck up to the head: to the joint named head, else to where the chain
    /// ends or branches (eyes, jaw).
    fn head_chain(&self, start: usize) -> Vec<usize> {
        let mut chain = vec![start];
        let mut j = start;
        loop {
            if self.hints[j].kind == Kind::Head {
                return chain;
            }
            let next: Vec<usize> = self.children[j].iter().copied().filter(|&c| !self.is_helper(c)).collect();
            if next.len() != 1 {
                break;
            }
            j = next[0];
            chain.push(j);
        }
        // No joint named head on the single path: look deeper for one before giving up.
        match self.subtree(start).into_iter().filter(|&k| self.hints[k].kind == Kind::Head).min() {
            Some(h) => self.path_from_root(h).into_iter().skip_while(|&k| k != start).collect(),
            None => chain,
        }
    }
}
