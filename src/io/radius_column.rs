//! Which column (CSV) or property (GeoJSON) holds the radius, and in which unit it is read.
//!
//! Without a name from the user, the column is `radius`, or else the one column named
//! `radius_<unit>` (`radius_km`, `radius_deg`, `radius_rad`, `radius_m`). The unit is the one
//! given by the user (`--radius-unit`), or else the one the column's name ends with
//! (`_km`, `_m`, `_deg`/`_degrees`, `_rad`/`_radians`), or else degrees. A unit given by the
//! user that contradicts the column's name is an error: the input would be read in a unit its
//! own header denies, and no choice between the two is safe to make silently.

use super::InputError;
use crate::cap::RadiusUnit;

/// A unit a radius column can be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitName {
    /// Degrees of arc.
    Deg,
    /// Radians of arc.
    Rad,
    /// Kilometres on the sphere.
    Km,
    /// Metres on the sphere.
    M,
}

impl UnitName {
    /// The short name used by `--radius-unit` and in messages.
    pub fn label(self) -> &'static str {
        match self {
            UnitName::Deg => "deg",
            UnitName::Rad => "rad",
            UnitName::Km => "km",
            UnitName::M => "m",
        }
    }

    /// The unit a column name says, from its ending (case-insensitive).
    fn of_name(name: &str) -> Option<UnitName> {
        let name = name.to_ascii_lowercase();
        let (_, suffix) = name.rsplit_once('_')?;
        match suffix {
            "km" => Some(UnitName::Km),
            "m" => Some(UnitName::M),
            "deg" | "degrees" => Some(UnitName::Deg),
            "rad" | "radians" => Some(UnitName::Rad),
            _ => None,
        }
    }
}

/// How the user asked for the radius to be read.
#[derive(Clone, Debug)]
pub struct RadiusSpec {
    /// The column or property named by the user, matched case-insensitively.
    pub column: Option<String>,
    /// The unit given by the user.
    pub unit: Option<UnitName>,
    /// The sphere's radius in km, for radii in km or m.
    pub sphere_radius_km: f64,
}

impl RadiusSpec {
    /// The column `radius` (or the one `radius_<unit>`) read in `unit`, as the library's
    /// callers name it.
    pub fn in_unit(unit: RadiusUnit) -> RadiusSpec {
        let (unit, sphere_radius_km) = match unit {
            RadiusUnit::Radians => (UnitName::Rad, 1.0),
            RadiusUnit::Kilometres { sphere_radius_km } => (UnitName::Km, sphere_radius_km),
            _ => (UnitName::Deg, 1.0),
        };
        RadiusSpec {
            column: None,
            unit: Some(unit),
            sphere_radius_km,
        }
    }
}

/// Where the unit of the radius came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitSource {
    /// `--radius-unit` (the column's name, if it names a unit, agrees).
    Flag,
    /// The column's name.
    ColumnName,
    /// Neither: degrees.
    Default,
}

/// The radius column chosen and the unit it is read in.
#[derive(Clone, Debug, PartialEq)]
pub struct RadiusChoice {
    /// The column's name as written in the input.
    pub column: String,
    /// The unit its values are in.
    pub unit: UnitName,
    /// Why that unit.
    pub source: UnitSource,
    sphere_radius_km: f64,
}

impl RadiusChoice {
    /// The choice for an input without column names (a binary array).
    pub fn unnamed(spec: &RadiusSpec) -> RadiusChoice {
        RadiusChoice {
            column: "radius".into(),
            unit: spec.unit.unwrap_or(UnitName::Deg),
            source: if spec.unit.is_some() {
                UnitSource::Flag
            } else {
                UnitSource::Default
            },
            sphere_radius_km: spec.sphere_radius_km,
        }
    }

    /// The unit for [`crate::Cap`], after [`RadiusChoice::value`].
    pub fn cap_unit(&self) -> RadiusUnit {
        match self.unit {
            UnitName::Deg => RadiusUnit::Degrees,
            UnitName::Rad => RadiusUnit::Radians,
            UnitName::Km | UnitName::M => RadiusUnit::Kilometres {
                sphere_radius_km: self.sphere_radius_km,
            },
        }
    }

    /// A value of the column in the unit of [`RadiusChoice::cap_unit`] (metres become km).
    pub fn value(&self, x: f64) -> f64 {
        if self.unit == UnitName::M {
            x / 1000.0
        } else {
            x
        }
    }

    /// A short sentence for summaries: ``column `radius_km` in km (from the column name)``.
    pub fn describe(&self) -> String {
        let why = match self.source {
            UnitSource::Flag => "from --radius-unit",
            UnitSource::ColumnName => "from the column name",
            UnitSource::Default => "the default; say --radius-unit or name it radius_km",
        };
        format!("column `{}` in {} ({why})", self.column, self.unit.label())
    }
}

/// The names `radius_<unit>` looked for when no column is named.
const UNIT_COLUMNS: [&str; 4] = ["radius_km", "radius_deg", "radius_rad", "radius_m"];

/// Choose the radius column among `names` as `spec` says: its index and the choice.
pub fn choose(names: &[String], spec: &RadiusSpec) -> Result<(usize, RadiusChoice), InputError> {
    let find = |wanted: &str| names.iter().position(|n| n.eq_ignore_ascii_case(wanted));
    let index = match &spec.column {
        Some(wanted) => {
            find(wanted).ok_or_else(|| InputError::MissingNamedColumn(wanted.clone()))?
        }
        None => match find("radius") {
            Some(k) => k,
            None => {
                let found: Vec<usize> = UNIT_COLUMNS.iter().filter_map(|w| find(w)).collect();
                match found[..] {
                    [k] => k,
                    [] => return Err(InputError::NoRadiusColumn),
                    _ => {
                        return Err(InputError::AmbiguousRadius(
                            found.iter().map(|&k| names[k].clone()).collect(),
                        ))
                    }
                }
            }
        },
    };
    let column = names[index].clone();
    let named = UnitName::of_name(&column);
    let (unit, source) = match (spec.unit, named) {
        (Some(flag), Some(named)) if flag != named => {
            return Err(InputError::UnitConflict {
                column,
                named: named.label(),
                flag: flag.label(),
            })
        }
        (Some(flag), _) => (flag, UnitSource::Flag),
        (None, Some(named)) => (named, UnitSource::ColumnName),
        (None, None) => (UnitName::Deg, UnitSource::Default),
    };
    Ok((
        index,
        RadiusChoice {
            column,
            unit,
            source,
            sphere_radius_km: spec.sphere_radius_km,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    fn spec(column: Option<&str>, unit: Option<UnitName>) -> RadiusSpec {
        RadiusSpec {
            column: column.map(str::to_string),
            unit,
            sphere_radius_km: 6371.0,
        }
    }

    #[test]
    fn unit_from_the_column_name_or_the_flag() {
        let header = names(&["name", "lon", "lat", "Radius_KM"]);
        let (k, choice) = choose(&header, &spec(None, None)).unwrap();
        assert_eq!(
            (k, choice.unit, choice.source),
            (3, UnitName::Km, UnitSource::ColumnName)
        );
        let (_, choice) = choose(&header, &spec(None, Some(UnitName::Km))).unwrap();
        assert_eq!(choice.source, UnitSource::Flag);
        assert!(matches!(
            choose(&header, &spec(None, Some(UnitName::Deg))),
            Err(InputError::UnitConflict {
                named: "km",
                flag: "deg",
                ..
            })
        ));
        let (_, choice) = choose(&names(&["lon", "lat", "radius"]), &spec(None, None)).unwrap();
        assert_eq!(
            (choice.unit, choice.source),
            (UnitName::Deg, UnitSource::Default)
        );
        let (_, choice) = choose(
            &names(&["lon", "lat", "reach_m"]),
            &spec(Some("REACH_M"), None),
        )
        .unwrap();
        assert_eq!((choice.unit, choice.value(2500.0)), (UnitName::M, 2.5));
    }

    #[test]
    fn missing_and_ambiguous_columns() {
        assert!(matches!(
            choose(&names(&["lon", "lat"]), &spec(None, None)),
            Err(InputError::NoRadiusColumn)
        ));
        assert!(matches!(
            choose(&names(&["lon", "lat", "radius_km", "radius_deg"]), &spec(None, None)),
            Err(InputError::AmbiguousRadius(list)) if list.len() == 2
        ));
        assert!(matches!(
            choose(&names(&["lon", "lat", "radius"]), &spec(Some("r"), None)),
            Err(InputError::MissingNamedColumn(name)) if name == "r"
        ));
        // `radius` wins over `radius_km` when both are there.
        let (k, _) = choose(&names(&["radius_km", "radius"]), &spec(None, None)).unwrap();
        assert_eq!(k, 1);
    }
}
