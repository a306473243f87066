//! `slvd verify`: the exact certificate of a diagram read from a JSON file, made by this
//! program or any other.

use super::{print, read_file, Failure, InputArgs};
use spherical_laguerre::diagram::Certificate;
use spherical_laguerre::io;
use std::fmt::Write;
use std::process::ExitCode;

/// How the outcome is printed.
#[derive(Clone, Copy, clap::ValueEnum)]
pub(crate) enum VerifyFormat {
    /// A line saying whether the diagram is certified, then the first violations.
    Text,
    /// One JSON object: `certified`, the counts checked, the number of violations, the first
    /// ones, and the time of the certificate itself (without reading the files).
    Summary,
}

/// How many violations are printed.
const SHOWN: usize = 10;

/// Certify the diagram in `diagram_file` against the caps of `input`: exit 0 when certified,
/// 1 when a violation is found.
pub(crate) fn run(
    input: &InputArgs,
    diagram_file: &str,
    tolerance: f64,
    format: VerifyFormat,
) -> Result<ExitCode, Failure> {
    if input.input == "-" && diagram_file == "-" {
        return Err(Failure::Usage(
            "the caps and the diagram cannot both be read from standard input".into(),
        ));
    }
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(Failure::Usage(format!(
            "--tolerance {tolerance} must be finite and not negative"
        )));
    }
    let table = input.read()?;
    let claim = read_file(diagram_file, |reader| io::read_diagram_json(reader))?;
    if claim.len() != table.caps.len() {
        return Err(Failure::Usage(format!(
            "{diagram_file}: the diagram has {} cells but {} has {} caps",
            claim.len(),
            input.input,
            table.caps.len()
        )));
    }
    let start = std::time::Instant::now();
    let certificate = claim.certify(&table.caps, tolerance);
    let seconds = start.elapsed().as_secs_f64();
    let text = match format {
        VerifyFormat::Text => text(&certificate, diagram_file),
        VerifyFormat::Summary => summary(&certificate, seconds),
    };
    print(&text)?;
    Ok(if certificate.is_certified() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn text(certificate: &Certificate, file: &str) -> String {
    let c = &certificate.counts;
    let mut out = String::new();
    if certificate.is_certified() {
        let _ =
            writeln!(
            out,
            "certified: {file} is the diagram of the {} caps ({} cells, {} vertices, {} edges; \
             {} caps hidden, {} duplicates; {} coordinates within {:e} of the exact vertices)",
            c.caps, c.cells, c.vertices, c.edges, c.hidden, c.duplicates, c.coordinates, c.tolerance
        );
    } else {
        let _ = writeln!(
            out,
            "NOT certified: {file}: {} violation(s); the first:",
            certificate.violation_count()
        );
        for flaw in certificate.violations().iter().take(SHOWN) {
            let _ = writeln!(out, "  - {flaw}");
        }
    }
    out
}

fn summary(certificate: &Certificate, seconds: f64) -> String {
    let first: Vec<String> = certificate
        .violations()
        .iter()
        .take(SHOWN)
        .map(|f| f.to_string())
        .collect();
    let value = serde_json::json!({
        "certified": certificate.is_certified(),
        "counts": certificate.counts,
        "violations": certificate.violation_count(),
        "first_violations": first,
        "certify_seconds": seconds,
    });
    format!("{value}\n")
}
