//! Output of the queries: point location as CSV, the union of the caps and its components as
//! JSON. Indices are 0-based data rows of the caps file; floats are the shortest text that
//! reads back to the same f64 (`null` if not finite).
//!
//! ```text
//! locate:     cell,inside            one row per query point, in input order
//!             <generator>,true|false
//! union:      {"area": <sr>, "area_km2": <area R^2>,
//!              "arcs": [{"circle": i, "from": [x,y,z], "to": [x,y,z]} | {"circle": i, "full": true}, ...],
//!              "loops": [[arc indices...], ...],
//!              "contributions": [<sr>, ...]}          (only when asked for)
//! components: {"count": k, "component": [c_0, c_1, ...]}
//! ```
//!
//! `arcs` lists the arcs of every loop, loop after loop, each loop in boundary order (each arc
//! ends where the next one of its loop starts); `loops[k]` holds the indices into `arcs` of
//! loop `k`. An arc runs counter-clockwise around its own cap's centre, seen from outside the
//! sphere, so the union lies on its left.

use super::json_output::{float, index, indices, vector};
use crate::components::Components;
use crate::union::{Arc, UnionBoundary};
use std::io::{self, Write};

/// Write the answers of point location as CSV: a header `cell,inside`, then one row per
/// query point (`cells[q]`, `inside[q]`). The two slices have one entry per point.
pub fn write_locate_csv<W: Write>(cells: &[u32], inside: &[bool], out: W) -> io::Result<()> {
    assert_eq!(
        cells.len(),
        inside.len(),
        "bug: one cell and one flag per point"
    );
    let mut out = io::BufWriter::with_capacity(1 << 16, out);
    out.write_all(b"cell,inside\n")?;
    for (&cell, &inside) in cells.iter().zip(inside) {
        index(&mut out, cell)?;
        out.write_all(if inside { b",true\n" } else { b",false\n" })?;
    }
    out.flush()
}

/// Write the union of the caps as JSON (format above). `sphere_radius_km` scales the area to
/// `area_km2`; `contributions` (the area of `cap_i ∩ cell_i` per row) is written when given.
pub fn write_union_json<W: Write>(
    union: &UnionBoundary,
    sphere_radius_km: f64,
    contributions: Option<&[f64]>,
    out: W,
) -> io::Result<()> {
    let mut out = io::BufWriter::with_capacity(1 << 16, out);
    let w = &mut out;
    w.write_all(b"{\"area\": ")?;
    float(w, union.area)?;
    w.write_all(b", \"area_km2\": ")?;
    float(w, union.area * sphere_radius_km * sphere_radius_km)?;
    w.write_all(b",\n\"arcs\": [")?;
    let mut first = true;
    for arc in union.loops.iter().flatten() {
        w.write_all(if first { b"\n  " } else { b",\n  " })?;
        first = false;
        match *arc {
            Arc::Part { circle, from, to } => {
                w.write_all(b"{\"circle\":")?;
                index(w, circle)?;
                w.write_all(b",\"from\":")?;
                vector(w, from)?;
                w.write_all(b",\"to\":")?;
                vector(w, to)?;
                w.write_all(b"}")?;
            }
            Arc::Full { circle } => {
                w.write_all(b"{\"circle\":")?;
                index(w, circle)?;
                w.write_all(b",\"full\":true}")?;
            }
        }
    }
    w.write_all(b"],\n\"loops\": [")?;
    let mut start = 0u32;
    for (k, arcs) in union.loops.iter().enumerate() {
        w.write_all(if k > 0 { b",\n  " } else { b"\n  " })?;
        let end = start + arcs.len() as u32;
        indices(w, start..end)?;
        start = end;
    }
    w.write_all(b"]")?;
    if let Some(contributions) = contributions {
        w.write_all(b",\n\"contributions\": [")?;
        for (k, &area) in contributions.iter().enumerate() {
            if k > 0 {
                w.write_all(b",")?;
            }
            float(w, area)?;
        }
        w.write_all(b"]")?;
    }
    w.write_all(b"}\n")?;
    out.flush()
}

/// Write the components of the union as one JSON object and a newline.
pub fn write_components_json<W: Write>(components: &Components, out: W) -> io::Result<()> {
    let mut out = io::BufWriter::with_capacity(1 << 16, out);
    let w = &mut out;
    w.write_all(b"{\"count\": ")?;
    index(w, components.count)?;
    w.write_all(b", \"component\": ")?;
    indices(w, components.component.iter().copied())?;
    w.write_all(b"}\n")?;
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(write: impl FnOnce(&mut Vec<u8>) -> io::Result<()>) -> String {
        let mut bytes = Vec::new();
        write(&mut bytes).unwrap();
        String::from_utf8(bytes).unwrap()
    }

    #[test]
    fn locate_rows_in_order() {
        let out = text(|w| write_locate_csv(&[3, 0, 12], &[true, false, true], w));
        assert_eq!(out, "cell,inside\n3,true\n0,false\n12,true\n");
    }

    #[test]
    fn union_arcs_flattened_with_loop_indices() {
        let union = UnionBoundary {
            area: 1.5,
            loops: vec![
                vec![
                    Arc::Part {
                        circle: 0,
                        from: [1.0, 0.0, 0.0],
                        to: [0.0, 1.0, 0.0],
                    },
                    Arc::Part {
                        circle: 2,
                        from: [0.0, 1.0, 0.0],
                        to: [1.0, 0.0, 0.0],
                    },
                ],
                vec![Arc::Full { circle: 1 }],
            ],
        };
        let out = text(|w| write_union_json(&union, 2.0, Some(&[1.0, 0.25, 0.25]), w));
        let value: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(value["area"], 1.5);
        assert_eq!(value["area_km2"], 6.0);
        assert_eq!(value["arcs"][1]["circle"], 2);
        assert_eq!(value["arcs"][1]["from"], serde_json::json!([0.0, 1.0, 0.0]));
        assert_eq!(
            value["arcs"][2],
            serde_json::json!({"circle": 1, "full": true})
        );
        assert_eq!(value["loops"], serde_json::json!([[0, 1], [2]]));
        assert_eq!(value["contributions"], serde_json::json!([1.0, 0.25, 0.25]));
        let out = text(|w| write_union_json(&union, 1.0, None, w));
        assert!(!out.contains("contributions"));
    }

    #[test]
    fn empty_union_and_components() {
        let union = UnionBoundary {
            area: 0.0,
            loops: Vec::new(),
        };
        let value: serde_json::Value =
            serde_json::from_str(&text(|w| write_union_json(&union, 1.0, None, w))).unwrap();
        assert_eq!(value["arcs"], serde_json::json!([]));
        assert_eq!(value["loops"], serde_json::json!([]));
        let components = Components {
            count: 2,
            component: vec![0, 1, 0],
        };
        let out = text(|w| write_components_json(&components, w));
        assert_eq!(out, "{\"count\": 2, \"component\": [0,1,0]}\n");
    }
}
