//! Lumped-mass pantographs as data (`assets/pantographs/`): a chain of masses from the head down, each joined to
//! the next by a spring and a damper, the last one to the roof. The uplift (static plus an optional aerodynamic
//! term, or the EN 50367 target) is constant: on a real pantograph it acts on the frame, in the model on the head
//! (the chain is linear, so a constant force's point of application changes only the springs' static pre-load,
//! not the motion about the static state that every run starts from).

use serde::{Deserialize, Serialize};

/// One mass of the chain and the spring and damper below it (to the next mass, or to the roof for the last).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PantographStage {
    /// kg
    pub mass: f64,
    /// N/m
    pub stiffness: f64,
    /// N s/m
    pub damping: f64,
}

/// Aerodynamic uplift `c2 v^2 + c1 v + c0`, N, with v in m/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aerodynamic {
    pub c2: f64,
    pub c1: f64,
    pub c0: f64,
}

/// A lumped-mass pantograph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pantograph {
    pub name: String,
    pub notes: Vec<String>,
    /// From the head down.
    pub stages: Vec<PantographStage>,
    /// Static uplift, N.
    pub static_force: f64,
    pub aerodynamic: Option<Aerodynamic>,
}

/// A pantograph that cannot be used, with the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PantographError {
    #[error("unknown pantograph preset `{0}` (known: {known})", known = PANTOGRAPH_PRESETS.join(", "))]
    UnknownPreset(String),
    #[error("pantograph `{name}` does not parse: {message}")]
    Parse { name: String, message: String },
    #[error("pantograph: {what} is {value}, expected {expected}")]
    Bad { what: String, value: f64, expected: &'static str },
}

/// Names of the built-in pantographs.
pub const PANTOGRAPH_PRESETS: [&str; 3] = ["en50318", "benchmark2015", "dsa380"];

/// The EN 50367 target mean contact force for AC lines, `0.00097 v^2 + 70` N with v in km/h (the paper's Eq. 13).
pub fn en50367_target(speed_m_s: f64) -> f64 {
    let v = speed_m_s * 3.6;
    0.00097 * v * v + 70.0
}

impl Pantograph {
    pub fn preset(name: &str) -> Result<Self, PantographError> {
        let text = match name {
            "en50318" => include_str!("../../assets/pantographs/en50318.json"),
            "benchmark2015" => include_str!("../../assets/pantographs/benchmark2015.json"),
            "dsa380" => include_str!("../../assets/pantographs/dsa380.json"),
            _ => return Err(PantographError::UnknownPreset(name.to_string())),
        };
        Self::from_json(name, text)
    }

    pub fn from_json(name: &str, text: &str) -> Result<Self, PantographError> {
        let p: Pantograph = serde_json::from_str(text)
            .map_err(|e| PantographError::Parse { name: name.to_string(), message: e.to_string() })?;
        p.validate()?;
        Ok(p)
    }

    pub fn validate(&self) -> Result<(), PantographError> {
        let bad = |what: String, value: f64, expected| Err(PantographError::Bad { what, value, expected });
        if self.stages.is_empty() {
            return bad("the number of masses".into(), 0.0, "at least one");
        }
        for (i, s) in self.stages.iter().enumerate() {
            if !(s.mass.is_finite() && s.mass > 0.0) {
                return bad(format!("mass {} (kg)", i + 1), s.mass, "a positive number");
            }
            if !(s.stiffness.is_finite() && s.stiffness >= 0.0) {
                return bad(format!("stiffness {} (N/m)", i + 1), s.stiffness, "zero or a positive number");
            }
            if !(s.damping.is_finite() && s.damping >= 0.0) {
                return bad(format!("damping {} (N s/m)", i + 1), s.damping, "zero or a positive number");
            }
        }
        if !self.static_force.is_finite() {
            return bad("static force (N)".into(), self.static_force, "a finite number");
        }
        Ok(())
    }

    /// Static plus aerodynamic uplift at a speed, N.
    pub fn uplift(&self, speed_m_s: f64) -> f64 {
        let aero = self.aerodynamic.map_or(0.0, |a| a.c2 * speed_m_s * speed_m_s + a.c1 * speed_m_s + a.c0);
        self.static_force + aero
    }

    /// Mass, damping and stiffness matrices (dense, `n x n`, head first).
    pub fn matrices(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.stages.len();
        let mut m = vec![0.0; n * n];
        let mut c = vec![0.0; n * n];
        let mut k = vec![0.0; n * n];
        for (i, s) in self.stages.iter().enumerate() {
            m[i * n + i] = s.mass;
            for (mat, v) in [(&mut c, s.damping), (&mut k, s.stiffness)] {
                mat[i * n + i] += v;
                if i + 1 < n {
                    mat[i * n + i + 1] -= v;
                    mat[(i + 1) * n + i] -= v;
                    mat[(i + 1) * n + i + 1] += v;
                }
            }
        }
        (m, c, k)
    }
}

/// Inverse of a small dense matrix by Gauss-Jordan with partial pivoting (`None` if singular).
pub(crate) fn inverse(a: &[f64], n: usize) -> Option<Vec<f64>> {
    let mut m = a.to_vec();
    let mut inv = vec![0.0; n * n];
    for i in 0..n {
        inv[i * n + i] = 1.0;
    }
    for col in 0..n {
        let p = (col..n).max_by(|&x, &y| m[x * n + col].abs().total_cmp(&m[y * n + col].abs()))?;
        if m[p * n + col] == 0.0 {
            return None;
        }
        for j in 0..n {
            m.swap(col * n + j, p * n + j);
            inv.swap(col * n + j, p * n + j);
        }
        let d = m[col * n + col];
        for j in 0..n {
            m[col * n + j] /= d;
            inv[col * n + j] /= d;
        }
        for r in 0..n {
            if r != col {
                let f = m[r * n + col];
                if f != 0.0 {
                    for j in 0..n {
                        m[r * n + j] -= f * m[col * n + j];
                        inv[r * n + j] -= f * inv[col * n + j];
                    }
                }
            }
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_and_the_target_force_is_eq_13() {
        for name in PANTOGRAPH_PRESETS {
            let p = Pantograph::preset(name).unwrap();
            assert_eq!(p.name, name);
            assert!(!p.notes.is_empty());
        }
        assert!((en50367_target(300.0 / 3.6) - 157.3).abs() < 1e-9);
        let dsa = Pantograph::preset("dsa380").unwrap();
        // The Chinese formula in km/h at 300 km/h: 0.00095 * 300^2 + 0.0017 * 300 - 0.2 = 85.81 N.
        assert!((dsa.uplift(300.0 / 3.6) - 70.0 - 85.81).abs() < 1e-9);
        let a = [4.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 2.0];
        let inv = inverse(&a, 3).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..3).map(|k| a[i * 3 + k] * inv[k * 3 + j]).sum();
                assert!((s - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
    }
}
