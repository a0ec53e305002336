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
//! Stages land one by one; [`stage::Stage`] lists all of them with what exists today.
//! The web app (`src/app`, wasm32 only) and the CLI (`src/bin/cwi.rs`) are thin shells over these functions.

pub mod campaign;
pub mod catenary;
pub mod diagnose;
pub mod dynamics;
pub mod fitting;
pub mod forms;
pub mod io;
pub mod jobs;
pub mod limits;
pub mod linalg;
pub mod plotdata;
pub mod sampling;
pub mod session;
pub mod signal;
pub mod stage;
pub mod viewport;
pub mod workload;

#[cfg(target_arch = "wasm32")]
pub mod app;
