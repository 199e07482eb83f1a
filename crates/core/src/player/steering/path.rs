//! Following a polyline of ground points: the nearest point of the path tracked along it,
//! the path's curvature fed forward and the lateral and heading errors fed back.
//!
//! With the path's heading theta(s) at arc length s, its curvature is taken over a window
//! of +/- h (0.15 of the stride): kappa(s) = wrap(theta(s + h) - theta(s - h)) / 2h,
//! exact on an arc and a corner turned over 2h. The commanded curvature is
//!
//! ```text
//! kappa_c = kappa(s + v T) - (2 / L) wrap(psi + atan(y / 2L))
//! ```
//!
//! with y the signed lateral error, psi the course's error against the path's heading,
//! T the yaw shaper's lag and L half the stride: linearised, y'' + (2/L) y' + y / L^2 = 0
//! in distance travelled (critically damped over L), and the intercept of a far path at
//! most 90 degrees. An open path goes on along its last segment (and before its first).

use super::wrap;
use crate::math;

/// Control ticks between looks for the largest curvature ahead (0.1 s at 60 Hz: the
/// speed's own filter takes 0.18 s a stage, and the look reaches 1.5 s ahead).
pub const AHEAD_TICKS: u32 = 6;

/// One segment of a path: everything a tick reads of it, side by side (the follower's
/// work per tick is a few of them, and one record each is one cache line).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    /// Its first point (x, z), file units.
    from: [f64; 2],
    /// Its unit direction (x, z).
    direction: [f64; 2],
    /// Its heading, rad (from +Z toward +X).
    heading: f64,
    /// Arc length at its start and its length, file units.
    start: f64,
    length: f64,
}

/// The path as followed: its segments and where along it the character is.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFollower {
    segments: Vec<Segment>,
    looped: bool,
    /// The path's length, file units.
    total: f64,
    /// The largest curvature ahead (see [`steer`](Self::steer)) and the ticks until it is
    /// looked for again.
    ahead: (f64, u32),
    /// The segment the character is nearest.
    segment: usize,
    /// Arc length of the character's nearest point (beyond the ends of an open path on its
    /// first and last segments' lines).
    s: f64,
}

impl PathFollower {
    /// The path through `points` (at least 2, consecutive ones distinct: see
    /// [`super::super::controls::path_points`]), closed when `looped` (a last point equal
    /// to the first is then dropped: the loop closes there anyway).
    pub fn new(mut points: Vec<[f64; 2]>, looped: bool) -> PathFollower {
        if looped && points.len() > 2 && points.first() == points.last() {
            points.pop();
        }
        let n = points.len();
        let count = if looped { n } else { n - 1 };
        let mut segments = Vec::with_capacity(count);
        let mut total = 0.0;
        for i in 0..count {
            let (a, b) = (points[i], points[(i + 1) % n]);
            let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
            let length = (dx * dx + dz * dz).sqrt();
            segments.push(Segment {
                from: a,
                direction: [dx / length, dz / length],
                heading: math::atan2(dx, dz),
                start: total,
                length,
            });
            total += length;
        }
        PathFollower { segments, looped, total, ahead: (0.0, 0), segment: 0, s: 0.0 }
    }

    fn segments(&self) -> usize {
        self.segments.len()
    }

    /// The nearest point of segment `i` to `p`: (squared distance, arc length). An open
    /// path's first and last segments go on beyond its ends.
    fn project(&self, i: usize, p: [f64; 2]) -> (f64, f64) {
        let g = &self.segments[i];
        let t = (p[0] - g.from[0]) * g.direction[0] + (p[1] - g.from[1]) * g.direction[1];
        let lo = if !self.looped && i == 0 { f64::NEG_INFINITY } else { 0.0 };
        let hi = if !self.looped && i + 1 == self.segments() { f64::INFINITY } else { g.length };
        let t = t.clamp(lo, hi);
        let (ex, ez) = (g.from[0] + t * g.direction[0] - p[0], g.from[1] + t * g.direction[1] - p[1]);
        (ex * ex + ez * ez, g.start + t)
    }

    /// Puts the character at the nearest point of the whole path to `p`.
    pub fn locate(&mut self, p: [f64; 2]) {
        let mut best = (f64::INFINITY, 0, 0.0);
        for i in 0..self.segments() {
            let (d, s) = self.project(i, p);
            if d < best.0 {
                best = (d, i, s);
            }
        }
        (self.segment, self.s) = (best.1, best.2);
    }

    /// Moves the nearest point on from the last one: the nearest over the previous
    /// segment and those starting within `window` ahead of it (a path that comes back
    /// near itself is not jumped along).
    fn track(&mut self, p: [f64; 2], window: f64) {
        let m = self.segments();
        let start = if self.looped { (self.segment + m - 1) % m } else { self.segment.saturating_sub(1) };
        let mut here = self.s - self.segments[start].start;
        if self.looped {
            here = here.rem_euclid(self.total);
        }
        let mut best = (f64::INFINITY, self.segment, self.s);
        let (mut i, mut ahead) = (start, 0.0);
        for _ in 0..m {
            let (d, s) = self.project(i, p);
            if d < best.0 {
                best = (d, i, s);
            }
            ahead += self.segments[i].length;
            i += 1;
            if i == m {
                if !self.looped {
                    break;
                }
                i = 0;
            }
            if ahead > here + window {
                break;
            }
        }
        (self.segment, self.s) = (best.1, best.2);
    }

    /// The path's heading at arc length `s`, rad: an open path's first or last segment's
    /// beyond its ends; a loop's taken round.
    fn heading(&self, s: f64) -> f64 {
        let s = if self.looped { s.rem_euclid(self.total) } else { s };
        let i = self.segments[1..].partition_point(|g| g.start <= s);
        self.segments[i].heading
    }

    /// The path's curvature at arc length `s` over +/- `h`, 1/file unit (positive: the
    /// heading grows).
    fn curvature(&self, s: f64, h: f64) -> f64 {
        wrap(self.heading(s + h) - self.heading(s - h)) / (2.0 * h)
    }

    /// One tick at ground position `p` with course `course` (rad), the gait's `stride`
    /// (file units per cycle), forward speed `v` (file units/s) and the yaw shaper's lag
    /// `lag` (s): the curvature to steer (1/file unit) and the largest curvature within the
    /// next 1.5 s of travel (which sets the speed a bend allows; looked for every
    /// [`AHEAD_TICKS`] ticks, sampled every h: a corner's window of 2h holds a sample).
    pub fn steer(&mut self, p: [f64; 2], course: f64, stride: f64, v: f64, lag: f64) -> (f64, f64) {
        let (look, h) = (0.5 * stride, 0.15 * stride);
        self.track(p, stride.max(2.0 * v.abs() * lag));
        let g = self.segments[self.segment];
        let (theta, [sin, cos]) = (g.heading, g.direction);
        // Nearest point of the path, and the lateral error along its normal (cos, -sin):
        // the side a positive curvature turns toward.
        let along = self.s - g.start;
        let (qx, qz) = (g.from[0] + along * sin, g.from[1] + along * cos);
        let y = (p[0] - qx) * cos - (p[1] - qz) * sin;
        let psi = wrap(course - theta);
        let feed = self.curvature(self.s + v.abs() * lag, h);
        let command = feed - (2.0 / look) * wrap(psi + math::atan2(y, 2.0 * look));
        if self.ahead.1 == 0 {
            let preview = 1.5 * v.abs() + h;
            let samples = (preview / h).ceil() as usize;
            let cap = (0..=samples).map(|k| self.curvature(self.s + k as f64 * h, h).abs()).fold(0.0, f64::max);
            self.ahead = (cap, AHEAD_TICKS);
        }
        self.ahead.1 -= 1;
        (command, self.ahead.0)
    }
}
