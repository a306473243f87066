//! Damped Newton on the weights: the step rule that keeps every cell non-empty, and the
//! sparse symmetric solve of each step.
//!
//! The scheme is the one of Kitagawa, Mérigot and Thibert for semi-discrete optimal transport:
//! from weights whose cells all have area at least `eps0`, solve `L p = A - nu` (the Jacobian
//! `dA/dw = L`, a graph Laplacian; one weight held fixed for the gauge), and take the largest
//! `alpha` in 1, 1/2, 1/4, ... whose diagram keeps every cell at area `eps0` or more and shrinks
//! the residual `|A - nu|` by the factor `1 - alpha / 2` at least. The residual is measured in
//! the Euclidean norm and, as an alternative that also passes, in the norm of the relative
//! errors `(A_i - nu_i) / nu_i`: once the large cells are settled to rounding, the Euclidean
//! norm no longer sees the progress of tiny cells. Each trial is an exact
//! diagram; a trial with an empty cell is simply rejected.

use super::hessian::{area_jacobian, Laplacian};
use super::Step;
use crate::planes::Planes;
use crate::{diagram_of_planes, Diagram, Method};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{ColMut, Side};

/// Smallest `cos r` (relative to the smallest cap of the gauge) a trial point may give a cap:
/// beyond it the radius, which is within 1e-12 of a quarter circle, no longer carries the
/// weight to useful precision in f64.
pub(crate) const SMALLEST_COSINE: f64 = 1e-12;

/// How often a step may be halved before the iteration gives up.
const MAX_HALVINGS: u32 = 40;

/// The diagram of the centres under `weights`, with its cell areas (0 for an empty cell).
pub(crate) struct Evaluation {
    pub(crate) diagram: Diagram,
    pub(crate) areas: Vec<f64>,
}

/// Build the diagram of unit `centres` with weights `w` (any gauge): the rows are
/// `(c_i, exp(-(w_i - min w)))`. `None` when the weights spread so far that some cosine falls
/// below [`SMALLEST_COSINE`].
pub(crate) fn evaluate(
    centres: &[[f64; 3]],
    weights: &[f64],
    method: Method,
) -> Option<Evaluation> {
    let low = weights.iter().copied().fold(f64::INFINITY, f64::min);
    let mut rows = Vec::with_capacity(centres.len());
    for (c, &w) in centres.iter().zip(weights) {
        let t = (low - w).exp();
        if t.is_nan() || t < SMALLEST_COSINE {
            return None;
        }
        rows.push([c[0], c[1], c[2], t]);
    }
    let diagram = diagram_of_planes(Planes::from_rows(rows), method);
    let areas = (0..diagram.len() as u32)
        .map(|i| diagram.cell(i).map_or(0.0, |cell| cell.area))
        .collect();
    Some(Evaluation { diagram, areas })
}

/// The iterate and its record.
pub(crate) struct Outcome {
    /// The weights with the smallest largest relative error met (gauge: any).
    pub(crate) weights: Vec<f64>,
    pub(crate) iterations: usize,
    pub(crate) history: Vec<Step>,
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
    centres: &[[f64; 3]],
    targets: &[f64],
    mut weights: Vec<f64>,
    start: Evaluation,
    tolerance: f64,
    max_iterations: usize,
    method: Method,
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
    let mut best = (error, weights.clone());
    let mut iterations = 0;
    let mut solver = NewtonSolver::default();
    while error > tolerance && iterations < max_iterations {
        let jacobian = area_jacobian(&current.diagram);
        if at_precision_floor(&jacobian, &residual, targets, tolerance) {
            break;
        }
        let Some(direction) = solver.direction(&jacobian, &residual) else {
            break;
        };
        let before = norm(&residual);
        let before_relative = relative_norm(&residual, targets);
        let mut alpha = 1.0;
        let mut diagrams = 0;
        let mut accepted = None;
        for _ in 0..=MAX_HALVINGS {
            let trial: Vec<f64> = weights
                .iter()
                .zip(&direction)
                .map(|(w, p)| w + alpha * p)
                .collect();
            diagrams += 1;
            if let Some(evaluation) = evaluate(centres, &trial, method) {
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
                    accepted = Some((trial, evaluation, trial_residual));
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some((trial, evaluation, trial_residual)) = accepted else {
            break;
        };
        iterations += 1;
        super::steps::NEWTON.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        weights = trial;
        current = evaluation;
        residual = trial_residual;
        error = max_relative_error(&current.areas, targets);
        history.push(Step {
            max_relative_error: error,
            residual_norm: norm(&residual),
            step: alpha,
            diagrams,
        });
        if error < best.0 {
            best = (error, weights.clone());
        }
    }
    Outcome {
        weights: best.1,
        iterations,
        history,
    }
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
/// when the graph of non-empty cells is connected and holds every cell. The fill-reducing
/// ordering and symbolic factorisation (the larger part of the cost) are kept while the
/// Delaunay graph stays the same, as it does once the iteration settles.
#[derive(Default)]
pub(crate) struct NewtonSolver {
    pattern: Option<(Vec<usize>, Vec<usize>, SymbolicLlt<usize>)>,
}

impl NewtonSolver {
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
            let structure =
                SymbolicSparseColMat::new_checked(m, m, col_ptr.clone(), None, row_idx.clone());
            let symbolic = SymbolicLlt::try_new(structure.as_ref(), Side::Lower).ok()?;
            self.pattern = Some((col_ptr, row_idx, symbolic));
        }
        let (col_ptr, row_idx, symbolic) = self.pattern.as_ref()?;
        let structure =
            SymbolicSparseColMat::new_checked(m, m, col_ptr.clone(), None, row_idx.clone());
        let matrix = SparseColMatRef::new(structure.as_ref(), &values);
        let llt = Llt::try_new_with_symbolic(symbolic.clone(), matrix, Side::Lower).ok()?;
        let mut p: Vec<f64> = residual.iter().map(|r| -r).collect();
        p[m] = 0.0;
        llt.solve_in_place(ColMut::from_slice_mut(&mut p[..m]));
        p.iter().all(|x| x.is_finite()).then_some(p)
    }
}
