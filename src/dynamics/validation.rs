//! The EN 50318:2002 reference case: the result ranges a simulation must land in (REFERENCE.md section 2, [S2]).

use super::{simulate_design, DynamicsError, DynamicsSettings, ForceStats, Pantograph};
use crate::catenary::CatenaryDesign;
use serde::Serialize;

/// One checked quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Check {
    pub name: &'static str,
    pub unit: &'static str,
    pub value: f64,
    pub min: f64,
    pub max: f64,
}

impl Check {
    pub fn ok(&self) -> bool {
        self.value >= self.min && self.value <= self.max
    }
}

/// The ranges at one speed: (name, unit, min, max) in the order of the standard's table.
pub fn ranges(speed_kmh: u32) -> Option<[(&'static str, &'static str, f64, f64); 8]> {
    match speed_kmh {
        250 => Some([
            ("mean", "N", 110.0, 120.0),
            ("std", "N", 26.0, 31.0),
            ("stat_max", "N", 190.0, 210.0),
            ("stat_min", "N", 20.0, 40.0),
            ("max", "N", 175.0, 210.0),
            ("min", "N", 50.0, 75.0),
            ("max_uplift", "mm", 48.0, 55.0),
            ("loss_of_contact", "%", 0.0, 0.0),
        ]),
        300 => Some([
            ("mean", "N", 110.0, 120.0),
            ("std", "N", 32.0, 40.0),
            ("stat_max", "N", 210.0, 230.0),
            ("stat_min", "N", -5.0, 20.0),
            ("max", "N", 190.0, 225.0),
            ("min", "N", 30.0, 55.0),
            ("max_uplift", "mm", 55.0, 65.0),
            ("loss_of_contact", "%", 0.0, 0.0),
        ]),
        _ => None,
    }
}

/// The eight quantities of `stats` beside the ranges for `speed_kmh` (250 or 300).
pub fn check(stats: &ForceStats, speed_kmh: u32) -> Option<Vec<Check>> {
    let values = [
        stats.mean,
        stats.std,
        stats.stat_max,
        stats.stat_min,
        stats.max,
        stats.min,
        stats.max_uplift * 1e3,
        stats.loss_of_contact_percent,
    ];
    Some(
        ranges(speed_kmh)?
            .iter()
            .zip(values)
            .map(|(&(name, unit, min, max), value)| Check { name, unit, value, min, max })
            .collect(),
    )
}

/// The reference case at both speeds with the `en50318` presets.
pub fn en50318(settings: &DynamicsSettings) -> Result<Vec<(u32, ForceStats, Vec<Check>)>, DynamicsError> {
    let design = CatenaryDesign::preset("en50318").map_err(|e| DynamicsError::Tcud(e.into()))?;
    let pantograph = Pantograph::preset("en50318").map_err(DynamicsError::Pantograph)?;
    [250u32, 300]
        .iter()
        .map(|&kmh| {
            let r = simulate_design(&design, None, &pantograph, kmh as f64 / 3.6, settings)?;
            Ok((kmh, r.stats, check(&r.stats, kmh).expect("ranges for 250 and 300 km/h")))
        })
        .collect()
}
