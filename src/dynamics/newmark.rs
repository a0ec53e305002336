//! Newmark's average-acceleration rule (gamma = 1/2, beta = 1/4: implicit, unconditionally stable, no numerical
//! damping, second order), in the constants of Bathe's textbook form:
//!
//! `K_eff = K + a0 M + a1 C`, `r = F + M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a)`,
//! `a' = a0 (u' - u) - a2 v - a3 a`, `v' = v + a6 a + a7 a'`.

/// The integration constants for one time step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Newmark {
    pub dt: f64,
    pub a0: f64,
    pub a1: f64,
    pub a2: f64,
    pub a3: f64,
    pub a4: f64,
    pub a5: f64,
    pub a6: f64,
    pub a7: f64,
}

impl Newmark {
    pub fn average_acceleration(dt: f64) -> Self {
        let (gamma, beta) = (0.5, 0.25);
        Newmark {
            dt,
            a0: 1.0 / (beta * dt * dt),
            a1: gamma / (beta * dt),
            a2: 1.0 / (beta * dt),
            a3: 1.0 / (2.0 * beta) - 1.0,
            a4: gamma / beta - 1.0,
            a5: dt / 2.0 * (gamma / beta - 2.0),
            a6: dt * (1.0 - gamma),
            a7: gamma * dt,
        }
    }
}

/// A small dense system `M y'' + C y' + K y = f` (the pantograph) stepped by the same rule.
#[derive(Debug, Clone)]
pub struct DenseNewmark {
    n: usize,
    nm: Newmark,
    m: Vec<f64>,
    c: Vec<f64>,
    /// `K_eff^-1`.
    inverse: Vec<f64>,
    pub y: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    rhs: Vec<f64>,
    /// `K_eff^-1 r` without the step's force.
    predicted: Vec<f64>,
}

impl DenseNewmark {
    /// At rest (`y = v = a = 0`, which must be an equilibrium of the forces applied later). `None` if the
    /// effective matrix is singular.
    pub fn new(m: Vec<f64>, c: Vec<f64>, k: &[f64], n: usize, nm: Newmark) -> Option<Self> {
        let keff: Vec<f64> = (0..n * n).map(|i| k[i] + nm.a0 * m[i] + nm.a1 * c[i]).collect();
        let inverse = super::pantograph::inverse(&keff, n)?;
        Some(DenseNewmark {
            n,
            nm,
            m,
            c,
            inverse,
            y: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            rhs: vec![0.0; n],
            predicted: vec![0.0; n],
        })
    }

    /// `(K_eff^-1)_{ij}`: the displacement of `i` per unit force on `j` within one step.
    pub fn flexibility(&self, i: usize, j: usize) -> f64 {
        self.inverse[i * self.n + j]
    }

    /// Computes the step's displacement with no force; returns it (`y'` = this + flexibility * force).
    pub fn predict(&mut self) -> &[f64] {
        let (n, nm) = (self.n, self.nm);
        for i in 0..n {
            let mut s = 0.0;
            for j in 0..n {
                let p = nm.a0 * self.y[j] + nm.a2 * self.v[j] + nm.a3 * self.a[j];
                let q = nm.a1 * self.y[j] + nm.a4 * self.v[j] + nm.a5 * self.a[j];
                s += self.m[i * n + j] * p + self.c[i * n + j] * q;
            }
            self.rhs[i] = s;
        }
        for i in 0..n {
            self.predicted[i] = (0..n).map(|j| self.inverse[i * n + j] * self.rhs[j]).sum();
        }
        &self.predicted
    }

    /// Completes the step with the force `f` (the force at the end of the step).
    pub fn finish(&mut self, f: &[f64]) {
        let (n, nm) = (self.n, self.nm);
        for i in 0..n {
            let y_new = self.predicted[i] + (0..n).map(|j| self.inverse[i * n + j] * f[j]).sum::<f64>();
            let a_new = nm.a0 * (y_new - self.y[i]) - nm.a2 * self.v[i] - nm.a3 * self.a[i];
            self.v[i] += nm.a6 * self.a[i] + nm.a7 * a_new;
            self.a[i] = a_new;
            self.y[i] = y_new;
        }
    }
}
