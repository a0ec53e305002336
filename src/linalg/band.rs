//! A square band matrix and its LU factorisation with partial pivoting (the algorithm of LAPACK `dgbtrf`, stored
//! by rows). Row `i` holds columns `i - kl ..= i + ku + kl`: the extra `kl` columns take the fill-in that row
//! exchanges bring.

/// A zero pivot: the matrix is singular (to working precision) at this column.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the band matrix is singular at column {column}")]
pub struct SingularMatrix {
    pub column: usize,
}

/// An `n x n` matrix with `kl` sub- and `ku` super-diagonals.
#[derive(Debug, Clone, PartialEq)]
pub struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    width: usize,
    data: Vec<f64>,
}

impl BandMatrix {
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        let width = 2 * kl + ku + 1;
        BandMatrix { n, kl, ku, width, data: vec![0.0; n * width] }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    pub fn bandwidths(&self) -> (usize, usize) {
        (self.kl, self.ku)
    }

    fn slot(&self, i: usize, j: usize) -> Option<usize> {
        let offset = (j + self.kl).checked_sub(i)?;
        (i < self.n && j < self.n && offset < self.width).then(|| i * self.width + offset)
    }

    /// Whether `(i, j)` lies inside the band (`-kl <= j - i <= ku`).
    pub fn in_band(&self, i: usize, j: usize) -> bool {
        i < self.n && j < self.n && j + self.kl >= i && j <= i + self.ku
    }

    /// Entry `(i, j)`; zero outside the band.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.slot(i, j).map_or(0.0, |s| self.data[s])
    }

    /// Adds `value` to `(i, j)`. Panics outside the band: that is a numbering bug, not a data error.
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        assert!(self.in_band(i, j), "({i}, {j}) is outside the band (kl {}, ku {})", self.kl, self.ku);
        let s = self.slot(i, j).expect("in band");
        self.data[s] += value;
    }

    /// Sets every entry to zero, keeping the shape.
    pub fn clear(&mut self) {
        self.data.fill(0.0);
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                let lo = i.saturating_sub(self.kl);
                let hi = (i + self.ku).min(self.n - 1);
                (lo..=hi).map(|j| self.get(i, j) * x[j]).sum()
            })
            .collect()
    }

    /// LU with partial pivoting, in place.
    pub fn factor(mut self) -> Result<BandLu, SingularMatrix> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let mut pivots = vec![0usize; n];
        let mut lower = vec![0.0; n * kl.max(1)];
        let scale = self.data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let w = self.width;
        // Entry (i, j) lives at i * w + (j + kl - i).
        let at = |i: usize, j: usize| i * w + j + kl - i;
        for k in 0..n {
            let last_row = (k + kl).min(n - 1);
            let last_col = (k + kl + ku).min(n - 1);
            let mut p = k;
            let mut best = self.data[at(k, k)].abs();
            for i in k + 1..=last_row {
                let v = self.data[at(i, k)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best <= scale * f64::EPSILON * 1e-3 || best == 0.0 {
                return Err(SingularMatrix { column: k });
            }
            pivots[k] = p;
            if p != k {
                for j in k..=last_col {
                    self.data.swap(at(k, j), at(p, j));
                }
            }
            let row_k = at(k, k);
            let pivot = self.data[row_k];
            let span = last_col - k;
            for i in k + 1..=last_row {
                let row_i = at(i, k);
                let m = self.data[row_i] / pivot;
                self.data[row_i] = 0.0;
                lower[k * kl.max(1) + (i - k - 1)] = m;
                if m != 0.0 {
                    let (head, tail) = self.data.split_at_mut(row_i);
                    let source = &head[row_k + 1..=row_k + span];
                    for (t, s) in tail[1..=span].iter_mut().zip(source) {
                        *t -= m * s;
                    }
                }
            }
        }
        Ok(BandLu { u: self, lower, pivots })
    }
}

/// The factors of a [`BandMatrix`]: solve many right-hand sides with one factorisation.
#[derive(Debug, Clone)]
pub struct BandLu {
    u: BandMatrix,
    lower: Vec<f64>,
    pivots: Vec<usize>,
}

impl BandLu {
    pub fn n(&self) -> usize {
        self.u.n
    }

    /// Solves `A x = b` in place (`b` becomes `x`).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let (n, kl, ku) = (self.u.n, self.u.kl, self.u.ku);
        assert_eq!(b.len(), n, "right-hand side length");
        for k in 0..n {
            let p = self.pivots[k];
            if p != k {
                b.swap(k, p);
            }
            let bk = b[k];
            if bk != 0.0 {
                let last_row = (k + kl).min(n - 1);
                let multipliers = &self.lower[k * kl.max(1)..];
                for (bi, m) in b[k + 1..=last_row].iter_mut().zip(multipliers) {
                    *bi -= m * bk;
                }
            }
        }
        let w = self.u.width;
        for k in (0..n).rev() {
            let last_col = (k + kl + ku).min(n - 1);
            let row = k * w + kl;
            let mut s = b[k];
            for t in 1..=last_col - k {
                s -= self.u.data[row + t] * b[k + t];
            }
            b[k] = s / self.u.data[row];
        }
    }

    /// Gives back the storage (holding the factors) for the next matrix of the same shape.
    pub fn into_matrix(self) -> BandMatrix {
        self.u
    }

    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut x = b.to_vec();
        self.solve_in_place(&mut x);
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A band matrix that needs pivoting: off-diagonal entries often larger than the diagonal.
    fn awkward(n: usize, kl: usize, ku: usize) -> BandMatrix {
        let mut a = BandMatrix::zeros(n, kl, ku);
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                let v = if i == j { 0.2 + 0.3 * next().abs() } else { next() };
                a.add(i, j, v);
            }
        }
        a
    }

    /// Dense Gaussian elimination with partial pivoting: the naive reference.
    fn dense_solve(a: &BandMatrix, b: &[f64]) -> Vec<f64> {
        let n = a.n();
        let mut m: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| a.get(i, j)).collect()).collect();
        let mut x = b.to_vec();
        for k in 0..n {
            let p = (k..n).max_by(|&i, &j| m[i][k].abs().total_cmp(&m[j][k].abs())).unwrap();
            m.swap(k, p);
            x.swap(k, p);
            for i in k + 1..n {
                let f = m[i][k] / m[k][k];
                let pivot_row = m[k].clone();
                for (mij, mkj) in m[i][k..].iter_mut().zip(&pivot_row[k..]) {
                    *mij -= f * mkj;
                }
                x[i] -= f * x[k];
            }
        }
        for k in (0..n).rev() {
            let s: f64 = (k + 1..n).map(|j| m[k][j] * x[j]).sum();
            x[k] = (x[k] - s) / m[k][k];
        }
        x
    }

    #[test]
    fn solves_like_dense_elimination_for_several_band_shapes() {
        for &(n, kl, ku) in &[(1, 0, 0), (5, 1, 1), (40, 3, 5), (57, 6, 2), (30, 0, 4), (33, 4, 0)] {
            let a = awkward(n, kl, ku);
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() + 1.0).collect();
            let reference = dense_solve(&a, &b);
            let x = a.clone().factor().unwrap().solve(&b);
            let r = a.mul_vec(&x);
            let size: Vec<f64> = (0..n).map(|i| (0..n).map(|j| (a.get(i, j) * x[j]).abs()).sum()).collect();
            for i in 0..n {
                // Backward stable: the residual is rounding (n eps times a modest growth factor) relative to the terms summed.
                assert!(
                    (r[i] - b[i]).abs() <= 1e-11 * size[i],
                    "{n} {kl} {ku} residual {i}: {} of {}",
                    r[i] - b[i],
                    size[i]
                );
                assert!((x[i] - reference[i]).abs() <= 1e-8 * (1.0 + reference[i].abs()), "{n} {kl} {ku} x[{i}]");
            }
        }
    }

    #[test]
    fn a_singular_matrix_names_its_column() {
        let mut a = BandMatrix::zeros(4, 1, 1);
        for i in 0..4 {
            a.add(i, i, 1.0);
        }
        a.add(2, 2, -1.0);
        assert_eq!(a.factor().unwrap_err(), SingularMatrix { column: 2 });
    }
}
