//! Point location in a diagram, and membership in the union of the caps (Problem 1).
//!
//! A [`Locator`] answers "which generator owns direction `u`" exactly. It starts from the
//! owner of the centre of a bucket of a cube-map grid over the sphere (about `n / 2` buckets,
//! each owner found during preprocessing by a walk from the previous bucket's owner), then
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
#[derive(Clone, Debug)]
pub struct Locator {
    rows: Vec<Row>,
    /// Cell `i`'s Delaunay neighbours: `neighbors[offsets[i]..offsets[i + 1]]`.
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    /// Buckets per cube face side.
    side: u32,
    /// Owner of each bucket centre, face-major (`face * side^2 + row * side + column`).
    bucket_owner: Vec<u32>,
    /// The first non-empty cell (the answer when nothing else applies).
    first_cell: u32,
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

/// The centre of bucket `(face, row, column)` on a grid of `side` buckets per face side.
fn bucket_centre(face: usize, row: u32, column: u32, side: u32) -> [f64; 3] {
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
    /// Index `diagram` for point location. O(n) expected: about `n / 2` buckets, each owner
    /// found by a short walk from its neighbour bucket's owner.
    pub fn new(diagram: &Diagram) -> Locator {
        let n = diagram.len();
        let rows = diagram.planes().rows().to_vec();
        let mut offsets = Vec::with_capacity(n + 1);
        let mut neighbors = Vec::new();
        offsets.push(0u32);
        let mut first_cell = None;
        for i in 0..n as u32 {
            if diagram.cell(i).is_some() && first_cell.is_none() {
                first_cell = Some(i);
            }
            neighbors.extend_from_slice(&cell_neighbors(diagram, i));
            offsets.push(neighbors.len() as u32);
        }
        let first_cell = first_cell.expect("bug: a diagram without a non-empty cell");
        let side = ((n as f64 / 12.0).sqrt().ceil() as u32).clamp(1, 4096);
        let mut locator = Locator {
            rows,
            offsets,
            neighbors,
            side,
            bucket_owner: Vec::new(),
            first_cell,
        };
        let per_face = (side * side) as usize;
        let mut owners = vec![first_cell; 6 * per_face];
        let mut start = first_cell;
        for face in 0..6 {
            for row in 0..side {
                // Serpentine order: consecutive buckets are adjacent, so walks stay short.
                for k in 0..side {
                    let column = if row % 2 == 0 { k } else { side - 1 - k };
                    start = locator.walk(&bucket_centre(face, row, column, side), start);
                    owners[face * per_face + (row * side + column) as usize] = start;
                }
            }
        }
        locator.bucket_owner = owners;
        locator
    }

    #[inline]
    fn neighbors_of(&self, i: u32) -> &[u32] {
        &self.neighbors[self.offsets[i as usize] as usize..self.offsets[i as usize + 1] as usize]
    }

    /// Greedy walk from `start` to a cell with maximal proximity at unit direction `u`.
    #[inline]
    fn walk(&self, u: &[f64; 3], start: u32) -> u32 {
        let mut current = start;
        'climb: loop {
            let here = &self.rows[current as usize];
            for &j in self.neighbors_of(current) {
                if compare_proximity(u, &self.rows[j as usize], here) == Sign::Positive {
                    current = j;
                    continue 'climb;
                }
            }
            return current;
        }
    }

    /// Apply the tie rule at a cell `best` with maximal proximity at `u`: the smallest index
    /// among the cells tied with it (found by a search over tied neighbours).
    fn smallest_tied(&self, u: &[f64; 3], best: u32) -> u32 {
        let here = self.rows[best as usize];
        let tied = |j: u32| compare_proximity(u, &self.rows[j as usize], &here) == Sign::Zero;
        if !self.neighbors_of(best).iter().any(|&j| tied(j)) {
            return best;
        }
        let mut seen = vec![best];
        let mut next = 0;
        while next < seen.len() {
            let i = seen[next];
            next += 1;
            for &j in self.neighbors_of(i) {
                if !seen.contains(&j) && tied(j) {
                    seen.push(j);
                }
            }
        }
        *seen.iter().min().expect("bug: empty tie set")
    }

    /// The bucket-centre owner near unit direction `u`.
    #[inline]
    fn start_for(&self, u: &[f64; 3]) -> u32 {
        let (face, x, y) = cube_coordinates(u);
        let side = self.side as f64;
        let cell = |c: f64| ((c + 1.0) * 0.5 * side).clamp(0.0, side - 1.0) as u32;
        let slot = face as u32 * self.side * self.side + cell(y) * self.side + cell(x);
        self.bucket_owner[slot as usize]
    }

    /// The generator owning direction `u` (any non-zero length), exactly, with the tie rule
    /// of the module documentation.
    #[inline]
    pub fn locate(&self, u: [f64; 3]) -> u32 {
        match query_point(u) {
            Some(u) => {
                let best = self.walk(&u, self.start_for(&u));
                self.smallest_tied(&u, best)
            }
            None => self.first_cell,
        }
    }

    /// A generator with maximal proximity at direction `u` taken as it is (no normalisation,
    /// no tie rule): for callers holding an exact direction such as a cap's centre row.
    /// Requires finite entries of magnitude at most 2, not all zero.
    pub(crate) fn owner_of_direction(&self, u: &[f64; 3]) -> u32 {
        let start = self.start_for(u);
        self.walk(u, start)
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
