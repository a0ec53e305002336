//! The residual loop (the mission's last part): given a measured record and the line's declared design,
//! predict the record with the model, find the residual at three levels (between the dropper points, at the
//! dropper points, in the spectrum), trace it to physical effects the model lacks, add them, and report the
//! error before and after, naming as unexplained what no effect explains.

pub mod kinks;
pub mod layout;
pub mod lsq;
pub mod noise;
pub mod synth;
pub mod wire;

/// Why a record cannot be diagnosed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiagnoseError {
    #[error("the record is {length_m:.1} m long; at least {needed_m:.0} m (a few spans) are needed")]
    TooShort { length_m: f64, needed_m: f64 },
    #[error("{what}")]
    NoPattern { what: &'static str },
}
pub mod line;
