//! Linear algebra the mechanics needs: banded LU with partial pivoting (TCUD's Newton systems) and banded
//! symmetric `L D L^T` (the dynamics' effective matrix), both banded once the unknowns are numbered station by
//! station.

pub mod band;
pub mod sym_band;

pub use band::{BandLu, BandMatrix, SingularMatrix};
pub use sym_band::{BandLdlt, BandRows, NotPositiveDefinite, SymBandMatrix, WindowedColumn};
