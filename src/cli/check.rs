//! `slvd check`: both algorithms on one input, compared combinatorially.

use super::{construct, print, Failure};
use spherical_laguerre::diagram::compare;
use spherical_laguerre::io::CapTable;
use spherical_laguerre::predicates::ExactCounts;
use spherical_laguerre::{Diagram, Method};
use std::fmt::Write;
use std::process::ExitCode;

/// How many differences the report lists.
const SHOWN_DIFFERENCES: usize = 10;

/// Build with `clip` and with `hull`, print the sizes, exact fallbacks and times of each,
/// whether each passes `Diagram::validate` and `Diagram::certify` and whether they agree; exit
/// 0 when both are valid, certified and agree, 1 otherwise. (Both share the builder, so
/// agreement alone would not catch a builder fault; the certificate shares nothing with it.)
pub(crate) fn run(file: &str, table: &CapTable) -> Result<ExitCode, Failure> {
    let clip = construct(&table.caps, Method::Clip);
    let hull = construct(&table.caps, Method::Hull);
    let differences = compare(&clip.0, &hull.0);

    let mut report = String::new();
    let duplicates = clip.0.duplicates().len();
    let _ = writeln!(
        report,
        "input: {file}: {} caps ({duplicates} duplicates); radius: {}",
        table.caps.len(),
        table.radius.describe()
    );
    let _ = writeln!(
        report,
        "{:<6} {:>10} {:>10} {:>10} {:>16} {:>12}",
        "method", "cells", "vertices", "edges", "exact fallbacks", "seconds"
    );
    for (diagram, fallbacks, seconds) in [&clip, &hull] {
        line(&mut report, diagram, fallbacks, *seconds);
    }
    if differences.is_empty() {
        let _ = writeln!(
            report,
            "agreement: yes (same non-empty cells, Delaunay edges, vertices and duplicates)"
        );
    } else {
        let _ = writeln!(
            report,
            "agreement: NO, {} difference(s); the first:",
            differences.len()
        );
        for difference in differences.iter().take(SHOWN_DIFFERENCES) {
            let _ = writeln!(report, "  - {difference}");
        }
    }
    let mut valid = true;
    for (diagram, _, _) in [&clip, &hull] {
        let name = diagram.method().name();
        match diagram.validate() {
            Ok(()) => {
                let _ = writeln!(report, "validate {name}: ok");
            }
            Err(violations) => {
                valid = false;
                let _ = writeln!(
                    report,
                    "validate {name}: {} violation(s); the first:",
                    violations.len()
                );
                for violation in violations.iter().take(SHOWN_DIFFERENCES) {
                    let _ = writeln!(report, "  - {violation}");
                }
            }
        }
    }
    for (diagram, _, _) in [&clip, &hull] {
        let name = diagram.method().name();
        let certificate = diagram.certify(&table.caps);
        if certificate.is_certified() {
            let _ = writeln!(report, "certificate {name}: certified (exact)");
        } else {
            valid = false;
            let _ = writeln!(
                report,
                "certificate {name}: NOT certified, {} violation(s); the first:",
                certificate.violation_count()
            );
            for flaw in certificate.violations().iter().take(SHOWN_DIFFERENCES) {
                let _ = writeln!(report, "  - {flaw}");
            }
        }
    }
    print(&report)?;
    Ok(if differences.is_empty() && valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn line(report: &mut String, diagram: &Diagram, fallbacks: &ExactCounts, seconds: f64) {
    let _ = writeln!(
        report,
        "{:<6} {:>10} {:>10} {:>10} {:>16} {:>12.6}",
        diagram.method().name(),
        diagram.nonempty_count(),
        diagram.vertices().len(),
        diagram.edges().len(),
        fallbacks.total(),
        seconds
    );
}
