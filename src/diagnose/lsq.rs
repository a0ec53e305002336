//! Linear least squares with covariances, by Householder QR (nalgebra): never the normal equations, whose
//! condition number is the square of the design's.
//!
//! Two covariances: the classical `s^2 (X^T X)^-1` with `s^2 = SSE / (n - p)`, and a cluster-robust one
//! (`(X^T X)^-1 [sum_c X_c^T r_c r_c^T X_c] (X^T X)^-1` with clusters such as spans), for residuals that are
//! correlated within a span, as the measured wire's are.

use nalgebra::{DMatrix, DVector};

/// A fit: parameters, their covariance and the residual.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub params: Vec<f64>,
    /// Covariance of the parameters (row-major, p x p).
    pub cov: Vec<f64>,
    pub sse: f64,
    /// Degrees of freedom, n - p.
    pub dof: usize,
    pub residual: Vec<f64>,
}

impl Fit {
    pub fn se(&self, i: usize) -> f64 {
        self.cov[i * self.params.len() + i].max(0.0).sqrt()
    }

    /// The 95 % interval of parameter `i` (normal quantile 1.96).
    pub fn bounds(&self, i: usize) -> (f64, f64) {
        let (p, s) = (self.params[i], self.se(i));
        (p - 1.96 * s, p + 1.96 * s)
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LsqError {
    #[error("least squares: {rows} observation(s) for {params} parameter(s)")]
    TooFew { rows: usize, params: usize },
    #[error("least squares: the regressors are linearly dependent (column {column} adds nothing)")]
    Singular { column: usize },
}

/// Fits `y ~ X p` with `columns` the columns of `X` (each `y.len()` long). `clusters`: a cluster id per row
/// for the cluster-robust covariance; `None` for the classical one.
pub fn fit(columns: &[Vec<f64>], y: &[f64], clusters: Option<&[usize]>) -> Result<Fit, LsqError> {
    let (n, p) = (y.len(), columns.len());
    if n <= p || p == 0 {
        return Err(LsqError::TooFew { rows: n, params: p });
    }
    let x = DMatrix::from_fn(n, p, |i, j| columns[j][i]);
    let qr = x.clone().qr();
    let r = qr.r();
    let scale = (0..p).map(|j| r[(j, j)].abs()).fold(0.0, f64::max);
    if let Some(column) = (0..p).find(|&j| r[(j, j)].abs() <= 1e-10 * scale) {
        return Err(LsqError::Singular { column });
    }
    let qty = qr.q().transpose() * DVector::from_column_slice(y);
    let params = r.solve_upper_triangular(&qty).ok_or(LsqError::Singular { column: p - 1 })?;
    let residual: Vec<f64> = (DVector::from_column_slice(y) - &x * &params).iter().copied().collect();
    let sse: f64 = residual.iter().map(|v| v * v).sum();
    let rinv = r.clone().try_inverse().ok_or(LsqError::Singular { column: p - 1 })?;
    let xtx_inv = &rinv * rinv.transpose();
    let cov = match clusters {
        None => xtx_inv * (sse / (n - p) as f64),
        Some(ids) => {
            let groups = ids.iter().copied().max().map_or(0, |m| m + 1);
            let mut scores = vec![DVector::<f64>::zeros(p); groups];
            for i in 0..n {
                for j in 0..p {
                    scores[ids[i]][j] += columns[j][i] * residual[i];
                }
            }
            let meat = scores.iter().fold(DMatrix::<f64>::zeros(p, p), |m, s| m + s * s.transpose());
            // Small-sample correction G / (G - 1).
            let g = scores.iter().filter(|s| s.iter().any(|v| *v != 0.0)).count().max(2) as f64;
            &xtx_inv * meat * &xtx_inv * (g / (g - 1.0))
        }
    };
    Ok(Fit {
        params: params.iter().copied().collect(),
        cov: (0..p * p).map(|k| cov[(k / p, k % p)]).collect(),
        sse,
        dof: n - p,
        residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_recovered_with_the_textbook_standard_errors() {
        // y = 2 + 3 x + e, e alternating +-0.1: SSE and the classical covariance by hand.
        let x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let e: Vec<f64> = (0..10).map(|i| if i % 2 == 0 { 0.1 } else { -0.1 }).collect();
        let y: Vec<f64> = x.iter().zip(&e).map(|(x, e)| 2.0 + 3.0 * x + e).collect();
        let f = fit(&[vec![1.0; 10], x.clone()], &y, None).unwrap();
        // Ordinary least squares by the closed form for a line.
        let (n, sx, sxx) = (10.0, x.iter().sum::<f64>(), x.iter().map(|v| v * v).sum::<f64>());
        let (sy, sxy) = (y.iter().sum::<f64>(), x.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>());
        let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        let a = (sy - b * sx) / n;
        assert!((f.params[0] - a).abs() < 1e-12 && (f.params[1] - b).abs() < 1e-12);
        let s2 = f.sse / 8.0;
        let var_b = s2 * n / (n * sxx - sx * sx);
        assert!((f.se(1) - var_b.sqrt()).abs() < 1e-12);
        assert_eq!(
            fit(&[x.clone(), x.iter().map(|v| 2.0 * v).collect()], &y, None),
            Err(LsqError::Singular { column: 1 })
        );
        assert!(matches!(fit(std::slice::from_ref(&x), &y[..1], None), Err(LsqError::TooFew { .. })));
    }

    #[test]
    fn the_cluster_robust_covariance_sees_correlated_residuals() {
        // Each cluster of 20 rows shares one offset: the classical standard error of the mean is far too small.
        let y: Vec<f64> =
            (0..200).map(|i| if (i / 20) % 2 == 0 { 1.0 } else { -1.0 } + 0.01 * ((i * 7) % 3) as f64).collect();
        let ids: Vec<usize> = (0..200).map(|i| i / 20).collect();
        let classical = fit(&[vec![1.0; 200]], &y, None).unwrap();
        let robust = fit(&[vec![1.0; 200]], &y, Some(&ids)).unwrap();
        assert!(robust.se(0) > 3.0 * classical.se(0), "{} vs {}", robust.se(0), classical.se(0));
    }
}
