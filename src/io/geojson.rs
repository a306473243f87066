//! GeoJSON output (RFC 7946): the cells and Delaunay edges of a diagram, the union of the
//! caps, and its connected components, as FeatureCollections in longitude/latitude degrees.
//!
//! ```text
//! diagram:    one Feature per non-empty cell: Polygon or MultiPolygon, properties
//!             {<the input row's other columns>, "kind": "cell", "cell": i,
//!              "area_sr": <sr>, "area_km2": <sr R^2>};
//!             one Feature per Delaunay edge: LineString or MultiLineString between the two
//!             cap centres, properties {"kind": "delaunay", "cells": [i, j]}
//! union:      one Feature, Polygon or MultiPolygon with holes, properties
//!             {"kind": "union", "area_sr", "area_km2", "covered_fraction"}
//! components: one Feature per component, a MultiPolygon (the union of its caps),
//!             properties {"kind": "component", "component": k, "caps": <rows in it>,
//!             "area_sr", "area_km2"}
//! ```
//!
//! Geometry: boundaries are densified (along great circles for cell edges and Delaunay
//! edges, along the circles for the union), so that the geodesics between consecutive
//! positions follow the true boundary; geometries that cross the antimeridian are cut there,
//! and those around a pole are closed along the map's edge at latitude ±90. Outer rings run
//! counter-clockwise and holes clockwise; every ring closes on its first position exactly.
//! The areas are `slvd`'s (exact combinatorics, rounded arithmetic); the geodesic area of a
//! cell's polygon equals it up to rounding, the union's polygons lose a relative area below
//! about 2e-7 to the chords of its circle arcs. Input columns named like one of the
//! properties above are written with the prefix `input_`; properties read from GeoJSON keep
//! their JSON values, columns read from CSV are strings.

use super::json_output::float;
use super::CapTable;
use crate::components::Components;
use crate::locate::Locator;
use crate::render::outline::{self, Region};
use crate::render::planar::{Polygon, P2};
use crate::render::project::LonLat;
use crate::union::{Arc, UnionBoundary};
use crate::Diagram;
use std::io::{self, Write};

const RESERVED: [&str; 7] = [
    "kind",
    "cell",
    "cells",
    "area_sr",
    "area_km2",
    "component",
    "caps",
];

fn text<W: Write>(w: &mut W, s: &str) -> io::Result<()> {
    serde_json::to_writer(w, s).map_err(io::Error::other)
}

fn position<W: Write>(w: &mut W, [lon, lat]: P2) -> io::Result<()> {
    w.write_all(b"[")?;
    float(w, lon)?;
    w.write_all(b",")?;
    float(w, lat)?;
    w.write_all(b"]")
}

fn line<W: Write>(w: &mut W, points: &[P2]) -> io::Result<()> {
    w.write_all(b"[")?;
    for (k, &p) in points.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        position(w, p)?;
    }
    w.write_all(b"]")
}

fn polygon<W: Write>(w: &mut W, p: &Polygon) -> io::Result<()> {
    w.write_all(b"[")?;
    line(w, &p.exterior)?;
    for hole in &p.holes {
        w.write_all(b",")?;
        line(w, hole)?;
    }
    w.write_all(b"]")
}

/// A Polygon for one polygon, else a MultiPolygon (always one with `multi`).
fn polygons_geometry<W: Write>(w: &mut W, polygons: &[Polygon], multi: bool) -> io::Result<()> {
    if let [single] = polygons {
        if !multi {
            w.write_all(b"{\"type\":\"Polygon\",\"coordinates\":")?;
            polygon(w, single)?;
            return w.write_all(b"}");
        }
    }
    w.write_all(b"{\"type\":\"MultiPolygon\",\"coordinates\":[")?;
    for (k, p) in polygons.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        polygon(w, p)?;
    }
    w.write_all(b"]}")
}

fn lines_geometry<W: Write>(w: &mut W, lines: &[Vec<P2>]) -> io::Result<()> {
    if let [single] = lines {
        w.write_all(b"{\"type\":\"LineString\",\"coordinates\":")?;
        line(w, single)?;
        return w.write_all(b"}");
    }
    w.write_all(b"{\"type\":\"MultiLineString\",\"coordinates\":[")?;
    for (k, l) in lines.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        line(w, l)?;
    }
    w.write_all(b"]}")
}

/// Writes features one after another, separated by commas.
struct Collection<W: Write> {
    out: io::BufWriter<W>,
    first: bool,
}

impl<W: Write> Collection<W> {
    fn new(out: W) -> io::Result<Collection<W>> {
        let mut out = io::BufWriter::with_capacity(1 << 16, out);
        out.write_all(b"{\"type\":\"FeatureCollection\",\"features\":[")?;
        Ok(Collection { out, first: true })
    }

    /// Start a feature; `properties` writes the inside of the properties object.
    fn feature(
        &mut self,
        properties: impl FnOnce(&mut io::BufWriter<W>) -> io::Result<()>,
    ) -> io::Result<&mut io::BufWriter<W>> {
        let w = &mut self.out;
        w.write_all(if self.first { b"\n" } else { b",\n" })?;
        self.first = false;
        w.write_all(b"{\"type\":\"Feature\",\"properties\":{")?;
        properties(w)?;
        w.write_all(b"},\"geometry\":")?;
        Ok(w)
    }

    fn end_feature(&mut self) -> io::Result<()> {
        self.out.write_all(b"}")
    }

    fn finish(mut self) -> io::Result<()> {
        self.out.write_all(b"\n]}\n")?;
        self.out.flush()
    }
}

fn areas<W: Write>(w: &mut W, area: f64, radius_km: f64) -> io::Result<()> {
    w.write_all(b",\"area_sr\":")?;
    float(w, area)?;
    w.write_all(b",\"area_km2\":")?;
    float(w, area * radius_km * radius_km)
}

/// Write the diagram's cells (with the input rows' other columns) and its Delaunay edges.
/// `table` is the input the diagram was built from; `sphere_radius_km` scales `area_km2`.
pub fn write_diagram_geojson<W: Write>(
    diagram: &Diagram,
    table: &CapTable,
    sphere_radius_km: f64,
    out: W,
) -> io::Result<()> {
    let mut features = Collection::new(out)?;
    let names: Vec<String> = table
        .extra
        .names
        .iter()
        .map(|name| {
            if RESERVED.contains(&name.as_str()) {
                format!("input_{name}")
            } else {
                name.clone()
            }
        })
        .collect();
    for i in 0..diagram.len() as u32 {
        let Some(cell) = diagram.cell(i) else {
            continue;
        };
        let polygons = LonLat.polygons(&outline::cell_region(diagram, i));
        let w = features.feature(|w| {
            let row = i as usize;
            for (k, name) in names.iter().enumerate() {
                text(w, name)?;
                w.write_all(b":")?;
                match table.extra.json(row) {
                    Some(json) => w.write_all(json[k].as_bytes())?,
                    None => text(w, &table.extra.text(row)[k])?,
                }
                w.write_all(b",")?;
            }
            write!(w, "\"kind\":\"cell\",\"cell\":{i}")?;
            areas(w, cell.area, sphere_radius_km)
        })?;
        polygons_geometry(w, &polygons, false)?;
        features.end_feature()?;
    }
    for [i, j] in diagram.delaunay() {
        let path = outline::geodesic_path(
            table.caps[i as usize].centre(),
            table.caps[j as usize].centre(),
        );
        let w = features.feature(|w| write!(w, "\"kind\":\"delaunay\",\"cells\":[{i},{j}]"))?;
        lines_geometry(w, &LonLat.lines(&path))?;
        features.end_feature()?;
    }
    features.finish()
}

/// The lon/lat polygons of the part of the union bounded by `loops`;
/// `contains` tells whether a direction is in that part.
fn union_polygons<'a, 'l>(
    diagram: &'a Diagram,
    loops: impl IntoIterator<Item = &'l Vec<Arc>>,
    contains: impl Fn([f64; 3]) -> bool + 'a,
) -> Vec<Polygon> {
    let region = Region {
        rings: outline::union_rings(diagram, loops, outline::SMALL_STEP),
        contains: Box::new(contains),
    };
    LonLat.polygons(&region)
}

/// Write the union of the caps of `diagram` (its boundary `boundary`) as one feature.
pub fn write_union_geojson<W: Write>(
    diagram: &Diagram,
    boundary: &UnionBoundary,
    sphere_radius_km: f64,
    out: W,
) -> io::Result<()> {
    let locator = Locator::new(diagram);
    let polygons = union_polygons(diagram, &boundary.loops, |u| locator.in_union(u));
    let mut features = Collection::new(out)?;
    let w = features.feature(|w| {
        w.write_all(b"\"kind\":\"union\"")?;
        areas(w, boundary.area, sphere_radius_km)?;
        w.write_all(b",\"covered_fraction\":")?;
        float(w, boundary.area / (4.0 * std::f64::consts::PI))
    })?;
    polygons_geometry(w, &polygons, false)?;
    features.end_feature()?;
    features.finish()
}

/// Write one MultiPolygon feature per component of the union: the union of its caps.
/// `contributions` is the area each row adds to the union ([`crate::union::cap_contributions`]).
pub fn write_components_geojson<W: Write>(
    diagram: &Diagram,
    boundary: &UnionBoundary,
    components: &Components,
    contributions: &[f64],
    sphere_radius_km: f64,
    out: W,
) -> io::Result<()> {
    let locator = Locator::new(diagram);
    let count = components.count as usize;
    let mut area = vec![0.0; count];
    let mut caps = vec![0usize; count];
    for (&c, &a) in components.component.iter().zip(contributions) {
        area[c as usize] += a;
        caps[c as usize] += 1;
    }
    let part = &components.component;
    // Each boundary loop bounds one component: its arcs join caps that meet.
    let mut loops: Vec<Vec<&Vec<Arc>>> = vec![Vec::new(); count];
    for arcs in &boundary.loops {
        if let Some(arc) = arcs.first() {
            loops[part[arc.circle() as usize] as usize].push(arcs);
        }
    }
    let mut features = Collection::new(out)?;
    for k in 0..count as u32 {
        let polygons = union_polygons(diagram, loops[k as usize].iter().copied(), |u| {
            locator.in_union(u) && part[locator.locate(u) as usize] == k
        });
        let w = features.feature(|w| {
            write!(
                w,
                "\"kind\":\"component\",\"component\":{k},\"caps\":{}",
                caps[k as usize]
            )?;
            areas(w, area[k as usize], sphere_radius_km)
        })?;
        polygons_geometry(w, &polygons, true)?;
        features.end_feature()?;
    }
    features.finish()
}
