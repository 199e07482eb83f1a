// The crowd mode: many characters of one player, each following its own looping path
// (a circle, an ellipse or a rounded rectangle of its own size), drawn side by side in a
// grid. Only the paths' layout is made here; the core follows them (Player.setPath).
import { Player } from "./core.js";
import { Figure } from "./skeleton.js";

/** The count control's bounds (characters). */
export const CROWD_MIN = 1;
export const CROWD_MAX = 200;

const SHAPES = ["circle", "ellipse", "rounded rectangle"];
/** Points per full turn of a curve (and per corner of a rectangle: a quarter of it). */
const POINTS_PER_TURN = 48;

/**
 * The points (x, z, file units) of a closed shape in its own frame: it starts at the
 * origin heading along +z and turns toward +x (`side` 1) or -x (`side` -1); sizes are
 * multiples of `unit` (the character's height, file units). The last point is not the
 * first again (the path is looped).
 */
export function shapePoints(shape, size, side, unit) {
  const points = [];
  const r = size * unit;
  if (shape === "circle" || shape === "ellipse") {
    // An ellipse 1.6 times longer than wide: its tightest bend (radius a^2/b = 0.625 r
    // across the ends) stays a gait's turn.
    const [a, b] = shape === "circle" ? [r, r] : [r, 1.6 * r];
    for (let k = 0; k < POINTS_PER_TURN; k += 1) {
      const t = (2 * Math.PI * k) / POINTS_PER_TURN;
      points.push(side * a * (1 - Math.cos(t)), b * Math.sin(t));
    }
    return points;
  }
  // A rounded rectangle 2r across and 3r along, corners of radius 0.6r (a gait's turn
  // for r of a character's height): from the middle of one long side, corner by corner.
  const rc = 0.6 * r;
  const [w, l] = [2 * r, 3 * r];
  const corners = [
    [rc, l / 2 - rc, Math.PI],
    [w - rc, l / 2 - rc, Math.PI / 2],
    [w - rc, -l / 2 + rc, 0],
    [rc, -l / 2 + rc, -Math.PI / 2],
  ];
  const quarter = POINTS_PER_TURN / 4;
  points.push(0, 0);
  for (const [cx, cz, from] of corners) {
    for (let k = 0; k <= quarter; k += 1) {
      const t = from - (Math.PI / 2) * (k / quarter);
      points.push(side * (cx + rc * Math.cos(t)), cz + rc * Math.sin(t));
    }
  }
  return points;
}

/**
 * The looping path of each of `count` characters: shapes and sizes in turn, each
 * starting where the character stands (`start`: x, z, file units) along its direction of
 * travel (`heading`, degrees from +z toward +x), sizes in multiples of `unit` (file
 * units). Returns [{shape, points: Float64Array (x, z pairs)}].
 */
export function crowdPaths(count, start, heading, unit) {
  const h = (heading * Math.PI) / 180;
  const [sin, cos] = [Math.sin(h), Math.cos(h)];
  return Array.from({ length: count }, (_, i) => {
    const shape = SHAPES[i % SHAPES.length];
    const size = 1 + 0.35 * (Math.floor(i / SHAPES.length) % 4); // 1 to 2.05 heights
    const side = Math.floor(i / 2) % 2 === 0 ? 1 : -1;
    const local = shapePoints(shape, size, side, unit);
    const points = new Float64Array(local.length);
    for (let k = 0; k < local.length; k += 2) {
      // The shape's frame turned to the heading: +z along the travel, +x to its left.
      const [x, z] = [local[k], local[k + 1]];
      points[k] = start[0] + x * cos + z * sin;
      points[k + 1] = start[1] - x * sin + z * cos;
    }
    return { shape, points };
  });
}

/** Distance (file units) from the ground point (x, z) to the closed polyline `points` (x, z pairs). */
export function distanceToLoop(points, x, z) {
  let best = Infinity;
  const n = points.length / 2;
  for (let k = 0; k < n; k += 1) {
    const [ax, az] = [points[2 * k], points[2 * k + 1]];
    const next = (k + 1) % n;
    const [bx, bz] = [points[2 * next], points[2 * next + 1]];
    const [dx, dz] = [bx - ax, bz - az];
    const length2 = dx * dx + dz * dz;
    const t = length2 > 0 ? Math.min(1, Math.max(0, ((x - ax) * dx + (z - az) * dz) / length2)) : 0;
    best = Math.min(best, Math.hypot(x - (ax + t * dx), z - (az + t * dz)));
  }
  return best;
}

/** A crowd: its own player of `count` characters on their looping paths, and their figures. */
export class Crowd {
  /**
   * @param {Model} model  the main model (the crowd plays it without a blend)
   * @param {object} options  count, seed, footLock (boolean), unit (a character's height,
   *   file units), look (the Figure options: color, thickness, travelJoint)
   */
  constructor(model, { count, seed, footLock, unit, look }) {
    if (!Number.isInteger(count) || count < CROWD_MIN || count > CROWD_MAX) {
      throw new Error(`crowd of ${count} characters (expected a whole number from ${CROWD_MIN} to ${CROWD_MAX})`);
    }
    this.player = new Player(model, null, count, seed);
    try {
      this.player.setFootLock(footLock);
      const start = this.player.rootPosition(0);
      this.paths = crowdPaths(count, [start[0], start[2]], this.player.heading(0), unit);
      this.paths.forEach(({ points }, ch) => this.player.setPath(ch, points, true));
    } catch (error) {
      this.player.free();
      throw error;
    }
    this.count = count;
    // Each path centred in its own cell, far enough apart that the largest shapes (6.6
    // heights long) do not meet: a cell's offset moves the core's position when drawn.
    const cell = 7 * unit;
    const columns = Math.ceil(Math.sqrt(count));
    this.cells = this.paths.map(({ points }, i) => {
      const centre = [0, 1].map((axis) => {
        const values = points.filter((_, k) => k % 2 === axis);
        return (Math.min(...values) + Math.max(...values)) / 2;
      });
      return [
        (i % columns) * cell - ((columns - 1) * cell) / 2 - centre[0],
        Math.floor(i / columns) * cell - ((Math.ceil(count / columns) - 1) * cell) / 2 - centre[1],
      ];
    });
    this.span = columns * cell;
    this.figures = this.cells.map(() => new Figure(model.jointNames(), model.parents(), model.offsets(), look));
  }

  /** Advances every character by `dt` s. */
  advance(dt) {
    this.player.advance(dt);
  }

  /** Poses every figure from the player (one copy of all rotations and roots). */
  pose() {
    const rotations = this.player.allRotations();
    const roots = this.player.allRootPositions();
    const perCharacter = rotations.length / this.count;
    this.figures.forEach((figure, ch) => figure.setPose(rotations, ch * perCharacter, roots, 3 * ch, false));
  }

  dispose() {
    for (const figure of this.figures) figure.dispose();
    this.player.free();
  }
}
