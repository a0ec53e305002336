//! Student's t quantiles for confidence bounds, from the regularized incomplete beta function; chi-square tail
//! probabilities from the regularized incomplete gamma function.

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, n = 9; relative error about 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return (std::f64::consts::PI / libm::sin(std::f64::consts::PI * x)).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let a = G.iter().enumerate().skip(1).fold(G[0], |a, (i, g)| a + g / (x + i as f64));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * libm::log(t) - t + libm::log(a)
}

/// Regularized incomplete beta I_x(a, b) by Lentz's continued fraction.
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front = libm::exp(ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * libm::log(x) + b * libm::log(1.0 - x));
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(1.0 - x, b, a);
    }
    const TINY: f64 = 1e-300;
    let (mut c, mut d) = (1.0, 1.0 - (a + b) * x / (a + 1.0));
    d = if d.abs() < TINY { TINY } else { d };
    d = 1.0 / d;
    let mut h = d;
    for m in 1..500 {
        let m = m as f64;
        for numerator in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            d = 1.0 + numerator * d;
            d = if d.abs() < TINY { TINY } else { d };
            c = 1.0 + numerator / c;
            c = if c.abs() < TINY { TINY } else { c };
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-16 {
            break;
        }
    }
    front * h / a
}

/// P(X > x) for a chi-square variable with `k` degrees of freedom: the regularized upper incomplete gamma
/// `Q(k/2, x/2)`, by its series below `a + 1` and Lentz's continued fraction above (Numerical Recipes 6.2).
pub fn chi_square_sf(x: f64, k: usize) -> f64 {
    let (a, x) = (0.5 * k as f64, 0.5 * x);
    // x NaN or at most 0: no mass above it.
    if x.is_nan() || x <= 0.0 || k == 0 {
        return 1.0;
    }
    let front = libm::exp(-x + a * libm::log(x) - ln_gamma(a));
    if x < a + 1.0 {
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - front * sum).clamp(0.0, 1.0)
    } else {
        const TINY: f64 = 1e-300;
        let mut b = x + 1.0 - a;
        let (mut c, mut d) = (1.0 / TINY, 1.0 / b);
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            d = if d.abs() < TINY { TINY } else { d };
            c = b + an / c;
            c = if c.abs() < TINY { TINY } else { c };
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (front * h).clamp(0.0, 1.0)
    }
}

/// P(T <= t) for Student's t with `nu` degrees of freedom.
pub fn student_t_cdf(t: f64, nu: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(nu / (nu + t * t), 0.5 * nu, 0.5);
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// Student's t density.
fn student_t_pdf(t: f64, nu: f64) -> f64 {
    libm::exp(
        ln_gamma(0.5 * (nu + 1.0))
            - ln_gamma(0.5 * nu)
            - 0.5 * libm::log(nu * std::f64::consts::PI)
            - 0.5 * (nu + 1.0) * libm::log(1.0 + t * t / nu),
    )
}

thread_local! {
    /// Recent quantiles: a live refit asks for the same few (p, nu) again and again.
    static RECENT: std::cell::RefCell<Vec<((u64, u64), f64)>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The `p` quantile of Student's t with `nu` degrees of freedom (0 < p < 1), remembered per thread.
pub fn student_t_quantile(p: f64, nu: f64) -> f64 {
    let key = (p.to_bits(), nu.to_bits());
    if let Some(q) = RECENT.with(|r| r.borrow().iter().find(|(k, _)| *k == key).map(|(_, q)| *q)) {
        return q;
    }
    let q = compute_quantile(p, nu);
    RECENT.with(|r| {
        let mut r = r.borrow_mut();
        if r.len() >= 32 {
            r.remove(0);
        }
        r.push((key, q));
    });
    q
}

/// Newton from t = 2 (nu >= 3), falling back to bisection if Newton does not settle.
fn compute_quantile(p: f64, nu: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    // Start: the bisection result for small nu is safest; for nu >= 3 Newton from 2 converges in a few steps.
    if nu >= 3.0 {
        let mut t = if p > 0.5 { 2.0 } else { -2.0 };
        for _ in 0..50 {
            let step = (student_t_cdf(t, nu) - p) / student_t_pdf(t, nu);
            t -= step;
            if step.abs() < 1e-15 * t.abs().max(1.0) {
                return t;
            }
        }
    }
    let (mut lo, mut hi) = (-1e3, 1e3);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, nu) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-14 * mid.abs().max(1.0) {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi_square_tails_match_the_tables() {
        // Upper 5 % and 0.1 % points (any statistics table; scipy.stats.chi2.isf).
        for (x, k, p) in [
            (3.841459, 1, 0.05),
            (5.991465, 2, 0.05),
            (18.307038, 10, 0.05),
            (10.827566, 1, 0.001),
            (29.588298, 10, 0.001),
        ] {
            assert!((chi_square_sf(x, k) - p).abs() < 1e-6 * p.max(1e-3), "{x} {k}: {}", chi_square_sf(x, k));
        }
        assert_eq!(chi_square_sf(0.0, 3), 1.0);
        assert!(chi_square_sf(400.0, 2) < 1e-80);
    }

    #[test]
    fn t_quantiles_match_published_tables() {
        // scipy.stats.t.ppf(0.975, nu) for nu = 1, 2, 5, 10, 30, 100, 1000.
        let table = [
            (1.0, 12.706_204_736_174_694),
            (2.0, 4.302_652_729_749_462),
            (5.0, 2.570_581_835_636_314_6),
            (10.0, 2.228_138_851_986_274),
            (30.0, 2.042_272_456_301_237_8),
            (100.0, 1.983_971_518_523_551_8),
            (1000.0, 1.962_339_080_826_408_3),
        ];
        for (nu, want) in table {
            let got = student_t_quantile(0.975, nu);
            assert!((got / want - 1.0).abs() < 1e-10, "nu = {nu}: {got} vs {want}");
        }
    }
}
