//! Centroidal diagrams with prescribed areas: Lloyd steps (every centre moves to its cell's
//! spherical centroid) alternated with the area fit.

use super::{Fit, FitError, FitOptions, Problem, Solved};
use crate::cap::normalise;
use crate::vector::{cross, dot};

/// How [`relax`] iterates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelaxOptions {
    /// Lloyd steps taken.
    pub iterations: usize,
    /// The area fit of every step (its tolerance applies to every fit).
    pub fit: FitOptions,
}

impl Default for RelaxOptions {
    fn default() -> RelaxOptions {
        RelaxOptions {
            iterations: 50,
            fit: FitOptions::default(),
        }
    }
}

/// One Lloyd step of [`relax`], measured on the fitted diagram before the centres move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LloydStep {
    /// Largest angle (radians) between a centre and its cell's centroid.
    pub max_centroid_distance: f64,
    /// Largest relative area error of the fit.
    pub max_relative_error: f64,
    /// Newton steps of the fit.
    pub newton_steps: usize,
}

/// The outcome of [`relax`]: moved centres, their fitted radii and the quality reached.
#[derive(Clone, Debug, PartialEq)]
pub struct Relaxed {
    /// The unit centres after the Lloyd steps.
    pub centres: Vec<[f64; 3]>,
    /// The radii fitted to these centres, with their areas.
    pub fit: Fit,
    /// Largest angle (radians) between a final centre and the centroid of its final cell.
    pub max_centroid_distance: f64,
    /// One entry per Lloyd step.
    pub history: Vec<LloydStep>,
}

/// `options.iterations` Lloyd steps, each after fitting the radii of the current centres to
/// the targets (equal areas when `targets` is `None`), then a last fit. Each fit starts from
/// the previous one's weights when they leave no cell empty. The checks of
/// [`super::fit_radii`] apply to the starting centres; a fit that does not converge ends the
/// relaxation with its error.
pub fn relax(
    centres: &[[f64; 3]],
    targets: Option<&[f64]>,
    options: &RelaxOptions,
) -> Result<Relaxed, FitError> {
    let mut problem = Problem::new(centres, targets, &options.fit)?;
    let mut history = Vec::with_capacity(options.iterations);
    let mut weights: Option<Vec<f64>> = None;
    loop {
        let Solved {
            fit,
            weights: reached,
            diagram,
        } = problem.solve_with_weights(weights.as_deref())?;
        let centroids: Vec<[f64; 3]> = (0..problem.centres.len() as u32)
            .map(|i| {
                diagram
                    .centroid(i)
                    .expect("bug: a fitted cell is non-empty")
            })
            .collect();
        let distance = problem
            .centres
            .iter()
            .zip(&centroids)
            .map(|(&c, &g)| {
                let s = cross(c, g);
                dot(s, s).sqrt().atan2(dot(c, g))
            })
            .fold(0.0, f64::max);
        if history.len() == options.iterations {
            return Ok(Relaxed {
                centres: problem.centres,
                fit,
                max_centroid_distance: distance,
                history,
            });
        }
        history.push(LloydStep {
            max_centroid_distance: distance,
            max_relative_error: fit.max_relative_error,
            newton_steps: fit.iterations,
        });
        super::steps::LLOYD.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        problem.centres = centroids
            .into_iter()
            .map(|g| normalise(g).expect("bug: a centroid is a unit vector"))
            .collect();
        problem.given = problem.centres.clone();
        weights = Some(reached);
    }
}
