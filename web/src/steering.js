// Steering by keyboard: which key does what, and the steps it takes. The heading
// convention is the core's: degrees in the ground plane from +z toward +x, so a turn to
// the character's left raises the heading.

/** A turn key's change of the target heading, degrees. */
export const HEADING_STEP = 15;
/** A speed key's change of the speed factor. */
export const SPEED_STEP = 0.1;

/** Key (KeyboardEvent.key, any case) -> [what, direction]: turn +1 left / -1 right, speed +1 faster / -1 slower. */
const KEYS = {
  arrowleft: ["turn", 1],
  a: ["turn", 1],
  arrowright: ["turn", -1],
  d: ["turn", -1],
  arrowup: ["speed", 1],
  w: ["speed", 1],
  arrowdown: ["speed", -1],
  s: ["speed", -1],
};

/** What `key` steers ([what, direction]), or null for a key that steers nothing. */
export function steeringKey(key) {
  return KEYS[String(key).toLowerCase()] ?? null;
}

/** `degrees` wrapped into (-180, 180]. */
export function wrapDegrees(degrees) {
  const w = (((degrees + 180) % 360) + 360) % 360;
  return w === 0 ? 180 : w - 180;
}

/** The speed factor one step from `speed` in `direction` (+1/-1), kept in [lo, hi], on a grid of 0.01. */
export function steppedSpeed(speed, direction, [lo, hi]) {
  const next = Math.round((speed + direction * SPEED_STEP) * 100) / 100;
  return Math.min(hi, Math.max(lo, next));
}

/** Text of a foot's contact state. */
export const contactText = (planted) => (planted ? "planted" : "swinging");
