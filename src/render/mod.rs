//! Pictures of a diagram (SVG, and PNG rasterised by resvg) and the map geometry they share
//! with the GeoJSON output: outlines on the sphere ([`outline`]), their projections
//! ([`project`]: longitude/latitude and orthographic) and the planar polygons these give
//! ([`planar`]). The map geometry is compiled with the feature `geojson`, the pictures with
//! `cli`.

pub(crate) mod outline;
#[cfg(feature = "cli")]
mod picture;
pub(crate) mod planar;
#[cfg(feature = "cli")]
mod polytopes;
pub(crate) mod project;

#[cfg(feature = "cli")]
pub use picture::{png, svg, Layers, Picture, View};
#[cfg(feature = "cli")]
pub use polytopes::{polytope_vertex, polytopes_svg};
