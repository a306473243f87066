//! Argument parsing (clap), input reading, error reporting and the subcommands.

mod check;
mod explain;
mod queries;

use clap::{Args, Parser, Subcommand, ValueEnum};
use spherical_laguerre::cap::{Cap, RadiusUnit, EARTH_RADIUS_KM};
use spherical_laguerre::io::{self, CapTable, InputError, Summary};
use spherical_laguerre::planes::Planes;
use spherical_laguerre::predicates::{exact_counts, ExactCounts};
use spherical_laguerre::{diagram_of_planes, Diagram, Method};
use std::fs::File;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "slvd",
    version,
    about = "Exact spherical Laguerre Voronoi diagrams of caps on the sphere"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build the diagram and write it as JSON (or a one-line summary).
    Diagram {
        #[command(flatten)]
        input: InputArgs,
        /// Construction algorithm: clip (Algorithm 1, half-space clipping) or hull
        /// (Algorithm 2, dual convex hull).
        #[arg(long, value_enum, default_value = "clip")]
        method: MethodArg,
        /// json: the whole diagram; summary: counts, exact fallbacks and construction time.
        #[arg(long, value_enum, default_value = "json")]
        format: Format,
        /// Write to this file instead of standard output.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Build with both methods and compare; exit 0 when they agree, 1 when not.
    Check {
        #[command(flatten)]
        input: InputArgs,
    },
    /// Show the polytope I(G) beside the hull C(G*) and their pairing (small inputs).
    Explain {
        #[command(flatten)]
        input: InputArgs,
    },
    /// Locate query points: CSV `cell,inside`, one row per point (the owning generator, and
    /// whether the point lies in the union of the caps).
    Locate {
        #[command(flatten)]
        input: InputArgs,
        /// CSV of query points with a header: lon,lat (degrees) or x,y,z; `-` reads
        /// standard input.
        points: String,
        #[command(flatten)]
        query: QueryArgs,
    },
    /// The union of the caps as JSON: area (steradians and km^2) and boundary arcs in loops.
    Union {
        #[command(flatten)]
        input: InputArgs,
        /// Also write the area each cap contributes to the union (cap ∩ its own cell).
        #[arg(long)]
        contributions: bool,
        #[command(flatten)]
        query: QueryArgs,
    },
    /// The connected components of the union of the caps as JSON.
    Components {
        #[command(flatten)]
        input: InputArgs,
        #[command(flatten)]
        query: QueryArgs,
    },
}

/// How the diagram behind a query is built and where the answer goes.
#[derive(Args)]
struct QueryArgs {
    /// Construction algorithm of the diagram (the answers do not depend on it).
    #[arg(long, value_enum, default_value = "clip")]
    method: MethodArg,
    /// Write to this file instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// How caps are read: shared by every subcommand.
#[derive(Args)]
struct InputArgs {
    /// CSV with a header: lon,lat (degrees) or x,y,z, and radius; `-` reads standard input.
    input: String,
    /// Unit of the radius column.
    #[arg(long, value_enum, default_value = "deg")]
    radius_unit: UnitArg,
    /// Sphere radius in km, for `--radius-unit km` and the `area_km2` of `union`.
    #[arg(long, default_value_t = EARTH_RADIUS_KM, allow_negative_numbers = true)]
    sphere_radius_km: f64,
}

#[derive(Clone, Copy, ValueEnum)]
enum UnitArg {
    Deg,
    Rad,
    Km,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Clip,
    Hull,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Json,
    Summary,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Clip => Method::Clip,
            MethodArg::Hull => Method::Hull,
        }
    }
}

/// Why a command failed; every variant exits with code 2.
pub(crate) enum Failure {
    /// A problem in an input file (`file` is `-` for standard input).
    Input { file: String, error: InputError },
    /// A problem writing an output.
    Write { file: String, error: std::io::Error },
    /// A bad option value or an input unsuitable for the command.
    Usage(String),
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Input { file, error } => write!(f, "{file}: {error}"),
            Failure::Write { file, error } => write!(f, "{file}: cannot write: {error}"),
            Failure::Usage(message) => write!(f, "{message}"),
        }
    }
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(code) => code,
        Err(failure) => {
            eprintln!("slvd: {failure}");
            ExitCode::from(2)
        }
    }
}

fn run(command: Command) -> Result<ExitCode, Failure> {
    match command {
        Command::Diagram {
            input,
            method,
            format,
            output,
        } => {
            let table = input.read()?;
            let (diagram, fallbacks, seconds) = construct(&table.caps, method.into());
            write_output(output.as_ref(), |out| {
                emit(&diagram, format, fallbacks, seconds, out)
            })?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Check { input } => {
            let table = input.read()?;
            check::run(&input.input, &table)
        }
        Command::Explain { input } => {
            let table = input.read()?;
            explain::run(&table)
        }
        Command::Locate {
            input,
            points,
            query,
        } => queries::locate(&input, &points, &query),
        Command::Union {
            input,
            contributions,
            query,
        } => queries::union(&input, contributions, &query),
        Command::Components { input, query } => queries::components(&input, &query),
    }
}

fn emit<W: Write>(
    diagram: &Diagram,
    format: Format,
    fallbacks: ExactCounts,
    seconds: f64,
    out: W,
) -> std::io::Result<()> {
    match format {
        Format::Json => io::write_diagram_json(diagram, out),
        Format::Summary => io::write_summary_json(&Summary::new(diagram, fallbacks, seconds), out),
    }
}

/// Build the diagram of `caps` (at least one) and measure the construction: the exact
/// fallbacks it caused and its time in seconds, from the caps to the finished diagram.
pub(crate) fn construct(caps: &[Cap], method: Method) -> (Diagram, ExactCounts, f64) {
    spherical_laguerre::memory::reuse_freed_memory();
    let before = exact_counts();
    let start = Instant::now();
    let diagram = diagram_of_planes(Planes::new(caps), method);
    let seconds = start.elapsed().as_secs_f64();
    (diagram, exact_counts().since(&before), seconds)
}

/// Write `text` to standard output.
pub(crate) fn print(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|error| Failure::Write {
            file: "<stdout>".into(),
            error,
        })
}

impl InputArgs {
    fn unit(&self) -> Result<RadiusUnit, Failure> {
        Ok(match self.radius_unit {
            UnitArg::Deg => RadiusUnit::Degrees,
            UnitArg::Rad => RadiusUnit::Radians,
            UnitArg::Km => RadiusUnit::Kilometres {
                sphere_radius_km: self.sphere_radius()?,
            },
        })
    }

    /// The validated `--sphere-radius-km` value: positive, and at most 1e150 so that areas
    /// in km^2 (at most `4 pi R^2`) stay finite.
    fn sphere_radius(&self) -> Result<f64, Failure> {
        let r = self.sphere_radius_km;
        if r.is_finite() && r > 0.0 && r <= 1e150 {
            Ok(r)
        } else {
            Err(Failure::Usage(format!(
                "--sphere-radius-km {r} must be positive and at most 1e150"
            )))
        }
    }

    /// Read and validate the caps (at least one); the sphere radius is checked whatever the
    /// unit, so that a wrong value is never silently accepted.
    fn read(&self) -> Result<CapTable, Failure> {
        self.sphere_radius()?;
        let unit = self.unit()?;
        read_file(&self.input, |reader| io::read_caps(reader, unit))
    }
}

/// Open `path` (`-` is standard input) and parse it with `parse`; errors name the file.
pub(crate) fn read_file<T>(
    path: &str,
    parse: impl FnOnce(Box<dyn std::io::Read + '_>) -> Result<T, InputError>,
) -> Result<T, Failure> {
    let failure = |error| Failure::Input {
        file: path.to_string(),
        error,
    };
    if path == "-" {
        parse(Box::new(std::io::stdin().lock())).map_err(failure)
    } else {
        let file =
            File::open(path).map_err(|e| failure(InputError::Read(format!("cannot open: {e}"))))?;
        parse(Box::new(std::io::BufReader::with_capacity(1 << 16, file))).map_err(failure)
    }
}

/// Run `write` on `output` (a new file) or on standard output; errors name the destination.
pub(crate) fn write_output(
    output: Option<&PathBuf>,
    write: impl FnOnce(Box<dyn Write + '_>) -> std::io::Result<()>,
) -> Result<(), Failure> {
    let name = output.map_or_else(|| "<stdout>".to_string(), |p| p.display().to_string());
    let written = match output {
        Some(path) => {
            let file = File::create(path).map_err(|error| Failure::Write {
                file: name.clone(),
                error,
            })?;
            write(Box::new(file))
        }
        None => write(Box::new(std::io::stdout().lock())),
    };
    written.map_err(|error| Failure::Write { file: name, error })
}
