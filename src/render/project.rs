//! The two map projections: longitude/latitude (plate carrée, degrees) and the orthographic
//! view of one hemisphere. Each cuts rings and paths where they leave the map (the
//! antimeridian, the horizon) and hands the pieces to [`planar::polygons`].
//!
//! Longitude/latitude: a point with `y == 0, x < 0` is on the antimeridian and has longitude
//! 180. A piece crossing the antimeridian is cut at the crossing's latitude (on the great
//! circle through its two points). Near a pole, steps are subdivided until their longitudes
//! differ by at most [`LON_STEP`] degrees, so that the map's straight segments follow the
//! geodesics; a step that runs through a pole goes along the map's top or bottom edge.

use super::outline::Region;
use super::planar::{self, walk_corners, Edge, Pieces, Polygon, P2};
use crate::cap::normalise;
#[cfg(feature = "cli")]
use crate::vector::dot;

/// Largest difference of longitude, in degrees, between consecutive points of a lon/lat map.
const LON_STEP: f64 = 0.25;

/// Collects the pieces of one ring or path as it is cut.
#[derive(Default)]
struct Cutter {
    /// The part before the first cut.
    head: Vec<P2>,
    /// The pieces between cuts.
    pieces: Vec<Vec<P2>>,
    current: Vec<P2>,
    cut: bool,
}

impl Cutter {
    fn point(&mut self, p: P2) {
        if self.current.last() != Some(&p) {
            self.current.push(p);
        }
    }

    fn cut(&mut self) {
        let piece = std::mem::take(&mut self.current);
        if !self.cut {
            self.head = piece;
            self.cut = true;
        } else if piece.len() > 1 {
            self.pieces.push(piece);
        }
    }

    /// The pieces of a closed ring. When its first point was inside the map
    /// (`started_inside`), the part after the last cut continues into the part before the
    /// first one.
    fn finish_ring(mut self, started_inside: bool, into: &mut Pieces) {
        if !self.cut {
            if self.current.len() >= 3 {
                into.closed.push(self.current);
            }
            return;
        }
        let mut last = std::mem::take(&mut self.current);
        if started_inside {
            if last.is_empty() {
                last = self.head;
            } else {
                last.extend(self.head.into_iter().skip(1));
            }
        } else {
            self.pieces.push(self.head);
        }
        self.pieces.push(last);
        into.open
            .extend(self.pieces.into_iter().filter(|p| p.len() > 1));
    }

    fn finish_path(mut self) -> Vec<Vec<P2>> {
        self.cut();
        let mut lines = vec![self.head];
        lines.extend(self.pieces);
        lines.retain(|l| l.len() > 1);
        lines
    }
}

fn is_pole(p: [f64; 3]) -> bool {
    p[0] == 0.0 && p[1] == 0.0
}

fn lon(p: [f64; 3]) -> f64 {
    if p[1] == 0.0 && p[0] < 0.0 {
        180.0
    } else {
        p[1].atan2(p[0]).to_degrees().clamp(-180.0, 180.0)
    }
}

fn lat(p: [f64; 3]) -> f64 {
    p[2].atan2(p[0].hypot(p[1])).to_degrees().clamp(-90.0, 90.0)
}

fn pole_lat(p: [f64; 3]) -> f64 {
    if p[2] > 0.0 {
        90.0
    } else {
        -90.0
    }
}

/// At a pole (`at` = ±90), turn from meridian `from` to meridian `to` along the map's edge,
/// with the region on the left: westward at the north pole, eastward at the south pole,
/// cutting where that passes the antimeridian.
fn pole_walk(cut: &mut Cutter, from: f64, to: f64, at: f64) {
    let west = at > 0.0;
    let wraps = if west { to > from } else { to < from };
    cut.point([from, at]);
    if wraps {
        let side = if west { -180.0 } else { 180.0 };
        cut.point([side, at]);
        cut.cut();
        cut.point([-side, at]);
    }
    cut.point([to, at]);
}

/// Longitude/latitude in degrees; the map is the rectangle `[-180, 180] x [-90, 90]`.
pub(crate) struct LonLat;

/// The edge of the rectangle `[x0, x1] x [-90, 90]`, from its south-west corner.
struct Rect {
    x0: f64,
    x1: f64,
}

impl Rect {
    fn width(&self) -> f64 {
        self.x1 - self.x0
    }
    fn corners(&self) -> ([P2; 4], [f64; 4]) {
        let w = self.width();
        (
            [
                [self.x0, -90.0],
                [self.x1, -90.0],
                [self.x1, 90.0],
                [self.x0, 90.0],
            ],
            [0.0, w, w + 180.0, 2.0 * w + 180.0],
        )
    }
}

impl Edge for Rect {
    fn param(&self, [x, y]: P2) -> f64 {
        let w = self.width();
        if x >= self.x1 {
            w + 90.0 + y
        } else if x <= self.x0 {
            2.0 * w + 270.0 - y
        } else if y >= 90.0 {
            w + 180.0 + (self.x1 - x)
        } else {
            x - self.x0
        }
    }
    fn period(&self) -> f64 {
        2.0 * self.width() + 360.0
    }
    fn walk(&self, from: f64, to: f64, out: &mut Vec<P2>) {
        let (corners, at) = self.corners();
        walk_corners(&corners, &at, self.period(), from, to, out);
    }
    fn outline(&self) -> Vec<P2> {
        self.corners().0.to_vec()
    }
}

impl LonLat {
    /// Push the points after `p` up to `q` onto `cut`, cutting at the antimeridian.
    fn step(&self, cut: &mut Cutter, p: [f64; 3], q: [f64; 3], depth: u32) {
        if is_pole(q) {
            if !is_pole(p) {
                cut.point([lon(p), pole_lat(q)]);
            }
            return;
        }
        if is_pole(p) {
            // Arrived at the pole on the previous step's meridian; leave on this one's.
            let arrived = cut.current.last().map_or(lon(q), |a| a[0]);
            pole_walk(cut, arrived, lon(q), pole_lat(p));
            cut.point([lon(q), lat(q)]);
            return;
        }
        let (lp, lq) = (lon(p), lon(q));
        let turn = lq - lp - 360.0 * ((lq - lp) / 360.0).round();
        if turn.abs() > LON_STEP && depth < 64 {
            if let Some(m) = normalise([p[0] + q[0], p[1] + q[1], p[2] + q[2]]) {
                if m[0].hypot(m[1]) < 1e-13 {
                    // Through the pole: up one meridian, along the map's edge, down the other.
                    cut.point([lp, pole_lat(m)]);
                    pole_walk(cut, lp, lq, pole_lat(m));
                    cut.point([lq, lat(q)]);
                    return;
                }
                self.step(cut, p, m, depth + 1);
                self.step(cut, m, q, depth + 1);
                return;
            }
        }
        if (lq - lp).abs() > 180.0 {
            let t = p[1] / (p[1] - q[1]);
            let c = [0, 1, 2].map(|k| p[k] + t * (q[k] - p[k]));
            let at = normalise(c).map_or(lat(p), lat);
            let side = if lp > 0.0 { 180.0 } else { -180.0 };
            cut.point([side, at]);
            cut.cut();
            cut.point([-side, at]);
        }
        cut.point([lq, lat(q)]);
    }

    /// The pieces of a region's rings.
    fn pieces(&self, region: &Region) -> Pieces {
        let mut pieces = Pieces::default();
        for ring in &region.rings {
            // Start at a point with a longitude, so that the ring's end meets its start.
            let Some(s) = ring.iter().position(|&p| !is_pole(p)) else {
                continue;
            };
            let n = ring.len();
            let mut cut = Cutter::default();
            cut.point([lon(ring[s]), lat(ring[s])]);
            for k in s..s + n {
                self.step(&mut cut, ring[k % n], ring[(k + 1) % n], 0);
            }
            // The ring's first point was pushed twice (start and end); drop the end.
            if !cut.cut {
                cut.current.pop();
            }
            cut.finish_ring(true, &mut pieces);
        }
        pieces
    }

    /// The map polygons of a region.
    pub(crate) fn polygons(&self, region: &Region) -> Vec<Polygon> {
        let map = Rect {
            x0: -180.0,
            x1: 180.0,
        };
        let contains_edge = || (region.contains)([-1.0, 0.0, 0.0]);
        planar::polygons(self.pieces(region), &map, contains_edge)
    }

    /// The map lines of a path.
    pub(crate) fn lines(&self, path: &[[f64; 3]]) -> Vec<Vec<P2>> {
        let mut cut = Cutter::default();
        if let Some(&first) = path.first() {
            cut.point([lon(first), lat(first)]);
        }
        for pair in path.windows(2) {
            self.step(&mut cut, pair[0], pair[1], 0);
        }
        cut.finish_path()
    }
}

/// The orthographic view of the hemisphere facing `towards`, `up` pointing up: map points
/// are `(u . right, u . up)` in the unit disc, and the map edge is the horizon.
#[cfg(feature = "cli")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Orthographic {
    right: [f64; 3],
    up: [f64; 3],
    towards: [f64; 3],
}

#[cfg(feature = "cli")]
impl Orthographic {
    /// The view from direction `towards` (unit), with `north` (unit, not parallel) up.
    pub(crate) fn new(towards: [f64; 3], north: [f64; 3]) -> Orthographic {
        let right = normalise(crate::vector::cross(north, towards))
            .unwrap_or_else(|| super::outline::perpendicular(towards));
        let up = crate::vector::cross(towards, right);
        Orthographic { right, up, towards }
    }

    /// The direction the view looks from (the centre of the visible hemisphere).
    pub(crate) fn towards(&self) -> [f64; 3] {
        self.towards
    }

    /// The map point of `u`, and whether `u` is on the visible side.
    pub(crate) fn project(&self, u: [f64; 3]) -> (P2, bool) {
        (
            [dot(u, self.right), dot(u, self.up)],
            dot(u, self.towards) >= 0.0,
        )
    }

    fn horizon(&self, p: [f64; 3], q: [f64; 3]) -> P2 {
        let (dp, dq) = (dot(p, self.towards), dot(q, self.towards));
        let t = dp / (dp - dq);
        let c = [0, 1, 2].map(|k| p[k] + t * (q[k] - p[k]));
        let [x, y] = self.project(c).0;
        let r = x.hypot(y);
        if r > 0.0 {
            [x / r, y / r]
        } else {
            [1.0, 0.0]
        }
    }

    fn cut(&self, points: &[[f64; 3]], closed: bool) -> (Cutter, bool) {
        let mut cut = Cutter::default();
        let n = points.len();
        let steps = if closed { n } else { n.saturating_sub(1) };
        let (first, visible) = self.project(points[0]);
        if visible {
            cut.point(first);
        }
        for k in 0..steps {
            let (p, q) = (points[k], points[(k + 1) % n]);
            let (_, vp) = self.project(p);
            let (pq, vq) = self.project(q);
            match (vp, vq) {
                (true, true) => cut.point(pq),
                (true, false) => {
                    cut.point(self.horizon(p, q));
                    cut.cut();
                }
                (false, true) => {
                    cut.point(self.horizon(p, q));
                    cut.point(pq);
                }
                (false, false) => {}
            }
        }
        if closed && !cut.cut {
            cut.current.pop();
        }
        (cut, visible)
    }

    /// The visible polygons of a region.
    pub(crate) fn polygons(&self, region: &Region) -> Vec<Polygon> {
        let mut pieces = Pieces::default();
        for ring in &region.rings {
            let (cut, started_visible) = self.cut(ring, true);
            if !cut.cut && !started_visible {
                continue;
            }
            cut.finish_ring(started_visible, &mut pieces);
        }
        planar::polygons(pieces, self, || (region.contains)(self.right))
    }

    /// The visible lines of a path.
    pub(crate) fn lines(&self, path: &[[f64; 3]]) -> Vec<Vec<P2>> {
        if path.is_empty() {
            return Vec::new();
        }
        self.cut(path, false).0.finish_path()
    }
}

/// Points of the horizon between two angles, at most one degree apart.
#[cfg(feature = "cli")]
impl Edge for Orthographic {
    fn param(&self, [x, y]: P2) -> f64 {
        y.atan2(x).rem_euclid(std::f64::consts::TAU)
    }
    fn period(&self) -> f64 {
        std::f64::consts::TAU
    }
    fn walk(&self, from: f64, to: f64, out: &mut Vec<P2>) {
        let span = (to - from).rem_euclid(std::f64::consts::TAU);
        let steps = (span.to_degrees()).ceil() as usize;
        for k in 1..steps {
            let t = from + span * k as f64 / steps as f64;
            out.push([t.cos(), t.sin()]);
        }
    }
    fn outline(&self) -> Vec<P2> {
        (0..360)
            .map(|k| {
                let t = (k as f64).to_radians();
                [t.cos(), t.sin()]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cap::{Cap, RadiusUnit};
    use crate::render::outline;

    /// Planar area of a closed ring (first point repeated).
    fn area(ring: &[P2]) -> f64 {
        ring.windows(2)
            .map(|w| w[0][0] * w[1][1] - w[0][1] * w[1][0])
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn polar_caps_close_along_the_top_and_bottom_edges() {
        for lat in [90.0, -90.0, 80.0, -85.0] {
            let cap = Cap::from_lon_lat(30.0, lat, 20.0, RadiusUnit::Degrees).unwrap();
            let ring = outline::circle_path(&cap.plane(), outline::SMALL_STEP);
            let region = Region {
                rings: vec![ring[..ring.len() - 1].to_vec()],
                contains: Box::new(|_| unreachable!()),
            };
            let polygons = LonLat.polygons(&region);
            assert_eq!(polygons.len(), 1, "lat {lat}");
            let p = &polygons[0];
            assert!(area(&p.exterior) > 0.0);
            let pole = if lat > 0.0 { 90.0 } else { -90.0 };
            assert!(p.exterior.iter().any(|q| q[1] == pole));
            assert!(p.exterior.iter().all(|q| q[0].abs() <= 180.0));
        }
    }

    #[test]
    fn a_cap_across_the_antimeridian_splits_in_two() {
        let cap = Cap::from_lon_lat(179.0, 10.0, 5.0, RadiusUnit::Degrees).unwrap();
        let ring = outline::circle_path(&cap.plane(), outline::SMALL_STEP);
        let region = Region {
            rings: vec![ring[..ring.len() - 1].to_vec()],
            contains: Box::new(|_| unreachable!()),
        };
        let polygons = LonLat.polygons(&region);
        assert_eq!(polygons.len(), 2);
        let east = polygons.iter().find(|p| p.exterior[0][0] > 0.0).unwrap();
        assert!(east.exterior.iter().all(|q| q[0] >= 170.0));
        for p in &polygons {
            assert!(area(&p.exterior) > 0.0 && p.holes.is_empty());
        }
    }

    #[test]
    #[cfg(feature = "cli")]
    fn the_hidden_side_of_a_cap_is_cut_at_the_horizon() {
        let view = Orthographic::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
        let cap = Cap::from_lon_lat(90.0, 0.0, 30.0, RadiusUnit::Degrees).unwrap();
        let ring = outline::circle_path(&cap.plane(), outline::SMALL_STEP);
        let region = Region {
            rings: vec![ring[..ring.len() - 1].to_vec()],
            contains: Box::new(|_| unreachable!()),
        };
        let polygons = view.polygons(&region);
        assert_eq!(polygons.len(), 1);
        let p = &polygons[0];
        assert!(area(&p.exterior) > 0.0);
        assert!(p
            .exterior
            .iter()
            .all(|q| q[0] >= 0.0 && q[0].hypot(q[1]) <= 1.0 + 1e-12));
    }
}
