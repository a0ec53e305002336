//! A simple catenary as a designer describes it: spans, droppers, pre-sag, wires, droppers' and supports'
//! properties. Presets live as JSON in `assets/catenaries/` and are compiled in.
//!
//! Units: m, N, kg, N/m, N m^2, s. Heights are of the contact wire above the rail; x runs along the line
//! from the first support.

use serde::{Deserialize, Serialize};

/// Standard gravity, m/s^2.
pub const GRAVITY: f64 = 9.81;

/// One wire (contact or messenger).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wire {
    /// kg/m
    pub mass_per_length: f64,
    /// Axial stiffness E A, N.
    pub ea: f64,
    /// Bending stiffness E I, N m^2 (used by the dynamics).
    pub ei: f64,
    /// Design tension at the anchors, N.
    pub tension: f64,
}

impl Wire {
    /// Weight per unstrained length, N/m.
    pub fn weight_per_length(&self) -> f64 {
        self.mass_per_length * GRAVITY
    }
}

/// How stiff a dropper is in tension. Droppers carry no compression (slack).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DropperAxial {
    /// Axial stiffness E A in N: force `EA (l / l0 - 1)`.
    Ea(f64),
    /// Spring stiffness in N/m, the same for every dropper length: force `k (l - l0)`.
    Stiffness(f64),
}

/// The droppers' material and the clamps that hold them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DropperSpec {
    pub axial: DropperAxial,
    /// kg/m of unstrained length; half the dropper's weight goes to each clamp.
    pub mass_per_length: f64,
    /// Clamp on the contact wire, kg.
    pub clamp_mass_contact: f64,
    /// Clamp on the messenger, kg.
    pub clamp_mass_messenger: f64,
}

/// The registration of the contact wire at a support (steady arm), vertical plane only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyArm {
    /// Mass lumped at the contact wire, kg.
    pub mass: f64,
    /// Vertical stiffness at the contact wire, N/m (dynamics; in the static shape the registration point is
    /// held at its target height).
    pub stiffness: f64,
}

/// Rayleigh damping `C = alpha M + beta K` (dynamics).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rayleigh {
    /// 1/s
    pub alpha: f64,
    /// s
    pub beta: f64,
}

/// A stitch wire at every intermediate support: a short wire hung from the messenger at `length / 2` either side
/// of the support, from which the droppers within that reach hang (stitched catenaries, e.g. Re 250).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stitch {
    /// Length along the line, m (the wire is clamped to the messenger at the support +- length / 2).
    pub length: f64,
    /// Its tension is set at its first clamp.
    pub wire: Wire,
}

/// A dropper of the pattern that is not there (missing or broken), by 1-based span and dropper in the span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct DropperRef {
    pub span: usize,
    pub dropper: usize,
}

/// A mass clamped to the contact wire (a section insulator, a feeder or connector clamp), at chainage `x` from
/// the first support, m, in kg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointMass {
    pub x: f64,
    pub mass: f64,
    /// What it is (free text).
    #[serde(default)]
    pub what: String,
}

/// Everything that defines a simple (optionally stitched) catenary in the vertical plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CatenaryDesign {
    pub name: String,
    /// Where the values come from and which were chosen here (free text, shown to the user).
    pub notes: Vec<String>,
    /// Span lengths, m, in order along the line; the wires are anchored at the first and last support.
    pub spans: Vec<f64>,
    /// Contact-wire height at the supports, m.
    pub contact_wire_height: f64,
    /// System height: messenger above contact wire at the supports, m.
    pub encumbrance: f64,
    /// Dropper positions from the span's first support, m (the same in every span, scaled to the span length
    /// when a span is longer or shorter than `dropper_span`).
    pub droppers: Vec<f64>,
    /// The span length that `droppers` were given for, m.
    pub dropper_span: f64,
    /// Contact-wire pre-sag at each dropper, m (positive down; empty for none).
    pub presag: Vec<f64>,
    pub contact_wire: Wire,
    pub messenger: Wire,
    pub dropper: DropperSpec,
    pub steady_arm: SteadyArm,
    /// Vertical stiffness of each messenger support, N/m (dynamics).
    pub messenger_support_stiffness: f64,
    pub damping: Rayleigh,
    /// Largest element length of both wires, m (they are meshed on the same stations).
    pub element_length: f64,
    /// A stitch wire at each intermediate support (none: a simple catenary).
    #[serde(default)]
    pub stitch: Option<Stitch>,
    /// Droppers of the pattern that are missing or broken (a line as found, not as designed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub missing_droppers: Vec<DropperRef>,
    /// Masses on the contact wire.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point_masses: Vec<PointMass>,
}

/// A design that cannot be built, with the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    #[error("catenary design: {what} is {value}, expected {expected}")]
    Bad { what: String, value: f64, expected: &'static str },
    #[error("catenary design: {0} pre-sag values for {1} droppers (give one per dropper, or none)")]
    PresagCount(usize, usize),
    #[error("unknown catenary preset `{0}` (known: {known})", known = PRESET_NAMES.join(", "))]
    UnknownPreset(String),
    #[error("catenary `{spec}` is neither a preset ({known}) nor a readable design file: {reason}", known = PRESET_NAMES.join(", "))]
    NotFound { spec: String, reason: String },
    #[error("catenary design `{name}` does not parse: {message}")]
    Parse { name: String, message: String },
}

/// Names of the built-in presets.
pub const PRESET_NAMES: [&str; 4] = ["en50318", "benchmark2015", "china350", "china350-song2020"];

impl CatenaryDesign {
    /// A built-in preset by name (`en50318`, `benchmark2015`, `china350`, `china350-song2020`).
    pub fn preset(name: &str) -> Result<Self, DesignError> {
        let text = match name {
            "en50318" => include_str!("../../assets/catenaries/en50318.json"),
            "benchmark2015" => include_str!("../../assets/catenaries/benchmark2015.json"),
            "china350" => include_str!("../../assets/catenaries/china350.json"),
            "china350-song2020" => include_str!("../../assets/catenaries/china350-song2020.json"),
            _ => return Err(DesignError::UnknownPreset(name.to_string())),
        };
        Self::from_json(name, text)
    }

    /// A preset by name, or else a design file in the presets' JSON format.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn load(spec: &str) -> Result<Self, DesignError> {
        match Self::preset(spec) {
            Err(DesignError::UnknownPreset(name)) => match std::fs::read_to_string(spec) {
                Ok(text) => Self::from_json(spec, &text),
                Err(e) => Err(DesignError::NotFound { spec: name, reason: e.to_string() }),
            },
            other => other,
        }
    }

    /// A design from JSON text (the format of the presets), validated.
    pub fn from_json(name: &str, text: &str) -> Result<Self, DesignError> {
        let design: CatenaryDesign = serde_json::from_str(text)
            .map_err(|e| DesignError::Parse { name: name.to_string(), message: e.to_string() })?;
        design.validate()?;
        Ok(design)
    }

    /// Wave speed of the contact wire `sqrt(T / rho)`, m/s.
    pub fn wave_speed(&self) -> f64 {
        (self.contact_wire.tension / self.contact_wire.mass_per_length).sqrt()
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.spans.iter().sum()
    }

    /// Pre-sag at dropper `j`, m.
    pub fn presag_at(&self, j: usize) -> f64 {
        self.presag.get(j).copied().unwrap_or(0.0)
    }

    /// Checks every number a shape-finding needs.
    pub fn validate(&self) -> Result<(), DesignError> {
        let bad = |what: &str, value: f64, expected| Err(DesignError::Bad { what: what.to_string(), value, expected });
        let positive = |what: &str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                bad(what, value, "a positive number")
            }
        };
        let non_negative = |what: &str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                bad(what, value, "zero or a positive number")
            }
        };
        if self.spans.is_empty() || self.spans.len() > crate::limits::MAX_SPANS {
            return bad("the number of spans", self.spans.len() as f64, "1 to 1000 spans");
        }
        for (i, &s) in self.spans.iter().enumerate() {
            positive(&format!("span {} length (m)", i + 1), s)?;
        }
        positive("contact-wire height (m)", self.contact_wire_height)?;
        positive("encumbrance (m)", self.encumbrance)?;
        positive("dropper span (m)", self.dropper_span)?;
        positive("element length (m)", self.element_length)?;
        let stations = self.length() / self.element_length;
        if stations.is_nan() || stations > crate::limits::MAX_STATIONS as f64 {
            return bad(
                "the number of mesh stations (length / element length)",
                stations.ceil(),
                "at most 100 000: a longer element, or fewer spans",
            );
        }
        for (what, wire) in [("contact wire", &self.contact_wire), ("messenger", &self.messenger)] {
            positive(&format!("{what} mass per length (kg/m)"), wire.mass_per_length)?;
            positive(&format!("{what} EA (N)"), wire.ea)?;
            non_negative(&format!("{what} EI (N m^2)"), wire.ei)?;
            positive(&format!("{what} tension (N)"), wire.tension)?;
        }
        let mut previous = 0.0;
        for (j, &d) in self.droppers.iter().enumerate() {
            if !(d.is_finite() && d > previous && d < self.dropper_span) {
                return bad(
                    &format!("dropper {} position (m)", j + 1),
                    d,
                    "increasing positions strictly inside the span",
                );
            }
            previous = d;
        }
        if self.droppers.len() * self.spans.len() > crate::limits::MAX_STATIONS {
            return bad("the number of droppers", (self.droppers.len() * self.spans.len()) as f64, "at most 100 000");
        }
        if !self.presag.is_empty() && self.presag.len() != self.droppers.len() {
            return Err(DesignError::PresagCount(self.presag.len(), self.droppers.len()));
        }
        for (j, &p) in self.presag.iter().enumerate() {
            if !p.is_finite() || p.abs() >= self.encumbrance {
                return bad(&format!("pre-sag at dropper {} (m)", j + 1), p, "a height well inside the encumbrance");
            }
        }
        match self.dropper.axial {
            DropperAxial::Ea(v) => positive("dropper EA (N)", v)?,
            DropperAxial::Stiffness(v) => positive("dropper stiffness (N/m)", v)?,
        }
        non_negative("dropper mass per length (kg/m)", self.dropper.mass_per_length)?;
        non_negative("contact-wire clamp mass (kg)", self.dropper.clamp_mass_contact)?;
        non_negative("messenger clamp mass (kg)", self.dropper.clamp_mass_messenger)?;
        non_negative("steady-arm mass (kg)", self.steady_arm.mass)?;
        non_negative("steady-arm stiffness (N/m)", self.steady_arm.stiffness)?;
        non_negative("messenger support stiffness (N/m)", self.messenger_support_stiffness)?;
        if let Some(stitch) = &self.stitch {
            positive("stitch wire mass per length (kg/m)", stitch.wire.mass_per_length)?;
            positive("stitch wire EA (N)", stitch.wire.ea)?;
            non_negative("stitch wire EI (N m^2)", stitch.wire.ei)?;
            positive("stitch wire tension (N)", stitch.wire.tension)?;
            let shortest = self.spans.iter().copied().fold(f64::INFINITY, f64::min);
            if !(stitch.length.is_finite() && stitch.length > 0.0 && stitch.length < shortest) {
                return bad("stitch wire length (m)", stitch.length, "a positive length shorter than every span");
            }
            let half = stitch.length / 2.0;
            for (j, &d) in self.droppers.iter().enumerate() {
                for span in &self.spans {
                    let x = d * span / self.dropper_span;
                    if (x - half).abs() < 1e-3 || (span - x - half).abs() < 1e-3 {
                        return bad(
                            &format!("dropper {} position (m)", j + 1),
                            d,
                            "a position away from the stitch wire's clamps (half the stitch length from a support)",
                        );
                    }
                }
            }
        }
        for m in &self.missing_droppers {
            if !(1..=self.spans.len()).contains(&m.span) || !(1..=self.droppers.len()).contains(&m.dropper) {
                return bad(
                    &format!("missing dropper (span {}, dropper {})", m.span, m.dropper),
                    m.dropper as f64,
                    "a span and a dropper of the pattern (both from 1)",
                );
            }
        }
        for (k, m) in self.point_masses.iter().enumerate() {
            if !(m.x.is_finite() && m.x > 0.0 && m.x < self.length()) {
                return bad(&format!("point mass {} position (m)", k + 1), m.x, "a chainage inside the catenary");
            }
            positive(&format!("point mass {} (kg)", k + 1), m.mass)?;
        }
        non_negative("Rayleigh alpha (1/s)", self.damping.alpha)?;
        non_negative("Rayleigh beta (s)", self.damping.beta)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_and_validates() {
        for name in PRESET_NAMES {
            let d = CatenaryDesign::preset(name).unwrap();
            assert_eq!(d.name, name);
            assert!(!d.notes.is_empty(), "{name} says where its values come from");
        }
        assert!(matches!(CatenaryDesign::preset("nope"), Err(DesignError::UnknownPreset(_))));
    }

    #[test]
    fn a_bad_value_is_named() {
        let mut d = CatenaryDesign::preset("en50318").unwrap();
        d.droppers[3] = d.droppers[2];
        let e = d.validate().unwrap_err().to_string();
        assert!(e.contains("dropper 4 position"), "{e}");
        let mut d = CatenaryDesign::preset("en50318").unwrap();
        d.contact_wire.tension = -1.0;
        assert!(d.validate().unwrap_err().to_string().contains("contact wire tension"));
    }
}
