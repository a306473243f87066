//! SVG pictures of a diagram: the two hemispheres side by side (as in the paper's Figure 6),
//! a stereo pair, or a longitude/latitude map, with layers for the cells, the union, the cap
//! circles, the Voronoi edges and the Delaunay edges.
//!
//! Colours are the Okabe–Ito palette (M. Okabe and K. Ito, "Color Universal Design", 2002),
//! which stays distinguishable under the common colour-vision deficiencies. Cells get pale
//! tints of it, chosen so that neighbouring cells differ where seven colours allow.

use super::outline::{self, Region};
use super::planar::{Polygon, P2};
use super::project::{LonLat, Orthographic};
use crate::locate::Locator;
use crate::union::union_boundary;
use crate::Diagram;
use std::fmt::Write;

/// Okabe–Ito colours, without black.
pub(crate) const PALETTE: [&str; 7] = [
    "#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7",
];
const CIRCLE: &str = "#0072B2";
const DELAUNAY: &str = "#D55E00";
/// Largest turn between points of a circle in a picture (2 degrees: smooth at any size).
const CIRCLE_STEP: f64 = 2.0 * std::f64::consts::PI / 180.0;
pub(crate) const FONT: &str = "DejaVu Sans, Verdana, Arial, sans-serif";

/// Which picture to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The hemisphere facing the viewer beside the one behind it (orthographic).
    Hemispheres,
    /// The front hemisphere twice, from two eyes a few degrees apart (parallel viewing).
    Stereo,
    /// Longitude/latitude (plate carrée).
    Map,
}

/// What to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    /// The cells, filled.
    pub cells: bool,
    /// The union of the caps, shaded.
    pub union: bool,
    /// The circles bounding the caps.
    pub caps: bool,
    /// The Voronoi edges (cell boundaries).
    pub edges: bool,
    /// The Laguerre Delaunay edges, between cap centres.
    pub delaunay: bool,
}

impl Default for Layers {
    fn default() -> Layers {
        Layers {
            cells: true,
            union: true,
            caps: true,
            edges: true,
            delaunay: false,
        }
    }
}

/// A picture's settings.
#[derive(Clone, Debug)]
pub struct Picture {
    pub view: View,
    /// Width in pixels (the height follows from the view).
    pub width: u32,
    /// The direction at the centre of the front hemisphere (unit vector), or `None` for the
    /// mean direction of the cap centres.
    pub centre: Option<[f64; 3]>,
    pub layers: Layers,
    /// A title line; `None` writes a default one.
    pub title: Option<String>,
}

/// The opening of an SVG document of `width` by `height` pixels: the root element, the
/// sphere's shading and a white background. The caller closes it with `</svg>`.
pub(crate) fn svg_document(width: f64, height: f64) -> String {
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}">"#
    );
    let _ = writeln!(svg, "{SPHERE_SHADING}");
    let _ = writeln!(
        svg,
        r##"<rect width="{width:.0}" height="{height:.0}" fill="#ffffff"/>"##
    );
    svg
}

/// The radial gradient `url(#sphere)` that shades a sphere's disc.
const SPHERE_SHADING: &str = r##"<defs><radialGradient id="sphere" cx="0.4" cy="0.35" r="0.7"><stop offset="0" stop-color="#ffffff"/><stop offset="1" stop-color="#d9dee4"/></radialGradient></defs>"##;

/// Everything drawn, on the sphere, computed once for all views of a picture.
struct Scene<'a> {
    cells: Vec<(Region<'a>, &'static str)>,
    union: Option<Region<'a>>,
    circles: Vec<Vec<[f64; 3]>>,
    edges: Vec<Vec<[f64; 3]>>,
    delaunay: Vec<Vec<[f64; 3]>>,
    centres: Vec<[f64; 3]>,
}

/// A colour per cell: the first palette entry no already coloured neighbour has.
pub(crate) fn colours(diagram: &Diagram) -> Vec<usize> {
    let n = diagram.len();
    let mut colour = vec![usize::MAX; n];
    for i in 0..n as u32 {
        if diagram.cell(i).is_none() {
            continue;
        }
        let taken: Vec<usize> = diagram
            .neighbors(i)
            .iter()
            .map(|&j| colour[j as usize])
            .collect();
        colour[i as usize] = (0..PALETTE.len())
            .find(|c| !taken.contains(c))
            .unwrap_or(i as usize % PALETTE.len());
    }
    colour
}

fn centre_of(row: &[f64; 4]) -> [f64; 3] {
    crate::cap::normalise([row[0], row[1], row[2]]).unwrap_or([0.0, 0.0, 1.0])
}

impl<'a> Scene<'a> {
    fn new(diagram: &'a Diagram, layers: Layers, locator: &'a Locator) -> Scene<'a> {
        let n = diagram.len() as u32;
        let colour = colours(diagram);
        let cells = if layers.cells {
            (0..n)
                .filter(|&i| diagram.cell(i).is_some())
                .map(|i| {
                    (
                        outline::cell_region(diagram, i),
                        PALETTE[colour[i as usize]],
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        let union = layers.union.then(|| Region {
            rings: outline::union_rings(diagram, &union_boundary(diagram).loops, CIRCLE_STEP),
            contains: Box::new(move |u| locator.in_union(u)),
        });
        let circles = if layers.caps {
            let mut repeated = vec![false; n as usize];
            for [k, _] in diagram.duplicates() {
                repeated[k as usize] = true;
            }
            (0..n)
                .filter(|&i| !repeated[i as usize])
                .map(|i| outline::circle_path(diagram.plane(i), CIRCLE_STEP))
                .collect()
        } else {
            Vec::new()
        };
        let edges = if layers.edges {
            outline::edge_paths(diagram)
        } else {
            Vec::new()
        };
        let centres: Vec<[f64; 3]> = (0..n).map(|i| centre_of(diagram.plane(i))).collect();
        let delaunay = if layers.delaunay {
            diagram
                .delaunay()
                .map(|[i, j]| outline::geodesic_path(centres[i as usize], centres[j as usize]))
                .collect()
        } else {
            Vec::new()
        };
        Scene {
            cells,
            union,
            circles,
            edges,
            delaunay,
            centres,
        }
    }
}

/// Where map points go on the page.
trait Projection {
    fn polygons(&self, region: &Region) -> Vec<Polygon>;
    fn lines(&self, path: &[[f64; 3]]) -> Vec<Vec<P2>>;
    fn point(&self, u: [f64; 3]) -> Option<P2>;
    /// Page position of a map point.
    fn page(&self, p: P2) -> P2;
}

struct Disc {
    view: Orthographic,
    centre: P2,
    radius: f64,
}

impl Projection for Disc {
    fn polygons(&self, region: &Region) -> Vec<Polygon> {
        self.view.polygons(region)
    }
    fn lines(&self, path: &[[f64; 3]]) -> Vec<Vec<P2>> {
        self.view.lines(path)
    }
    fn point(&self, u: [f64; 3]) -> Option<P2> {
        let (p, visible) = self.view.project(u);
        visible.then_some(p)
    }
    fn page(&self, [x, y]: P2) -> P2 {
        [
            self.centre[0] + self.radius * x,
            self.centre[1] - self.radius * y,
        ]
    }
}

struct Plate {
    origin: P2,
    scale: f64,
}

impl Projection for Plate {
    fn polygons(&self, region: &Region) -> Vec<Polygon> {
        LonLat.polygons(region)
    }
    fn lines(&self, path: &[[f64; 3]]) -> Vec<Vec<P2>> {
        LonLat.lines(path)
    }
    fn point(&self, u: [f64; 3]) -> Option<P2> {
        LonLat.lines(&[u, u]).first().map(|l| l[0])
    }
    fn page(&self, [lon, lat]: P2) -> P2 {
        [
            self.origin[0] + self.scale * (lon + 180.0),
            self.origin[1] + self.scale * (90.0 - lat),
        ]
    }
}

fn path_data(out: &mut String, projection: &dyn Projection, ring: &[P2], close: bool) {
    for (k, &p) in ring.iter().enumerate() {
        let [x, y] = projection.page(p);
        let _ = write!(out, "{}{:.2} {:.2}", if k == 0 { "M" } else { "L" }, x, y);
    }
    if close {
        out.push('Z');
    }
}

fn polygons_path(projection: &dyn Projection, polygons: &[Polygon]) -> String {
    let mut d = String::new();
    for polygon in polygons {
        path_data(&mut d, projection, &polygon.exterior, true);
        for hole in &polygon.holes {
            path_data(&mut d, projection, hole, true);
        }
    }
    d
}

fn lines_path(projection: &dyn Projection, paths: &[Vec<[f64; 3]>]) -> String {
    let mut d = String::new();
    for path in paths {
        for line in projection.lines(path) {
            path_data(&mut d, projection, &line, false);
        }
    }
    d
}

/// Draw the scene's layers through `projection`.
fn draw(svg: &mut String, scene: &Scene, projection: &dyn Projection, stroke: f64) {
    for (region, colour) in &scene.cells {
        let d = polygons_path(projection, &projection.polygons(region));
        if !d.is_empty() {
            let _ = writeln!(
                svg,
                r#"<path d="{d}" fill="{colour}" fill-opacity="0.35" fill-rule="evenodd"/>"#
            );
        }
    }
    if let Some(union) = &scene.union {
        let d = polygons_path(projection, &projection.polygons(union));
        if !d.is_empty() {
            let _ = writeln!(
                svg,
                r##"<path d="{d}" fill="#000000" fill-opacity="0.22" fill-rule="evenodd"/>"##
            );
        }
    }
    let mut stroked = |paths: &[Vec<[f64; 3]>], style: String| {
        let d = lines_path(projection, paths);
        if !d.is_empty() {
            let _ = writeln!(
                svg,
                r#"<path d="{d}" fill="none" {style} stroke-linejoin="round"/>"#
            );
        }
    };
    stroked(
        &scene.edges,
        format!(r##"stroke="#222222" stroke-width="{:.2}""##, stroke),
    );
    stroked(
        &scene.circles,
        format!(r#"stroke="{CIRCLE}" stroke-width="{:.2}""#, stroke * 1.2),
    );
    stroked(
        &scene.delaunay,
        format!(
            r#"stroke="{DELAUNAY}" stroke-width="{:.2}" stroke-dasharray="{:.1} {:.1}""#,
            stroke * 1.2,
            stroke * 4.0,
            stroke * 2.0
        ),
    );
    let mut dots = String::new();
    for &c in &scene.centres {
        if let Some(p) = projection.point(c) {
            let [x, y] = projection.page(p);
            let _ = write!(dots, "M{:.2} {:.2}h0", x, y);
        }
    }
    if !dots.is_empty() {
        let _ = writeln!(
            svg,
            r##"<path d="{dots}" stroke="#000000" stroke-width="{:.2}" stroke-linecap="round"/>"##,
            stroke * 2.5
        );
    }
}

fn text(svg: &mut String, x: f64, y: f64, size: f64, anchor: &str, content: &str) {
    let escaped = content
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    let _ = writeln!(
        svg,
        r##"<text x="{x:.1}" y="{y:.1}" font-family="{FONT}" font-size="{size:.1}" text-anchor="{anchor}" fill="#111111">{escaped}</text>"##
    );
}

/// A disc with the sphere's shading and a rim.
fn sphere_disc(svg: &mut String, disc: &Disc) {
    let [cx, cy] = disc.centre;
    let r = disc.radius;
    let _ = writeln!(
        svg,
        r##"<circle cx="{cx:.2}" cy="{cy:.2}" r="{r:.2}" fill="url(#sphere)"/>"##
    );
}

fn rim(svg: &mut String, disc: &Disc) {
    let [cx, cy] = disc.centre;
    let _ = writeln!(
        svg,
        r##"<circle cx="{cx:.2}" cy="{cy:.2}" r="{:.2}" fill="none" stroke="#333333" stroke-width="1.2"/>"##,
        disc.radius
    );
}

pub(crate) fn lon_lat_of(u: [f64; 3]) -> (f64, f64) {
    (
        u[1].atan2(u[0]).to_degrees(),
        u[2].atan2(u[0].hypot(u[1])).to_degrees(),
    )
}

/// The legend: a swatch and a label per drawn layer, left to right from `(x, y)`.
fn legend(svg: &mut String, layers: Layers, x: f64, y: f64, s: f64) {
    let items = [
        (layers.cells, "cells (Laguerre Voronoi)"),
        (layers.union, "union of the caps"),
        (layers.caps, "cap circles"),
        (layers.edges, "Voronoi edges"),
        (layers.delaunay, "Delaunay edges"),
    ];
    let mut x = x;
    for (k, &(shown, label)) in items.iter().enumerate() {
        if !shown {
            continue;
        }
        let (top, w, h) = (y - 0.45 * s, 1.6 * s, 0.9 * s);
        let _ = match k {
            0 => writeln!(
                svg,
                r#"<rect x="{x:.1}" y="{top:.1}" width="{w:.1}" height="{h:.1}" fill="{}" fill-opacity="0.5"/>"#,
                PALETTE[1]
            ),
            1 => writeln!(
                svg,
                r##"<rect x="{x:.1}" y="{top:.1}" width="{w:.1}" height="{h:.1}" fill="#000000" fill-opacity="0.3"/>"##
            ),
            2 => writeln!(
                svg,
                r#"<circle cx="{:.1}" cy="{y:.1}" r="{:.1}" fill="none" stroke="{CIRCLE}" stroke-width="1.5"/>"#,
                x + 0.8 * s,
                0.45 * s
            ),
            3 => writeln!(
                svg,
                r##"<path d="M{x:.1} {y:.1}h{w:.1}" stroke="#222222" stroke-width="1.2"/>"##
            ),
            _ => writeln!(
                svg,
                r#"<path d="M{x:.1} {y:.1}h{w:.1}" stroke="{DELAUNAY}" stroke-width="1.5" stroke-dasharray="4 2"/>"#
            ),
        };
        text(svg, x + 2.2 * s, y + 0.35 * s, s, "start", label);
        x += 2.2 * s + 0.55 * s * label.len() as f64 + 1.2 * s;
    }
}

/// The mean direction of the cap centres, or a point on the equator if they cancel out.
fn mean_direction(diagram: &Diagram) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for i in 0..diagram.len() as u32 {
        let c = centre_of(diagram.plane(i));
        for k in 0..3 {
            sum[k] += c[k];
        }
    }
    crate::cap::normalise(sum).unwrap_or([1.0, 0.0, 0.0])
}

/// A view from `towards` with the north pole up (the x axis up when looking along the pole).
pub(crate) fn view_from(towards: [f64; 3]) -> Orthographic {
    let north = if towards[2].abs() > 0.999 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    Orthographic::new(towards, north)
}

/// `u` turned by `angle` radians about the z axis (or x axis for directions near a pole).
fn turned(u: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    if u[2].abs() > 0.999 {
        [u[0], c * u[1] - s * u[2], s * u[1] + c * u[2]]
    } else {
        [c * u[0] - s * u[1], s * u[0] + c * u[1], u[2]]
    }
}

/// Draw the hemisphere of `diagram` facing the viewer of `view` with `layers`, as a shaded
/// disc of `radius` at `centre` on the page (the document must hold [`SPHERE_SHADING`]).
pub(crate) fn sphere_view(
    svg: &mut String,
    diagram: &Diagram,
    layers: Layers,
    view: Orthographic,
    centre: P2,
    radius: f64,
    stroke: f64,
) {
    let locator = Locator::new(diagram);
    let scene = Scene::new(diagram, layers, &locator);
    let disc = Disc {
        view,
        centre,
        radius,
    };
    sphere_disc(svg, &disc);
    draw(svg, &scene, &disc, stroke);
    rim(svg, &disc);
}

/// The SVG document of `picture` for `diagram`.
pub fn svg(diagram: &Diagram, picture: &Picture) -> String {
    let locator = Locator::new(diagram);
    let scene = Scene::new(diagram, picture.layers, &locator);
    let width = picture.width.max(200) as f64;
    let font = (width / 60.0).clamp(11.0, 22.0);
    let header = 2.6 * font;
    let footer = 2.4 * font;
    let centre = picture.centre.unwrap_or_else(|| mean_direction(diagram));
    let (lon, lat) = lon_lat_of(centre);
    let (body, height) = match picture.view {
        View::Map => (width * 0.5, width * 0.5 + header + footer),
        View::Hemispheres | View::Stereo => (width * 0.5, width * 0.5 + header + footer),
    };
    let mut svg = svg_document(width, height);
    let title = picture.title.clone().unwrap_or_else(|| {
        format!(
            "Spherical Laguerre Voronoi diagram of {} caps ({} non-empty cells)",
            diagram.len(),
            diagram.nonempty_count()
        )
    });
    text(
        &mut svg,
        width / 2.0,
        1.5 * font,
        1.2 * font,
        "middle",
        &title,
    );
    let stroke = (width / 1400.0).clamp(0.5, 1.5);
    match picture.view {
        View::Hemispheres | View::Stereo => {
            let radius = 0.5 * body - 1.5 * font;
            let discs = if picture.view == View::Hemispheres {
                let back = centre.map(|x| -x);
                [
                    (
                        view_from(centre),
                        format!("front: centred at {lon:.1}°, {lat:.1}°"),
                    ),
                    (view_from(back), {
                        let (blon, blat) = lon_lat_of(back);
                        format!("back: centred at {blon:.1}°, {blat:.1}°")
                    }),
                ]
            } else {
                let eye = 2.5f64.to_radians();
                [
                    (view_from(turned(centre, -eye)), "left eye".to_string()),
                    (view_from(turned(centre, eye)), "right eye".to_string()),
                ]
            };
            for (k, (view, label)) in discs.into_iter().enumerate() {
                let disc = Disc {
                    view,
                    centre: [width * (0.25 + 0.5 * k as f64), header + 0.5 * body],
                    radius,
                };
                sphere_disc(&mut svg, &disc);
                draw(&mut svg, &scene, &disc, stroke);
                rim(&mut svg, &disc);
                text(
                    &mut svg,
                    disc.centre[0],
                    header + body + 0.2 * font,
                    font,
                    "middle",
                    &label,
                );
            }
        }
        View::Map => {
            let scale = (width - 2.0 * font) / 360.0;
            let plate = Plate {
                origin: [font, header],
                scale,
            };
            let _ = writeln!(
                svg,
                r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#eef1f4" stroke="#333333" stroke-width="1"/>"##,
                font,
                header,
                360.0 * scale,
                180.0 * scale
            );
            let mut grid = String::new();
            for k in -5..=5 {
                let [x, y0] = plate.page([30.0 * k as f64, 90.0]);
                let _ = write!(grid, "M{x:.1} {y0:.1}V{:.1}", header + 180.0 * scale);
            }
            for k in -2..=2 {
                let [x0, y] = plate.page([-180.0, 30.0 * k as f64]);
                let _ = write!(grid, "M{x0:.1} {y:.1}H{:.1}", font + 360.0 * scale);
            }
            let _ = writeln!(
                svg,
                r##"<path d="{grid}" stroke="#b8c0c8" stroke-width="0.6" fill="none"/>"##
            );
            draw(&mut svg, &scene, &plate, stroke);
        }
    }
    legend(&mut svg, picture.layers, font, height - 0.9 * font, font);
    svg.push_str("</svg>\n");
    svg
}

/// Rasterise an SVG document to PNG bytes (system fonts for the text).
pub fn png(svg: &str) -> Result<Vec<u8>, String> {
    let mut options = resvg::usvg::Options::default();
    options.fontdb_mut().load_system_fonts();
    let tree = resvg::usvg::Tree::from_str(svg, &options).map_err(|e| e.to_string())?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or("the picture has no pixels")?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| e.to_string())
}
