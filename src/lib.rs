//! CWI Lab engine: contact-wire irregularity (CWI) stochastics and pantograph-catenary interaction, after
//! Song et al., "Contact wire irregularity stochastics and effect on high-speed railway pantograph-catenary
//! interactions".
//!
//! # Units and conventions
//! - SI inside: lengths in m, forces in N, masses in kg, time in s, spatial frequency in 1/m.
//!   The dashboard shows heights in mm and speeds in km/h; conversions happen at the edges only.
//! - Chainage `x` increases along the line; a [`io::Record`] is always on a uniform, increasing grid.
//! - CWI is the contact-wire height minus the nominal height, in m, positive upwards.
//!
//! # Pipeline
//! Each stage is a pure function of the previous stage's result and a typed settings struct whose `Default`
//! reproduces the paper or the standard:
//!
//! ```text
//! measurement file --io--> Record --signal::eemd--> IMFs --envelope--> CUE --psd--> Spectrum --fit--> BandFit
//!   --synth--> samples --catenary::tcud--> static catenary --dynamics--> contact force --stochastic--> campaign
//! ```
//!
//! Three layers: the engine's stages (the modules above `view_state`), the dashboard's view state
//! ([`view_state`]: plain structs, native and tested, one file a view or concern; [`view_state::stages::Stage`]
//! lists the pipeline's stages), and the Leptos components over them (`src/app`, wasm32 only). The CLI
//! (`src/bin/cwi`) is a thin shell over the engine too.

pub mod campaign;
pub mod catenary;
pub mod diagnose;
pub mod dynamics;
pub mod io;
pub mod jobs;
pub mod limits;
pub mod linalg;
pub mod signal;
pub mod view_state;
pub mod workload;

#[cfg(target_arch = "wasm32")]
pub mod app;
