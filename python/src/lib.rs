//! `spherical_laguerre._native`, the compiled half of the Python package `spherical_laguerre`.
//!
//! It turns numpy arrays into validated caps ([`input`]), builds the diagram with the GIL
//! released, and hands the results back as numpy arrays that take over Rust's buffers
//! ([`native`]). The scipy-like class, argument handling and documentation for users live in
//! the Python package (`spherical_laguerre/__init__.py`); everything here is built on the
//! library's public API only.

mod claim;
mod input;
mod native;

use pyo3::prelude::*;

/// The compiled module: the class [`native::NativeDiagram`], the longitude/latitude
/// conversion [`native::lon_lat_to_xyz`], the certificate of a diagram in scipy's form
/// [`native::certify_regions`] and the mean Earth radius.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<native::NativeDiagram>()?;
    m.add_function(wrap_pyfunction!(native::lon_lat_to_xyz, m)?)?;
    m.add_function(wrap_pyfunction!(native::certify_regions, m)?)?;
    m.add("EARTH_RADIUS_KM", spherical_laguerre::cap::EARTH_RADIUS_KM)?;
    Ok(())
}
