//! `slvd`: the command line of the spherical Laguerre Voronoi diagram library.
//!
//! Subcommands: `diagram` (the diagram as JSON, or a summary), `check` (both algorithms,
//! compared), `explain` (the polytope I(G) beside the hull C(G*), for teaching). Exit codes:
//! 0 success, 1 the two methods disagree (`check`), 2 bad input or usage. User input never
//! makes it panic; errors read `slvd: <file>: row N (line L), column C: ...`.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
