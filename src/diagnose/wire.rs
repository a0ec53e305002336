//! The contact wire between fixed points: a string of weight `w` per metre under horizontal tension `H`, held
//! at the dropper and registration points, loaded by point masses between them. Between two fixed points
//! `(a, z_a)` and `(b, z_b)` it hangs as
//!
//! ```text
//! z(x) = z_a + (z_b - z_a) (x - a) / L  -  w (x - a) (b - x) / (2 H)  -  sum_m P_m G(x; x_m) / H
//! G(x; x_m) = (x - a) (b - x_m) / L  for x <= x_m,  (x_m - a) (b - x) / L  for x >= x_m,   L = b - a
//! ```
//!
//! (the parabola of a taut string under uniform load, and its Green's function for a point load `P_m` in N).
//! The elastic catenary that TCUD finds differs from it by far less than a millimetre at contact-wire tensions
//! (`tests/tcud.rs` checks both against each other). Bending stiffness is left out: it rounds each kink over a
//! length `sqrt(EI / H)`, about 8 cm for a 150 mm^2 wire at 30 kN.

/// One point held at a height: chainage and height, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Held {
    pub x: f64,
    pub z: f64,
}

/// A point load on the wire: chainage, m, and downward force, N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    pub x: f64,
    pub force: f64,
}

/// The string's own sag below the chord at `x` between `a` and `b`, per unit `w / H` (m^2): `(x-a)(b-x)/2`.
pub fn sag_shape(a: f64, b: f64, x: f64) -> f64 {
    0.5 * (x - a) * (b - x)
}

/// The Green's function of the string between `a` and `b` for a unit load at `xm`, at `x` (m).
pub fn green(a: f64, b: f64, xm: f64, x: f64) -> f64 {
    let l = b - a;
    if x <= xm {
        (x - a) * (b - xm) / l
    } else {
        (xm - a) * (b - x) / l
    }
}

/// Heights of the wire at `xs` (increasing, within the held points' range; NaN outside) held at `points`
/// (increasing chainage), with weight `w` N/m, horizontal tension `h` N and point `loads`.
pub fn heights(points: &[Held], w: f64, h: f64, loads: &[Load], xs: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(xs.len());
    let mut k = 0;
    for &x in xs {
        while k + 2 < points.len() && points[k + 1].x < x {
            k += 1;
        }
        let (p, q) = match (points.get(k), points.get(k + 1)) {
            (Some(p), Some(q)) if x >= p.x && x <= q.x => (*p, *q),
            _ => {
                out.push(f64::NAN);
                continue;
            }
        };
        let chord = p.z + (q.z - p.z) * (x - p.x) / (q.x - p.x);
        let point_loads: f64 =
            loads.iter().filter(|l| l.x > p.x && l.x < q.x).map(|l| l.force * green(p.x, q.x, l.x, x)).sum();
        out.push(chord - (w * sag_shape(p.x, q.x, x) + point_loads) / h);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_string_under_its_weight_sags_w_l2_over_8h_and_a_point_load_kinks_it_by_p_over_h() {
        let points = [Held { x: 0.0, z: 5.3 }, Held { x: 8.25, z: 5.3 }];
        let (w, h) = (1.35 * 9.81, 27_000.0);
        let mid = heights(&points, w, h, &[], &[4.125])[0];
        assert!((5.3 - mid - w * 8.25 * 8.25 / (8.0 * h)).abs() < 1e-15, "4.2 mm: {}", 5.3 - mid);
        // A 5 kg clamp at 3 m: the slope changes by P / H there.
        let load = [Load { x: 3.0, force: 5.0 * 9.81 }];
        let e = 1e-6;
        let z = heights(&points, 0.0, h, &load, &[3.0 - e, 3.0, 3.0 + e]);
        let kink = (z[2] - z[1]) / e - (z[1] - z[0]) / e;
        assert!((kink - 5.0 * 9.81 / h).abs() < 1e-6, "{kink}");
        // Outside the held points: NaN.
        assert!(heights(&points, w, h, &[], &[-1.0, 9.0]).iter().all(|v| v.is_nan()));
    }

    #[test]
    fn two_intervals_of_one_parabola_are_that_parabola() {
        // Held at three points on one string's curve, the wire is that curve (why a missing dropper is invisible
        // when its point is held at the wire's own height, and why the base model holds it at the envelope).
        let (w, h) = (13.0, 20_000.0);
        let whole = |x: f64| 5.0 - w * sag_shape(0.0, 16.0, x) / h;
        let points = [Held { x: 0.0, z: whole(0.0) }, Held { x: 7.0, z: whole(7.0) }, Held { x: 16.0, z: whole(16.0) }];
        let xs: Vec<f64> = (0..=64).map(|i| i as f64 * 0.25).collect();
        for (x, z) in xs.iter().zip(heights(&points, w, h, &[], &xs)) {
            assert!((z - whole(*x)).abs() < 1e-12, "{x}");
        }
    }
}
