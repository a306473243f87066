//! Exact spherical Laguerre Voronoi diagrams: the power diagram of caps (circles) on the unit
//! sphere, after K. Sugihara, "Laguerre Voronoi Diagram on the Sphere", and its Laguerre
//! Delaunay dual.
//!
//! Cap `i`, with unit centre `c_i` and angular radius `r_i < 90°`, owns the directions `u`
//! where its Laguerre proximity `L_i(u) = (u · c_i) / cos r_i` is the largest. The diagram is
//! built by either of the paper's algorithms ([`Method::Clip`], [`Method::Hull`]); every
//! combinatorial decision in it is exact (a floating-point filter with a proven error bound,
//! then exact arithmetic), so both give the same diagram of the rounded input.
//!
//! # The API
//!
//! - [`Cap`]: a validated cap, from a centre vector ([`Cap::from_vector`], an `[f64; 3]` or a
//!   nalgebra `Vector3<f64>`) or from longitude and latitude ([`Cap::from_lon_lat`]);
//! - [`diagram()`]`(&caps, method)` builds a [`Diagram`]: its cells ([`Diagram::cells`],
//!   [`Diagram::cell`], and [`Diagram::region`] to ask why a cell is empty), edges, vertices
//!   and Laguerre Delaunay edges, indexed by the input row;
//! - queries through a finished diagram: point location ([`Diagram::locator`]), the union of
//!   the caps ([`union_boundary`], [`cap_contributions`]) and its connected components
//!   ([`components()`]);
//! - checks: [`Diagram::validate`] (the invariants), [`compare`] (two diagrams,
//!   combinatorially) and [`Diagram::certify`] (an exact proof that a diagram, this crate's or
//!   another program's as a [`diagram::ClaimedDiagram`], is the diagram of the caps).
//!
//! # Example
//!
//! Four caps of 30° at the vertices of a regular tetrahedron, and a fifth, small one at the
//! north pole, hidden inside the first:
//!
//! ```
//! use spherical_laguerre::{diagram, Cap, Method, RadiusUnit, Region};
//!
//! let deg = RadiusUnit::Degrees;
//! let caps = [
//!     Cap::from_lon_lat(0.0, 90.0, 30.0, deg)?,
//!     Cap::from_lon_lat(0.0, -19.47, 30.0, deg)?,
//!     Cap::from_lon_lat(120.0, -19.47, 30.0, deg)?,
//!     Cap::from_lon_lat(240.0, -19.47, 30.0, deg)?,
//!     Cap::from_lon_lat(0.0, 90.0, 5.0, deg)?,
//! ];
//! let d = diagram(&caps, Method::Clip)?;
//! assert!(d.validate().is_ok());
//!
//! // Four non-empty cells, each a spherical triangle of area 4 pi / 4.
//! assert_eq!(d.cells().count(), 4);
//! for (i, cell) in d.cells() {
//!     assert_eq!(cell.vertices.len(), 3, "cell {i}");
//!     assert!((cell.area - std::f64::consts::PI).abs() < 1e-3);
//! }
//! assert_eq!(d.vertices().len(), 4);
//! assert_eq!(d.edges().len(), 6);
//! // The small cap has the same centre as cap 0 and a smaller radius: its cell is empty.
//! assert!(matches!(d.region(4), Some(Region::Hidden)));
//!
//! // The north pole belongs to cap 0, and it is covered by the caps.
//! let locator = d.locator();
//! assert_eq!(locator.locate([0.0, 0.0, 1.0]), 0);
//! assert!(locator.in_union([0.0, 0.0, 1.0]));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Features
//!
//! - `gmp` (default): the rare exact stage of the predicates in rug (GMP, LGPL). Without it
//!   the same stage runs in num-bigint (pure Rust, MIT or Apache-2.0): same results, usually
//!   slower in that stage, which the floating-point filters and expansions make rare.
//! - `cli` (default): the `slvd` command line and its dependencies (clap, csv, serde_json).
//!   A library user can depend on the crate with `default-features = false`.
//! - `serde`: `Serialize` for [`Method`], [`Arc`] and [`Components`] (enabled by `cli`).
//! - `geojson`: the module `geojson`, the GeoJSON output of `slvd` (cells with extra
//!   properties, the union, its components) for any writer; it adds serde_json only
//!   (enabled by `cli`).
//!
//! The mathematics the code relies on (error bounds, degenerate cases, the proofs behind the
//! queries, the area formulas) is written up in the repository's `papers/` folder.

#![deny(missing_docs)]

// The command line is compiled inside the library (feature `cli`) and names the library's
// items by their crate path, as a separate crate would.
extern crate self as spherical_laguerre;

pub mod cap;
mod clip;
pub mod components;
pub mod diagram;
mod disjoint_sets;
pub mod fit;
#[cfg(feature = "fuzz")]
mod fuzz;
#[cfg(feature = "geojson")]
pub mod geojson;
mod hilbert;
mod hull;
pub mod locate;
#[cfg(any(test, feature = "fuzz"))]
mod oracle;
mod parallel;
mod planes;
mod predicates;
mod prefetch;
#[cfg(test)]
mod properties;
#[cfg(feature = "geojson")]
mod render;
mod tiles;
pub mod union;
mod vector;

#[cfg(test)]
mod tests;

#[cfg(feature = "cli")]
mod cli;
#[cfg(feature = "cli")]
mod io;

pub use cap::{Cap, CapError, RadiusUnit, EARTH_RADIUS_KM};
pub use components::{components, Components};
pub use diagram::{compare, Cell, Diagram, Difference, Edge, Method, Region, Violation};
pub use fit::{fit_radii, relax, Fit, FitError, FitOptions};
pub use locate::Locator;
pub use union::{cap_contributions, union_boundary, Arc, UnionBoundary};

/// Why a diagram could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The input has no caps.
    #[error("no caps: the input has no data rows")]
    NoCaps,
    /// More caps than the diagram's 32-bit indices can name.
    #[error("{0} caps: at most 4294967294 are supported")]
    TooManyCaps(usize),
}

/// [`components()`] with a locator already built for the same diagram, which it would
/// otherwise build itself (most of its cost). `locator` must be `diagram.locator()`'s equal.
pub fn components_with_locator(diagram: &Diagram, locator: &Locator) -> Components {
    components::components_with(diagram, locator)
}

/// The largest number of caps: every index fits a `u32`, with `u32::MAX` left free.
const MAX_CAPS: usize = u32::MAX as usize - 1;

/// The spherical Laguerre Voronoi diagram of `caps`, built by `method`.
///
/// Cell `i` belongs to `caps[i]`. Both methods give the same diagram (the same cells,
/// neighbours, vertices and Delaunay edges; only the numbering of vertices may differ). Any
/// finite set of valid caps is accepted, degenerate ones included (repeated caps, caps on one
/// great circle, four or more cells meeting at a vertex).
///
/// # Errors
///
/// [`Error::NoCaps`] for an empty slice, [`Error::TooManyCaps`] beyond 2^32 - 2 caps.
///
/// # Example
///
/// ```
/// use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};
///
/// // Two caps centred on the equator: the bisector is a great circle, two hemispheres.
/// let caps = [
///     Cap::from_vector([1.0, 0.0, 0.0], 10.0, RadiusUnit::Degrees)?,
///     Cap::from_vector([-1.0, 0.0, 0.0], 20.0, RadiusUnit::Degrees)?,
/// ];
/// let d = diagram(&caps, Method::Hull)?;
/// assert_eq!(d.cells().count(), 2);
/// assert!(d.vertices().is_empty());
/// assert_eq!(d.edges()[0].vertices, None); // a full great circle
/// assert!(diagram(&[], Method::Hull).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn diagram(caps: &[Cap], method: Method) -> Result<Diagram, Error> {
    if caps.is_empty() {
        return Err(Error::NoCaps);
    }
    if caps.len() > MAX_CAPS {
        return Err(Error::TooManyCaps(caps.len()));
    }
    Ok(diagram_of_planes(planes::Planes::new(caps), method))
}

/// The diagram of prepared planes (at least one), built by `method`.
pub(crate) fn diagram_of_planes(planes: planes::Planes, method: Method) -> Diagram {
    let complex = tiles::dual_complex(&planes, method);
    diagram::build(planes, complex, method)
}

/// Not part of the API: entry points for the `slvd` binary and the benches of this
/// repository, which time stages that the API does not expose. They may change at any time.
#[doc(hidden)]
pub mod internal {
    use crate::{Cap, Diagram, Method};

    /// The `slvd` command line (the whole program: `src/main.rs` only calls this).
    #[cfg(feature = "cli")]
    pub fn slvd_main() -> std::process::ExitCode {
        crate::cli::main()
    }

    #[cfg(feature = "cli")]
    pub use crate::cli::{one_heap_for_all_threads, reuse_freed_memory};

    /// The binary formats' reading and writing, for the `binary_io` bench.
    #[cfg(feature = "cli")]
    pub use crate::io::{
        read_caps, read_caps_npy, write_diagram_json, write_diagram_npz, write_npy_header,
    };

    /// The caps prepared for construction (the stage both methods share).
    #[derive(Clone, Debug)]
    pub struct Prepared(crate::planes::Planes);

    /// Prepare non-empty `caps` for construction; `None` when [`crate::diagram()`] would fail.
    pub fn prepare(caps: &[Cap]) -> Option<Prepared> {
        (!caps.is_empty() && caps.len() <= crate::MAX_CAPS)
            .then(|| Prepared(crate::planes::Planes::new(caps)))
    }

    /// The diagram of prepared caps: [`crate::diagram()`] without its preparation.
    pub fn build(prepared: Prepared, method: Method) -> Diagram {
        crate::diagram_of_planes(prepared.0, method)
    }

    /// The fuzz targets, for the stable harness `examples/fuzz` (feature `fuzz`).
    #[cfg(feature = "fuzz")]
    pub use crate::fuzz::{Target, TARGETS};

    /// How many times, on this thread so far, each predicate's exact stage ran.
    pub fn exact_fallbacks() -> [u64; 4] {
        let c = crate::predicates::exact_counts();
        [c.orient4, c.reference, c.proximity, c.other]
    }
}
