//! JSON output of a diagram, streamed through a buffer.
//!
//! The diagram format (issue 2, item 6), indices being 0-based data rows:
//!
//! ```text
//! {"n": <input rows>, "method": "clip"|"hull",
//!  "vertices": [[x,y,z], ...],
//!  "cells": [ {"vertices":[v0,v1,...], "neighbors":[g0,g1,...], "area": <sr>,
//!              "area_km2": <area R^2>} | null, ... ],
//!  "edges": [ {"cells":[i,j], "vertices":[a,b] | [], "normal":[x,y,z]}, ... ],
//!  "delaunay": [[i,j], ...],
//!  "duplicates": [[k,i], ...]}
//! ```
//!
//! `cells[i]` is `null` when region `i` is empty (a hidden cap or a duplicate);
//! `neighbors[k]` lies across the edge from `vertices[k]` to `vertices[k+1]` (cyclically);
//! `normal` is the unit normal of the edge's great circle, pointing into `cells[0]`'s side;
//! `vertices: []` marks an edge that is a whole great circle. Floats are printed with the
//! shortest representation that reads back to the same f64.

use super::radius_column::{RadiusChoice, UnitSource};
use crate::diagram::Diagram;
use crate::predicates::ExactCounts;
use std::io::{self, Write};

/// Counts and timing of one construction, printed by `slvd diagram --format summary`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Summary {
    pub method: &'static str,
    /// The radius column read.
    pub radius_column: String,
    /// Its unit (`deg`, `rad`, `km`, `m`).
    pub radius_unit: &'static str,
    /// Where the unit came from: `flag`, `column name` or `default`.
    pub radius_unit_from: &'static str,
    /// Input rows, duplicates included.
    pub caps: usize,
    pub nonempty_cells: usize,
    pub vertices: usize,
    pub edges: usize,
    pub duplicates: usize,
    /// How often the exact stage of the predicates ran during the construction.
    pub exact_fallbacks: ExactCounts,
    /// All exact fallbacks together.
    pub exact_fallbacks_total: u64,
    /// Time from the caps to the finished diagram (planes, duplicates, algorithm, builder),
    /// without reading the input or writing the output.
    pub construction_seconds: f64,
}

impl Summary {
    /// The summary of `diagram`, built in `seconds` with `fallbacks` exact-stage runs from
    /// caps whose radii were read as `radius` says.
    pub fn new(
        diagram: &Diagram,
        fallbacks: ExactCounts,
        seconds: f64,
        radius: &RadiusChoice,
    ) -> Summary {
        Summary {
            method: diagram.method().name(),
            radius_column: radius.column.clone(),
            radius_unit: radius.unit.label(),
            radius_unit_from: match radius.source {
                UnitSource::Flag => "flag",
                UnitSource::ColumnName => "column name",
                UnitSource::Default => "default",
            },
            caps: diagram.len(),
            nonempty_cells: diagram.nonempty_count(),
            vertices: diagram.vertices().len(),
            edges: diagram.edges().len(),
            duplicates: diagram.duplicates().len(),
            exact_fallbacks: fallbacks,
            exact_fallbacks_total: fallbacks.total(),
            construction_seconds: seconds,
        }
    }
}

/// Write `summary` as one JSON object and a newline.
pub fn write_summary_json<W: Write>(summary: &Summary, mut out: W) -> io::Result<()> {
    serde_json::to_writer(&mut out, summary).map_err(io::Error::other)?;
    writeln!(out)?;
    out.flush()
}

pub(super) fn float<W: Write>(out: &mut W, x: f64) -> io::Result<()> {
    // serde_json prints the shortest round-trip form, and `null` for a non-finite value.
    serde_json::to_writer(out, &x).map_err(io::Error::other)
}

pub(super) fn vector<W: Write>(out: &mut W, v: [f64; 3]) -> io::Result<()> {
    out.write_all(b"[")?;
    float(out, v[0])?;
    out.write_all(b",")?;
    float(out, v[1])?;
    out.write_all(b",")?;
    float(out, v[2])?;
    out.write_all(b"]")
}

/// A decimal integer, without the formatting machinery (indices are most of the output).
pub(super) fn index<W: Write>(out: &mut W, mut i: u32) -> io::Result<()> {
    let mut digits = [0u8; 10];
    let mut start = digits.len();
    loop {
        start -= 1;
        digits[start] = b'0' + (i % 10) as u8;
        i /= 10;
        if i == 0 {
            break;
        }
    }
    out.write_all(&digits[start..])
}

pub(super) fn indices<W: Write>(
    out: &mut W,
    items: impl IntoIterator<Item = u32>,
) -> io::Result<()> {
    out.write_all(b"[")?;
    for (k, i) in items.into_iter().enumerate() {
        if k > 0 {
            out.write_all(b",")?;
        }
        index(out, i)?;
    }
    out.write_all(b"]")
}

/// A JSON array of `items`, one per line, each written by `each`.
fn array<W: Write, T>(
    out: &mut W,
    items: impl IntoIterator<Item = T>,
    mut each: impl FnMut(&mut W, T) -> io::Result<()>,
) -> io::Result<()> {
    out.write_all(b"[")?;
    for (k, item) in items.into_iter().enumerate() {
        out.write_all(if k > 0 { b",\n  " } else { b"\n  " })?;
        each(out, item)?;
    }
    out.write_all(b"]")
}

/// Write `diagram` in the JSON format above, buffered, followed by a newline;
/// `sphere_radius_km` scales the areas to `area_km2`.
pub fn write_diagram_json<W: Write>(
    diagram: &Diagram,
    sphere_radius_km: f64,
    out: W,
) -> io::Result<()> {
    let mut out = io::BufWriter::with_capacity(1 << 20, out);
    let w = &mut out;
    write!(
        w,
        "{{\"n\": {}, \"method\": \"{}\",\n\"vertices\": ",
        diagram.len(),
        diagram.method().name()
    )?;
    array(w, diagram.vertices().iter(), |w, v| vector(w, *v))?;
    w.write_all(b",\n\"cells\": ")?;
    array(w, 0..diagram.len() as u32, |w, i| match diagram.cell(i) {
        None => w.write_all(b"null"),
        Some(cell) => {
            w.write_all(b"{\"vertices\":")?;
            indices(w, cell.vertices.iter().copied())?;
            w.write_all(b",\"neighbors\":")?;
            indices(w, cell.neighbors.iter().copied())?;
            w.write_all(b",\"area\":")?;
            float(w, cell.area)?;
            w.write_all(b",\"area_km2\":")?;
            float(w, cell.area * sphere_radius_km * sphere_radius_km)?;
            w.write_all(b"}")
        }
    })?;
    w.write_all(b",\n\"edges\": ")?;
    array(w, diagram.edges().iter(), |w, edge| {
        w.write_all(b"{\"cells\":")?;
        indices(w, edge.cells)?;
        w.write_all(b",\"vertices\":")?;
        indices(w, edge.vertices.into_iter().flatten())?;
        w.write_all(b",\"normal\":")?;
        vector(w, diagram.edge_normal(edge))?;
        w.write_all(b"}")
    })?;
    w.write_all(b",\n\"delaunay\": ")?;
    array(w, diagram.delaunay(), indices)?;
    w.write_all(b",\n\"duplicates\": ")?;
    array(w, diagram.duplicates(), indices)?;
    w.write_all(b"}\n")?;
    out.flush()
}
