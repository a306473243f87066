//! `slvd explain`: the correspondence between the two algorithms, printed for teaching.
//!
//! Algorithm 1 clips the polytope `I(G) = {x : x . c_i <= cos r_i for all i}`; Algorithm 2
//! builds the hull `C(G*)` of the dual points `P_i* = c_i / cos r_i`. They are polar duals:
//! a vertex of I(G) (where the planes of the caps around a Voronoi vertex meet) pairs with the
//! facet of C(G*) spanned by the same caps' dual points, an edge with an edge, the face of
//! cap i with the hull vertex `P_i*`, and a cap whose plane cuts nothing from I(G) (an empty
//! cell) with a dual point inside or on the hull. The left column comes from the clip
//! diagram, the right one from the hull diagram; pairs are matched by their sets of caps.
//! `--picture OUT` also draws the two polytopes and the sphere between them
//! ([`render::polytopes_svg`]), as SVG or PNG by the extension of `OUT`, with its width and
//! viewing direction set by `--size` and `--centre`.

use super::{construct, print, Failure};
use spherical_laguerre::io::CapTable;
use spherical_laguerre::render::{self, polytope_vertex};
use spherical_laguerre::vector::dual_point;
use spherical_laguerre::{Diagram, Method};
use std::collections::HashMap;
use std::fmt::Write;
use std::path::Path;
use std::process::ExitCode;

/// The largest input `explain` accepts: its output is meant to be read.
const MAX_CAPS: usize = 200;

/// The file format of `--picture OUT`, chosen by its extension.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum PictureKind {
    Svg,
    Png,
}

impl PictureKind {
    /// The format `path` asks for: `.svg` or `.png` (any case), else a usage error.
    pub(crate) fn of(path: &Path) -> Result<PictureKind, Failure> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("svg") => Ok(PictureKind::Svg),
            Some("png") => Ok(PictureKind::Png),
            _ => Err(Failure::Usage(format!(
                "--picture {}: name the picture with a .svg or .png extension",
                path.display()
            ))),
        }
    }
}

/// Where and how `--picture` draws: the file, its format, the width in pixels and the
/// direction it is seen from (`None`: the default of [`render::polytopes_svg`]).
pub(crate) struct PictureRequest<'a> {
    pub(crate) path: &'a Path,
    pub(crate) kind: PictureKind,
    pub(crate) width: u32,
    pub(crate) towards: Option<[f64; 3]>,
}

pub(crate) fn run(table: &CapTable, picture: Option<PictureRequest>) -> Result<ExitCode, Failure> {
    if table.caps.len() > MAX_CAPS {
        return Err(Failure::Usage(format!(
            "explain is meant for small inputs (at most {MAX_CAPS} caps, this one has {}); \
             use `slvd diagram` or `slvd check`",
            table.caps.len()
        )));
    }
    let (clip, _, _) = construct(&table.caps, Method::Clip);
    let (hull, _, _) = construct(&table.caps, Method::Hull);
    if let Some(picture) = picture {
        let svg = render::polytopes_svg(&clip, &hull, picture.width, picture.towards);
        let bytes = match picture.kind {
            PictureKind::Svg => svg.into_bytes(),
            PictureKind::Png => {
                render::png(&svg).map_err(|e| Failure::Usage(format!("cannot draw: {e}")))?
            }
        };
        write_whole(picture.path, &bytes)?;
    }
    print(&explain(&clip, &hull))?;
    Ok(ExitCode::SUCCESS)
}

/// Write `bytes` to `path` through a temporary file beside it, renamed into place, so that
/// a failure leaves no partial file.
fn write_whole(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let failure = |error| Failure::Write {
        file: path.display().to_string(),
        error,
    };
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}.tmp", std::process::id()));
    let temporary = path.with_file_name(name);
    let written =
        std::fs::write(&temporary, bytes).and_then(|()| std::fs::rename(&temporary, path));
    if let Err(error) = written {
        let _ = std::fs::remove_file(&temporary);
        return Err(failure(error));
    }
    Ok(())
}

/// A vector with six decimals and a sign, with no negative zero (stable output).
fn vector(v: [f64; 3]) -> String {
    let part = |x: f64| {
        let text = format!("{x:+.6}");
        if text == "-0.000000" {
            "+0.000000".to_string()
        } else {
            text
        }
    };
    format!("({}, {}, {})", part(v[0]), part(v[1]), part(v[2]))
}

fn list(prefix: &str, items: &[u32], suffix: &str) -> String {
    let names: Vec<String> = items
        .iter()
        .map(|i| format!("{prefix}{i}{suffix}"))
        .collect();
    names.join(" ")
}

/// Rows of two columns, the left padded so the pairing arrows line up.
fn side_by_side(out: &mut String, title: &str, rows: &[(String, String)]) {
    let _ = writeln!(out, "\n{title}");
    if rows.is_empty() {
        let _ = writeln!(out, "  (none)");
        return;
    }
    let width = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    for (left, right) in rows {
        let pad = width - left.chars().count();
        let _ = writeln!(out, "  {left}{:pad$}  <->  {right}", "");
    }
}

/// The text of `slvd explain` for the two diagrams of one input.
fn explain(clip: &Diagram, hull: &Diagram) -> String {
    let mut out = String::new();
    let n = clip.len() as u32;
    let _ = writeln!(
        out,
        "{n} caps. Cap i: centre c_i, radius r_i; plane x . c_i = cos r_i; dual point \
         P_i* = c_i / cos r_i;\nLaguerre proximity L_i(u) = u . P_i* (the largest owns u).\n\
         Left:  the polytope I(G) = {{x : x . c_i <= cos r_i}} (Algorithm 1, --method clip).\n\
         Right: the convex hull C(G*) of the dual points (Algorithm 2, --method hull)."
    );

    let _ = writeln!(out, "\nCaps");
    for i in 0..n {
        let h = clip.plane(i);
        let radius = h[3].acos().to_degrees();
        let _ = writeln!(
            out,
            "  cap {i}: centre {}, radius {radius:.6} deg, P{i}* = {}",
            vector([h[0], h[1], h[2]]),
            vector(dual_point(h))
        );
    }

    // Vertices of I(G) <-> facets of C(G*).
    let hull_facets = hull.vertex_cells();
    let facet_of: HashMap<&[u32], usize> = hull_facets
        .iter()
        .enumerate()
        .map(|(f, caps)| (caps.as_slice(), f))
        .collect();
    let mut matched = vec![false; hull_facets.len()];
    let mut rows = Vec::new();
    for (v, caps) in clip.vertex_cells().iter().enumerate() {
        let u = clip.vertices()[v];
        let position = match polytope_vertex(clip, caps, u) {
            Some(x) => format!("x = {}", vector(x)),
            None => "at infinity: I(G) unbounded in this direction".to_string(),
        };
        let left = format!("v{v} on planes {}: {position}", list("", caps, ""));
        let right = match facet_of.get(caps.as_slice()) {
            Some(&f) => {
                matched[f] = true;
                format!(
                    "facet f{f} of {}, outward normal u = {}",
                    list("P", caps, "*"),
                    vector(hull.vertices()[f])
                )
            }
            None => "no facet with these dual points (the methods disagree)".to_string(),
        };
        rows.push((left, right));
    }
    for (f, caps) in hull_facets.iter().enumerate() {
        if !matched[f] {
            rows.push((
                "no vertex on these planes (the methods disagree)".to_string(),
                format!("facet f{f} of {}", list("P", caps, "*")),
            ));
        }
    }
    side_by_side(
        &mut out,
        "Vertices of I(G) <-> facets of C(G*)   (u = the Voronoi vertex, x = u / L(u))",
        &rows,
    );

    // Edges <-> edges.
    let hull_edges: HashMap<[u32; 2], usize> = hull
        .edges()
        .iter()
        .enumerate()
        .map(|(k, e)| (e.cells, k))
        .collect();
    let ends = |e: Option<[u32; 2]>, prefix: &str| match e {
        Some([a, b]) => format!("from {prefix}{a} to {prefix}{b}"),
        None => "with no ends (a whole great circle)".to_string(),
    };
    let rows: Vec<(String, String)> = clip
        .edges()
        .iter()
        .map(|e| {
            let [i, j] = e.cells;
            let left = format!("edge on planes {i} {j} {}", ends(e.vertices, "v"));
            let right = match hull_edges.get(&e.cells) {
                Some(&k) => format!(
                    "hull edge P{i}* P{j}* between facets {}",
                    ends(hull.edges()[k].vertices, "f")
                ),
                None => format!("no hull edge P{i}* P{j}* (the methods disagree)"),
            };
            (left, right)
        })
        .collect();
    side_by_side(
        &mut out,
        "Edges of I(G) <-> edges of C(G*)   (Voronoi edges between the two cells)",
        &rows,
    );

    // Faces <-> vertices, empty cells <-> interior dual points, duplicates.
    let mut faces = Vec::new();
    let mut empty = Vec::new();
    for i in 0..n {
        let owner = clip.planes().owner(i);
        let right_cell = hull.cell(i);
        match clip.cell(i) {
            Some(cell) => {
                let right = match right_cell {
                    Some(c) => {
                        format!("hull vertex P{i}*, on facets {}", list("f", c.vertices, ""))
                    }
                    None => format!("P{i}* is not a hull vertex (the methods disagree)"),
                };
                let left = format!(
                    "face of cap {i}, vertices {} (area of the cell {:.6} sr)",
                    list("v", cell.vertices, ""),
                    cell.area
                );
                faces.push((left, right));
            }
            None if owner != i => empty.push((
                format!("cap {i} has the same plane as cap {owner}"),
                format!("P{i}* = P{owner}* (a duplicate)"),
            )),
            None => empty.push((
                format!("plane of cap {i} cuts nothing from I(G): empty cell"),
                match right_cell {
                    None => format!("P{i}* lies inside or on C(G*), not a vertex"),
                    Some(_) => format!("P{i}* is a hull vertex (the methods disagree)"),
                },
            )),
        }
    }
    side_by_side(&mut out, "Faces of I(G) <-> vertices of C(G*)", &faces);
    side_by_side(
        &mut out,
        "Empty cells <-> dual points that are not hull vertices",
        &empty,
    );
    out
}
