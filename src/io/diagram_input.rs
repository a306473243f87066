//! Reading a diagram in the JSON format of `slvd diagram` (see `json_output`), from this
//! program or any other, as a [`ClaimedDiagram`] to certify.
//!
//! Only the combinatorial parts and the vertex coordinates are read: `n` (optional),
//! `vertices`, `cells` (`vertices`, `neighbors`; `area` is ignored), `edges` (`cells`,
//! `vertices`; `normal` is ignored) and `duplicates` (optional, empty when missing). Anything
//! that does not fit the format (JSON syntax, a missing key, a negative or fractional index, a
//! coordinate that is not a number, an edge with one endpoint, `n` different from the number
//! of cells) is an error naming the place; index ranges and the consistency of the lists are
//! not checked here but by the certificate, which names what is wrong.

use super::InputError;
use crate::diagram::{ClaimedDiagram, Edge};
use serde::Deserialize;
use std::io::Read;

#[derive(Deserialize)]
struct DiagramJson {
    n: Option<usize>,
    vertices: Vec<[f64; 3]>,
    cells: Vec<Option<CellJson>>,
    edges: Vec<EdgeJson>,
    #[serde(default)]
    duplicates: Vec<[u32; 2]>,
}

#[derive(Deserialize)]
struct CellJson {
    vertices: Vec<u32>,
    neighbors: Vec<u32>,
}

#[derive(Deserialize)]
struct EdgeJson {
    cells: [u32; 2],
    vertices: Vec<u32>,
}

/// Read a diagram in `slvd`'s JSON format.
pub fn read_diagram_json<R: Read>(reader: R) -> Result<ClaimedDiagram, InputError> {
    let bad = |message: String| {
        InputError::Read(format!("not a diagram in slvd's JSON format: {message}"))
    };
    let json: DiagramJson =
        serde_json::from_reader(std::io::BufReader::new(reader)).map_err(|e| bad(e.to_string()))?;
    if let Some(n) = json.n {
        if n != json.cells.len() {
            return Err(bad(format!(
                "\"n\" is {n} but there are {} cells",
                json.cells.len()
            )));
        }
    }
    let mut claim = ClaimedDiagram::new(json.vertices);
    for cell in &json.cells {
        claim.push_cell(
            cell.as_ref()
                .map(|c| (c.vertices.as_slice(), c.neighbors.as_slice())),
        );
    }
    let mut edges = Vec::with_capacity(json.edges.len());
    for (k, edge) in json.edges.iter().enumerate() {
        let vertices = match edge.vertices.as_slice() {
            [] => None,
            &[a, b] => Some([a, b]),
            other => {
                return Err(bad(format!(
                    "edge {k} has {} vertices; an edge has two, or none for a full circle",
                    other.len()
                )))
            }
        };
        edges.push(Edge {
            cells: edge.cells,
            vertices,
        });
    }
    claim.set_edges(edges);
    claim.set_duplicates(json.duplicates);
    Ok(claim)
}
