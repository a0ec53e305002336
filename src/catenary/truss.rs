//! The dropper: a straight two-node truss that carries tension only (the paper's Eq. 7-8, `EA = 0` in
//! compression).

use super::design::DropperAxial;

/// Axial force of a truss, its tangents, and whether it is slack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrussForce {
    /// Tension, N (0 when slack).
    pub force: f64,
    /// dN / dl, N/m.
    pub d_length: f64,
    /// dN / dl0, N/m.
    pub d_unstrained: f64,
    pub slack: bool,
}

/// The axial law of a dropper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truss {
    pub axial: DropperAxial,
}

impl Truss {
    /// The force the law gives for loaded length `l` and unstrained length `l0`, compression included. TCUD uses
    /// this two-sided form while it searches and then checks that every dropper ended in tension.
    pub fn two_sided(&self, l: f64, l0: f64) -> TrussForce {
        let (force, d_length, d_unstrained) = match self.axial {
            DropperAxial::Ea(ea) => (ea * (l / l0 - 1.0), ea / l0, -ea * l / (l0 * l0)),
            DropperAxial::Stiffness(k) => (k * (l - l0), k, -k),
        };
        TrussForce { force, d_length, d_unstrained, slack: false }
    }

    /// Tension only: no force and no stiffness when the dropper is shorter than its unstrained length.
    pub fn tension_only(&self, l: f64, l0: f64) -> TrussForce {
        if l < l0 {
            TrussForce { force: 0.0, d_length: 0.0, d_unstrained: 0.0, slack: true }
        } else {
            self.two_sided(l, l0)
        }
    }

    /// Axial stiffness dN/dl at unstrained length `l0`, N/m (what the dynamics uses while the dropper is taut).
    pub fn stiffness(&self, l0: f64) -> f64 {
        match self.axial {
            DropperAxial::Ea(ea) => ea / l0,
            DropperAxial::Stiffness(k) => k,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangents_are_derivatives_and_compression_is_slack() {
        for axial in [DropperAxial::Ea(2e5), DropperAxial::Stiffness(1e5)] {
            let t = Truss { axial };
            let (l, l0) = (1.2003, 1.2);
            let f = t.two_sided(l, l0);
            let h = 1e-7;
            let dl = (t.two_sided(l + h, l0).force - t.two_sided(l - h, l0).force) / (2.0 * h);
            let dl0 = (t.two_sided(l, l0 + h).force - t.two_sided(l, l0 - h).force) / (2.0 * h);
            assert!((dl - f.d_length).abs() <= 1e-6 * f.d_length.abs());
            assert!((dl0 - f.d_unstrained).abs() <= 1e-6 * f.d_unstrained.abs());
            let slack = t.tension_only(1.1, 1.2);
            assert!(slack.slack && slack.force == 0.0 && slack.d_length == 0.0);
            assert!(t.two_sided(1.1, 1.2).force < 0.0);
        }
    }
}
