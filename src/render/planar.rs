//! Planar polygons from the pieces of projected rings: pieces cut at the edge of a map
//! (the lon/lat rectangle, the disc of a hemisphere) are joined along that edge, closed
//! rings are sorted into outer rings and holes, and holes go to the outer ring around them.
//!
//! Orientation: every piece has its region on the left, and the map edge is walked
//! counter-clockwise (the map on the left), so outer rings come out counter-clockwise and
//! holes clockwise, as RFC 7946 asks of GeoJSON.

/// A point of a map.
pub(crate) type P2 = [f64; 2];

/// A polygon of a map: closed rings (first point repeated at the end).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Polygon {
    /// Counter-clockwise.
    pub exterior: Vec<P2>,
    /// Clockwise, each inside `exterior`.
    pub holes: Vec<Vec<P2>>,
}

/// The edge of a map, walked counter-clockwise by a parameter in `[0, period)`.
pub(crate) trait Edge {
    /// The parameter of a point on the edge.
    fn param(&self, p: P2) -> f64;
    /// The parameter's period (one turn around the edge).
    fn period(&self) -> f64;
    /// Push the points of the edge strictly between parameters `from` and `to`, going
    /// counter-clockwise from `from`.
    fn walk(&self, from: f64, to: f64, out: &mut Vec<P2>);
    /// The whole edge, counter-clockwise (first point not repeated).
    fn outline(&self) -> Vec<P2>;
}

/// Pieces of the projected outline of one region.
#[derive(Default)]
pub(crate) struct Pieces {
    /// Open pieces, each starting and ending on the map edge.
    pub open: Vec<Vec<P2>>,
    /// Closed rings inside the map (first point not repeated).
    pub closed: Vec<Vec<P2>>,
}

/// Twice the signed area of a ring (first point not repeated); positive counter-clockwise.
fn signed_area2(ring: &[P2]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|k| {
            let (a, b) = (ring[k], ring[(k + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum()
}

/// Whether `p` lies inside `ring` (even-odd rule; first point not repeated).
fn inside(p: P2, ring: &[P2]) -> bool {
    let n = ring.len();
    let mut inside = false;
    for k in 0..n {
        let (a, b) = (ring[k], ring[(k + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Push the `corners` (at parameters `at`, one turn `period`) met strictly between `from`
/// and `to` going counter-clockwise, in the order met.
pub(crate) fn walk_corners(
    corners: &[P2],
    at: &[f64],
    period: f64,
    from: f64,
    to: f64,
    out: &mut Vec<P2>,
) {
    let span = (to - from).rem_euclid(period);
    let mut met: Vec<(f64, P2)> = corners
        .iter()
        .zip(at)
        .map(|(&c, &s)| ((s - from).rem_euclid(period), c))
        .filter(|&(d, _)| d > 0.0 && d < span)
        .collect();
    met.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.extend(met.into_iter().map(|(_, c)| c));
}

fn close(mut ring: Vec<P2>) -> Vec<P2> {
    ring.dedup();
    if ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    ring
}

/// The polygons of a region from its pieces. `edge_inside` says whether the map's edge lies
/// in the region; it is asked only when no piece reaches the edge.
pub(crate) fn polygons(
    pieces: Pieces,
    edge: &impl Edge,
    edge_inside: impl FnOnce() -> bool,
) -> Vec<Polygon> {
    let mut rings: Vec<Vec<P2>> = Vec::new();
    let open = pieces.open;
    if !open.is_empty() {
        let period = edge.period();
        let starts: Vec<f64> = open.iter().map(|f| edge.param(f[0])).collect();
        let next: Vec<usize> = open
            .iter()
            .map(|f| {
                let end = edge.param(f[f.len() - 1]);
                (0..open.len())
                    .min_by(|&a, &b| {
                        let da = (starts[a] - end).rem_euclid(period);
                        let db = (starts[b] - end).rem_euclid(period);
                        da.total_cmp(&db)
                    })
                    .unwrap_or(0)
            })
            .collect();
        let mut used = vec![false; open.len()];
        for first in 0..open.len() {
            if used[first] {
                continue;
            }
            let mut ring = Vec::new();
            let mut k = first;
            loop {
                used[k] = true;
                ring.extend_from_slice(&open[k]);
                let j = next[k];
                edge.walk(edge.param(open[k][open[k].len() - 1]), starts[j], &mut ring);
                if j == first || used[j] {
                    break;
                }
                k = j;
            }
            rings.push(close(ring));
        }
    } else if edge_inside() {
        rings.push(edge.outline());
    }
    let mut holes = Vec::new();
    for ring in pieces.closed {
        let ring = close(ring);
        if ring.len() < 3 {
            continue;
        }
        let area = signed_area2(&ring);
        if area > 0.0 {
            rings.push(ring);
        } else if area < 0.0 {
            holes.push(ring);
        }
    }
    let areas: Vec<f64> = rings.iter().map(|r| signed_area2(r)).collect();
    let mut polygons: Vec<Polygon> = rings
        .into_iter()
        .map(|exterior| Polygon {
            exterior,
            holes: Vec::new(),
        })
        .collect();
    for hole in holes {
        let probe = [
            0.5 * (hole[0][0] + hole[1][0]),
            0.5 * (hole[0][1] + hole[1][1]),
        ];
        let owner = (0..polygons.len())
            .filter(|&k| inside(probe, &polygons[k].exterior))
            .min_by(|&a, &b| areas[a].total_cmp(&areas[b]));
        if let Some(k) = owner {
            polygons[k].holes.push(hole);
        }
    }
    for polygon in &mut polygons {
        polygon.exterior.push(polygon.exterior[0]);
        for hole in &mut polygon.holes {
            hole.push(hole[0]);
        }
    }
    polygons
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit square's edge, parameter = distance along it from (0, 0).
    struct Square;

    impl Edge for Square {
        fn param(&self, [x, y]: P2) -> f64 {
            if y == 0.0 {
                x
            } else if x == 1.0 {
                1.0 + y
            } else if y == 1.0 {
                3.0 - x
            } else {
                4.0 - y
            }
        }
        fn period(&self) -> f64 {
            4.0
        }
        fn walk(&self, from: f64, to: f64, out: &mut Vec<P2>) {
            walk_corners(&self.outline(), &[0.0, 1.0, 2.0, 3.0], 4.0, from, to, out);
        }
        fn outline(&self) -> Vec<P2> {
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        }
    }

    #[test]
    fn a_piece_across_the_square_joins_along_the_edge_and_holes_find_their_ring() {
        // From the left edge to the right edge at y = 0.5, region above it (on its left).
        let pieces = Pieces {
            open: vec![vec![[0.0, 0.5], [1.0, 0.5]]],
            closed: vec![vec![[0.4, 0.7], [0.4, 0.8], [0.5, 0.8]]],
        };
        let out = polygons(pieces, &Square, || unreachable!());
        assert_eq!(out.len(), 1);
        assert_eq!(
            out[0].exterior,
            vec![[0.0, 0.5], [1.0, 0.5], [1.0, 1.0], [0.0, 1.0], [0.0, 0.5]]
        );
        assert_eq!(out[0].holes.len(), 1);
        assert!(signed_area2(&out[0].holes[0][..3]) < 0.0);
    }

    #[test]
    fn holes_alone_take_the_whole_map_as_outer_ring() {
        let hole = vec![[0.4, 0.4], [0.4, 0.6], [0.6, 0.6]];
        let pieces = Pieces {
            open: vec![],
            closed: vec![hole],
        };
        let out = polygons(pieces, &Square, || true);
        assert_eq!(out.len(), 1);
        assert!(signed_area2(&out[0].exterior[..4]) > 0.0);
        assert_eq!(out[0].holes.len(), 1);
        let none = polygons(Pieces::default(), &Square, || false);
        assert!(none.is_empty());
    }
}
