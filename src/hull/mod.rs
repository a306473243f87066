//! placeholder: the owner of this module replaces this file.
use crate::diagram::DualComplex;
use crate::planes::Planes;

/// The face structure of conv(G*) of the distinct planes of `planes`.
pub fn dual_complex(planes: &Planes) -> DualComplex {
    let _ = planes;
    todo!()
}
