//! The reader targets: any bytes as a CSV or GeoJSON file of caps, points and sites.
//!
//! A reader must return (never panic); an error about a place in the file must name a line
//! that exists, and a row error the line its record starts on; a successful read must not
//! depend on how the text is laid out: other line ends (`\r\n`, `\r`), a comment line in
//! front (every line one later), JSON written compactly or pretty.

use crate::cap::{Cap, EARTH_RADIUS_KM};
use crate::io::{
    read_caps_as, read_caps_geojson, read_points, read_points_geojson, read_sites,
    read_sites_geojson, InputError, RadiusSpec,
};

/// The radius as `slvd` reads it by default: the column chosen by its name, in the unit the
/// name says, else degrees.
fn spec() -> RadiusSpec {
    RadiusSpec {
        column: None,
        unit: None,
        sphere_radius_km: EARTH_RADIUS_KM,
    }
}

/// What one read gave, for comparing reads of texts laid out differently: the caps, or the
/// kind of error with the row and line it names.
#[derive(Debug, PartialEq)]
enum Outcome {
    Caps(Vec<Cap>),
    Failed {
        kind: std::mem::Discriminant<InputError>,
        row: Option<u64>,
        line: Option<u64>,
    },
}

fn outcome(read: &Result<Vec<Cap>, InputError>) -> Outcome {
    match read {
        Ok(caps) => Outcome::Caps(caps.clone()),
        Err(e) => {
            let (row, line) = position(e);
            Outcome::Failed {
                kind: std::mem::discriminant(e),
                row,
                line,
            }
        }
    }
}

/// The data row and file line an error names.
fn position(e: &InputError) -> (Option<u64>, Option<u64>) {
    match *e {
        InputError::Malformed { row, line, .. } => (row, Some(line)),
        InputError::Ragged { row, line, .. } | InputError::Row { row, line, .. } => {
            (Some(row), Some(line))
        }
        InputError::Feature { feature, .. } => (Some(feature), None),
        _ => (None, None),
    }
}

/// The file's lines, split at `\n`, `\r\n` and `\r` as the reader counts them.
fn lines(data: &[u8]) -> Vec<&[u8]> {
    let mut out = Vec::new();
    let mut start = 0;
    let mut k = 0;
    while k < data.len() {
        if data[k] == b'\n' || data[k] == b'\r' {
            out.push(&data[start..k]);
            if data[k] == b'\r' && data.get(k + 1) == Some(&b'\n') {
                k += 1;
            }
            start = k + 1;
        }
        k += 1;
    }
    out.push(&data[start..]);
    out
}

/// Whether a record can start on this line: neither blank nor a comment.
fn starts_record(line: &[u8]) -> bool {
    line.iter()
        .find(|&&b| b != b' ' && b != b'\t')
        .is_some_and(|&b| b != b'#')
}

/// The checks on one CSV error: it names an existing line (a row error the line its record
/// starts on), says "line" and the column in its message, and is one a CSV reader gives.
fn check_csv_error(data: &[u8], e: &InputError) -> Result<(), String> {
    let text = lines(data);
    let message = e.to_string();
    let named = |line: u64| -> Result<&[u8], String> {
        if line == 0 || line as usize > text.len() {
            return Err(format!("`{message}` names line {line} of {}", text.len()));
        }
        if !message.contains(&format!("line {line}")) {
            return Err(format!("`{message}` does not say line {line}"));
        }
        Ok(text[line as usize - 1])
    };
    match e {
        InputError::Malformed { line, column, .. } => {
            named(*line)?;
            if column.trim().is_empty() {
                return Err(format!("`{message}` names no column"));
            }
        }
        InputError::Ragged { line, .. } | InputError::Row { line, .. } => {
            let text = named(*line)?;
            if !starts_record(text) {
                return Err(format!("`{message}`: line {line} cannot start a row"));
            }
        }
        InputError::EmptyFile if !data.is_empty() => {
            return Err("a non-empty file is reported empty".into())
        }
        InputError::Read(_)
        | InputError::Feature { .. }
        | InputError::Array(_)
        | InputError::ArrayRow { .. } => {
            return Err(format!("`{message}` is not a CSV reader's error"))
        }
        _ => {}
    }
    if data.is_empty() && !matches!(e, InputError::EmptyFile) {
        return Err(format!("the empty file gave `{message}`"));
    }
    Ok(())
}

fn csv_caps(data: &[u8]) -> Result<Vec<Cap>, InputError> {
    read_caps_as(data, &spec()).map(|t| t.caps)
}

/// What a read exercised, for the harness: the number of caps (in powers of two), or the
/// error's variants (the capitalised words of its `Debug` form outside quotes) and, for a
/// syntax error, its message without numbers.
fn signature(read: &Result<Vec<Cap>, InputError>) -> String {
    match read {
        Ok(caps) => format!("{} caps", caps.len().next_power_of_two()),
        Err(InputError::Malformed { message, .. }) => {
            message.chars().filter(|c| !c.is_ascii_digit()).collect()
        }
        Err(e) => {
            let text = format!("{e:?}");
            let mut quoted = false;
            let outside: String = text
                .chars()
                .map(|c| {
                    quoted ^= c == '"';
                    if quoted || !c.is_alphanumeric() {
                        ' '
                    } else {
                        c
                    }
                })
                .collect();
            outside
                .split(' ')
                .filter(|w| w.starts_with(|c: char| c.is_ascii_uppercase()))
                .collect::<Vec<_>>()
                .join(" ")
        }
    }
}

/// `data` as a CSV file of caps, of query points and of sites.
pub fn csv(data: &[u8]) -> Result<String, String> {
    let caps = csv_caps(data);
    if let Err(e) = &caps {
        check_csv_error(data, e)?;
    }
    if let Err(e) = read_points(data) {
        check_csv_error(data, &e)?;
    }
    if let Err(e) = read_sites(data, Some("weight")) {
        check_csv_error(data, &e)?;
    }
    if data.is_empty() {
        return Ok(signature(&caps));
    }
    let expected = outcome(&caps);
    if !data.contains(&b'\r') {
        for end in [&b"\r\n"[..], b"\r"] {
            let mut other = Vec::with_capacity(2 * data.len());
            for &b in data {
                if b == b'\n' {
                    other.extend_from_slice(end);
                } else {
                    other.push(b);
                }
            }
            let got = outcome(&csv_caps(&other));
            if got != expected {
                return Err(format!(
                    "with line ends {end:?}: {got:?}, with \\n: {expected:?}"
                ));
            }
        }
    }
    let mut commented = b"# a comment\n".to_vec();
    commented.extend_from_slice(data);
    let mut got = outcome(&csv_caps(&commented));
    if let Outcome::Failed { line: Some(l), .. } = &mut got {
        *l -= 1;
    }
    if got != expected {
        return Err(format!(
            "after a comment line: {got:?} (lines counted back by one), without: {expected:?}"
        ));
    }
    Ok(signature(&caps))
}

/// The checks on one GeoJSON error: a JSON syntax error names an existing line and a column;
/// no error speaks of CSV rows.
fn check_geojson_error(data: &[u8], e: &InputError) -> Result<(), String> {
    let message = e.to_string();
    match e {
        InputError::Read(m) if m.starts_with("not valid JSON") => {
            let line = m
                .split(" at line ")
                .nth(1)
                .and_then(|rest| rest.split(' ').next())
                .and_then(|n| n.parse::<usize>().ok());
            match line {
                Some(l) if l >= 1 && l <= lines(data).len() && m.contains(" column ") => Ok(()),
                _ => Err(format!(
                    "`{message}` does not name a line and column of the file"
                )),
            }
        }
        InputError::Malformed { .. }
        | InputError::Ragged { .. }
        | InputError::Row { .. }
        | InputError::Array(_)
        | InputError::ArrayRow { .. } => Err(format!("`{message}` is not a GeoJSON error")),
        _ => Ok(()),
    }
}

fn geojson_caps(data: &[u8]) -> Result<Vec<Cap>, InputError> {
    read_caps_geojson(data, &spec()).map(|t| t.caps)
}

/// `data` as a GeoJSON file of caps, of query points and of sites.
pub fn geojson(data: &[u8]) -> Result<String, String> {
    let caps = geojson_caps(data);
    if let Err(e) = &caps {
        check_geojson_error(data, e)?;
    }
    if let Err(e) = read_points_geojson(data) {
        check_geojson_error(data, &e)?;
    }
    if let Err(e) = read_sites_geojson(data, Some("weight")) {
        check_geojson_error(data, &e)?;
    }
    // The same document written compactly and pretty reads alike.
    if let Ok(value) = serde_json::from_slice::<serde_json::Value>(data) {
        let expected = outcome(&caps);
        let texts = [
            serde_json::to_vec(&value).expect("a JSON value writes"),
            serde_json::to_vec_pretty(&value).expect("a JSON value writes"),
        ];
        for text in texts {
            let got = outcome(&geojson_caps(&text));
            if got != expected {
                return Err(format!(
                    "rewritten as JSON: {got:?}, as given: {expected:?}"
                ));
            }
        }
    }
    Ok(signature(&caps))
}
