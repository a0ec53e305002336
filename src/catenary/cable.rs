//! The elastic catenary cable element in the vertical plane (the paper's Eq. 4-6; Jayaraman and Knudson 1981,
//! Thai and Kim 2011), exact for a uniform elastic cable loaded by its own weight.
//!
//! Sign convention: x along the line, z up; node I at the left. `(f1, f3)` is the force acting on the cable at
//! node I; at node J the force is `(f4, f6) = (-f1, w l0 - f3)`. A taut cable pulled at both ends has `f1 < 0`.
//! The end-to-end distances are
//!
//! ```text
//! lx = -f1 l0 / EA - (f1 / w) ln((f6 + TJ) / (TI - f3))
//! lz = -f3 l0 / EA + w l0^2 / (2 EA) + (TJ - TI) / w
//! ```
//!
//! with `TI = |(f1, f3)|`, `TJ = |(f4, f6)|`. They are evaluated in forms without cancellation, so a short,
//! nearly straight element (0.25 m of a 20 kN wire) keeps full precision.

/// A cable of weight `w` (N per unstrained m) and axial stiffness `ea` (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cable {
    pub w: f64,
    pub ea: f64,
}

/// End forces of a cable element that match its end-to-end distances, with the tangents the Newton
/// iteration needs: `d(f1, f3) = k d(lx, lz) + k_l d(l0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableForces {
    pub f1: f64,
    pub f3: f64,
    /// Stiffness (inverse flexibility), N/m.
    pub k: [[f64; 2]; 2],
    /// Force change per unit change of unstrained length at fixed ends, N/m.
    pub k_l: [f64; 2],
}

impl CableForces {
    /// Tension at node I, N.
    pub fn tension_i(&self) -> f64 {
        (self.f1 * self.f1 + self.f3 * self.f3).sqrt()
    }
}

/// The end forces could not be found (the ends are further apart than the cable can stretch to with a
/// finite force, or the iteration did not settle).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("cable element: no end forces for lx {lx} m, lz {lz} m, unstrained length {l0} m")]
pub struct CableError {
    pub lx: f64,
    pub lz: f64,
    pub l0: f64,
}

impl Cable {
    /// Lengths, flexibility and length derivatives at once (they share tensions and the logarithm).
    fn evaluate(&self, f1: f64, f3: f64, l0: f64) -> Evaluated {
        let f6 = self.w * l0 - f3;
        // sqrt of the sum of squares: forces are far from overflow, and the square root is exact in IEEE
        // arithmetic on every target (hypot is not always the same function).
        let ti = (f1 * f1 + f3 * f3).sqrt();
        let tj = (f1 * f1 + f6 * f6).sqrt();
        let wl = self.w * l0;
        // (TJ - TI) = (f6^2 - f3^2) / (TI + TJ) = wl (wl - 2 f3) / (TI + TJ)
        let ratio = (wl - 2.0 * f3) / (ti + tj);
        let dt_over_w = l0 * ratio;
        // (f6 + TJ) / (TI - f3) = 1 + (wl + TJ - TI) / (TI - f3)
        let log = libm::log1p(wl * (1.0 + ratio) / (ti - f3));
        let lx = -f1 * l0 / self.ea - f1 / self.w * log;
        let lz = -f3 * l0 / self.ea + wl * l0 / (2.0 * self.ea) + dt_over_w;
        // (1/TJ - 1/TI) / w = -(wl - 2 f3) l0 / (TI TJ (TI + TJ))
        let inv_diff = -ratio * l0 / (ti * tj);
        let dlx_df1 = -l0 / self.ea - log / self.w - f1 / self.w * (f1 / (tj * (f6 + tj)) - f1 / (ti * (ti - f3)));
        let dlx_df3 = f1 * inv_diff;
        // (f6 / TJ + f3 / TI) / w = l0 / TJ + f3 (TJ - TI) / (w TI TJ)
        let dlz_df3 = -l0 / self.ea - (l0 / tj - f3 * inv_diff);
        let dlx_dl0 = -f1 / self.ea - f1 / tj;
        let dlz_dl0 = f6 / self.ea + f6 / tj;
        Evaluated { lx, lz, flex: [[dlx_df1, dlx_df3], [dlx_df3, dlz_df3]], dl: [dlx_dl0, dlz_dl0] }
    }

    /// End-to-end distances `(lx, lz)` for end forces `(f1, f3)` and unstrained length `l0`.
    pub fn lengths(&self, f1: f64, f3: f64, l0: f64) -> (f64, f64) {
        let e = self.evaluate(f1, f3, l0);
        (e.lx, e.lz)
    }

    /// Flexibility `d(lx, lz) / d(f1, f3)` and `d(lx, lz) / d(l0)`.
    pub fn flexibility(&self, f1: f64, f3: f64, l0: f64) -> ([[f64; 2]; 2], [f64; 2]) {
        let e = self.evaluate(f1, f3, l0);
        (e.flex, e.dl)
    }

    /// A starting guess for the end forces of an element spanning `(lx, lz)`, when nothing better is known:
    /// a straight cable at horizontal tension `h` carrying its weight equally at both ends.
    pub fn straight_guess(&self, lx: f64, lz: f64, l0: f64, h: f64) -> (f64, f64) {
        (-h, -h * lz / lx + 0.5 * self.w * l0)
    }

    /// The end forces for ends `(lx, lz)` apart (lx > 0), by Newton iteration on the flexibility from `guess`.
    pub fn forces(&self, lx: f64, lz: f64, l0: f64, guess: (f64, f64)) -> Result<CableForces, CableError> {
        let fail = CableError { lx, lz, l0 };
        let (mut f1, mut f3) = guess;
        if f1.is_nan() || f1 >= 0.0 {
            f1 = -self.w * l0;
        }
        let scale = lx.abs() + lz.abs();
        for _ in 0..60 {
            let Evaluated { lx: ex, lz: ez, flex, dl } = self.evaluate(f1, f3, l0);
            let (rx, rz) = (lx - ex, lz - ez);
            let k = invert(flex).ok_or(fail)?;
            if rx.abs() + rz.abs() <= 4.0 * f64::EPSILON * scale {
                let k_l = [-(k[0][0] * dl[0] + k[0][1] * dl[1]), -(k[1][0] * dl[0] + k[1][1] * dl[1])];
                return Ok(CableForces { f1, f3, k, k_l });
            }
            let mut d1 = k[0][0] * rx + k[0][1] * rz;
            let d3 = k[1][0] * rx + k[1][1] * rz;
            let mut step = 1.0;
            // Keep the cable pulled (f1 < 0): a sign change of the horizontal force has no meaning here.
            while f1 + step * d1 >= 0.0 {
                step *= 0.5;
                if step < 1e-6 {
                    return Err(fail);
                }
            }
            d1 *= step;
            let (n1, n3) = (f1 + d1, f3 + step * d3);
            if !(n1.is_finite() && n3.is_finite()) {
                return Err(fail);
            }
            if n1 == f1 && n3 == f3 {
                // The step rounds away: converged to the last bit.
                let k_l = [-(k[0][0] * dl[0] + k[0][1] * dl[1]), -(k[1][0] * dl[0] + k[1][1] * dl[1])];
                return Ok(CableForces { f1, f3, k, k_l });
            }
            f1 = n1;
            f3 = n3;
        }
        Err(fail)
    }
}

struct Evaluated {
    lx: f64,
    lz: f64,
    flex: [[f64; 2]; 2],
    dl: [f64; 2],
}

fn invert(m: [[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    (det.is_finite() && det != 0.0).then(|| [[m[1][1] / det, -m[0][1] / det], [-m[1][0] / det, m[0][0] / det]])
}

#[cfg(test)]
mod tests {
    use super::*;

    const CW: Cable = Cable { w: 1.35 * 9.81, ea: 1.8e7 };

    #[test]
    fn a_level_hanging_cable_has_the_textbook_catenary_chord() {
        // Symmetric cable: f1 = -H, f3 = w l0 / 2. Textbook: L = H l0 / EA + (2 H / w) asinh(w l0 / (2 H)).
        let (h, l0) = (20_000.0, 60.0);
        let (lx, lz) = CW.lengths(-h, CW.w * l0 / 2.0, l0);
        let textbook = h * l0 / CW.ea + 2.0 * h / CW.w * (CW.w * l0 / (2.0 * h)).asinh();
        assert!((lx - textbook).abs() <= 1e-13 * textbook, "{lx} vs {textbook}");
        assert!(lz.abs() <= 1e-13, "{lz}");
    }

    #[test]
    fn flexibility_is_the_derivative_of_the_lengths() {
        for &(f1, f3, l0) in &[(-20_000.0, 1.7, 0.25), (-16_000.0, -400.0, 8.25), (-500.0, 300.0, 30.0)] {
            let (flex, dl) = CW.flexibility(f1, f3, l0);
            // Steps scaled by the tension for forces and by l0 for the length: central differences then carry
            // truncation and rounding errors far below 1e-6 of the smallest entry.
            let tension = f1.hypot(f3);
            let fd = |g: &dyn Fn(f64) -> (f64, f64), x: f64| {
                let h = if x == l0 { 1e-5 * l0 } else { 1e-4 * tension };
                let (a, b) = g(x + h);
                let (c, d) = g(x - h);
                ((a - c) / (2.0 * h), (b - d) / (2.0 * h))
            };
            let by_f1 = fd(&|v| CW.lengths(v, f3, l0), f1);
            let by_f3 = fd(&|v| CW.lengths(f1, v, l0), f3);
            let by_l0 = fd(&|v| CW.lengths(f1, f3, v), l0);
            let check = |a: f64, b: f64, what: &str| {
                assert!((a - b).abs() <= 1e-6 * a.abs().max(b.abs()) + 1e-15, "{what}: {a} vs {b}");
            };
            check(flex[0][0], by_f1.0, "dlx/df1");
            check(flex[1][0], by_f1.1, "dlz/df1");
            check(flex[0][1], by_f3.0, "dlx/df3");
            check(flex[1][1], by_f3.1, "dlz/df3");
            check(dl[0], by_l0.0, "dlx/dl0");
            check(dl[1], by_l0.1, "dlz/dl0");
        }
    }

    #[test]
    fn forces_invert_the_lengths_from_a_poor_guess() {
        let (f1, f3, l0) = (-20_000.0, 250.0, 8.25);
        let (lx, lz) = CW.lengths(f1, f3, l0);
        let found = CW.forces(lx, lz, l0, CW.straight_guess(lx, lz, l0, 5_000.0)).unwrap();
        assert!((found.f1 - f1).abs() <= 1e-7, "{}", found.f1);
        assert!((found.f3 - f3).abs() <= 1e-7, "{}", found.f3);
    }

    #[test]
    fn rigid_motion_gives_no_change_of_force() {
        // Moving both ends together changes neither (lx, lz) nor the forces; rotating a short element by a small
        // angle changes the force only along the new direction, so the tension stays.
        let l0 = 0.25;
        let a = CW.forces(0.25 * (1.0 + 1e-3), 0.0, l0, (-1.0, 0.0)).unwrap();
        let theta: f64 = 1e-3;
        let (lx, lz) = (0.25 * (1.0 + 1e-3) * theta.cos(), 0.25 * (1.0 + 1e-3) * theta.sin());
        let b = CW.forces(lx, lz, l0, (a.f1, a.f3)).unwrap();
        assert!((a.tension_i() - b.tension_i()).abs() <= 1e-6 * a.tension_i(), "{} {}", a.tension_i(), b.tension_i());
    }
}
