//! The derivative of the cell areas with respect to the weights `w_i = -log cos r_i`, read off
//! one diagram in O(n).
//!
//! Raising `w_j` moves the boundary arc between cells `i` and `j` into cell `i` with normal
//! speed `(u . P_i*) / |P_i* - P_j*|`, so `dA_i / dw_j = -∫ (u . P_i*) ds / |P_i* - P_j*|` over
//! the arc. On an arc from `a` to `b` with midpoint `m` the integral of `u` is
//! `|a - b| m`, which gives the edge weight
//!
//! `L_ij = -dA_i / dw_j = |a - b| (m . P_i*) / |P_i* - P_j*|`
//!
//! and `dA_i / dw_i = sum_j L_ij` (the areas add up to 4 pi whatever the weights). The matrix
//! is a weighted graph Laplacian on the Laguerre Delaunay edges; `papers/fit.md` derives it.

use crate::diagram::{bisector_normal, Diagram};
use crate::vector::{cross, dot, sub};

/// The Jacobian `dA / dw` of a diagram, stored as its Laplacian: `-dA_i / dw_j` per Delaunay
/// edge (non-negative) and `dA_i / dw_i` per cell.
#[derive(Clone, Debug)]
pub(crate) struct Laplacian {
    /// `(i, j, L_ij)` with `i < j`, sorted by `(i, j)` (the diagram's edge order).
    pub(crate) edges: Vec<(u32, u32, f64)>,
    /// `dA_i / dw_i = sum_j L_ij`; zero for an empty cell.
    pub(crate) diagonal: Vec<f64>,
}

impl Laplacian {
    /// `dA_i / dw_j`, by a search in the sorted edges (for tests and checks, not for solving).
    #[cfg(test)]
    pub(crate) fn derivative(&self, i: u32, j: u32) -> f64 {
        if i == j {
            return self.diagonal[i as usize];
        }
        let key = (i.min(j), i.max(j));
        match self.edges.binary_search_by(|e| (e.0, e.1).cmp(&key)) {
            Ok(k) => -self.edges[k].2,
            Err(_) => 0.0,
        }
    }
}

/// The area Jacobian of `diagram` (see the module documentation). A full great-circle edge
/// (two hemispheres) has weight zero: both areas stay 2 pi whatever the weights.
pub(crate) fn area_jacobian(diagram: &Diagram) -> Laplacian {
    let vertices = diagram.vertices();
    let mut diagonal = vec![0.0; diagram.len()];
    let mut edges = Vec::with_capacity(diagram.edges().len());
    for edge in diagram.edges() {
        let [i, j] = edge.cells;
        let Some([a, b]) = edge.vertices else {
            edges.push((i, j, 0.0));
            continue;
        };
        let (a, b) = (vertices[a as usize], vertices[b as usize]);
        let (row_i, row_j) = (diagram.plane(i), diagram.plane(j));
        // d = c_i t_j - c_j t_i = t_i t_j (P_i* - P_j*), accurate for close dual points.
        let d = bisector_normal(row_i, row_j);
        let length = dot(d, d).sqrt();
        let weight = if length > 0.0 {
            let n = d.map(|x| x / length);
            // The arc runs counter-clockwise around cell i, whose side `n` points to; then
            // `a + b + n x (a - b)` is a positive multiple of the arc's midpoint for every arc
            // shorter than 1.5 pi (half circles included, where `a + b` vanishes).
            let chord = sub(a, b);
            let turn = cross(n, chord);
            let m = [0, 1, 2].map(|k| a[k] + b[k] + turn[k]);
            let m_length = dot(m, m).sqrt();
            let c_i = [row_i[0], row_i[1], row_i[2]];
            let c_j = [row_j[0], row_j[1], row_j[2]];
            // (m . P_i*) / |P_i* - P_j*| = (m . c_i) t_j / |d|; the same with i and j swapped
            // in exact arithmetic (m lies in the bisector plane), averaged for symmetry.
            let along = 0.5 * (dot(m, c_i) * row_j[3] + dot(m, c_j) * row_i[3]);
            dot(chord, chord).sqrt() * along / (m_length * length)
        } else {
            0.0
        };
        let weight = if weight.is_finite() { weight } else { 0.0 };
        diagonal[i as usize] += weight;
        diagonal[j as usize] += weight;
        edges.push((i, j, weight));
    }
    Laplacian { edges, diagonal }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planes::Planes;
    use crate::{diagram_of_planes, Method};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
        let z: f64 = rng.gen_range(-1.0..=1.0);
        let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        let s = (1.0 - z * z).sqrt();
        [s * phi.cos(), s * phi.sin(), z]
    }

    fn diagram(centres: &[[f64; 3]], weights: &[f64]) -> Diagram {
        let rows = centres
            .iter()
            .zip(weights)
            .map(|(c, w)| [c[0], c[1], c[2], (-w).exp()])
            .collect();
        diagram_of_planes(Planes::from_rows(rows), Method::Hull)
    }

    fn areas(d: &Diagram) -> Vec<f64> {
        (0..d.len() as u32)
            .map(|i| d.cell(i).map_or(0.0, |c| c.area))
            .collect()
    }

    /// Every entry of the Jacobian against central differences of the diagram's areas, which
    /// knows nothing of the formula. `weights` are offsets from a common gauge.
    fn check_against_differences(centres: &[[f64; 3]], weights: &[f64]) -> usize {
        let d = diagram(centres, weights);
        let jacobian = area_jacobian(&d);
        let h = 1e-6;
        let mut checked = 0;
        let n = centres.len();
        for j in 0..n {
            let mut plus = weights.to_vec();
            let mut minus = weights.to_vec();
            plus[j] += h;
            minus[j] -= h;
            let (a_plus, a_minus) = (
                areas(&diagram(centres, &plus)),
                areas(&diagram(centres, &minus)),
            );
            for i in 0..n {
                let numeric = (a_plus[i] - a_minus[i]) / (2.0 * h);
                let formula = jacobian.derivative(i as u32, j as u32);
                let scale = jacobian.diagonal[i].abs().max(1e-3);
                assert!(
                    (numeric - formula).abs() <= 1e-6 * scale,
                    "dA_{i}/dw_{j}: differences {numeric}, formula {formula}"
                );
                checked += 1;
            }
        }
        checked
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        let centres: Vec<_> = (0..60).map(|_| direction(&mut rng)).collect();
        let weights: Vec<f64> = (0..60).map(|_| rng.gen_range(0.0..0.3)).collect();
        let checked = check_against_differences(&centres, &weights);
        assert_eq!(checked, 3600);
    }

    #[test]
    fn jacobian_matches_central_differences_next_to_empty_cells() {
        let mut rng = ChaCha8Rng::seed_from_u64(16);
        let centres: Vec<_> = (0..50).map(|_| direction(&mut rng)).collect();
        // Large weight spread: many dual points sink inside the hull, their cells vanish.
        let weights: Vec<f64> = (0..50).map(|_| rng.gen_range(0.0..1.5)).collect();
        let d = diagram(&centres, &weights);
        let empty: Vec<u32> = (0..50).filter(|&i| d.cell(i).is_none()).collect();
        assert!(empty.len() >= 5, "only {} empty cells", empty.len());
        // Some non-empty cell has an empty cell among its Voronoi (w = 0) neighbours.
        let voronoi = diagram(&centres, &[0.0; 50]);
        assert!(voronoi
            .delaunay()
            .any(|[i, j]| empty.contains(&i) != empty.contains(&j)));
        assert_eq!(check_against_differences(&centres, &weights), 2500);
    }

    #[test]
    fn edge_weights_are_non_negative() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let centres: Vec<_> = (0..2000).map(|_| direction(&mut rng)).collect();
        let weights: Vec<f64> = (0..2000).map(|_| rng.gen_range(0.0..1e-4)).collect();
        let jacobian = area_jacobian(&diagram(&centres, &weights));
        assert!(jacobian.edges.iter().all(|e| e.2 >= 0.0));
        let positive = jacobian.edges.iter().filter(|e| e.2 > 0.0).count();
        assert!(positive > 5000, "{positive} of {}", jacobian.edges.len());
    }
}
