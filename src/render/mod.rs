//! Pictures of a diagram (SVG, and PNG rasterised by resvg) and the map geometry they share
//! with the GeoJSON output: outlines on the sphere ([`outline`]), their projections
//! ([`project`]: longitude/latitude and orthographic) and the planar polygons these give
//! ([`planar`]).

pub(crate) mod outline;
mod picture;
pub(crate) mod planar;
mod polytopes;
pub(crate) mod project;

pub use picture::{png, svg, Layers, Picture, View};
pub use polytopes::{polytope_vertex, polytopes_svg};
