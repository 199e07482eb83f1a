//! Step 1, the trunk: from the root down to the first joint with three or more major
//! children (the leg hub: the spine and two legs of matched length), then up the spine
//! to the first with two or more (the arm hub, the chest: two arms and the head chain).
//! Without legs, the first branching joint is the chest of an upper-body skeleton.

use super::Body;
use crate::mocap::roles::names::Kind;
use glam::DVec3;

/// Minimum number of joints below a joint (itself included) for it to start a limb, the
/// spine or the head chain.
const MAJOR_DEPTH: usize = 3;

/// Two chains whose lengths are within this ratio are a left/right pair.
const MATCHED_PAIR: f64 = 0.75;

/// The trunk: where the legs and the spine part, and where the arms and head part.
pub(super) struct Trunk {
    pub(super) pelvis: Option<usize>,
    pub(super) legs: Option<(usize, [usize; 2])>,
    pub(super) arms: Option<ArmHub>,
}

/// The chest, the first joints of the two arms and of the head chain.
pub(super) struct ArmHub {
    pub(super) hub: usize,
    pub(super) arms: [usize; 2],
    pub(super) head: Option<usize>,
}

impl Body<'_> {
    /// Children that can start a limb, the spine or the head chain.
    fn majors(&self, j: usize) -> Vec<usize> {
        self.children[j].iter().copied().filter(|&c| self.depth[c] >= MAJOR_DEPTH && !self.is_helper(c)).collect()
    }

    /// Follows single major children from `start` to the first joint with two or more.
    fn first_branching(&self, start: usize) -> Option<(usize, Vec<usize>)> {
        let mut j = start;
        loop {
            let majors = self.majors(j);
            match majors.len() {
                0 => return None,
                1 => j = majors[0],
                _ => return Some((j, majors)),
            }
        }
    }

    pub(super) fn trunk(&self) -> Trunk {
        let Some((j, majors)) = self.first_branching(0) else {
            return Trunk { pelvis: self.named_pelvis(0), legs: None, arms: None };
        };
        match self.legs_at(j, &majors) {
            Some((spine, legs)) => {
                let arms = self.first_branching(spine).and_then(|(hub, m)| self.arms_at(hub, &m, Some(j)));
                let pelvis = self.named_pelvis(j).or(Some(j));
                Trunk { pelvis, legs: Some((j, legs)), arms }
            }
            // No legs below: an upper-body skeleton whose first branching is the chest.
            None => {
                Trunk { pelvis: self.named_pelvis(j).or(Some(0)), legs: None, arms: self.arms_at(j, &majors, None) }
            }
        }
    }

    /// At a leg hub: the spine (largest subtree) and the two legs (of the other majors,
    /// the two that reach lowest). `None` unless the two legs are a matched pair (chains
    /// of about the same length), which tells a leg hub from the chest of an upper-body
    /// skeleton (arm, arm, head); lengths, unlike directions, hold in every pose.
    fn legs_at(&self, hub: usize, majors: &[usize]) -> Option<(usize, [usize; 2])> {
        if majors.len() < 3 {
            return None;
        }
        let spine = *majors.iter().max_by_key(|&&c| (self.size[c], std::cmp::Reverse(c)))?;
        let up = (self.centroid(spine) - self.pos[hub]).normalize_or_zero();
        let lowest = |c: usize| {
            self.subtree(c).into_iter().map(|j| (self.pos[j] - self.pos[hub]).dot(up)).fold(f64::INFINITY, f64::min)
        };
        let mut others: Vec<(f64, usize)> = majors.iter().filter(|&&c| c != spine).map(|&c| (lowest(c), c)).collect();
        others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let (a, b) = (others[0].1, others[1].1);
        self.matched_pair(hub, a, b).then_some((spine, [a.min(b), a.max(b)]))
    }

    /// Whether the chains from `hub` through `a` and `b` have about the same length, as
    /// left and right limbs do.
    fn matched_pair(&self, hub: usize, a: usize, b: usize) -> bool {
        let (la, lb) = (self.chain_length(hub, a), self.chain_length(hub, b));
        la.min(lb) >= MATCHED_PAIR * la.max(lb) && la > self.eps
    }

    /// Length of the path from `hub` along the chain that starts at `start`.
    fn chain_length(&self, hub: usize, start: usize) -> f64 {
        let chain = self.chain(start);
        std::iter::once(hub)
            .chain(chain.iter().copied())
            .zip(chain.iter().copied())
            .map(|(a, b)| self.pos[a].distance(self.pos[b]))
            .sum()
    }

    /// At an arm hub: the two arms and the head chain. With three or more majors the head
    /// chain is the one pointing most upwards (from `leg_hub`, else +Y); with two, both are
    /// arms and the head is the deepest other child.
    fn arms_at(&self, hub: usize, majors: &[usize], leg_hub: Option<usize>) -> Option<ArmHub> {
        let up = leg_hub
            .map(|l| (self.pos[hub] - self.pos[l]).normalize_or_zero())
            .filter(|u| *u != DVec3::ZERO)
            .unwrap_or(DVec3::Y);
        let upness = |c: usize| (self.centroid(c) - self.pos[hub]).normalize_or_zero().dot(up);
        let head = match majors.len() {
            0 | 1 => return None,
            2 => self.children[hub]
                .iter()
                .copied()
                .filter(|c| !majors.contains(c) && !self.is_helper(*c))
                .max_by_key(|&c| (self.depth[c], std::cmp::Reverse(c))),
            _ => majors.iter().copied().max_by(|&a, &b| upness(a).total_cmp(&upness(b)).then(b.cmp(&a))),
        };
        let rest: Vec<usize> = majors.iter().copied().filter(|&c| Some(c) != head).collect();
        let arms = self.farthest_pair(&rest)?;
        Some(ArmHub { hub, arms, head })
    }

    /// The two of `candidates` whose subtrees lie farthest apart.
    fn farthest_pair(&self, candidates: &[usize]) -> Option<[usize; 2]> {
        let mut best: Option<(f64, [usize; 2])> = None;
        for (i, &a) in candidates.iter().enumerate() {
            for &b in &candidates[i + 1..] {
                let d = self.centroid(a).distance(self.centroid(b));
                if best.is_none_or(|(bd, _)| d > bd) {
                    best = Some((d, [a, b]));
                }
            }
        }
        best.map(|(_, pair)| pair)
    }

    /// The joint from the root down to `hub` (inclusive) best named as the pelvis:
    /// `pelvis` before `hips`/`hip`.
    fn named_pelvis(&self, hub: usize) -> Option<usize> {
        let path = self.path_from_root(hub);
        let rank = |j: usize| match self.hints[j].kind {
            Kind::Pelvis if self.skeleton.joints[j].name.to_ascii_lowercase().contains("pelvis") => 2,
            Kind::Pelvis => 1,
            _ => 0,
        };
        path.into_iter().filter(|&j| rank(j) > 0).max_by_key(|&j| (rank(j), j))
    }
}
