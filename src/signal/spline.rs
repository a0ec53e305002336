//! Not-a-knot cubic spline through scattered knots, evaluated on the sample grid `0, 1, ..., n-1`.
//!
//! The second derivatives (moments) solve a tridiagonal system in O(k) for k knots (the not-a-knot rows are
//! folded into the first and last interior rows); evaluation is O(n) with one cubic per interval in Horner form.
//! Fewer than four knots fall back to the interpolating parabola (3) or line (2), which is what the not-a-knot
//! condition reduces to, as in MATLAB `spline` and scipy `CubicSpline`. Outside the knots the end pieces are
//! extended (extrapolation).

/// Scratch space and the fitted pieces, reused across calls so the hot loop does not allocate.
#[derive(Debug, Default, Clone)]
pub struct SplineWorkspace {
    inv_h: Vec<f64>,
    delta: Vec<f64>,
    sub: Vec<f64>,
    diag: Vec<f64>,
    sup: Vec<f64>,
    rhs: Vec<f64>,
    moments: Vec<f64>,
    pieces: Pieces,
}

/// One cubic piece: `y + b u + c u^2 + d u^3` with `u = t - x`, for `x <= t < end` (the first piece also
/// covers everything before its knot, the last everything after).
#[derive(Debug, Default, Clone, Copy)]
struct Piece {
    x: f64,
    y: f64,
    b: f64,
    c: f64,
    d: f64,
    /// First sample of the next piece.
    end: usize,
}

/// A piecewise cubic on the sample grid.
#[derive(Debug, Default, Clone)]
pub struct Pieces {
    pieces: Vec<Piece>,
}

/// The first whole sample at or after `x` (no `ceil`: on baseline x86-64 that is a library call).
#[inline]
fn first_sample_at_or_after(x: f64) -> usize {
    if x <= 0.0 {
        return 0;
    }
    if x >= usize::MAX as f64 {
        return usize::MAX;
    }
    let t = x as usize;
    t + usize::from((t as f64) < x)
}

impl Pieces {
    /// Calls `f(t, value)` for `t = 0, 1, ..., n-1` in order.
    #[inline]
    pub fn for_each_sample(&self, n: usize, mut f: impl FnMut(usize, f64)) {
        let last = self.pieces.len() - 1;
        let mut t = 0usize;
        for (i, p) in self.pieces.iter().enumerate() {
            let end = if i == last { n } else { p.end.min(n) };
            while t < end {
                let u = t as f64 - p.x;
                f(t, p.y + u * (p.b + u * (p.c + u * p.d)));
                t += 1;
            }
        }
    }

    fn push(&mut self, x: f64, y: f64, b: f64, c: f64, d: f64, next_knot: f64) {
        self.pieces.push(Piece { x, y, b, c, d, end: first_sample_at_or_after(next_knot) });
    }
}

impl SplineWorkspace {
    /// Fits the spline through `(x[i], y[i])` (strictly increasing `x`, at least one knot).
    pub fn fit(&mut self, x: &[f64], y: &[f64]) -> &Pieces {
        if x.len() >= 4 {
            self.setup(x, y);
            self.solve();
            self.make_pieces(x, y);
        } else {
            self.fit_few(x, y);
        }
        &self.pieces
    }

    /// Fits two splines at once. The tridiagonal solves are chains of dependent divisions; running two
    /// independent chains side by side lets the processor overlap them (the upper and lower envelopes).
    pub fn fit_pair<'a>(
        a: &'a mut SplineWorkspace,
        b: &'a mut SplineWorkspace,
        (xa, ya): (&[f64], &[f64]),
        (xb, yb): (&[f64], &[f64]),
    ) -> (&'a Pieces, &'a Pieces) {
        if xa.len() < 4 || xb.len() < 4 {
            a.fit(xa, ya);
            b.fit(xb, yb);
            return (&a.pieces, &b.pieces);
        }
        a.setup(xa, ya);
        b.setup(xb, yb);
        solve_pair(a, b);
        a.make_pieces(xa, ya);
        b.make_pieces(xb, yb);
        (&a.pieces, &b.pieces)
    }

    /// Lines and parabolas: what the not-a-knot condition leaves for fewer than four knots.
    fn fit_few(&mut self, x: &[f64], y: &[f64]) {
        debug_assert_eq!(x.len(), y.len());
        let p = &mut self.pieces;
        p.pieces.clear();
        match x.len() {
            0 => p.push(0.0, 0.0, 0.0, 0.0, 0.0, f64::INFINITY),
            1 => p.push(x[0], y[0], 0.0, 0.0, 0.0, f64::INFINITY),
            2 => p.push(x[0], y[0], (y[1] - y[0]) / (x[1] - x[0]), 0.0, 0.0, f64::INFINITY),
            _ => {
                // The interpolating parabola, as one piece from x[0].
                let d01 = (y[1] - y[0]) / (x[1] - x[0]);
                let d12 = (y[2] - y[1]) / (x[2] - x[1]);
                let c = (d12 - d01) / (x[2] - x[0]);
                p.push(x[0], y[0], d01 - c * (x[1] - x[0]), c, 0.0, f64::INFINITY);
            }
        }
    }

    /// The tridiagonal system for the moments M_1 .. M_{k-2} (k >= 4 knots).
    fn setup(&mut self, x: &[f64], y: &[f64]) {
        debug_assert_eq!(x.len(), y.len());
        debug_assert!(x.windows(2).all(|w| w[1] > w[0]), "knots must increase");
        let k = x.len();
        self.inv_h.clear();
        self.inv_h.extend(x.windows(2).map(|w| 1.0 / (w[1] - w[0])));
        self.delta.clear();
        self.delta.extend(y.windows(2).zip(&self.inv_h).map(|(w, inv)| (w[1] - w[0]) * inv));
        let h = |i: usize| x[i + 1] - x[i];
        let d = &self.delta;
        // Row i is h[i-1] M_{i-1} + 2 (h[i-1] + h[i]) M_i + h[i] M_{i+1} = 6 (d[i] - d[i-1]).
        let m = k - 2;
        self.sub.clear();
        self.sub.extend((1..=m).map(|i| h(i - 1)));
        self.sup.clear();
        self.sup.extend((1..=m).map(h));
        self.diag.clear();
        self.diag.extend((1..=m).map(|i| 2.0 * (h(i - 1) + h(i))));
        self.rhs.clear();
        self.rhs.extend((1..=m).map(|i| 6.0 * (d[i] - d[i - 1])));
        // Not-a-knot at x_1: M_0 = ((h0 + h1) M_1 - h0 M_2) / h1, folded into row 1.
        let (h0, h1) = (h(0), h(1));
        self.diag[0] += h0 * (h0 + h1) / h1;
        self.sup[0] -= h0 * h0 / h1;
        // Not-a-knot at x_{k-2}: M_{k-1} = ((a + b) M_{k-2} - b M_{k-3}) / a with a = h[k-3], b = h[k-2].
        let (a, b) = (h(k - 3), h(k - 2));
        self.diag[m - 1] += b * (a + b) / a;
        self.sub[m - 1] -= b * b / a;
        self.moments.clear();
        self.moments.resize(k, 0.0);
    }

    /// Thomas algorithm, forward sweep for row `r` (>= 1); `diag` becomes its reciprocal.
    #[inline(always)]
    fn forward(&mut self, r: usize) {
        let w = self.sub[r] * self.diag[r - 1];
        self.diag[r] = 1.0 / (self.diag[r] - w * self.sup[r - 1]);
        self.rhs[r] -= w * self.rhs[r - 1];
    }

    /// Back substitution for row `r` (moment `r + 1`), from the last row down.
    #[inline(always)]
    fn backward(&mut self, r: usize) {
        self.moments[r + 1] = (self.rhs[r] - self.sup[r] * self.moments[r + 2]) * self.diag[r];
    }

    fn rows(&self) -> usize {
        self.diag.len()
    }

    fn start_sweeps(&mut self) {
        self.diag[0] = 1.0 / self.diag[0];
    }

    /// Moments 0 and k-1 from the not-a-knot conditions.
    fn finish_sweeps(&mut self, x: &[f64]) {
        let k = self.moments.len();
        let h = |i: usize| x[i + 1] - x[i];
        let (h0, h1, a, b) = (h(0), h(1), h(k - 3), h(k - 2));
        let mo = &mut self.moments;
        mo[0] = ((h0 + h1) * mo[1] - h0 * mo[2]) / h1;
        mo[k - 1] = ((a + b) * mo[k - 2] - b * mo[k - 3]) / a;
    }

    fn last_moment(&mut self) {
        let m = self.rows();
        self.moments[m] = self.rhs[m - 1] * self.diag[m - 1];
    }

    fn solve(&mut self) {
        let m = self.rows();
        self.start_sweeps();
        for r in 1..m {
            self.forward(r);
        }
        self.last_moment();
        for r in (0..m - 1).rev() {
            self.backward(r);
        }
    }

    fn make_pieces(&mut self, x: &[f64], y: &[f64]) {
        self.finish_sweeps(x);
        let (m, inv_h, delta) = (&self.moments, &self.inv_h, &self.delta);
        self.pieces.pieces.clear();
        self.pieces.pieces.extend((0..x.len() - 1).map(|i| {
            let h = x[i + 1] - x[i];
            Piece {
                x: x[i],
                y: y[i],
                b: delta[i] - h * (2.0 * m[i] + m[i + 1]) * (1.0 / 6.0),
                c: 0.5 * m[i],
                d: (m[i + 1] - m[i]) * inv_h[i] * (1.0 / 6.0),
                end: first_sample_at_or_after(x[i + 1]),
            }
        }));
    }
}

/// Both Thomas solves, interleaved row by row over their common length.
fn solve_pair(a: &mut SplineWorkspace, b: &mut SplineWorkspace) {
    let (ma, mb) = (a.rows(), b.rows());
    let common = ma.min(mb);
    a.start_sweeps();
    b.start_sweeps();
    for r in 1..common {
        a.forward(r);
        b.forward(r);
    }
    for r in common.max(1)..ma {
        a.forward(r);
    }
    for r in common.max(1)..mb {
        b.forward(r);
    }
    a.last_moment();
    b.last_moment();
    // Back substitution runs from each system's own last row.
    for j in 0..common - 1 {
        a.backward(ma - 2 - j);
        b.backward(mb - 2 - j);
    }
    for r in (0..ma - common).rev() {
        a.backward(r);
    }
    for r in (0..mb - common).rev() {
        b.backward(r);
    }
}

/// Writes the spline through `(x[i], y[i])` at positions `0, 1, ..., out.len()-1` into `out`.
pub fn spline_into(x: &[f64], y: &[f64], out: &mut [f64], ws: &mut SplineWorkspace) {
    let n = out.len();
    ws.fit(x, y).for_each_sample(n, |t, v| out[t] = v);
}

/// Convenience form: a new vector of `n` samples.
pub fn spline(x: &[f64], y: &[f64], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    spline_into(x, y, &mut out, &mut SplineWorkspace::default());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubics_are_reproduced_exactly_by_not_a_knot() {
        // A not-a-knot spline reproduces any cubic: the closed form is the oracle.
        let f = |t: f64| 0.3 - 1.2 * t + 0.05 * t * t - 0.002 * t * t * t;
        let x = [-3.0, 0.0, 3.0, 4.0, 9.0, 13.0, 20.0, 31.0];
        let y: Vec<f64> = x.iter().map(|&t| f(t)).collect();
        let s = spline(&x, &y, 30);
        for (t, v) in s.iter().enumerate() {
            assert!((v - f(t as f64)).abs() < 1e-9 * (1.0 + f(t as f64).abs()), "t={t}: {v} vs {}", f(t as f64));
        }
    }

    #[test]
    fn four_knots_give_the_interpolating_cubic_and_fallbacks_the_parabola_and_line() {
        let f = |t: f64| 1.0 + t - 0.5 * t * t + 0.1 * t * t * t;
        let x = [0.0, 2.0, 5.0, 9.0];
        let y: Vec<f64> = x.iter().map(|&t| f(t)).collect();
        for (t, v) in spline(&x, &y, 10).iter().enumerate() {
            assert!((v - f(t as f64)).abs() < 1e-10);
        }
        let p = |t: f64| 2.0 - 0.5 * t + 0.25 * t * t;
        let s = spline(&[1.0, 4.0, 6.0], &[p(1.0), p(4.0), p(6.0)], 8);
        for (t, v) in s.iter().enumerate() {
            assert!((v - p(t as f64)).abs() < 1e-12);
        }
        assert_eq!(spline(&[0.0, 4.0], &[1.0, 3.0], 5), vec![1.0, 1.5, 2.0, 2.5, 3.0]);
        assert_eq!(spline(&[2.0], &[7.0], 3), vec![7.0; 3]);
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // Gauss-Jordan reads best with indices
    fn matches_a_dense_solve_of_the_full_not_a_knot_system() {
        // Oracle: the (k x k) system with explicit not-a-knot rows, solved by Gaussian elimination.
        let x = [0.0, 1.0, 3.0, 4.5, 7.0, 8.0, 12.0];
        let y = [0.0, 2.0, -1.0, 0.5, 3.0, -2.0, 1.0];
        let k = x.len();
        let h: Vec<f64> = (0..k - 1).map(|i| x[i + 1] - x[i]).collect();
        let d: Vec<f64> = (0..k - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let mut a = vec![vec![0.0; k + 1]; k];
        a[0][0] = h[1];
        a[0][1] = -(h[0] + h[1]);
        a[0][2] = h[0];
        a[k - 1][k - 3] = h[k - 2];
        a[k - 1][k - 2] = -(h[k - 3] + h[k - 2]);
        a[k - 1][k - 1] = h[k - 3];
        for i in 1..k - 1 {
            a[i][i - 1] = h[i - 1];
            a[i][i] = 2.0 * (h[i - 1] + h[i]);
            a[i][i + 1] = h[i];
            a[i][k] = 6.0 * (d[i] - d[i - 1]);
        }
        for c in 0..k {
            let p = (c..k).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs())).unwrap();
            a.swap(c, p);
            for r in 0..k {
                if r != c {
                    let f = a[r][c] / a[c][c];
                    for j in c..=k {
                        a[r][j] -= f * a[c][j];
                    }
                }
            }
        }
        let dense: Vec<f64> = (0..k).map(|i| a[i][k] / a[i][i]).collect();
        let mut ws = SplineWorkspace::default();
        ws.setup(&x, &y);
        ws.solve();
        ws.finish_sweeps(&x);
        for (m, e) in ws.moments.iter().zip(&dense) {
            assert!((m - e).abs() < 1e-12 * (1.0 + e.abs()), "{m} vs {e}");
        }
    }
}
