//! A symmetric band matrix (lower half stored by rows) and its `L D L^T` factorisation without pivoting, for
//! symmetric positive definite systems such as the Newmark effective matrix of the catenary. Half the storage and
//! about half the work of [`super::BandLu`]; a non-positive pivot is reported as an error, not pivoted around.
//!
//! Row `i` stores columns `i - b ..= i - 1` (slot `t` holds column `i - b + t`) and the diagonal separately.

/// A non-positive pivot: the matrix is not positive definite (to working precision) at this row.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the symmetric band matrix is not positive definite at row {row} (pivot {pivot:e})")]
pub struct NotPositiveDefinite {
    pub row: usize,
    pub pivot: f64,
}

/// An `n x n` symmetric matrix with half-bandwidth `b` (entries with `|i - j| <= b`).
#[derive(Debug, Clone, PartialEq)]
pub struct SymBandMatrix {
    n: usize,
    b: usize,
    diag: Vec<f64>,
    lower: Vec<f64>,
}

impl SymBandMatrix {
    pub fn zeros(n: usize, b: usize) -> Self {
        SymBandMatrix { n, b, diag: vec![0.0; n], lower: vec![0.0; n * b] }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    pub fn bandwidth(&self) -> usize {
        self.b
    }

    /// Entry `(i, j)` (either triangle); zero outside the band.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i == j {
            self.diag[i]
        } else if i - j <= self.b {
            self.lower[i * self.b + (j + self.b - i)]
        } else {
            0.0
        }
    }

    /// Adds `value` to `(i, j)` and, off the diagonal, to `(j, i)`. Panics outside the band (a numbering bug).
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        assert!(i < self.n && i - j <= self.b, "({i}, {j}) is outside the band (b {})", self.b);
        if i == j {
            self.diag[i] += value;
        } else {
            self.lower[i * self.b + (j + self.b - i)] += value;
        }
    }

    /// Zeroes row and column `i` and puts `diagonal` on the diagonal (a fixed degree of freedom).
    pub fn isolate(&mut self, i: usize, diagonal: f64) {
        let b = self.b;
        self.diag[i] = diagonal;
        for t in 0..b {
            self.lower[i * b + t] = 0.0;
        }
        for r in i + 1..(i + b + 1).min(self.n) {
            self.lower[r * b + (i + b - r)] = 0.0;
        }
    }

    /// `self + factor * other` for matrices of the same shape.
    pub fn plus_scaled(&self, factor: f64, other: &SymBandMatrix) -> SymBandMatrix {
        assert_eq!((self.n, self.b), (other.n, other.b), "shapes differ");
        let mut out = self.clone();
        for (a, o) in out.diag.iter_mut().zip(&other.diag) {
            *a += factor * o;
        }
        for (a, o) in out.lower.iter_mut().zip(&other.lower) {
            *a += factor * o;
        }
        out
    }

    /// Multiplies every entry by `factor` and adds `diagonal[i]` to the diagonal.
    pub fn scaled_plus_diagonal(&self, factor: f64, diagonal: &[f64]) -> SymBandMatrix {
        assert_eq!(diagonal.len(), self.n, "diagonal length");
        let mut out = self.clone();
        for (a, d) in out.diag.iter_mut().zip(diagonal) {
            *a = factor * *a + d;
        }
        for a in &mut out.lower {
            *a *= factor;
        }
        out
    }

    /// The diagonal.
    pub fn diagonal(&self) -> &[f64] {
        &self.diag
    }

    /// `y = A x`.
    pub fn mul_vec_into(&self, x: &[f64], y: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        assert!(x.len() == n && y.len() == n, "vector lengths");
        // Row i: lower part and diagonal; then its transpose scattered to the rows above.
        for i in 0..n {
            let lo = i.saturating_sub(b);
            let row = &self.lower[i * b + (lo + b - i)..(i + 1) * b];
            let xi = x[i];
            let mut s = self.diag[i] * xi;
            for ((l, xj), yj) in row.iter().zip(&x[lo..i]).zip(y[lo..i].iter_mut()) {
                s += l * xj;
                *yj += l * xi;
            }
            y[i] = s;
        }
    }

    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        self.mul_vec_into(x, &mut y);
        y
    }

    /// The same matrix stored as full rows (`2 b + 1` entries each) for fast products.
    pub fn rows(&self) -> BandRows {
        let (n, b) = (self.n, self.b);
        let w = 2 * b + 1;
        let mut data = vec![0.0; n * w];
        for i in 0..n {
            for j in i.saturating_sub(b)..(i + b + 1).min(n) {
                data[i * w + (j + b - i)] = self.get(i, j);
            }
        }
        BandRows { n, b, data }
    }

    /// `A = L D L^T`, `L` unit lower triangular with the same band.
    pub fn factor(&self) -> Result<BandLdlt, NotPositiveDefinite> {
        let (n, b) = (self.n, self.b);
        let mut l = vec![0.0; n * b];
        let mut d = vec![0.0; n];
        let scale = self.diag.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            let lo = i.saturating_sub(b);
            // Row i of L times D, for the dot products below: w[k] = L[i,k] d[k].
            for j in lo..i {
                let mut s = self.lower[i * b + (j + b - i)];
                let klo = lo.max(j.saturating_sub(b));
                for k in klo..j {
                    s -= l[i * b + (k + b - i)] * d[k] * l[j * b + (k + b - j)];
                }
                l[i * b + (j + b - i)] = s / d[j];
            }
            let mut s = self.diag[i];
            for k in lo..i {
                let lik = l[i * b + (k + b - i)];
                s -= lik * lik * d[k];
            }
            if s.is_nan() || s <= scale * f64::EPSILON * 1e-3 {
                return Err(NotPositiveDefinite { row: i, pivot: s });
            }
            d[i] = s;
        }
        let inverse_d = d.iter().map(|v| 1.0 / v).collect();
        // L^T by rows (lt[i b + t] = L[i + 1 + t, i]) so that the backward substitution reads contiguously.
        let mut lt = vec![0.0; n * b];
        for i in 0..n {
            for t in 0..b.min(n - 1 - i) {
                let r = i + 1 + t;
                lt[i * b + t] = l[r * b + (i + b - r)];
            }
        }
        Ok(BandLdlt { n, b, l, lt, inverse_d })
    }
}

/// One row of the forward substitution at half-bandwidth 5, every lane: the four older terms in two
/// accumulators, the newest (`y[4]`) last, as [`BandLdlt::solve_in_place`] orders them.
#[inline(always)]
fn forward_five<const L: usize>(row: &[f64; 5], y: [&[f64; L]; 5], ri: &mut [f64; L]) {
    for k in 0..L {
        let mut even = 0.0;
        even += row[0] * y[0][k];
        let mut odd = 0.0;
        odd += row[1] * y[1][k];
        even += row[2] * y[2][k];
        odd += row[3] * y[3][k];
        ri[k] = (ri[k] - (even + odd)) - row[4] * y[4][k];
    }
}

/// A symmetric band matrix stored by full rows: row `i` holds columns `i - b ..= i + b`.
#[derive(Debug, Clone, PartialEq)]
pub struct BandRows {
    n: usize,
    b: usize,
    data: Vec<f64>,
}

impl BandRows {
    /// `y = A x`: one short dot product per row.
    pub fn mul_vec_into(&self, x: &[f64], y: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        assert!(x.len() == n && y.len() == n, "vector lengths");
        let w = 2 * b + 1;
        for (i, yi) in y.iter_mut().enumerate() {
            let lo = i.saturating_sub(b);
            let hi = (i + b + 1).min(n);
            let row = &self.data[i * w + (lo + b - i)..i * w + (hi + b - i)];
            *yi = row.iter().zip(&x[lo..hi]).map(|(a, v)| a * v).sum();
        }
    }
}

/// A column of a matrix inverse kept only where it is not negligible: `values[k]` is entry `start + k`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WindowedColumn {
    pub start: usize,
    pub values: Vec<f64>,
}

impl WindowedColumn {
    pub fn end(&self) -> usize {
        self.start + self.values.len()
    }

    /// Entry `i` (zero outside the window).
    pub fn at(&self, i: usize) -> f64 {
        if i >= self.start && i < self.end() {
            self.values[i - self.start]
        } else {
            0.0
        }
    }

    /// `y += factor * self`.
    pub fn add_to(&self, factor: f64, y: &mut [f64]) {
        for (yi, v) in y[self.start..self.end()].iter_mut().zip(&self.values) {
            *yi += factor * v;
        }
    }
}

/// The factors of a [`SymBandMatrix`].
#[derive(Debug, Clone)]
pub struct BandLdlt {
    n: usize,
    b: usize,
    l: Vec<f64>,
    lt: Vec<f64>,
    inverse_d: Vec<f64>,
}

impl BandLdlt {
    pub fn n(&self) -> usize {
        self.n
    }

    /// Solves `A x = r` in place (`r` becomes `x`): one forward and one backward band substitution.
    #[allow(clippy::needless_range_loop)] // Two accumulators by index parity.
    pub fn solve_in_place(&self, r: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        assert_eq!(r.len(), n, "right-hand side length");
        if n == 0 {
            return;
        }
        if b == 0 {
            for (ri, d) in r.iter_mut().zip(&self.inverse_d) {
                *ri *= d;
            }
            return;
        }
        // Each substitution is a chain through the newest unknown: the older terms are summed first in two
        // independent accumulators and the newest one is subtracted last, which shortens the chain of
        // dependent floating-point operations per row from `b` to about two.
        for i in 1..n {
            let lo = i.saturating_sub(b);
            let row = &self.l[i * b + (lo + b - i)..(i + 1) * b];
            let ys = &r[lo..i];
            let m = ys.len();
            let (mut even, mut odd) = (0.0, 0.0);
            for k in 0..m - 1 {
                if k % 2 == 0 {
                    even += row[k] * ys[k];
                } else {
                    odd += row[k] * ys[k];
                }
            }
            r[i] = (r[i] - (even + odd)) - row[m - 1] * ys[m - 1];
        }
        r[n - 1] *= self.inverse_d[n - 1];
        for i in (0..n - 1).rev() {
            let hi = (i + 1 + b).min(n);
            let row = &self.lt[i * b..i * b + (hi - i - 1)];
            let xs = &r[i + 1..hi];
            let (mut even, mut odd) = (0.0, 0.0);
            for k in 1..xs.len() {
                if k % 2 == 0 {
                    even += row[k] * xs[k];
                } else {
                    odd += row[k] * xs[k];
                }
            }
            r[i] = (r[i] * self.inverse_d[i] - (even + odd)) - row[0] * xs[0];
        }
    }

    /// `A^-1 r` for `L` right-hand sides at once, stored lane by lane (`r[i][lane]`), kept where it is not
    /// negligible. `r` is zero from row `written` on. Lane `k`'s forward substitution stops at the first `b`
    /// consecutive rows at or past `from[k]` that are all at most `relative_tolerance` times `scale[k]` (the
    /// right-hand side's largest entry, say), and its rows from there on are set to zero, the right-hand side's
    /// too; returned: the row each lane is zero from. For the Newmark effective matrix this is the wave front:
    /// ahead of it the line is at rest to rounding.
    ///
    /// Each lane goes through exactly the operations of a solve of its own, in the same order (the other lanes
    /// only run alongside), so its result is the same to the bit whatever the other lanes hold; the lanes'
    /// independent chains keep the arithmetic units busy where one solve waits on its newest unknown. With
    /// `relative_tolerance = 0` it is the full solve, as [`Self::solve_in_place`] does it.
    #[allow(clippy::needless_range_loop)] // Band substitutions read clearest with explicit indices.
    #[inline(always)] // Into `Lanes::step`, which is compiled for AVX2 too.
    pub fn solve_lanes_truncated<const L: usize>(
        &self,
        r: &mut [[f64; L]],
        written: usize,
        from: [usize; L],
        relative_tolerance: f64,
        scale: [f64; L],
    ) -> [usize; L] {
        let (n, b) = (self.n, self.b);
        assert!(r.len() == n && written <= n, "right-hand side length");
        if n == 0 {
            return [0; L];
        }
        let given = from;
        let check_from = given.iter().copied().min().unwrap_or(0).min(n);
        if b == 5 && check_from > 5 {
            for i in 1..5 {
                self.forward_step(r, i);
            }
            self.forward_window(r, 5, check_from);
        } else {
            for i in 1..check_from {
                self.forward_step(r, i);
            }
        }
        let mut end = [n; L];
        let mut quiet = [0usize; L];
        let mut open = [true; L];
        let mut remaining = L;
        let mut last = n;
        for i in check_from..n {
            if i > 0 {
                self.forward_step(r, i);
            }
            let ri = &r[i];
            for k in 0..L {
                if open[k] && i >= given[k] {
                    quiet[k] = if ri[k].abs() <= relative_tolerance * scale[k] { quiet[k] + 1 } else { 0 };
                    if quiet[k] >= b.max(1) {
                        end[k] = i + 1;
                        open[k] = false;
                        remaining -= 1;
                    }
                }
            }
            if remaining == 0 {
                last = i + 1;
                break;
            }
        }
        for k in 0..L {
            for ri in &mut r[end[k]..last.max(written)] {
                ri[k] = 0.0;
            }
        }
        // The rows near the end with fewer than `b` below them, then (half-bandwidth 5) the rest with the five
        // newest unknowns held in registers.
        let windowed = if b == 5 { last.min(n.saturating_sub(5)) } else { 0 };
        for i in (windowed..last).rev() {
            if i == n - 1 || b == 0 {
                for x in r[i].iter_mut() {
                    *x *= self.inverse_d[i];
                }
            } else {
                self.backward_row(r, i);
            }
        }
        if windowed > 0 {
            let mut x = [r[windowed], r[windowed + 1], r[windowed + 2], r[windowed + 3], r[windowed + 4]];
            for i in (0..windowed).rev() {
                let row: &[f64; 5] = self.lt[i * 5..i * 5 + 5].try_into().expect("row of 5");
                let d = self.inverse_d[i];
                let mut ri = r[i];
                for k in 0..L {
                    let mut odd = 0.0;
                    odd += row[1] * x[1][k];
                    let mut even = 0.0;
                    even += row[2] * x[2][k];
                    odd += row[3] * x[3][k];
                    even += row[4] * x[4][k];
                    ri[k] = (ri[k] * d - (even + odd)) - row[0] * x[0][k];
                }
                r[i] = ri;
                x = [ri, x[0], x[1], x[2], x[3]];
            }
        }
        end
    }

    /// Rows `start..stop` (`start >= 5`) of the forward substitution at half-bandwidth 5, the five newest
    /// unknowns held in registers (a store and reload would sit in the chain of dependent operations).
    #[allow(clippy::needless_range_loop)] // The window slides along the rows; `r[i]` is read and written.
    #[inline(always)] // Into `Lanes::step`, which is compiled for AVX2 too.
    fn forward_window<const L: usize>(&self, r: &mut [[f64; L]], start: usize, stop: usize) {
        let mut y = [r[start - 5], r[start - 4], r[start - 3], r[start - 2], r[start - 1]];
        for i in start..stop {
            let row: &[f64; 5] = self.l[i * 5..i * 5 + 5].try_into().expect("row of 5");
            let mut ri = r[i];
            forward_five(row, [&y[0], &y[1], &y[2], &y[3], &y[4]], &mut ri);
            r[i] = ri;
            y = [y[1], y[2], y[3], y[4], ri];
        }
    }

    /// Row `i >= 1` of the forward substitution, every lane.
    #[inline(always)]
    fn forward_step<const L: usize>(&self, r: &mut [[f64; L]], i: usize) {
        if self.b == 5 && i >= 5 {
            let row: &[f64; 5] = self.l[i * 5..i * 5 + 5].try_into().expect("row of 5");
            let (head, tail) = r.split_at_mut(i);
            let ys: &[[f64; L]; 5] = head[i - 5..i].try_into().expect("5 rows");
            forward_five(row, [&ys[0], &ys[1], &ys[2], &ys[3], &ys[4]], &mut tail[0]);
        } else if self.b > 0 {
            self.forward_row(r, i);
        }
    }

    /// One row of the forward substitution, any bandwidth (as [`Self::solve_in_place`]).
    #[inline(always)] // Into `Lanes::step`, which is compiled for AVX2 too.
    fn forward_row<const L: usize>(&self, r: &mut [[f64; L]], i: usize) {
        let b = self.b;
        let lo = i.saturating_sub(b);
        let row = &self.l[i * b + (lo + b - i)..(i + 1) * b];
        let m = i - lo;
        let (head, tail) = r.split_at_mut(i);
        let ys = &head[lo..i];
        let (mut even, mut odd) = ([0.0; L], [0.0; L]);
        for k in 0..m - 1 {
            let acc = if k % 2 == 0 { &mut even } else { &mut odd };
            for lane in 0..L {
                acc[lane] += row[k] * ys[k][lane];
            }
        }
        let ri = &mut tail[0];
        for lane in 0..L {
            ri[lane] = (ri[lane] - (even[lane] + odd[lane])) - row[m - 1] * ys[m - 1][lane];
        }
    }

    /// One row of the backward substitution below the last, any bandwidth (as [`Self::solve_in_place`]).
    #[inline(always)] // Into `Lanes::step`, which is compiled for AVX2 too.
    fn backward_row<const L: usize>(&self, r: &mut [[f64; L]], i: usize) {
        let (n, b) = (self.n, self.b);
        let hi = (i + 1 + b).min(n);
        let row = &self.lt[i * b..i * b + (hi - i - 1)];
        let (head, tail) = r.split_at_mut(i + 1);
        let xs = &tail[..hi - i - 1];
        let (mut even, mut odd) = ([0.0; L], [0.0; L]);
        for k in 1..xs.len() {
            let acc = if k % 2 == 0 { &mut even } else { &mut odd };
            for lane in 0..L {
                acc[lane] += row[k] * xs[k][lane];
            }
        }
        let d = self.inverse_d[i];
        let ri = &mut head[i];
        for lane in 0..L {
            ri[lane] = (ri[lane] * d - (even[lane] + odd[lane])) - row[0] * xs[0][lane];
        }
    }

    pub fn solve(&self, r: &[f64]) -> Vec<f64> {
        let mut x = r.to_vec();
        self.solve_in_place(&mut x);
        x
    }

    #[allow(clippy::needless_range_loop)] // Band substitutions read clearest with explicit indices.
    /// `A^-1 r` for a right-hand side `r` that is zero outside `first .. first + entries.len()`, kept where it
    /// is not negligible. For matrices whose inverse decays quickly away from the diagonal (the Newmark
    /// effective matrix: the string part decays within `c dt / 2`, the consistent mass's inverse by a
    /// constant factor per element), each substitution stops once `b` consecutive entries
    /// fall below `relative_tolerance` times the largest, so the cost follows the decay length, not `n`.
    /// With `relative_tolerance = 0` the result is the full solve. `scratch` must be all zeros (or empty) on
    /// entry and is left all zeros.
    pub fn solve_local(
        &self,
        first: usize,
        entries: &[f64],
        relative_tolerance: f64,
        scratch: &mut Vec<f64>,
    ) -> WindowedColumn {
        let (n, b) = (self.n, self.b);
        let last_given = first + entries.len();
        assert!(!entries.is_empty() && last_given <= n, "right-hand side outside the matrix");
        if scratch.len() != n {
            *scratch = vec![0.0; n];
        }
        let w = scratch.as_mut_slice();
        w[first..last_given].copy_from_slice(entries);
        let mut peak = 0.0f64;
        let mut quiet = 0usize;
        let mut end = n;
        for i in first..n {
            let lo = i.saturating_sub(b).max(first);
            let mut s = w[i];
            for k in lo..i {
                s -= self.l[i * b + (k + b - i)] * w[k];
            }
            w[i] = s;
            peak = peak.max(s.abs());
            quiet = if s.abs() <= relative_tolerance * peak { quiet + 1 } else { 0 };
            if i + 1 >= last_given && quiet >= b.max(1) {
                end = i + 1;
                break;
            }
        }
        for i in first..end {
            w[i] *= self.inverse_d[i];
        }
        let mut start = 0;
        let mut quiet = 0usize;
        let mut peak = 0.0f64;
        for i in (0..end).rev() {
            let xi = w[i];
            peak = peak.max(xi.abs());
            if i < first {
                quiet = if xi.abs() <= relative_tolerance * peak { quiet + 1 } else { 0 };
                if quiet >= b.max(1) {
                    start = i;
                    break;
                }
            }
            let lo = i.saturating_sub(b);
            for k in lo..i {
                w[k] -= self.l[i * b + (k + b - i)] * xi;
            }
        }
        let values = w[start..end].to_vec();
        w[start.saturating_sub(b)..end].fill(0.0);
        WindowedColumn { start, values }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random SPD band matrix: a diagonally dominant one.
    fn spd(n: usize, b: usize, diagonal: f64) -> SymBandMatrix {
        let mut a = SymBandMatrix::zeros(n, b);
        let mut seed = 99u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for i in 0..n {
            for j in i.saturating_sub(b)..i {
                a.add(i, j, next());
            }
            a.add(i, i, diagonal + next().abs());
        }
        a
    }

    #[test]
    fn solves_like_the_general_band_lu() {
        for &(n, b) in &[(1, 0), (7, 1), (50, 5), (64, 7), (30, 12)] {
            let a = spd(n, b, 2.0 * b as f64 + 0.5);
            let mut g = crate::linalg::BandMatrix::zeros(n, b, b);
            for i in 0..n {
                for j in i.saturating_sub(b)..(i + b + 1).min(n) {
                    g.add(i, j, a.get(i, j));
                }
            }
            let r: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).cos()).collect();
            let x = a.factor().unwrap().solve(&r);
            let reference = g.factor().unwrap().solve(&r);
            for i in 0..n {
                assert!((x[i] - reference[i]).abs() <= 1e-12 * (1.0 + reference[i].abs()), "{n} {b} x[{i}]");
            }
            let back = a.mul_vec(&x);
            let mut again = vec![0.0; n];
            a.rows().mul_vec_into(&x, &mut again);
            for i in 0..n {
                assert!((again[i] - back[i]).abs() <= 1e-13 * (1.0 + back[i].abs()));
            }
            for i in 0..n {
                assert!((back[i] - r[i]).abs() <= 1e-12 * (1.0 + r[i].abs()));
            }
        }
    }

    #[test]
    fn a_local_solve_matches_the_full_one_where_it_keeps_entries() {
        // Strongly diagonal: the inverse decays by about a factor 5 per row.
        let (n, b) = (400, 5);
        let a = spd(n, b, 12.0);
        let f = a.factor().unwrap();
        let mut work = Vec::new();
        for &(first, ref entries) in
            &[(0usize, vec![1.0]), (200, vec![0.3, -1.0, 0.5, 2.0]), (397, vec![1.0, 1.0, 1.0])]
        {
            let mut r = vec![0.0; n];
            r[first..first + entries.len()].copy_from_slice(entries);
            let full = f.solve(&r);
            let local = f.solve_local(first, entries, 1e-17, &mut work);
            assert!(work.iter().all(|&v| v == 0.0), "scratch left clean");
            assert!(local.values.len() < n / 2, "the window follows the decay, {} entries", local.values.len());
            let peak = full.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, v) in full.iter().enumerate() {
                // Truncation below 1e-17 of the peak plus rounding.
                assert!((local.at(i) - v).abs() <= 1e-14 * peak, "{first}: entry {i}: {} vs {v}", local.at(i));
            }
            let exact = f.solve_local(first, entries, 0.0, &mut work);
            assert_eq!(exact.start, 0);
            assert_eq!(exact.values.len(), n);
        }
    }

    /// Lane `k` of `lanes`, as a vector.
    fn lane<const L: usize>(lanes: &[[f64; L]], k: usize) -> Vec<f64> {
        lanes.iter().map(|v| v[k]).collect()
    }

    #[test]
    fn lanes_solve_as_one_solve_each_to_the_bit_and_stop_at_the_front() {
        for &(n, b) in &[(1, 0), (7, 1), (9, 5), (50, 5), (64, 7), (300, 5)] {
            let f = spd(n, b, 2.0 * b as f64 + 0.5).factor().unwrap();
            let rhs = |k: usize| -> Vec<f64> { (0..n).map(|i| ((i * (k + 3)) as f64 * 0.37).cos()).collect() };
            let mut lanes: Vec<[f64; 3]> = (0..n).map(|i| [rhs(0)[i], rhs(1)[i], rhs(2)[i]]).collect();
            let ends = f.solve_lanes_truncated(&mut lanes, n, [0; 3], 0.0, [1.0; 3]);
            assert_eq!(ends, [n; 3], "{n} {b}: no truncation with a zero tolerance");
            for k in 0..3 {
                let mut single = rhs(k);
                f.solve_in_place(&mut single);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&lane(&lanes, k)), bits(&single), "{n} {b}: lane {k}");
            }
        }
        // Right-hand sides that end early: each lane stops where its solution has decayed to 1e-17 of its
        // right-hand side, the same with or without the other lanes, and within rounding of the full solve.
        let (n, b) = (600, 5);
        let f = spd(n, b, 12.0).factor().unwrap();
        let supports = [40usize, 150, 333];
        let rhs = |k: usize| -> Vec<f64> {
            (0..n).map(|i| if i < supports[k] { (i as f64 * 0.3).sin() + 1.5 } else { 0.0 }).collect()
        };
        let mut lanes: Vec<[f64; 3]> = (0..n).map(|i| [rhs(0)[i], rhs(1)[i], rhs(2)[i]]).collect();
        let ends = f.solve_lanes_truncated(&mut lanes, 333, supports, 1e-17, [2.5; 3]);
        for k in 0..3 {
            assert!(ends[k] > supports[k] && ends[k] < supports[k] + 60, "lane {k} ends at {}", ends[k]);
            assert!(lane(&lanes, k)[ends[k]..].iter().all(|&v| v == 0.0));
            let mut alone = vec![[0.0; 1]; n];
            for (a, v) in alone.iter_mut().zip(rhs(k)) {
                a[0] = v;
            }
            let end = f.solve_lanes_truncated(&mut alone, supports[k], [supports[k]], 1e-17, [2.5]);
            assert_eq!(end[0], ends[k]);
            assert!(alone.iter().zip(&lanes).all(|(a, l)| a[0].to_bits() == l[k].to_bits()), "lane {k} alone");
            let full = f.solve(&rhs(k));
            let peak = full.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, v) in full.iter().enumerate() {
                assert!((lanes[i][k] - v).abs() <= 1e-15 * peak, "lane {k}, row {i}: {} vs {v}", lanes[i][k]);
            }
        }
    }

    #[test]
    fn isolate_fixes_a_row() {
        let mut a = spd(10, 3, 8.0);
        a.isolate(4, 1.0);
        for j in 0..10 {
            assert_eq!(a.get(4, j), if j == 4 { 1.0 } else { 0.0 });
        }
        assert!(matches!(SymBandMatrix::zeros(3, 1).factor(), Err(NotPositiveDefinite { row: 0, .. })));
    }
}
