//! How an irregular catenary's static state is found: by TCUD, as the paper does (shape-found with the contact
//! wire's heights held at the registration and dropper points, so that the droppers' static forces and the wire
//! between the points follow), or by the shortcut of earlier studies: the irregularity added to the ideal
//! catenary's contact wire as a displacement of its static shape, the ideal's dropper forces kept.
//!
//! Both modes run with the ideal catenary's linear model (its stiffness and mass: [`CatenaryModel::with_dynamics_of`];
//! a TCUD sample's own matrices differ from the ideal's by about 1e-6 relative), so what differs between them is
//! the static state a run starts from and moves about: the contact wire's heights and sag between stations, and
//! the droppers' static forces (which decide when a dropper slackens). Two hybrids take one part from each mode,
//! so that the difference splits into the geometry's share and the dropper forces' share (a 2 x 2 design:
//! `campaign::modes`).

use serde::{Deserialize, Serialize};

use super::model::CatenaryModel;
use crate::catenary::{Irregularity, Layout};

/// Where an irregular catenary's static contact-wire geometry and dropper forces come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IrregularityMode {
    /// Shape-found by TCUD with the heights held at the points (the paper; the default).
    #[default]
    Tcud,
    /// The ideal catenary's static shape with the irregularity added to the contact wire (linear between the
    /// points), the ideal's dropper forces kept: the shortcut the paper argues against.
    Displacement,
    /// TCUD's contact-wire geometry with the ideal catenary's dropper forces (for the attribution).
    TcudGeometry,
    /// The shortcut's contact-wire geometry with TCUD's dropper forces (for the attribution).
    TcudForces,
}

impl IrregularityMode {
    pub const ALL: [IrregularityMode; 4] = [
        IrregularityMode::Tcud,
        IrregularityMode::Displacement,
        IrregularityMode::TcudGeometry,
        IrregularityMode::TcudForces,
    ];

    /// The name the CLI and the files use.
    pub fn name(self) -> &'static str {
        match self {
            IrregularityMode::Tcud => "tcud",
            IrregularityMode::Displacement => "displacement",
            IrregularityMode::TcudGeometry => "tcud-geometry",
            IrregularityMode::TcudForces => "tcud-forces",
        }
    }

    /// What the mode is, for a reader.
    pub fn describe(self) -> &'static str {
        match self {
            IrregularityMode::Tcud => "shape-found by TCUD (the paper)",
            IrregularityMode::Displacement => {
                "the irregularity added to the ideal shape, the ideal's dropper forces kept"
            }
            IrregularityMode::TcudGeometry => "TCUD's wire geometry with the ideal's dropper forces",
            IrregularityMode::TcudForces => "the added displacement's geometry with TCUD's dropper forces",
        }
    }

    pub fn parse(text: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|m| m.name() == text.trim()).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|m| m.name()).collect();
            format!("irregularity mode {text:?}: expected one of {}", names.join(", "))
        })
    }

    /// Whether the contact wire's static geometry comes from TCUD (else from the ideal shape plus the irregularity).
    pub fn tcud_geometry(self) -> bool {
        matches!(self, IrregularityMode::Tcud | IrregularityMode::TcudGeometry)
    }

    /// Whether the droppers' static forces come from TCUD (else they are the ideal catenary's).
    pub fn tcud_forces(self) -> bool {
        matches!(self, IrregularityMode::Tcud | IrregularityMode::TcudForces)
    }

    /// Whether the mode needs the sample shape-found.
    pub fn needs_tcud(self) -> bool {
        self.tcud_geometry() || self.tcud_forces()
    }
}

impl std::fmt::Display for IrregularityMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The points TCUD holds the contact wire at, registration and dropper points in order along the line: chainage
/// (m, from the first support) and irregularity (m).
pub fn held_points(layout: &Layout, irregularity: &Irregularity) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = layout
        .support_points()
        .into_iter()
        .zip(irregularity.supports.iter().copied())
        .chain(layout.dropper_points().into_iter().zip(irregularity.droppers.iter().copied()))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

/// The irregularity at chainage `x` (m, from the first support): linear between the [`held_points`], held at
/// the end points beyond them.
pub fn added_displacement(layout: &Layout, irregularity: &Irregularity, x: &[f64]) -> Vec<f64> {
    let points = held_points(layout, irregularity);
    let mut out = Vec::with_capacity(x.len());
    let mut j = 0;
    for &xi in x {
        while j + 2 < points.len() && points[j + 1].0 <= xi {
            j += 1;
        }
        out.push(match points.len() {
            0 => 0.0,
            1 => points[0].1,
            _ => {
                let ((xa, ha), (xb, hb)) = (points[j], points[j + 1]);
                if xi <= xa {
                    ha
                } else if xi >= xb {
                    hb
                } else {
                    ha + (hb - ha) * (xi - xa) / (xb - xa)
                }
            }
        });
    }
    out
}

/// The static state `mode` gives an irregular catenary: `ideal` (the ideal catenary's model) with the contact
/// wire's geometry and the droppers' forces taken from `tcud` (the sample shape-found, with `ideal`'s linear
/// model) or from the shortcut (the ideal shape plus the irregularity; the ideal's forces). `tcud` may be `None`
/// where the mode needs no shape-finding ([`IrregularityMode::needs_tcud`]).
pub fn static_state(
    mode: IrregularityMode,
    layout: &Layout,
    irregularity: &Irregularity,
    ideal: &CatenaryModel,
    tcud: Option<&CatenaryModel>,
) -> CatenaryModel {
    let mut model = ideal.clone();
    match (mode.tcud_geometry(), tcud) {
        (true, Some(t)) => {
            model.contact_z = t.contact_z.clone();
            model.contact_sag = t.contact_sag.clone();
        }
        _ => {
            for (z, d) in model.contact_z.iter_mut().zip(added_displacement(layout, irregularity, &ideal.x)) {
                *z += d;
            }
        }
    }
    if let (true, Some(t)) = (mode.tcud_forces(), tcud) {
        for (d, s) in model.droppers.iter_mut().zip(&t.droppers) {
            d.preload = s.preload;
        }
    }
    model
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catenary::{self, CatenaryDesign, TcudSettings};
    use crate::dynamics::MassKind;

    #[test]
    fn the_added_displacement_is_the_irregularity_at_the_points_and_linear_between() {
        let design = CatenaryDesign::preset("en50318").unwrap();
        let layout = Layout::new(&design);
        let n = (layout.supports.len(), layout.droppers.len());
        let irregularity = Irregularity {
            supports: (0..n.0).map(|i| 1e-3 * i as f64).collect(),
            droppers: (0..n.1).map(|i| -2e-3 * (i % 3) as f64).collect(),
        };
        let points = layout.dropper_points();
        let at = added_displacement(&layout, &irregularity, &points);
        for (a, b) in at.iter().zip(&irregularity.droppers) {
            assert!((a - b).abs() < 1e-15, "{a} against {b}");
        }
        let supports = added_displacement(&layout, &irregularity, &layout.support_points());
        assert_eq!(supports, irregularity.supports);
        // Half way between the first support and the first dropper.
        let mid = 0.5 * (layout.support_points()[0] + points[0]);
        let h = added_displacement(&layout, &irregularity, &[mid])[0];
        assert!((h - 0.5 * (irregularity.supports[0] + irregularity.droppers[0])).abs() < 1e-15);
        // Before the line and after it: the end values.
        assert_eq!(added_displacement(&layout, &irregularity, &[-5.0])[0], irregularity.supports[0]);
        assert_eq!(added_displacement(&layout, &irregularity, &[1e6])[0], *irregularity.supports.last().unwrap());
    }

    /// EN 50318's catenary ideal and with a 10 mm irregularity at the droppers (none at the supports), both
    /// shape-found, the irregular one with the ideal's linear model.
    fn ideal_and_irregular() -> (CatenaryDesign, Layout, Irregularity, CatenaryModel, CatenaryModel) {
        let design = CatenaryDesign::preset("en50318").unwrap();
        let layout = Layout::new(&design);
        let none = Irregularity::none(&layout);
        let ideal_shape = catenary::solve(&design, &none, &TcudSettings::default()).unwrap();
        let ideal = CatenaryModel::new(&design, &ideal_shape, MassKind::Consistent).unwrap();
        let irregularity = Irregularity {
            supports: vec![0.0; layout.supports.len()],
            droppers: (0..layout.droppers.len()).map(|i| 0.01 * ((i as f64) * 0.7).sin()).collect(),
        };
        let shape = catenary::solve(&design, &irregularity, &TcudSettings::default()).unwrap();
        let tcud = CatenaryModel::new(&design, &shape, MassKind::Consistent).unwrap().with_dynamics_of(&ideal).unwrap();
        (design, layout, irregularity, ideal, tcud)
    }

    #[test]
    fn tcuds_dropper_forces_move_as_the_wires_kinks_at_the_points_say() {
        // Held at its points, the contact wire between two of them hangs with the same sag about a chord moved by
        // the irregularity, so the slope on either side of a dropper changes by the chord's, and the dropper
        // force that keeps the point in equilibrium by `-H ((d_next - d) / h_right - (d - d_prev) / h_left)`
        // (H the wire's horizontal tension): what the shortcut leaves out.
        let (design, layout, irregularity, ideal, tcud) = ideal_and_irregular();
        let points = held_points(&layout, &irregularity);
        let h = design.contact_wire.tension;
        let mut largest: f64 = 0.0;
        let mut worst: f64 = 0.0;
        for (k, site) in layout.droppers.iter().enumerate() {
            let j = points.iter().position(|p| p.0 == site.x).unwrap();
            let ((xl, dl), (x, d), (xr, dr)) = (points[j - 1], points[j], points[j + 1]);
            let expected = -h * ((dr - d) / (xr - x) - (d - dl) / (x - xl));
            let got = tcud.droppers[k].preload - ideal.droppers[k].preload;
            largest = largest.max(expected.abs());
            worst = worst.max((got - expected).abs());
        }
        assert!(largest > 10.0, "a 10 mm irregularity moves the dropper forces by tens of N: {largest}");
        // 1.8e-6 relative measured: the anchor tension stands in for the horizontal one, which differs by the
        // slopes' cosine.
        assert!(worst < 1e-5 * largest, "TCUD against the kinks: {worst} N off, of {largest} N");
    }

    #[test]
    fn each_mode_takes_geometry_and_forces_from_where_it_says() {
        let (_, layout, irregularity, ideal, tcud) = ideal_and_irregular();
        let state = |mode| static_state(mode, &layout, &irregularity, &ideal, Some(&tcud));
        let t = state(IrregularityMode::Tcud);
        assert_eq!(t.contact_z, tcud.contact_z);
        assert_eq!(t.droppers, tcud.droppers);
        let s = state(IrregularityMode::Displacement);
        assert_eq!(s.droppers, ideal.droppers);
        assert_eq!(s.contact_sag, ideal.contact_sag);
        // At the dropper stations both geometries hold the same heights (TCUD holds them there).
        for (d, h) in layout.droppers.iter().zip(&irregularity.droppers) {
            let i = d.station;
            assert!((s.contact_z[i] - ideal.contact_z[i] - h).abs() < 1e-12);
            assert!((t.contact_z[i] - s.contact_z[i]).abs() < 1e-9, "{} against {}", t.contact_z[i], s.contact_z[i]);
        }
        // Between the points TCUD's wire hangs with the ideal's sag about the chord through the held heights,
        // which is the shortcut's wire to under a micrometre (2.5e-9 m here).
        let apart = t.contact_z.iter().zip(&s.contact_z).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(apart < 1e-6, "{apart} m");
        // The shortcut keeps the ideal's dropper forces; TCUD's differ where the wire was moved.
        assert!(t.droppers.iter().zip(&s.droppers).any(|(a, b)| (a.preload - b.preload).abs() > 1.0));
        let g = state(IrregularityMode::TcudGeometry);
        assert_eq!((&g.contact_z, &g.droppers), (&tcud.contact_z, &ideal.droppers));
        let f = state(IrregularityMode::TcudForces);
        assert_eq!((&f.contact_z, &f.droppers), (&s.contact_z, &tcud.droppers));
        assert!(f.same_dynamics(&ideal) && g.same_dynamics(&ideal) && s.same_dynamics(&ideal));
        for m in IrregularityMode::ALL {
            assert_eq!(IrregularityMode::parse(m.name()), Ok(m));
        }
        assert!(IrregularityMode::parse("shortcut").unwrap_err().contains("tcud, displacement"));
    }
}
