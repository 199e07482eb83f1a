// A character drawn with three.js: a bone hierarchy built from the skeleton (joint
// names, parents, offsets in file units), each bone a capsule from its joint to its
// child, posed from the core's local rotations and root position. three.js only
// composes the transforms for drawing; the motion itself is the core's.
import * as THREE from "three";

const UNIT_CYLINDER = new THREE.CylinderGeometry(1, 1, 1, 8, 1).translate(0, 0.5, 0);
const UNIT_SPHERE = new THREE.SphereGeometry(1, 12, 8);
const UP = new THREE.Vector3(0, 1, 0);

/** Height and lowest point (y) of a pose, file units, from its joints' world positions (n_joints * 3). */
export function poseExtent(worldPositions) {
  let low = Infinity;
  let high = -Infinity;
  for (let j = 1; j < worldPositions.length; j += 3) {
    low = Math.min(low, worldPositions[j]);
    high = Math.max(high, worldPositions[j]);
  }
  return high > low ? { height: high - low, ground: low } : { height: 1, ground: 0 };
}

export class Figure {
  /**
   * @param {string[]} jointNames  the skeleton's joints, parents first
   * @param {Int32Array} parents   parent index of each joint, -1 for the root
   * @param {Float64Array} offsets (n_joints * 3) each joint's offset from its parent, file units
   * @param {object} look          {color, opacity, thickness (file units), travelJoint (index of
   *                               the joint the root position moves; the root by default)}
   */
  constructor(jointNames, parents, offsets, { color = 0xe07020, opacity = 1, thickness = 1, travelJoint } = {}) {
    this.group = new THREE.Group(); // placement in the scene: scale to metres, side offset
    this.bones = jointNames.map((name) => Object.assign(new THREE.Bone(), { name }));
    this.material = new THREE.MeshStandardMaterial({ color, roughness: 0.6, transparent: opacity < 1, opacity });
    this.shift = [0, 0]; // root x, z removed when drawn in place
    const dir = new THREE.Vector3();
    this.bones.forEach((bone, j) => {
      bone.position.fromArray(offsets, 3 * j);
      const p = parents[j];
      (p < 0 ? this.group : this.bones[p]).add(bone);
      const joint = new THREE.Mesh(UNIT_SPHERE, this.material);
      joint.scale.setScalar(thickness * 1.3);
      bone.add(joint);
      const length = bone.position.length();
      if (p >= 0 && length > 0) {
        // A capsule in the parent's frame, from the parent's joint to this one.
        const limb = new THREE.Mesh(UNIT_CYLINDER, this.material);
        limb.scale.set(thickness, length, thickness);
        limb.quaternion.setFromUnitVectors(UP, dir.copy(bone.position).divideScalar(length));
        this.bones[p].add(limb);
      }
    });
    this.root = this.bones[travelJoint ?? parents.findIndex((p) => p < 0)];
  }

  /**
   * Poses the figure: `rotations` (x y z w per joint, from index `at`), `root` (x y z
   * from index `rootAt`), file units; `inPlace` keeps the root over the figure's origin.
   */
  setPose(rotations, at, root, rootAt = 0, inPlace = true) {
    const bones = this.bones;
    for (let j = 0, k = at; j < bones.length; j += 1, k += 4) {
      bones[j].quaternion.set(rotations[k], rotations[k + 1], rotations[k + 2], rotations[k + 3]);
    }
    const [x, y, z] = [root[rootAt], root[rootAt + 1], root[rootAt + 2]];
    this.shift = inPlace ? [x, z] : [0, 0];
    this.root.position.set(x - this.shift[0], y, z - this.shift[1]);
  }

  /**
   * Adds a marker (a sphere of `radius` file units, its own colour) on each joint of
   * `joints` (indices), e.g. the ankles showing their contact state.
   */
  addMarkers(joints, radius) {
    this.markers = joints.map((j) => {
      const marker = new THREE.Mesh(UNIT_SPHERE, new THREE.MeshStandardMaterial({ roughness: 0.5 }));
      marker.scale.setScalar(radius);
      this.bones[j].add(marker);
      return marker;
    });
  }

  /** Colours marker k with `colors[k]` (hex numbers). */
  colorMarkers(colors) {
    this.markers?.forEach((marker, k) => marker.material.color.setHex(colors[k]));
  }

  /** A ground point of the scene (THREE.Vector3) in the core's frame: [x, z], file units. */
  groundToCore(point) {
    this.group.updateMatrixWorld(true);
    const v = point.clone().applyMatrix4(this.group.matrixWorld.clone().invert());
    return [v.x + this.shift[0], v.z + this.shift[1]];
  }

  /** The scene point (THREE.Vector3) of a point of the core's frame (x, y, z, file units), as drawn now. */
  coreToScene([x, y, z]) {
    this.group.updateMatrixWorld(true);
    return new THREE.Vector3(x - this.shift[0], y, z - this.shift[1]).applyMatrix4(this.group.matrixWorld);
  }

  /** The drawn joints' positions in the core's frame (file units, the in-place shift undone), (n_joints * 3). */
  drawnPositions() {
    this.group.updateMatrixWorld(true);
    const toFigure = this.group.matrixWorld.clone().invert();
    const v = new THREE.Vector3();
    return this.bones.flatMap((bone) => {
      v.setFromMatrixPosition(bone.matrixWorld).applyMatrix4(toFigure);
      return [v.x + this.shift[0], v.y, v.z + this.shift[1]];
    });
  }

  dispose() {
    this.group.removeFromParent();
    this.material.dispose();
    for (const marker of this.markers ?? []) marker.material.dispose();
  }
}
