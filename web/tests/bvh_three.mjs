// Reads a BVH file with three.js' BVHLoader and prints, as JSON, what it understood:
// bone names, parent of each, the clip's frame count and duration, and the world
// position of every bone in one frame (three.js' own forward kinematics).
// Usage: node bvh_three.mjs FILE.bvh FRAME
import { readFile } from "node:fs/promises";
import process from "node:process";
import { AnimationMixer, Vector3 } from "three";
import { BVHLoader } from "three/addons/loaders/BVHLoader.js";

const [path, frameArg] = process.argv.slice(2);
const text = await readFile(path, "utf8");
const { skeleton, clip } = new BVHLoader().parse(text);
const frame = Number(frameArg);
const times = clip.tracks[0].times;
const root = skeleton.bones[0];
const mixer = new AnimationMixer(root);
mixer.clipAction(clip).play();
mixer.setTime(times[frame]);
root.updateMatrixWorld(true);
const bones = skeleton.bones.filter((b) => !b.name.startsWith("ENDSITE"));
console.log(
  JSON.stringify({
    names: bones.map((b) => b.name),
    parents: bones.map((b) => (b.parent && b.parent.isBone ? b.parent.name : null)),
    frames: times.length,
    duration: clip.duration,
    positions: bones.map((b) => b.getWorldPosition(new Vector3()).toArray()),
  }),
);
