//! CSV input: caps (`lon,lat` or `x,y,z`, plus `radius`) and query points (`lon,lat` or
//! `x,y,z`).
//!
//! Format: a header line naming the columns (case-insensitive, surrounding spaces ignored),
//! then one data row per line. `lon,lat` (also `longitude,latitude`) are degrees; `x,y,z` is
//! any non-zero vector (see [`Cap`] for what the cap keeps of it). When both sets are present,
//! `lon,lat` is used; `X,Y` without `Z` (a GIS export) is longitude, latitude in degrees. The
//! radius column and its unit are chosen as `radius_column` says. Fields may be quoted
//! (`"Washington, D.C."`). Every other column is kept as text, per row, so that the outputs
//! can echo it (a station name, say). Lines starting with `#` and blank lines are skipped and
//! are not data rows. Every row must have as many fields as the header.
//!
//! Fields are separated by commas, or by semicolons when the header line has semicolons and
//! no comma (a spreadsheet export in a locale with decimal commas); numbers in such a file may
//! then be written with a decimal comma (`12,5`).

use super::radius_column::{self, RadiusChoice, RadiusSpec};
use crate::cap::{lon_lat_to_vector, Cap, CapError, RadiusUnit};
use std::io::Read;

/// The columns of an input that no geometry was read from, kept per row for the outputs.
#[derive(Clone, Debug, Default)]
pub struct Columns {
    /// Their names, in input order.
    pub names: Vec<String>,
    /// Row-major text values: row `i` owns `text[i * names.len()..][..names.len()]`.
    text: Vec<Box<str>>,
    /// The same values as JSON (strings quoted, numbers as numbers), when they came from JSON.
    json: Option<Vec<Box<str>>>,
}

impl Columns {
    /// Columns from their names and row-major values (text, and JSON when read from JSON).
    pub(crate) fn new(
        names: Vec<String>,
        text: Vec<Box<str>>,
        json: Option<Vec<Box<str>>>,
    ) -> Columns {
        Columns { names, text, json }
    }

    /// The values of row `row` as text.
    pub fn text(&self, row: usize) -> &[Box<str>] {
        let width = self.names.len();
        &self.text[row * width..(row + 1) * width]
    }

    /// The values of row `row` as JSON, when they were read from JSON.
    pub fn json(&self, row: usize) -> Option<&[Box<str>]> {
        let width = self.names.len();
        self.json
            .as_ref()
            .map(|json| &json[row * width..(row + 1) * width])
    }

    /// The first of the columns named (case-insensitively) one of `wanted`, in that order.
    pub fn find(&self, wanted: &[&str]) -> Option<usize> {
        wanted
            .iter()
            .find_map(|w| self.names.iter().position(|n| n.eq_ignore_ascii_case(w)))
    }
}

/// Caps read from an input, in data-row order, with the columns that were not used.
#[derive(Clone, Debug)]
pub struct CapTable {
    /// One cap per data row.
    pub caps: Vec<Cap>,
    /// The columns that were not used, per row.
    pub extra: Columns,
    /// The radius column read and its unit.
    pub radius: RadiusChoice,
}

impl CapTable {
    /// A table of caps without other columns (read from a binary array).
    pub(crate) fn from_caps(caps: Vec<Cap>, radius: RadiusChoice) -> CapTable {
        CapTable {
            caps,
            extra: Columns::default(),
            radius,
        }
    }
}

/// Query points read from an input, in data-row order, with the columns that were not used.
#[derive(Clone, Debug)]
pub struct PointTable {
    /// One direction per data row (not normalised: the exact direction given).
    pub points: Vec<[f64; 3]>,
    /// The columns that were not used, per row.
    pub extra: Columns,
}

/// Why an input file could not be read. Row errors name the 0-based data row, the 1-based
/// file line and the column.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The input could not be opened or read (the message says which).
    #[error("{0}")]
    Read(String),
    /// A CSV syntax error or a bad header; `row` is `None` on the header line.
    #[error("{}line {line}{}, column {column}: {message}", row.map_or(String::new(), |r| format!("row {r} (")), if row.is_some() { ")" } else { "" })]
    Malformed {
        row: Option<u64>,
        line: u64,
        column: String,
        message: String,
    },
    #[error("the input is empty (no header line)")]
    EmptyFile,
    #[error("no header line (only comments or blank lines)")]
    NoHeader,
    #[error("row {row} (line {line}): {fields} fields where the header has {expected}")]
    Ragged {
        row: u64,
        line: u64,
        fields: usize,
        expected: usize,
    },
    #[error("the header has no column `{0}`")]
    MissingColumn(&'static str),
    #[error("the header has no column `{0}`")]
    MissingNamedColumn(String),
    #[error(
        "no radius column: expected `radius` (or one of radius_km, radius_deg, radius_rad, \
         radius_m), or name it with --radius-property"
    )]
    NoRadiusColumn,
    #[error("several radius columns ({}): choose one with --radius-property", .0.join(", "))]
    AmbiguousRadius(Vec<String>),
    #[error(
        "the radius column `{column}` says {named} but --radius-unit {flag} was given: drop the \
         flag, or rename the column"
    )]
    UnitConflict {
        column: String,
        named: &'static str,
        flag: &'static str,
    },
    /// A GeoJSON feature that is not a point with a radius (`feature` counts from 0).
    #[error("feature {feature}: {problem}")]
    Feature { feature: u64, problem: String },
    #[error(
        "the header has neither `lon,lat` (or `longitude,latitude`, or `X,Y` as exported by a \
         GIS) nor `x,y,z` columns"
    )]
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
    /// A binary array (`.npy`) that is not what the command reads (the message says why).
    #[error("{0}")]
    Array(String),
    /// A bad value in row `row` of a binary array (no lines there).
    #[error("row {row}, column {column}: {problem}")]
    ArrayRow {
        row: u64,
        column: &'static str,
        problem: Problem,
    },
}

/// What is wrong with a value in a data row.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Problem {
    #[error("`{0}` is not a number")]
    NotANumber(String),
    #[error("`{0}` is too large for a 64-bit float")]
    TooLarge(String),
    #[error("{0}")]
    Cap(CapError),
    #[error("the vector is zero")]
    ZeroVector,
    #[error("{0} is not a finite positive number")]
    NotPositive(f64),
}

/// `text` for a message: as it is up to 40 characters, otherwise its start and its length.
fn shortened(text: &str) -> String {
    if text.chars().count() <= 40 {
        return text.to_string();
    }
    let start: String = text.chars().take(24).collect();
    format!("{start}... ({} characters)", text.chars().count())
}

/// Whether `text` (a number Rust parses) spells infinity rather than overflowing to it.
fn names_infinity(text: &str) -> bool {
    let t = text.trim_start_matches(['+', '-']);
    t.eq_ignore_ascii_case("inf") || t.eq_ignore_ascii_case("infinity")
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
    /// `X,Y` read as longitude, latitude.
    xy_degrees: bool,
    radius: Option<(usize, RadiusChoice)>,
    /// Whether numbers may have a decimal comma (a `;`-separated file).
    decimal_comma: bool,
}

impl Layout {
    fn new(
        names: Vec<String>,
        radius: Option<&RadiusSpec>,
        decimal_comma: bool,
    ) -> Result<Layout, InputError> {
        let find = |wanted: &[&str]| {
            names
                .iter()
                .position(|n| wanted.iter().any(|w| n.eq_ignore_ascii_case(w)))
        };
        let mut xy_degrees = false;
        let centre = match (
            find(&["lon", "longitude"]),
            find(&["lat", "latitude"]),
            [find(&["x"]), find(&["y"]), find(&["z"])],
        ) {
            (Some(lon), Some(lat), _) => CentreColumns::LonLat { lon, lat },
            (_, _, [Some(x), Some(y), Some(z)]) => CentreColumns::Vector { xyz: [x, y, z] },
            (Some(_), None, _) => return Err(InputError::MissingColumn("lat")),
            (None, Some(_), _) => return Err(InputError::MissingColumn("lon")),
            (None, None, [Some(lon), Some(lat), None]) => {
                xy_degrees = true;
                CentreColumns::LonLat { lon, lat }
            }
            _ => return Err(InputError::NoCentreColumns),
        };
        let radius = radius
            .map(|spec| radius_column::choose(&names, spec))
            .transpose()?;
        Ok(Layout {
            names,
            centre,
            xy_degrees,
            radius,
            decimal_comma,
        })
    }

    fn radius_index(&self) -> Option<usize> {
        self.radius.as_ref().map(|(k, _)| *k)
    }

    fn used(&self, column: usize) -> bool {
        let centre = match self.centre {
            CentreColumns::LonLat { lon, lat } => column == lon || column == lat,
            CentreColumns::Vector { xyz } => xyz.contains(&column),
        };
        centre || self.radius_index() == Some(column)
    }

    /// The columns that were not used, with the values `each_row` collected.
    fn unused(&self, text: Vec<Box<str>>) -> Columns {
        let names = (0..self.names.len())
            .filter(|&k| !self.used(k))
            .map(|k| self.names[k].clone())
            .collect();
        Columns::new(names, text, None)
    }

    /// The column a cap error is about.
    fn column_of(&self, error: &CapError) -> String {
        let name = |k: usize| {
            if self.xy_degrees {
                format!(
                    "{} (X,Y are read as longitude,latitude in degrees)",
                    self.names[k]
                )
            } else {
                self.names[k].clone()
            }
        };
        match (&self.centre, error) {
            (_, CapError::NegativeRadius(_) | CapError::RadiusTooLarge { .. })
            | (_, CapError::BadSphereRadius(_))
            | (_, CapError::NotFinite { what: "radius", .. }) => self
                .radius_index()
                .map(|k| self.names[k].clone())
                .unwrap_or_else(|| "radius".into()),
            (
                CentreColumns::LonLat { lon, .. },
                CapError::NotFinite {
                    what: "longitude", ..
                }
                | CapError::LongitudeOutOfRange(_),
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
    record: &'a Records<'a>,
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
        let text = self.record.field(column);
        let name = || self.layout.names[column].clone();
        let parsed = if self.layout.decimal_comma && text.contains(',') && !text.contains('.') {
            text.replacen(',', ".", 1).parse::<f64>()
        } else {
            text.parse::<f64>()
        };
        match parsed {
            Err(_) => Err(self.error(name(), Problem::NotANumber(shortened(text)))),
            Ok(value) if value.is_infinite() && !names_infinity(text) => {
                Err(self.error(name(), Problem::TooLarge(shortened(text))))
            }
            Ok(value) => Ok(value),
        }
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

    fn cap(&self) -> Result<Cap, InputError> {
        let centre = self.centre()?;
        let (column, choice) = self
            .layout
            .radius
            .as_ref()
            .expect("bug: reading a cap without a radius column");
        let radius = choice.value(self.number(*column)?);
        Cap::from_vector(centre, radius, choice.cap_unit()).map_err(|e| self.cap_error(e))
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

/// A syntax error of the CSV text: the file line, the 0-based field and what is wrong.
struct SyntaxError {
    line: u64,
    field: usize,
    message: String,
}

/// A strict CSV reader over the whole input (RFC 4180 with surrounding spaces trimmed).
///
/// Lines end in `\n`, `\r\n` or a lone `\r`, and every one of them counts as a file line.
/// Lines that are blank or whose first non-space byte is `#` are skipped between records. A
/// field is either unquoted (no `"` inside) or wholly quoted (`""` is a quote; it may span
/// lines); after a closing quote only spaces may come before the next `,` or the line end.
/// Every field and every skipped comment must be UTF-8.
struct Records<'a> {
    data: &'a [u8],
    position: usize,
    line: u64,
    /// The fields of the current record: their text, one after the other, and their ends.
    text: String,
    ends: Vec<usize>,
    /// The file line where the current record starts.
    record_line: u64,
    /// The field separator: `,`, or `;`.
    delimiter: u8,
}

fn is_space(b: u8) -> bool {
    b == b' ' || b == b'\t'
}

impl<'a> Records<'a> {
    fn new(data: &'a [u8]) -> Records<'a> {
        Records {
            data,
            position: 0,
            line: 1,
            text: String::new(),
            ends: Vec::new(),
            record_line: 0,
            delimiter: b',',
        }
    }

    /// Use `;` as the field separator when the next record's first line has semicolons and no
    /// comma (call before reading the header); whether it does.
    fn detect_semicolons(&mut self) -> Result<bool, SyntaxError> {
        if !self.skip_ignored_lines()? {
            return Ok(false);
        }
        let rest = &self.data[self.position..];
        let end = rest
            .iter()
            .position(|&b| b == b'\n' || b == b'\r')
            .unwrap_or(rest.len());
        let line = &rest[..end];
        let semicolons = line.contains(&b';') && !line.contains(&b',');
        if semicolons {
            self.delimiter = b';';
        }
        Ok(semicolons)
    }

    fn peek(&self) -> Option<u8> {
        self.data.get(self.position).copied()
    }

    /// Consume a line end at the current position, if there is one.
    fn line_end(&mut self) -> bool {
        match self.peek() {
            Some(b'\n') => self.position += 1,
            Some(b'\r') => {
                self.position += 1;
                if self.peek() == Some(b'\n') {
                    self.position += 1;
                }
            }
            _ => return false,
        }
        self.line += 1;
        true
    }

    /// Skip blank and comment lines; `false` at the end of the input.
    fn skip_ignored_lines(&mut self) -> Result<bool, SyntaxError> {
        loop {
            let start = self.position;
            while self.peek().is_some_and(is_space) {
                self.position += 1;
            }
            match self.peek() {
                None => return Ok(false),
                Some(b'#') => {
                    while !matches!(self.peek(), None | Some(b'\n' | b'\r')) {
                        self.position += 1;
                    }
                    if std::str::from_utf8(&self.data[start..self.position]).is_err() {
                        return Err(SyntaxError {
                            line: self.line,
                            field: 0,
                            message: "a comment line with bytes that are not UTF-8".into(),
                        });
                    }
                    self.line_end();
                }
                Some(b'\n' | b'\r') => {
                    self.line_end();
                }
                Some(_) => {
                    self.position = start;
                    return Ok(true);
                }
            }
        }
    }

    /// Read the next record into `text` / `ends`; `false` at the end of the input.
    fn next(&mut self) -> Result<bool, SyntaxError> {
        self.text.clear();
        self.ends.clear();
        if !self.skip_ignored_lines()? {
            return Ok(false);
        }
        self.record_line = self.line;
        let mut field = Vec::new();
        loop {
            field.clear();
            let index = self.ends.len();
            let error = |line: u64, message: &str| SyntaxError {
                line,
                field: index,
                message: message.into(),
            };
            while self.peek().is_some_and(is_space) {
                self.position += 1;
            }
            if self.peek() == Some(b'"') {
                let opened = self.line;
                self.position += 1;
                loop {
                    match self.peek() {
                        None => return Err(error(opened, "the quote opened here is never closed")),
                        Some(b'"') if self.data.get(self.position + 1) == Some(&b'"') => {
                            field.push(b'"');
                            self.position += 2;
                        }
                        Some(b'"') => {
                            self.position += 1;
                            break;
                        }
                        Some(b'\n' | b'\r') => {
                            let start = self.position;
                            self.line_end();
                            field.extend_from_slice(&self.data[start..self.position]);
                        }
                        Some(b) => {
                            field.push(b);
                            self.position += 1;
                        }
                    }
                }
                while self.peek().is_some_and(is_space) {
                    self.position += 1;
                }
                if !matches!(self.peek(), None | Some(b'\n' | b'\r'))
                    && self.peek() != Some(self.delimiter)
                {
                    return Err(error(self.line, "text after the closing quote of a field"));
                }
            } else {
                while let Some(b) = self.peek() {
                    match b {
                        b'\n' | b'\r' => break,
                        _ if b == self.delimiter => break,
                        b'"' => {
                            return Err(error(
                                self.line,
                                "a quote inside an unquoted field (quote the whole field)",
                            ))
                        }
                        _ => {
                            field.push(b);
                            self.position += 1;
                        }
                    }
                }
                while field.last().is_some_and(|&b| is_space(b)) {
                    field.pop();
                }
            }
            match std::str::from_utf8(&field) {
                Ok(text) => self.text.push_str(text),
                Err(_) => return Err(error(self.line, "bytes that are not UTF-8")),
            }
            self.ends.push(self.text.len());
            if self.peek() == Some(self.delimiter) {
                self.position += 1;
                continue;
            }
            self.line_end();
            return Ok(true);
        }
    }

    fn len(&self) -> usize {
        self.ends.len()
    }

    fn field(&self, k: usize) -> &str {
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        &self.text[start..self.ends[k]]
    }
}

/// How a message names field `k` (0-based) of a header: by its name, or by its position
/// when the header leaves it blank or has no such field.
fn column_label(names: &[String], k: usize) -> String {
    match names.get(k) {
        Some(name) if !name.trim().is_empty() => name.clone(),
        Some(_) => format!("{} (unnamed)", k + 1),
        None => format!("{}", k + 1),
    }
}

/// Read every data row of `input`, calling `each` with the resolved layout and the row.
fn for_each_row<R: Read>(
    mut input: R,
    radius: Option<&RadiusSpec>,
    mut each: impl FnMut(&RowReader<'_>) -> Result<(), InputError>,
) -> Result<Layout, InputError> {
    let mut data = Vec::new();
    input
        .read_to_end(&mut data)
        .map_err(|e| InputError::Read(format!("cannot read: {e}")))?;
    if data.is_empty() {
        return Err(InputError::EmptyFile);
    }
    let mut records = Records::new(&data);
    let header_error = |e: SyntaxError| InputError::Malformed {
        row: None,
        line: e.line,
        column: format!("{}", e.field + 1),
        message: e.message,
    };
    let semicolons = records.detect_semicolons().map_err(header_error)?;
    if !records.next().map_err(header_error)? {
        return Err(InputError::NoHeader);
    }
    let header_line = records.record_line;
    let names: Vec<String> = (0..records.len())
        .map(|k| records.field(k).to_string())
        .collect();
    for (k, name) in names.iter().enumerate() {
        if let Some(first) = names[..k].iter().position(|n| n.eq_ignore_ascii_case(name)) {
            return Err(InputError::Malformed {
                row: None,
                line: header_line,
                column: column_label(&names, k),
                message: format!(
                    "the header names this column twice (fields {} and {}): which one is meant?",
                    first + 1,
                    k + 1
                ),
            });
        }
    }
    let layout = Layout::new(names, radius, semicolons)?;
    let mut row = 0u64;
    loop {
        let more = records.next().map_err(|e| InputError::Malformed {
            row: Some(row),
            line: e.line,
            column: column_label(&layout.names, e.field),
            message: e.message,
        })?;
        if !more {
            break;
        }
        let line = records.record_line;
        if records.len() != layout.names.len() {
            return Err(InputError::Ragged {
                row,
                line,
                fields: records.len(),
                expected: layout.names.len(),
            });
        }
        each(&RowReader {
            layout: &layout,
            record: &records,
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

/// Caps from CSV with a `radius` column (or the one `radius_<unit>` column) in `unit`.
pub fn read_caps<R: Read>(input: R, unit: RadiusUnit) -> Result<CapTable, InputError> {
    read_caps_as(input, &RadiusSpec::in_unit(unit))
}

/// Caps from CSV, the radius column and its unit chosen as `radius` says.
pub fn read_caps_as<R: Read>(input: R, radius: &RadiusSpec) -> Result<CapTable, InputError> {
    let mut caps = Vec::new();
    let mut extra_values = Vec::new();
    let layout = for_each_row(input, Some(radius), |row| {
        caps.push(row.cap()?);
        for k in 0..row.record.len() {
            if !row.layout.used(k) {
                extra_values.push(row.record.field(k).into());
            }
        }
        Ok(())
    })?;
    let extra = layout.unused(extra_values);
    Ok(CapTable {
        caps,
        extra,
        radius: layout.radius.expect("bug: caps were read with a radius").1,
    })
}

/// Sites read from CSV: a centre per row, optionally a positive value per row (an area target),
/// and every field as text, so that outputs can echo the input.
#[derive(Clone, Debug)]
pub struct SiteTable {
    /// The header's column names, in order.
    pub columns: Vec<String>,
    /// Unit centre per data row.
    pub centres: Vec<[f64; 3]>,
    /// The value column, when one was asked for.
    pub values: Option<Vec<f64>>,
    /// Whether the centres came from `lon,lat` (otherwise from `x,y,z`).
    pub lon_lat: bool,
    /// The indices of the centre columns in `columns`.
    pub centre_columns: Vec<usize>,
    fields: Vec<Box<str>>,
}

impl SiteTable {
    /// A table from its parts (see the fields); `fields` is row-major.
    pub(crate) fn new(
        columns: Vec<String>,
        centres: Vec<[f64; 3]>,
        values: Option<Vec<f64>>,
        lon_lat: bool,
        centre_columns: Vec<usize>,
        fields: Vec<Box<str>>,
    ) -> SiteTable {
        SiteTable {
            columns,
            centres,
            values,
            lon_lat,
            centre_columns,
            fields,
        }
    }

    /// Every field of data row `row`, in header order.
    pub fn fields(&self, row: usize) -> &[Box<str>] {
        let width = self.columns.len();
        &self.fields[row * width..(row + 1) * width]
    }
}

/// Sites from CSV with `lon,lat` or `x,y,z` and, when `value_column` names one, a column of
/// finite positive numbers (matched case-insensitively).
pub fn read_sites<R: Read>(input: R, value_column: Option<&str>) -> Result<SiteTable, InputError> {
    let mut centres = Vec::new();
    let mut values = Vec::new();
    let mut fields = Vec::new();
    let mut value_index = None;
    let layout = for_each_row(input, None, |row| {
        centres.push(row.point()?);
        if let Some(name) = value_column {
            let k = match value_index {
                Some(k) => k,
                None => {
                    let k = row
                        .layout
                        .names
                        .iter()
                        .position(|n| n.eq_ignore_ascii_case(name))
                        .ok_or_else(|| InputError::MissingNamedColumn(name.to_string()))?;
                    *value_index.get_or_insert(k)
                }
            };
            let value = row.number(k)?;
            if !(value.is_finite() && value > 0.0) {
                return Err(row.error(row.layout.names[k].clone(), Problem::NotPositive(value)));
            }
            values.push(value);
        }
        fields.extend((0..row.record.len()).map(|k| row.record.field(k).into()));
        Ok(())
    })?;
    let (lon_lat, centre_columns) = match layout.centre {
        CentreColumns::LonLat { lon, lat } => (true, vec![lon, lat]),
        CentreColumns::Vector { xyz } => (false, xyz.to_vec()),
    };
    Ok(SiteTable {
        columns: layout.names,
        centres,
        values: value_column.map(|_| values),
        lon_lat,
        centre_columns,
        fields,
    })
}

/// Query points from CSV with `lon,lat` (unit vectors) or `x,y,z` (the given non-zero
/// vectors, not normalised: the query is their exact direction), and the other columns.
pub fn read_points<R: Read>(input: R) -> Result<PointTable, InputError> {
    let mut points = Vec::new();
    let mut extra_values = Vec::new();
    let layout = for_each_row(input, None, |row| {
        points.push(row.point()?);
        for k in 0..row.record.len() {
            if !row.layout.used(k) {
                extra_values.push(row.record.field(k).into());
            }
        }
        Ok(())
    })?;
    Ok(PointTable {
        points,
        extra: layout.unused(extra_values),
    })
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

    /// A syntax error in a column the header leaves unnamed names it by its position (found
    /// by the fuzz harness: the message said "column : ...").
    #[test]
    fn unnamed_columns_are_named_by_position() {
        for (text, expected) in [
            ("lon,lat,,radius\n0,0,\"x,1\n", "3 (unnamed)"),
            ("lon,lat, ,radius\n0,0,a\"b,1\n", "3 (unnamed)"),
            (";\n", "2 (unnamed)"),
            ("lon,lat,radius\n0,0,1,\"\n", "4"),
        ] {
            match caps(text) {
                Err(InputError::Malformed { column, .. }) => {
                    assert_eq!(column, expected, "{text:?}")
                }
                other => panic!("{text:?}: expected a syntax error, got {other:?}"),
            }
        }
    }

    #[test]
    fn lon_lat_with_comments_blank_lines_and_extra_columns() {
        let table =
            caps("# stations\nname,lon,lat,radius\n\nA,0,90,1\n# skip\n B , 90 , 0 , 2\n").unwrap();
        assert_eq!(table.caps.len(), 2);
        assert_eq!(table.caps[0].centre(), [0.0, 0.0, 1.0]);
        assert_eq!(table.caps[1].centre(), [0.0, 1.0, 0.0]);
        assert_eq!(table.extra.names, vec!["name".to_string()]);
        assert_eq!(&*table.extra.text(1)[0], "B");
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
        assert_eq!(&*table.extra.text(1)[0], "two\n# lines");
    }

    #[test]
    fn structural_errors() {
        assert!(matches!(caps("lon,lat,radius\n"), Err(InputError::Empty)));
        assert!(matches!(caps(""), Err(InputError::EmptyFile)));
        assert!(matches!(caps("# only\n\n"), Err(InputError::NoHeader)));
        assert!(matches!(
            caps("lon,lat\n0,0\n"),
            Err(InputError::NoRadiusColumn)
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
        let points = read_points("lon,lat,id\n0,0,a\n180,0,b\n".as_bytes()).unwrap();
        assert_eq!(points.points, vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]);
        assert_eq!(points.extra.names, vec!["id".to_string()]);
        assert_eq!(&*points.extra.text(1)[0], "b");
        assert!(matches!(
            read_points("x,y,z\n0,0,0\n".as_bytes()),
            Err(InputError::Row {
                problem: Problem::ZeroVector,
                ..
            })
        ));
    }

    /// A malformed-CSV error as `(row, line, column, message)`.
    fn malformed(text: &[u8]) -> (Option<u64>, u64, String, String) {
        match read_caps(text, DEG) {
            Err(InputError::Malformed {
                row,
                line,
                column,
                message,
            }) => (row, line, column, message),
            other => panic!("expected a malformed-CSV error, got {other:?}"),
        }
    }

    #[test]
    fn strict_syntax() {
        let (row, line, column, message) = malformed(b"lon,lat,radius\n0,0,1\n0,0,\"1\n");
        assert_eq!((row, line, column.as_str()), (Some(1), 3, "radius"));
        assert!(message.contains("never closed"), "{message}");
        let (row, line, column, message) = malformed(b"lon,lat,radius\n0,0,\"1\"0\n");
        assert_eq!((row, line, column.as_str()), (Some(0), 2, "radius"));
        assert!(message.contains("after the closing quote"), "{message}");
        let (_, _, column, message) = malformed(b"lon,lat,radius\n0,0,1\"\n");
        assert_eq!(column, "radius");
        assert!(message.contains("quote inside"), "{message}");
        let (row, line, column, message) = malformed(b"lon,radius,lat,Radius\n0,0,1,2\n");
        assert_eq!((row, line, column.as_str()), (None, 1, "Radius"));
        assert!(message.contains("twice (fields 2 and 4)"), "{message}");
        let (row, line, column, message) = malformed(b"name,lon,lat,radius\n\xff,0,0,1\n");
        assert_eq!((row, line, column.as_str()), (Some(0), 2, "name"));
        assert!(message.contains("UTF-8"), "{message}");
        let (row, line, _, _) = malformed(b"lon,lat,radius\n# caf\xe9\n0,0,1\n");
        assert_eq!((row, line), (Some(0), 2));
        let (_, _, column, problem) = row_error("lon,lat,radius\n400,0,1\n");
        assert_eq!(column, "lon");
        assert_eq!(problem, Problem::Cap(CapError::LongitudeOutOfRange(400.0)));
        let long = format!("lon,lat,radius\n0,0,{}\n", "9".repeat(100_000));
        let (_, _, column, problem) = row_error(&long);
        assert_eq!(column, "radius");
        assert!(
            matches!(&problem, Problem::TooLarge(text) if text.contains("(100000 characters)"))
        );
        assert!(matches!(
            row_error("lon,lat,radius\n0,0,inf\n").3,
            Problem::Cap(_)
        ));
        // Quoted fields with commas, quotes and line breaks are read as written.
        let table = caps("name,lon,lat,radius\n \"a, \"\"b\"\"\r\nc\" ,0,0,1\n").unwrap();
        assert_eq!(&*table.extra.text(0)[0], "a, \"b\"\r\nc");
    }

    /// CRLF and CR-only files count lines like LF files, skip comments and blank lines alike.
    #[test]
    fn line_ends() {
        let lf = "# c\nlon,lat,radius\n\n0,0,1\n# c\n\n0,x,1\n";
        for end in ["\n", "\r\n", "\r"] {
            let text = lf.replace('\n', end);
            let (row, line, column, _) = row_error(&text);
            assert_eq!((row, line, column.as_str()), (1, 7, "lat"), "{end:?}");
            let table = caps(&text.replace(",x,", ",5,")).unwrap();
            assert_eq!(table.caps.len(), 2, "{end:?}");
        }
    }

    /// QGIS-style `X,Y` headers are longitude and latitude; a bad `Y` says how it was read.
    #[test]
    fn x_y_headers_are_lon_lat() {
        let table = caps("X,Y,radius,name\n90,0,1,a\n").unwrap();
        assert_eq!(table.caps[0].centre(), [0.0, 1.0, 0.0]);
        assert_eq!(table.extra.names, vec!["name".to_string()]);
        let (_, _, column, _) = row_error("X,Y,radius\n500000,4500000,1\n");
        assert!(
            column.starts_with("Y (X,Y are read as longitude,latitude"),
            "{column}"
        );
        // With `Z` the three are a vector.
        let table = caps("X,Y,Z,radius\n0,0,3,1\n").unwrap();
        assert_eq!(table.caps[0].centre(), [0.0, 0.0, 1.0]);
    }

    /// A header with semicolons and no comma makes `;` the separator, and decimal commas
    /// are read; a comma-separated file keeps `,` as the separator.
    #[test]
    fn semicolon_separated_with_decimal_commas() {
        let table = caps("name;lon;lat;radius\n\"a;b\";90;0;1,5\nc;0;0;2\n").unwrap();
        assert_eq!(table.caps[0].centre(), [0.0, 1.0, 0.0]);
        assert_eq!(table.caps[0].radius(), 1.5f64.to_radians());
        assert_eq!(&*table.extra.text(0)[0], "a;b");
        let (row, line, column, problem) = row_error("lon;lat;radius\n0;0;1\n0;x;1\n");
        assert_eq!((row, line, column.as_str()), (1, 3, "lat"));
        assert_eq!(problem, Problem::NotANumber("x".into()));
        assert!(matches!(
            caps("lon,lat,radius\n0,0,1;5\n"),
            Err(InputError::Row { .. })
        ));
    }

    /// The radius unit follows the column's name; metres are read as kilometres / 1000.
    #[test]
    fn radius_unit_from_the_column_name() {
        let spec = RadiusSpec {
            column: None,
            unit: None,
            sphere_radius_km: 1000.0,
        };
        let table = read_caps_as("lon,lat,radius_km\n0,0,100\n".as_bytes(), &spec).unwrap();
        assert_eq!(table.caps[0].radius(), 0.1);
        assert_eq!(table.radius.column, "radius_km");
        let table = read_caps_as("lon,lat,radius_m\n0,0,100000\n".as_bytes(), &spec).unwrap();
        assert_eq!(table.caps[0].radius(), 0.1);
        let table = read_caps_as("lon,lat,radius\n0,0,10\n".as_bytes(), &spec).unwrap();
        assert_eq!(table.caps[0].radius(), 10f64.to_radians());
        assert_eq!(table.radius.source, radius_column::UnitSource::Default);
        assert!(matches!(
            read_caps("lon,lat,radius_km\n0,0,10\n".as_bytes(), DEG),
            Err(InputError::UnitConflict { .. })
        ));
    }
}
