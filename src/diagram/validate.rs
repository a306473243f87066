//! placeholder: the owner of this module replaces this file.
use super::Diagram;

/// One broken invariant.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation(pub String);

impl Diagram {
    /// Check the invariants of MATH.md section 7; every violation found.
    pub fn validate(&self) -> Result<(), Vec<Violation>> {
        todo!()
    }
}
