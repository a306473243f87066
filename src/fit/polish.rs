//! The last step of a fit: each cap's row chosen among neighbouring f64 values.
//!
//! Newton's iterates are real weights, and each weight reaches the diagram through its cap's
//! f64 row `(c, t)`, rounded on its own. Where two centres are close, one ulp of either
//! cosine `t` moves their shared edge so far that each cell's area changes by more than the
//! tolerance (`papers/fit.md`, the precision floor), and independent rounding leaves such a
//! cell off by up to half that, or more. The polish treats the ulps as what they are,
//! integers.
//!
//! Around the cells outside half the tolerance it solves, by least squares on the linearised
//! areas with each cell's error relative to its target, for the number of ulps by which every
//! nearby cosine should move. It then fixes the difference of each strongly coupled pair to a
//! whole number of ulps and solves again with those differences held: the part of the pair's
//! error that no whole difference removes is carried by the pair's other neighbours, whose
//! areas turn slowly with their weights. Every move is rounded to whole ulps, each moved cap
//! gets a radius whose row has the cosine wanted (or the nearest one its unit reaches), and
//! the exact diagram of the new caps decides: a round is kept only when it lowers the largest
//! relative error.
//!
//! It runs only on an iterate already close to the solution (the iteration's rounding regime):
//! its moves are a few hundred ulps, and the errors it removes are those of rounding.

use super::hessian::{area_jacobian, Laplacian};
use super::newton::{
    evaluate_radii, max_relative_error, Evaluation, Outcome, Representation, ROUNDING_REGIME,
};
use crate::cap::{Cap, RadiusUnit};
use crate::disjoint_sets::DisjointSets;
use nalgebra::{DMatrix, DVector};

/// A cell is worked on when its relative error exceeds this fraction of the tolerance.
const CRITICAL: f64 = 0.5;

/// The cells within this many Delaunay steps of a critical cell may move; up to
/// `MAX_RINGS` where that is not enough (next to close pairs, whose rounding error must be
/// spread over many cells).
const RINGS: usize = 2;
const MAX_RINGS: usize = 4;

/// A pair's difference is held to whole ulps when one ulp of it moves either cell by more
/// than this fraction of the tolerance.
const STRONG: f64 = 0.25;

/// More critical cells than this, or than one in `CRITICAL_SHARE`, and the errors are not the
/// rounding of close pairs (a tolerance below what the diagram's areas resolve, say): the
/// polish leaves the iterate alone.
const MAX_CRITICAL: usize = 1 << 16;
const CRITICAL_SHARE: usize = 8;

/// The largest move, in ulps, a neighbourhood may ask of one cosine (a bound that keeps the
/// integer arithmetic far from overflow; the moves the polish needs are a few hundred).
const MAX_MOVE: f64 = (1u64 << 40) as f64;

/// Reweighted least-squares steps towards the smallest largest error of a neighbourhood.
const LAWSON_STEPS: usize = 8;

/// Passes over the cells still critical (by the linearised areas) within one round.
const PASSES: usize = 3;

/// Rounds of moves, each checked on its exact diagram.
const MAX_ROUNDS: usize = 4;

/// Polish the best iterate of a Newton iteration (see the module documentation); the result
/// has a largest relative error no larger than `outcome`'s.
pub(crate) fn polish(
    representation: &Representation,
    targets: &[f64],
    tolerance: f64,
    mut outcome: Outcome,
) -> Outcome {
    if outcome.max_relative_error <= tolerance || outcome.max_relative_error > ROUNDING_REGIME {
        return outcome;
    }
    let radii = std::mem::take(&mut outcome.radii);
    let areas = std::mem::take(&mut outcome.areas);
    let mut evaluation = match outcome.diagram.take() {
        Some(diagram) => Evaluation {
            diagram,
            areas,
            radii,
        },
        None => match evaluate_radii(representation, radii.clone()) {
            Some(evaluation) => evaluation,
            None => {
                (outcome.radii, outcome.areas) = (radii, areas);
                return outcome;
            }
        },
    };
    for _ in 0..MAX_ROUNDS {
        if outcome.max_relative_error <= tolerance {
            break;
        }
        let Some(moves) = plan_moves(targets, tolerance, &evaluation) else {
            break;
        };
        let (radii, weights) = apply(representation, &evaluation, &outcome.weights, &moves);
        let Some(trial) = evaluate_radii(representation, radii) else {
            break;
        };
        let error = max_relative_error(&trial.areas, targets);
        let better = error < outcome.max_relative_error;
        if !better || trial.areas.iter().any(|&a| a <= 0.0) {
            break;
        }
        outcome.max_relative_error = error;
        outcome.weights = weights;
        evaluation = trial;
    }
    outcome.radii = evaluation.radii;
    outcome.areas = evaluation.areas;
    outcome.diagram = Some(evaluation.diagram);
    outcome
}

/// The whole-ulp moves of the cosines for one round, as `(cap, ulps down)`; `None` when there
/// is nothing to do or too much.
///
/// The critical cells are taken worst first. Each gets the moves of its own neighbourhood,
/// solved against the residual that the linearised areas predict after the moves already
/// planned, so later neighbourhoods see, and may correct, what earlier ones did to their
/// cells.
fn plan_moves(targets: &[f64], tolerance: f64, evaluation: &Evaluation) -> Option<Vec<(u32, i64)>> {
    let n = targets.len();
    let mut residual: Vec<f64> = evaluation
        .areas
        .iter()
        .zip(targets)
        .map(|(a, t)| a - t)
        .collect();
    let critical_at = |residual: &[f64], i: u32| {
        residual[i as usize].abs() > CRITICAL * tolerance * targets[i as usize]
    };
    let mut critical: Vec<u32> = (0..n as u32)
        .filter(|&i| critical_at(&residual, i))
        .collect();
    if critical.is_empty() || critical.len() > MAX_CRITICAL.min(n / CRITICAL_SHARE + 16) {
        return None;
    }
    let relative = |residual: &[f64], i: u32| residual[i as usize].abs() / targets[i as usize];
    critical.sort_by(|&a, &b| relative(&residual, b).total_cmp(&relative(&residual, a)));
    let diagram = &evaluation.diagram;
    let coupling = Coupling::new(&area_jacobian(diagram), n);
    // One ulp down of cosine `t` raises the weight `-log t` by `ulp / t`.
    let ulp_weight: Vec<f64> = (0..n as u32)
        .map(|i| {
            let t = diagram.plane(i)[3];
            (t - t.next_down()) / t
        })
        .collect();
    // The gauge's cap keeps its radius, and so do point caps (their cosine cannot rise).
    let smallest = evaluation
        .radii
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let movable = |i: u32| {
        evaluation.radii[i as usize] > smallest
            && evaluation.areas[i as usize] > 0.0
            && diagram.plane(i)[3] < 1.0
    };
    let problem = Neighbourhoods {
        coupling: &coupling,
        targets,
        ulp_weight: &ulp_weight,
        tolerance,
    };
    let mut planned = vec![0i64; n];
    let mut reached_yet = vec![false; n];
    for pass in 0..PASSES {
        if pass > 0 {
            critical.retain(|&i| critical_at(&residual, i));
            critical.sort_by(|&a, &b| relative(&residual, b).total_cmp(&relative(&residual, a)));
        }
        for &i in &critical {
            if !critical_at(&residual, i) {
                continue;
            }
            // The cells within `rings` Delaunay steps of `i`, from `RINGS` up to `MAX_RINGS` while
            // the neighbourhood cannot bring its cells within the tolerance.
            let mut chosen: Option<(f64, Vec<(u32, i64)>)> = None;
            // Cells outside the tolerance get the wider neighbourhoods and the reweighting.
            let thorough = relative(&residual, i) > tolerance;
            for rings in RINGS..=MAX_RINGS {
                let mut reached = vec![i];
                reached_yet[i as usize] = true;
                let mut first = 0;
                for _ in 0..rings {
                    let last = reached.len();
                    for k in first..last {
                        for &j in diagram.neighbors(reached[k]) {
                            if !reached_yet[j as usize] {
                                reached_yet[j as usize] = true;
                                reached.push(j);
                            }
                        }
                    }
                    first = last;
                }
                for &k in &reached {
                    reached_yet[k as usize] = false;
                }
                let mut cells: Vec<u32> = reached.into_iter().filter(|&k| movable(k)).collect();
                cells.sort_unstable();
                let solution = problem
                    .solve(&cells, &residual, thorough)
                    .unwrap_or_default();
                if let Some(found) = solution.found {
                    if chosen.as_ref().is_none_or(|c| found.0 < c.0) {
                        chosen = Some(found);
                    }
                }
                // Only a coupled pair's error needs a wider neighbourhood.
                if !(solution.coupled && thorough)
                    || chosen.as_ref().is_some_and(|c| c.0 <= CRITICAL * tolerance)
                {
                    break;
                }
            }
            for (k, ulps) in chosen.map(|c| c.1).unwrap_or_default() {
                if ulps == 0 {
                    continue;
                }
                planned[k as usize] += ulps;
                let change = ulps as f64 * ulp_weight[k as usize];
                residual[k as usize] += coupling.diagonal[k as usize] * change;
                for &(j, weight) in coupling.of(k) {
                    residual[j as usize] -= weight * change;
                }
            }
        }
    }
    let moves: Vec<(u32, i64)> = (0..n as u32)
        .zip(planned)
        .filter(|&(_, ulps)| ulps != 0)
        .collect();
    (!moves.is_empty()).then_some(moves)
}

/// The caps' radii and weights after the moves. A cap whose cosine cannot be met, or whose
/// radius would fall below the gauge's (the smallest), stays as it is: the exact diagram of the
/// round judges the moves together anyway.
fn apply(
    representation: &Representation,
    evaluation: &Evaluation,
    weights: &[f64],
    moves: &[(u32, i64)],
) -> (Vec<f64>, Vec<f64>) {
    let mut radii = evaluation.radii.clone();
    let mut weights = weights.to_vec();
    let smallest = radii.iter().copied().fold(f64::INFINITY, f64::min);
    for &(i, ulps) in moves {
        let i = i as usize;
        let before = evaluation.diagram.plane(i as u32)[3];
        let Some(bits) = before.to_bits().checked_add_signed(-ulps) else {
            continue;
        };
        let wanted = f64::from_bits(bits);
        if !(wanted > 0.0 && wanted < 1.0) {
            continue;
        }
        let unit = representation.unit;
        let Some((radius, reached)) =
            radius_for_cosine(representation.centres[i], radii[i], unit, wanted)
        else {
            continue;
        };
        if radius > smallest {
            radii[i] = radius;
            weights[i] -= ((reached - before) / before).ln_1p();
        }
    }
    (radii, weights)
}

/// A radius near `radius` whose cap about `centre` has the row cosine `wanted`, or the nearest
/// one reached, with that cosine. The cosine falls as the radius grows (up to rounding), so
/// the search brackets `wanted` by doubling steps in the radius's bits, then bisects.
fn radius_for_cosine(
    centre: [f64; 3],
    radius: f64,
    unit: RadiusUnit,
    wanted: f64,
) -> Option<(f64, f64)> {
    let cosine = |bits: u64| -> Option<f64> {
        Cap::from_vector(centre, f64::from_bits(bits), unit)
            .ok()
            .map(|cap| cap.plane()[3])
    };
    let start = radius.to_bits();
    let here = cosine(start)?;
    if here == wanted {
        return Some((radius, here));
    }
    // `near` is on the side of `wanted` where the cosine is still on `here`'s side; `far` past it.
    let grow = wanted < here;
    let past = |value: f64| {
        if grow {
            value <= wanted
        } else {
            value >= wanted
        }
    };
    let mut near = start;
    let mut stride: u64 = 1;
    let far = loop {
        let candidate = if grow {
            near.checked_add(stride)?
        } else {
            near.checked_sub(stride)?
        };
        let value = cosine(candidate)?;
        if past(value) {
            break candidate;
        }
        near = candidate;
        stride = stride.checked_mul(2)?;
    };
    let (mut near, mut far) = (near, far);
    while near.abs_diff(far) > 1 {
        let middle = near.min(far) + near.abs_diff(far) / 2;
        let value = cosine(middle)?;
        if past(value) {
            far = middle;
        } else {
            near = middle;
        }
    }
    let (at_near, at_far) = (cosine(near)?, cosine(far)?);
    if (at_far - wanted).abs() <= (at_near - wanted).abs() {
        Some((f64::from_bits(far), at_far))
    } else {
        Some((f64::from_bits(near), at_near))
    }
}

/// The Jacobian's edge weights `L_ij` per cell, in compressed rows.
struct Coupling {
    offsets: Vec<usize>,
    entries: Vec<(u32, f64)>,
    diagonal: Vec<f64>,
}

impl Coupling {
    fn new(jacobian: &Laplacian, n: usize) -> Coupling {
        let mut counts = vec![0usize; n + 1];
        for &(i, j, _) in &jacobian.edges {
            counts[i as usize + 1] += 1;
            counts[j as usize + 1] += 1;
        }
        for k in 0..n {
            counts[k + 1] += counts[k];
        }
        let offsets = counts.clone();
        let mut fill = counts;
        let mut entries = vec![(0u32, 0.0); offsets[n]];
        for &(i, j, weight) in &jacobian.edges {
            entries[fill[i as usize]] = (j, weight);
            fill[i as usize] += 1;
            entries[fill[j as usize]] = (i, weight);
            fill[j as usize] += 1;
        }
        Coupling {
            offsets,
            entries,
            diagonal: jacobian.diagonal.clone(),
        }
    }

    fn of(&self, i: u32) -> &[(u32, f64)] {
        &self.entries[self.offsets[i as usize]..self.offsets[i as usize + 1]]
    }
}

/// The moves found for one neighbourhood, with the largest relative error they predict, if
/// they improve on it; and whether it holds a strongly coupled pair.
#[derive(Default)]
struct Solution {
    found: Option<(f64, Vec<(u32, i64)>)>,
    coupled: bool,
}

/// What each neighbourhood is solved from.
struct Neighbourhoods<'a> {
    coupling: &'a Coupling,
    targets: &'a [f64],
    ulp_weight: &'a [f64],
    tolerance: f64,
}

impl Neighbourhoods<'_> {
    /// Whole-ulp moves for the moving `cells` (sorted), with the minimax search next to
    /// coupled pairs when `thorough`, that lower the predicted relative errors
    /// of the cells they touch (in the sum of squares, without raising the largest), with the
    /// largest predicted (see [`Solution`]); `None` when the linear algebra fails.
    fn solve(&self, cells: &[u32], residual: &[f64], thorough: bool) -> Option<Solution> {
        if cells.is_empty() {
            return None;
        }
        // The equations: every cell whose area a moving cell changes.
        let mut equations: Vec<u32> = cells.to_vec();
        for &k in cells {
            equations.extend(self.coupling.of(k).iter().map(|&(j, _)| j));
        }
        equations.sort_unstable();
        equations.dedup();
        let row_of = |i: u32| equations.binary_search(&i).ok();
        // Column k: the change of each cell's relative error when cosine k moves one ulp down.
        let mut matrix = DMatrix::<f64>::zeros(equations.len(), cells.len());
        for (column, &k) in cells.iter().enumerate() {
            let dw = self.ulp_weight[k as usize];
            let own = row_of(k)?;
            matrix[(own, column)] =
                self.coupling.diagonal[k as usize] * dw / self.targets[k as usize];
            for &(j, weight) in self.coupling.of(k) {
                let row = row_of(j)?;
                matrix[(row, column)] -= weight * dw / self.targets[j as usize];
            }
        }
        let errors = DVector::from_iterator(
            equations.len(),
            equations
                .iter()
                .map(|&i| residual[i as usize] / self.targets[i as usize]),
        );
        let before = errors.amax();
        let real = least_squares(&matrix, &(-&errors))?;
        // Pairs whose difference must be a whole number of ulps: one ulp of it moves a cell
        // by a good part of the tolerance.
        let index_of = |i: u32| cells.binary_search(&i).ok();
        let mut pairs = DisjointSets::new(cells.len());
        for (a, &i) in cells.iter().enumerate() {
            for &(j, weight) in self.coupling.of(i) {
                let Some(b) = index_of(j) else { continue };
                let step = weight * self.ulp_weight[i as usize].max(self.ulp_weight[j as usize]);
                let smaller = self.targets[i as usize].min(self.targets[j as usize]);
                if step > STRONG * self.tolerance * smaller {
                    pairs.join(a as u32, b as u32);
                }
            }
        }
        // Each cell's whole-ulp offset from its coupled set's representative.
        let root: Vec<usize> = (0..cells.len())
            .map(|a| pairs.find(a as u32) as usize)
            .collect();
        let mut offsets: Vec<i64> = (0..cells.len())
            .map(|a| whole(real[a] - real[root[a]]))
            .collect();
        let coupled = (0..cells.len()).any(|a| root[a] != a);
        let mut best = self.held(&matrix, &errors, &root, &offsets, false)?;
        // Try each coupled cell one ulp either way of its rounded offset.
        for a in 0..cells.len() {
            if root[a] == a {
                continue;
            }
            for change in [-1, 1] {
                offsets[a] += change;
                match self.held(&matrix, &errors, &root, &offsets, false) {
                    Some(candidate) if candidate.0 < best.0 => {
                        best = candidate;
                        break;
                    }
                    _ => offsets[a] -= change,
                }
            }
        }
        if coupled && thorough && best.0 > CRITICAL * self.tolerance {
            if let Some(candidate) = self.held(&matrix, &errors, &root, &offsets, true) {
                if candidate.0 < best.0 {
                    best = candidate;
                }
            }
        }
        let (after, ulps) = best;
        let moved = DVector::from_iterator(ulps.len(), ulps.iter().map(|&u| u as f64));
        let improved =
            after < before || (&errors + &matrix * moved).norm_squared() < errors.norm_squared();
        Some(Solution {
            found: (after <= before && improved)
                .then(|| (after, cells.iter().copied().zip(ulps).collect())),
            coupled,
        })
    }

    /// The whole-ulp moves with each coupled set's offsets held (`root[a]` is cell `a`'s
    /// set, `offsets[a]` its difference from the set's root), and the largest relative error
    /// they predict; towards the smallest largest error with `minimax`, by least squares
    /// otherwise.
    fn held(
        &self,
        matrix: &DMatrix<f64>,
        errors: &DVector<f64>,
        root: &[usize],
        offsets: &[i64],
        minimax: bool,
    ) -> Option<(f64, Vec<i64>)> {
        let roots: Vec<usize> = (0..root.len()).filter(|&a| root[a] == a).collect();
        let column: Vec<usize> = root
            .iter()
            .map(|r| roots.binary_search(r).ok())
            .collect::<Option<_>>()?;
        let mut reduced = DMatrix::<f64>::zeros(matrix.nrows(), roots.len());
        let mut shifted = -errors;
        for a in 0..root.len() {
            for row in 0..matrix.nrows() {
                reduced[(row, column[a])] += matrix[(row, a)];
                shifted[row] -= matrix[(row, a)] * offsets[a] as f64;
            }
        }
        let rounded = |shares: &DVector<f64>| {
            let ulps: Vec<i64> = (0..root.len())
                .map(|a| whole(shares[column[a]]) + offsets[a])
                .collect();
            let moved = DVector::from_iterator(ulps.len(), ulps.iter().map(|&u| u as f64));
            ((errors + matrix * moved).amax(), ulps)
        };
        let mut weights = DVector::<f64>::from_element(matrix.nrows(), 1.0);
        let mut best = rounded(&least_squares(&reduced, &shifted)?);
        // Where least squares leaves a cell critical, Lawson's reweighting moves the solution
        // towards the smallest largest error: each equation's weight is multiplied by its
        // error, so the errors level out.
        let steps = if minimax { LAWSON_STEPS } else { 0 };
        for _ in 0..steps {
            if best.0 <= CRITICAL * self.tolerance {
                break;
            }
            let shares = least_squares(
                &DMatrix::from_fn(reduced.nrows(), reduced.ncols(), |r, c| {
                    reduced[(r, c)] * weights[r].sqrt()
                }),
                &DVector::from_fn(shifted.len(), |r, _| shifted[r] * weights[r].sqrt()),
            )?;
            let left = &reduced * &shares - &shifted;
            let candidate = rounded(&shares);
            if candidate.0 < best.0 {
                best = candidate;
            }
            for r in 0..weights.len() {
                weights[r] *= left[r].abs().max(1e-6 * left.amax());
            }
            let total = weights.sum();
            if !(total > 0.0 && total.is_finite()) {
                break;
            }
            weights /= total;
        }
        Some(best)
    }
}

/// `x` rounded to whole ulps, within `MAX_MOVE`.
fn whole(x: f64) -> i64 {
    x.clamp(-MAX_MOVE, MAX_MOVE).round() as i64
}

/// The least-squares solution of `matrix x = rhs`, from the normal equations (the columns are
/// few and, once strongly coupled pairs are held together, far from dependent), or from the
/// singular value decomposition (the smallest solution) when their Cholesky factorisation
/// fails.
fn least_squares(matrix: &DMatrix<f64>, rhs: &DVector<f64>) -> Option<DVector<f64>> {
    let normal = matrix.tr_mul(matrix);
    let x = match normal.cholesky() {
        Some(factor) => factor.solve(&matrix.tr_mul(rhs)),
        None => {
            let svd = matrix.clone().svd(true, true);
            let largest = svd.singular_values.amax();
            if largest.is_nan() || largest <= 0.0 {
                return None;
            }
            svd.solve(rhs, 1e-12 * largest).ok()?
        }
    };
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
        let z: f64 = rng.gen_range(-1.0..1.0);
        let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        let s = (1.0 - z * z).sqrt();
        [s * phi.cos(), s * phi.sin(), z]
    }

    #[test]
    fn areas_next_to_a_close_pair_follow_the_linear_model_ulp_by_ulp() {
        // A pair 1e-5 rad apart among 2000 centres: one ulp of either cosine moves the pair's
        // edge by about 1e-10 of the cells' areas, the scale at which the polish works. The
        // diagram's areas must follow the Jacobian's prediction there, ulp by ulp.
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        let mut centres: Vec<[f64; 3]> = (0..2000).map(|_| direction(&mut rng)).collect();
        let (c, d) = (centres[0], direction(&mut rng));
        let offset = [0, 1, 2].map(|a| d[a] - (d[0] * c[0] + d[1] * c[1] + d[2] * c[2]) * c[a]);
        let size = offset.iter().map(|x| x * x).sum::<f64>().sqrt();
        centres.push([0, 1, 2].map(|a| c[a] + 1e-5 * offset[a] / size));
        let n = centres.len();
        let representation = Representation {
            centres: &centres,
            min_radius: 0.0,
            unit: RadiusUnit::Radians,
            method: crate::Method::Clip,
        };
        let radii = vec![0.01; n];
        let base = evaluate_radii(&representation, radii.clone()).unwrap();
        let coupling = Coupling::new(&area_jacobian(&base.diagram), n);
        let partner = (n - 1) as u32;
        let strong = coupling.of(0).iter().find(|e| e.0 == partner).unwrap().1;
        assert!(strong > 1000.0, "the pair's edge weight is {strong}");
        let normal = coupling.of(0).iter().find(|e| e.0 != partner).unwrap().0;
        for k in [0, partner, normal] {
            for ulps in [1i64, 2, 5] {
                let t = base.diagram.plane(k)[3];
                let wanted = f64::from_bits(t.to_bits() - ulps as u64);
                let k = k as usize;
                let (radius, reached) =
                    radius_for_cosine(centres[k], radii[k], RadiusUnit::Radians, wanted).unwrap();
                assert_eq!(reached, wanted);
                let mut moved = radii.clone();
                moved[k] = radius;
                let after = evaluate_radii(&representation, moved).unwrap();
                let dw = ulps as f64 * (t - t.next_down()) / t;
                let own = coupling.diagonal[k] * dw;
                let mut cells = vec![(k as u32, own)];
                cells.extend(coupling.of(k as u32).iter().map(|&(j, l)| (j, -l * dw)));
                for (i, predicted) in cells {
                    let actual = after.areas[i as usize] - base.areas[i as usize];
                    assert!(
                        (actual - predicted).abs() <= 0.02 * own,
                        "cap {k} down {ulps} ulps: cell {i} moved {actual:e}, predicted {predicted:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn radii_are_found_for_cosines_whole_ulps_away() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let units = [
            (RadiusUnit::Degrees, 180.0 / std::f64::consts::PI),
            (RadiusUnit::Radians, 1.0),
            (
                RadiusUnit::Kilometres {
                    sphere_radius_km: 6371.0088,
                },
                6371.0088,
            ),
        ];
        let mut checked = 0;
        for _ in 0..300 {
            // Centres off the unit sphere too: the row's cosine is corrected for `|c|`.
            let centre = [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0f64));
            let (unit, per_radian) = units[rng.gen_range(0..units.len())];
            // Up to 0.3 rad: there an ulp of the radius moves the cosine by less than an ulp
            // of it, so every cosine nearby is met (beyond, in km, not all are).
            let radius = 10f64.powf(rng.gen_range(-6.0..-0.5)) * per_radian;
            let Ok(cap) = Cap::from_vector(centre, radius, unit) else {
                continue;
            };
            let here = cap.plane()[3];
            let ulps: i64 = rng.gen_range(-300..=300);
            let wanted = f64::from_bits(here.to_bits().wrapping_add_signed(ulps));
            let (found, reached) = radius_for_cosine(centre, radius, unit, wanted).unwrap();
            let rebuilt = Cap::from_vector(centre, found, unit).unwrap().plane()[3];
            assert_eq!(rebuilt, reached, "the cosine reported is the row's");
            assert_eq!(
                reached, wanted,
                "radius {radius} ({unit:?}): {ulps} ulps from {here} not met"
            );
            checked += 1;
        }
        assert!(checked > 250);
    }
}
