//! Spherical centroids of cells: the direction of the cell's vector area `∫ u dA`.

use super::{bisector_direction, Diagram};
use crate::cap::normalise;
use crate::vector::{cross, dot};
use std::f64::consts::PI;

impl Diagram {
    /// The vector area `∫ u dA` of cell `i` over its region, or `None` for an empty cell.
    ///
    /// By Stokes' theorem it is half the sum over the cell's edges of the arc length times
    /// the unit normal of the edge's great circle, pointing into the cell. The normals come
    /// from the generators' rows (accurate for close generators), the arc lengths from the
    /// vertices; a hemisphere (one full great-circle edge) gives `pi` times its pole.
    pub fn vector_area(&self, i: u32) -> Option<[f64; 3]> {
        let cell = self.cell(i)?;
        let row = self.plane(i);
        let unit_normal = |j: u32| normalise(bisector_direction(row, self.plane(j)));
        let m = cell.vertices.len();
        if m == 0 {
            // The whole sphere (no neighbour) or a hemisphere (one).
            return Some(match cell.neighbors.first() {
                Some(&j) => unit_normal(j).unwrap_or([0.0; 3]).map(|x| PI * x),
                None => [0.0; 3],
            });
        }
        let mut sum = [0.0; 3];
        for k in 0..m {
            let a = self.vertices[cell.vertices[k] as usize];
            let b = self.vertices[cell.vertices[(k + 1) % m] as usize];
            let Some(n) = unit_normal(cell.neighbors[k]) else {
                continue;
            };
            let c = cross(a, b);
            let mut theta = dot(c, c).sqrt().atan2(dot(a, b));
            // An arc longer than a half circle turns the other way round its normal.
            if dot(c, n) < 0.0 {
                theta = 2.0 * PI - theta;
            }
            for (s, x) in sum.iter_mut().zip(n) {
                *s += 0.5 * theta * x;
            }
        }
        Some(sum)
    }

    /// The spherical centroid of cell `i`: the unit vector along its vector area. `None` for
    /// an empty cell and for a cell that is the whole sphere (its vector area is zero).
    pub fn centroid(&self, i: u32) -> Option<[f64; 3]> {
        normalise(self.vector_area(i)?)
    }
}
