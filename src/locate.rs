//! Point location in a diagram, and membership in the union of the caps (Problem 1).
//!
//! A [`Locator`] answers "which generator owns direction `u`" exactly. It starts from the
//! owner of the centre of a bucket of a cube-map grid over the sphere (one to two buckets per
//! non-empty cell, each owner found during preprocessing by a walk from the previous bucket's owner), then
//! walks greedily on the Laguerre Delaunay graph: from cell `i` it moves to the first
//! neighbour `j` with `L_j(u) > L_i(u)` (exact, [`compare_proximity`]). The proximity
//! `L_i(u) = u . P_i*` is a linear function of the dual point and the Delaunay graph is the
//! edge graph of conv(G*), so a cell no neighbour beats is a global maximum (MATH.md
//! section 6).
//!
//! Tie rule: when several non-empty cells attain the maximal proximity (`u` on an edge or at a
//! vertex), the answer is the smallest generator index among them. The tied cells are the
//! vertices of the face of conv(G*) extreme in direction `u`, which is connected through hull
//! edges, so a search over tied neighbours finds them all. Duplicates never own a cell and are
//! never returned.
//!
//! Queries are normalised in f64 first; the normalised f64 vector is the query point (its
//! exact direction). A zero or non-finite query has no direction: `locate` then returns the
//! first non-empty cell and `in_union` returns `false`.

use crate::cap::normalise;
use crate::diagram::Diagram;
use crate::predicates::{compare_proximity, direction_in_cap, Row, Sign};

/// A point-location index over one diagram (it copies what it needs; the diagram may be
/// dropped afterwards).
///
/// Internally the non-empty cells are renumbered along a Hilbert curve over the cube map of
/// their centres, so that cells near on the sphere are near in memory: a walk then touches
/// few cache lines. The bucket grid uses the same curve.
#[derive(Clone, Debug)]
pub struct Locator {
    /// Planes of the non-empty cells, by internal number (for the exact stage).
    rows: Vec<Row>,
    /// Rounded dual points `P* = c / t` and an upper bound on `|P*|`, by internal number (for
    /// the filter, see [`Locator::compare`]).
    points: Vec<[f64; 4]>,
    /// The generator of each internal number.
    generator: Vec<u32>,
    /// Delaunay neighbours (internal numbers) of cell `k`: `neighbors[offsets[k]..offsets[k + 1]]`.
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    /// Buckets per cube face side (a power of two).
    side: u32,
    /// Internal number of the owner of each bucket centre (`face * side^2 + row * side + column`).
    bucket_owner: Vec<u32>,
    /// The first non-empty cell (the answer for a query without a direction).
    first_cell: u32,
}

/// Position of grid cell `(x, y)` along a Hilbert curve over a `side x side` grid (`side` a
/// power of two).
fn hilbert_key(side: u32, mut x: u32, mut y: u32) -> u64 {
    let mut key = 0u64;
    let mut s = side / 2;
    while s > 0 {
        let rx = u32::from(x & s != 0);
        let ry = u32::from(y & s != 0);
        key += u64::from(s) * u64::from(s) * u64::from((3 * rx) ^ ry);
        if ry == 0 {
            if rx == 1 {
                x = side - 1 - x;
                y = side - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s /= 2;
    }
    key
}

/// The grid cell at position `key` along the curve of [`hilbert_key`].
fn hilbert_cell(side: u32, key: u64) -> (u32, u32) {
    let (mut x, mut y) = (0u32, 0u32);
    let mut t = key;
    let mut s = 1u32;
    while s < side {
        let rx = (1 & (t / 2)) as u32;
        let ry = (1 & (t ^ u64::from(rx))) as u32;
        if ry == 0 {
            if rx == 1 {
                x = s - 1 - x;
                y = s - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        x += s * rx;
        y += s * ry;
        t /= 4;
        s *= 2;
    }
    (x, y)
}

/// The cube face, and coordinates in `[-1, 1]^2` on it, of a non-zero direction.
#[inline]
fn cube_coordinates(v: &[f64; 3]) -> (usize, f64, f64) {
    let a = [v[0].abs(), v[1].abs(), v[2].abs()];
    let (axis, x, y, m) = if a[0] >= a[1] && a[0] >= a[2] {
        (0, v[1], v[2], a[0])
    } else if a[1] >= a[2] {
        (1, v[2], v[0], a[1])
    } else {
        (2, v[0], v[1], a[2])
    };
    let face = axis * 2 + usize::from(v[axis] < 0.0);
    (face, x / m, y / m)
}

/// The grid cell `(face, column, row)` of a non-zero direction.
#[inline]
fn grid_cell(v: &[f64; 3], side: u32) -> (usize, u32, u32) {
    let (face, x, y) = cube_coordinates(v);
    let s = side as f64;
    let index = |c: f64| ((c + 1.0) * 0.5 * s).clamp(0.0, s - 1.0) as u32;
    (face, index(x), index(y))
}

/// The centre of bucket `(face, column, row)` on a grid of `side` buckets per face side.
fn bucket_centre(face: usize, column: u32, row: u32, side: u32) -> [f64; 3] {
    let coordinate = |k: u32| (k as f64 + 0.5) / side as f64 * 2.0 - 1.0;
    let (x, y) = (coordinate(column), coordinate(row));
    let sign = if face % 2 == 0 { 1.0 } else { -1.0 };
    let v = match face / 2 {
        0 => [sign, x, y],
        1 => [y, sign, x],
        _ => [x, y, sign],
    };
    normalise(v).expect("bug: bucket centre is zero")
}

impl Locator {
    /// Index `diagram` for point location: O(n log n) for the renumbering sort, then about
    /// one bucket per cell, each owner found by a short walk from the previous bucket's.
    pub fn new(diagram: &Diagram) -> Locator {
        let n = diagram.len();
        let cells = diagram.nonempty_count().max(1);
        let side = ((cells as f64 / 6.0).sqrt().max(1.0) as u32)
            .next_power_of_two()
            .min(1024);
        // Renumber the non-empty cells along the curve.
        let mut keyed: Vec<(u64, u32)> = (0..n as u32)
            .filter(|&i| diagram.cell(i).is_some())
            .map(|i| {
                let r = diagram.plane(i);
                let (face, x, y) = grid_cell(&[r[0], r[1], r[2]], side);
                ((face as u64) << 40 | hilbert_key(side, x, y), i)
            })
            .collect();
        keyed.sort_unstable();
        let generator: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();
        assert!(
            !generator.is_empty(),
            "bug: a diagram without a non-empty cell"
        );
        let mut internal = vec![u32::MAX; n];
        for (k, &i) in generator.iter().enumerate() {
            internal[i as usize] = k as u32;
        }
        let rows: Vec<Row> = generator.iter().map(|&i| *diagram.plane(i)).collect();
        let points = rows
            .iter()
            .map(|r| {
                let p = [r[0] / r[3], r[1] / r[3], r[2] / r[3]];
                let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                [p[0], p[1], p[2], norm * (1.0 + 8.0 * f64::EPSILON)]
            })
            .collect();
        let mut offsets = Vec::with_capacity(generator.len() + 1);
        let mut neighbors = Vec::new();
        offsets.push(0u32);
        for &i in &generator {
            neighbors.extend(
                cell_neighbors(diagram, i)
                    .into_iter()
                    .map(|j| internal[j as usize]),
            );
            offsets.push(neighbors.len() as u32);
        }
        let mut locator = Locator {
            rows,
            points,
            generator,
            offsets,
            neighbors,
            side,
            bucket_owner: Vec::new(),
            first_cell: (0..n as u32)
                .find(|&i| diagram.cell(i).is_some())
                .expect("bug: a diagram without a non-empty cell"),
        };
        let per_face = (side * side) as usize;
        let mut owners = vec![0u32; 6 * per_face];
        let mut start = 0;
        for face in 0..6 {
            for key in 0..per_face as u64 {
                let (x, y) = hilbert_cell(side, key);
                start = locator.walk(&bucket_centre(face, x, y, side), start);
                owners[face * per_face + (y * side + x) as usize] = start;
            }
        }
        locator.bucket_owner = owners;
        locator
    }

    #[inline]
    fn neighbors_of(&self, i: u32) -> &[u32] {
        &self.neighbors[self.offsets[i as usize] as usize..self.offsets[i as usize + 1] as usize]
    }

    /// `sign(L_j(u) - L_i(u))` for internal cells `j, i` and a unit query `u`, exactly.
    ///
    /// Filter: with rounded dual points `P~ = fl(c / t)` (relative error `U` per coordinate)
    /// and a three-term dot product (`gamma(3)`), the computed `u . P~` is within
    /// `gamma(4) |u| |P|` of the exact `u . P`, so the computed difference `d` of the two is
    /// within `gamma(4) |u| (|P_j| + |P_i|) + U |d|` of the exact difference. `FILTER` covers
    /// `gamma(4)` with `|u| <= 1 + 2 U` generously; the stored norms are rounded up; the
    /// absolute `UNDERFLOW` term covers products with subnormal coordinates of `u`. The exact
    /// stage is [`compare_proximity`] on the planes (it has the same sign, `t > 0`).
    #[inline]
    fn compare(&self, u: &[f64; 3], value_i: f64, i: u32, j: u32) -> Sign {
        const FILTER: f64 = 5.0 * f64::EPSILON;
        const UNDERFLOW: f64 = 1e-290;
        let p = &self.points[j as usize];
        let d = u[0] * p[0] + u[1] * p[1] + u[2] * p[2] - value_i;
        let bound = FILTER * (p[3] + self.points[i as usize][3]) + UNDERFLOW;
        if d > bound {
            Sign::Positive
        } else if d < -bound {
            Sign::Negative
        } else {
            compare_proximity(u, &self.rows[j as usize], &self.rows[i as usize])
        }
    }

    /// The computed `u . P~_i` of [`Locator::compare`].
    #[inline]
    fn value(&self, u: &[f64; 3], i: u32) -> f64 {
        let p = &self.points[i as usize];
        u[0] * p[0] + u[1] * p[1] + u[2] * p[2]
    }

    /// Greedy walk from `start` to a cell with maximal proximity at unit direction `u`;
    /// also reports whether a neighbour of that cell ties with it.
    #[inline]
    fn walk_to_maximum(&self, u: &[f64; 3], start: u32) -> (u32, bool) {
        let mut current = start;
        'climb: loop {
            let value = self.value(u, current);
            let mut tie = false;
            for &j in self.neighbors_of(current) {
                match self.compare(u, value, current, j) {
                    Sign::Positive => {
                        current = j;
                        continue 'climb;
                    }
                    Sign::Zero => tie = true,
                    Sign::Negative => {}
                }
            }
            return (current, tie);
        }
    }

    #[inline]
    fn walk(&self, u: &[f64; 3], start: u32) -> u32 {
        self.walk_to_maximum(u, start).0
    }

    /// Apply the tie rule at a cell `best` with maximal proximity at `u` and a tied
    /// neighbour: the smallest generator among the cells tied with it (found by a search
    /// over tied neighbours).
    fn smallest_tied(&self, u: &[f64; 3], best: u32) -> u32 {
        let value = self.value(u, best);
        let mut seen = vec![best];
        let mut next = 0;
        while next < seen.len() {
            let i = seen[next];
            next += 1;
            for &j in self.neighbors_of(i) {
                if !seen.contains(&j) && self.compare(u, value, best, j) == Sign::Zero {
                    seen.push(j);
                }
            }
        }
        seen.iter()
            .map(|&k| self.generator[k as usize])
            .min()
            .expect("bug: empty tie set")
    }

    /// The bucket-centre owner near unit direction `u`.
    #[inline]
    fn start_for(&self, u: &[f64; 3]) -> u32 {
        let (face, x, y) = grid_cell(u, self.side);
        let slot = (face as u32 * self.side + y) * self.side + x;
        self.bucket_owner[slot as usize]
    }

    /// The generator owning direction `u` (any non-zero length), exactly, with the tie rule
    /// of the module documentation.
    #[inline]
    pub fn locate(&self, u: [f64; 3]) -> u32 {
        match query_point(u) {
            Some(u) => match self.walk_to_maximum(&u, self.start_for(&u)) {
                (best, false) => self.generator[best as usize],
                (best, true) => self.smallest_tied(&u, best),
            },
            None => self.first_cell,
        }
    }

    /// A generator with maximal proximity at direction `u` taken as it is (no normalisation,
    /// no tie rule): for callers holding an exact direction such as a cap's centre row.
    /// Requires finite entries of magnitude at most 2, not all zero.
    pub(crate) fn owner_of_direction(&self, u: &[f64; 3]) -> u32 {
        self.generator[self.walk(u, self.start_for(u)) as usize]
    }

    /// [`Locator::locate`] for every point, in order.
    pub fn locate_many(&self, points: &[[f64; 3]]) -> Vec<u32> {
        points.iter().map(|&u| self.locate(u)).collect()
    }

    /// Whether direction `u` lies in the union of the closed caps, exactly: iff it lies in the
    /// cap of the generator owning it (the owner has the largest proximity, and `u` is in cap
    /// `i` iff `L_i(u) >= 1`). The query point is `u` normalised in f64.
    pub fn in_union(&self, u: [f64; 3]) -> bool {
        match query_point(u) {
            Some(q) => {
                let owner = self.walk(&q, self.start_for(&q));
                direction_in_cap(&q, &self.rows[owner as usize]) != Sign::Negative
            }
            None => false,
        }
    }
}

/// The Delaunay neighbours of cell `i`. Two hemispheres (one full great-circle edge, no
/// vertex) are read from the edge list, since a cell without vertices stores no neighbours.
pub(crate) fn cell_neighbors(diagram: &Diagram, i: u32) -> Vec<u32> {
    let listed = diagram.neighbors(i);
    if !listed.is_empty() || diagram.cell(i).is_none() {
        return listed.to_vec();
    }
    diagram
        .edges()
        .iter()
        .filter(|e| e.vertices.is_none() && e.cells.contains(&i))
        .map(|e| {
            if e.cells[0] == i {
                e.cells[1]
            } else {
                e.cells[0]
            }
        })
        .collect()
}

/// The normalised f64 query direction, or `None` for a zero or non-finite vector.
#[inline]
fn query_point(u: [f64; 3]) -> Option<[f64; 3]> {
    if !u.iter().all(|x| x.is_finite()) {
        return None;
    }
    normalise(u)
}
