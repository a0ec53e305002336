//! What shape-finding returns: the static catenary the dynamics starts from, and the irregularity it was
//! asked to hold.

use super::layout::{DropperSite, Layout};
use crate::signal::powerlaw::PowerLawPsd;
use crate::signal::synth::{self, SynthError, SynthSettings};
use serde::{Deserialize, Serialize};

/// Contact-wire irregularity at the registration points (one per support) and at the droppers (in layout
/// order), m, positive up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Irregularity {
    pub supports: Vec<f64>,
    pub droppers: Vec<f64>,
}

impl Irregularity {
    /// The ideal catenary: no irregularity anywhere.
    pub fn none(layout: &Layout) -> Self {
        Irregularity { supports: vec![0.0; layout.supports.len()], droppers: vec![0.0; layout.droppers.len()] }
    }

    /// Read off a sampled history (spacing `dx_m`) by linear interpolation, the catenary's first support at
    /// chainage `start_m` of the history (the paper's Fig. 11).
    pub fn from_history(layout: &Layout, history: &[f64], dx_m: f64, start_m: f64) -> Result<Self, SynthError> {
        let shift = |points: Vec<f64>| points.into_iter().map(|x| x + start_m).collect::<Vec<_>>();
        Ok(Irregularity {
            supports: synth::at_points(history, dx_m, &shift(layout.support_points()))?,
            droppers: synth::at_points(history, dx_m, &shift(layout.dropper_points()))?,
        })
    }
}

/// Margin of a generated history before the first support, m.
const SAMPLE_MARGIN_M: f64 = 50.0;

impl Irregularity {
    /// Sample `seed` of the random histories of `psd` (index 0 of that seed, as `cwi generate` numbers them),
    /// read off at the points of a catenary `length_m` long that starts 50 m into the history.
    pub fn sampled(layout: &Layout, length_m: f64, psd: &PowerLawPsd, seed: u64) -> Result<Self, SynthError> {
        let settings = SynthSettings {
            length_m: (length_m + 2.0 * SAMPLE_MARGIN_M).max(SynthSettings::default().length_m),
            seed,
            ..SynthSettings::default()
        };
        let h = synth::history(|f| psd.at(f), &settings, 0)?;
        Self::from_history(layout, &h, settings.dx_m, SAMPLE_MARGIN_M)
    }
}

/// One cable element in equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ElementState {
    /// Unstrained length, m.
    pub unstrained_length: f64,
    /// Force on the cable at its left node (x, z), N; the cable is pulled, so `fx < 0`.
    pub fx: f64,
    pub fz: f64,
    /// Tension at the left and right node, N.
    pub tension_left: f64,
    pub tension_right: f64,
}

impl ElementState {
    pub fn new(f1: f64, f3: f64, l0: f64, w: f64) -> Self {
        ElementState {
            unstrained_length: l0,
            fx: f1,
            fz: f3,
            tension_left: f1.hypot(f3),
            tension_right: f1.hypot(w * l0 - f3),
        }
    }

    /// Horizontal tension, N.
    pub fn horizontal(&self) -> f64 {
        -self.fx
    }

    /// Mean tension, N.
    pub fn tension(&self) -> f64 {
        0.5 * (self.tension_left + self.tension_right)
    }
}

/// One dropper in equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DropperState {
    #[serde(skip)]
    pub site: DropperSite,
    pub unstrained_length: f64,
    /// Distance between its clamps, m.
    pub loaded_length: f64,
    /// Tension, N.
    pub force: f64,
    /// The stitch wire it hangs from (index into [`Shape::stitches`]); `None`: the messenger.
    pub stitch: Option<usize>,
}

/// One stitch wire in equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StitchState {
    /// Support it spans.
    pub support: usize,
    /// Station of its first clamp; it has a node at every station from there to its last clamp.
    pub first_station: usize,
    /// Heights at those stations, m (the ends are the messenger's).
    pub z: Vec<f64>,
    /// Its elements, left to right.
    pub elements: Vec<ElementState>,
}

/// Forces from a support on the wires, N (vertical up positive; horizontal at the anchors, zero elsewhere).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SupportReaction {
    pub station: usize,
    pub x: f64,
    pub messenger_vertical: f64,
    pub contact_vertical: f64,
    pub messenger_horizontal: f64,
    pub contact_horizontal: f64,
}

/// How the solve went (non-fatal facts).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TcudInfo {
    pub iterations: usize,
    /// Largest nodal force residual, N.
    pub residual_n: f64,
    /// Largest distance of the contact wire from a target height, m.
    pub height_error_m: f64,
}

/// The static catenary: both wires at every station of the layout, element and dropper forces, reactions.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    pub layout: Layout,
    /// Contact-wire and messenger heights at every station, m.
    pub contact_z: Vec<f64>,
    pub messenger_z: Vec<f64>,
    /// Elements between consecutive stations.
    pub contact: Vec<ElementState>,
    pub messenger: Vec<ElementState>,
    pub droppers: Vec<DropperState>,
    /// Stitch wires (none for a simple catenary).
    pub stitches: Vec<StitchState>,
    pub reactions: Vec<SupportReaction>,
    pub info: TcudInfo,
}
