//! The inverse problem: the radii that give every cell a prescribed area (semi-discrete
//! optimal transport from the uniform measure on the sphere to the centres), and centroidal
//! diagrams with prescribed areas.
//!
//! [`fit_radii`] works on the weights `w_i = -log cos r_i`: adding one constant to every weight
//! scales every dual point `P_i* = e^{w_i} c_i` by one factor and leaves the diagram as it is
//! (a gauge), so the radii are reported in the gauge whose smallest radius is
//! [`FitOptions::min_radius`]. Every iterate is an exact diagram (`newton`); the Jacobian of
//! the areas is read off it in O(n) (`hessian`); the last iterate's rows are chosen together,
//! whole ulps at a time, where rounding each on its own would leave cells outside the
//! tolerance (`polish`); [`relax`] alternates Lloyd steps with the fit. `papers/fit.md`
//! derives the Jacobian and states what is and is not guaranteed.

mod hessian;
mod newton;
mod ordering;
mod polish;
mod relax;

/// Steps taken so far by the fits of this process, for a progress display to poll from
/// another thread (the command line's bars); nothing in the library reads them.
pub(crate) mod steps {
    use std::sync::atomic::AtomicU64;

    /// Newton steps accepted, over all fits.
    pub static NEWTON: AtomicU64 = AtomicU64::new(0);
    /// Lloyd steps finished, over all relaxations.
    pub static LLOYD: AtomicU64 = AtomicU64::new(0);
}

pub use relax::{relax, LloydStep, RelaxOptions, Relaxed};

use crate::cap::{normalise, RadiusUnit};
use crate::predicates::{orient4, Sign};
use crate::Method;
use newton::{evaluate, Evaluation, Representation, SMALLEST_COSINE};
use std::f64::consts::{FRAC_PI_2, PI};

/// How [`fit_radii`] iterates and which gauge it reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// Stop when every cell's area is within this relative error of its target.
    pub tolerance: f64,
    /// The most Newton steps taken.
    pub max_iterations: usize,
    /// The smallest reported radius, in radians, in `[0, pi/2)`: it fixes the gauge.
    pub min_radius: f64,
    /// The algorithm that builds each diagram.
    pub method: Method,
    /// The unit of [`Fit::radii`]. The caps of every iterate are built from the radii in this
    /// unit by [`Cap::from_vector`](crate::Cap::from_vector), so that the reported areas are exactly those of the
    /// diagram a reader of the radii (in this unit) builds; see `papers/fit.md`.
    pub radius_unit: RadiusUnit,
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            tolerance: 1e-9,
            max_iterations: 50,
            min_radius: 0.0,
            method: Method::Hull,
            radius_unit: RadiusUnit::Radians,
        }
    }
}

/// One Newton iterate of a fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Largest `|area_i - target_i| / target_i` after the step.
    pub max_relative_error: f64,
    /// Euclidean norm of `area - target` (steradians) after the step.
    pub residual_norm: f64,
    /// The damping factor taken (1 for a full Newton step; 0 for the starting point).
    pub step: f64,
    /// Diagrams built for the step (the trials of the backtracking).
    pub diagrams: usize,
}

/// Radii found by [`fit_radii`], with the areas they give.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Radius of cap `i` in [`FitOptions::radius_unit`], below a quarter circle; the smallest
    /// is [`FitOptions::min_radius`] (which is in radians).
    pub radii: Vec<f64>,
    /// Area of cell `i` (steradians) in the diagram of the caps with these radii.
    pub areas: Vec<f64>,
    /// The targets scaled to sum to 4 pi (steradians).
    pub targets: Vec<f64>,
    /// Newton steps taken.
    pub iterations: usize,
    /// Largest `|areas[i] - targets[i]| / targets[i]`.
    pub max_relative_error: f64,
    /// The starting point, then one entry per Newton step (the rounding polish that may
    /// follow the last step, `papers/fit.md`, is not recorded here; it only ever lowers
    /// `max_relative_error`).
    pub history: Vec<Step>,
}

/// Why [`fit_radii`] or [`relax`] gave no radii meeting the tolerance. All but `NotConverged`
/// are decided before any iteration; row numbers are 0-based positions in the input slices.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The centre slice is empty.
    #[error("no centres")]
    NoCentres,
    /// The slices differ in length.
    #[error("{centres} centres but {targets} targets")]
    LengthMismatch {
        /// Number of centres.
        centres: usize,
        /// Number of targets.
        targets: usize,
    },
    /// A centre has a NaN or infinite component.
    #[error("centre {row}: component {component} is not a finite number ({value})")]
    CentreNotFinite {
        /// The centre's position.
        row: usize,
        /// Which component (0, 1, 2).
        component: usize,
        /// Its value.
        value: f64,
    },
    /// A centre is the zero vector.
    #[error("centre {row} is the zero vector")]
    ZeroCentre {
        /// The centre's position.
        row: usize,
    },
    /// A target is NaN or infinite.
    #[error("target {row} is not a finite number ({value})")]
    TargetNotFinite {
        /// The target's position.
        row: usize,
        /// Its value.
        value: f64,
    },
    /// A target is zero or negative.
    #[error("target {row} is {value}: targets must be positive")]
    TargetNotPositive {
        /// The target's position.
        row: usize,
        /// Its value.
        value: f64,
    },
    /// A target is half the sphere or more once scaled: no cell is that large.
    #[error(
        "target {row} is {area} sr once the targets are scaled to sum to 4 pi: a cell is less \
         than a hemisphere (2 pi sr), so no radii reach it"
    )]
    TargetTooLarge {
        /// The target's position.
        row: usize,
        /// The scaled target (steradians).
        area: f64,
    },
    /// The same point, or two points so close that rounding their unit vectors to f64 leaves
    /// one without a cell even with equal radii.
    #[error("centres {first} and {repeat} are the same point (to within rounding)")]
    DuplicateCentres {
        /// The earlier centre.
        first: usize,
        /// The later centre.
        repeat: usize,
    },
    /// The centres lie in one closed hemisphere (always so for fewer than four).
    #[error(
        "the centres lie in one closed hemisphere: some cell would have to cover the \
         opposite pole region, and the areas cannot be prescribed"
    )]
    Hemisphere,
    /// An option is out of range (the message says which).
    #[error("{0}")]
    BadOption(String),
    /// The iteration ended without meeting the tolerance: out of steps, no acceptable step,
    /// or every remaining error within the precision of f64 weights.
    #[error(
        "not converged after {} Newton steps: largest relative area error {}",
        .best.iterations, .best.max_relative_error
    )]
    NotConverged {
        /// The best radii found, their areas and record.
        best: Box<Fit>,
    },
}

/// The radii that give cell `i` of the diagram of caps `(centres[i], radii[i])` the area
/// `targets[i] * 4 pi / sum(targets)`, to within `options.tolerance` relative.
///
/// Centres are any non-zero vectors (normalised once). Starts from equal radii (the Voronoi
/// diagram of the centres) and takes damped Newton steps that never empty a cell; the
/// inputs that cannot be fitted for a reason decided cheaply are refused before the first
/// step. When the iteration ends without meeting the tolerance, the error carries the best
/// radii found.
pub fn fit_radii(
    centres: &[[f64; 3]],
    targets: &[f64],
    options: &FitOptions,
) -> Result<Fit, FitError> {
    Problem::new(centres, Some(targets), options)?.solve(None)
}

/// A checked fitting problem: the centres as given and as unit vectors, targets summing to
/// 4 pi, and valid options.
pub(crate) struct Problem {
    /// The centres as given: the caps are built from these, as a reader of the result will.
    pub(crate) given: Vec<[f64; 3]>,
    /// The same, normalised.
    pub(crate) centres: Vec<[f64; 3]>,
    pub(crate) targets: Vec<f64>,
    pub(crate) options: FitOptions,
}

impl Problem {
    /// Check everything that can be decided before iterating (see [`FitError`]). `None`
    /// targets mean equal areas.
    pub(crate) fn new(
        centres: &[[f64; 3]],
        targets: Option<&[f64]>,
        options: &FitOptions,
    ) -> Result<Problem, FitError> {
        check_options(options)?;
        if centres.is_empty() {
            return Err(FitError::NoCentres);
        }
        let targets = match targets {
            Some(t) if t.len() != centres.len() => {
                return Err(FitError::LengthMismatch {
                    centres: centres.len(),
                    targets: t.len(),
                })
            }
            Some(t) => scaled_targets(t)?,
            None => vec![4.0 * PI / centres.len() as f64; centres.len()],
        };
        let given = centres.to_vec();
        let centres = unit_centres(centres)?;
        let problem = Problem {
            given,
            centres,
            targets,
            options: *options,
        };
        problem.check_geometry()?;
        Ok(problem)
    }

    /// Duplicates and the hemisphere condition, decided exactly on the Voronoi diagram of the
    /// centres: they do not all lie in one closed hemisphere exactly when the origin is
    /// strictly inside their convex hull, that is strictly beneath every facet of it. The
    /// facets are the diagram's vertices, and around a vertex any three consecutive cells
    /// span its facet. The diagram is built on the unit centres' own rows (where equal
    /// directions give equal rows), not on the caps of the iteration.
    fn check_geometry(&self) -> Result<(), FitError> {
        let rows = self
            .centres
            .iter()
            .map(|c| [c[0], c[1], c[2], 1.0])
            .collect();
        let diagram =
            crate::diagram_of_planes(crate::planes::Planes::from_rows(rows), self.options.method);
        let areas = (0..diagram.len() as u32)
            .map(|i| diagram.cell(i).map_or(0.0, |cell| cell.area))
            .collect::<Vec<f64>>();
        let voronoi = Evaluation {
            diagram,
            areas,
            radii: Vec::new(),
        };
        if let Some(&[repeat, first]) = voronoi.diagram.duplicates().first() {
            return Err(FitError::DuplicateCentres {
                first: first as usize,
                repeat: repeat as usize,
            });
        }
        // A centre within rounding of another: its unit vector came out a little shorter, its
        // dual point sank below the hull and its cell is empty even with equal radii.
        if let Some(repeat) = (0..self.centres.len()).find(|&i| voronoi.areas[i] == 0.0) {
            let c = self.centres[repeat];
            let first = (0..self.centres.len())
                .filter(|&j| j != repeat)
                .max_by(|&a, &b| {
                    let dot = |j: usize| {
                        let d = self.centres[j];
                        c[0] * d[0] + c[1] * d[1] + c[2] * d[2]
                    };
                    dot(a).total_cmp(&dot(b))
                })
                .unwrap_or(repeat);
            return Err(FitError::DuplicateCentres {
                first: first.min(repeat),
                repeat: first.max(repeat),
            });
        }
        if self.centres.len() < 4 {
            return Err(FitError::Hemisphere);
        }
        let origin = [0.0, 0.0, 0.0, 1.0];
        let mut side = None;
        for i in 0..voronoi.diagram.len() as u32 {
            let neighbours = voronoi.diagram.neighbors(i);
            if neighbours.len() < 3 {
                return Err(FitError::Hemisphere);
            }
            let row = voronoi.diagram.plane(i);
            for k in 0..neighbours.len() {
                let a = voronoi.diagram.plane(neighbours[k]);
                let b = voronoi
                    .diagram
                    .plane(neighbours[(k + 1) % neighbours.len()]);
                let sign = orient4(row, a, b, &origin);
                if sign == Sign::Zero || *side.get_or_insert(sign) != sign {
                    return Err(FitError::Hemisphere);
                }
            }
        }
        Ok(())
    }

    /// The diagram of equal radii, where every distinct centre has a cell: the start of every
    /// cold iteration.
    fn cold_start(&self) -> Evaluation {
        evaluate(&self.representation(), &vec![0.0; self.centres.len()])
            .expect("bug: equal weights are always representable")
    }

    /// How the iterates become caps.
    pub(crate) fn representation(&self) -> Representation<'_> {
        Representation {
            centres: &self.given,
            min_radius: self.options.min_radius,
            unit: self.options.radius_unit,
            method: self.options.method,
        }
    }

    /// Run the damped Newton iteration, from `warm` weights when their diagram has every cell
    /// non-empty, from equal radii otherwise; report the radii in the options' gauge.
    pub(crate) fn solve(&self, warm: Option<&[f64]>) -> Result<Fit, FitError> {
        self.solve_with_weights(warm).map(|solved| solved.fit)
    }

    /// [`Problem::solve`], also returning the weights reached (for warm starts) and their
    /// diagram.
    pub(crate) fn solve_with_weights(&self, warm: Option<&[f64]>) -> Result<Solved, FitError> {
        let (weights, start) = warm
            .and_then(|w| {
                let evaluation = evaluate(&self.representation(), w)?;
                evaluation
                    .areas
                    .iter()
                    .all(|&a| a > 0.0)
                    .then(|| (w.to_vec(), evaluation))
            })
            .unwrap_or_else(|| (vec![0.0; self.centres.len()], self.cold_start()));
        let outcome = newton::newton(
            &self.representation(),
            &self.targets,
            weights,
            start,
            self.options.tolerance,
            self.options.max_iterations,
        );
        let outcome = polish::polish(
            &self.representation(),
            &self.targets,
            self.options.tolerance,
            outcome,
        );
        let fit = Fit {
            max_relative_error: outcome.max_relative_error,
            radii: outcome.radii,
            areas: outcome.areas,
            targets: self.targets.clone(),
            iterations: outcome.iterations,
            history: outcome.history,
        };
        if fit.max_relative_error > self.options.tolerance {
            return Err(FitError::NotConverged {
                best: Box::new(fit),
            });
        }
        let diagram = match outcome.diagram {
            Some(diagram) => diagram,
            None => {
                evaluate(&self.representation(), &outcome.weights)
                    .expect("bug: the weights of an iterate are representable")
                    .diagram
            }
        };
        Ok(Solved {
            fit,
            weights: outcome.weights,
            diagram,
        })
    }
}

/// A converged fit with the weights reached (any gauge) and the diagram of its caps.
pub(crate) struct Solved {
    pub(crate) fit: Fit,
    pub(crate) weights: Vec<f64>,
    pub(crate) diagram: crate::Diagram,
}

fn check_options(options: &FitOptions) -> Result<(), FitError> {
    let bad = |message: String| Err(FitError::BadOption(message));
    if !(options.tolerance > 0.0 && options.tolerance.is_finite()) {
        return bad(format!(
            "tolerance {} must be positive and finite",
            options.tolerance
        ));
    }
    let r = options.min_radius;
    if !((0.0..FRAC_PI_2).contains(&r) && r.cos() >= SMALLEST_COSINE.sqrt()) {
        return bad(format!(
            "minimum radius {r} rad must be in [0, pi/2) and not within 1e-6 of pi/2"
        ));
    }
    Ok(())
}

/// The targets scaled to sum to 4 pi, each checked to be finite, positive and, once scaled,
/// below 2 pi.
fn scaled_targets(targets: &[f64]) -> Result<Vec<f64>, FitError> {
    for (row, &value) in targets.iter().enumerate() {
        if !value.is_finite() {
            return Err(FitError::TargetNotFinite { row, value });
        }
        if value <= 0.0 {
            return Err(FitError::TargetNotPositive { row, value });
        }
    }
    // Scale by the largest first, so that the sum cannot overflow.
    let largest = targets.iter().copied().fold(0.0, f64::max);
    let sum: f64 = targets.iter().map(|t| t / largest).sum();
    let scale = 4.0 * PI / sum;
    let scaled: Vec<f64> = targets.iter().map(|t| t / largest * scale).collect();
    if let Some(row) = scaled.iter().position(|&a| a >= 2.0 * PI) {
        return Err(FitError::TargetTooLarge {
            row,
            area: scaled[row],
        });
    }
    Ok(scaled)
}

fn unit_centres(centres: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, FitError> {
    centres
        .iter()
        .enumerate()
        .map(|(row, c)| {
            if let Some(component) = c.iter().position(|x| !x.is_finite()) {
                return Err(FitError::CentreNotFinite {
                    row,
                    component,
                    value: c[component],
                });
            }
            normalise(*c).ok_or(FitError::ZeroCentre { row })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::newton::radii_in_gauge;

    #[test]
    fn gauge_gives_the_minimum_radius_and_the_weight_differences() {
        let weights = [0.3, 0.1, 2.0, 0.1];
        for min_radius in [0.0, 0.01, 1.0] {
            let radii = radii_in_gauge(&weights, min_radius);
            let smallest = radii.iter().copied().fold(f64::INFINITY, f64::min);
            assert!((smallest - min_radius).abs() <= 1e-15);
            for (r, w) in radii.iter().zip(&weights) {
                let gauge = -min_radius.cos().ln();
                assert!((-r.cos().ln() - (w - 0.1 + gauge)).abs() < 1e-13);
            }
        }
        // A tiny weight difference keeps its precision in the radius.
        let radii = radii_in_gauge(&[0.0, 1e-20], 0.0);
        assert!((radii[1] - (2e-20f64).sqrt()).abs() < 1e-24);
    }
}
