//! GeoJSON output (RFC 7946): the cells and Delaunay edges of a diagram, the union of the
//! caps, and its connected components, as FeatureCollections in longitude/latitude degrees.
//! This is the writer behind `slvd ... --format geojson` (feature `geojson`, enabled by
//! `cli`), so a program using the library writes the same bytes as the command line.
//!
//! ```text
//! diagram:    one Feature per non-empty cell: Polygon or MultiPolygon, properties
//!             {<the row's extra properties>, "kind": "cell", "cell": i,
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
//! The areas are the diagram's (exact combinatorics, rounded arithmetic); the geodesic area
//! of a cell's polygon equals it up to rounding, the union's polygons lose a relative area
//! below about 2e-7 to the chords of its circle arcs. Floats are written in the shortest form
//! that reads back to the same f64.
//!
//! Extra properties of the cells ([`Properties`]) are written before the others, in their
//! order; one named like a property above gets the prefix `input_` (`kind` becomes
//! `input_kind`).
//!
//! # Example
//!
//! ```
//! use spherical_laguerre::geojson::{self, Options, Properties, Value};
//! use spherical_laguerre::{diagram, Cap, Method, RadiusUnit};
//!
//! /// A name per cap.
//! struct Names(Vec<String>, [String; 1]);
//!
//! impl Properties for Names {
//!     fn names(&self) -> &[String] {
//!         &self.1
//!     }
//!     fn value(&self, row: usize, _column: usize) -> Value<'_> {
//!         Value::Text(&self.0[row])
//!     }
//! }
//!
//! let deg = RadiusUnit::Degrees;
//! let caps = [
//!     Cap::from_lon_lat(0.0, 0.0, 10.0, deg)?,
//!     Cap::from_lon_lat(180.0, 0.0, 20.0, deg)?,
//! ];
//! let d = diagram(&caps, Method::Clip)?;
//! let names = Names(vec!["west".into(), "east".into()], ["name".into()]);
//! let options = Options {
//!     properties: Some(&names),
//!     ..Options::default()
//! };
//! let mut out = Vec::new();
//! geojson::write_diagram(&d, &caps, &options, &mut out)?;
//! let text = String::from_utf8(out)?;
//! assert!(text.starts_with("{\"type\":\"FeatureCollection\""));
//! assert!(text.contains("{\"name\":\"west\",\"kind\":\"cell\",\"cell\":0,"));
//! // Two hemispheres and the Delaunay edge between their centres.
//! assert_eq!(text.matches("\"type\":\"Feature\"").count(), 3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::cap::{Cap, EARTH_RADIUS_KM};
use crate::components::Components;
use crate::locate::Locator;
use crate::render::outline::{self, Region};
use crate::render::planar::{Polygon, P2};
use crate::render::project::LonLat;
use crate::union::{Arc, UnionBoundary};
use crate::Diagram;
use std::io::{self, Write};

/// The names of the properties this module writes; extra properties named so get `input_`.
const RESERVED: [&str; 7] = [
    "kind",
    "cell",
    "cells",
    "area_sr",
    "area_km2",
    "component",
    "caps",
];

/// Extra properties of the cells, one value per input row and property, written on each
/// cell's feature (the command line's other input columns: a station name, say).
pub trait Properties {
    /// The property names, in the order they are written.
    fn names(&self) -> &[String];
    /// The value of property `column` (an index into [`Properties::names`]) for input row
    /// `row`. It is asked for every non-empty cell's row, `row < diagram.len()`.
    fn value(&self, row: usize, column: usize) -> Value<'_>;
}

/// One property value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Value<'a> {
    /// Text, written as a JSON string (escaped as JSON requires).
    Text(&'a str),
    /// One JSON value (`12.5`, `"Oslo"`, `null`, `[1,2]`, ...), written as given. The caller
    /// guarantees that it is valid JSON; an invalid one makes the output invalid.
    Json(&'a str),
}

/// What [`write_diagram`] writes besides the cells' geometry; build it as
/// `Options { delaunay: false, ..Options::default() }`.
#[derive(Clone, Copy)]
pub struct Options<'a> {
    /// The sphere's radius in km, for `area_km2` (finite and positive; default
    /// [`EARTH_RADIUS_KM`]).
    pub sphere_radius_km: f64,
    /// Whether to write the Delaunay edges after the cells (default `true`).
    pub delaunay: bool,
    /// Extra properties of the cells (default none).
    pub properties: Option<&'a dyn Properties>,
}

impl Default for Options<'_> {
    fn default() -> Self {
        Options {
            sphere_radius_km: EARTH_RADIUS_KM,
            delaunay: true,
            properties: None,
        }
    }
}

impl std::fmt::Debug for Options<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Options")
            .field("sphere_radius_km", &self.sphere_radius_km)
            .field("delaunay", &self.delaunay)
            .field("properties", &self.properties.map(Properties::names))
            .finish()
    }
}

fn text<W: Write>(w: &mut W, s: &str) -> io::Result<()> {
    serde_json::to_writer(w, s).map_err(io::Error::other)
}

fn float<W: Write>(w: &mut W, x: f64) -> io::Result<()> {
    // serde_json prints the shortest round-trip form, and `null` for a non-finite value.
    serde_json::to_writer(w, &x).map_err(io::Error::other)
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

/// Write the diagram's cells and (with `options.delaunay`) its Delaunay edges as one
/// FeatureCollection, followed by a newline. `caps` are the caps the diagram was built from
/// (the Delaunay edges join their centres).
///
/// # Errors
///
/// The writer's errors, and [`io::ErrorKind::InvalidInput`] when `caps` has not one cap per
/// row of the diagram (nothing is written then).
pub fn write_diagram<W: Write>(
    diagram: &Diagram,
    caps: &[Cap],
    options: &Options<'_>,
    out: W,
) -> io::Result<()> {
    if caps.len() != diagram.len() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{} caps for a diagram of {} rows: pass the caps it was built from",
                caps.len(),
                diagram.len()
            ),
        ));
    }
    let extra: &[String] = options.properties.map_or(&[], |p| p.names());
    let names: Vec<String> = extra
        .iter()
        .map(|name| {
            if RESERVED.contains(&name.as_str()) {
                format!("input_{name}")
            } else {
                name.clone()
            }
        })
        .collect();
    let mut features = Collection::new(out)?;
    for i in 0..diagram.len() as u32 {
        let Some(cell) = diagram.cell(i) else {
            continue;
        };
        let polygons = LonLat.polygons(&outline::cell_region(diagram, i));
        let w = features.feature(|w| {
            if let Some(properties) = options.properties {
                for (k, name) in names.iter().enumerate() {
                    text(w, name)?;
                    w.write_all(b":")?;
                    match properties.value(i as usize, k) {
                        Value::Json(json) => w.write_all(json.as_bytes())?,
                        Value::Text(s) => text(w, s)?,
                    }
                    w.write_all(b",")?;
                }
            }
            write!(w, "\"kind\":\"cell\",\"cell\":{i}")?;
            areas(w, cell.area, options.sphere_radius_km)
        })?;
        polygons_geometry(w, &polygons, false)?;
        features.end_feature()?;
    }
    if options.delaunay {
        for [i, j] in diagram.delaunay() {
            let path = outline::geodesic_path(caps[i as usize].centre(), caps[j as usize].centre());
            let w = features.feature(|w| write!(w, "\"kind\":\"delaunay\",\"cells\":[{i},{j}]"))?;
            lines_geometry(w, &LonLat.lines(&path))?;
            features.end_feature()?;
        }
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

/// Write the union of the caps of `diagram` as a FeatureCollection of one feature, followed
/// by a newline. `boundary` is [`crate::union_boundary`]`(diagram)`; `sphere_radius_km`
/// scales `area_km2`.
///
/// # Errors
///
/// The writer's errors.
pub fn write_union<W: Write>(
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

/// Write one MultiPolygon feature per component of the union (the union of its caps) as a
/// FeatureCollection, followed by a newline. `boundary` is [`crate::union_boundary`],
/// `components` [`crate::components()`] and `contributions` [`crate::cap_contributions`]
/// of `diagram` (the area each row adds to the union); `sphere_radius_km` scales `area_km2`.
///
/// # Errors
///
/// The writer's errors, and [`io::ErrorKind::InvalidInput`] when `components` or
/// `contributions` has not one entry per row of the diagram (nothing is written then).
pub fn write_components<W: Write>(
    diagram: &Diagram,
    boundary: &UnionBoundary,
    components: &Components,
    contributions: &[f64],
    sphere_radius_km: f64,
    out: W,
) -> io::Result<()> {
    let n = diagram.len();
    if components.component.len() != n || contributions.len() != n {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{} component labels and {} contributions for a diagram of {n} rows",
                components.component.len(),
                contributions.len()
            ),
        ));
    }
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
