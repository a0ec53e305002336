//! A shape-found catenary as the dashboard shows it: both wires' heights at every station, each dropper's
//! lengths and force, and how the solve converged. Serialisable, so a worker can send it.

use serde::{Deserialize, Serialize};

use super::design::CatenaryDesign;
use super::shape::{Irregularity, Shape};
use super::tcud::{solve, TcudError, TcudSettings};
use super::Layout;
use crate::signal::powerlaw::PowerLawPsd;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapeProfile {
    pub catenary: String,
    /// Nominal contact-wire height at the supports, m.
    pub contact_wire_height_m: f64,
    /// Station chainage from the first support, m, and both wires' heights there, m.
    pub x_m: Vec<f64>,
    pub contact_z_m: Vec<f64>,
    pub messenger_z_m: Vec<f64>,
    /// Support chainages, m.
    pub supports_m: Vec<f64>,
    pub droppers: Vec<DropperRow>,
    pub iterations: usize,
    pub residual_n: f64,
    pub contact_anchor_tension_n: f64,
    pub messenger_anchor_tension_n: f64,
    /// The sample held, when the irregularity is a PSD's sample (its seed), so the shape can be found again.
    #[serde(default)]
    pub sample_seed: Option<u64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DropperRow {
    /// 1-based span and dropper in the span.
    pub span: usize,
    pub index: usize,
    pub x_m: f64,
    /// Irregularity the contact wire holds at this dropper, m (positive up).
    pub irregularity_m: f64,
    pub unstrained_length_m: f64,
    pub loaded_length_m: f64,
    pub force_n: f64,
}

impl ShapeProfile {
    pub fn of(design: &CatenaryDesign, shape: &Shape, irregularity: &Irregularity) -> Self {
        let layout = &shape.layout;
        let droppers = shape
            .droppers
            .iter()
            .zip(&irregularity.droppers)
            .map(|(d, &irr)| DropperRow {
                span: d.site.span + 1,
                index: d.site.index + 1,
                x_m: d.site.x,
                irregularity_m: irr,
                unstrained_length_m: d.unstrained_length,
                loaded_length_m: d.loaded_length,
                force_n: d.force,
            })
            .collect();
        ShapeProfile {
            catenary: design.name.clone(),
            contact_wire_height_m: design.contact_wire_height,
            x_m: layout.x.clone(),
            contact_z_m: shape.contact_z.clone(),
            messenger_z_m: shape.messenger_z.clone(),
            supports_m: layout.supports.iter().map(|&k| layout.x[k]).collect(),
            droppers,
            iterations: shape.info.iterations,
            residual_n: shape.info.residual_n,
            contact_anchor_tension_n: shape.contact[0].tension_left,
            messenger_anchor_tension_n: shape.messenger[0].tension_left,
            sample_seed: None,
        }
    }

    /// The dropper table: span, dropper, x_m, irregularity_mm, unstrained_mm, loaded_mm, force_n.
    pub fn droppers_csv(&self) -> String {
        let mut text = String::from("span,dropper,x_m,irregularity_mm,unstrained_length_mm,loaded_length_mm,force_n\n");
        for d in &self.droppers {
            text += &format!(
                "{},{},{:.3},{:.3},{:.3},{:.3},{:.3}\n",
                d.span,
                d.index,
                d.x_m,
                d.irregularity_m * 1e3,
                d.unstrained_length_m * 1e3,
                d.loaded_length_m * 1e3,
                d.force_n
            );
        }
        text
    }
}

/// Why a shape profile could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    #[error(transparent)]
    Psd(#[from] crate::limits::OutOfRange),
    #[error("irregularity: {0}")]
    Irregularity(#[from] crate::signal::synth::SynthError),
    #[error(transparent)]
    Tcud(#[from] TcudError),
}

/// Shape-finds `design`, ideal (`psd` None) or holding sample `seed` of `psd` at its droppers and
/// registrations (the same irregularity as `cwi shape --psd ... --seed`).
pub fn shape_profile(
    design: &CatenaryDesign,
    psd: Option<&PowerLawPsd>,
    seed: u64,
) -> Result<ShapeProfile, ProfileError> {
    design.validate().map_err(TcudError::from)?;
    let layout = Layout::new(design);
    let irregularity = match psd {
        Some(psd) => {
            psd.validate()?;
            Irregularity::sampled(&layout, design.length(), psd, seed)?
        }
        None => Irregularity::none(&layout),
    };
    let shape = solve(design, &irregularity, &TcudSettings::default())?;
    Ok(ShapeProfile { sample_seed: psd.map(|_| seed), ..ShapeProfile::of(design, &shape, &irregularity) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_holds_the_contact_wire_at_its_targets_and_lists_every_dropper() {
        let table1 = PowerLawPsd::song2020();
        let p = shape_profile(&CatenaryDesign::preset("en50318").unwrap(), Some(&table1), 3).unwrap();
        let design = CatenaryDesign::preset("en50318").unwrap();
        assert_eq!(p.droppers.len(), design.spans.len() * design.droppers.len());
        assert!(p.iterations >= 1 && p.residual_n < 1e-6, "{} {}", p.iterations, p.residual_n);
        // At each dropper the contact wire sits at nominal height minus pre-sag plus the irregularity.
        for d in &p.droppers {
            let k = p.x_m.iter().position(|&x| (x - d.x_m).abs() < 1e-9).unwrap();
            let target = design.contact_wire_height - design.presag_at(d.index - 1) + d.irregularity_m;
            assert!((p.contact_z_m[k] - target).abs() < 1e-9, "dropper {} {}", d.span, d.index);
            assert!(d.force_n > 0.0 && d.loaded_length_m > d.unstrained_length_m * 0.99);
        }
        let csv = p.droppers_csv();
        assert_eq!(csv.lines().count(), p.droppers.len() + 1);
        // Serialisable both ways (it crosses the worker boundary).
        let back: ShapeProfile = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
        let mut bad = design.clone();
        bad.element_length = 1e-6;
        let e = shape_profile(&bad, None, 0).unwrap_err();
        assert!(e.to_string().contains("mesh stations"), "{e}");
    }
}
