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

  /**
   * Shows a crowd's `figures`, figure i with its core position moved by `cells[i]` (x, z,
   * file units) so each walks in its own patch, scaled like show(); the camera looks down
   * on all of them (`span`: the crowd's width, file units).
   */
  showCrowd(figures, cells, { height, ground }, span) {
    this.show([], { height, ground });
    this.figures = figures;
    figures.forEach((f, i) => {
      f.group.scale.setScalar(this.scale);
      f.group.position.set(cells[i][0] * this.scale, -ground * this.scale, cells[i][1] * this.scale);
      this.scene.add(f.group);
    });
    const metres = Math.max(span * this.scale, 6);
    this.floor.scale.setScalar(metres / 6 + 1);
    this.floor.position.set(0, 0, 0);
    this.followed = null;
    this.orbit.target.set(0, 0, 0);
    this.camera.position.set(0.4 * metres, 0.6 * metres, 0.4 * metres);
    this.orbit.update();
  }

  /** Back to the single view's camera and floor after a crowd. */
  resetView() {
    this.floor.scale.setScalar(1);
    this.followed = null;
    this.camera.position.set(3.4, 1.7, 3.4);
    this.orbit.target.set(0, 0.9, 0);
    this.orbit.update();
  }

  /** The point of the floor (y = 0, THREE.Vector3) under the page point (clientX, clientY), or null. */
  groundAt(clientX, clientY) {
    const box = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(
      ((clientX - box.left) / box.width) * 2 - 1,
      -((clientY - box.top) / box.height) * 2 + 1,
    );
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const point = new THREE.Vector3();
    return ray.ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 1, 0), 0), point) ? point : null;
  }

  /** The page point (clientX, clientY) where the scene point `point` (THREE.Vector3) is drawn. */
  pageAt(point) {
    const box = this.canvas.getBoundingClientRect();
    const v = point.clone().project(this.camera);
    return [box.left + ((v.x + 1) / 2) * box.width, box.top + ((1 - v.y) / 2) * box.height];
  }

  /** Marks the floor at the scene point `point` (a walk's goal), or removes the mark (null). */
  markGoal(point) {
    if (!this.goal) {
      this.goal = new THREE.Mesh(
        new THREE.RingGeometry(0.12, 0.18, 24).rotateX(-Math.PI / 2),
        new THREE.MeshBasicMaterial({ color: 0x2a9d4a }),
      );
      this.scene.add(this.goal);
    }
    this.goal.visible = point !== null;
    if (point) this.goal.position.set(point.x, 0.005, point.z);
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
