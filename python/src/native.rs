//! The compiled diagram class: construction and queries with the GIL released, results as
//! numpy arrays that take over the Rust buffers (no copy after the result is computed).

use crate::{claim, input};
use numpy::ndarray::Array2;
use numpy::{Element, IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;
use rayon::prelude::*;
use spherical_laguerre::diagram::Certificate;
use spherical_laguerre::geojson::{self, Options, Properties, Value};
use spherical_laguerre::{
    cap_contributions, compare, components_with_locator, diagram, union_boundary, Arc, Cap,
    Diagram, Locator, Method,
};
use std::sync::OnceLock;

/// A diagram on the unit sphere with the caps it was built from; the point locator is built
/// on the first query that needs it.
#[pyclass(frozen, module = "spherical_laguerre._native", name = "Diagram")]
pub(crate) struct NativeDiagram {
    caps: Vec<Cap>,
    diagram: Diagram,
    locator: OnceLock<Locator>,
}

/// A certificate as Python receives it: whether the claim is certified, the number of
/// violations, the first ones in words, and the counts checked (caps, non-empty cells,
/// vertices, edges, hidden caps, duplicates, coordinates).
type CertificateTuple = (bool, usize, Vec<String>, [usize; 7]);

/// Two arrays returned together.
type Two<'py, A, B> = (Bound<'py, A>, Bound<'py, B>);

/// The union boundary as arrays: area, circle per arc, start and end points (NaN for a full
/// circle), the full-circle mask and the loops as offsets into the arcs.
type UnionArrays<'py> = (
    f64,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<i64>>,
);

#[pymethods]
impl NativeDiagram {
    /// The diagram of caps centred at the directions `points[i] - center` with angular radii
    /// `radii` (radians; `None`: all 0), built by `method` ("clip" or "hull").
    #[staticmethod]
    #[pyo3(signature = (points, radii, center, method))]
    fn from_points(
        py: Python<'_>,
        points: PyReadonlyArray2<'_, f64>,
        radii: Option<PyReadonlyArray1<'_, f64>>,
        center: [f64; 3],
        method: &str,
    ) -> PyResult<NativeDiagram> {
        let method = parse_method(method)?;
        let points = points.as_array();
        let radii = radii.as_ref().map(|r| r.as_array());
        py.detach(|| build(input::caps_from_points(points, radii, center), method))
    }

    /// The diagram of caps at longitudes and latitudes in degrees with radii in kilometres on
    /// a sphere of `sphere_radius_km` (`None`: all 0).
    #[staticmethod]
    #[pyo3(signature = (lon, lat, radii_km, sphere_radius_km, method))]
    fn from_lon_lat(
        py: Python<'_>,
        lon: PyReadonlyArray1<'_, f64>,
        lat: PyReadonlyArray1<'_, f64>,
        radii_km: Option<PyReadonlyArray1<'_, f64>>,
        sphere_radius_km: f64,
        method: &str,
    ) -> PyResult<NativeDiagram> {
        let method = parse_method(method)?;
        let (lon, lat) = (lon.as_array(), lat.as_array());
        let radii_km = radii_km.as_ref().map(|r| r.as_array());
        py.detach(|| {
            build(
                input::caps_from_lon_lat(lon, lat, radii_km, sphere_radius_km),
                method,
            )
        })
    }

    /// Number of caps (input rows).
    fn __len__(&self) -> usize {
        self.caps.len()
    }

    /// The algorithm that built the diagram, "clip" or "hull".
    #[getter]
    fn method(&self) -> &'static str {
        self.diagram.method().name()
    }

    /// The unit centres of the caps, (N, 3).
    fn centres<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat = self.caps.iter().flat_map(Cap::centre).collect();
        matrix(py, self.caps.len(), 3, flat)
    }

    /// The angular radii of the caps in radians, (N,).
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.caps
            .iter()
            .map(Cap::radius)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// The Voronoi vertices on the sphere of `radius` around `center`, (V, 3).
    fn vertices<'py>(
        &self,
        py: Python<'py>,
        radius: f64,
        center: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let vertices = self.diagram.vertices();
        let flat = py.detach(|| {
            vertices
                .iter()
                .flat_map(|v| [0, 1, 2].map(|k| radius * v[k] + center[k]))
                .collect()
        });
        matrix(py, vertices.len(), 3, flat)
    }

    /// The regions as compressed rows: cell `i` is `indices[indptr[i]:indptr[i + 1]]`, its
    /// vertices counter-clockwise seen from outside (none for an empty cell).
    fn regions_csr<'py>(&self, py: Python<'py>) -> Two<'py, PyArray1<i64>, PyArray1<i64>> {
        let (indptr, indices) = py.detach(|| {
            let n = self.diagram.len();
            let mut indptr = Vec::with_capacity(n + 1);
            let mut indices = Vec::new();
            indptr.push(0i64);
            for i in 0..n as u32 {
                if let Some(cell) = self.diagram.cell(i) {
                    indices.extend(cell.vertices.iter().map(|&v| i64::from(v)));
                }
                indptr.push(indices.len() as i64);
            }
            (indptr, indices)
        });
        (indptr.into_pyarray(py), indices.into_pyarray(py))
    }

    /// The regions as a list of lists of vertex indices (`[]` for an empty cell).
    fn regions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let empty: &[u32] = &[];
        let lists = (0..self.diagram.len() as u32)
            .map(|i| PyList::new(py, self.diagram.cell(i).map_or(empty, |c| c.vertices)))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, lists)
    }

    /// Cell areas on the unit sphere in steradians, 0 for empty cells, (N,).
    fn areas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let areas: Vec<f64> = py.detach(|| {
            (0..self.diagram.len() as u32)
                .map(|i| self.diagram.cell(i).map_or(0.0, |c| c.area))
                .collect()
        });
        areas.into_pyarray(py)
    }

    /// The edges: the two cells of each, (E, 2) with `cells[0] < cells[1]`, and its two end
    /// vertices counter-clockwise around `cells[0]`, (E, 2), `[-1, -1]` for a full great
    /// circle.
    fn ridges<'py>(&self, py: Python<'py>) -> PyResult<Two<'py, PyArray2<i64>, PyArray2<i64>>> {
        let edges = self.diagram.edges();
        let (cells, vertices): (Vec<i64>, Vec<i64>) = py.detach(|| {
            let cells = edges.iter().flat_map(|e| e.cells.map(i64::from)).collect();
            let vertices = edges
                .iter()
                .flat_map(|e| e.vertices.map_or([-1, -1], |v| v.map(i64::from)))
                .collect();
            (cells, vertices)
        });
        Ok((
            matrix(py, edges.len(), 2, cells)?,
            matrix(py, edges.len(), 2, vertices)?,
        ))
    }

    /// `[k, i]` for every row `k` repeating an earlier row `i`, (K, 2).
    fn duplicates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let pairs = self.diagram.duplicates();
        let flat = pairs.iter().flat_map(|p| p.map(i64::from)).collect();
        matrix(py, pairs.len(), 2, flat)
    }

    /// Whether each cell is empty (a cap hidden by the others, or a duplicate row), (N,).
    fn empty<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        (0..self.diagram.len() as u32)
            .map(|i| self.diagram.cell(i).is_none())
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// For each direction `q[i] - center`: the generator owning it and whether it lies in the
    /// union of the closed caps, both decided exactly.
    fn locate<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'_, f64>,
        center: [f64; 3],
    ) -> PyResult<Two<'py, PyArray1<i64>, PyArray1<bool>>> {
        let q = q.as_array();
        let (cells, inside) = py
            .detach(|| {
                let directions = input::directions(q, center)?;
                let locator = self.locator();
                let (cells, inside): (Vec<i64>, Vec<bool>) = locator
                    .locate_in_union_many(&directions)
                    .into_iter()
                    .map(|(cell, inside)| (i64::from(cell), inside))
                    .unzip();
                Ok::<_, String>((cells, inside))
            })
            .map_err(PyValueError::new_err)?;
        Ok((cells.into_pyarray(py), inside.into_pyarray(py)))
    }

    /// The union of the caps on the sphere of `radius` around `center`: its area, then per
    /// arc (loop after loop) its circle, start and end points (NaN rows for a full circle)
    /// and a full-circle mask, then the loops as offsets into the arcs.
    fn union<'py>(
        &self,
        py: Python<'py>,
        radius: f64,
        center: [f64; 3],
    ) -> PyResult<UnionArrays<'py>> {
        let boundary = py.detach(|| union_boundary(&self.diagram));
        let arcs = boundary.loops.iter().map(Vec::len).sum::<usize>();
        let mut circle = Vec::with_capacity(arcs);
        let mut start = Vec::with_capacity(arcs * 3);
        let mut end = Vec::with_capacity(arcs * 3);
        let mut full = Vec::with_capacity(arcs);
        let mut loops = vec![0i64];
        let place = |p: [f64; 3]| [0, 1, 2].map(|k| radius * p[k] + center[k]);
        for arc in boundary.loops.iter().flatten() {
            circle.push(i64::from(arc.circle()));
            match *arc {
                Arc::Part { from, to, .. } => {
                    start.extend(place(from));
                    end.extend(place(to));
                    full.push(false);
                }
                Arc::Full { .. } => {
                    start.extend([f64::NAN; 3]);
                    end.extend([f64::NAN; 3]);
                    full.push(true);
                }
                _ => {
                    return Err(PyRuntimeError::new_err(
                        "the library returned a kind of union arc this package does not know",
                    ))
                }
            }
        }
        for lp in &boundary.loops {
            loops.push(loops.last().copied().unwrap_or(0) + lp.len() as i64);
        }
        Ok((
            boundary.area * radius * radius,
            circle.into_pyarray(py),
            matrix(py, arcs, 3, start)?,
            matrix(py, arcs, 3, end)?,
            full.into_pyarray(py),
            loops.into_pyarray(py),
        ))
    }

    /// The connected components of the union of the closed caps: their number and the
    /// component of every row, numbered in order of first appearance.
    fn components<'py>(&self, py: Python<'py>) -> (u32, Bound<'py, PyArray1<i64>>) {
        let components = py.detach(|| components_with_locator(&self.diagram, self.locator()));
        let labels: Vec<i64> = components.component.iter().map(|&c| i64::from(c)).collect();
        (components.count, labels.into_pyarray(py))
    }

    /// The spherical centroids of the cells on the sphere of `radius` around `center`, (N, 3),
    /// NaN rows for empty cells and for a cell that is the whole sphere.
    fn centroids<'py>(
        &self,
        py: Python<'py>,
        radius: f64,
        center: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat = py.detach(|| {
            (0..self.diagram.len() as u32)
                .into_par_iter()
                .with_min_len(1 << 12)
                .flat_map_iter(|i| match self.diagram.centroid(i) {
                    Some(c) => [0, 1, 2].map(|k| radius * c[k] + center[k]),
                    None => [f64::NAN; 3],
                })
                .collect()
        });
        matrix(py, self.diagram.len(), 3, flat)
    }

    /// The diagram (`kind` "diagram"), the union of the caps ("union") or its connected
    /// components ("components") as GeoJSON, the text `slvd <kind> --format geojson` writes
    /// (see the library's `geojson` module). `names` and `columns` are the cells' extra
    /// properties (diagram only), one column of N values per name: text when `text[k]`, else
    /// one JSON value each (written as serde_json writes it, as `slvd` does for GeoJSON
    /// input). `sphere_radius_km` scales `area_km2`; `delaunay` adds the Delaunay edges.
    #[pyo3(signature = (kind, names, columns, text, sphere_radius_km, delaunay))]
    #[allow(clippy::too_many_arguments)]
    fn geojson(
        &self,
        py: Python<'_>,
        kind: &str,
        names: Vec<String>,
        columns: Vec<Vec<String>>,
        text: Vec<bool>,
        sphere_radius_km: f64,
        delaunay: bool,
    ) -> PyResult<String> {
        if !(sphere_radius_km.is_finite() && sphere_radius_km > 0.0 && sphere_radius_km <= 1e150) {
            return Err(PyValueError::new_err(format!(
                "sphere_radius_km must be positive and at most 1e150, got {sphere_radius_km}"
            )));
        }
        let bytes = py
            .detach(|| {
                let properties = ColumnProperties::new(names, columns, text, self.caps.len())?;
                let mut out = Vec::new();
                match kind {
                    "diagram" => {
                        let options = Options {
                            sphere_radius_km,
                            delaunay,
                            properties: Some(&properties),
                        };
                        geojson::write_diagram(&self.diagram, &self.caps, &options, &mut out)
                    }
                    _ if !properties.names.is_empty() => {
                        return Err(format!(
                            "properties are written on the cells of kind=\"diagram\" only, not on \
                             kind={kind:?}"
                        ))
                    }
                    "union" => {
                        let boundary = union_boundary(&self.diagram);
                        geojson::write_union(&self.diagram, &boundary, sphere_radius_km, &mut out)
                    }
                    "components" => {
                        let found = components_with_locator(&self.diagram, self.locator());
                        let boundary = union_boundary(&self.diagram);
                        let shares = cap_contributions(&self.diagram);
                        geojson::write_components(
                            &self.diagram,
                            &boundary,
                            &found,
                            &shares,
                            sphere_radius_km,
                            &mut out,
                        )
                    }
                    other => {
                        return Err(format!(
                            "kind must be \"diagram\", \"union\" or \"components\", got {other:?}"
                        ))
                    }
                }
                .map_err(|e| format!("writing GeoJSON: {e}"))?;
                Ok::<_, String>(out)
            })
            .map_err(PyValueError::new_err)?;
        String::from_utf8(bytes).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The exact certificate of this diagram (`Diagram::certify`).
    fn certify(&self, py: Python<'_>) -> CertificateTuple {
        py.detach(|| certificate_tuple(&self.diagram.certify(&self.caps)))
    }

    /// Build the diagram with the other method too and compare: the combinatorial
    /// differences between the two, and the invariant violations of either.
    fn check(&self, py: Python<'_>) -> PyResult<(Vec<String>, Vec<String>)> {
        let other = match self.diagram.method() {
            Method::Hull => Method::Clip,
            _ => Method::Hull,
        };
        py.detach(|| {
            let other = diagram(&self.caps, other).map_err(|e| e.to_string())?;
            let differences = compare(&self.diagram, &other)
                .iter()
                .map(ToString::to_string)
                .collect();
            let mut violations = Vec::new();
            for d in [&self.diagram, &other] {
                if let Err(found) = d.validate() {
                    let name = d.method().name();
                    violations.extend(found.iter().map(|v| format!("{name}: {v}")));
                }
            }
            Ok::<_, String>((differences, violations))
        })
        .map_err(PyValueError::new_err)
    }
}

impl NativeDiagram {
    fn locator(&self) -> &Locator {
        self.locator.get_or_init(|| self.diagram.locator())
    }
}

/// Extra cell properties for the GeoJSON output: per column its name, its N values and
/// whether they are text (else JSON values, already checked and in serde_json's form).
struct ColumnProperties {
    names: Vec<String>,
    columns: Vec<Vec<String>>,
    text: Vec<bool>,
}

impl ColumnProperties {
    /// Check that every column has `n` values and every JSON value is one JSON value, and
    /// write those as serde_json writes them.
    fn new(
        names: Vec<String>,
        mut columns: Vec<Vec<String>>,
        text: Vec<bool>,
        n: usize,
    ) -> Result<ColumnProperties, String> {
        if columns.len() != names.len() || text.len() != names.len() {
            return Err(format!(
                "{} property names, {} columns and {} text flags: one of each per property",
                names.len(),
                columns.len(),
                text.len()
            ));
        }
        for ((name, column), &is_text) in names.iter().zip(&mut columns).zip(&text) {
            if column.len() != n {
                return Err(format!(
                    "properties[{name:?}] has {} values, expected {n} (one per point)",
                    column.len()
                ));
            }
            if is_text {
                continue;
            }
            for (row, value) in column.iter_mut().enumerate() {
                let parsed: serde_json::Value = serde_json::from_str(value).map_err(|e| {
                    format!("properties[{name:?}][{row}] is not one JSON value: {e}")
                })?;
                *value = parsed.to_string();
            }
        }
        Ok(ColumnProperties {
            names,
            columns,
            text,
        })
    }
}

impl Properties for ColumnProperties {
    fn names(&self) -> &[String] {
        &self.names
    }

    fn value(&self, row: usize, column: usize) -> Value<'_> {
        let value = &self.columns[column][row];
        if self.text[column] {
            Value::Text(value)
        } else {
            Value::Json(value)
        }
    }
}

/// The unit vectors of longitudes and latitudes in degrees, (N, 3), converted as the caps of
/// [`NativeDiagram::from_lon_lat`] are (exact at multiples of 90 degrees).
#[pyfunction]
pub(crate) fn lon_lat_to_xyz<'py>(
    py: Python<'py>,
    lon: PyReadonlyArray1<'_, f64>,
    lat: PyReadonlyArray1<'_, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (lon, lat) = (lon.as_array(), lat.as_array());
    let caps = py
        .detach(|| input::caps_from_lon_lat(lon, lat, None, 1.0))
        .map_err(PyValueError::new_err)?;
    let flat = caps.iter().flat_map(Cap::centre).collect();
    matrix(py, caps.len(), 3, flat)
}

/// The exact certificate of a diagram claimed in scipy's form: the caps as in
/// [`NativeDiagram::from_points`], the vertices on the sphere of `radius` around `center`,
/// the regions as compressed rows (see [`claim::claim_from_regions`]), the claimed duplicate
/// rows `[k, i]`, and the distance allowed between a given vertex and the exact one on the
/// unit sphere.
#[pyfunction]
#[pyo3(signature = (points, radii, center, radius, vertices, indptr, indices, duplicates, tolerance))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn certify_regions(
    py: Python<'_>,
    points: PyReadonlyArray2<'_, f64>,
    radii: Option<PyReadonlyArray1<'_, f64>>,
    center: [f64; 3],
    radius: f64,
    vertices: PyReadonlyArray2<'_, f64>,
    indptr: PyReadonlyArray1<'_, i64>,
    indices: PyReadonlyArray1<'_, i64>,
    duplicates: PyReadonlyArray2<'_, i64>,
    tolerance: f64,
) -> PyResult<CertificateTuple> {
    let points = points.as_array();
    let radii = radii.as_ref().map(|r| r.as_array());
    let vertices = vertices.as_array();
    let (indptr, indices) = (indptr.as_array(), indices.as_array());
    let duplicates = duplicates.as_array();
    py.detach(|| {
        let caps = input::caps_from_points(points, radii, center)?;
        if vertices.ncols() != 3 {
            return Err(format!(
                "vertices must have shape (V, 3), got ({}, {})",
                vertices.nrows(),
                vertices.ncols()
            ));
        }
        let unit = (0..vertices.nrows())
            .map(|w| [0, 1, 2].map(|k| (vertices[[w, k]] - center[k]) / radius))
            .collect();
        let n = caps.len() as i64;
        let pairs = (0..duplicates.nrows())
            .map(|r| {
                let pair = [duplicates[[r, 0]], duplicates[[r, 1]]];
                if pair.iter().all(|&k| (0..n).contains(&k)) {
                    Ok(pair.map(|k| k as u32))
                } else {
                    Err(format!(
                        "duplicates[{r}] = {pair:?} names a row out of range"
                    ))
                }
            })
            .collect::<Result<_, _>>()?;
        let (indptr, indices) = (indptr.to_vec(), indices.to_vec());
        let claim = claim::claim_from_regions(&caps, unit, &indptr, &indices, pairs)?;
        Ok(certificate_tuple(&claim.certify(&caps, tolerance)))
    })
    .map_err(PyValueError::new_err)
}

fn certificate_tuple(certificate: &Certificate) -> CertificateTuple {
    let c = &certificate.counts;
    (
        certificate.is_certified(),
        certificate.violation_count(),
        certificate
            .violations()
            .iter()
            .map(ToString::to_string)
            .collect(),
        [
            c.caps,
            c.cells,
            c.vertices,
            c.edges,
            c.hidden,
            c.duplicates,
            c.coordinates,
        ],
    )
}

/// The diagram of validated caps, or the validation error as a `ValueError`.
fn build(caps: Result<Vec<Cap>, String>, method: Method) -> PyResult<NativeDiagram> {
    let caps = caps.map_err(PyValueError::new_err)?;
    let diagram = diagram(&caps, method).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(NativeDiagram {
        caps,
        diagram,
        locator: OnceLock::new(),
    })
}

fn parse_method(method: &str) -> PyResult<Method> {
    match method {
        "clip" => Ok(Method::Clip),
        "hull" => Ok(Method::Hull),
        other => Err(PyValueError::new_err(format!(
            "method must be \"clip\" or \"hull\", got {other:?}"
        ))),
    }
}

/// A `rows x columns` array owning `flat` (row-major), without copying it.
fn matrix<T: Element>(
    py: Python<'_>,
    rows: usize,
    columns: usize,
    flat: Vec<T>,
) -> PyResult<Bound<'_, PyArray2<T>>> {
    Array2::from_shape_vec((rows, columns), flat)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))
}
