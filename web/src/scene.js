// The 3D view: renderer, camera (orbit with the mouse), lights and floor, and the
// figures placed side by side at a common scale (characters shown about 1.7 m tall).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

/** Height the figures are drawn at, m. */
const SHOWN_HEIGHT = 1.7;

export class Stage {
  /** @param {HTMLCanvasElement} canvas  @param {object} options {keepBuffer: for screenshots} */
  constructor(canvas, { keepBuffer = false } = {}) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: keepBuffer });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef0f3);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 2.0);
    sun.position.set(3, 6, 4);
    this.scene.add(sun);
    this.floor = new THREE.GridHelper(6, 12, 0x6a7a8c, 0xa9b3bf);
    this.scene.add(this.floor);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
    this.camera.position.set(3.4, 1.7, 3.4);
    this.orbit = new OrbitControls(this.camera, canvas);
    this.orbit.target.set(0, 0.9, 0);
    this.orbit.update();
    this.figures = [];
    this.followed = null; // [x, z] in metres the camera follows (figures not in place)
    this.resize();
    new ResizeObserver(() => this.resize()).observe(canvas);
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.canvas;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  /**
   * Shows `figures` (Figure objects, [generated, captured?]) side by side, scaled from
   * `height` file units to SHOWN_HEIGHT, `ground` (file units, the lowest joint's
   * height at the start) on the floor; replaces the figures shown before.
   */
  show(figures, { height, ground }) {
    for (const f of this.figures) f.dispose();
    this.figures = figures;
    this.scale = SHOWN_HEIGHT / height;
    const gap = figures.length > 1 ? 0.6 : 0;
    figures.forEach((f, i) => {
      f.group.scale.setScalar(this.scale);
      f.group.position.set(i === 0 ? gap : -gap, -ground * this.scale, 0);
      this.scene.add(f.group);
    });
  }

  /** Keeps the camera on the first figure's root when the figures walk through the scene. */
  follow(root, inPlace) {
    const next = inPlace ? [0, 0] : [root[0] * this.scale, root[2] * this.scale];
    const last = this.followed ?? next;
    const delta = new THREE.Vector3(next[0] - last[0], 0, next[1] - last[1]);
    this.camera.position.add(delta);
    this.orbit.target.add(delta);
    this.floor.position.set(Math.round(next[0] / 0.5) * 0.5, 0, Math.round(next[1] / 0.5) * 0.5);
    this.followed = next;
  }

  render() {
    this.orbit.update();
    this.renderer.render(this.scene, this.camera);
  }
}
