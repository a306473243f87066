//! Connected components of the union of the caps (Problem 3), through the diagram.
//!
//! Two caps are in one component when a chain of pairwise meeting closed caps joins them
//! (tangent caps meet). A point cap (see [`Cap`](crate::Cap)) is exactly its direction and
//! meets exactly the caps containing that direction; every other cap is exactly the cap of its
//! plane. Among the caps that are not points, joined are:
//! 1. Laguerre Delaunay neighbours whose caps meet (the paper's rule);
//! 2. every cap and the owner of its centre, when they meet (`papers/queries.md`, section 4:
//!    this reaches caps with an empty cell and caps whose cell lies away from the cap, which
//!    rule 1 misses; the owner's cap always contains the centre of a non-empty cap);
//! 3. every duplicate row and the row it repeats.
//!
//! Why this is complete: let caps `a` and `b` meet at `x`. Along the great-circle path from
//! `a`'s centre to `x` (inside cap `a`, so inside the union), the owner changes only across
//! Voronoi edges, and where the path crosses the edge of cells `o` and `o'` the crossing
//! point is in both caps (both proximities equal the maximum, which is at least 1), so
//! neighbours `o, o'` meet and rule 1 joins them; the first owner is joined to `a` by rule 2
//! (its proximity at `a`'s exact centre direction is at least `L_a >= 1`). The same holds from
//! `x` to `b`'s centre. A point's plane has `|c| <= 1`, so its proximity is at most 1: a point
//! owns no direction where the maximum exceeds 1, and where the maximum is exactly 1 at a
//! vertex of a point's cell, the cells around that vertex other than the point (at most one
//! point is there; equal planes are duplicates) are joined in a chain by rule 1, all
//! containing the vertex. So the path never needs a point's cell.
//!
//! A point `p` is joined to every point of exactly its direction, and to the non-point owners
//! among the cells tied at `p` whose caps contain `p`: if any non-point cap contains `p`, the
//! maximal proximity at `p` is at least 1, and a non-point cell attains it (see
//! [`Locator::in_union`]). Every decision is exact (`caps_meet`, `direction_in_cap`,
//! `same_direction`).

use crate::diagram::Diagram;
use crate::disjoint_sets::DisjointSets;
use crate::locate::Locator;
use crate::parallel::map_chunks;
use crate::predicates::{caps_meet, direction_in_cap, same_direction, Sign};
use rustc_hash::FxHashMap;

/// Caps or edges per parallel task.
const PER_TASK: usize = 4096;

/// The components of the union of the caps.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub struct Components {
    /// Number of components.
    pub count: u32,
    /// `component[i]` for every input row, numbered in order of first appearance
    /// (`component[0] == 0`).
    pub component: Vec<u32>,
}

/// The connected components of the union of the closed caps of `diagram`. O(n log n)
/// expected (one point location per cap, one exact meet test per Delaunay edge).
///
/// ```
/// use spherical_laguerre::{components, diagram, Cap, Method, RadiusUnit};
///
/// let deg = RadiusUnit::Degrees;
/// let caps = [
///     Cap::from_lon_lat(0.0, 0.0, 10.0, deg)?,
///     Cap::from_lon_lat(90.0, 0.0, 5.0, deg)?,
///     Cap::from_lon_lat(15.0, 0.0, 10.0, deg)?, // meets cap 0
/// ];
/// let parts = components(&diagram(&caps, Method::Clip)?);
/// assert_eq!(parts.count, 2);
/// assert_eq!(parts.component, [0, 1, 0]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn components(diagram: &Diagram) -> Components {
    components_with(diagram, &Locator::new(diagram))
}

/// [`components`] reusing an existing locator of the same diagram.
pub(crate) fn components_with(diagram: &Diagram, locator: &Locator) -> Components {
    let n = diagram.len();
    let planes = diagram.planes();
    // The exact tests run in parallel, over the cells in the diagram's storage order (their
    // neighbours' rows and the locator's blocks are then mostly in cache); the components,
    // and their numbering by first appearance, do not depend on the order of the joins.
    let order = diagram.storage_order();
    let meeting = map_chunks(n, PER_TASK, |range, out| {
        for &i in &order[range] {
            if planes.is_point(i) {
                continue;
            }
            let row = diagram.plane(i);
            out.extend(
                diagram
                    .neighbors(i)
                    .iter()
                    .filter(|&&j| j > i && !planes.is_point(j) && caps_meet(row, diagram.plane(j)))
                    .map(|&j| [i, j]),
            );
        }
    });
    let partners = map_chunks(n, PER_TASK, |range, out| {
        out.extend(
            order[range]
                .iter()
                .map(|&k| (k, partner(diagram, locator, k))),
        );
    });
    let mut sets = DisjointSets::new(n);
    for [i, j] in meeting {
        sets.join(i, j);
    }
    for (k, p) in partners {
        sets.join(k, p);
    }
    join_points(diagram, locator, &mut sets);
    number_by_first_appearance(&mut sets, n)
}

/// The cap that rules 2 and 3 of the module documentation join to cap `k` (`k` itself when
/// there is none; points are joined by [`join_points`]).
fn partner(diagram: &Diagram, locator: &Locator, k: u32) -> u32 {
    let planes = diagram.planes();
    if planes.is_point(k) {
        return k;
    }
    let owner = planes.owner(k);
    if owner != k {
        return owner;
    }
    let row = diagram.plane(k);
    let cell = locator.owner_of_direction(&[row[0], row[1], row[2]]);
    debug_assert!(
        !planes.is_point(cell),
        "bug: a point owns a non-point's centre"
    );
    if cell != k && caps_meet(row, diagram.plane(cell)) {
        cell
    } else {
        k
    }
}

/// Join every point cap to the points of the same direction and to the non-point caps
/// containing it (module documentation).
fn join_points(diagram: &Diagram, locator: &Locator, sets: &mut DisjointSets) {
    let planes = diagram.planes();
    let mut by_direction: FxHashMap<[u64; 3], Vec<(u32, [f64; 3])>> = FxHashMap::default();
    for &(k, p) in planes.points() {
        let group = by_direction
            .entry(
                crate::cap::normalise(p)
                    .expect("bug: zero point")
                    .map(f64::to_bits),
            )
            .or_default();
        if let Some(&(first, _)) = group.iter().find(|(_, q)| same_direction(q, &p)) {
            sets.join(k, first);
        } else {
            group.push((k, p));
        }
        for g in locator.tied_generators(&p) {
            if !planes.is_point(g) && direction_in_cap(&p, diagram.plane(g)) != Sign::Negative {
                sets.join(k, g);
            }
        }
    }
}

fn number_by_first_appearance(sets: &mut DisjointSets, n: usize) -> Components {
    let mut label = vec![u32::MAX; n];
    let mut component = Vec::with_capacity(n);
    let mut count = 0;
    for i in 0..n as u32 {
        let root = sets.find(i) as usize;
        if label[root] == u32::MAX {
            label[root] = count;
            count += 1;
        }
        component.push(label[root]);
    }
    Components { count, component }
}
