//! Linear algebra the mechanics needs: banded LU with partial pivoting (TCUD's Newton systems and the
//! dynamics' effective matrix, both banded once the unknowns are numbered station by station).

pub mod band;

pub use band::{BandLu, BandMatrix, SingularMatrix};
