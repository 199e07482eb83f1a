//! Cycles of a clip: the period (autocorrelation with sub-frame refinement), the steady
//! cyclic segment, cycles cut at a consistent phase, the phase-normalised mean cycle and
//! the cycle-to-cycle variability of every channel, a periodicity score, and a verdict
//! with its reason.
//!
//! Signals are frame-major matrices, shape (frames, channels).

/// Thresholds of the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleOptions {
    /// Shortest period considered, s.
    pub min_period: f64,
    /// Longest period considered, s.
    pub max_period: f64,
    /// Fewest periods a steady segment must span to be cyclic.
    pub min_cycles: f64,
    /// Lowest periodicity (normalised autocorrelation at the period) that is cyclic.
    pub min_periodicity: f64,
    /// Smallest motion that counts: the largest channel's standard deviation, in the
    /// channels' units (rad for rotation vectors).
    pub min_motion: f64,
    /// Samples per cycle in the mean cycle.
    pub phase_samples: usize,
}

impl Default for CycleOptions {
    fn default() -> Self {
        CycleOptions {
            min_period: 0.3,
            max_period: 4.0,
            min_cycles: 1.5,
            min_periodicity: 0.7,
            min_motion: 3f64.to_radians(),
            phase_samples: 100,
        }
    }
}

/// The cycles found in a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Cycles {
    /// Period, s (sub-frame precision).
    pub period: f64,
    /// The steady segment, frames `start..end` of the signals.
    pub segment: std::ops::Range<usize>,
    /// Start of every whole cycle in the segment, fractional frames; cycle k runs from
    /// `starts[k]` to `starts[k + 1]`.
    pub starts: Vec<f64>,
    /// Normalised autocorrelation at the period over the segment, in [-1, 1].
    pub periodicity: f64,
    /// The verdict.
    pub cyclic: bool,
    /// Why: the figures behind the verdict.
    pub reason: String,
    /// Mean cycle, shape (phase_samples, channels): sample s is at phase s / phase_samples
    /// of the cycles cut at `starts`.
    pub mean_cycle: Vec<f64>,
    /// Cycle-to-cycle variability of each channel: the RMS over phases of the standard
    /// deviation across cycles (partial cycles at the segment's ends included), shape
    /// (channels,).
    pub variability: Vec<f64>,
}

/// A frame-major matrix view.
struct Matrix<'a> {
    values: &'a [f64],
    width: usize,
}

impl Matrix<'_> {
    fn rows(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }

    fn row(&self, t: usize) -> &[f64] {
        &self.values[t * self.width..(t + 1) * self.width]
    }
}

/// Channel means over frames `a..b`.
fn means(x: &Matrix<'_>, a: usize, b: usize) -> Vec<f64> {
    let mut m = vec![0.0; x.width];
    for t in a..b {
        for (mi, v) in m.iter_mut().zip(x.row(t)) {
            *mi += v;
        }
    }
    m.iter_mut().for_each(|v| *v /= (b - a).max(1) as f64);
    m
}

/// Rows `a, a + stride, ...` (below `b`) of a matrix with the channel means over
/// `a..b` subtracted, stored contiguously so that correlations are plain dot products.
struct Centered {
    values: Vec<f64>,
    width: usize,
}

impl Centered {
    fn new(x: &Matrix<'_>, a: usize, b: usize, stride: usize) -> Centered {
        let mu = means(x, a, b);
        let mut values = Vec::with_capacity((b - a).div_ceil(stride) * x.width);
        for t in (a..b).step_by(stride) {
            values.extend(x.row(t).iter().zip(&mu).map(|(v, m)| v - m));
        }
        Centered { values, width: x.width }
    }

    fn rows(&self) -> usize {
        self.values.len() / self.width.max(1)
    }

    /// Normalised correlation of rows `a..a + len` with rows `a + lag..a + lag + len`.
    fn correlation(&self, a: usize, len: usize, lag: usize) -> f64 {
        let w = self.width;
        let p = &self.values[a * w..(a + len) * w];
        let q = &self.values[(a + lag) * w..(a + lag + len) * w];
        // Four partial sums per quantity: independent chains the CPU can overlap.
        let (mut num, mut e0, mut e1) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        let (pc, qc) = (p.chunks_exact(4), q.chunks_exact(4));
        let (pr, qr) = (pc.remainder(), qc.remainder());
        for (p4, q4) in pc.zip(qc) {
            for k in 0..4 {
                num[k] += p4[k] * q4[k];
                e0[k] += p4[k] * p4[k];
                e1[k] += q4[k] * q4[k];
            }
        }
        for (a, b) in pr.iter().zip(qr) {
            num[0] += a * b;
            e0[0] += a * a;
            e1[0] += b * b;
        }
        let sum = |v: [f64; 4]| (v[0] + v[1]) + (v[2] + v[3]);
        let (num, e0, e1) = (sum(num), sum(e0), sum(e1));
        if e0 <= 0.0 || e1 <= 0.0 {
            return 0.0;
        }
        num / (e0 * e1).sqrt()
    }

    /// Autocorrelation at each lag (in rows) of `lags` shorter than the data.
    fn autocorrelation(&self, lags: impl Iterator<Item = usize>) -> Vec<(usize, f64)> {
        let n = self.rows();
        lags.filter(|&lag| lag < n).map(|lag| (lag, self.correlation(0, n - lag, lag))).collect()
    }
}

/// Index of the shortest-lag peak of `r` that reaches 80% of the highest, so a multiple
/// of the period is not taken for it; `None` when no peak is positive.
fn first_strong_peak(r: &[(usize, f64)]) -> Option<usize> {
    let peaks: Vec<usize> =
        (1..r.len().saturating_sub(1)).filter(|&i| r[i].1 >= r[i - 1].1 && r[i].1 > r[i + 1].1).collect();
    let best = peaks.iter().map(|&i| r[i].1).fold(f64::NEG_INFINITY, f64::max);
    if best.is_nan() || best <= 0.0 {
        return None;
    }
    peaks.iter().copied().find(|&i| r[i].1 >= 0.8 * best)
}

/// The period in frames (sub-frame) and its autocorrelation over frames `a..b`: the
/// first strong peak ([`first_strong_peak`]), refined by the parabola through the peak
/// and its neighbours. The peak is found on a coarse grid (every `stride`-th lag and
/// frame, at least 12 lags per shortest period: mocap is smooth at that scale) and then
/// at every lag near it, which makes the search about stride^2 times cheaper.
fn period(x: &Matrix<'_>, a: usize, b: usize, lags: std::ops::RangeInclusive<usize>) -> Option<(f64, f64)> {
    let stride = (lags.start() / 12).max(1);
    let coarse = Centered::new(x, a, b, stride).autocorrelation(lags.clone().step_by(stride).map(|lag| lag / stride));
    let centre = coarse[first_strong_peak(&coarse)?].0 * stride;
    let near = centre.saturating_sub(2 * stride).max(*lags.start())..=(centre + 2 * stride).min(*lags.end());
    let r = Centered::new(x, a, b, 1).autocorrelation(near);
    let i = (0..r.len()).max_by(|&i, &j| r[i].1.total_cmp(&r[j].1))?;
    if i == 0 || i + 1 >= r.len() {
        return Some((r[i].0 as f64, r[i].1));
    }
    let (l, c, rr) = (r[i - 1].1, r[i].1, r[i + 1].1);
    let curvature = l - 2.0 * c + rr;
    if curvature.is_nan() || curvature >= 0.0 {
        return Some((r[i].0 as f64, c));
    }
    let shift = (0.5 * (l - rr) / curvature).clamp(-0.5, 0.5);
    let value = c - 0.125 * (rr - l) * (rr - l) / curvature;
    Some((r[i].0 as f64 + shift, value.min(1.0)))
}

/// The longest run of frames where each period resembles the next.
fn steady_segment(x: &Matrix<'_>, lag: usize, threshold: f64) -> std::ops::Range<usize> {
    let n = x.rows();
    if n < 2 * lag + 1 {
        return 0..n;
    }
    let centered = Centered::new(x, 0, n, 1);
    let hop = (lag / 8).max(1);
    let good: Vec<(usize, bool)> =
        (0..n - 2 * lag).step_by(hop).map(|t| (t, centered.correlation(t, lag, lag) >= threshold)).collect();
    // Longest run of consecutive good window starts.
    let mut best: Option<(usize, usize)> = None;
    let mut run: Option<(usize, usize)> = None;
    for &(t, ok) in &good {
        run = match (ok, run) {
            (true, None) => Some((t, t)),
            (true, Some((s, _))) => Some((s, t)),
            (false, _) => None,
        };
        if let Some((s, e)) = run {
            if best.is_none_or(|(bs, be)| e - s > be - bs) {
                best = Some((s, e));
            }
        }
    }
    match best {
        Some((s, e)) => s..(e + 2 * lag).min(n),
        None => 0..0,
    }
}

/// Upward crossings of channel `c`'s mean within `a..b`, fractional frames, kept one per
/// period (the crossing nearest to the previous plus the period).
fn phase_marks(x: &Matrix<'_>, c: usize, a: usize, b: usize, period: f64) -> Vec<f64> {
    let m = (a..b).map(|t| x.row(t)[c]).sum::<f64>() / (b - a) as f64;
    let crossings: Vec<f64> = (a..b - 1)
        .filter_map(|t| {
            let (p, q) = (x.row(t)[c] - m, x.row(t + 1)[c] - m);
            (p < 0.0 && q >= 0.0).then(|| t as f64 + p / (p - q))
        })
        .collect();
    let mut marks: Vec<f64> = Vec::new();
    for &t in &crossings {
        match marks.last() {
            None => marks.push(t),
            Some(&last) => {
                let gap = t - last;
                if (gap - period).abs() < 0.25 * period {
                    marks.push(t);
                } else if gap > 1.25 * period {
                    // A lost crossing: restart the chain only if nothing was kept yet.
                    if marks.len() == 1 {
                        marks[0] = t;
                    } else {
                        break;
                    }
                }
            }
        }
    }
    marks
}

/// Linear interpolation of channel `c` at fractional frame `t`.
fn sample(x: &Matrix<'_>, c: usize, t: f64) -> f64 {
    let i = (t.floor() as usize).min(x.rows() - 2);
    let f = t - i as f64;
    x.row(i)[c] * (1.0 - f) + x.row(i + 1)[c] * f
}

/// Every whole cycle, and the partial ones before the first mark and after the last
/// (phases extrapolated with the mean period) where the segment `a..b` reaches. A run of
/// 1.6 strides then still compares two cycles at most phases. Each instance is
/// (start frame, length in frames).
fn cycle_instances(starts: &[f64], a: usize, b: usize) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = starts.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
    if let (Some(&first), Some(&last)) = (starts.first(), starts.last()) {
        let mean = out.iter().map(|c| c.1).sum::<f64>() / out.len().max(1) as f64;
        if mean > 0.0 {
            out.insert(0, (first - mean, mean));
            out.push((last, mean));
        }
    }
    out.retain(|&(s, len)| s < (b - 1) as f64 && s + len > a as f64);
    out
}

/// Mean cycle (phase_samples, channels) and variability (channels,) of the cycles cut at
/// `starts` within the segment `a..b`. The mean averages the whole cycles (so it is
/// continuous). The variability is the RMS over phases of the sample standard deviation
/// across every instance that covers the phase (see [`cycle_instances`]; n - 1 in the
/// denominator, at phases covered at least twice): an unbiased estimate even from one
/// whole cycle and a part of another.
fn mean_and_variability(
    x: &Matrix<'_>,
    starts: &[f64],
    segment: std::ops::Range<usize>,
    samples: usize,
) -> (Vec<f64>, Vec<f64>) {
    let w = x.width;
    let mut mean = vec![0.0; samples * w];
    let whole = starts.len().saturating_sub(1);
    if whole == 0 {
        return (mean, vec![0.0; w]);
    }
    let at = |start: f64, len: f64, s: usize| start + len * s as f64 / samples as f64;
    for k in 0..whole {
        for s in 0..samples {
            let t = at(starts[k], starts[k + 1] - starts[k], s);
            for c in 0..w {
                mean[s * w + c] += sample(x, c, t) / whole as f64;
            }
        }
    }
    let instances = if whole >= 2 {
        starts.windows(2).map(|w| (w[0], w[1] - w[0])).collect()
    } else {
        cycle_instances(starts, segment.start, segment.end)
    };
    let (lo, hi) = (segment.start as f64, (segment.end - 1) as f64);
    let mut variance = vec![0.0; w];
    let mut phases = 0usize;
    let mut values = vec![0.0; w * instances.len()];
    for s in 0..samples {
        let times: Vec<f64> =
            instances.iter().map(|&(start, len)| at(start, len, s)).filter(|t| (lo..=hi).contains(t)).collect();
        if times.len() < 2 {
            continue;
        }
        let n = times.len() as f64;
        for (k, &t) in times.iter().enumerate() {
            for c in 0..w {
                values[k * w + c] = sample(x, c, t);
            }
        }
        for (c, v) in variance.iter_mut().enumerate() {
            let m = (0..times.len()).map(|k| values[k * w + c]).sum::<f64>() / n;
            *v += (0..times.len()).map(|k| (values[k * w + c] - m).powi(2)).sum::<f64>() / (n - 1.0);
        }
        phases += 1;
    }
    let variability = variance.iter().map(|v| (v / phases.max(1) as f64).sqrt()).collect();
    (mean, variability)
}

/// Analyses `values` (frames x `width`, frame-major) sampled every `frame_time` s.
/// `period_channels` selects the columns that find the period and segment (e.g. the
/// joint rotations, leaving out root speeds in other units); every column gets a mean
/// cycle and a variability.
pub fn analyse(
    values: &[f64],
    width: usize,
    period_channels: &[usize],
    frame_time: f64,
    opts: &CycleOptions,
) -> Cycles {
    let x = Matrix { values, width };
    let n = x.rows();
    let xr = &x;
    let selected: Vec<f64> = (0..n).flat_map(|t| period_channels.iter().map(move |&c| xr.row(t)[c])).collect();
    let p = Matrix { values: &selected, width: period_channels.len() };
    let none = |reason: String| Cycles {
        period: 0.0,
        segment: 0..0,
        starts: Vec::new(),
        periodicity: 0.0,
        cyclic: false,
        reason,
        mean_cycle: Vec::new(),
        variability: vec![0.0; width],
    };
    let motion = (0..p.width)
        .map(|c| {
            let m = (0..n).map(|t| p.row(t)[c]).sum::<f64>() / n.max(1) as f64;
            ((0..n).map(|t| (p.row(t)[c] - m).powi(2)).sum::<f64>() / n.max(1) as f64).sqrt()
        })
        .fold(0.0, f64::max);
    if motion < opts.min_motion {
        return none(format!(
            "near static: the most moving channel varies by {:.2} deg (threshold {:.2} deg)",
            motion.to_degrees(),
            opts.min_motion.to_degrees()
        ));
    }
    let lags =
        ((opts.min_period / frame_time).floor() as usize).max(2)..=((opts.max_period / frame_time).ceil() as usize);
    let Some((global, _)) = period(&p, 0, n, lags.clone()) else {
        return none(format!("no period between {} and {} s", opts.min_period, opts.max_period));
    };
    let segment = steady_segment(&p, global.round() as usize, opts.min_periodicity);
    if segment.is_empty() {
        return none(format!(
            "no steady segment: no stretch where one {:.3} s period resembles the next (correlation >= {:.2})",
            global * frame_time,
            opts.min_periodicity
        ));
    }
    let (a, b) = (segment.start, segment.end);
    let refined = if b - a > 2 * lags.start() { period(&p, a, b, lags) } else { None };
    let (lag, periodicity) = refined.unwrap_or((global, 0.0));
    let period_s = lag * frame_time;
    let span = (b - a) as f64 / lag;
    let energy: Vec<f64> = (0..p.width).map(|c| (a..b).map(|t| p.row(t)[c].powi(2)).sum()).collect();
    let dominant = (0..p.width).max_by(|&i, &j| energy[i].total_cmp(&energy[j])).map(|c| period_channels[c]);
    let starts = match dominant {
        Some(c) if b > a + 1 => phase_marks(&x, c, a, b, lag),
        _ => Vec::new(),
    };
    let (mean_cycle, variability) = mean_and_variability(&x, &starts, segment.clone(), opts.phase_samples);
    let (cyclic, reason) = if periodicity < opts.min_periodicity {
        (false, format!("periodicity {periodicity:.2} below {:.2}", opts.min_periodicity))
    } else if span < opts.min_cycles {
        (false, format!("the steady segment spans {span:.2} periods, fewer than {:.1}", opts.min_cycles))
    } else {
        (true, format!("periodicity {periodicity:.2} over {span:.1} periods of {period_s:.3} s"))
    };
    Cycles { period: period_s, segment, starts, periodicity, cyclic, reason, mean_cycle, variability }
}

/// A joint's main axis: of its three rotation components `first..first + 3`, the one
/// whose cycle (`cycle(c)`, shape (P,)) has the largest variance (a hip's or knee's
/// flexion). The model and the fit pick their channels by it.
pub fn main_axis<'a>(first: usize, cycle: impl Fn(usize) -> &'a [f64]) -> usize {
    let spread = |c: usize| {
        let x = cycle(c);
        let m = x.iter().sum::<f64>() / x.len().max(1) as f64;
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>()
    };
    (first..first + 3).max_by(|&a, &b| spread(a).total_cmp(&spread(b))).expect("three components")
}
