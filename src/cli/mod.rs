//! Argument parsing (clap), input reading, error reporting and the subcommands.

mod check;
mod demo;
mod explain;
mod fit;
mod gen;
mod memory;
mod picture;
mod progress;
mod queries;
mod verify;

pub use memory::{one_heap_for_all_threads, reuse_freed_memory};

use clap::{Args, Parser, Subcommand, ValueEnum};
use spherical_laguerre::cap::{Cap, EARTH_RADIUS_KM};
use spherical_laguerre::io::{
    self, CapTable, InputError, PointTable, RadiusChoice, RadiusSpec, SiteTable, Summary, UnitName,
    UnitSource,
};
use spherical_laguerre::planes::Planes;
use spherical_laguerre::predicates::{exact_counts, ExactCounts};
use spherical_laguerre::{Diagram, Method};
use std::fs::File;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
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
    /// Worker threads for the parallel stages (default: all cores); the output is the same
    /// for every count.
    #[arg(long, global = true)]
    threads: Option<usize>,
    /// No notes and no progress bars on standard error (errors are still reported).
    #[arg(long, short, global = true)]
    quiet: bool,
}

/// `--quiet`, set once at the start.
static QUIET: AtomicBool = AtomicBool::new(false);

/// Whether notes and progress bars are turned off.
pub(crate) fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

#[derive(Subcommand)]
enum Command {
    /// The whole job on the bundled international airports: diagram by both methods,
    /// union, components, pictures and GeoJSON in DIR, and a report.
    Demo {
        /// Folder for the pictures and GeoJSON (created if missing).
        #[arg(long, default_value = ".")]
        out: PathBuf,
        /// Width of the pictures in pixels.
        #[arg(long, default_value_t = 1400)]
        size: u32,
    },
    /// Build the diagram and write it as JSON (or a one-line summary).
    Diagram {
        #[command(flatten)]
        input: InputArgs,
        /// Construction algorithm: clip (Algorithm 1, half-space clipping) or hull
        /// (Algorithm 2, dual convex hull).
        #[arg(long, value_enum, default_value = "clip")]
        method: MethodArg,
        /// json: the whole diagram; summary: counts, exact fallbacks and construction time;
        /// npz: the diagram as named NumPy arrays (see the README); geojson: cells and Delaunay
        /// edges as GeoJSON features (lon/lat); svg, png: a picture (png needs -o).
        #[arg(long, value_enum, default_value = "json")]
        format: Format,
        /// Write to this file instead of standard output.
        #[arg(short, long)]
        output: Option<PathBuf>,
        #[command(flatten)]
        picture: picture::PictureArgs,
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
        /// Also draw I(G), the sphere with the diagram and C(G*) side by side, with matching
        /// labels, to this file (`.svg` or `.png`).
        #[arg(long, value_name = "OUT")]
        picture: Option<PathBuf>,
        /// Width of the picture in pixels (600 to 20000).
        #[arg(long, default_value_t = 1800, requires = "picture")]
        size: u32,
        /// Direction the picture is seen from, `LON,LAT` in degrees (default: obliquely
        /// from above the mean direction of the cap centres).
        #[arg(
            long,
            value_name = "LON,LAT",
            allow_hyphen_values = true,
            requires = "picture"
        )]
        centre: Option<String>,
    },
    /// Locate query points: CSV `cell,inside`, one row per point (the owning generator, and
    /// whether the point lies in the union of the caps).
    Locate {
        #[command(flatten)]
        input: InputArgs,
        /// CSV of query points with a header: lon,lat (degrees) or x,y,z; `-` reads
        /// standard input. A file ending in .npy is a float64 array, N x 3 (x,y,z) or
        /// N x 2 (lon,lat).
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
        /// json: area and arcs; geojson: the union as a (Multi)Polygon feature.
        #[arg(long, value_enum, default_value = "json")]
        format: QueryFormat,
        #[command(flatten)]
        query: QueryArgs,
    },
    /// The connected components of the union of the caps as JSON.
    Components {
        #[command(flatten)]
        input: InputArgs,
        /// json: a component number per row; geojson: one MultiPolygon feature per component.
        #[arg(long, value_enum, default_value = "json")]
        format: QueryFormat,
        #[command(flatten)]
        query: QueryArgs,
    },
    /// Write seeded benchmark caps (x,y,z,radius in radians) as .npy or CSV.
    Gen {
        /// equal, scaled, big or clustered (see the README).
        #[arg(value_enum)]
        case: gen::Case,
        /// Number of caps (`1e6` is accepted).
        n: String,
        /// Seed of the generator.
        #[arg(long, default_value_t = gen::DEFAULT_SEED)]
        seed: u64,
        /// Output file, ending in .npy or .csv.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Radii that give every cell a prescribed area: CSV of the input's columns plus `radius`
    /// and `area`; exit 0 converged, 1 not converged (best radii written), 2 bad input.
    Fit {
        #[command(flatten)]
        args: fit::FitArgs,
        /// The column of target areas (positive; scaled to sum to 4 pi).
        #[arg(long)]
        target: String,
    },
    /// Centroidal diagram with prescribed areas: Lloyd steps alternated with the area fit;
    /// CSV of the moved centres, their radii and areas.
    Relax {
        #[command(flatten)]
        args: fit::FitArgs,
        /// The column of target areas (equal areas without it).
        #[arg(long)]
        target: Option<String>,
        /// Lloyd steps.
        #[arg(long, default_value_t = 50)]
        iterations: usize,
    },
    /// Certify, exactly, that a diagram in slvd's JSON format (from any program) is the
    /// diagram of the caps; exit 0 when certified, 1 with the first violations.
    Verify {
        #[command(flatten)]
        input: InputArgs,
        /// The diagram as JSON (the format `slvd diagram` writes); `-` reads standard input.
        diagram: String,
        /// Largest distance allowed between a given vertex coordinate and the exact vertex
        /// (unit vectors, Euclidean).
        #[arg(long, default_value_t = spherical_laguerre::diagram::DEFAULT_TOLERANCE)]
        tolerance: f64,
        /// text: the outcome and the first violations; summary: one JSON object with counts.
        #[arg(long, value_enum, default_value = "text")]
        format: verify::VerifyFormat,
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
    /// The caps: CSV with a header (lon,lat in degrees, or X,Y as a GIS exports them, or
    /// x,y,z; and a radius column), GeoJSON Points with a radius property (.geojson, .json),
    /// or a float64 .npy array, N x 4 (x,y,z,radius) or N x 3 (lon,lat,radius); `-` reads
    /// standard input (CSV unless --input-format says otherwise).
    input: String,
    /// Unit of the radius. Default: the unit the radius column's name ends with (radius_km,
    /// radius_m, radius_deg, radius_rad), else deg. A unit that contradicts the column's
    /// name is an error.
    #[arg(long, value_enum)]
    radius_unit: Option<UnitArg>,
    /// The radius column (CSV) or property (GeoJSON). Default: `radius`, else the one
    /// `radius_<unit>` column.
    #[arg(long, visible_alias = "radius-column")]
    radius_property: Option<String>,
    /// The format of the caps file; auto: by its extension (.geojson or .json: GeoJSON,
    /// .npy: array, otherwise CSV).
    #[arg(long, value_enum, default_value = "auto")]
    input_format: InputFormat,
    /// Sphere radius in km, for radii in km or m and for areas in km^2.
    #[arg(long, default_value_t = EARTH_RADIUS_KM, allow_negative_numbers = true)]
    sphere_radius_km: f64,
}

#[derive(Clone, Copy, ValueEnum)]
enum UnitArg {
    Deg,
    Rad,
    Km,
    M,
}

impl From<UnitArg> for UnitName {
    fn from(unit: UnitArg) -> UnitName {
        match unit {
            UnitArg::Deg => UnitName::Deg,
            UnitArg::Rad => UnitName::Rad,
            UnitArg::Km => UnitName::Km,
            UnitArg::M => UnitName::M,
        }
    }
}

/// The format of an input file.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum InputFormat {
    Auto,
    Csv,
    Geojson,
    Npy,
}

impl InputFormat {
    /// The format of `path` when `self` is `Auto`: by the extension (standard input is CSV).
    pub(crate) fn of(self, path: &str) -> InputFormat {
        if self != InputFormat::Auto {
            return self;
        }
        let extension = std::path::Path::new(path)
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            _ if path == "-" => InputFormat::Csv,
            Some("npy") => InputFormat::Npy,
            Some("geojson" | "json") => InputFormat::Geojson,
            _ => InputFormat::Csv,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Clip,
    Hull,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    Json,
    Summary,
    Npz,
    Geojson,
    Svg,
    Png,
}

/// Output format of `union` and `components`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum QueryFormat {
    Json,
    Geojson,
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
    one_heap_for_all_threads();
    let cli = Cli::parse();
    QUIET.store(cli.quiet, Ordering::Relaxed);
    if let Err(failure) = set_threads(cli.threads) {
        eprintln!("slvd: {failure}");
        return ExitCode::from(2);
    }
    match run(cli.command) {
        Ok(code) => code,
        Err(failure) => {
            eprintln!("slvd: {failure}");
            ExitCode::from(2)
        }
    }
}

/// Size the global thread pool that the library's parallel stages run on.
fn set_threads(threads: Option<usize>) -> Result<(), Failure> {
    match threads {
        None => Ok(()),
        Some(0) => Err(Failure::Usage("--threads must be at least 1".into())),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Failure::Usage(format!("--threads {n}: {e}"))),
    }
}

fn run(command: Command) -> Result<ExitCode, Failure> {
    match command {
        Command::Demo { out, size } => demo::run(&out, size),
        Command::Diagram {
            input,
            method,
            format,
            output,
            picture,
        } => {
            if let Format::Svg | Format::Png = format {
                let settings = picture.picture()?;
                let table = input.read()?;
                let (diagram, _, _) = construct_consuming(table.caps, method.into());
                picture::write(&diagram, &settings, format == Format::Png, output.as_ref())?;
                return Ok(ExitCode::SUCCESS);
            }
            let mut table = input.read()?;
            // Only GeoJSON output reads the caps again.
            let (diagram, fallbacks, seconds) = if format == Format::Geojson {
                construct(&table.caps, method.into())
            } else {
                construct_consuming(std::mem::take(&mut table.caps), method.into())
            };
            let radius = input.sphere_radius()?;
            write_output(output.as_ref(), |out| {
                emit(&diagram, &table, radius, format, fallbacks, seconds, out)
            })?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Check { input } => {
            let table = input.read()?;
            check::run(&input.input, &table)
        }
        Command::Explain {
            input,
            picture,
            size,
            centre,
        } => {
            let request = match picture.as_deref() {
                None => None,
                Some(path) => Some(explain::PictureRequest {
                    path,
                    kind: explain::PictureKind::of(path)?,
                    width: picture::checked_size(size, 600)?,
                    towards: picture::centre_option(centre.as_deref())?,
                }),
            };
            let table = input.read()?;
            explain::run(&table, request)
        }
        Command::Locate {
            input,
            points,
            query,
        } => queries::locate(&input, &points, &query),
        Command::Union {
            input,
            contributions,
            format,
            query,
        } => queries::union(&input, contributions, format, &query),
        Command::Components {
            input,
            format,
            query,
        } => queries::components(&input, format, &query),
        Command::Gen {
            case,
            n,
            seed,
            output,
        } => gen::run(case, &n, seed, &output),
        Command::Fit { args, target } => fit::fit(&args, &target),
        Command::Relax {
            args,
            target,
            iterations,
        } => fit::relax_command(&args, target.as_deref(), iterations),
        Command::Verify {
            input,
            diagram,
            tolerance,
            format,
        } => verify::run(&input, &diagram, tolerance, format),
    }
}

fn emit<W: Write>(
    diagram: &Diagram,
    table: &CapTable,
    sphere_radius_km: f64,
    format: Format,
    fallbacks: ExactCounts,
    seconds: f64,
    out: W,
) -> std::io::Result<()> {
    match format {
        Format::Json => io::write_diagram_json(diagram, sphere_radius_km, out),
        Format::Summary => io::write_summary_json(
            &Summary::new(diagram, fallbacks, seconds, &table.radius),
            out,
        ),
        Format::Npz => io::write_diagram_npz(diagram, out),
        Format::Geojson => io::write_diagram_geojson(diagram, table, sphere_radius_km, out),
        // `run` sends pictures to `picture::write` before any diagram output.
        Format::Svg | Format::Png => Err(std::io::Error::other("a picture is not a text format")),
    }
}

/// Build the diagram of `caps` (at least one) and measure the construction: the exact
/// fallbacks it caused and its time in seconds, from the caps to the finished diagram. From
/// [`progress::CAPS`] caps on, a bar shows the stage on a terminal.
pub(crate) fn construct(caps: &[Cap], method: Method) -> (Diagram, ExactCounts, f64) {
    construct_planes(caps.len(), || Planes::new(caps), method)
}

/// [`construct`] of caps that are not needed afterwards: they are dropped once their planes
/// are made, so that the construction reuses their memory instead of adding to it.
pub(crate) fn construct_consuming(caps: Vec<Cap>, method: Method) -> (Diagram, ExactCounts, f64) {
    construct_planes(caps.len(), move || Planes::new(&caps), method)
}

/// [`construct`] of the `count` caps whose planes `prepare` makes.
fn construct_planes(
    count: usize,
    prepare: impl FnOnce() -> Planes,
    method: Method,
) -> (Diagram, ExactCounts, f64) {
    reuse_freed_memory();
    let bar = progress::Progress::new("diagram", 3, "stages", count >= progress::CAPS);
    let before = exact_counts();
    let start = Instant::now();
    bar.stage("preparing the caps");
    let planes = prepare();
    bar.advance(1);
    bar.stage(match method {
        Method::Clip => "clipping I(G) (Algorithm 1)",
        Method::Hull => "the hull of the dual points (Algorithm 2)",
    });
    let complex = spherical_laguerre::tiles::dual_complex(&planes, method);
    bar.advance(1);
    bar.stage("cells, edges and areas");
    let diagram = spherical_laguerre::diagram::build(planes, complex, method);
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
    /// How the radius is to be read.
    fn radius_spec(&self) -> Result<RadiusSpec, Failure> {
        Ok(RadiusSpec {
            column: self.radius_property.clone(),
            unit: self.radius_unit.map(UnitName::from),
            sphere_radius_km: self.sphere_radius()?,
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

    /// Read and validate the caps (at least one) in the format `--input-format` says. The
    /// sphere radius is checked whatever the unit, so that a wrong value is never silently
    /// accepted. When the unit of the radius is neither given nor named by the column, a note
    /// on standard error says that degrees were assumed.
    fn read(&self) -> Result<CapTable, Failure> {
        let spec = self.radius_spec()?;
        let table = match self.input_format.of(&self.input) {
            InputFormat::Npy => {
                if let Some(name) = &self.radius_property {
                    return Err(Failure::Usage(format!(
                        "--radius-property {name}: a .npy array has no column names"
                    )));
                }
                let choice = RadiusChoice::unnamed(&spec);
                let mut table = read_file(&self.input, |reader| {
                    io::read_caps_npy(reader, choice.cap_unit())
                })?;
                table.radius = choice;
                table
            }
            InputFormat::Geojson => {
                read_file(&self.input, |reader| io::read_caps_geojson(reader, &spec))?
            }
            InputFormat::Csv | InputFormat::Auto => {
                read_file(&self.input, |reader| io::read_caps_as(reader, &spec))?
            }
        };
        if table.radius.source == UnitSource::Default {
            note(&format!("radius: {}", table.radius.describe()));
        }
        Ok(table)
    }
}

/// Print a note on standard error, unless `--quiet`.
pub(crate) fn note(text: &str) {
    if !quiet() {
        eprintln!("slvd: note: {text}");
    }
}

/// Read query points from `path`: `.npy` or GeoJSON by the extension, CSV otherwise.
pub(crate) fn read_points(path: &str) -> Result<PointTable, Failure> {
    match InputFormat::Auto.of(path) {
        InputFormat::Npy => Ok(PointTable {
            points: read_file(path, |reader| io::read_points_npy(reader))?,
            extra: io::Columns::default(),
        }),
        InputFormat::Geojson => read_file(path, |reader| io::read_points_geojson(reader)),
        _ => read_file(path, |reader| io::read_points(reader)),
    }
}

/// Read sites (for `fit` and `relax`) from `path`: GeoJSON by the extension, CSV otherwise;
/// `value` names the column of positive values to read, if any.
pub(crate) fn read_sites(path: &str, value: Option<&str>) -> Result<SiteTable, Failure> {
    match InputFormat::Auto.of(path) {
        InputFormat::Geojson => read_file(path, |reader| io::read_sites_geojson(reader, value)),
        InputFormat::Npy => Err(Failure::Usage(format!(
            "{path}: fit and relax read CSV or GeoJSON sites, not a .npy array"
        ))),
        _ => read_file(path, |reader| io::read_sites(reader, value)),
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
