//! NumPy `.npy` arrays: caps and query points read from float64 arrays, and the header of
//! arrays written by `slvd` (`--format npz`, `slvd gen`).
//!
//! The format (NumPy's `format` module, versions 1.0 to 3.0): the magic `\x93NUMPY`, a major
//! and a minor version byte, the header length (2 bytes little-endian in version 1, 4 bytes
//! in versions 2 and 3), then the header, a Python dict literal such as
//! `{'descr': '<f8', 'fortran_order': False, 'shape': (1000, 4), }`, then the raw data.
//!
//! Accepted input: a two-dimensional float64 array (`<f8` or `>f8`, C or Fortran order).
//! Caps are `N x 4` rows `x, y, z, radius` (any non-zero centre vector, normalised once in
//! f64, as in CSV) or `N x 3` rows `lon, lat, radius` (degrees); the radius is in the unit
//! the caller chose. Points are `N x 3` rows `x, y, z` or `N x 2` rows `lon, lat`. Rows are
//! numbered from 0 like CSV data rows, and errors name the row and the column.

use super::csv_input::{CapTable, InputError, Problem};
use super::radius_column::{RadiusChoice, RadiusSpec};
use crate::cap::{lon_lat_to_vector, normalise, Cap, CapError, RadiusUnit};
use rayon::prelude::*;
use std::io::{self, Read, Write};

/// The first six bytes of every `.npy` file.
const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// Rows converted per block: the file is read and converted block by block, so the raw
/// bytes never sit in memory beside the whole table.
const BLOCK_ROWS: usize = 1 << 16;

/// The parsed header of a float64 matrix.
struct Matrix {
    rows: usize,
    columns: usize,
    big_endian: bool,
    fortran_order: bool,
}

fn bad(message: impl Into<String>) -> InputError {
    InputError::Array(message.into())
}

/// Read and check the magic, version and header of a `.npy` stream holding a float64
/// matrix whose column count is one of `columns`.
fn read_header<R: Read>(input: &mut R, columns: &[usize]) -> Result<Matrix, InputError> {
    let mut preamble = [0u8; 8];
    read_all(input, &mut preamble, "the .npy preamble")?;
    if &preamble[..6] != MAGIC {
        return Err(bad(
            "not a .npy file (the magic string \\x93NUMPY is missing)",
        ));
    }
    let length = match preamble[6] {
        1 => {
            let mut b = [0u8; 2];
            read_all(input, &mut b, "the .npy header length")?;
            u16::from_le_bytes(b) as usize
        }
        2 | 3 => {
            let mut b = [0u8; 4];
            read_all(input, &mut b, "the .npy header length")?;
            u32::from_le_bytes(b) as usize
        }
        v => return Err(bad(format!(".npy format version {v} is not supported"))),
    };
    if length > 1 << 20 {
        return Err(bad(format!("the .npy header claims {length} bytes")));
    }
    let mut text = vec![0u8; length];
    read_all(input, &mut text, "the .npy header")?;
    let text = std::str::from_utf8(&text).map_err(|_| bad("the .npy header is not text"))?;
    let header = Header::parse(text)?;
    let (big_endian, fortran_order) = match header.descr.as_str() {
        "<f8" => (false, header.fortran_order),
        ">f8" => (true, header.fortran_order),
        other => {
            return Err(bad(format!(
                "dtype `{other}` is not float64 (`<f8`); convert with `a.astype(np.float64)`"
            )))
        }
    };
    let wanted = columns
        .iter()
        .map(|c| format!("(N, {c})"))
        .collect::<Vec<_>>()
        .join(" or ");
    match header.shape[..] {
        [rows, c] if columns.contains(&c) => {
            if rows == 0 {
                return Err(InputError::Empty);
            }
            Ok(Matrix {
                rows,
                columns: c,
                big_endian,
                fortran_order,
            })
        }
        _ => Err(bad(format!(
            "shape {:?} is not {wanted}",
            ShapeText(&header.shape)
        ))),
    }
}

/// A shape printed the Python way: `(3,)`, `(10, 4)`.
struct ShapeText<'a>(&'a [usize]);

impl std::fmt::Debug for ShapeText<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            [one] => write!(f, "({one},)"),
            many => {
                let parts: Vec<String> = many.iter().map(|d| d.to_string()).collect();
                write!(f, "({})", parts.join(", "))
            }
        }
    }
}

/// `read_exact`, with an error saying what was being read when the file ends.
fn read_all<R: Read>(input: &mut R, buffer: &mut [u8], what: &str) -> Result<(), InputError> {
    input.read_exact(buffer).map_err(|e| {
        if e.kind() == io::ErrorKind::UnexpectedEof {
            bad(format!("the file ends inside {what}"))
        } else {
            InputError::Read(format!("cannot read: {e}"))
        }
    })
}

/// The three keys of a `.npy` header.
struct Header {
    descr: String,
    fortran_order: bool,
    shape: Vec<usize>,
}

impl Header {
    /// Parse the dict literal: exactly the keys `descr` (a string), `fortran_order` (`True`
    /// or `False`) and `shape` (a tuple of integers), in any order.
    fn parse(text: &str) -> Result<Header, InputError> {
        let malformed = || bad(format!("malformed .npy header `{}`", text.trim_end()));
        let mut p = Parser {
            rest: text.trim_end(),
        };
        let (mut descr, mut fortran_order, mut shape) = (None, None, None);
        p.expect('{').ok_or_else(malformed)?;
        while !p.eat('}') {
            let key = p.string().ok_or_else(malformed)?;
            p.expect(':').ok_or_else(malformed)?;
            match key.as_str() {
                "descr" => descr = Some(p.string().ok_or_else(malformed)?),
                "fortran_order" => fortran_order = Some(p.boolean().ok_or_else(malformed)?),
                "shape" => shape = Some(p.tuple().ok_or_else(malformed)?),
                other => return Err(bad(format!("unknown .npy header key `{other}`"))),
            }
            if !p.eat(',') {
                p.expect('}').ok_or_else(malformed)?;
                break;
            }
        }
        if !p.rest.trim().is_empty() {
            return Err(malformed());
        }
        Ok(Header {
            descr: descr.ok_or_else(|| bad("the .npy header has no `descr`"))?,
            fortran_order: fortran_order
                .ok_or_else(|| bad("the .npy header has no `fortran_order`"))?,
            shape: shape.ok_or_else(|| bad("the .npy header has no `shape`"))?,
        })
    }
}

/// A cursor over the header text; every method skips leading white space.
struct Parser<'a> {
    rest: &'a str,
}

impl Parser<'_> {
    fn skip(&mut self) {
        self.rest = self.rest.trim_start();
    }

    fn eat(&mut self, c: char) -> bool {
        self.skip();
        match self.rest.strip_prefix(c) {
            Some(rest) => {
                self.rest = rest;
                true
            }
            None => false,
        }
    }

    fn expect(&mut self, c: char) -> Option<()> {
        self.eat(c).then_some(())
    }

    /// A string literal in single or double quotes (no escapes occur in valid headers).
    fn string(&mut self) -> Option<String> {
        self.skip();
        let quote = self
            .rest
            .chars()
            .next()
            .filter(|&q| q == '\'' || q == '"')?;
        let body = &self.rest[1..];
        let end = body.find(quote)?;
        self.rest = &body[end + 1..];
        Some(body[..end].to_string())
    }

    fn boolean(&mut self) -> Option<bool> {
        self.skip();
        for (word, value) in [("True", true), ("False", false)] {
            if let Some(rest) = self.rest.strip_prefix(word) {
                self.rest = rest;
                return Some(value);
            }
        }
        None
    }

    /// `(a, b, ...)`, `(a,)` or `()`, of non-negative integers.
    fn tuple(&mut self) -> Option<Vec<usize>> {
        self.expect('(')?;
        let mut items = Vec::new();
        loop {
            if self.eat(')') {
                return Some(items);
            }
            self.skip();
            let digits = self.rest.len()
                - self
                    .rest
                    .trim_start_matches(|c: char| c.is_ascii_digit())
                    .len();
            if digits == 0 {
                return None;
            }
            items.push(self.rest[..digits].parse().ok()?);
            self.rest = &self.rest[digits..];
            // A trailing `L` marks a long integer in headers written by Python 2.
            self.rest = self.rest.strip_prefix('L').unwrap_or(self.rest);
            if !self.eat(',') {
                self.expect(')')?;
                return Some(items);
            }
        }
    }
}

/// Read the data of `matrix` and convert every row in order with `convert(row, values)`
/// (a Fortran-order array is read whole and transposed first). Rows are converted block by
/// block, each block in parallel; the error reported is always the one of the first bad row.
fn convert_rows<R: Read, T: Send>(
    input: &mut R,
    matrix: &Matrix,
    convert: impl Fn(usize, &[f64]) -> Result<T, InputError> + Sync,
) -> Result<Vec<T>, InputError> {
    let width = matrix.columns;
    let big_endian = matrix.big_endian;
    let total = matrix
        .rows
        .checked_mul(width * 8)
        .ok_or_else(|| bad("the .npy shape is too large"))?;
    let short = |read: usize| {
        bad(format!(
            "the file ends after {read} of the {total} bytes of data"
        ))
    };
    let mut out = Vec::with_capacity(matrix.rows);
    let mut converted: Vec<Option<T>> = Vec::new();
    // Rows `first..` as little- or big-endian bytes (C order), appended to `out`.
    let mut convert_block = |first: usize, bytes: &[u8], big_endian: bool| {
        let row_values = |row: &[u8]| {
            let mut values = [0.0; 4];
            for (v, b) in values.iter_mut().zip(row.chunks_exact(8)) {
                let b: [u8; 8] = b.try_into().expect("bug: an 8-byte chunk");
                *v = if big_endian {
                    f64::from_be_bytes(b)
                } else {
                    f64::from_le_bytes(b)
                };
            }
            values
        };
        bytes
            .par_chunks_exact(width * 8)
            .enumerate()
            .map(|(k, row)| convert(first + k, &row_values(row)[..width]).ok())
            .collect_into_vec(&mut converted);
        for (k, value) in converted.drain(..).enumerate() {
            match value {
                Some(value) => out.push(value),
                None => {
                    let row = &bytes[k * width * 8..(k + 1) * width * 8];
                    let error = convert(first + k, &row_values(row)[..width]).err();
                    return Err(error.expect("bug: a row failed once and not twice"));
                }
            }
        }
        Ok::<(), InputError>(())
    };
    if matrix.fortran_order {
        let mut bytes = vec![0u8; total];
        let n = read_prefix(input, &mut bytes)?;
        if n < total {
            return Err(short(n));
        }
        let mut transposed = Vec::with_capacity(total);
        for r in 0..matrix.rows {
            for k in 0..width {
                let at = (k * matrix.rows + r) * 8;
                transposed.extend_from_slice(&bytes[at..at + 8]);
            }
        }
        drop(bytes);
        for (b, block) in transposed.chunks(BLOCK_ROWS * width * 8).enumerate() {
            convert_block(b * BLOCK_ROWS, block, big_endian)?;
        }
    } else {
        let mut bytes = vec![0u8; BLOCK_ROWS.min(matrix.rows) * width * 8];
        let mut done = 0;
        while done < matrix.rows {
            let rows = BLOCK_ROWS.min(matrix.rows - done);
            let block = &mut bytes[..rows * width * 8];
            let n = read_prefix(input, block)?;
            if n < block.len() {
                return Err(short(done * width * 8 + n));
            }
            convert_block(done, block, big_endian)?;
            done += rows;
        }
    }
    let mut extra = [0u8; 1];
    if read_prefix(input, &mut extra)? > 0 {
        return Err(bad(format!(
            "the file has data after the {} rows its header declares",
            matrix.rows
        )));
    }
    Ok(out)
}

/// Fill as much of `buffer` as the input holds; the number of bytes read.
fn read_prefix<R: Read>(input: &mut R, buffer: &mut [u8]) -> Result<usize, InputError> {
    let mut filled = 0;
    while filled < buffer.len() {
        match input.read(&mut buffer[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(InputError::Read(format!("cannot read: {e}"))),
        }
    }
    Ok(filled)
}

/// The column a cap error is about, for the two layouts (`x,y,z,radius`, `lon,lat,radius`).
fn column_of(error: &CapError, lon_lat: bool) -> &'static str {
    match error {
        CapError::NotFinite {
            what: "longitude", ..
        } => "lon",
        CapError::NotFinite {
            what: "latitude", ..
        }
        | CapError::LatitudeOutOfRange(_) => "lat",
        CapError::NotFinite { what, .. } if !lon_lat => match *what {
            "x" => "x",
            "y" => "y",
            "z" => "z",
            _ => "radius",
        },
        CapError::ZeroCentre => "x,y,z",
        _ => "radius",
    }
}

fn row_error(row: usize, column: &'static str, problem: Problem) -> InputError {
    InputError::ArrayRow {
        row: row as u64,
        column,
        problem,
    }
}

/// Caps from a `.npy` float64 array: `N x 4` rows `x, y, z, radius` or `N x 3` rows
/// `lon, lat, radius` (degrees), the radius in `unit`.
pub fn read_caps_npy<R: Read>(mut input: R, unit: RadiusUnit) -> Result<CapTable, InputError> {
    let matrix = read_header(&mut input, &[3, 4])?;
    let lon_lat = matrix.columns == 3;
    let caps = convert_rows(&mut input, &matrix, |row, v| {
        let cap = if lon_lat {
            Cap::from_lon_lat(v[0], v[1], v[2], unit)
        } else {
            Cap::from_vector([v[0], v[1], v[2]], v[3], unit)
        };
        cap.map_err(|e| row_error(row, column_of(&e, lon_lat), Problem::Cap(e)))
    })?;
    Ok(CapTable::from_caps(
        caps,
        RadiusChoice::unnamed(&RadiusSpec::in_unit(unit)),
    ))
}

/// Query points (unit vectors, normalised once in f64) from a `.npy` float64 array: `N x 3`
/// rows `x, y, z` or `N x 2` rows `lon, lat` (degrees).
pub fn read_points_npy<R: Read>(mut input: R) -> Result<Vec<[f64; 3]>, InputError> {
    let matrix = read_header(&mut input, &[2, 3])?;
    let lon_lat = matrix.columns == 2;
    let points = convert_rows(&mut input, &matrix, |row, v| {
        let cap_error = |e: CapError| row_error(row, column_of(&e, lon_lat), Problem::Cap(e));
        if lon_lat {
            return lon_lat_to_vector(v[0], v[1]).map_err(cap_error);
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            let what = ["x", "y", "z"][k];
            return Err(cap_error(CapError::NotFinite { what, value: v[k] }));
        }
        normalise([v[0], v[1], v[2]]).ok_or_else(|| row_error(row, "x,y,z", Problem::ZeroVector))
    })?;
    Ok(points)
}

/// Write a `.npy` version 1.0 header for a C-order array of `descr` (such as `<f8`, `<u4`,
/// `|b1`) and `shape`; the data, `shape`'s product of items in C order, must follow.
pub fn write_npy_header<W: Write>(out: &mut W, descr: &str, shape: &[usize]) -> io::Result<()> {
    let shape = match shape {
        [one] => format!("({one},)"),
        many => {
            let parts: Vec<String> = many.iter().map(|d| d.to_string()).collect();
            format!("({})", parts.join(", "))
        }
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // The data starts at a multiple of 64 bytes; the header ends with a newline.
    let unpadded = MAGIC.len() + 4 + header.len() + 1;
    header.extend(std::iter::repeat_n(
        ' ',
        unpadded.next_multiple_of(64) - unpadded,
    ));
    header.push('\n');
    out.write_all(MAGIC)?;
    out.write_all(&[1, 0])?;
    let length = u16::try_from(header.len()).map_err(io::Error::other)?;
    out.write_all(&length.to_le_bytes())?;
    out.write_all(header.as_bytes())
}

/// The size in bytes of the header [`write_npy_header`] writes for `descr` and `shape`.
pub(crate) fn npy_header_len(descr: &str, shape: &[usize]) -> usize {
    let mut counter = Counter(0);
    write_npy_header(&mut counter, descr, shape).expect("bug: counting cannot fail");
    counter.0
}

/// A writer that only counts bytes.
struct Counter(usize);

impl Write for Counter {
    fn write(&mut self, buffer: &[u8]) -> io::Result<usize> {
        self.0 += buffer.len();
        Ok(buffer.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `.npy` file of `values` (`shape` rows x columns) with the header `header`.
    fn file_with_header(header: &str, values: &[f64]) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&[1, 0]);
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    fn file(shape: &[usize], values: &[f64]) -> Vec<u8> {
        let mut out = Vec::new();
        write_npy_header(&mut out, "<f8", shape).unwrap();
        assert_eq!(out.len() % 64, 0);
        assert_eq!(out.len(), npy_header_len("<f8", shape));
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    fn message(result: Result<CapTable, InputError>) -> String {
        match result {
            Err(e) => e.to_string(),
            Ok(_) => panic!("expected an error"),
        }
    }

    #[test]
    fn caps_from_xyz_and_lon_lat_rows() {
        let xyz = file(&[2, 4], &[0.0, 0.0, 2.0, 0.5, 1.0, 0.0, 0.0, 0.25]);
        let table = read_caps_npy(&xyz[..], RadiusUnit::Radians).unwrap();
        assert_eq!(table.caps.len(), 2);
        assert_eq!(table.caps[0].centre(), [0.0, 0.0, 1.0]);
        assert_eq!(table.caps[0].radius(), 0.5);
        assert_eq!(
            table.caps[1],
            Cap::from_vector([1.0, 0.0, 0.0], 0.25, RadiusUnit::Radians).unwrap()
        );
        let lon_lat = file(&[1, 3], &[90.0, 0.0, 10.0]);
        let table = read_caps_npy(&lon_lat[..], RadiusUnit::Degrees).unwrap();
        assert_eq!(
            table.caps[0],
            Cap::from_lon_lat(90.0, 0.0, 10.0, RadiusUnit::Degrees).unwrap()
        );
    }

    #[test]
    fn fortran_order_and_big_endian_read_the_same_caps() {
        // Two rows (1, 0, 0, 0.1) and (0, 1, 0, 0.2), stored column by column, big-endian.
        let columns: [f64; 8] = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.1, 0.2];
        let mut bytes = Vec::new();
        let header = "{'descr': '>f8', 'fortran_order': True, 'shape': (2, 4), }";
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&[2, 0]);
        bytes.extend_from_slice(&(header.len() as u32).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        for v in columns {
            bytes.extend_from_slice(&v.to_be_bytes());
        }
        let table = read_caps_npy(&bytes[..], RadiusUnit::Radians).unwrap();
        let c = file(&[2, 4], &[1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.2]);
        assert_eq!(
            table.caps,
            read_caps_npy(&c[..], RadiusUnit::Radians).unwrap().caps
        );
    }

    #[test]
    fn many_blocks_keep_row_numbers() {
        let n = BLOCK_ROWS + 10;
        let mut values = Vec::with_capacity(4 * n);
        for k in 0..n {
            values.extend_from_slice(&[1.0, k as f64, 0.0, 0.01]);
        }
        values[4 * (n - 3) + 1] = f64::NAN;
        // A later bad row in the same block: the first one is reported.
        values[4 * (n - 1) + 3] = -1.0;
        let text = message(read_caps_npy(
            &file(&[n, 4], &values)[..],
            RadiusUnit::Radians,
        ));
        assert_eq!(
            text,
            format!("row {}, column y: y is not a finite number (NaN)", n - 3)
        );
        values[4 * (n - 3) + 1] = 2.0;
        values[4 * (n - 1) + 3] = 0.01;
        let table = read_caps_npy(&file(&[n, 4], &values)[..], RadiusUnit::Radians).unwrap();
        assert_eq!(table.caps.len(), n);
    }

    #[test]
    fn bad_rows_name_row_and_column() {
        let deg = RadiusUnit::Degrees;
        let cases: [(&[usize], &[f64], &str); 5] = [
            (
                &[2, 3],
                &[0.0, 0.0, 1.0, 0.0, 95.0, 1.0],
                "row 1, column lat",
            ),
            (&[1, 3], &[f64::INFINITY, 0.0, 1.0], "row 0, column lon"),
            (&[1, 4], &[0.0, 0.0, 0.0, 1.0], "row 0, column x,y,z"),
            (&[1, 4], &[0.0, 0.0, 1.0, 90.0], "row 0, column radius"),
            (&[1, 4], &[0.0, 0.0, 1.0, f64::NAN], "row 0, column radius"),
        ];
        for (shape, values, start) in cases {
            let text = message(read_caps_npy(&file(shape, values)[..], deg));
            assert!(text.starts_with(start), "{text}");
        }
    }

    #[test]
    fn bad_headers_dtypes_and_shapes() {
        let deg = RadiusUnit::Degrees;
        let check = |bytes: Vec<u8>, part: &str| {
            let text = message(read_caps_npy(&bytes[..], deg));
            assert!(text.contains(part), "`{text}` should mention `{part}`");
        };
        check(b"x,y,z,radius\n".to_vec(), "not a .npy file");
        check(MAGIC.to_vec(), "ends inside the .npy preamble");
        check(
            file(&[2, 2], &[0.0; 4]),
            "shape (2, 2) is not (N, 3) or (N, 4)",
        );
        check(file(&[4], &[0.0; 4]), "shape (4,) is not");
        let f4 = file_with_header(
            "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 4), }",
            &[],
        );
        check(f4, "dtype `<f4` is not float64");
        check(
            file_with_header("{'descr': '<f8', 'shape': (1, 4), }", &[]),
            "no `fortran_order`",
        );
        check(
            file_with_header("{'descr': '<f8' 'x'}", &[]),
            "malformed .npy header",
        );
        check(
            file_with_header(
                "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 4), 'x': 1}",
                &[],
            ),
            "unknown .npy header key `x`",
        );
        let mut truncated = file(&[2, 4], &[0.0, 0.0, 1.0, 1.0]);
        truncated.extend_from_slice(&[0; 3]);
        check(truncated, "ends after 35 of the 64 bytes of data");
        check(
            file(&[1, 4], &[0.0, 0.0, 1.0, 1.0, 7.0]),
            "data after the 1 rows",
        );
        assert!(matches!(
            read_caps_npy(&file(&[0, 4], &[])[..], deg),
            Err(InputError::Empty)
        ));
    }

    #[test]
    fn points_from_xyz_and_lon_lat() {
        let xyz = file(&[2, 3], &[0.0, 0.0, 3.0, 1.0, 1.0, 0.0]);
        let points = read_points_npy(&xyz[..]).unwrap();
        assert_eq!(points[0], [0.0, 0.0, 1.0]);
        assert_eq!(points[1], normalise([1.0, 1.0, 0.0]).unwrap());
        let lon_lat = file(&[1, 2], &[180.0, 0.0]);
        assert_eq!(
            read_points_npy(&lon_lat[..]).unwrap(),
            vec![[-1.0, 0.0, 0.0]]
        );
        let zero = file(&[1, 3], &[0.0; 3]);
        let text = read_points_npy(&zero[..]).unwrap_err().to_string();
        assert_eq!(text, "row 0, column x,y,z: the vector is zero");
    }
}
