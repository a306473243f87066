//! `slvd locate`, `slvd union`, `slvd components`: the queries answered through the diagram.

use super::progress::{self, Progress};
use super::{read_points, write_output, Failure, InputArgs, QueryArgs, QueryFormat};
use rayon::prelude::*;
use spherical_laguerre::io::{self, CapTable};
use spherical_laguerre::locate::Locator;
use spherical_laguerre::{components as comp, diagram, union as uni, Diagram};
use std::process::ExitCode;

/// The caps of `input` and their diagram, built as `query` says.
fn build(input: &InputArgs, query: &QueryArgs) -> Result<(CapTable, Diagram), Failure> {
    let table = input.read()?;
    // `read` rejects an input without data rows, the only error of `diagram`.
    let diagram =
        diagram(&table.caps, query.method.into()).map_err(|e| Failure::Usage(e.to_string()))?;
    Ok((table, diagram))
}

/// Locate every point of the file `points` in the diagram of `input`; write `cell,inside`.
pub(crate) fn locate(
    input: &InputArgs,
    points: &str,
    query: &QueryArgs,
) -> Result<ExitCode, Failure> {
    if points == "-" && input.input == "-" {
        return Err(Failure::Usage(
            "the caps and the points cannot both be read from standard input".into(),
        ));
    }
    let (table, diagram) = build(input, query)?;
    let queries = read_points(points)?;
    let locator = Locator::new(&diagram);
    drop(diagram);
    let n = queries.points.len();
    // In about a hundred chunks when a bar is shown: each is still parallel inside.
    let chunk = (n / 100).max(1 << 16);
    let bar = Progress::new("locate", n as u64, "points", n >= progress::POINTS);
    let mut cells = Vec::with_capacity(n);
    let mut inside = Vec::with_capacity(n);
    for part in queries.points.chunks(chunk) {
        cells.extend(locator.locate_many(part));
        inside.par_extend(part.par_iter().map(|&u| locator.in_union(u)));
        bar.advance(part.len() as u64);
    }
    drop(bar);
    let owner = table
        .extra
        .find(&["name", "id"])
        .map(|k| (k, table.extra.names[k].as_str()));
    write_output(query.output.as_ref(), |out| {
        io::write_locate_csv(&cells, &inside, &queries.extra, owner, &table.extra, out)
    })?;
    Ok(ExitCode::SUCCESS)
}

/// Write the area and the boundary of the union of the caps of `input` (and, with
/// `contributions`, each cap's share of the area).
pub(crate) fn union(
    input: &InputArgs,
    contributions: bool,
    format: QueryFormat,
    query: &QueryArgs,
) -> Result<ExitCode, Failure> {
    let radius = input.sphere_radius()?;
    let (_, diagram) = build(input, query)?;
    let boundary = uni::union_boundary(&diagram);
    let shares = contributions.then(|| uni::cap_contributions(&diagram));
    write_output(query.output.as_ref(), |out| match format {
        QueryFormat::Json => io::write_union_json(
            &boundary,
            |i| *diagram.plane(i),
            radius,
            shares.as_deref(),
            out,
        ),
        QueryFormat::Geojson => io::write_union_geojson(&diagram, &boundary, radius, out),
    })?;
    Ok(ExitCode::SUCCESS)
}

/// Write the connected components of the union of the caps of `input`.
pub(crate) fn components(
    input: &InputArgs,
    format: QueryFormat,
    query: &QueryArgs,
) -> Result<ExitCode, Failure> {
    let radius = input.sphere_radius()?;
    let (_, diagram) = build(input, query)?;
    let found = comp::components(&diagram);
    write_output(query.output.as_ref(), |out| match format {
        QueryFormat::Json => io::write_components_json(&found, out),
        QueryFormat::Geojson => {
            let boundary = uni::union_boundary(&diagram);
            let shares = uni::cap_contributions(&diagram);
            io::write_components_geojson(&diagram, &boundary, &found, &shares, radius, out)
        }
    })?;
    Ok(ExitCode::SUCCESS)
}
