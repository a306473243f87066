//! CSV input: caps (`lon,lat` or `x,y,z`, plus `radius`) and query points (`lon,lat` or
//! `x,y,z`).
//!
//! Format: a header line naming the columns (case-insensitive, surrounding spaces ignored),
//! then one data row per line. `lon,lat` (also `longitude,latitude`) are degrees; `x,y,z` is
//! any non-zero vector (see [`Cap`] for what the cap keeps of it). When both sets are present, `lon,lat` is used.
//! `radius` is in the unit chosen by the caller. Fields may be quoted (`"Washington, D.C."`). Every other column is kept as text, per row,
//! so that later output formats can echo it (a station name, say). Lines starting with `#`
//! and blank lines are skipped and are not data rows. Every row must have as many fields as
//! the header.

use crate::cap::{lon_lat_to_vector, Cap, CapError, RadiusUnit};
use csv::{ByteRecord, ReaderBuilder, Trim};
use std::io::{BufRead, BufReader, Read};

/// Caps read from CSV, in data-row order, with the columns that were not used.
///
/// No output carries the unused columns yet (only the tests read them), hence the `allow`.
#[derive(Clone, Debug)]
#[allow(dead_code)]
pub struct CapTable {
    /// One cap per data row.
    pub caps: Vec<Cap>,
    /// Names of the unused columns, in header order.
    pub extra_columns: Vec<String>,
    /// Row-major values of the unused columns: row `i` owns
    /// `extra_values[i * extra_columns.len()..][..extra_columns.len()]`.
    extra_values: Vec<Box<str>>,
}

impl CapTable {
    /// The values of [`CapTable::extra_columns`] in data row `row`.
    #[allow(dead_code)]
    pub fn extra(&self, row: usize) -> &[Box<str>] {
        let width = self.extra_columns.len();
        &self.extra_values[row * width..(row + 1) * width]
    }
}

/// Why an input file could not be read. Row errors name the 0-based data row, the 1-based
/// file line and the column.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The input could not be opened or read (the message says which).
    #[error("{0}")]
    Read(String),
    #[error("line {line}: malformed CSV: {message}")]
    Malformed { line: u64, message: String },
    #[error("row {row} (line {line}): {fields} fields where the header has {expected}")]
    Ragged {
        row: u64,
        line: u64,
        fields: usize,
        expected: usize,
    },
    #[error("the header has no column `{0}`")]
    MissingColumn(&'static str),
    #[error("the header has neither `lon,lat` nor `x,y,z` columns")]
    NoCentreColumns,
    #[error("no data rows (only a header, comments or blank lines)")]
    Empty,
    #[error("row {row} (line {line}), column {column}: {problem}")]
    Row {
        row: u64,
        line: u64,
        column: String,
        problem: Problem,
    },
}

/// What is wrong with a value in a data row.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Problem {
    #[error("`{0}` is not a number")]
    NotANumber(String),
    #[error("{0}")]
    Cap(CapError),
    #[error("the vector is zero")]
    ZeroVector,
}

/// Where the centre of a row is read from.
enum CentreColumns {
    LonLat { lon: usize, lat: usize },
    Vector { xyz: [usize; 3] },
}

/// The header's columns, resolved.
struct Layout {
    names: Vec<String>,
    centre: CentreColumns,
    radius: Option<usize>,
}

impl Layout {
    fn new(names: Vec<String>, needs_radius: bool) -> Result<Layout, InputError> {
        let find = |wanted: &[&str]| {
            names
                .iter()
                .position(|n| wanted.iter().any(|w| n.eq_ignore_ascii_case(w)))
        };
        let centre = match (
            find(&["lon", "longitude"]),
            find(&["lat", "latitude"]),
            [find(&["x"]), find(&["y"]), find(&["z"])],
        ) {
            (Some(lon), Some(lat), _) => CentreColumns::LonLat { lon, lat },
            (_, _, [Some(x), Some(y), Some(z)]) => CentreColumns::Vector { xyz: [x, y, z] },
            (Some(_), None, _) => return Err(InputError::MissingColumn("lat")),
            (None, Some(_), _) => return Err(InputError::MissingColumn("lon")),
            _ => return Err(InputError::NoCentreColumns),
        };
        let radius = if needs_radius {
            Some(find(&["radius"]).ok_or(InputError::MissingColumn("radius"))?)
        } else {
            None
        };
        Ok(Layout {
            names,
            centre,
            radius,
        })
    }

    fn used(&self, column: usize) -> bool {
        let centre = match self.centre {
            CentreColumns::LonLat { lon, lat } => column == lon || column == lat,
            CentreColumns::Vector { xyz } => xyz.contains(&column),
        };
        centre || self.radius == Some(column)
    }

    /// The column a cap error is about.
    fn column_of(&self, error: &CapError) -> String {
        let name = |k: usize| self.names[k].clone();
        match (&self.centre, error) {
            (_, CapError::NegativeRadius(_) | CapError::RadiusTooLarge { .. })
            | (_, CapError::BadSphereRadius(_))
            | (_, CapError::NotFinite { what: "radius", .. }) => {
                self.radius.map(name).unwrap_or_else(|| "radius".into())
            }
            (
                CentreColumns::LonLat { lon, .. },
                CapError::NotFinite {
                    what: "longitude", ..
                },
            ) => name(*lon),
            (CentreColumns::LonLat { lat, .. }, _) => name(*lat),
            (CentreColumns::Vector { xyz }, CapError::NotFinite { what, .. }) => {
                let k = ["x", "y", "z"].iter().position(|w| w == what).unwrap_or(0);
                name(xyz[k])
            }
            (CentreColumns::Vector { xyz }, _) => xyz.map(name).join(","),
        }
    }
}

/// One data row being read: its numbers and where it is.
struct RowReader<'a> {
    layout: &'a Layout,
    record: &'a ByteRecord,
    row: u64,
    line: u64,
}

impl RowReader<'_> {
    fn error(&self, column: String, problem: Problem) -> InputError {
        InputError::Row {
            row: self.row,
            line: self.line,
            column,
            problem,
        }
    }

    fn number(&self, column: usize) -> Result<f64, InputError> {
        let field = &self.record[column];
        std::str::from_utf8(field)
            .ok()
            .and_then(|text| text.parse::<f64>().ok())
            .ok_or_else(|| {
                let text = String::from_utf8_lossy(field).into_owned();
                self.error(self.layout.names[column].clone(), Problem::NotANumber(text))
            })
    }

    fn cap_error(&self, error: CapError) -> InputError {
        self.error(self.layout.column_of(&error), Problem::Cap(error))
    }

    /// The centre: a unit vector for `lon,lat`, the raw vector for `x,y,z`.
    fn centre(&self) -> Result<[f64; 3], InputError> {
        match self.layout.centre {
            CentreColumns::LonLat { lon, lat } => {
                let (lon, lat) = (self.number(lon)?, self.number(lat)?);
                lon_lat_to_vector(lon, lat).map_err(|e| self.cap_error(e))
            }
            CentreColumns::Vector { xyz } => {
                let mut v = [0.0; 3];
                for (value, &column) in v.iter_mut().zip(&xyz) {
                    *value = self.number(column)?;
                }
                Ok(v)
            }
        }
    }

    fn cap(&self, unit: RadiusUnit) -> Result<Cap, InputError> {
        let centre = self.centre()?;
        let radius_column = self
            .layout
            .radius
            .expect("bug: reading a cap without a radius column");
        let radius = self.number(radius_column)?;
        Cap::from_vector(centre, radius, unit).map_err(|e| self.cap_error(e))
    }

    fn point(&self) -> Result<[f64; 3], InputError> {
        let v = self.centre()?;
        if let Some(bad) = v.iter().position(|x| !x.is_finite()) {
            let what = ["x", "y", "z"][bad];
            return Err(self.cap_error(CapError::NotFinite {
                what,
                value: v[bad],
            }));
        }
        if v.iter().any(|&x| x != 0.0) {
            return Ok(v);
        }
        let column = match self.layout.centre {
            CentreColumns::Vector { xyz } => xyz.map(|k| self.layout.names[k].clone()),
            CentreColumns::LonLat { .. } => unreachable!("bug: lon,lat gave a zero vector"),
        };
        Err(self.error(column.join(","), Problem::ZeroVector))
    }
}

/// The input without its comment and blank lines, remembering the file line of every line it
/// passes on (so that the CSV reader's line numbers can be mapped back to the file's). Lines
/// inside a quoted field that spans lines are always passed on.
struct LineFilter<R> {
    inner: BufReader<R>,
    line: Vec<u8>,
    position: usize,
    file_line: u64,
    /// `kept[k]` is the file line (1-based) of the `k`-th line passed on.
    kept: Vec<u64>,
    in_quotes: bool,
}

impl<R: Read> LineFilter<R> {
    fn new(input: R) -> LineFilter<R> {
        LineFilter {
            inner: BufReader::with_capacity(1 << 16, input),
            line: Vec::new(),
            position: 0,
            file_line: 0,
            kept: Vec::new(),
            in_quotes: false,
        }
    }
}

impl<R> LineFilter<R> {
    /// The file line of line `line` (1-based) of the filtered text.
    fn original_line(&self, line: u64) -> u64 {
        let index = line.saturating_sub(1) as usize;
        self.kept.get(index).copied().unwrap_or(self.file_line)
    }
}

impl<R: Read> Read for LineFilter<R> {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        while self.position == self.line.len() {
            self.line.clear();
            self.position = 0;
            if self.inner.read_until(b'\n', &mut self.line)? == 0 {
                return Ok(0);
            }
            self.file_line += 1;
            if !self.in_quotes {
                let text = self.line.trim_ascii();
                if text.is_empty() || text.starts_with(b"#") {
                    self.line.clear();
                    continue;
                }
            }
            self.kept.push(self.file_line);
            let quotes = self.line.iter().filter(|&&b| b == b'"').count();
            self.in_quotes ^= quotes % 2 == 1;
        }
        let count = buffer.len().min(self.line.len() - self.position);
        buffer[..count].copy_from_slice(&self.line[self.position..self.position + count]);
        self.position += count;
        Ok(count)
    }
}

/// Read every data row of `input`, calling `each` with the resolved layout and the row.
fn for_each_row<R: Read>(
    input: R,
    needs_radius: bool,
    mut each: impl FnMut(&RowReader<'_>) -> Result<(), InputError>,
) -> Result<Layout, InputError> {
    let mut reader = ReaderBuilder::new()
        .trim(Trim::All)
        .flexible(true)
        .has_headers(true)
        .from_reader(LineFilter::new(input));
    let header = match reader.byte_headers() {
        Ok(header) => header,
        Err(error) => return Err(csv_error(error, reader.get_ref())),
    };
    if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
        return Err(InputError::NoCentreColumns);
    }
    let names = header
        .iter()
        .map(|name| String::from_utf8_lossy(name).into_owned())
        .collect();
    let layout = Layout::new(names, needs_radius)?;
    let mut record = ByteRecord::new();
    let mut row = 0u64;
    loop {
        match reader.read_byte_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(error) => return Err(csv_error(error, reader.get_ref())),
        }
        let line = reader
            .get_ref()
            .original_line(record.position().map_or(0, |p| p.line()));
        if record.len() != layout.names.len() {
            return Err(InputError::Ragged {
                row,
                line,
                fields: record.len(),
                expected: layout.names.len(),
            });
        }
        each(&RowReader {
            layout: &layout,
            record: &record,
            row,
            line,
        })?;
        row += 1;
    }
    if row == 0 {
        return Err(InputError::Empty);
    }
    Ok(layout)
}

fn csv_error<R>(error: csv::Error, filter: &LineFilter<R>) -> InputError {
    let line = filter.original_line(error.position().map_or(0, |p| p.line()));
    match error.into_kind() {
        csv::ErrorKind::Io(e) => InputError::Read(format!("cannot read: {e}")),
        csv::ErrorKind::Utf8 { err, .. } => InputError::Malformed {
            line,
            message: err.to_string(),
        },
        other => InputError::Malformed {
            line,
            message: format!("{other:?}"),
        },
    }
}

/// Caps from CSV with a `radius` column in `unit`.
pub fn read_caps<R: Read>(input: R, unit: RadiusUnit) -> Result<CapTable, InputError> {
    let mut caps = Vec::new();
    let mut extra_values = Vec::new();
    let layout = for_each_row(input, true, |row| {
        caps.push(row.cap(unit)?);
        for (k, field) in row.record.iter().enumerate() {
            if !row.layout.used(k) {
                extra_values.push(String::from_utf8_lossy(field).into());
            }
        }
        Ok(())
    })?;
    let extra_columns = (0..layout.names.len())
        .filter(|&k| !layout.used(k))
        .map(|k| layout.names[k].clone())
        .collect();
    Ok(CapTable {
        caps,
        extra_columns,
        extra_values,
    })
}

/// Query points from CSV with `lon,lat` (unit vectors) or `x,y,z` (the given non-zero
/// vectors, not normalised: the query is their exact direction).
pub fn read_points<R: Read>(input: R) -> Result<Vec<[f64; 3]>, InputError> {
    let mut points = Vec::new();
    for_each_row(input, false, |row| {
        points.push(row.point()?);
        Ok(())
    })?;
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: RadiusUnit = RadiusUnit::Degrees;

    fn caps(text: &str) -> Result<CapTable, InputError> {
        read_caps(text.as_bytes(), DEG)
    }

    fn row_error(text: &str) -> (u64, u64, String, Problem) {
        match caps(text) {
            Err(InputError::Row {
                row,
                line,
                column,
                problem,
            }) => (row, line, column, problem),
            other => panic!("expected a row error, got {other:?}"),
        }
    }

    #[test]
    fn lon_lat_with_comments_blank_lines_and_extra_columns() {
        let table =
            caps("# stations\nname,lon,lat,radius\n\nA,0,90,1\n# skip\n B , 90 , 0 , 2\n").unwrap();
        assert_eq!(table.caps.len(), 2);
        assert_eq!(table.caps[0].centre(), [0.0, 0.0, 1.0]);
        assert_eq!(table.caps[1].centre(), [0.0, 1.0, 0.0]);
        assert_eq!(table.extra_columns, vec!["name".to_string()]);
        assert_eq!(&*table.extra(1)[0], "B");
    }

    #[test]
    fn xyz_is_normalised_and_radians_are_read() {
        let table = read_caps("x,y,z,radius\n0,0,2,0.5\n".as_bytes(), RadiusUnit::Radians).unwrap();
        assert_eq!(table.caps[0].centre(), [0.0, 0.0, 1.0]);
        assert_eq!(table.caps[0].radius(), 0.5);
    }

    #[test]
    fn errors_name_row_line_and_column() {
        let (row, line, column, problem) = row_error("lon,lat,radius\n0,0,1\n# c\n0,x,1\n");
        assert_eq!((row, line, column.as_str()), (1, 4, "lat"));
        assert_eq!(problem, Problem::NotANumber("x".into()));
        let (_, _, column, _) = row_error("lon,lat,radius\n0,95,1\n");
        assert_eq!(column, "lat");
        let (_, _, column, _) = row_error("lon,lat,radius\nnan,0,1\n");
        assert_eq!(column, "lon");
        let (_, _, column, _) = row_error("lon,lat,radius\n0,0,90\n");
        assert_eq!(column, "radius");
        let (_, _, column, _) = row_error("lon,lat,radius\n0,0,-1\n");
        assert_eq!(column, "radius");
        let (_, _, column, _) = row_error("x,y,z,radius\n0,0,0,1\n");
        assert_eq!(column, "x,y,z");
        let (_, _, column, _) = row_error("x,y,z,radius\n0,inf,0,1\n");
        assert_eq!(column, "y");
    }

    #[test]
    fn quoted_fields_keep_line_numbers() {
        let text = "name,lon,lat,radius\n\"Washington, D.C.\",-77,38.9,1\n\"two\n# lines\",0,0,1\n\n0,0,x,1\n";
        let (row, line, column, _) = row_error(text);
        assert_eq!((row, line, column.as_str()), (2, 6, "lat"));
        let table = caps(&text.replace(",x,", ",5,")).unwrap();
        assert_eq!(&*table.extra(1)[0], "two\n# lines");
    }

    #[test]
    fn structural_errors() {
        assert!(matches!(caps("lon,lat,radius\n"), Err(InputError::Empty)));
        assert!(matches!(caps(""), Err(InputError::NoCentreColumns)));
        assert!(matches!(
            caps("lon,lat\n0,0\n"),
            Err(InputError::MissingColumn("radius"))
        ));
        assert!(matches!(
            caps("lon,radius\n0,0\n"),
            Err(InputError::MissingColumn("lat"))
        ));
        assert!(matches!(
            caps("lon,lat,radius\n0,0,1\n0,0\n"),
            Err(InputError::Ragged {
                row: 1,
                line: 3,
                fields: 2,
                expected: 3
            })
        ));
    }

    #[test]
    fn points() {
        let points = read_points("lon,lat\n0,0\n180,0\n".as_bytes()).unwrap();
        assert_eq!(points, vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]);
        assert!(matches!(
            read_points("x,y,z\n0,0,0\n".as_bytes()),
            Err(InputError::Row {
                problem: Problem::ZeroVector,
                ..
            })
        ));
    }
}
