//! The pipeline's stages as the product presents them, and which of them have an engine yet.
//! The dashboard draws its navigation from this list, so a view never pretends to more than exists.

/// One stage of the pipeline, in data-flow order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    Data,
    Eemd,
    Envelope,
    Psd,
    Samples,
    Catenary,
    Dynamics,
    Campaign,
    Residual,
}

/// Whether a stage's engine exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Availability {
    Ready,
    /// Not built yet: what it will do, and the issue that builds it (`None`: not filed yet).
    Planned {
        what: &'static str,
        issue: Option<u32>,
    },
}

impl Stage {
    pub const ALL: [Stage; 9] = [
        Stage::Data,
        Stage::Eemd,
        Stage::Envelope,
        Stage::Psd,
        Stage::Samples,
        Stage::Catenary,
        Stage::Dynamics,
        Stage::Campaign,
        Stage::Residual,
    ];

    pub fn title(self) -> &'static str {
        match self {
            Stage::Data => "Data",
            Stage::Eemd => "EEMD",
            Stage::Envelope => "Envelope",
            Stage::Psd => "PSD & fit",
            Stage::Samples => "Samples",
            Stage::Catenary => "Catenary",
            Stage::Dynamics => "Dynamics",
            Stage::Campaign => "Campaign",
            Stage::Residual => "Residual loop",
        }
    }

    /// Stable identifier for URLs and test hooks.
    pub fn slug(self) -> &'static str {
        match self {
            Stage::Data => "data",
            Stage::Eemd => "eemd",
            Stage::Envelope => "envelope",
            Stage::Psd => "psd",
            Stage::Samples => "samples",
            Stage::Catenary => "catenary",
            Stage::Dynamics => "dynamics",
            Stage::Campaign => "campaign",
            Stage::Residual => "residual",
        }
    }

    pub fn availability(self) -> Availability {
        match self {
            Stage::Data => Availability::Ready,
            Stage::Eemd => Availability::Ready,
            Stage::Envelope => Availability::Ready,
            Stage::Psd => Availability::Ready,
            Stage::Samples => Availability::Ready,
            Stage::Catenary => Availability::Ready,
            Stage::Dynamics => Availability::Ready,
            Stage::Campaign => Availability::Ready,
            Stage::Residual => Availability::Ready,
        }
    }
}
