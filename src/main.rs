//! `slvd`: the command line of the spherical Laguerre Voronoi diagram library.
//!
//! The whole program lives in the library, in its `cli` module (compiled with the feature
//! `cli`), so that it can use the library's internals; this file only calls its entry point,
//! `spherical_laguerre::internal::slvd_main`, which is hidden from the library's documentation
//! and is not part of its API.
//!
//! Subcommands: `diagram` (the diagram as JSON, or a summary), `check` (both algorithms,
//! compared), `explain` (the polytope I(G) beside the hull C(G*), for teaching), and the
//! queries answered through the diagram: `locate` (owner of each query point and whether it
//! is in the union of the caps, CSV), `union` (area and boundary of the union, JSON) and
//! `components` (connected components of the union, JSON). Exit codes:
//! 0 success, 1 the two methods disagree (`check`), 2 bad input or usage. User input never
//! makes it panic; errors read `slvd: <file>: row N (line L), column C: ...`.

fn main() -> std::process::ExitCode {
    spherical_laguerre::internal::slvd_main()
}
