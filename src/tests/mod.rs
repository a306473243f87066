//! Tests that need the crate's internals: the builder on hand-made dual complexes, and the
//! queries on diagrams of raw planes. They share the integration tests' helpers
//! (`tests/common`), which use only the public API.

#[path = "../../tests/common/mod.rs"]
pub(crate) mod common;

mod builder;
mod queries;
