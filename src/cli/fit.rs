//! `slvd fit` (radii that give every cell a prescribed area) and `slvd relax` (centroidal
//! diagrams with prescribed areas), both writing CSV that `slvd diagram` reads back.

use super::progress::Progress;
use super::{write_output, Failure, UnitArg};
use clap::{Args, ValueEnum};
use spherical_laguerre::cap::{Cap, RadiusUnit, EARTH_RADIUS_KM};
use spherical_laguerre::fit::steps::{LLOYD, NEWTON};
use spherical_laguerre::fit::RelaxOptions;
use spherical_laguerre::io::SiteTable;
use spherical_laguerre::{diagram, fit_radii, relax, Fit, FitError, FitOptions, Method};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Options shared by `fit` and `relax`.
#[derive(Args)]
pub(crate) struct FitArgs {
    /// CSV with a header: lon,lat (degrees) or x,y,z, or GeoJSON Points (.geojson, .json);
    /// `-` reads standard input (CSV).
    input: String,
    /// Stop when every cell's area is within this relative error of its target.
    #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
    tolerance: f64,
    /// The most Newton steps of a fit.
    #[arg(long, default_value_t = 50)]
    max_iterations: usize,
    /// The smallest radius written (in --radius-unit): it fixes the gauge, since adding one
    /// constant to every weight -log cos r leaves the diagram unchanged.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    min_radius: f64,
    /// Unit of the radius column written.
    #[arg(long, value_enum, default_value = "deg")]
    radius_unit: UnitArg,
    /// Sphere radius in km, for `--radius-unit km`.
    #[arg(long, default_value_t = EARTH_RADIUS_KM, allow_negative_numbers = true)]
    sphere_radius_km: f64,
    /// csv: the input's columns plus `radius` and `area` (sr); summary: one JSON line with
    /// the iterations, the largest relative area error and the time (the CSV then goes only
    /// to --output, when given).
    #[arg(long, value_enum, default_value = "csv")]
    format: FitFormat,
    /// Write the CSV to this file instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum FitFormat {
    Csv,
    Summary,
}

impl FitArgs {
    fn unit(&self) -> Result<RadiusUnit, Failure> {
        Ok(match self.radius_unit {
            UnitArg::Deg => RadiusUnit::Degrees,
            UnitArg::Rad => RadiusUnit::Radians,
            UnitArg::Km => {
                let r = self.sphere_radius_km;
                if !(r.is_finite() && r > 0.0) {
                    return Err(Failure::Usage(format!(
                        "--sphere-radius-km {r} must be finite and positive"
                    )));
                }
                RadiusUnit::Kilometres {
                    sphere_radius_km: r,
                }
            }
            UnitArg::M => {
                return Err(Failure::Usage(
                    "fit and relax write radii in deg, rad or km, not m".into(),
                ))
            }
        })
    }

    /// Radians per unit of the radius column.
    fn radians_per_unit(&self) -> f64 {
        match self.radius_unit {
            UnitArg::Deg => 1f64.to_radians(),
            UnitArg::Rad => 1.0,
            UnitArg::Km => 1.0 / self.sphere_radius_km,
            UnitArg::M => 1e-3 / self.sphere_radius_km,
        }
    }

    fn options(&self) -> Result<FitOptions, Failure> {
        self.unit()?;
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(Failure::Usage(format!(
                "--tolerance {} must be positive and finite",
                self.tolerance
            )));
        }
        let min_radius = self.min_radius * self.radians_per_unit();
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&min_radius) {
            return Err(Failure::Usage(format!(
                "--min-radius {} must be non-negative and below a quarter circle",
                self.min_radius
            )));
        }
        Ok(FitOptions {
            tolerance: self.tolerance,
            max_iterations: self.max_iterations,
            min_radius,
            method: Method::Hull,
            radius_unit: self.unit()?,
        })
    }
}

/// `slvd fit`: exit 0 when every cell meets the tolerance, 1 when not (the best radii are
/// still written), 2 for bad input.
pub(crate) fn fit(args: &FitArgs, target: &str) -> Result<ExitCode, Failure> {
    let options = args.options()?;
    let table = super::read_sites(&args.input, Some(target))?;
    let targets = table
        .values
        .clone()
        .expect("bug: a value column was asked for");
    let start = Instant::now();
    let bar = Progress::new("fit", options.max_iterations as u64, "Newton steps", true);
    let fitted = bar.follow(&NEWTON, || fit_radii(&table.centres, &targets, &options));
    drop(bar);
    let (fit, library_converged) = match fitted {
        Ok(fit) => (fit, true),
        Err(FitError::NotConverged { best }) => (*best, false),
        Err(error) => return Err(Failure::Usage(format!("{}: {error}", args.input))),
    };
    let seconds = start.elapsed().as_secs_f64();
    finish(
        args,
        &table,
        &table.centres,
        &fit,
        library_converged,
        seconds,
    )
}

/// `slvd relax`: Lloyd steps alternated with the fit; writes the moved centres and their
/// radii. Exit codes as for `fit`.
pub(crate) fn relax_command(
    args: &FitArgs,
    target: Option<&str>,
    iterations: usize,
) -> Result<ExitCode, Failure> {
    let fit_options = args.options()?;
    let table = super::read_sites(&args.input, target)?;
    let options = RelaxOptions {
        iterations,
        fit: fit_options,
    };
    let start = Instant::now();
    let bar = Progress::new("relax", iterations as u64, "Lloyd steps", true);
    let relaxed = bar.follow(&LLOYD, || {
        relax(&table.centres, table.values.as_deref(), &options)
    });
    drop(bar);
    let relaxed = relaxed.map_err(|error| Failure::Usage(format!("{}: {error}", args.input)))?;
    let seconds = start.elapsed().as_secs_f64();
    super::note(&format!(
        "relax: largest centre-to-centroid distance {:e} rad after {iterations} Lloyd steps",
        relaxed.max_centroid_distance
    ));
    finish(args, &table, &relaxed.centres, &relaxed.fit, true, seconds)
}

/// Write the CSV (radii in the chosen unit, and the areas of the diagram of exactly the caps
/// written, as `slvd diagram` builds them) and the summary; the exit code says whether those
/// areas meet the tolerance.
fn finish(
    args: &FitArgs,
    table: &SiteTable,
    centres: &[[f64; 3]],
    fit: &Fit,
    library_converged: bool,
    seconds: f64,
) -> Result<ExitCode, Failure> {
    let unit = args.unit()?;
    // In the unit of the column already: the library built its caps from these numbers.
    let written = &fit.radii;
    let rows = Rows::new(table, centres);
    let caps: Vec<Cap> = rows
        .centres
        .iter()
        .zip(written)
        .map(|(&c, &r)| Cap::from_vector(c, r, unit))
        .collect::<Result<_, _>>()
        .map_err(|e| Failure::Usage(format!("a fitted radius cannot be written: {e}")))?;
    let d = diagram(&caps, Method::Clip).expect("bug: a fit has centres");
    let areas: Vec<f64> = (0..caps.len() as u32)
        .map(|i| d.cell(i).map_or(0.0, |c| c.area))
        .collect();
    let error = areas
        .iter()
        .zip(&fit.targets)
        .map(|(a, t)| (a - t).abs() / t)
        .fold(0.0, f64::max);
    let converged = library_converged && error <= args.tolerance;
    let csv = |out: Box<dyn Write + '_>| rows.write(out, written, &areas);
    match args.format {
        FitFormat::Csv => write_output(args.output.as_ref(), csv)?,
        FitFormat::Summary => {
            if let Some(path) = &args.output {
                write_output(Some(path), csv)?;
            }
            let summary = serde_json::json!({
                "cells": caps.len(),
                "converged": converged,
                "iterations": fit.iterations,
                "max_relative_error": error,
                "seconds": seconds,
            });
            super::print(&format!("{summary}\n"))?;
        }
    }
    if !converged {
        eprintln!(
            "slvd: not converged to {:e}: largest relative area error {error:e} after {} Newton steps",
            args.tolerance, fit.iterations
        );
    }
    Ok(if converged {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The output table: the input's columns (less any `radius` or `area`, which are replaced),
/// with the centre columns rewritten when the centres moved.
struct Rows<'a> {
    table: &'a SiteTable,
    /// The centres as `slvd diagram` will read them back from the written text.
    centres: Vec<[f64; 3]>,
    /// The centre columns' new text, when the centres moved.
    moved: Option<Vec<Vec<String>>>,
}

impl<'a> Rows<'a> {
    fn new(table: &'a SiteTable, centres: &[[f64; 3]]) -> Rows<'a> {
        if centres == table.centres.as_slice() {
            // The raw vectors `slvd diagram` builds its caps from (it normalises them once).
            let raw = (0..centres.len())
                .map(|row| {
                    let fields = table.fields(row);
                    let number = |k: usize| fields[table.centre_columns[k]].parse::<f64>();
                    let raw = if table.lon_lat {
                        number(0).ok().zip(number(1).ok()).and_then(|(lon, lat)| {
                            spherical_laguerre::cap::lon_lat_to_vector(lon, lat).ok()
                        })
                    } else {
                        match (number(0), number(1), number(2)) {
                            (Ok(x), Ok(y), Ok(z)) => Some([x, y, z]),
                            _ => None,
                        }
                    };
                    raw.expect("bug: a centre that was read parses again")
                })
                .collect();
            return Rows {
                table,
                centres: raw,
                moved: None,
            };
        }
        let (text, read_back): (Vec<Vec<String>>, Vec<[f64; 3]>) = centres
            .iter()
            .map(|&c| {
                if table.lon_lat {
                    let lon = c[1].atan2(c[0]).to_degrees();
                    let lat = c[2].atan2(c[0].hypot(c[1])).to_degrees();
                    let v = spherical_laguerre::cap::lon_lat_to_vector(lon, lat)
                        .expect("bug: a computed latitude is in range");
                    (vec![lon.to_string(), lat.to_string()], v)
                } else {
                    (c.iter().map(|x| x.to_string()).collect(), c)
                }
            })
            .unzip();
        Rows {
            table,
            centres: read_back,
            moved: Some(text),
        }
    }

    fn write(&self, out: Box<dyn Write + '_>, radii: &[f64], areas: &[f64]) -> std::io::Result<()> {
        let kept: Vec<usize> = (0..self.table.columns.len())
            .filter(|&k| {
                let name = &self.table.columns[k];
                !name.eq_ignore_ascii_case("radius") && !name.eq_ignore_ascii_case("area")
            })
            .collect();
        let mut writer = csv::Writer::from_writer(out);
        let mut header: Vec<&str> = kept
            .iter()
            .map(|&k| self.table.columns[k].as_str())
            .collect();
        header.extend(["radius", "area"]);
        writer.write_record(&header)?;
        let mut record: Vec<String> = Vec::with_capacity(header.len());
        for (row, (radius, area)) in radii.iter().zip(areas).enumerate() {
            record.clear();
            let fields = self.table.fields(row);
            for &k in &kept {
                let moved = self.moved.as_ref().and_then(|m| {
                    let position = self.table.centre_columns.iter().position(|&c| c == k)?;
                    Some(m[row][position].clone())
                });
                record.push(moved.unwrap_or_else(|| fields[k].to_string()));
            }
            record.push(radius.to_string());
            record.push(area.to_string());
            writer.write_record(&record)?;
        }
        writer.flush()
    }
}
