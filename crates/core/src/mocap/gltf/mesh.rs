//! The figure a viewer shows: one octahedron along each bone (from a joint to each child
//! and to its End Site), every vertex bound with weight 1 to the joint the bone hangs
//! from, in the rest pose (world positions, metres). Flat-shaded: each triangle has its
//! own three vertices and their face's normal.

use crate::mocap::Skeleton;
use glam::DVec3;

/// Where along a bone its widest ring sits, as a fraction of its length.
const RING_AT: f64 = 0.2;
/// The ring's radius, as a fraction of the bone's length, and at most, m.
const RADIUS: (f64, f64) = (0.1, 0.04);
/// A skeleton without a bone gets one of this length, m, up from its root, so that a
/// viewer still shows where it is.
const LONE_BONE: f64 = 0.1;

/// The figure's vertices: per vertex its position and normal and the joint it follows.
#[derive(Debug, Default)]
pub struct BoneMesh {
    /// Rest positions, m.
    pub positions: Vec<[f32; 3]>,
    /// Unit face normals.
    pub normals: Vec<[f32; 3]>,
    /// The joint each vertex is bound to (weight 1).
    pub joints: Vec<u16>,
}

/// The octahedra of `skeleton` in its rest pose: `rest` holds each joint's world
/// position, m, and `scale` is metres per file unit (for the End Sites).
pub fn bone_mesh(skeleton: &Skeleton, rest: &[DVec3], scale: f64) -> BoneMesh {
    let mut mesh = BoneMesh::default();
    for (j, joint) in skeleton.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            mesh.octahedron(rest[p], rest[j], p);
        }
        if let Some(end) = joint.end_site {
            mesh.octahedron(rest[j], rest[j] + DVec3::from_array(end) * scale, j);
        }
    }
    if mesh.positions.is_empty() {
        mesh.octahedron(rest[0], rest[0] + DVec3::Y * LONE_BONE, 0);
    }
    mesh
}

impl BoneMesh {
    /// Adds the octahedron from `start` to `end` bound to `joint`; nothing for a bone of
    /// zero length (a joint at its parent's place).
    fn octahedron(&mut self, start: DVec3, end: DVec3, joint: usize) {
        let axis = end - start;
        let length = axis.length();
        if length <= 1e-9 {
            return;
        }
        let along = axis / length;
        // Any unit vector across the bone, from the world axis least along it.
        let other = if along.x.abs() < 0.6 { DVec3::X } else { DVec3::Z };
        let u = along.cross(other).normalize();
        let v = along.cross(u);
        let radius = (RADIUS.0 * length).min(RADIUS.1);
        let centre = start + axis * RING_AT;
        let ring = [u, v, -u, -v].map(|d| centre + d * radius);
        for i in 0..4 {
            let (a, b) = (ring[i], ring[(i + 1) % 4]);
            // Counter-clockwise seen from outside: toward the end, then toward the start.
            self.triangle([end, a, b], joint);
            self.triangle([start, b, a], joint);
        }
    }

    fn triangle(&mut self, corners: [DVec3; 3], joint: usize) {
        let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize();
        for c in corners {
            self.positions.push(c.as_vec3().to_array());
            self.normals.push(normal.as_vec3().to_array());
            self.joints.push(joint as u16);
        }
    }
}
