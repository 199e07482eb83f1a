//! The glTF writer. What a file holds:
//!
//! - one node per joint, named as the joint, children as in the skeleton, at its rest
//!   translation (the offset, metres) with no rotation: a BVH skeleton's rest pose;
//! - a skin over those nodes (in joint order) whose inverse bind matrices undo each
//!   joint's rest world translation, and a mesh node beside the root carrying the
//!   figure ([`super::mesh`]) skinned to it;
//! - one animation, sampled at every frame (frame f at f x frame time s, LINEAR): the
//!   rotation of every joint with rotation channels (unit quaternions, the sign of each
//!   chosen nearest the frame before, so interpolation takes the short way) and the
//!   translation of every joint with position channels (its offset with the channels'
//!   components replaced, as the forward kinematics does).
//!
//! Lengths are scaled to metres; axes stay as they are, since our BVH convention (Y up,
//! right-handed) is glTF's. Values are stored as f32, the only float glTF has.

use super::mesh::bone_mesh;
use crate::error::{Error, Result, Short};
use crate::mocap::kinematics::local_transform;
use crate::mocap::roles::assign_roles;
use crate::mocap::units::guess_length_unit;
use crate::mocap::{Channel, Motion};
use base64::Engine;
use glam::{DQuat, DVec3};
use gltf::json;
use json::validation::Checked::Valid;
use json::validation::USize64;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// The container of a glTF file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Binary glTF (`.glb`): the JSON and the buffer in one file.
    Binary,
    /// JSON (`.gltf`) with the buffer embedded as a base64 `data:` URI, so the take stays
    /// one file that is written (and replaced) at once.
    Embedded,
}

/// Largest buffer written, bytes: a GLB's whole length is a u32, so its buffer must stay
/// below 4 GiB (less room for the JSON); the same limit holds for `.gltf`.
pub const MAX_BUFFER_BYTES: u64 = u32::MAX as u64 - (64 << 20);

/// `metres` (metres per file unit) if it is finite and > 0.
pub fn check_metres(metres: f64) -> Result<f64> {
    if metres.is_finite() && metres > 0.0 {
        Ok(metres)
    } else {
        Err(Error::InvalidParameter {
            name: "metres per file unit".into(),
            value: metres,
            expected: "must be finite and > 0".into(),
        })
    }
}

/// Metres per file unit of `motion`: `given` (checked), or else the unit guessed from
/// its legs; fails when there is none to guess.
pub fn metres_per_unit(motion: &Motion, given: Option<f64>) -> Result<f64> {
    match given {
        Some(metres) => check_metres(metres),
        None => guess_length_unit(&motion.skeleton, &assign_roles(motion)).map(|u| u.metres).ok_or_else(|| {
            Error::Invalid(
                "the length unit cannot be guessed from the skeleton's legs (none found, or no known unit makes them \
                 an adult's): give the metres per file unit"
                    .into(),
            )
        }),
    }
}

/// The motion as a glTF file of `format`, lengths times `metres` (metres per file unit).
/// Fails on an invalid `metres` or a buffer over [`MAX_BUFFER_BYTES`].
pub fn write(motion: &Motion, metres: f64, format: Format) -> Result<Vec<u8>> {
    write_within(motion, metres, format, MAX_BUFFER_BYTES)
}

fn write_within(motion: &Motion, metres: f64, format: Format, limit: u64) -> Result<Vec<u8>> {
    let scale = check_metres(metres)?;
    let skeleton = &motion.skeleton;
    let joints = &skeleton.joints;
    let frames = motion.frames();
    let rotated: Vec<usize> =
        (0..joints.len()).filter(|&j| joints[j].channels.iter().any(|c| matches!(c, Channel::Rotation(_)))).collect();
    let moved: Vec<usize> =
        (0..joints.len()).filter(|&j| joints[j].channels.iter().any(|c| matches!(c, Channel::Position(_)))).collect();

    // The rest pose: offsets composed without rotation.
    let offsets: Vec<DVec3> = joints.iter().map(|j| DVec3::from_array(j.offset) * scale).collect();
    let mut rest: Vec<DVec3> = Vec::with_capacity(joints.len());
    for (j, joint) in joints.iter().enumerate() {
        rest.push(joint.parent.map_or(offsets[j], |p| rest[p] + offsets[j]));
    }
    if let Some(j) = rest.iter().position(|r| !r.as_vec3().is_finite()) {
        return Err(beyond_f32(&joints[j].name));
    }
    let mesh = bone_mesh(skeleton, &rest, scale);

    // Refused before the samples are made: the buffer's size follows from the counts.
    let animated = (frames > 0) as u64;
    let bytes = mesh.positions.len() as u64 * (12 + 12 + 8 + 16)
        + joints.len() as u64 * 64
        + animated * frames as u64 * (4 + 16 * rotated.len() as u64 + 12 * moved.len() as u64);
    if bytes > limit {
        return Err(Error::Invalid(format!(
            "the take's glTF buffer would be {bytes} bytes ({frames} frames of {} joints), more than glTF's limit of \
             {limit}: write a shorter take or fewer frames per second",
            joints.len()
        )));
    }

    let mut file = Builder { root: json::Root::default(), bin: Vec::with_capacity(bytes as usize) };
    file.root.asset.generator = Some(concat!("cpgmotion ", env!("CARGO_PKG_VERSION")).into());

    // Nodes: joints first (node j is joint j), then the mesh's.
    for (j, joint) in joints.iter().enumerate() {
        let children: Vec<json::Index<json::Node>> = skeleton.children(j).map(|c| json::Index::new(c as u32)).collect();
        file.root.nodes.push(json::Node {
            name: Some(joint.name.clone()),
            translation: Some(offsets[j].as_vec3().to_array()),
            children: (!children.is_empty()).then_some(children),
            ..Default::default()
        });
    }
    let joint_nodes: Vec<json::Index<json::Node>> = (0..joints.len()).map(|j| json::Index::new(j as u32)).collect();

    let matrices: Vec<f32> = rest
        .iter()
        .flat_map(|r| {
            let t = (-*r).as_vec3();
            [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, t.x, t.y, t.z, 1.0]
        })
        .collect();
    let inverse_bind = file.floats(&matrices, json::accessor::Type::Mat4, None, false);
    let skin = file.root.push(json::Skin {
        extensions: None,
        extras: Default::default(),
        inverse_bind_matrices: Some(inverse_bind),
        joints: joint_nodes,
        name: Some("skeleton".into()),
        skeleton: Some(json::Index::new(0)),
    });

    let positions: Vec<f32> = mesh.positions.iter().flatten().copied().collect();
    let normals: Vec<f32> = mesh.normals.iter().flatten().copied().collect();
    let position = file.floats(&positions, json::accessor::Type::Vec3, Some(json::buffer::Target::ArrayBuffer), true);
    let normal = file.floats(&normals, json::accessor::Type::Vec3, Some(json::buffer::Target::ArrayBuffer), false);
    let bound: Vec<u8> =
        mesh.joints.iter().flat_map(|&j| [j.to_le_bytes(), [0; 2], [0; 2], [0; 2]]).flatten().collect();
    let joint_ids = file.accessor(
        &bound,
        mesh.joints.len(),
        json::accessor::Type::Vec4,
        json::accessor::ComponentType::U16,
        Some(json::buffer::Target::ArrayBuffer),
        None,
    );
    let weights: Vec<f32> = mesh.joints.iter().flat_map(|_| [1.0, 0.0, 0.0, 0.0]).collect();
    let weight = file.floats(&weights, json::accessor::Type::Vec4, Some(json::buffer::Target::ArrayBuffer), false);
    let attributes = BTreeMap::from([
        (Valid(json::mesh::Semantic::Positions), position),
        (Valid(json::mesh::Semantic::Normals), normal),
        (Valid(json::mesh::Semantic::Joints(0)), joint_ids),
        (Valid(json::mesh::Semantic::Weights(0)), weight),
    ]);
    let figure = file.root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        name: Some("bones".into()),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: None,
            material: None,
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
    });
    let mesh_node = file.root.push(json::Node {
        name: Some("figure".into()),
        mesh: Some(figure),
        skin: Some(skin),
        ..Default::default()
    });
    let scene = file.root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: None,
        nodes: vec![json::Index::new(0), mesh_node],
    });
    file.root.scene = Some(scene);

    if frames > 0 {
        file.animation(motion, scale, &rotated, &moved)?;
    }

    // For `.gltf` an empty URI holds the place of the buffer's, spliced into the text
    // below rather than built as a string of the tree and serialised again. Names are
    // escaped in JSON, so the marker's unescaped quotes appear only in this field.
    let placeholder = (format == Format::Embedded).then(String::new);
    file.root.push(json::Buffer {
        byte_length: USize64::from(file.bin.len()),
        extensions: None,
        extras: Default::default(),
        name: None,
        uri: placeholder,
    });
    let text = json::serialize::to_string(&file.root).map_err(|e| Error::Invalid(format!("glTF JSON: {e}")))?;
    Ok(match format {
        Format::Binary => {
            let glb = gltf::binary::Glb {
                header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
                json: Cow::Owned(text.into_bytes()),
                bin: Some(Cow::Owned(file.bin)),
            };
            glb.to_vec().map_err(|e| Error::Invalid(format!("glTF binary: {e}")))?
        }
        Format::Embedded => {
            let marker = "\"uri\":\"\"";
            let at = text.find(marker).expect("the buffer's placeholder URI");
            let mut out = String::with_capacity(text.len() + file.bin.len().div_ceil(3) * 4 + 64);
            out.push_str(&text[..at]);
            out.push_str("\"uri\":\"data:application/octet-stream;base64,");
            base64::engine::general_purpose::STANDARD.encode_string(&file.bin, &mut out);
            out.push('"');
            out.push_str(&text[at + marker.len()..]);
            out.into_bytes()
        }
    })
}

/// A glTF tree and its one buffer, filled accessor by accessor.
struct Builder {
    root: json::Root,
    bin: Vec<u8>,
}

impl Builder {
    /// An accessor of `values` (f32, `kind` components each); `bounds` gives it its min
    /// and max (which positions and animation inputs must have).
    fn floats(
        &mut self,
        values: &[f32],
        kind: json::accessor::Type,
        target: Option<json::buffer::Target>,
        bounds: bool,
    ) -> json::Index<json::Accessor> {
        let width = kind.multiplicity();
        let offset = self.bin.len();
        self.bin.reserve(4 * values.len());
        for v in values {
            self.bin.extend_from_slice(&v.to_le_bytes());
        }
        let bounds = bounds.then(|| min_max(values, width));
        self.view(offset, values.len() / width, kind, json::accessor::ComponentType::F32, target, bounds)
    }

    /// An accessor of `count` elements in `bytes`, in a buffer view of its own.
    fn accessor(
        &mut self,
        bytes: &[u8],
        count: usize,
        kind: json::accessor::Type,
        component: json::accessor::ComponentType,
        target: Option<json::buffer::Target>,
        bounds: Option<(json::Value, json::Value)>,
    ) -> json::Index<json::Accessor> {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.view(offset, count, kind, component, target, bounds)
    }

    /// The accessor of `count` elements written to the buffer from byte `offset` on, in a
    /// buffer view of its own.
    fn view(
        &mut self,
        offset: usize,
        count: usize,
        kind: json::accessor::Type,
        component: json::accessor::ComponentType,
        target: Option<json::buffer::Target>,
        bounds: Option<(json::Value, json::Value)>,
    ) -> json::Index<json::Accessor> {
        let length = self.bin.len() - offset;
        // Every accessor starts on 4 bytes, as glTF requires of vertex attributes.
        self.bin.resize(self.bin.len().next_multiple_of(4), 0);
        let view = self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(length),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            extensions: None,
            extras: Default::default(),
            name: None,
            target: target.map(Valid),
        });
        let (min, max) = bounds.unzip();
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(kind),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// The motion's animation: times, then each joint's rotations and translations.
    /// Fails if a time or a translation is beyond f32's range.
    fn animation(&mut self, motion: &Motion, scale: f64, rotated: &[usize], moved: &[usize]) -> Result<()> {
        let skeleton = &motion.skeleton;
        let starts = skeleton.channel_starts();
        let frames = motion.frames();
        let times: Vec<f32> = (0..frames).map(|f| (f as f64 * motion.frame_time) as f32).collect();
        if !times[frames - 1].is_finite() {
            return Err(Error::Invalid(format!(
                "a take of {frames} frames {} s apart lasts beyond what glTF's f32 times hold",
                Short(motion.frame_time)
            )));
        }
        let mut rotations = vec![Vec::with_capacity(frames * 4); skeleton.joints.len()];
        let mut translations = vec![Vec::with_capacity(frames * 3); skeleton.joints.len()];
        let mut previous = vec![DQuat::IDENTITY; skeleton.joints.len()];
        let mut track = vec![(false, false); skeleton.joints.len()];
        rotated.iter().for_each(|&j| track[j].0 = true);
        moved.iter().for_each(|&j| track[j].1 = true);
        for f in 0..frames {
            let row = motion.frame(f);
            for (j, &(rotates, moves)) in track.iter().enumerate() {
                if !(rotates || moves) {
                    continue;
                }
                let (t, q) =
                    local_transform(skeleton, j, &row[starts[j]..starts[j] + skeleton.joints[j].channels.len()]);
                if rotates {
                    let q = q.normalize();
                    let q = if q.dot(previous[j]) < 0.0 { -q } else { q };
                    previous[j] = q;
                    rotations[j].extend_from_slice(&q.as_quat().to_array());
                }
                if moves {
                    let t = (t * scale).as_vec3();
                    if !t.is_finite() {
                        return Err(beyond_f32(&skeleton.joints[j].name));
                    }
                    translations[j].extend_from_slice(&t.to_array());
                }
            }
        }
        let input = self.floats(&times, json::accessor::Type::Scalar, None, true);
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        let tracks =
            rotated
                .iter()
                .map(|&j| (j, json::animation::Property::Rotation, &rotations[j], json::accessor::Type::Vec4))
                .chain(moved.iter().map(|&j| {
                    (j, json::animation::Property::Translation, &translations[j], json::accessor::Type::Vec3)
                }));
        for (j, property, values, kind) in tracks {
            let output = self.floats(values, kind, None, false);
            channels.push(json::animation::Channel {
                sampler: json::Index::new(samplers.len() as u32),
                target: json::animation::Target {
                    extensions: None,
                    extras: Default::default(),
                    node: json::Index::new(j as u32),
                    path: Valid(property),
                },
                extensions: None,
                extras: Default::default(),
            });
            samplers.push(json::animation::Sampler {
                extensions: None,
                extras: Default::default(),
                input,
                interpolation: Valid(json::animation::Interpolation::Linear),
                output,
            });
        }
        self.root.push(json::Animation {
            extensions: None,
            extras: Default::default(),
            channels,
            name: Some("take".into()),
            samplers,
        });
        Ok(())
    }
}

/// The refusal of a joint placed beyond f32's range (about 3e38 m), glTF's only float.
fn beyond_f32(joint: &str) -> Error {
    Error::Invalid(format!("joint {joint} lies beyond the range of glTF's f32 numbers (in metres)"))
}

/// Per component, the least and the greatest of `values` (`width` components each).
fn min_max(values: &[f32], width: usize) -> (json::Value, json::Value) {
    let mut min = vec![f32::INFINITY; width];
    let mut max = vec![f32::NEG_INFINITY; width];
    for chunk in values.chunks_exact(width) {
        for (k, &v) in chunk.iter().enumerate() {
            min[k] = min[k].min(v);
            max[k] = max[k].max(v);
        }
    }
    (json::Value::from(min), json::Value::from(max))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mocap::synthetic_walk::{synthetic_walk, WalkOptions};

    #[test]
    fn a_buffer_over_the_limit_is_refused_before_it_is_built() {
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        let size = write(&walk, 1.0, Format::Binary).unwrap().len() as u64;
        let e = write_within(&walk, 1.0, Format::Binary, size / 2).unwrap_err().to_string();
        assert!(
            e.starts_with("the take's glTF buffer would be ") && e.contains("limit of") && !e.contains('\n'),
            "{e}"
        );
        assert!(write_within(&walk, 1.0, Format::Embedded, size).is_ok());
    }

    #[test]
    fn lengths_and_times_beyond_f32_are_refused() {
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        let mut far = walk.clone();
        far.skeleton.joints[3].offset[0] = 1e300;
        let e = write(&far, 1.0, Format::Binary).unwrap_err().to_string();
        assert!(e.contains(&format!("joint {} lies beyond", walk.skeleton.joints[3].name)), "{e}");
        let mut slow = walk.clone();
        slow.frame_time = 1e300;
        let e = write(&slow, 1.0, Format::Binary).unwrap_err().to_string();
        assert!(e.contains("beyond what glTF's f32 times hold"), "{e}");
        let mut moved = walk.clone();
        moved.values[0] = 1e300;
        assert!(write(&moved, 1.0, Format::Binary).unwrap_err().to_string().contains("lies beyond"));
    }
}
