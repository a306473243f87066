//! Damped Newton on the weights: the step rule that keeps every cell non-empty, and the
//! sparse symmetric solve of each step.
//!
//! The scheme is the one of Kitagawa, Mérigot and Thibert for semi-discrete optimal transport:
//! from weights whose cells all have area at least `eps0`, solve `L p = A - nu` (the Jacobian
//! `dA/dw = L`, a graph Laplacian; one weight held fixed for the gauge), and take the largest
//! `alpha` in 1, 1/2, 1/4, ... (from four times the previous step on, when that was damped)
//! whose diagram keeps every cell at area `eps0` or more and shrinks
//! the residual `|A - nu|` by the factor `1 - alpha / 2` at least. The residual is measured in
//! the Euclidean norm and, as an alternative that also passes, in the norm of the relative
//! errors `(A_i - nu_i) / nu_i`: once the large cells are settled to rounding, the Euclidean
//! norm no longer sees the progress of tiny cells. Each trial is an exact
//! diagram; a trial with an empty cell is simply rejected.

use super::hessian::{area_jacobian, Laplacian};
use super::ordering::nested_dissection;
use super::Step;
use crate::cap::{Cap, RadiusUnit};
use crate::{Diagram, Method};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{ColMut, Conj, Side};
use rayon::prelude::*;

/// Smallest `cos r` (relative to the smallest cap of the gauge) a trial point may give a cap:
/// beyond it the radius, which is within 1e-12 of a quarter circle, no longer carries the
/// weight to useful precision in f64.
pub(crate) const SMALLEST_COSINE: f64 = 1e-12;

/// The largest relative error below which a Newton step that needs damping, or does not
/// reduce the error, ends the iteration.
pub(crate) const ROUNDING_REGIME: f64 = 1e-7;

/// How often a step may be halved before the iteration gives up.
const MAX_HALVINGS: u32 = 40;

/// The first step tried after a damped one is `2^STEP_GROWTH` times it (at most 1): the
/// trials between it and 1 would empty a cell again in all likelihood, and each costs an exact
/// diagram. Any first trial keeps the scheme's guarantees, since every trial is accepted only
/// on its own exact diagram.
const STEP_GROWTH: u32 = 2;

/// The diagram of an iterate's caps, with its cell areas (0 for an empty cell) and the radii.
pub(crate) struct Evaluation {
    pub(crate) diagram: Diagram,
    pub(crate) areas: Vec<f64>,
    /// The radii of the caps, in the representation's unit.
    pub(crate) radii: Vec<f64>,
}

/// How an iterate becomes caps: the centres as given (each normalised by [`Cap`], as a reader
/// of the result will), the gauge, and the unit the radii are written in. Every diagram of
/// the iteration is the diagram of exactly the caps reported, so the reported areas are the
/// iterate's and no rounding separates them.
pub(crate) struct Representation<'a> {
    pub(crate) centres: &'a [[f64; 3]],
    pub(crate) min_radius: f64,
    pub(crate) unit: RadiusUnit,
    pub(crate) method: Method,
}

/// The diagram of the caps of `weights` (any gauge), with its cell areas (0 for an empty
/// cell) and the radii. `None` when the weights spread so far that some cosine falls below
/// [`SMALLEST_COSINE`] of the smallest cap's.
pub(crate) fn evaluate(representation: &Representation, weights: &[f64]) -> Option<Evaluation> {
    let low = weights.iter().copied().fold(f64::INFINITY, f64::min);
    if weights.iter().any(|&w| {
        let cosine = (low - w).exp();
        cosine.is_nan() || cosine < SMALLEST_COSINE
    }) {
        return None;
    }
    let unit = representation.unit;
    let radii: Vec<f64> = radii_in_gauge(weights, representation.min_radius)
        .into_iter()
        .map(|r| match unit {
            RadiusUnit::Degrees => r.to_degrees(),
            RadiusUnit::Kilometres { sphere_radius_km } => r * sphere_radius_km,
            _ => r,
        })
        .collect();
    evaluate_radii(representation, radii)
}

/// The diagram of the caps of these radii (in the representation's unit), with its cell
/// areas; `None` when a radius makes no cap.
pub(crate) fn evaluate_radii(
    representation: &Representation,
    radii: Vec<f64>,
) -> Option<Evaluation> {
    let caps: Vec<Cap> = representation
        .centres
        .par_iter()
        .zip(&radii)
        .map(|(&c, &r)| Cap::from_vector(c, r, representation.unit))
        .collect::<Result<_, _>>()
        .ok()?;
    let diagram = crate::diagram(&caps, representation.method).ok()?;
    let areas = (0..diagram.len() as u32)
        .map(|i| diagram.cell(i).map_or(0.0, |cell| cell.area))
        .collect();
    Some(Evaluation {
        diagram,
        areas,
        radii,
    })
}

/// Radii (radians) for weights in any gauge, in the gauge whose smallest radius is
/// `min_radius`: `cos r_i = cos(min_radius) exp(-(w_i - min w))`. The radius is taken from
/// `1 - cos r_i`, computed without cancellation, so that small radii keep full precision.
pub(crate) fn radii_in_gauge(weights: &[f64], min_radius: f64) -> Vec<f64> {
    let low = weights.iter().copied().fold(f64::INFINITY, f64::min);
    let half_sine = (0.5 * min_radius).sin();
    let cosine = min_radius.cos();
    weights
        .iter()
        .map(|&w| {
            // 1 - cos(r) = (1 - cos(min_radius)) + cos(min_radius) (1 - exp(-(w - low))).
            let one_minus = 2.0 * half_sine * half_sine - cosine * (low - w).exp_m1();
            2.0 * (0.5 * one_minus).sqrt().min(1.0).asin()
        })
        .collect()
}

/// The iterate and its record.
pub(crate) struct Outcome {
    /// The weights with the smallest largest relative error met (gauge: any).
    pub(crate) weights: Vec<f64>,
    /// Their caps' radii (in the representation's unit) and cell areas.
    pub(crate) radii: Vec<f64>,
    pub(crate) areas: Vec<f64>,
    /// That largest relative error.
    pub(crate) max_relative_error: f64,
    pub(crate) iterations: usize,
    pub(crate) history: Vec<Step>,
    /// The diagram of those weights, when it is the last one built (as it is after a
    /// converged iteration); `None` otherwise.
    pub(crate) diagram: Option<Diagram>,
}

/// Largest `|A_i - nu_i| / nu_i`.
pub(crate) fn max_relative_error(areas: &[f64], targets: &[f64]) -> f64 {
    areas
        .iter()
        .zip(targets)
        .map(|(a, t)| (a - t).abs() / t)
        .fold(0.0, f64::max)
}

fn norm(residual: &[f64]) -> f64 {
    residual.iter().map(|r| r * r).sum::<f64>().sqrt()
}

/// The norm of the relative residuals `(A_i - nu_i) / nu_i`.
fn relative_norm(residual: &[f64], targets: &[f64]) -> f64 {
    residual
        .iter()
        .zip(targets)
        .map(|(r, t)| (r / t) * (r / t))
        .sum::<f64>()
        .sqrt()
}

/// Damped Newton from `weights`, whose diagram `start` has every cell non-empty, towards the
/// `targets` (summing to 4 pi), until the largest relative error is at most `tolerance` or
/// `max_iterations` Newton steps were taken.
pub(crate) fn newton(
    representation: &Representation,
    targets: &[f64],
    mut weights: Vec<f64>,
    start: Evaluation,
    tolerance: f64,
    max_iterations: usize,
) -> Outcome {
    let smallest = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let mut current = start;
    let eps0 = 0.5 * smallest(&current.areas).min(smallest(targets));
    let mut residual: Vec<f64> = current
        .areas
        .iter()
        .zip(targets)
        .map(|(a, t)| a - t)
        .collect();
    let mut error = max_relative_error(&current.areas, targets);
    let mut history = vec![Step {
        max_relative_error: error,
        residual_norm: norm(&residual),
        step: 0.0,
        diagrams: 1,
    }];
    let mut best = (
        error,
        weights.clone(),
        current.radii.clone(),
        current.areas.clone(),
    );
    let mut iterations = 0;
    let mut best_is_current = true;
    let points = (0..targets.len() as u32)
        .map(|i| {
            let row = current.diagram.plane(i);
            [row[0], row[1], row[2]]
        })
        .collect();
    let mut solver = NewtonSolver::new(points);
    // Halvings of the first trial of the next step (see `STEP_GROWTH`).
    let mut start_halvings: u32 = 0;
    while error > tolerance && iterations < max_iterations {
        let jacobian = area_jacobian(&current.diagram);
        if at_precision_floor(&jacobian, &residual, targets, tolerance) {
            break;
        }
        let Some(direction) = solver.direction(&jacobian, &balanced(&residual, targets)) else {
            break;
        };
        let before = norm(&residual);
        let before_relative = relative_norm(&residual, targets);
        // Near the solution every step starts full: the stop rule below reads a damped step
        // there as the sign of rounding.
        let mut halvings = if error <= ROUNDING_REGIME {
            0
        } else {
            start_halvings
        };
        let mut diagrams = 0;
        let mut accepted = None;
        while halvings <= MAX_HALVINGS {
            let alpha = 0.5f64.powi(halvings as i32);
            let trial: Vec<f64> = weights
                .iter()
                .zip(&direction)
                .map(|(w, p)| w + alpha * p)
                .collect();
            diagrams += 1;
            if let Some(evaluation) = evaluate(representation, &trial) {
                let trial_residual: Vec<f64> = evaluation
                    .areas
                    .iter()
                    .zip(targets)
                    .map(|(a, t)| a - t)
                    .collect();
                let factor = 1.0 - 0.5 * alpha;
                if smallest(&evaluation.areas) >= eps0
                    && (norm(&trial_residual) <= factor * before
                        || relative_norm(&trial_residual, targets) <= factor * before_relative)
                {
                    accepted = Some((trial, evaluation, trial_residual, alpha));
                    break;
                }
            }
            halvings += 1;
        }
        let Some((trial, evaluation, trial_residual, alpha)) = accepted else {
            break;
        };
        start_halvings = halvings.saturating_sub(STEP_GROWTH);
        iterations += 1;
        super::steps::NEWTON.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        weights = trial;
        current = evaluation;
        residual = trial_residual;
        let before_error = error;
        error = max_relative_error(&current.areas, targets);
        history.push(Step {
            max_relative_error: error,
            residual_norm: norm(&residual),
            step: alpha,
            diagrams,
        });
        best_is_current = error < best.0;
        if best_is_current {
            best = (
                error,
                weights.clone(),
                current.radii.clone(),
                current.areas.clone(),
            );
        }
        // Close to the solution a full Newton step gains digits quadratically; one that has
        // to be damped there, or that gains nothing, is steered by rounding (the floor below).
        if before_error <= ROUNDING_REGIME && (alpha < 1.0 || error >= before_error) {
            break;
        }
    }
    Outcome {
        max_relative_error: best.0,
        weights: best.1,
        radii: best.2,
        areas: best.3,
        iterations,
        history,
        diagram: best_is_current.then_some(current.diagram),
    }
}

/// The residual less its sum, spread over the cells in proportion to their targets.
///
/// `L p = -r` has a solution only for `r` summing to zero, but the rounded areas and targets
/// sum to `4 pi` only to a few ulps. The solve holds the last weight fixed and drops the last
/// row, so whatever does not cancel lands on the last cell: at `1e5` cells it ended 1.3e-9 of
/// its area off, the largest error of the fit (with the sum spread, 9e-12).
fn balanced(residual: &[f64], targets: &[f64]) -> Vec<f64> {
    let sum: f64 = residual.iter().sum();
    let share = sum / targets.iter().sum::<f64>();
    residual
        .iter()
        .zip(targets)
        .map(|(r, t)| r - share * t)
        .collect()
}

/// Whether every cell is within the tolerance or within the precision that f64 weights can
/// resolve: a cosine `t_j = exp(-w_j)` carries its weight only to about one ulp, `2^-52`
/// relative, so cell `i`'s area is only settled to about `2^-52 * 2 dA_i/dw_i` (large for
/// cells between two nearly coincident centres, whose area turns fast with their weights).
/// Newton steps past that point only chase rounding.
fn at_precision_floor(
    jacobian: &Laplacian,
    residual: &[f64],
    targets: &[f64],
    tolerance: f64,
) -> bool {
    const RESOLUTION: f64 = 8.0 * f64::EPSILON;
    residual
        .iter()
        .zip(targets)
        .zip(&jacobian.diagonal)
        .all(|((r, t), d)| r.abs() <= tolerance * t || r.abs() <= RESOLUTION * (d + t))
}

/// Newton directions `p` with `L p = -residual` and `p_{n-1} = 0` (the gauge), by a sparse
/// Cholesky factorisation of `L` without its last row and column, which is positive definite
/// when the graph of non-empty cells is connected and holds every cell. Each factorisation is
/// exact up to rounding; its fill-reducing ordering is a nested dissection of the current
/// graph (`ordering`: an ordering kept from an earlier graph is valid too, but a few flipped
/// edges across its separators multiply the fill), and the symbolic factorisation is kept
/// while the graph stays the same, as it does once the iteration settles.
pub(crate) struct NewtonSolver {
    /// Where each cell's centre is (for the dissection).
    points: Vec<[f64; 3]>,
    /// The last pattern (column pointers and row indices of the lower triangle) and its
    /// symbolic factorisation.
    pattern: Option<(Vec<usize>, Vec<usize>, SymbolicCholesky<usize>)>,
    /// The numeric factor's storage, kept from step to step (it is tens of megabytes at 1e5
    /// cells; a fresh allocation every step pays for mapping it in again).
    factor: Vec<f64>,
}

impl NewtonSolver {
    /// A solver for the diagrams of these unit centres.
    pub(crate) fn new(points: Vec<[f64; 3]>) -> NewtonSolver {
        NewtonSolver {
            points,
            pattern: None,
            factor: Vec::new(),
        }
    }

    /// The direction, or `None` when the factorisation fails (a cell without edges).
    pub(crate) fn direction(&mut self, jacobian: &Laplacian, residual: &[f64]) -> Option<Vec<f64>> {
        let n = residual.len();
        if n < 2 {
            return None;
        }
        let m = n - 1;
        // The lower triangle in compressed columns: column i holds the diagonal, then L's
        // entries (i, j) for j > i, which the edge list gives in this order.
        let mut col_ptr = Vec::with_capacity(m + 1);
        let mut row_idx = Vec::with_capacity(m + jacobian.edges.len());
        let mut values = Vec::with_capacity(m + jacobian.edges.len());
        let mut edges = jacobian.edges.iter().peekable();
        for i in 0..m {
            col_ptr.push(row_idx.len());
            row_idx.push(i);
            values.push(jacobian.diagonal[i]);
            while let Some(&&(a, b, weight)) = edges.peek() {
                if a as usize != i {
                    break;
                }
                edges.next();
                if (b as usize) < m {
                    row_idx.push(b as usize);
                    values.push(-weight);
                }
            }
        }
        col_ptr.push(row_idx.len());
        let reuse = matches!(&self.pattern, Some((c, r, _)) if *c == col_ptr && *r == row_idx);
        if !reuse {
            let (forward, inverse) = nested_dissection(
                m,
                jacobian.edges.iter().map(|e| (e.0 as usize, e.1 as usize)),
                &self.points,
            );
            let structure = SymbolicSparseColMatRef::new_checked(m, m, &col_ptr, None, &row_idx);
            let symbolic = factorize_symbolic_cholesky(
                structure,
                Side::Lower,
                SymmetricOrdering::Custom(PermRef::new_checked(&forward, &inverse, m)),
                Default::default(),
            )
            .ok()?;
            self.pattern = Some((col_ptr, row_idx, symbolic));
        }
        let (col_ptr, row_idx, symbolic) = self.pattern.as_ref()?;
        let structure = SymbolicSparseColMatRef::new_checked(m, m, col_ptr, None, row_idx);
        let matrix = SparseColMatRef::new(structure, &values);
        let par = faer::get_global_parallelism();
        let factor = &mut self.factor;
        factor.clear();
        factor.resize(symbolic.len_val(), 0.0);
        let scratch = symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, par));
        let mut memory = MemBuffer::try_new(scratch).ok()?;
        let stack = MemStack::new(&mut memory);
        let llt = symbolic
            .factorize_numeric_llt(
                factor,
                matrix,
                Side::Lower,
                Default::default(),
                par,
                stack,
                Default::default(),
            )
            .ok()?;
        let mut p: Vec<f64> = residual.iter().map(|r| -r).collect();
        p[m] = 0.0;
        llt.solve_in_place_with_conj(
            Conj::No,
            ColMut::from_slice_mut(&mut p[..m]).as_mat_mut(),
            par,
            stack,
        );
        p.iter().all(|x| x.is_finite()).then_some(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::PI;

    fn direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
        let z: f64 = rng.gen_range(-1.0..1.0);
        let phi: f64 = rng.gen_range(0.0..2.0 * PI);
        let s = (1.0 - z * z).sqrt();
        [s * phi.cos(), s * phi.sin(), z]
    }

    /// The full Newton step from equal radii, and whether its diagram has an empty cell.
    fn full_step_empties_a_cell(representation: &Representation, targets: &[f64]) -> bool {
        let n = targets.len();
        let start = evaluate(representation, &vec![0.0; n]).unwrap();
        let residual: Vec<f64> = start
            .areas
            .iter()
            .zip(targets)
            .map(|(a, t)| a - t)
            .collect();
        let points = representation.centres.to_vec();
        let direction = NewtonSolver::new(points)
            .direction(&area_jacobian(&start.diagram), &residual)
            .unwrap();
        evaluate(representation, &direction).is_some_and(|e| e.areas.contains(&0.0))
    }

    #[test]
    fn a_full_step_that_empties_a_cell_is_rejected_and_the_fit_recovers() {
        let mut emptied = 0;
        let mut grown = 0;
        for (seed, spread) in [(1, 1e3), (2, 1e4), (3, 1e5f64)] {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let n = 400;
            let centres: Vec<[f64; 3]> = (0..n).map(|_| direction(&mut rng)).collect();
            let raw: Vec<f64> = (0..n)
                .map(|_| spread.powf(rng.gen_range(0.0..1.0)))
                .collect();
            let total: f64 = raw.iter().sum();
            let targets: Vec<f64> = raw.iter().map(|t| t * 4.0 * PI / total).collect();
            let representation = Representation {
                centres: &centres,
                min_radius: 0.0,
                unit: RadiusUnit::Radians,
                method: Method::Hull,
            };
            let empties = full_step_empties_a_cell(&representation, &targets);
            let start = evaluate(&representation, &vec![0.0; n]).unwrap();
            let outcome = newton(&representation, &targets, vec![0.0; n], start, 1e-9, 100);
            assert!(
                outcome.max_relative_error <= 1e-9,
                "spread {spread}: {:e}",
                outcome.max_relative_error
            );
            if empties {
                // The first step's full trial was rejected: damped, more than one diagram.
                assert!(outcome.history[1].step < 1.0 && outcome.history[1].diagrams > 1);
                emptied += 1;
            }
            // Every step's trials run from four times the previous step (at most 1; from 1
            // near the solution) down to the step taken, one diagram each.
            let halvings = |step: f64| (-step.log2()).round() as u32;
            for pair in outcome.history[1..].windows(2) {
                let (previous, taken) = (halvings(pair[0].step), halvings(pair[1].step));
                let first = if pair[0].max_relative_error <= ROUNDING_REGIME {
                    0
                } else {
                    previous.saturating_sub(STEP_GROWTH)
                };
                assert_eq!(pair[1].diagrams as u32, taken - first + 1, "{pair:?}");
                grown += usize::from(first > 0);
            }
        }
        assert!(emptied >= 1, "no full step emptied a cell");
        assert!(grown >= 1, "no step started below 1");
    }
}
