//! Output of the queries: point location as CSV, the union of the caps and its components as
//! JSON. Indices are 0-based data rows of the caps file; floats are the shortest text that
//! reads back to the same f64 (`null` if not finite).
//!
//! ```text
//! locate:     cell,inside[,<the query file's other columns>][,owner_<name|id>]
//!             <generator>,true|false[,...]       one row per query point, in input order
//! union:      {"area": <sr>, "area_km2": <area R^2>, "covered_fraction": <area / 4 pi>,
//!              "arcs": [{"circle": i, "from": [x,y,z], "to": [x,y,z]}
//!                       | {"circle": i, "full": true, "from": [x,y,z], "to": [x,y,z]}, ...],
//!              "loops": [[arc indices...], ...],
//!              "contributions": [<sr>, ...]}          (only when asked for)
//! components: {"count": k, "component": [c_0, c_1, ...]}
//! ```
//!
//! `arcs` lists the arcs of every loop, loop after loop, each loop in boundary order;
//! `loops[k]` holds the indices into `arcs` of loop `k`. An arc runs counter-clockwise around
//! its own cap's centre, seen from outside the sphere, so the union lies on its left. Each arc
//! ends exactly where the next one of its loop starts: the shared corner is one computed
//! point (the next arc's start), written with the same digits twice. A whole circle starts and
//! ends at one point of it.
//!
//! `locate` keeps the query file's other columns (a column named `cell` or `inside`, or like
//! the owner's column, is written with the prefix `query_`), and, when the caps have a `name`
//! column (else an `id` column), adds the owning cap's value as `owner_name` (`owner_id`).

use super::csv_input::Columns;
use super::json_output::{float, index, indices, vector};
use crate::components::Components;
use crate::predicates::Row;
use crate::render::outline::full_circle_start;
use crate::union::{Arc, UnionBoundary};
use std::io::{self, Write};

/// Write one CSV field, quoted when it would not read back as it is.
fn csv_field<W: Write>(w: &mut W, text: &str) -> io::Result<()> {
    let plain = !text.is_empty()
        && !text.contains([',', ';', '"', '\n', '\r'])
        && !text.starts_with([' ', '\t', '#'])
        && !text.ends_with([' ', '\t']);
    if plain {
        return w.write_all(text.as_bytes());
    }
    w.write_all(b"\"")?;
    w.write_all(text.replace('"', "\"\"").as_bytes())?;
    w.write_all(b"\"")
}

/// Write the answers of point location as CSV (format above): `cells[q]` and `inside[q]` per
/// query point, its values of `queries` (the query file's other columns), and, with
/// `owner = Some((k, name))`, the owning cap's value of column `k` (`name`) of `caps`.
pub fn write_locate_csv<W: Write>(
    cells: &[u32],
    inside: &[bool],
    queries: &Columns,
    owner: Option<(usize, &str)>,
    caps: &Columns,
    out: W,
) -> io::Result<()> {
    assert_eq!(
        cells.len(),
        inside.len(),
        "bug: one cell and one flag per point"
    );
    let mut out = io::BufWriter::with_capacity(1 << 16, out);
    let owner_name = owner.map(|(_, name)| format!("owner_{name}"));
    out.write_all(b"cell,inside")?;
    for name in &queries.names {
        let taken = ["cell", "inside"]
            .iter()
            .any(|t| name.eq_ignore_ascii_case(t))
            || owner_name
                .as_ref()
                .is_some_and(|o| name.eq_ignore_ascii_case(o));
        out.write_all(b",")?;
        if taken {
            out.write_all(b"query_")?;
        }
        csv_field(&mut out, name)?;
    }
    if let Some(name) = &owner_name {
        out.write_all(b",")?;
        csv_field(&mut out, name)?;
    }
    out.write_all(b"\n")?;
    let plain = queries.names.is_empty() && owner.is_none();
    for (q, (&cell, &inside)) in cells.iter().zip(inside).enumerate() {
        index(&mut out, cell)?;
        out.write_all(if inside { b",true" } else { b",false" })?;
        if !plain {
            for value in queries.text(q) {
                out.write_all(b",")?;
                csv_field(&mut out, value)?;
            }
            if let Some((k, _)) = owner {
                out.write_all(b",")?;
                csv_field(&mut out, &caps.text(cell as usize)[k])?;
            }
        }
        out.write_all(b"\n")?;
    }
    out.flush()
}

/// Write the union of the caps as JSON (format above). `planes` gives the circle of each cap
/// (for a point on a whole circle); `sphere_radius_km` scales the area to `area_km2`;
/// `contributions` (the area of `cap_i ∩ cell_i` per row) is written when given.
pub fn write_union_json<W: Write>(
    union: &UnionBoundary,
    planes: impl Fn(u32) -> Row,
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
    w.write_all(b", \"covered_fraction\": ")?;
    float(w, union.area / (4.0 * std::f64::consts::PI))?;
    w.write_all(b",\n\"arcs\": [")?;
    let mut first = true;
    for arcs in &union.loops {
        for (k, arc) in arcs.iter().enumerate() {
            w.write_all(if first { b"\n  " } else { b",\n  " })?;
            first = false;
            w.write_all(b"{\"circle\":")?;
            index(w, arc.circle())?;
            let (from, to) = match *arc {
                Arc::Part { from, .. } => {
                    // The corner shared with the next arc is that arc's start.
                    let to = match arcs[(k + 1) % arcs.len()] {
                        Arc::Part { from: next, .. } => next,
                        _ => from,
                    };
                    (from, to)
                }
                _ => {
                    w.write_all(b",\"full\":true")?;
                    let start = full_circle_start(&planes(arc.circle()));
                    (start, start)
                }
            };
            w.write_all(b",\"from\":")?;
            vector(w, from)?;
            w.write_all(b",\"to\":")?;
            vector(w, to)?;
            w.write_all(b"}")?;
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
        let none = Columns::default();
        let out =
            text(|w| write_locate_csv(&[3, 0, 12], &[true, false, true], &none, None, &none, w));
        assert_eq!(out, "cell,inside\n3,true\n0,false\n12,true\n");
    }

    #[test]
    fn locate_keeps_query_columns_and_names_the_owner() {
        let queries = Columns::new(
            vec!["id".into(), "cell".into(), "owner_name".into()],
            ["q, 1", "a", "b", " q2", "c", "\"d\""]
                .map(Box::from)
                .to_vec(),
            None,
        );
        let caps = Columns::new(
            vec!["name".into()],
            ["Tokyo", "Lagos"].map(Box::from).to_vec(),
            None,
        );
        let out = text(|w| {
            write_locate_csv(
                &[1, 0],
                &[true, false],
                &queries,
                Some((0, "name")),
                &caps,
                w,
            )
        });
        assert_eq!(
            out,
            "cell,inside,id,query_cell,query_owner_name,owner_name\n\
             1,true,\"q, 1\",a,b,Lagos\n\
             0,false,\" q2\",c,\"\"\"d\"\"\",Tokyo\n"
        );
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
        // Cap 1's circle: the plane z >= 0.5 (a circle of radius 60 degrees about the pole).
        let planes = |_| [0.0, 0.0, 1.0, 0.5];
        let out = text(|w| write_union_json(&union, planes, 2.0, Some(&[1.0, 0.25, 0.25]), w));
        let value: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(value["area"], 1.5);
        assert_eq!(value["area_km2"], 6.0);
        assert_eq!(value["arcs"][1]["circle"], 2);
        assert_eq!(value["arcs"][1]["from"], serde_json::json!([0.0, 1.0, 0.0]));
        // Arc 0 ends where arc 1 starts, and the whole circle starts and ends on the circle.
        assert_eq!(value["arcs"][0]["to"], value["arcs"][1]["from"]);
        assert_eq!(value["arcs"][2]["full"], true);
        assert_eq!(value["arcs"][2]["from"], value["arcs"][2]["to"]);
        assert!((value["arcs"][2]["from"][2].as_f64().unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(
            value["covered_fraction"],
            1.5 / (4.0 * std::f64::consts::PI)
        );
        assert_eq!(value["loops"], serde_json::json!([[0, 1], [2]]));
        assert_eq!(value["contributions"], serde_json::json!([1.0, 0.25, 0.25]));
        let out = text(|w| write_union_json(&union, planes, 1.0, None, w));
        assert!(!out.contains("contributions"));
    }

    #[test]
    fn empty_union_and_components() {
        let union = UnionBoundary {
            area: 0.0,
            loops: Vec::new(),
        };
        let value: serde_json::Value = serde_json::from_str(&text(|w| {
            write_union_json(&union, |_| [0.0; 4], 1.0, None, w)
        }))
        .unwrap();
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
