//! The static catenary (the paper's section IV): a design, its layout of supports, droppers and mesh stations,
//! the elastic catenary cable and the slack-capable dropper truss, and TCUD shape-finding with the contact wire
//! held at its target heights.
//!
//! Vertical plane only: x along the line from the first support, z up, both in m; forces in N.

pub mod cable;
pub mod design;
pub mod layout;
pub mod profile;
pub mod shape;
pub mod tcud;
pub mod truss;

pub use design::{
    CatenaryDesign, DesignError, DropperAxial, DropperRef, DropperSpec, PointMass, Rayleigh, SteadyArm, Stitch, Wire,
    PRESET_NAMES,
};
pub use layout::{DropperSite, Layout, StationKind, StitchSite};
pub use profile::{shape_profile, DropperRow, ProfileError, ShapeProfile};
pub use shape::{DropperState, ElementState, Irregularity, Shape, StitchState, SupportReaction, TcudInfo};
pub use tcud::{solve, TcudError, TcudSettings};
