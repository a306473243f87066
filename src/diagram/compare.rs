//! placeholder: the owner of this module replaces this file.
use super::Diagram;

/// One combinatorial difference between two diagrams.
#[derive(Clone, Debug, PartialEq)]
pub struct Difference(pub String);

/// Combinatorial differences between `a` and `b` (empty when they agree).
pub fn compare(a: &Diagram, b: &Diagram) -> Vec<Difference> {
    let _ = (a, b);
    todo!()
}
