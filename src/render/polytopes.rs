//! The teaching picture of `slvd explain --picture`: the polytope `I(G)` (Algorithm 1), the
//! sphere with its diagram, and the hull `C(G*)` (Algorithm 2), side by side in one
//! orthographic view, with matching labels.
//!
//! `I(G) = {x : x . c_i <= cos r_i}` has a face per non-empty cell, a vertex per Voronoi
//! vertex `u` (at `u / L(u)`, on the planes of the cells around it) and an edge per Voronoi
//! edge; `C(G*)`, the hull of the dual points `P_i* = c_i / cos r_i`, has the dual vertex,
//! facet and edge for each. A face of `I(G)`, a cell and a hull vertex carry the cap's index
//! (`3`); a vertex of `I(G)`, a Voronoi vertex and a hull facet carry the clip diagram's vertex
//! label (`v0`); an edge of either polytope and a Voronoi edge carry the pair of caps they
//! separate (`3|5`). The hull's facets are matched to the clip diagram's vertices by their
//! sets of caps, as in the text of `slvd explain`.
//!
//! Both polytopes are convex and seen in parallel projection, so an edge is hidden exactly
//! when both faces beside it face away from the viewer (decided here on rounded normals: it
//! only chooses a line style). Hidden edges are dashed and hidden labels grey. Since every
//! cap lies in an open hemisphere, the origin is inside `I(G)`; `I(G)` is unbounded when the
//! caps' centres do not surround it, and its vertices far away or at infinity are drawn as
//! dotted rays.

use super::picture::svg_document;
use super::picture::{colours, lon_lat_of, sphere_view, view_from, Layers, FONT, PALETTE};
use super::planar::P2;
use super::project::Orthographic;
use crate::cap::normalise;
use crate::predicates::{orient3_minors_vanish, orient4, Row, Sign};
use crate::vector::{cross, dot, dual_point};
use crate::Diagram;
use std::collections::HashMap;
use std::fmt::Write;

/// Largest input drawn with labels: beyond it they would cover the picture.
const LABELLED_CAPS: usize = 30;

/// Vertices of `I(G)` farther than this from the origin (the sphere's radius is 1) are drawn
/// as rays, like those at infinity, so that the polytope keeps a readable size.
const FAR: f64 = 4.0;

const EDGE: &str = "#222222";
const HIDDEN: &str = "#8a8f96";
const VERTEX_LABEL: &str = "#0072B2";
const EDGE_LABEL: &str = "#6b4a00";
/// Dual points that are not hull vertices (empty cells).
const INTERIOR: &str = "#D55E00";

/// Where the vertex of I(G) on the planes `caps` (the cells around the Voronoi vertex `u`)
/// lies: `Some(x)` with `x = u / L(u)`, or `None` when I(G) is unbounded in direction `u`.
///
/// Exact: with three caps `a, b, c` of the vertex whose dual points are not collinear, the
/// vertex is finite iff the origin lies strictly on the inner side of the hull facet through
/// `P_a*, P_b*, P_c*`, that is iff `orient4(a, b, c, origin)` and `orient4(a, b, c, (u, 0))`
/// have opposite signs (the rounded normal `u` points outward, within a few ulps of the exact
/// one, so the second sign gives the orientation of the triple).
pub fn polytope_vertex(diagram: &Diagram, caps: &[u32], u: [f64; 3]) -> Option<[f64; 3]> {
    let h = |i: u32| *diagram.plane(i);
    let origin: Row = [0.0, 0.0, 0.0, 1.0];
    let outward: Row = [u[0], u[1], u[2], 0.0];
    for (k, &a) in caps.iter().enumerate() {
        for (l, &b) in caps.iter().enumerate().skip(k + 1) {
            for &c in &caps[l + 1..] {
                let (ha, hb, hc) = (h(a), h(b), h(c));
                if orient3_minors_vanish(&ha, &hb, &hc) {
                    continue;
                }
                let side = orient4(&ha, &hb, &hc, &origin);
                let orientation = orient4(&ha, &hb, &hc, &outward);
                if side.times(orientation) != Sign::Negative {
                    return None;
                }
                let proximity = dot(dual_point(&ha), u);
                return Some(u.map(|x| x / proximity));
            }
        }
    }
    None
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scaled(a: [f64; 3], s: f64) -> [f64; 3] {
    a.map(|x| x * s)
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn mean(points: &[[f64; 3]]) -> Option<[f64; 3]> {
    (!points.is_empty()).then(|| {
        let sum = points.iter().fold([0.0; 3], |s, &p| add(s, p));
        scaled(sum, 1.0 / points.len() as f64)
    })
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// How a label is written.
#[derive(Clone, Copy)]
enum Kind {
    /// A cap's index: a face, a cell, a hull vertex.
    Cap,
    /// A vertex label: a vertex of I(G), a Voronoi vertex, a hull facet.
    Vertex,
    /// A pair of caps: an edge.
    Edge,
}

/// One panel's drawing area and the orthographic view shared by the three panels.
struct Panel<'v> {
    view: &'v Orthographic,
    /// Page position of the origin.
    centre: P2,
    /// Pixels per unit.
    scale: f64,
    font: f64,
    /// Labels farther than this from `centre` on the page are left out (they would fall
    /// into the next panel).
    limit: f64,
}

impl Panel<'_> {
    fn page(&self, x: [f64; 3]) -> P2 {
        let ([a, b], _) = self.view.project(x);
        [
            self.centre[0] + self.scale * a,
            self.centre[1] - self.scale * b,
        ]
    }

    /// Whether a face with outward normal `n` faces the viewer.
    fn facing(&self, n: [f64; 3]) -> bool {
        self.view.project(n).1
    }

    /// A label at page point `at`, moved `push` pixels away from the panel's centre.
    fn label(&self, svg: &mut String, at: P2, push: f64, text: &str, kind: Kind, front: bool) {
        let (mut x, mut y) = (at[0], at[1]);
        let (dx, dy) = (x - self.centre[0], y - self.centre[1]);
        let r = dx.hypot(dy);
        if r > self.limit {
            return;
        }
        if push > 0.0 && r > 0.0 {
            x += push * dx / r;
            y += push * dy / r;
        }
        let (size, weight, colour) = match kind {
            Kind::Cap => (self.font * 1.05, "bold", "#111111"),
            Kind::Vertex => (self.font * 0.9, "normal", VERTEX_LABEL),
            Kind::Edge => (self.font * 0.72, "normal", EDGE_LABEL),
        };
        let colour = if front { colour } else { HIDDEN };
        let _ = writeln!(
            svg,
            r##"<text x="{x:.1}" y="{:.1}" font-family="{FONT}" font-size="{size:.1}" font-weight="{weight}" text-anchor="middle" fill="{colour}" stroke="#ffffff" stroke-width="{:.1}" stroke-opacity="0.85" paint-order="stroke">{}</text>"##,
            y + 0.35 * size,
            0.25 * size,
            escape(text)
        );
    }

    fn segment(&self, d: &mut String, a: [f64; 3], b: [f64; 3]) {
        let ([xa, ya], [xb, yb]) = (self.page(a), self.page(b));
        let _ = write!(d, "M{xa:.2} {ya:.2}L{xb:.2} {yb:.2}");
    }
}

/// Stroke a path: solid for the front, dashed and grey for the back, dotted for rays.
fn stroke(svg: &mut String, d: &str, style: Style, width: f64) {
    if d.is_empty() {
        return;
    }
    let (colour, extra, w) = match style {
        Style::Front => (EDGE, String::new(), width),
        Style::Back => (
            HIDDEN,
            format!(
                r#" stroke-dasharray="{:.1} {:.1}""#,
                4.0 * width,
                3.0 * width
            ),
            0.8 * width,
        ),
        Style::Ray => (
            EDGE,
            format!(r#" stroke-dasharray="{:.1} {:.1}""#, width, 2.5 * width),
            width,
        ),
    };
    let _ = writeln!(
        svg,
        r#"<path d="{d}" fill="none" stroke="{colour}" stroke-width="{w:.2}"{extra} stroke-linecap="round" stroke-linejoin="round"/>"#
    );
}

/// An edge of I(G) as drawn.
struct Drawn {
    ends: [[f64; 3]; 2],
    /// The two caps whose planes meet along it.
    cells: [u32; 2],
    /// Whether the second end is where a ray toward a far vertex is cut.
    ray: bool,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Style {
    Front,
    Back,
    Ray,
}

fn polygon_path(panel: &Panel, points: &[[f64; 3]]) -> String {
    let mut d = String::new();
    for (k, &p) in points.iter().enumerate() {
        let [x, y] = panel.page(p);
        let _ = write!(d, "{}{x:.2} {y:.2}", if k == 0 { "M" } else { "L" });
    }
    d.push('Z');
    d
}

/// What the three panels share: the diagrams, the labels and the view.
struct Teaching<'a> {
    clip: &'a Diagram,
    hull: &'a Diagram,
    view: Orthographic,
    labels: bool,
    /// Outward normals of the faces of I(G): the caps' centres.
    normals: Vec<[f64; 3]>,
    /// The cells around each vertex of the clip diagram.
    around: Vec<Vec<u32>>,
    /// The label of each hull facet: the clip vertex with the same caps, or `f<k>`.
    facet_labels: Vec<String>,
    colour: Vec<usize>,
}

impl<'a> Teaching<'a> {
    fn new(clip: &'a Diagram, hull: &'a Diagram, towards: [f64; 3]) -> Teaching<'a> {
        let n = clip.len() as u32;
        let normals = (0..n)
            .map(|i| {
                let h = clip.plane(i);
                normalise([h[0], h[1], h[2]]).unwrap_or([0.0, 0.0, 1.0])
            })
            .collect();
        let around = clip.vertex_cells();
        let vertex_of: HashMap<&[u32], usize> = around
            .iter()
            .enumerate()
            .map(|(v, caps)| (caps.as_slice(), v))
            .collect();
        let facet_labels = hull
            .vertex_cells()
            .iter()
            .enumerate()
            .map(|(f, caps)| match vertex_of.get(caps.as_slice()) {
                Some(v) => format!("v{v}"),
                None => format!("f{f}"),
            })
            .collect();
        Teaching {
            clip,
            hull,
            view: view_from(towards),
            labels: clip.len() <= LABELLED_CAPS,
            normals,
            around,
            facet_labels,
            colour: colours(clip),
        }
    }

    /// The vertices of I(G): `Some(x)` for those drawn as points, `None` for those far away or
    /// at infinity.
    fn polytope_vertices(&self) -> Vec<Option<[f64; 3]>> {
        self.clip
            .vertices()
            .iter()
            .zip(&self.around)
            .map(|(&u, caps)| polytope_vertex(self.clip, caps, u).filter(|&x| norm(x) <= FAR))
            .collect()
    }

    /// Where a ray of I(G) from its near vertex `x` toward the far vertex `far` (the Voronoi
    /// vertex direction `u`, on the planes of caps `i` and `j`) is cut: at distance `reach`
    /// from the origin, along the line of the two planes.
    fn ray_end(
        &self,
        x: [f64; 3],
        u: [f64; 3],
        far: Option<[f64; 3]>,
        [i, j]: [u32; 2],
        reach: f64,
    ) -> [f64; 3] {
        let direction = match far {
            Some(y) => add(y, scaled(x, -1.0)),
            None => {
                let d = cross(self.normals[i as usize], self.normals[j as usize]);
                if dot(d, u) < 0.0 {
                    scaled(d, -1.0)
                } else {
                    d
                }
            }
        };
        let Some(d) = normalise(direction) else {
            return x;
        };
        // |x + t d| = reach, t >= 0.
        let b = dot(x, d);
        let t = -b + (b * b - dot(x, x) + reach * reach).max(0.0).sqrt();
        add(x, scaled(d, t))
    }

    /// The drawn edges of I(G): segments between near vertices, and rays from a near vertex
    /// toward a far one cut at `reach` from the origin; with whether I(G) has parts not drawn
    /// (far vertices, or edges without ends).
    fn polytope_edges(&self, near: &[Option<[f64; 3]>], reach: f64) -> (Vec<Drawn>, bool) {
        let clip = self.clip;
        let mut unbounded = false;
        let mut drawn = Vec::new();
        for edge in clip.edges() {
            let Some([a, b]) = edge.vertices else {
                unbounded = true;
                continue;
            };
            let (a, b) = (a as usize, b as usize);
            match (near[a], near[b]) {
                (Some(x), Some(y)) => drawn.push(Drawn {
                    ends: [x, y],
                    cells: edge.cells,
                    ray: false,
                }),
                (Some(x), None) | (None, Some(x)) => {
                    unbounded = true;
                    let far = if near[a].is_some() { b } else { a };
                    let u = clip.vertices()[far];
                    let exact = polytope_vertex(clip, &self.around[far], u);
                    drawn.push(Drawn {
                        ends: [x, self.ray_end(x, u, exact, edge.cells, reach)],
                        cells: edge.cells,
                        ray: true,
                    });
                }
                (None, None) => unbounded = true,
            }
        }
        (drawn, unbounded)
    }

    /// The left panel: I(G), its near vertices and the edges [`Teaching::polytope_edges`] drew.
    fn polytope(
        &self,
        svg: &mut String,
        panel: &Panel,
        width: f64,
        near: &[Option<[f64; 3]>],
        edges: &[Drawn],
    ) {
        let clip = self.clip;
        let front_face = |i: u32| panel.facing(self.normals[i as usize]);
        // Front faces, filled with their cells' colours.
        for (i, cell) in clip.cells() {
            if !front_face(i) || cell.vertices.is_empty() {
                continue;
            }
            let points: Option<Vec<[f64; 3]>> =
                cell.vertices.iter().map(|&v| near[v as usize]).collect();
            if let Some(points) = points {
                let _ = writeln!(
                    svg,
                    r#"<path d="{}" fill="{}" fill-opacity="0.32" stroke="none"/>"#,
                    polygon_path(panel, &points),
                    PALETTE[self.colour[i as usize]]
                );
            }
        }
        let (mut front, mut back, mut rays) = (String::new(), String::new(), String::new());
        for edge in edges {
            let [i, j] = edge.cells;
            let visible = front_face(i) || front_face(j);
            let into = match (visible, edge.ray) {
                (false, _) => &mut back,
                (true, false) => &mut front,
                (true, true) => &mut rays,
            };
            panel.segment(into, edge.ends[0], edge.ends[1]);
        }
        stroke(svg, &back, Style::Back, width);
        stroke(svg, &rays, Style::Ray, width);
        stroke(svg, &front, Style::Front, width * 1.3);
        let mut dots = String::new();
        for x in near.iter().flatten() {
            let [px, py] = panel.page(*x);
            let _ = write!(dots, "M{px:.2} {py:.2}h0");
        }
        dot_path(svg, &dots, EDGE, 3.2 * width);
        if !self.labels {
            return;
        }
        for edge in edges {
            let [i, j] = edge.cells;
            let at = scaled(add(edge.ends[0], edge.ends[1]), 0.5);
            let visible = front_face(i) || front_face(j);
            panel.label(
                svg,
                panel.page(at),
                0.0,
                &format!("{i}|{j}"),
                Kind::Edge,
                visible,
            );
        }
        for (v, x) in near.iter().enumerate() {
            if let Some(x) = *x {
                let front = self.around[v].iter().any(|&i| front_face(i));
                let text = format!("v{v}");
                panel.label(
                    svg,
                    panel.page(x),
                    0.9 * panel.font,
                    &text,
                    Kind::Vertex,
                    front,
                );
            }
        }
        for (i, cell) in clip.cells() {
            if let Some(at) = self.face_point(i, cell.vertices, near) {
                let text = i.to_string();
                panel.label(svg, panel.page(at), 0.0, &text, Kind::Cap, front_face(i));
            }
        }
    }

    /// A point inside face `i` of I(G) for its label: where the ray through the cell's
    /// centroid meets the face, else the mean of its drawn vertices, else the foot of the
    /// perpendicular from the origin to the plane.
    fn face_point(&self, i: u32, vertices: &[u32], near: &[Option<[f64; 3]>]) -> Option<[f64; 3]> {
        let p = dual_point(self.clip.plane(i));
        if let Some(g) = self.clip.centroid(i) {
            let l = dot(g, p);
            if l > 0.0 && 1.0 / l <= FAR {
                return Some(scaled(g, 1.0 / l));
            }
        }
        let drawn: Vec<[f64; 3]> = vertices.iter().filter_map(|&v| near[v as usize]).collect();
        mean(&drawn).or_else(|| {
            let q = dot(p, p);
            (q > 0.0).then(|| scaled(p, 1.0 / q))
        })
    }

    /// The right panel: C(G*), and the dual points that are not hull vertices.
    fn hull(&self, svg: &mut String, panel: &Panel, width: f64) -> Vec<u32> {
        let hull = self.hull;
        let n = hull.len() as u32;
        let points: Vec<[f64; 3]> = (0..n).map(|i| dual_point(hull.plane(i))).collect();
        let facets = hull.vertex_cells();
        let normals = hull.vertices();
        let front_facet = |f: u32| panel.facing(normals[f as usize]);
        // Front facets, pale, with their dual points in turn about the normal.
        for (f, caps) in facets.iter().enumerate() {
            if !front_facet(f as u32) || caps.len() < 3 {
                continue;
            }
            let corners: Vec<[f64; 3]> = caps.iter().map(|&i| points[i as usize]).collect();
            let ordered = in_turn(&corners, normals[f]);
            let _ = writeln!(
                svg,
                r#"<path d="{}" fill="{}" fill-opacity="0.16" stroke="none"/>"#,
                polygon_path(panel, &ordered),
                PALETTE[1]
            );
        }
        let (mut front, mut back) = (String::new(), String::new());
        let mut edge_labels = Vec::new();
        for edge in hull.edges() {
            let [i, j] = edge.cells;
            let visible = match edge.vertices {
                Some([a, b]) => front_facet(a) || front_facet(b),
                None => true,
            };
            let (x, y) = (points[i as usize], points[j as usize]);
            panel.segment(if visible { &mut front } else { &mut back }, x, y);
            edge_labels.push((scaled(add(x, y), 0.5), format!("{i}|{j}"), visible));
        }
        stroke(svg, &back, Style::Back, width);
        stroke(svg, &front, Style::Front, width * 1.3);
        let mut interior = Vec::new();
        let mut owners: HashMap<u32, Vec<u32>> = HashMap::new();
        for i in 0..n {
            let owner = hull.planes().owner(i);
            owners.entry(owner).or_default().push(i);
            let at = panel.page(points[i as usize]);
            match hull.cell(i) {
                Some(_) => {
                    let _ = writeln!(
                        svg,
                        r##"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="{}" stroke="#222222" stroke-width="{:.2}"/>"##,
                        at[0],
                        at[1],
                        2.6 * width,
                        PALETTE[self.colour[i as usize]],
                        0.6 * width
                    );
                }
                None if owner == i => {
                    interior.push(i);
                    let _ = writeln!(
                        svg,
                        r##"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="#ffffff" stroke="{INTERIOR}" stroke-width="{:.2}"/>"##,
                        at[0],
                        at[1],
                        3.0 * width,
                        1.4 * width
                    );
                }
                None => {}
            }
        }
        if self.labels {
            for (at, text, front) in edge_labels {
                panel.label(svg, panel.page(at), 0.0, &text, Kind::Edge, front);
            }
            for (f, caps) in facets.iter().enumerate() {
                if let Some(at) =
                    mean(&caps.iter().map(|&i| points[i as usize]).collect::<Vec<_>>())
                {
                    let text = &self.facet_labels[f];
                    panel.label(
                        svg,
                        panel.page(at),
                        0.0,
                        text,
                        Kind::Vertex,
                        front_facet(f as u32),
                    );
                }
            }
            for i in 0..n {
                let Some(same) = owners.get(&i) else {
                    continue;
                };
                let text = same
                    .iter()
                    .map(u32::to_string)
                    .collect::<Vec<_>>()
                    .join("=");
                let (front, colour_interior) = match hull.cell(i) {
                    Some(cell) => (
                        cell.vertices.is_empty() || cell.vertices.iter().any(|&f| front_facet(f)),
                        false,
                    ),
                    None => (true, true),
                };
                let at = panel.page(points[i as usize]);
                if colour_interior {
                    interior_label(svg, panel, at, &text);
                } else {
                    panel.label(svg, at, 1.0 * panel.font, &text, Kind::Cap, front);
                }
            }
        }
        interior
    }

    /// The middle panel: the front hemisphere with the diagram, labelled where visible.
    fn sphere(&self, svg: &mut String, centre: P2, radius: f64, font: f64, width: f64) {
        let clip = self.clip;
        let layers = Layers {
            cells: true,
            union: false,
            caps: true,
            edges: true,
            delaunay: false,
        };
        sphere_view(svg, clip, layers, self.view, centre, radius, width);
        let panel = Panel {
            view: &self.view,
            centre,
            scale: radius,
            font,
            limit: radius + 1.5 * font,
        };
        let mut dots = String::new();
        for &u in clip.vertices() {
            if panel.facing(u) {
                let [x, y] = panel.page(u);
                let _ = write!(dots, "M{x:.2} {y:.2}h0");
            }
        }
        dot_path(svg, &dots, EDGE, 3.2 * width);
        if !self.labels {
            return;
        }
        for (path, edge) in super::outline::edge_paths(clip).iter().zip(clip.edges()) {
            let middle = path[path.len() / 2];
            if panel.facing(middle) {
                let [i, j] = edge.cells;
                panel.label(
                    svg,
                    panel.page(middle),
                    0.0,
                    &format!("{i}|{j}"),
                    Kind::Edge,
                    true,
                );
            }
        }
        for (v, &u) in clip.vertices().iter().enumerate() {
            if panel.facing(u) {
                panel.label(
                    svg,
                    panel.page(u),
                    0.9 * font,
                    &format!("v{v}"),
                    Kind::Vertex,
                    true,
                );
            }
        }
        for (i, _) in clip.cells() {
            let g = clip.centroid(i).unwrap_or(self.normals[i as usize]);
            if panel.facing(g) {
                panel.label(svg, panel.page(g), 0.0, &i.to_string(), Kind::Cap, true);
            }
        }
    }
}

fn dot_path(svg: &mut String, dots: &str, colour: &str, width: f64) {
    if !dots.is_empty() {
        let _ = writeln!(
            svg,
            r#"<path d="{dots}" stroke="{colour}" stroke-width="{width:.2}" stroke-linecap="round"/>"#
        );
    }
}

fn interior_label(svg: &mut String, panel: &Panel, at: P2, text: &str) {
    let size = panel.font * 1.05;
    let _ = writeln!(
        svg,
        r##"<text x="{:.1}" y="{:.1}" font-family="{FONT}" font-size="{size:.1}" font-weight="bold" text-anchor="start" fill="{INTERIOR}" stroke="#ffffff" stroke-width="{:.1}" stroke-opacity="0.85" paint-order="stroke">{}</text>"##,
        at[0] + 0.55 * size,
        at[1] - 0.3 * size,
        0.25 * size,
        escape(text)
    );
}

/// `points` (on a plane with normal `n`) in turn about their mean, counter-clockwise seen
/// from the side `n` points to.
fn in_turn(points: &[[f64; 3]], n: [f64; 3]) -> Vec<[f64; 3]> {
    let Some(m) = mean(points) else {
        return Vec::new();
    };
    let e1 = super::outline::perpendicular(normalise(n).unwrap_or([0.0, 0.0, 1.0]));
    let e2 = cross(n, e1);
    let mut keyed: Vec<(f64, [f64; 3])> = points
        .iter()
        .map(|&p| {
            let d = add(p, scaled(m, -1.0));
            (dot(d, e2).atan2(dot(d, e1)), p)
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    keyed.into_iter().map(|(_, p)| p).collect()
}

/// The direction the picture is seen from: the longitude of the mean direction of the caps'
/// centres, at its latitude clamped to [-30, 30] degrees and raised by 20 (so that the
/// polytopes are seen obliquely, from above), or longitude 30, latitude 25 degrees when the
/// centres nearly cancel out.
fn viewing_direction(diagram: &Diagram) -> [f64; 3] {
    let n = diagram.len();
    let mut sum = [0.0; 3];
    for i in 0..n as u32 {
        let h = diagram.plane(i);
        sum = add(sum, normalise([h[0], h[1], h[2]]).unwrap_or([0.0; 3]));
    }
    let (lon, lat) = if norm(sum) < 0.1 * n as f64 {
        (30.0, 25.0)
    } else {
        let (lon, lat) = lon_lat_of(sum);
        (lon, lat.clamp(-30.0, 30.0) + 20.0)
    };
    let (lon, lat): (f64, f64) = (lon.to_radians(), lat.to_radians());
    [lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()]
}

/// The largest page radius, in units, of `points` seen in `view` (at least `floor`).
fn extent(view: &Orthographic, points: impl Iterator<Item = [f64; 3]>, floor: f64) -> f64 {
    points
        .map(|p| {
            let ([x, y], _) = view.project(p);
            x.hypot(y)
        })
        .fold(floor, f64::max)
}

fn text(svg: &mut String, x: f64, y: f64, size: f64, anchor: &str, weight: &str, content: &str) {
    let _ = writeln!(
        svg,
        r##"<text x="{x:.1}" y="{y:.1}" font-family="{FONT}" font-size="{size:.1}" font-weight="{weight}" text-anchor="{anchor}" fill="#111111">{}</text>"##,
        escape(content)
    );
}

/// The SVG document of the teaching picture for the clip diagram `clip` (Algorithm 1) and the
/// hull diagram `hull` (Algorithm 2) of the same caps, `width` pixels wide (at least 600),
/// seen from the unit direction `towards` (`None`: obliquely from above the mean direction
/// of the caps' centres).
pub fn polytopes_svg(
    clip: &Diagram,
    hull: &Diagram,
    width: u32,
    towards: Option<[f64; 3]>,
) -> String {
    let width = f64::from(width.max(600));
    let towards = towards.unwrap_or_else(|| viewing_direction(clip));
    let teaching = Teaching::new(clip, hull, towards);
    let font = (width / 110.0).clamp(10.0, 20.0);
    let header = 4.2 * font;
    let side = width / 3.0;
    let footer = 5.6 * font;
    let height = header + side + footer;
    let stroke_width = (width / 1500.0).clamp(0.6, 1.6);
    let mut svg = svg_document(width, height);
    let n = clip.len();
    text(
        &mut svg,
        width / 2.0,
        1.6 * font,
        1.3 * font,
        "middle",
        "bold",
        &format!("{n} caps: the polytope I(G), the sphere with the diagram, and the hull C(G*)"),
    );
    let titles = [
        "I(G) = {x : x . c_i <= cos r_i}  (Algorithm 1, clip)",
        "the Laguerre Voronoi diagram (front hemisphere)",
        "C(G*) = hull of P_i* = c_i / cos r_i  (Algorithm 2, hull)",
    ];
    for (k, title) in titles.iter().enumerate() {
        text(
            &mut svg,
            side * (k as f64 + 0.5),
            3.3 * font,
            font,
            "middle",
            "normal",
            title,
        );
    }
    let radius = 0.5 * side - 2.2 * font;
    let middle = |k: usize| [side * (k as f64 + 0.5), header + 0.5 * side];

    // Left: I(G), fitted to its drawn vertices and ray ends; rays are cut a little beyond
    // the farthest drawn vertex.
    let near = teaching.polytope_vertices();
    let farthest = near.iter().flatten().map(|&x| norm(x)).fold(0.0, f64::max);
    let (edges, unbounded) = teaching.polytope_edges(&near, (1.6 * farthest).clamp(1.5, FAR));
    let mut reach = extent(
        &teaching.view,
        near.iter()
            .flatten()
            .copied()
            .chain(edges.iter().flat_map(|e| e.ends)),
        0.0,
    );
    if reach == 0.0 {
        // No edge is drawn (one or two cells): fit the faces' labels instead.
        let faces = clip
            .cells()
            .filter_map(|(i, cell)| teaching.face_point(i, cell.vertices, &near));
        reach = extent(&teaching.view, faces, 0.5);
    }
    let limit = radius + 1.5 * font;
    let left = Panel {
        view: &teaching.view,
        centre: middle(0),
        scale: radius / reach,
        font,
        limit,
    };
    teaching.polytope(&mut svg, &left, stroke_width, &near, &edges);

    teaching.sphere(&mut svg, middle(1), radius, font, stroke_width);

    // Right: C(G*), fitted to the dual points.
    let reach = extent(
        &teaching.view,
        (0..hull.len() as u32).map(|i| dual_point(hull.plane(i))),
        0.5,
    );
    let right = Panel {
        view: &teaching.view,
        centre: middle(2),
        scale: radius / reach,
        font,
        limit,
    };
    let interior = teaching.hull(&mut svg, &right, stroke_width);

    // Caption.
    let (lon, lat) = lon_lat_of(teaching.view.towards());
    let mut lines = vec![format!(
        "Seen from longitude {lon:.0}°, latitude {lat:.0}° (orthographic). Face of I(G), cell and vertex of C(G*): \
         the cap's index (bold); vertex of I(G), Voronoi vertex and facet of C(G*): v#; edges: the two caps."
    )];
    let mut second = String::from("Dashed and grey: hidden behind the polytope.");
    if unbounded {
        second.push_str(&format!(
            " I(G) is unbounded (or reaches past {FAR} sphere radii): dotted rays lead to those vertices."
        ));
    }
    if !interior.is_empty() {
        let list: Vec<String> = interior.iter().map(u32::to_string).collect();
        second.push_str(&format!(
            " Hollow rings: dual points inside C(G*), caps with empty cells ({}).",
            list.join(", ")
        ));
    }
    lines.push(second);
    if !teaching.labels {
        lines.push(format!(
            "No labels: {n} caps are more than the {LABELLED_CAPS} that stay legible."
        ));
    }
    for (k, line) in lines.iter().enumerate() {
        text(
            &mut svg,
            font,
            header + side + (1.2 + 1.45 * k as f64) * font,
            0.9 * font,
            "start",
            "normal",
            line,
        );
    }
    svg.push_str("</svg>\n");
    svg
}
