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
    rows: Vec<Row>,
    pieces: Pieces,
}

/// A row of the moments' tridiagonal system after the forward sweep: the reciprocal of its diagonal, its
/// right-hand side and its super-diagonal.
#[derive(Debug, Default, Clone, Copy)]
struct Row {
    inv_diag: f64,
    rhs: f64,
    sup: f64,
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

impl Piece {
    /// The piece's value at sample `t`, in Horner form.
    #[inline(always)]
    fn at(&self, t: usize) -> f64 {
        let u = t as f64 - self.x;
        self.y + u * (self.b + u * (self.c + u * self.d))
    }
}

/// Mean piece length (samples) under which walking by a running count of piece ends beats a loop per piece.
pub const DENSE_PIECE: usize = 10;

/// A piecewise cubic on the sample grid.
#[derive(Debug, Default, Clone)]
pub struct Pieces {
    pieces: Vec<Piece>,
}

/// The first whole sample at or after `x` (no `ceil`: on baseline x86-64 that is a library call).
#[inline(always)]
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
                f(t, p.at(t));
                t += 1;
            }
        }
    }

    /// Whether [`for_each_sample_pair`] walks `n` samples of these pieces faster than [`Self::for_each_sample`]:
    /// when they are under [`DENSE_PIECE`] samples long on average.
    pub fn dense_on(&self, n: usize) -> bool {
        self.pieces.len().saturating_mul(DENSE_PIECE) >= n
    }

    /// Sets `ends[t]` to the number of pieces that end just before sample `t`, for `t < n`: the piece of
    /// sample `t` is then the running sum of `ends[0..=t]`.
    fn mark_ends(&self, n: usize, ends: &mut Vec<u32>) {
        ends.clear();
        ends.resize(n, 0);
        for p in &self.pieces[..self.pieces.len() - 1] {
            if let Some(e) = ends.get_mut(p.end) {
                *e += 1;
            }
        }
    }

    fn push(&mut self, x: f64, y: f64, b: f64, c: f64, d: f64, next_knot: f64) {
        self.pieces.push(Piece { x, y, b, c, d, end: first_sample_at_or_after(next_knot) });
    }
}

/// Calls `f(t, a(t), b(t))` for `t = 0, 1, ..., n-1` in order: two piecewise cubics walked side by side, the
/// values as [`Pieces::for_each_sample`] computes them.
///
/// Each sample finds its piece by a running count of piece ends (`ends`, scratch), not by a loop per piece:
/// where pieces are a few samples long (the first IMFs' envelopes), that loop's exit, which depends on the
/// piece's length, is mispredicted about once a piece, and a mispredicted branch costs more than a sample's
/// arithmetic. The count is a chain of one addition a sample; the pieces' coefficients are loaded off it. For
/// long pieces the loop per piece is faster (it has no per-sample loads): see [`Pieces::dense_on`].
#[inline(always)]
pub fn for_each_sample_pair(
    a: &Pieces,
    b: &Pieces,
    n: usize,
    ends: &mut (Vec<u32>, Vec<u32>),
    mut f: impl FnMut(usize, f64, f64),
) {
    a.mark_ends(n, &mut ends.0);
    b.mark_ends(n, &mut ends.1);
    let (mut i, mut j) = (0usize, 0usize);
    for (t, (&ea, &eb)) in ends.0.iter().zip(&ends.1).enumerate() {
        i += ea as usize;
        j += eb as usize;
        f(t, a.pieces[i].at(t), b.pieces[j].at(t));
    }
}

impl SplineWorkspace {
    /// Fits the spline through `(x[i], y[i])` (strictly increasing `x`, at least one knot).
    #[inline(always)]
    pub fn fit(&mut self, x: &[f64], y: &[f64]) -> &Pieces {
        if x.len() >= 4 {
            self.start(x, y);
            let m = self.rows.len();
            let mut row = self.forward_first(x, y);
            for r in 1..m - 1 {
                row = self.forward_row(x, y, r, row, false);
            }
            self.forward_row(x, y, m - 1, row, true);
            let mut state = self.backward_first(x);
            for r in (0..m - 2).rev() {
                state = self.backward_row(x, r, state);
            }
            self.backward_last(x, state);
        } else {
            self.fit_few(x, y);
        }
        &self.pieces
    }

    /// Fits two splines at once. The tridiagonal solves are chains of dependent divisions; running two
    /// independent chains side by side lets the processor overlap them (the upper and lower envelopes).
    #[inline(always)]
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
        a.start(xa, ya);
        b.start(xb, yb);
        let (ma, mb) = (a.rows.len(), b.rows.len());
        let common = ma.min(mb);
        // Forward sweeps: rows 1 .. m-2 are plain, row m-1 holds the last not-a-knot condition.
        let mut row_a = a.forward_first(xa, ya);
        let mut row_b = b.forward_first(xb, yb);
        for r in 1..common - 1 {
            row_a = a.forward_row(xa, ya, r, row_a, false);
            row_b = b.forward_row(xb, yb, r, row_b, false);
        }
        for r in common - 1..ma - 1 {
            row_a = a.forward_row(xa, ya, r, row_a, false);
        }
        for r in common - 1..mb - 1 {
            row_b = b.forward_row(xb, yb, r, row_b, false);
        }
        a.forward_row(xa, ya, ma - 1, row_a, true);
        b.forward_row(xb, yb, mb - 1, row_b, true);
        // Back substitutions, each from its own last row, finishing the pieces on the way.
        let mut state_a = a.backward_first(xa);
        let mut state_b = b.backward_first(xb);
        for j in 0..common - 2 {
            state_a = a.backward_row(xa, ma - 3 - j, state_a);
            state_b = b.backward_row(xb, mb - 3 - j, state_b);
        }
        for r in (0..ma - common).rev() {
            state_a = a.backward_row(xa, r, state_a);
        }
        for r in (0..mb - common).rev() {
            state_b = b.backward_row(xb, r, state_b);
        }
        a.backward_last(xa, state_a);
        b.backward_last(xb, state_b);
        (&a.pieces, &b.pieces)
    }

    /// Lines and parabolas: what the not-a-knot condition leaves for fewer than four knots.
    #[inline(always)]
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

    // The moments M_0 .. M_{k-1} (second derivatives at the knots) of k >= 4 knots solve the tridiagonal
    // system of rows r = 0 .. m-1 (m = k - 2, row r for moment r + 1), with h_i = x[i+1] - x[i] and the
    // slopes delta_i = (y[i+1] - y[i]) / h_i:
    //     h_r M_r + 2 (h_r + h_{r+1}) M_{r+1} + h_{r+1} M_{r+2} = 6 (delta_{r+1} - delta_r),
    // where the not-a-knot conditions M_0 = ((h0 + h1) M_1 - h0 M_2) / h1 and
    // M_{k-1} = ((a + b) M_{k-2} - b M_{k-3}) / a (a = h_{k-3}, b = h_{k-2}) are folded into rows 0 and m-1.
    // The Thomas algorithm solves it; each row's coefficients are formed inside the forward sweep and each
    // piece is finished inside the back substitution, so that this independent work fills the time the
    // sweeps' chains of dependent operations leave idle. Until the back substitution finishes piece i, its
    // `b` holds delta_i and its `d` 1 / h_i.

    /// Sizes the rows and pieces for `x.len()` knots (k >= 4); every entry is overwritten by the sweeps.
    #[inline(always)]
    fn start(&mut self, x: &[f64], y: &[f64]) {
        debug_assert_eq!(x.len(), y.len());
        debug_assert!(x.windows(2).all(|w| w[1] > w[0]), "knots must increase");
        let k = x.len();
        self.rows.resize(k - 2, Row::default());
        self.pieces.pieces.resize(k - 1, Piece::default());
    }

    /// Interval `i`: its piece's knot, end, slope and 1 / h_i.
    #[inline(always)]
    fn interval(&mut self, x: &[f64], y: &[f64], i: usize) -> (f64, f64) {
        let h = x[i + 1] - x[i];
        let inv_h = 1.0 / h;
        let delta = (y[i + 1] - y[i]) * inv_h;
        self.pieces.pieces[i] =
            Piece { x: x[i], y: y[i], b: delta, c: 0.0, d: inv_h, end: first_sample_at_or_after(x[i + 1]) };
        (h, delta)
    }

    /// Row 0 (with the first not-a-knot condition), its diagonal already inverted.
    #[inline(always)]
    fn forward_first(&mut self, x: &[f64], y: &[f64]) -> Row {
        let (h0, delta0) = self.interval(x, y, 0);
        let (h1, delta1) = self.interval(x, y, 1);
        let diag = 2.0 * (h0 + h1) + h0 * (h0 + h1) / h1;
        let row = Row { inv_diag: 1.0 / diag, rhs: 6.0 * (delta1 - delta0), sup: h1 - h0 * h0 / h1 };
        self.rows[0] = row;
        row
    }

    /// Forward sweep for row `r` >= 1, given row `r - 1` as swept; `last` is row m-1.
    #[inline(always)]
    fn forward_row(&mut self, x: &[f64], y: &[f64], r: usize, previous: Row, last: bool) -> Row {
        let h = x[r + 1] - x[r];
        let delta = self.pieces.pieces[r].b;
        let (h_next, delta_next) = self.interval(x, y, r + 1);
        let (mut sub, mut diag) = (h, 2.0 * (h + h_next));
        if last {
            let (a, b) = (h, h_next);
            diag += b * (a + b) / a;
            sub -= b * b / a;
        }
        let w = sub * previous.inv_diag;
        let row = Row {
            inv_diag: 1.0 / (diag - w * previous.sup),
            rhs: 6.0 * (delta_next - delta) - w * previous.rhs,
            sup: h_next,
        };
        self.rows[r] = row;
        row
    }

    /// Piece `i` from its two moments.
    #[inline(always)]
    fn finish_piece(&mut self, x: &[f64], i: usize, m: f64, m_next: f64) {
        let h = x[i + 1] - x[i];
        let p = &mut self.pieces.pieces[i];
        let (delta, inv_h) = (p.b, p.d);
        p.b = delta - h * (2.0 * m + m_next) * (1.0 / 6.0);
        p.c = 0.5 * m;
        p.d = (m_next - m) * inv_h * (1.0 / 6.0);
    }

    /// The last two rows of the back substitution, M_{k-1} from the not-a-knot condition, and the last two
    /// pieces. Returns (M_{m-1}, M_m).
    #[inline(always)]
    fn backward_first(&mut self, x: &[f64]) -> (f64, f64) {
        let m = self.rows.len();
        let last = self.rows[m - 1];
        let m_m = last.rhs * last.inv_diag;
        let row = self.rows[m - 2];
        let m_m1 = (row.rhs - row.sup * m_m) * row.inv_diag;
        let (a, b) = (x[m] - x[m - 1], x[m + 1] - x[m]);
        let m_end = ((a + b) * m_m - b * m_m1) / a;
        self.finish_piece(x, m, m_m, m_end);
        self.finish_piece(x, m - 1, m_m1, m_m);
        (m_m1, m_m)
    }

    /// Back substitution for row `r` (moment r + 1), given (M_{r+2}, M_{r+3}); finishes piece r + 1.
    #[inline(always)]
    fn backward_row(&mut self, x: &[f64], r: usize, (m_2, _): (f64, f64)) -> (f64, f64) {
        let row = self.rows[r];
        let m_1 = (row.rhs - row.sup * m_2) * row.inv_diag;
        self.finish_piece(x, r + 1, m_1, m_2);
        (m_1, m_2)
    }

    /// M_0 from the first not-a-knot condition, given (M_1, M_2), and piece 0.
    #[inline(always)]
    fn backward_last(&mut self, x: &[f64], (m_1, m_2): (f64, f64)) {
        let (h0, h1) = (x[1] - x[0], x[2] - x[1]);
        let m_0 = ((h0 + h1) * m_1 - h0 * m_2) / h1;
        self.finish_piece(x, 0, m_0, m_1);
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
    fn the_paired_walk_gives_what_the_loop_per_piece_gives_bit_for_bit() {
        // Dense knots (pieces of 1-4 samples), knots before the first sample and past the last (as mirrored
        // ends give), and a sparse spline beside a dense one.
        let n = 500;
        let mut state = 3u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as f64 / (1u64 << 31) as f64
        };
        let mut dense_x = vec![-7.0, -3.0];
        while *dense_x.last().unwrap() < n as f64 + 5.0 {
            dense_x.push(dense_x.last().unwrap() + (1.0 + (4.0 * next()).floor()));
        }
        let sparse_x: Vec<f64> = (0..12).map(|k| k as f64 * 45.0).collect();
        let dense_y: Vec<f64> = dense_x.iter().map(|_| next() - 0.5).collect();
        let sparse_y: Vec<f64> = sparse_x.iter().map(|x| (x * 0.02).sin()).collect();
        let (mut a, mut b) = (SplineWorkspace::default(), SplineWorkspace::default());
        let (dense, sparse) = (a.fit(&dense_x, &dense_y).clone(), b.fit(&sparse_x, &sparse_y).clone());
        assert!(dense.dense_on(n) && !sparse.dense_on(n));
        for (p, q) in [(&dense, &sparse), (&sparse, &dense), (&dense, &dense)] {
            let (mut expected_p, mut expected_q) = (vec![0.0; n], vec![0.0; n]);
            p.for_each_sample(n, |t, v| expected_p[t] = v);
            q.for_each_sample(n, |t, v| expected_q[t] = v);
            let mut ends = (Vec::new(), Vec::new());
            let mut seen = 0;
            for_each_sample_pair(p, q, n, &mut ends, |t, u, l| {
                assert_eq!((u.to_bits(), l.to_bits()), (expected_p[t].to_bits(), expected_q[t].to_bits()), "t={t}");
                assert_eq!(t, seen);
                seen += 1;
            });
            assert_eq!(seen, n);
        }
    }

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
        let pieces = &ws.fit(&x, &y).pieces;
        // Piece i's c is M_i / 2; the last moment follows from the last piece's d = (M_{k-1} - M_{k-2}) / (6 h).
        let last = pieces[k - 2];
        let moments: Vec<f64> =
            pieces.iter().map(|p| 2.0 * p.c).chain([2.0 * last.c + 6.0 * last.d * (x[k - 1] - x[k - 2])]).collect();
        assert_eq!(moments.len(), k);
        for (m, e) in moments.iter().zip(&dense) {
            assert!((m - e).abs() < 1e-12 * (1.0 + e.abs()), "{m} vs {e}");
        }
    }
}
