//! Shared test helpers: seeded cap generators (random and degenerate families), the brute-force
//! ownership oracle, geometric point-in-cell lookup, and direction samplers near vertices and
//! edges. Each test file uses a different subset, hence the `dead_code` allowance.
#![allow(dead_code)]

use num_rational::BigRational;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spherical_laguerre::{Cap, Diagram, Method, RadiusUnit};
use std::cmp::Ordering;
use std::f64::consts::PI;

const RAD: RadiusUnit = RadiusUnit::Radians;

/// A cap from a centre vector (any length) and a radius in radians; panics only on a bad test.
pub fn cap(centre: [f64; 3], radius: f64) -> Cap {
    Cap::from_vector(centre, radius, RAD).expect("test cap is valid")
}

/// A cap from longitude, latitude (degrees) and a radius in radians.
pub fn cap_lon_lat(lon: f64, lat: f64, radius: f64) -> Cap {
    Cap::from_lon_lat(lon, lat, radius, RAD).expect("test cap is valid")
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A uniformly distributed unit vector.
pub fn random_direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
    let z: f64 = rng.gen_range(-1.0..=1.0);
    let phi: f64 = rng.gen_range(0.0..2.0 * PI);
    let s = (1.0 - z * z).max(0.0).sqrt();
    [s * phi.cos(), s * phi.sin(), z]
}

/// How radii are drawn by [`random_caps`].
#[derive(Clone, Copy, Debug)]
pub enum Radii {
    /// All zero: the ordinary spherical Voronoi diagram of the centres.
    Zero,
    /// Uniform in `[0, 0.01]` rad.
    Small,
    /// Half tiny (up to 0.01), half large (up to 1.0).
    Mixed,
    /// Uniform in `[0, 1.5]` rad: most cells empty.
    Large,
}

pub const ALL_RADII: [Radii; 4] = [Radii::Zero, Radii::Small, Radii::Mixed, Radii::Large];

/// `n` caps with uniform random centres and radii drawn as `radii` says.
pub fn random_caps(seed: u64, n: usize, radii: Radii) -> Vec<Cap> {
    let mut rng = rng(seed);
    (0..n)
        .map(|_| {
            let centre = random_direction(&mut rng);
            let radius = match radii {
                Radii::Zero => 0.0,
                Radii::Small => rng.gen_range(0.0..0.01),
                Radii::Mixed if rng.gen_bool(0.5) => rng.gen_range(0.0..0.01),
                Radii::Mixed => rng.gen_range(0.0..1.0),
                Radii::Large => rng.gen_range(0.0..1.5),
            };
            cap(centre, radius)
        })
        .collect()
}

/// The benchmark cases of `slvd gen` (see the README), re-drawn with the tests' generator (same
/// laws, not the same numbers).
#[derive(Clone, Copy, Debug)]
pub enum Peer {
    /// Radius 0.05: every cell non-empty.
    Equal,
    /// Radius uniform in `[0, mean spacing]`.
    Scaled,
    /// Radius uniform in `[0, 1.2]`: most cells empty.
    Big,
    /// Centres in a 30-degree cap around the north pole, radius uniform in `[0, 0.1]`.
    Clustered,
}

pub const ALL_PEERS: [Peer; 4] = [Peer::Equal, Peer::Scaled, Peer::Big, Peer::Clustered];

pub fn peer_caps(case: Peer, seed: u64, n: usize) -> Vec<Cap> {
    let mut rng = rng(seed);
    let spacing = (4.0 * PI / n as f64).sqrt();
    (0..n)
        .map(|_| {
            let centre = match case {
                Peer::Clustered => {
                    let z: f64 = rng.gen_range(30f64.to_radians().cos()..=1.0);
                    let phi: f64 = rng.gen_range(0.0..2.0 * PI);
                    let s = (1.0 - z * z).max(0.0).sqrt();
                    [s * phi.cos(), s * phi.sin(), z]
                }
                _ => random_direction(&mut rng),
            };
            let radius = match case {
                Peer::Equal => 0.05,
                Peer::Scaled => rng.gen_range(0.0..spacing.min(1.5)),
                Peer::Big => rng.gen_range(0.0..1.2),
                Peer::Clustered => rng.gen_range(0.0..0.1),
            };
            cap(centre, radius)
        })
        .collect()
}

/// Centres at the 8 corners of a cube, equal radii: 6 vertices of degree 4.
pub fn cube(radius: f64) -> Vec<Cap> {
    let mut caps = Vec::new();
    for x in [-1.0, 1.0] {
        for y in [-1.0, 1.0] {
            for z in [-1.0, 1.0] {
                caps.push(cap([x, y, z], radius));
            }
        }
    }
    caps
}

/// Centres at `+-e_k`, equal radii: 8 vertices of degree 3.
pub fn octahedron(radius: f64) -> Vec<Cap> {
    let mut caps = Vec::new();
    for k in 0..3 {
        for s in [-1.0, 1.0] {
            let mut c = [0.0; 3];
            c[k] = s;
            caps.push(cap(c, radius));
        }
    }
    caps
}

const GOLDEN: f64 = 1.618_033_988_749_895;

/// The cyclic permutations of `(0, +-a, +-b)`.
fn cyclic_zero_first(a: f64, b: f64) -> Vec<[f64; 3]> {
    let mut points = Vec::new();
    for sa in [-1.0, 1.0] {
        for sb in [-1.0, 1.0] {
            let p = [0.0, sa * a, sb * b];
            points.push(p);
            points.push([p[1], p[2], p[0]]);
            points.push([p[2], p[0], p[1]]);
        }
    }
    points
}

/// Centres at the 12 vertices of an icosahedron, equal radii: 20 vertices of degree 3.
pub fn icosahedron(radius: f64) -> Vec<Cap> {
    cyclic_zero_first(1.0, GOLDEN)
        .into_iter()
        .map(|c| cap(c, radius))
        .collect()
}

/// Centres at the 20 vertices of a dodecahedron, equal radii: 12 pentagon-centre vertices of
/// degree 5 if the rounded faces stay coplanar (see the test).
pub fn dodecahedron(radius: f64) -> Vec<Cap> {
    let mut centres = cyclic_zero_first(1.0 / GOLDEN, GOLDEN);
    for x in [-1.0, 1.0] {
        for y in [-1.0, 1.0] {
            for z in [-1.0, 1.0] {
                centres.push([x, y, z]);
            }
        }
    }
    centres.into_iter().map(|c| cap(c, radius)).collect()
}

/// A latitude-longitude grid whose rounded coordinates keep the grid's symmetry exactly:
/// longitudes 0, 90, 180, 270 on latitudes -30, 0, 30, equal radii. Between rings, four
/// centres are exactly coplanar in the dual (a degree-4 vertex at longitude 45 + 90 k); the
/// four centres of each outer ring give a degree-4 vertex at the pole.
pub fn symmetric_grid(radius: f64) -> Vec<Cap> {
    let mut caps = Vec::new();
    for lat in [-30.0, 0.0, 30.0] {
        for lon in [0.0, 90.0, 180.0, 270.0] {
            caps.push(cap_lon_lat(lon, lat, radius));
        }
    }
    caps
}

/// A general latitude-longitude grid (rounded, so near-degenerate rather than degenerate):
/// `columns` longitudes on latitudes every `step` degrees strictly between the poles, plus the
/// two poles.
pub fn grid(columns: usize, step: f64, radius: f64) -> Vec<Cap> {
    let mut caps = vec![
        cap_lon_lat(0.0, 90.0, radius),
        cap_lon_lat(0.0, -90.0, radius),
    ];
    let mut lat = -90.0 + step;
    while lat < 90.0 - 1e-9 {
        for k in 0..columns {
            caps.push(cap_lon_lat(k as f64 * 360.0 / columns as f64, lat, radius));
        }
        lat += step;
    }
    caps
}

/// `m` centres on the equator (exactly coplanar dual points for any radii): lunes.
pub fn great_circle(seed: u64, m: usize, equal: bool) -> Vec<Cap> {
    let mut rng = rng(seed);
    (0..m)
        .map(|k| {
            let lon = k as f64 * 360.0 / m as f64 + rng.gen_range(0.0..10.0);
            let radius = if equal { 0.1 } else { rng.gen_range(0.0..0.3) };
            cap_lon_lat(lon, 0.0, radius)
        })
        .collect()
}

/// Eight centres on one latitude with equal radii, placed as `(+-a, +-b, z)` and
/// `(+-b, +-a, z)` so that normalising keeps their heights exactly equal: a flat dual hull.
pub fn latitude_ring(radius: f64) -> Vec<Cap> {
    let (a, b, z) = (20f64.to_radians().cos(), 20f64.to_radians().sin(), 0.4);
    let mut caps = Vec::new();
    for (p, q) in [(a, b), (b, a)] {
        for sp in [-1.0, 1.0] {
            for sq in [-1.0, 1.0] {
                caps.push(cap([sp * p, sq * q, z], radius));
            }
        }
    }
    caps
}

/// `n` caps with centres within `size` rad of one point, radii up to `size`.
pub fn tiny_region(seed: u64, n: usize, size: f64) -> Vec<Cap> {
    let mut rng = rng(seed);
    let centre = normalise([0.3, -0.5, 0.8]).unwrap();
    // An orthonormal tangent frame at `centre`.
    let e1 = normalise(cross(centre, [0.0, 0.0, 1.0])).unwrap();
    let e2 = cross(centre, e1);
    (0..n)
        .map(|_| {
            let (x, y): (f64, f64) = (rng.gen_range(-size..size), rng.gen_range(-size..size));
            let c = [0, 1, 2].map(|k| centre[k] + x * e1[k] + y * e2[k]);
            cap(c, rng.gen_range(0.0..size))
        })
        .collect()
}

/// `pairs` antipodal pairs of centres with random radii.
pub fn antipodal_pairs(seed: u64, pairs: usize) -> Vec<Cap> {
    let mut rng = rng(seed);
    let mut caps = Vec::new();
    for _ in 0..pairs {
        let c = random_direction(&mut rng);
        caps.push(cap(c, rng.gen_range(0.0..0.5)));
        caps.push(cap(c.map(|x| -x), rng.gen_range(0.0..0.5)));
    }
    caps
}

/// `n` random caps, then every third one repeated (exactly) at the end.
pub fn with_duplicates(seed: u64, n: usize) -> Vec<Cap> {
    let mut caps = random_caps(seed, n, Radii::Mixed);
    let repeats: Vec<Cap> = caps.iter().step_by(3).copied().collect();
    caps.extend(repeats);
    caps
}

/// Concentric caps: one centre, radii `radii`.
pub fn concentric(centre: [f64; 3], radii: &[f64]) -> Vec<Cap> {
    radii.iter().map(|&r| cap(centre, r)).collect()
}

/// Every degenerate family with a name, for loops over all of them.
pub fn families() -> Vec<(&'static str, Vec<Cap>)> {
    vec![
        ("single", vec![cap([0.0, 0.0, 1.0], 0.2)]),
        (
            "two",
            vec![cap([0.0, 0.0, 1.0], 0.2), cap([1.0, 0.0, 0.0], 0.4)],
        ),
        (
            "three",
            vec![
                cap([0.0, 0.0, 1.0], 0.2),
                cap([1.0, 0.0, 0.0], 0.4),
                cap([0.0, 1.0, 0.3], 0.1),
            ],
        ),
        (
            "four",
            vec![
                cap([1.0, 1.0, 1.0], 0.1),
                cap([1.0, -1.0, -1.0], 0.2),
                cap([-1.0, 1.0, -1.0], 0.3),
                cap([-1.0, -1.0, 1.0], 0.4),
            ],
        ),
        ("duplicates", with_duplicates(11, 30)),
        ("concentric two", concentric([0.2, 0.3, 0.9], &[0.1, 0.7])),
        (
            "concentric four",
            concentric([0.2, 0.3, 0.9], &[0.1, 0.7, 0.3, 1.2]),
        ),
        ("great circle equal", great_circle(1, 12, true)),
        ("great circle varied", great_circle(2, 12, false)),
        ("latitude ring", latitude_ring(0.05)),
        ("cube", cube(0.1)),
        ("octahedron", octahedron(0.1)),
        ("icosahedron", icosahedron(0.1)),
        ("dodecahedron", dodecahedron(0.1)),
        ("symmetric grid", symmetric_grid(0.05)),
        ("grid 12 x 15 degrees", grid(12, 15.0, 0.02)),
        ("tiny region 1e-6", tiny_region(3, 50, 1e-6)),
        ("tiny region 1e-12", tiny_region(4, 50, 1e-12)),
        ("antipodal pairs", antipodal_pairs(5, 20)),
        ("antipodal single pair", antipodal_pairs(6, 1)),
        ("radius zero", random_caps(7, 200, Radii::Zero)),
        ("big caps", random_caps(8, 200, Radii::Large)),
    ]
}

/// Build, validate and certify; panics with the violations (naming the case) when validation
/// or the exact certificate fails.
pub fn build(name: &str, caps: &[Cap], method: Method) -> Diagram {
    let diagram = spherical_laguerre::diagram(caps, method).expect("non-empty input");
    if let Err(violations) = diagram.validate() {
        let lines: Vec<String> = violations.iter().map(|v| v.to_string()).collect();
        panic!(
            "{name} ({} caps, {}): invalid diagram:\n  {}",
            caps.len(),
            method.name(),
            lines.join("\n  ")
        );
    }
    let certificate = diagram.certify(caps);
    if !certificate.is_certified() {
        let lines: Vec<String> = certificate
            .violations()
            .iter()
            .map(|v| v.to_string())
            .collect();
        panic!(
            "{name} ({} caps, {}): not certified:\n  {}",
            caps.len(),
            method.name(),
            lines.join("\n  ")
        );
    }
    diagram
}

/// `v / |v|` in f64; `None` for the zero vector.
pub fn normalise(v: [f64; 3]) -> Option<[f64; 3]> {
    let norm = dot(v, v).sqrt();
    (norm > 0.0 && norm.is_finite()).then(|| v.map(|x| x / norm))
}

/// The planes `(c_i, cos r_i)` a diagram was built from, by row.
pub fn rows(diagram: &Diagram) -> Vec<[f64; 4]> {
    (0..diagram.len() as u32)
        .map(|i| diagram.cap_plane(i).expect("row in range"))
        .collect()
}

/// The order of the Laguerre proximities `L_a(u)` and `L_b(u)` (`Greater`: `u` is nearer to
/// `a`), exactly: the sign of `(u . c_a) t_b - (u . c_b) t_a`, in f64 when it is far from zero
/// (a bound a thousand times the rounding error), otherwise in rational arithmetic. Written
/// here independently of the library's predicates.
pub fn compare_proximity(u: &[f64; 3], a: &[f64; 4], b: &[f64; 4]) -> Ordering {
    let ua = u[0] * a[0] + u[1] * a[1] + u[2] * a[2];
    let ub = u[0] * b[0] + u[1] * b[1] + u[2] * b[2];
    let value = ua * b[3] - ub * a[3];
    let magnitude: f64 = (0..3)
        .map(|k| (u[k] * a[k] * b[3]).abs() + (u[k] * b[k] * a[3]).abs())
        .sum();
    if value.abs() > 1e-12 * magnitude + 1e-290 {
        return value.partial_cmp(&0.0).expect("finite");
    }
    let q = |x: f64| BigRational::from_float(x).expect("finite");
    let dot = |r: &[f64; 4]| (0..3).fold(q(0.0), |s, k| s + q(u[k]) * q(r[k]));
    (dot(a) * q(b[3])).cmp(&(dot(b) * q(a[3])))
}

/// The brute-force oracle: every generator maximising `u . P_i*` (exactly, ties kept).
pub fn maximisers(rows: &[[f64; 4]], u: [f64; 3]) -> Vec<u32> {
    let mut best = vec![0u32];
    for i in 1..rows.len() as u32 {
        match compare_proximity(&u, &rows[i as usize], &rows[best[0] as usize]) {
            Ordering::Greater => {
                best.clear();
                best.push(i);
            }
            Ordering::Equal => best.push(i),
            Ordering::Less => {}
        }
    }
    best
}

/// Directions closer than this (as a sine) to a cell's edge circle are not located.
pub const NEAR_EDGE: f64 = 1e-9;

/// Where a direction falls among the cells, computed geometrically in f64.
#[derive(Debug, PartialEq)]
pub enum Located {
    /// Strictly inside these cells (exactly one in a valid diagram).
    Inside(Vec<u32>),
    /// Within [`NEAR_EDGE`] of a boundary: not decided.
    NearBoundary,
}

/// The cells as intersections of open hemispheres: for every non-empty cell, the unit normals
/// of its edges' great circles pointing into it (none for a cell that is the whole sphere).
pub struct CellHemispheres {
    cells: Vec<(u32, Vec<[f64; 3]>)>,
}

impl CellHemispheres {
    pub fn new(diagram: &Diagram) -> CellHemispheres {
        let cells = (0..diagram.len() as u32)
            .filter(|&i| diagram.cell(i).is_some())
            .map(|i| {
                let normals = diagram
                    .neighbors(i)
                    .iter()
                    .map(|&j| inward_normal(diagram, i, j))
                    .collect();
                (i, normals)
            })
            .collect();
        CellHemispheres { cells }
    }

    /// Where `u` lies relative to cell `i` (which must be non-empty), in f64.
    pub fn side_of(&self, i: u32, u: [f64; 3]) -> Side {
        let position = self
            .cells
            .binary_search_by_key(&i, |c| c.0)
            .expect("cell is non-empty");
        side(&self.cells[position].1, u)
    }

    /// The cells containing `u` (a linear scan), unless `u` is near a boundary.
    pub fn locate(&self, u: [f64; 3]) -> Located {
        let mut inside = Vec::new();
        for (i, normals) in &self.cells {
            match side(normals, u) {
                Side::Inside => inside.push(*i),
                Side::Outside => {}
                Side::Near => return Located::NearBoundary,
            }
        }
        Located::Inside(inside)
    }
}

/// Where a direction lies relative to one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Strictly inside every hemisphere by more than [`NEAR_EDGE`].
    Inside,
    /// Outside some hemisphere by more than [`NEAR_EDGE`].
    Outside,
    /// Neither: too close to call in f64.
    Near,
}

fn side(normals: &[[f64; 3]], u: [f64; 3]) -> Side {
    let mut near = false;
    for n in normals {
        let s = dot(*n, u);
        if s < -NEAR_EDGE {
            return Side::Outside;
        }
        near |= s <= NEAR_EDGE;
    }
    if near {
        Side::Near
    } else {
        Side::Inside
    }
}

/// The unit normal of the bisector of cells `i` and `j` pointing into `i`.
pub fn inward_normal(diagram: &Diagram, i: u32, j: u32) -> [f64; 3] {
    diagram.bisector_normal(i, j).expect("cells in range")
}

/// Directions `offset` rad inside each cell around each vertex (every `stride`-th vertex):
/// `(direction, the cell it is in)`.
pub fn near_vertices(diagram: &Diagram, offset: f64, stride: usize) -> Vec<([f64; 3], u32)> {
    let mut out = Vec::new();
    let mut wanted = vec![false; diagram.vertices().len()];
    for v in (0..wanted.len()).step_by(stride.max(1)) {
        wanted[v] = true;
    }
    for i in 0..diagram.len() as u32 {
        let Some(cell) = diagram.cell(i) else {
            continue;
        };
        let m = cell.vertices.len();
        for k in 0..m {
            let v = cell.vertices[k];
            if !wanted[v as usize] {
                continue;
            }
            let p = diagram.vertices()[v as usize];
            // The edges before and after vertex k; their inward normals span the cell's corner.
            let before = inward_normal(diagram, i, cell.neighbors[(k + m - 1) % m]);
            let after = inward_normal(diagram, i, cell.neighbors[k]);
            let d = add(before, after);
            let tangent = normalise(sub(d, scale(p, dot(d, p))));
            if let Some(t) = tangent {
                out.push((normalise(add(p, scale(t, offset))).unwrap(), i));
            }
        }
    }
    out
}

/// For every `stride`-th edge, directions `offset` rad to each side of its midpoint:
/// `(direction, the cell it is in)`.
pub fn near_edges(diagram: &Diagram, offset: f64, stride: usize) -> Vec<([f64; 3], u32)> {
    let mut out = Vec::new();
    for edge in diagram.edges().iter().step_by(stride.max(1)) {
        let n = diagram.edge_normal(edge);
        let midpoint = match edge.vertices {
            // A full great circle: any point on it.
            None => normalise(cross(n, any_perpendicular(n))),
            Some([a, b]) => {
                let (pa, pb) = (
                    diagram.vertices()[a as usize],
                    diagram.vertices()[b as usize],
                );
                // Antipodal ends (a lune's side): the arc leaves `a` along `n x a`.
                normalise(add(pa, pb))
                    .filter(|m| dot(*m, *m) > 0.5 && dot(pa, pb) > -0.999)
                    .or_else(|| normalise(cross(n, pa)))
            }
        };
        let Some(m) = midpoint else { continue };
        for (side, cell) in [(1.0, edge.cells[0]), (-1.0, edge.cells[1])] {
            out.push((normalise(add(m, scale(n, side * offset))).unwrap(), cell));
        }
    }
    out
}

fn any_perpendicular(n: [f64; 3]) -> [f64; 3] {
    if n[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    }
}

/// Check brute force at `directions` random directions plus near-vertex and near-edge samples
/// (every `stride`-th vertex and edge). Returns the number of directions checked.
pub fn check_brute_force(
    name: &str,
    diagram: &Diagram,
    seed: u64,
    directions: usize,
    stride: usize,
) -> usize {
    let planes = &rows(diagram);
    let hemispheres = CellHemispheres::new(diagram);
    let mut rng = rng(seed);
    let mut checked = 0;
    for _ in 0..directions {
        let u = random_direction(&mut rng);
        let Located::Inside(cells) = hemispheres.locate(u) else {
            continue;
        };
        assert_eq!(
            cells.len(),
            1,
            "{name}: direction {u:?} is in cells {cells:?}"
        );
        let owners = maximisers(planes, u);
        assert!(
            owners.contains(&cells[0]),
            "{name}: direction {u:?} lies in cell {} but the maximisers are {owners:?}",
            cells[0]
        );
        checked += 1;
    }
    let samples = near_vertices(diagram, 1e-7, stride)
        .into_iter()
        .chain(near_edges(diagram, 1e-7, stride));
    for (u, cell) in samples {
        if hemispheres.side_of(cell, u) != Side::Inside {
            // The rounded geometry is too coarse here to place the sample.
            continue;
        }
        let owners = maximisers(planes, u);
        assert!(
            owners.contains(&cell),
            "{name}: direction {u:?} placed in cell {cell} but the maximisers are {owners:?}"
        );
        checked += 1;
    }
    checked
}

pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    a.map(|x| x * s)
}
