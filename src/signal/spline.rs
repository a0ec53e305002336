//! Not-a-knot cubic spline through scattered knots, evaluated on the sample grid `0, 1, ..., n-1`.
//!
//! The second derivatives (moments) solve a tridiagonal system in O(k) for k knots (the not-a-knot rows are
//! folded into the first and last interior rows); evaluation is O(n) with one cubic per interval in Horner form.
//! Fewer than four knots fall back to the interpolating parabola (3) or line (2), which is what the not-a-knot
//! condition reduces to, as in MATLAB `spline` and scipy `CubicSpline`. Outside the knots the end pieces are
//! extended (extrapolation).

/// Scratch space, reused across calls so the hot loop does not allocate.
#[derive(Debug, Default, Clone)]
pub struct SplineWorkspace {
    h: Vec<f64>,
    delta: Vec<f64>,
    sub: Vec<f64>,
    diag: Vec<f64>,
    sup: Vec<f64>,
    rhs: Vec<f64>,
    moments: Vec<f64>,
}

/// Writes the spline through `(x[i], y[i])` at positions `0, 1, ..., out.len()-1` into `out`.
///
/// `x` must be strictly increasing, with at least one knot. One knot gives a constant.
pub fn spline_into(x: &[f64], y: &[f64], out: &mut [f64], ws: &mut SplineWorkspace) {
    debug_assert_eq!(x.len(), y.len());
    debug_assert!(x.windows(2).all(|w| w[1] > w[0]), "knots must increase");
    match x.len() {
        0 => out.fill(0.0),
        1 => out.fill(y[0]),
        2 => {
            let slope = (y[1] - y[0]) / (x[1] - x[0]);
            for (t, o) in out.iter_mut().enumerate() {
                *o = y[0] + slope * (t as f64 - x[0]);
            }
        }
        3 => {
            // Newton form of the parabola through three points.
            let d01 = (y[1] - y[0]) / (x[1] - x[0]);
            let d12 = (y[2] - y[1]) / (x[2] - x[1]);
            let c = (d12 - d01) / (x[2] - x[0]);
            for (t, o) in out.iter_mut().enumerate() {
                let t = t as f64;
                *o = y[0] + (t - x[0]) * (d01 + c * (t - x[1]));
            }
        }
        _ => {
            moments(x, y, ws);
            evaluate(x, y, &ws.moments, out);
        }
    }
}

/// Convenience form: a new vector of `n` samples.
pub fn spline(x: &[f64], y: &[f64], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    spline_into(x, y, &mut out, &mut SplineWorkspace::default());
    out
}

/// Second derivatives at the knots for the not-a-knot spline (k >= 4 knots).
fn moments(x: &[f64], y: &[f64], ws: &mut SplineWorkspace) {
    let k = x.len();
    ws.h.clear();
    ws.delta.clear();
    for i in 0..k - 1 {
        let h = x[i + 1] - x[i];
        ws.h.push(h);
        ws.delta.push((y[i + 1] - y[i]) / h);
    }
    let (h, d) = (&ws.h, &ws.delta);
    // Unknowns M_1 .. M_{k-2}: row i is h[i-1] M_{i-1} + 2 (h[i-1] + h[i]) M_i + h[i] M_{i+1} = 6 (d[i] - d[i-1]).
    let m = k - 2;
    for v in [&mut ws.sub, &mut ws.diag, &mut ws.sup, &mut ws.rhs] {
        v.clear();
        v.resize(m, 0.0);
    }
    for r in 0..m {
        let i = r + 1;
        ws.sub[r] = h[i - 1];
        ws.diag[r] = 2.0 * (h[i - 1] + h[i]);
        ws.sup[r] = h[i];
        ws.rhs[r] = 6.0 * (d[i] - d[i - 1]);
    }
    // Not-a-knot at x_1: M_0 = ((h0 + h1) M_1 - h0 M_2) / h1, folded into row 1.
    let (h0, h1) = (h[0], h[1]);
    ws.diag[0] += h0 * (h0 + h1) / h1;
    ws.sup[0] -= h0 * h0 / h1;
    // Not-a-knot at x_{k-2}: M_{k-1} = ((a + b) M_{k-2} - b M_{k-3}) / a with a = h[k-3], b = h[k-2].
    let (a, b) = (h[k - 3], h[k - 2]);
    ws.diag[m - 1] += b * (a + b) / a;
    ws.sub[m - 1] -= b * b / a;
    // Thomas algorithm (forward sweep into sup/rhs, back substitution into moments).
    let (sub, diag, sup, rhs) = (&ws.sub, &mut ws.diag, &mut ws.sup, &mut ws.rhs);
    for r in 1..m {
        let w = sub[r] / diag[r - 1];
        diag[r] -= w * sup[r - 1];
        rhs[r] -= w * rhs[r - 1];
    }
    ws.moments.clear();
    ws.moments.resize(k, 0.0);
    let mo = &mut ws.moments;
    mo[m] = rhs[m - 1] / diag[m - 1];
    for r in (0..m - 1).rev() {
        mo[r + 1] = (rhs[r] - sup[r] * mo[r + 2]) / diag[r];
    }
    mo[0] = ((h0 + h1) * mo[1] - h0 * mo[2]) / h1;
    mo[k - 1] = ((a + b) * mo[k - 2] - b * mo[k - 3]) / a;
}

/// Evaluates the piecewise cubic at integer positions, interval by interval.
fn evaluate(x: &[f64], y: &[f64], m: &[f64], out: &mut [f64]) {
    let k = x.len();
    let n = out.len();
    let mut t = 0usize;
    for i in 0..k - 1 {
        let h = x[i + 1] - x[i];
        let b = (y[i + 1] - y[i]) / h - h * (2.0 * m[i] + m[i + 1]) / 6.0;
        let c = 0.5 * m[i];
        let d = (m[i + 1] - m[i]) / (6.0 * h);
        // This piece covers t < x[i+1], or everything up to the end for the last piece.
        let end = if i + 2 == k { n } else { (x[i + 1].ceil().max(0.0) as usize).min(n) };
        while t < end {
            let u = t as f64 - x[i];
            out[t] = y[i] + u * (b + u * (c + u * d));
            t += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubics_are_reproduced_exactly_by_not_a_knot() {
        // A not-a-knot spline reproduces any cubic: the closed form is the oracle.
        let f = |t: f64| 0.3 - 1.2 * t + 0.05 * t * t - 0.002 * t * t * t;
        let x = [-2.5, 0.0, 3.0, 4.0, 9.0, 13.0, 20.0, 31.5];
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
        moments(&x, &y, &mut ws);
        for (m, e) in ws.moments.iter().zip(&dense) {
            assert!((m - e).abs() < 1e-12 * (1.0 + e.abs()), "{m} vs {e}");
        }
    }
}
