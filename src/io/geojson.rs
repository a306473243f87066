//! GeoJSON output of `slvd`: the library's writer ([`crate::geojson`]) with the input's
//! other columns as the cells' extra properties. Properties read from GeoJSON keep their JSON
//! values, columns read from CSV are strings.

use super::{CapTable, Columns};
use crate::geojson::{self, Options, Properties, Value};
use crate::Diagram;
use std::io::{self, Write};

pub use crate::geojson::{
    write_components as write_components_geojson, write_union as write_union_geojson,
};

impl Properties for Columns {
    fn names(&self) -> &[String] {
        &self.names
    }

    fn value(&self, row: usize, column: usize) -> Value<'_> {
        match self.json(row) {
            Some(json) => Value::Json(&json[column]),
            None => Value::Text(&self.text(row)[column]),
        }
    }
}

/// Write the diagram's cells (with the input rows' other columns) and its Delaunay edges.
/// `table` is the input the diagram was built from; `sphere_radius_km` scales `area_km2`.
pub fn write_diagram_geojson<W: Write>(
    diagram: &Diagram,
    table: &CapTable,
    sphere_radius_km: f64,
    out: W,
) -> io::Result<()> {
    let options = Options {
        sphere_radius_km,
        properties: Some(&table.extra),
        ..Options::default()
    };
    geojson::write_diagram(diagram, &table.caps, &options, out)
}
