//! Signal processing on uniformly sampled records: spline envelopes, EMD, EEMD and CEEMDAN, IMF selection,
//! overlap removal and the upper envelope.

pub mod ceemdan;
pub mod clean;
pub mod coverage;
pub mod eemd;
pub mod emd;
pub mod envelope;
pub mod extrema;
pub mod fit;
pub mod fit_uncertainty;
pub mod imf;
pub mod median;
pub mod noise;
pub mod overlap;
mod parallel;
pub mod powerlaw;
pub mod psd;
pub mod sections;
pub mod spikes;
pub mod spline;
pub mod stats;
pub mod survey;
pub mod synth;
