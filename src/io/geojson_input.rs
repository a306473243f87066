//! GeoJSON input (RFC 7946): a FeatureCollection of Points, read as caps (with a radius
//! property), as query points, or as sites (with an optional value property).
//!
//! Every feature must be a `Feature` whose geometry is a `Point` with `[lon, lat]` in degrees
//! (an altitude, when given, is ignored). The radius property and its unit are chosen as
//! `radius_column` says for a CSV column; its value must be a JSON number. Every other
//! property is kept per feature, in order of first appearance (a feature without it has an
//! empty value, `null` in JSON), and so is a feature's `id` member as a property `id` when no
//! property has that name. Features are numbered from 0, and they are the generator indices
//! of the output. Anything else is an error naming the feature and the problem.

use super::csv_input::{Columns, InputError, PointTable, SiteTable};
use super::radius_column::{self, RadiusSpec};
use super::CapTable;
use crate::cap::{lon_lat_to_vector, Cap};
use serde_json::{Map, Value};
use std::io::Read;

/// The features of a FeatureCollection: each one's centre and its properties.
struct Points {
    centres: Vec<[f64; 3]>,
    lon_lat: Vec<[f64; 2]>,
    names: Vec<String>,
    /// Row-major: feature `i` owns `values[i * names.len()..][..names.len()]`.
    values: Vec<Value>,
}

impl Points {
    fn value(&self, feature: usize, column: usize) -> &Value {
        &self.values[feature * self.names.len() + column]
    }

    /// The columns other than `skip`, as text and JSON.
    fn columns(&self, skip: Option<usize>) -> Columns {
        let kept: Vec<usize> = (0..self.names.len()).filter(|&k| Some(k) != skip).collect();
        let mut text = Vec::with_capacity(self.centres.len() * kept.len());
        let mut json = Vec::with_capacity(text.capacity());
        for i in 0..self.centres.len() {
            for &k in &kept {
                let value = self.value(i, k);
                text.push(as_text(value).into());
                json.push(value.to_string().into());
            }
        }
        let names = kept.iter().map(|&k| self.names[k].clone()).collect();
        Columns::new(names, text, Some(json))
    }
}

/// A property value as CSV text: a string as it is, `null` as nothing, others as JSON.
fn as_text(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        other => other.to_string(),
    }
}

fn feature_error(feature: usize, problem: impl Into<String>) -> InputError {
    InputError::Feature {
        feature: feature as u64,
        problem: problem.into(),
    }
}

/// A JSON value's kind, for messages.
fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The longitude and latitude of a feature's Point geometry.
fn point_of(feature: usize, object: &Map<String, Value>) -> Result<[f64; 2], InputError> {
    let err = |problem: String| feature_error(feature, problem);
    let geometry = match object.get("geometry") {
        None => return Err(err("no `geometry` member".into())),
        Some(Value::Object(g)) => g,
        Some(other) => {
            return Err(err(format!(
                "the geometry is {}, not a Point object",
                kind(other)
            )))
        }
    };
    match geometry.get("type") {
        Some(Value::String(t)) if t == "Point" => {}
        Some(Value::String(t)) => {
            return Err(err(format!(
                "the geometry is a {t}, not a Point (one point per cap)"
            )))
        }
        _ => return Err(err("the geometry has no `type`".into())),
    }
    let coordinates = match geometry.get("coordinates") {
        Some(Value::Array(c)) => c,
        _ => return Err(err("the Point has no `coordinates` array".into())),
    };
    if !(2..=3).contains(&coordinates.len()) {
        return Err(err(format!(
            "the Point has {} coordinates; expected [lon, lat] or [lon, lat, altitude]",
            coordinates.len()
        )));
    }
    let mut lon_lat = [0.0; 2];
    for (value, (slot, what)) in coordinates
        .iter()
        .zip(lon_lat.iter_mut().zip(["longitude", "latitude"]))
    {
        *slot = value
            .as_f64()
            .ok_or_else(|| err(format!("the {what} is {}, not a number", kind(value))))?;
    }
    Ok(lon_lat)
}

/// Read a FeatureCollection of Points with their properties.
fn read_points_collection<R: Read>(input: R) -> Result<Points, InputError> {
    let root: Value = serde_json::from_reader(std::io::BufReader::new(input))
        .map_err(|e| InputError::Read(format!("not valid JSON: {e}")))?;
    let Value::Object(root) = root else {
        return Err(InputError::Read(format!(
            "expected a GeoJSON FeatureCollection, found {}",
            kind(&root)
        )));
    };
    match root.get("type") {
        Some(Value::String(t)) if t == "FeatureCollection" => {}
        Some(Value::String(t)) => {
            return Err(InputError::Read(format!(
                "expected a GeoJSON FeatureCollection, found a {t}"
            )))
        }
        _ => {
            return Err(InputError::Read(
                "expected a GeoJSON FeatureCollection: no `type` member".into(),
            ))
        }
    }
    let features = match root.get("features") {
        Some(Value::Array(f)) => f,
        _ => {
            return Err(InputError::Read(
                "the FeatureCollection has no `features` array".into(),
            ))
        }
    };
    if features.is_empty() {
        return Err(InputError::Empty);
    }
    let mut names: Vec<String> = Vec::new();
    let mut rows: Vec<Vec<(usize, Value)>> = Vec::with_capacity(features.len());
    let mut centres = Vec::with_capacity(features.len());
    let mut lon_lat = Vec::with_capacity(features.len());
    let mut index_of = rustc_hash::FxHashMap::default();
    for (i, feature) in features.iter().enumerate() {
        let Value::Object(object) = feature else {
            return Err(feature_error(
                i,
                format!("{}, not a Feature object", kind(feature)),
            ));
        };
        if object.get("type") != Some(&Value::String("Feature".into())) {
            return Err(feature_error(i, "its `type` is not \"Feature\""));
        }
        let point = point_of(i, object)?;
        let centre = lon_lat_to_vector(point[0], point[1])
            .map_err(|e| feature_error(i, format!("coordinates: {e}")))?;
        centres.push(centre);
        lon_lat.push(point);
        let mut row = Vec::new();
        let mut column = |name: &str| -> usize {
            *index_of.entry(name.to_string()).or_insert_with(|| {
                names.push(name.to_string());
                names.len() - 1
            })
        };
        match object.get("properties") {
            None | Some(Value::Null) => {}
            Some(Value::Object(properties)) => {
                for (name, value) in properties {
                    row.push((column(name), value.clone()));
                }
            }
            Some(other) => {
                return Err(feature_error(
                    i,
                    format!("`properties` is {}, not an object", kind(other)),
                ))
            }
        }
        if let Some(id) = object.get("id") {
            let has_id = object
                .get("properties")
                .and_then(Value::as_object)
                .is_some_and(|p| p.contains_key("id"));
            if !has_id {
                row.push((column("id"), id.clone()));
            }
        }
        rows.push(row);
    }
    let mut values = vec![Value::Null; rows.len() * names.len()];
    for (i, row) in rows.into_iter().enumerate() {
        for (k, value) in row {
            values[i * names.len() + k] = value;
        }
    }
    Ok(Points {
        centres,
        lon_lat,
        names,
        values,
    })
}

/// Caps from a FeatureCollection of Points, the radius property and its unit chosen as
/// `radius` says.
pub fn read_caps_geojson<R: Read>(input: R, radius: &RadiusSpec) -> Result<CapTable, InputError> {
    let points = read_points_collection(input)?;
    let (k, choice) = radius_column::choose(&points.names, radius).map_err(|e| match e {
        InputError::NoRadiusColumn => InputError::Read(
            "no radius property: expected `radius` (or one of radius_km, radius_deg, \
             radius_rad, radius_m), or name it with --radius-property"
                .into(),
        ),
        InputError::MissingNamedColumn(name) => {
            InputError::Read(format!("no feature has the property `{name}`"))
        }
        other => other,
    })?;
    let mut caps = Vec::with_capacity(points.centres.len());
    for (i, &centre) in points.centres.iter().enumerate() {
        let value = points.value(i, k);
        let r = value.as_f64().ok_or_else(|| {
            feature_error(
                i,
                format!(
                    "property `{}` is {}, not a number",
                    choice.column,
                    kind(value)
                ),
            )
        })?;
        let cap = Cap::from_vector(centre, choice.value(r), choice.cap_unit())
            .map_err(|e| feature_error(i, format!("property `{}`: {e}", choice.column)))?;
        caps.push(cap);
    }
    Ok(CapTable {
        caps,
        extra: points.columns(Some(k)),
        radius: choice,
    })
}

/// Query points from a FeatureCollection of Points, with their properties.
pub fn read_points_geojson<R: Read>(input: R) -> Result<PointTable, InputError> {
    let points = read_points_collection(input)?;
    Ok(PointTable {
        extra: points.columns(None),
        points: points.centres,
    })
}

/// Sites from a FeatureCollection of Points: columns `lon`, `lat`, then the properties;
/// with `value_property`, that property's finite positive number per feature.
pub fn read_sites_geojson<R: Read>(
    input: R,
    value_property: Option<&str>,
) -> Result<SiteTable, InputError> {
    let points = read_points_collection(input)?;
    let value_index = value_property
        .map(|name| {
            points
                .names
                .iter()
                .position(|n| n.eq_ignore_ascii_case(name))
                .ok_or_else(|| InputError::Read(format!("no feature has the property `{name}`")))
        })
        .transpose()?;
    let mut values = Vec::new();
    if let Some(k) = value_index {
        for i in 0..points.centres.len() {
            let value = points.value(i, k);
            match value.as_f64() {
                Some(x) if x.is_finite() && x > 0.0 => values.push(x),
                _ => {
                    return Err(feature_error(
                        i,
                        format!(
                            "property `{}` is {value}, not a finite positive number",
                            points.names[k]
                        ),
                    ))
                }
            }
        }
    }
    let mut columns = vec!["lon".to_string(), "lat".to_string()];
    let kept: Vec<usize> = (0..points.names.len())
        .filter(|k| {
            let name = &points.names[*k];
            !name.eq_ignore_ascii_case("lon") && !name.eq_ignore_ascii_case("lat")
        })
        .collect();
    columns.extend(kept.iter().map(|&k| points.names[k].clone()));
    let mut fields = Vec::with_capacity(points.centres.len() * columns.len());
    for (i, [lon, lat]) in points.lon_lat.iter().enumerate() {
        fields.push(lon.to_string().into());
        fields.push(lat.to_string().into());
        fields.extend(kept.iter().map(|&k| as_text(points.value(i, k)).into()));
    }
    Ok(SiteTable::new(
        columns,
        points.centres,
        value_property.map(|_| values),
        true,
        vec![0, 1],
        fields,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::radius_column::UnitName;

    fn spec(unit: Option<UnitName>) -> RadiusSpec {
        RadiusSpec {
            column: None,
            unit,
            sphere_radius_km: 1000.0,
        }
    }

    fn caps(text: &str) -> Result<CapTable, InputError> {
        read_caps_geojson(text.as_bytes(), &spec(None))
    }

    fn message(text: &str) -> String {
        caps(text).expect_err("an error").to_string()
    }

    fn collection(features: &[&str]) -> String {
        format!(
            r#"{{"type":"FeatureCollection","features":[{}]}}"#,
            features.join(",")
        )
    }

    fn point(lon: &str, lat: &str, properties: &str) -> String {
        format!(
            r#"{{"type":"Feature","geometry":{{"type":"Point","coordinates":[{lon},{lat}]}},"properties":{properties}}}"#
        )
    }

    #[test]
    fn points_with_radius_and_kept_properties() {
        let text = collection(&[
            &point("90", "0", r#"{"name":"a","radius_km":100,"elev":12}"#),
            &point("0", "90", r#"{"radius_km":50,"name":"b","open":true}"#),
        ]);
        let table = caps(&text).unwrap();
        assert_eq!(table.caps[0].centre(), [0.0, 1.0, 0.0]);
        assert_eq!(table.caps[0].radius(), 0.1);
        assert_eq!(table.caps[1].radius(), 0.05);
        assert_eq!(table.radius.unit, UnitName::Km);
        assert_eq!(table.extra.names, ["name", "elev", "open"]);
        assert_eq!(
            table.extra.text(1).iter().map(|s| &**s).collect::<Vec<_>>(),
            ["b", "", "true"]
        );
        assert_eq!(
            table
                .extra
                .json(0)
                .unwrap()
                .iter()
                .map(|s| &**s)
                .collect::<Vec<_>>(),
            ["\"a\"", "12", "null"]
        );
    }

    #[test]
    fn feature_id_becomes_a_property() {
        let text = collection(&[
            r#"{"type":"Feature","id":7,"geometry":{"type":"Point","coordinates":[0,0,5]},"properties":{"radius":1}}"#,
        ]);
        let table = caps(&text).unwrap();
        assert_eq!(table.extra.names, ["id"]);
        assert_eq!(&*table.extra.text(0)[0], "7");
    }

    #[test]
    fn errors_name_the_feature_and_the_problem() {
        let good = point("0", "0", r#"{"radius":1}"#);
        for (feature, expected) in [
            (point("0", "95", r#"{"radius":1}"#), "feature 1: coordinates: latitude 95"),
            (point("0", "0", r#"{"radius":"1"}"#), "feature 1: property `radius` is a string"),
            (point("0", "0", r#"{"radius":100}"#), "feature 1: property `radius`:"),
            (point("0", "0", r#"{"r":1}"#), "feature 1: property `radius` is null"),
            (point("\"a\"", "0", r#"{"radius":1}"#), "feature 1: the longitude is a string"),
            (
                r#"{"type":"Feature","geometry":{"type":"LineString","coordinates":[[0,0],[1,1]]},"properties":{"radius":1}}"#.into(),
                "feature 1: the geometry is a LineString",
            ),
            (
                r#"{"type":"Feature","geometry":null,"properties":{"radius":1}}"#.into(),
                "feature 1: the geometry is null",
            ),
            ("[1,2]".into(), "feature 1: an array, not a Feature"),
        ] {
            let text = collection(&[&good, &feature]);
            let got = message(&text);
            assert!(got.starts_with(expected), "{got} / {expected}");
        }
        assert!(message("{\"type\":\"Feature\"}").contains("found a Feature"));
        assert!(message("{\"type\":").contains("not valid JSON"));
        assert!(matches!(caps(&collection(&[])), Err(InputError::Empty)));
        let no_radius = collection(&[&point("0", "0", r#"{"name":"x"}"#)]);
        assert!(message(&no_radius).contains("no radius property"));
        let conflict = read_caps_geojson(
            collection(&[&point("0", "0", r#"{"radius_km":1}"#)]).as_bytes(),
            &spec(Some(UnitName::Deg)),
        );
        assert!(matches!(conflict, Err(InputError::UnitConflict { .. })));
    }

    #[test]
    fn query_points_and_sites() {
        let text = collection(&[
            &point("180", "0", r#"{"name":"q","area":2}"#),
            &point("0", "-90", r#"{"area":1.5}"#),
        ]);
        let points = read_points_geojson(text.as_bytes()).unwrap();
        assert_eq!(points.points[1], [0.0, 0.0, -1.0]);
        assert_eq!(points.extra.names, ["name", "area"]);
        let sites = read_sites_geojson(text.as_bytes(), Some("area")).unwrap();
        assert_eq!(sites.columns, ["lon", "lat", "name", "area"]);
        assert_eq!(sites.values, Some(vec![2.0, 1.5]));
        assert_eq!(&*sites.fields(1)[1], "-90");
        let bad = collection(&[&point("0", "0", r#"{"area":0}"#)]);
        let error = read_sites_geojson(bad.as_bytes(), Some("area")).unwrap_err();
        assert!(error
            .to_string()
            .starts_with("feature 0: property `area` is 0"));
    }
}
