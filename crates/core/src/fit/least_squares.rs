//! Small dense least squares by Householder QR, for the conversion fit: tall problems
//! (about 100 rows, at most 9 columns) solved thousands of times per clip, so the
//! factorisation works in place on caller-owned buffers and never allocates.
//!
//! A column that is (numerically) a combination of the ones before it gets coefficient
//! 0 instead of a huge cancelling pair: a mode that is flat over the cycle adds nothing.

/// Relative size below which a column counts as dependent on the previous ones.
const RANK_TOLERANCE: f64 = 1e-10;

/// A QR factorisation of an m x n matrix (m >= n), column-major.
#[derive(Debug, Clone)]
pub struct Qr {
    rows: usize,
    cols: usize,
    /// Householder vectors below the diagonal and R on and above it, column-major.
    a: Vec<f64>,
    /// Householder scalars; 0 for a skipped (dependent) column.
    tau: Vec<f64>,
    /// Diagonal of R; 0 for a dependent column.
    diag: Vec<f64>,
}

impl Qr {
    /// Room for problems up to `rows` x `cols`.
    pub fn with_capacity(rows: usize, cols: usize) -> Qr {
        Qr { rows, cols, a: vec![0.0; rows * cols], tau: vec![0.0; cols], diag: vec![0.0; cols] }
    }

    /// Factorises the m x n matrix given column by column through `column(j, out)`,
    /// which fills `out` (length m) with column j.
    pub fn factor(&mut self, rows: usize, cols: usize, mut column: impl FnMut(usize, &mut [f64])) {
        assert!(rows >= cols, "least squares needs at least as many rows as columns");
        self.rows = rows;
        self.cols = cols;
        self.a.resize(rows * cols, 0.0);
        self.tau.resize(cols, 0.0);
        self.diag.resize(cols, 0.0);
        for j in 0..cols {
            column(j, &mut self.a[j * rows..(j + 1) * rows]);
        }
        let scale = (0..cols).map(|j| norm(&self.a[j * rows..(j + 1) * rows])).fold(0.0, f64::max);
        for j in 0..cols {
            // Apply the previous reflections to column j, then reflect it onto e_j.
            for k in 0..j {
                self.reflect(k, j);
            }
            let col = &mut self.a[j * rows..(j + 1) * rows];
            let alpha = norm(&col[j..]);
            if alpha.is_nan() || alpha <= RANK_TOLERANCE * scale {
                self.tau[j] = 0.0;
                self.diag[j] = 0.0;
                continue;
            }
            let x0 = col[j];
            let beta = if x0 > 0.0 { -alpha } else { alpha };
            let v0 = x0 - beta;
            for v in &mut col[j + 1..] {
                *v /= v0;
            }
            col[j] = 1.0;
            self.tau[j] = (beta - x0) / beta;
            self.diag[j] = beta;
        }
    }

    /// Applies reflection k to column j of the stored matrix.
    fn reflect(&mut self, k: usize, j: usize) {
        let rows = self.rows;
        let tau = self.tau[k];
        if tau == 0.0 {
            return;
        }
        let (head, tail) = self.a.split_at_mut(j * rows);
        let v = &head[k * rows + k..(k + 1) * rows];
        let x = &mut tail[k..rows];
        apply(v, tau, x);
    }

    /// Applies Q^T to `x` (length m).
    fn apply_qt(&self, x: &mut [f64]) {
        for k in 0..self.cols {
            if self.tau[k] != 0.0 {
                apply(&self.a[k * self.rows + k..(k + 1) * self.rows], self.tau[k], &mut x[k..]);
            }
        }
    }

    /// Applies Q to `x` (length m).
    fn apply_q(&self, x: &mut [f64]) {
        for k in (0..self.cols).rev() {
            if self.tau[k] != 0.0 {
                apply(&self.a[k * self.rows + k..(k + 1) * self.rows], self.tau[k], &mut x[k..]);
            }
        }
    }

    /// Solves min |A c - b|: writes the coefficients into `coef` (length n, 0 for a
    /// dependent column) and overwrites `b` (length m) with the residual b - A c.
    pub fn solve(&self, b: &mut [f64], coef: &mut [f64]) {
        let (m, n) = (self.rows, self.cols);
        self.apply_qt(b);
        for j in (0..n).rev() {
            if self.diag[j] == 0.0 {
                coef[j] = 0.0;
                continue;
            }
            let mut s = b[j];
            for (k, c) in coef.iter().enumerate().take(n).skip(j + 1) {
                s -= self.a[k * m + j] * c;
            }
            coef[j] = s / self.diag[j];
        }
        // The residual is Q (Q^T b with the kept directions zeroed).
        self.zero_kept(b);
        self.apply_q(b);
    }

    /// Zeroes the components of `x` (in the rotated basis Q^T) along kept columns.
    fn zero_kept(&self, x: &mut [f64]) {
        for (xj, d) in x.iter_mut().zip(&self.diag) {
            if *d != 0.0 {
                *xj = 0.0;
            }
        }
    }

    /// Rotates `x` (length m) by Q^T and zeroes its components along the columns: the
    /// result has the dot products of `x`'s projection onto the columns' orthogonal
    /// complement.
    pub fn rotate_out(&self, x: &mut [f64]) {
        self.apply_qt(x);
        self.zero_kept(x);
    }
}

/// x <- (I - tau v v^T) x, with v[0] = 1.
fn apply(v: &[f64], tau: f64, x: &mut [f64]) {
    let s = tau * dot(v, x);
    for (xi, vi) in x.iter_mut().zip(v) {
        *xi -= s * vi;
    }
}

fn norm(x: &[f64]) -> f64 {
    dot(x, x).sqrt()
}

/// The dot product over the shorter length, in four interleaved partial sums: the CPU
/// overlaps them (a single running sum is one long dependency chain), and the order is
/// fixed, so every platform rounds the same way.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ac.remainder().iter().zip(bc.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ac.zip(bc) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Solves the small symmetric positive definite system `a x = b` (n x n, row-major) by
/// Cholesky in place; `None` when `a` is not positive definite.
pub fn solve_spd(a: &mut [f64], b: &mut [f64], n: usize) -> Option<()> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_overdetermined_system_and_returns_the_orthogonal_residual() {
        // Fit c0 + c1 t + c2 t^2 to a quadratic plus a component orthogonal to it.
        let t: Vec<f64> = (0..20).map(|i| i as f64 / 19.0).collect();
        let mut qr = Qr::with_capacity(20, 3);
        qr.factor(20, 3, |j, out| out.iter_mut().zip(&t).for_each(|(o, &x)| *o = x.powi(j as i32)));
        let mut b: Vec<f64> = t.iter().map(|&x| 1.0 - 2.0 * x + 3.0 * x * x).collect();
        let mut c = [0.0; 3];
        qr.solve(&mut b, &mut c);
        for (got, want) in c.iter().zip([1.0, -2.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{c:?}");
        }
        assert!(b.iter().all(|r| r.abs() < 1e-12));
    }

    #[test]
    fn a_dependent_column_gets_zero_and_the_fit_stays_exact() {
        let t: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let mut qr = Qr::with_capacity(10, 3);
        qr.factor(10, 3, |j, out| {
            out.iter_mut().zip(&t).for_each(|(o, &x)| *o = if j == 2 { 2.0 * x } else { x.powi(j as i32) })
        });
        let mut b: Vec<f64> = t.iter().map(|&x| 5.0 + x).collect();
        let mut c = [0.0; 3];
        qr.solve(&mut b, &mut c);
        assert_eq!(c[2], 0.0);
        assert!((c[0] - 5.0).abs() < 1e-12 && (c[1] - 1.0).abs() < 1e-12, "{c:?}");
        let mut ones = vec![1.0; 10];
        qr.rotate_out(&mut ones);
        assert!(ones.iter().all(|r| r.abs() < 1e-12), "the constant is in the span");
    }

    #[test]
    fn cholesky_solves_and_refuses_an_indefinite_matrix() {
        let mut a = [4.0, 2.0, 2.0, 3.0];
        let mut b = [2.0, 1.0];
        solve_spd(&mut a, &mut b, 2).unwrap();
        assert!((b[0] - 0.5).abs() < 1e-15 && b[1].abs() < 1e-15);
        assert!(solve_spd(&mut [1.0, 2.0, 2.0, 1.0], &mut [1.0, 1.0], 2).is_none());
    }
}
