//! Validation of the input arrays: every row becomes a [`Cap`] or an error message naming the
//! row and the reason, so that Python raises `ValueError` before any construction starts.

use numpy::ndarray::{ArrayView1, ArrayView2};
use rayon::prelude::*;
use spherical_laguerre::{Cap, CapError, RadiusUnit};

/// Caps from `points` (an `(N, 3)` view, any strides) seen from `center`, with angular radii
/// `radii` in radians (`None`: all 0, the ordinary Voronoi diagram). Each direction
/// `points[i] - center` is normalised once by [`Cap::from_vector`].
pub(crate) fn caps_from_points(
    points: ArrayView2<'_, f64>,
    radii: Option<ArrayView1<'_, f64>>,
    center: [f64; 3],
) -> Result<Vec<Cap>, String> {
    let n = rows_of(points, "points")?;
    check_length(radii, n, "radii")?;
    check_center(center)?;
    // In parallel; the error reported is the first bad row's, whatever the threads.
    let caps: Vec<Result<Cap, CapError>> = (0..n)
        .into_par_iter()
        .with_min_len(1 << 12)
        .map(|i| {
            let row = points.row(i);
            let direction = [0, 1, 2].map(|k| row[k] - center[k]);
            let radius = radii.map_or(0.0, |r| r[i]);
            Cap::from_vector(direction, radius, RadiusUnit::Radians)
        })
        .collect();
    caps.into_iter()
        .enumerate()
        .map(|(i, cap)| {
            cap.map_err(|e| match e {
                CapError::ZeroCentre => format!(
                    "row {i}: points[{i}] - center is the zero vector, which has no direction"
                ),
                other => format!("row {i}: {other}"),
            })
        })
        .collect()
}

/// Caps from longitudes and latitudes in degrees, with radii in kilometres on a sphere of
/// `sphere_radius_km` (`None`: all 0), converted exactly as the `slvd` command line does.
pub(crate) fn caps_from_lon_lat(
    lon: ArrayView1<'_, f64>,
    lat: ArrayView1<'_, f64>,
    radii_km: Option<ArrayView1<'_, f64>>,
    sphere_radius_km: f64,
) -> Result<Vec<Cap>, String> {
    let n = lon.len();
    if n == 0 {
        return Err("lon is empty: at least one cap is needed".into());
    }
    check_length(Some(lat), n, "lat")?;
    check_length(radii_km, n, "radii_km")?;
    let unit = RadiusUnit::Kilometres { sphere_radius_km };
    (0..n)
        .map(|i| {
            let radius = radii_km.map_or(0.0, |r| r[i]);
            Cap::from_lon_lat(lon[i], lat[i], radius, unit).map_err(|e| format!("row {i}: {e}"))
        })
        .collect()
}

/// Query directions `q[i] - center`, each finite and non-zero (the locator normalises them).
pub(crate) fn directions(
    q: ArrayView2<'_, f64>,
    center: [f64; 3],
) -> Result<Vec<[f64; 3]>, String> {
    let m = q.nrows();
    if q.ncols() != 3 {
        return Err(format!("q must have shape (M, 3), got (M, {})", q.ncols()));
    }
    check_center(center)?;
    (0..m)
        .map(|i| {
            let row = q.row(i);
            for (k, name) in ["x", "y", "z"].iter().enumerate() {
                if !row[k].is_finite() {
                    return Err(format!(
                        "row {i}: {name} is not a finite number ({})",
                        row[k]
                    ));
                }
            }
            let d = [0, 1, 2].map(|k| row[k] - center[k]);
            if d.iter().all(|&x| x == 0.0) || d.iter().any(|x| !x.is_finite()) {
                return Err(format!(
                    "row {i}: q[{i}] - center is {d:?}, which has no direction"
                ));
            }
            Ok(d)
        })
        .collect()
}

/// The number of rows of an `(N, 3)` array with `N >= 1`.
fn rows_of(a: ArrayView2<'_, f64>, name: &str) -> Result<usize, String> {
    if a.ncols() != 3 {
        return Err(format!(
            "{name} must have shape (N, 3), got ({}, {})",
            a.nrows(),
            a.ncols()
        ));
    }
    if a.nrows() == 0 {
        return Err(format!("{name} is empty: at least one cap is needed"));
    }
    Ok(a.nrows())
}

fn check_length(a: Option<ArrayView1<'_, f64>>, n: usize, name: &str) -> Result<(), String> {
    match a {
        Some(a) if a.len() != n => Err(format!(
            "{name} must have one entry per point ({n}), got {}",
            a.len()
        )),
        _ => Ok(()),
    }
}

fn check_center(center: [f64; 3]) -> Result<(), String> {
    if center.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("center must be finite, got {center:?}"))
    }
}
