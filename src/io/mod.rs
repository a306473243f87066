//! Reading caps and query points from CSV, GeoJSON or `.npy` arrays; writing diagrams and query answers (CSV, JSON).
//!
//! This is the boundary of the library: every value read here is validated once (through
//! [`crate::Cap`]) and every problem is a typed [`InputError`] naming the data row, the file
//! line and the column. Data rows are numbered from 0; the header, comment lines (starting
//! with `#`) and blank lines do not count. These 0-based data rows are the generator indices
//! used everywhere in the output.

mod csv_input;
mod diagram_input;
mod geojson;
mod geojson_input;
mod json_output;
mod npy;
mod npz;
mod query_output;
mod radius_column;

pub use csv_input::{
    read_caps, read_caps_as, read_points, read_sites, CapTable, Columns, InputError, PointTable,
    SiteTable,
};
pub use diagram_input::read_diagram_json;
pub use geojson::{write_components_geojson, write_diagram_geojson, write_union_geojson};
pub use geojson_input::{read_caps_geojson, read_points_geojson, read_sites_geojson};
pub use json_output::{write_diagram_json, write_summary_json, Summary};
pub use npy::{read_caps_npy, read_points_npy, write_npy_header};
pub use npz::write_diagram_npz;
pub use query_output::{write_components_json, write_locate_csv, write_union_json};
pub use radius_column::{RadiusChoice, RadiusSpec, UnitName, UnitSource};
