//! Fuzz targets (feature `fuzz`): functions from arbitrary bytes to a verdict, for the stable
//! harness `examples/fuzz` (`scripts/fuzz SECONDS` runs them all).
//!
//! Each target returns `Ok(signature)` when every check passed, where the signature is a short
//! summary of what the input exercised (the harness keeps inputs with new signatures as seeds
//! for further mutation), or `Err(what failed)`. A panic is a failure too; the harness
//! catches it.

mod caps;
mod construction;
mod readers;

/// A fuzz target: its name (also its corpus folder) and its check.
#[derive(Clone, Copy, Debug)]
pub struct Target {
    /// The name: `csv`, `geojson` or `construction`.
    pub name: &'static str,
    /// Runs every check of the target on one input.
    pub check: fn(&[u8]) -> Result<String, String>,
    /// Whether inputs are text (the harness then mutates with text tokens too).
    pub text: bool,
}

/// Every target.
pub const TARGETS: [Target; 3] = [
    Target {
        name: "csv",
        check: readers::csv,
        text: true,
    },
    Target {
        name: "geojson",
        check: readers::geojson,
        text: true,
    },
    Target {
        name: "construction",
        check: construction::check,
        text: false,
    },
];
