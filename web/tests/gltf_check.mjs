// Reads a glTF file (.glb or .gltf) with the Khronos glTF validator and three.js'
// GLTFLoader and prints, as JSON, what they found: the validator's counts and messages,
// the skinned mesh's bone names, the animation's frame count and duration, and the
// world position of every bone at one frame (three.js' own animation and kinematics).
// Usage: node gltf_check.mjs FILE FRAME
import { readFile } from "node:fs/promises";
import process from "node:process";
import validator from "gltf-validator";
import { AnimationMixer, Vector3 } from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

// three's FileLoader, which fetches a .gltf's data: URI, reports progress with the
// DOM's ProgressEvent, which Node lacks; a .glb needs no fetch.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};

const [path, frameArg] = process.argv.slice(2);
const bytes = await readFile(path);
const report = await validator.validateBytes(new Uint8Array(bytes), { uri: path, maxIssues: 100 });
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(data, "", resolve, reject));
const skinned = [];
gltf.scene.traverse((o) => o.isSkinnedMesh && skinned.push(o));
const bones = skinned.length ? skinned[0].skeleton.bones : [];
const clip = gltf.animations[0];
const times = clip ? clip.tracks[0].times : [];
if (clip) {
  const mixer = new AnimationMixer(gltf.scene);
  mixer.clipAction(clip).play();
  mixer.setTime(times[Number(frameArg)]);
}
gltf.scene.updateMatrixWorld(true);
console.log(
  JSON.stringify({
    validator: {
      errors: report.issues.numErrors,
      warnings: report.issues.numWarnings,
      messages: report.issues.messages.map((m) => `${m.severity} ${m.code} ${m.pointer ?? ""}: ${m.message}`),
    },
    skinnedMeshes: skinned.length,
    vertices: skinned.length ? skinned[0].geometry.attributes.position.count : 0,
    bones: bones.map((b) => b.name),
    animations: gltf.animations.length,
    frames: times.length,
    duration: clip ? clip.duration : 0,
    positions: bones.map((b) => b.getWorldPosition(new Vector3()).toArray()),
  }),
);
