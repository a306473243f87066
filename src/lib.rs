//! Exact spherical Laguerre Voronoi diagrams: the power diagram of caps on the unit sphere
//! (K. Sugihara, "Laguerre Voronoi Diagram on the Sphere"), and its Laguerre Delaunay dual.
//!
//! Pipeline (see `ARCHITECTURE.md`): [`cap`] (input caps) -> [`planes`] (homogeneous planes,
//! duplicates, insertion order) -> [`predicates`] (exact signs) -> [`clip`] (Algorithm 1) or
//! [`hull`] (Algorithm 2) -> [`diagram`] (the shared output type) -> queries ([`locate`],
//! [`union`], [`components`]) -> [`io`] and the `slvd` command line.

pub mod cap;
pub mod clip;
pub mod components;
pub mod diagram;
mod hilbert;
pub mod hull;
pub mod io;
pub mod locate;
pub mod memory;
pub mod planes;
pub mod predicates;
mod prefetch;
#[cfg(test)]
mod properties;
pub mod union;
mod vector;

pub use cap::{Cap, CapError, RadiusUnit};
pub use diagram::{Diagram, Method};

/// Why a diagram could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    #[error("no caps: the input has no data rows")]
    NoCaps,
}

/// The spherical Laguerre Voronoi diagram of `caps`, built by `method`.
pub fn diagram(caps: &[Cap], method: Method) -> Result<Diagram, Error> {
    if caps.is_empty() {
        return Err(Error::NoCaps);
    }
    let planes = planes::Planes::new(caps);
    Ok(diagram_of_planes(planes, method))
}

/// The diagram of prepared planes (at least one), built by `method`.
pub fn diagram_of_planes(planes: planes::Planes, method: Method) -> Diagram {
    let complex = match method {
        Method::Clip => clip::dual_complex(&planes),
        Method::Hull => hull::dual_complex(&planes),
    };
    diagram::build(planes, complex, method)
}
