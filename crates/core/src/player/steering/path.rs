//! Following a polyline of ground points: the nearest point of the path tracked along it,
//! the path's curvature fed forward and the lateral and heading errors fed back.
//!
//! With the path's heading theta(s) at arc length s, its curvature is taken over a window
//! of +/- h (0.15 of the stride): kappa(s) = wrap(theta(s + h) - theta(s - h)) / 2h,
//! exact on an arc and a corner turned over 2h. The commanded curvature is
//!
//!     kappa_c = kappa(s + v T) - (2 / L) wrap(psi + atan(y / 2L))
//!
//! with y the signed lateral error, psi the course's error against the path's heading,
//! T the yaw shaper's lag and L half the stride: linearised, y'' + (2/L) y' + y / L^2 = 0
//! in distance travelled (critically damped over L), and the intercept of a far path at
//! most 90 degrees. An open path goes on along its last segment (and before its first).

use super::wrap;
use crate::math;

/// The path as followed: its points, each segment's start arc length and heading, and
/// where along it the character is.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFollower {
    points: Vec<[f64; 2]>,
    looped: bool,
    /// Arc length at the start of each segment, and the total at the end, shape
    /// (segments + 1,), file units.
    lengths: Vec<f64>,
    /// Each segment's heading, rad (from +Z toward +X).
    headings: Vec<f64>,
    /// The segment the character is nearest.
    segment: usize,
    /// Arc length of the character's nearest point (beyond the ends of an open path on its
    /// first and last segments' lines).
    s: f64,
}

impl PathFollower {
    /// The path through `points` (at least 2, consecutive ones distinct: see
    /// [`super::super::controls::path_points`]), closed when `looped`.
    pub fn new(points: Vec<[f64; 2]>, looped: bool) -> PathFollower {
        let n = points.len();
        let segments = if looped { n } else { n - 1 };
        let mut lengths = Vec::with_capacity(segments + 1);
        let mut headings = Vec::with_capacity(segments);
        let mut total = 0.0;
        for i in 0..segments {
            let (a, b) = (points[i], points[(i + 1) % n]);
            let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
            lengths.push(total);
            headings.push(math::atan2(dx, dz));
            total += (dx * dx + dz * dz).sqrt();
        }
        lengths.push(total);
        PathFollower { points, looped, lengths, headings, segment: 0, s: 0.0 }
    }

    fn segments(&self) -> usize {
        self.headings.len()
    }

    fn total(&self) -> f64 {
        self.lengths[self.segments()]
    }

    /// The nearest point of segment `i` to `p`: (squared distance, arc length). An open
    /// path's first and last segments go on beyond its ends.
    fn project(&self, i: usize, p: [f64; 2]) -> (f64, f64) {
        let n = self.points.len();
        let (a, b) = (self.points[i], self.points[(i + 1) % n]);
        let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
        let length2 = dx * dx + dz * dz;
        let t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dz) / length2;
        let lo = if !self.looped && i == 0 { f64::NEG_INFINITY } else { 0.0 };
        let hi = if !self.looped && i + 1 == self.segments() { f64::INFINITY } else { 1.0 };
        let t = t.clamp(lo, hi);
        let (ex, ez) = (a[0] + t * dx - p[0], a[1] + t * dz - p[1]);
        (ex * ex + ez * ez, self.lengths[i] + t * length2.sqrt())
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
        let mut here = self.s - self.lengths[start];
        if self.looped {
            here = here.rem_euclid(self.total());
        }
        let mut best = (f64::INFINITY, self.segment, self.s);
        let (mut i, mut ahead) = (start, 0.0);
        for _ in 0..m {
            let (d, s) = self.project(i, p);
            if d < best.0 {
                best = (d, i, s);
            }
            ahead += self.lengths[i + 1] - self.lengths[i];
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
        let s = if self.looped { s.rem_euclid(self.total()) } else { s };
        let i = self.lengths[1..self.segments()].partition_point(|&start| start <= s);
        self.headings[i]
    }

    /// The path's curvature at arc length `s` over +/- `h`, 1/file unit (positive: the
    /// heading grows).
    fn curvature(&self, s: f64, h: f64) -> f64 {
        wrap(self.heading(s + h) - self.heading(s - h)) / (2.0 * h)
    }

    /// One tick at ground position `p` with course `course` (rad), the gait's `stride`
    /// (file units per cycle), forward speed `v` (file units/s) and the yaw shaper's lag
    /// `lag` (s): the curvature to steer (1/file unit) and the largest curvature within the
    /// next 1.5 s of travel (which sets the speed a bend allows).
    pub fn steer(&mut self, p: [f64; 2], course: f64, stride: f64, v: f64, lag: f64) -> (f64, f64) {
        let (look, h) = (0.5 * stride, 0.15 * stride);
        self.track(p, stride.max(2.0 * v.abs() * lag));
        let theta = self.headings[self.segment];
        let (sin, cos) = (math::sin(theta), math::cos(theta));
        // Nearest point of the path, and the lateral error along its normal (cos, -sin):
        // the side a positive curvature turns toward.
        let (start, i) = (self.points[self.segment], self.segment);
        let along = self.s - self.lengths[i];
        let (qx, qz) = (start[0] + along * sin, start[1] + along * cos);
        let y = (p[0] - qx) * cos - (p[1] - qz) * sin;
        let psi = wrap(course - theta);
        let feed = self.curvature(self.s + v.abs() * lag, h);
        let command = feed - (2.0 / look) * wrap(psi + math::atan2(y, 2.0 * look));
        let preview = 1.5 * v.abs() + h;
        let samples = (preview / (0.5 * h)).ceil() as usize;
        let cap = (0..=samples).map(|k| self.curvature(self.s + k as f64 * 0.5 * h, h).abs()).fold(0.0, f64::max);
        (command, cap)
    }
}
