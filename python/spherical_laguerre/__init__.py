"""Exact spherical Laguerre Voronoi diagrams: a weighted ``SphericalVoronoi``.

Each generator is a cap (a circle on the sphere) with a centre direction and an angular
radius ``r_i < pi/2``. Cap ``i`` owns the directions ``u`` where its Laguerre proximity
``(u . c_i) / cos r_i`` is the largest; with equal radii this is the ordinary spherical
Voronoi diagram of the centres, the one ``scipy.spatial.SphericalVoronoi`` computes. Every
combinatorial decision (which cells are empty, which cells meet, which generators meet at a
vertex, duplicates, point location) is exact for the input as rounded to float64; only
coordinates and areas are rounded.

The class :class:`SphericalLaguerreVoronoi` keeps scipy's attribute names and meanings
(``points``, ``vertices``, ``regions``, ``calculate_areas()``), and adds the weights, the
edges, empty cells, duplicates, point location, the union of the caps and its components.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._native import EARTH_RADIUS_KM

__all__ = [
    "EARTH_RADIUS_KM",
    "Certificate",
    "CertificateError",
    "Check",
    "SphericalLaguerreVoronoi",
    "UnionBoundary",
    "km_to_radians",
    "lonlat_to_xyz",
    "verify",
    "xyz_to_lonlat",
]


class UnionBoundary(NamedTuple):
    """The union of the closed caps, as returned by :meth:`SphericalLaguerreVoronoi.union`.

    The boundary is made of arcs of the caps' circles, listed loop after loop; each arc runs
    counter-clockwise around its own cap's centre seen from outside the sphere, so the union
    lies on its left, and ends where the next arc of its loop starts. Holes of the union are
    loops too.
    """

    area: float
    """Area of the union (``radius**2`` times steradians)."""
    circle: NDArray[np.int64]
    """(A,) the cap whose circle each arc is part of."""
    start: NDArray[np.float64]
    """(A, 3) where each arc starts; NaN rows for full circles."""
    end: NDArray[np.float64]
    """(A, 3) where each arc ends; NaN rows for full circles."""
    full: NDArray[np.bool_]
    """(A,) whether the arc is a whole circle (its cap meets no other cap's cell)."""
    loops_indptr: NDArray[np.int64]
    """(L + 1,) loop ``k`` is the arcs ``loops_indptr[k]:loops_indptr[k + 1]``."""


class Check(NamedTuple):
    """The agreement of the two construction methods, from :meth:`SphericalLaguerreVoronoi.check`."""

    agree: bool
    """Whether both methods built the same diagram (cells, edges, vertices, duplicates)."""
    valid: bool
    """Whether both diagrams pass the library's invariant checks."""
    differences: list[str]
    """Descriptions of the combinatorial differences (empty when ``agree``)."""
    violations: list[str]
    """Descriptions of invariant violations of either diagram (empty when ``valid``)."""


class Certificate(NamedTuple):
    """The outcome of an exact certificate, from :func:`verify` or :meth:`SphericalLaguerreVoronoi.certify`.

    The certificate proves, with every decision exact, that the claimed regions are the
    diagram of the caps: each vertex is where its regions' caps meet and no other cap beats
    them there, each edge lies on its two caps' bisector, each region is a convex cycle
    counter-clockwise seen from outside, neighbours agree, every cap without a region is
    hidden by the others, the regions cover the sphere once, and each given vertex lies
    within ``tolerance`` of the exact vertex. Otherwise it names the first violations.
    """

    certified: bool
    """Whether the claim is proven to be the diagram."""
    violation_count: int
    """How many violations were found."""
    violations: list[str]
    """The first violations (at most 20), in words."""
    counts: dict[str, int]
    """What was checked: ``caps``, ``cells`` (non-empty), ``vertices``, ``edges``,
    ``hidden`` (caps proven hidden), ``duplicates`` and ``coordinates``."""


class CertificateError(Exception):
    """Raised by :func:`verify` when the claimed diagram is wrong; ``certificate`` says how."""

    def __init__(self, certificate: Certificate) -> None:
        self.certificate = certificate
        shown = "\n".join(f"  - {v}" for v in certificate.violations[:10])
        super().__init__(
            f"the diagram is not the diagram of these caps: {certificate.violation_count} "
            f"violation(s); the first:\n{shown}"
        )


_COUNT_NAMES = ("caps", "cells", "vertices", "edges", "hidden", "duplicates", "coordinates")


def _certificate(native: tuple) -> Certificate:
    certified, count, violations, counts = native
    return Certificate(certified, count, violations, dict(zip(_COUNT_NAMES, counts)))


def verify(
    points: ArrayLike,
    radii: ArrayLike | float | None,
    vertices: ArrayLike,
    regions: list[list[int]],
    *,
    radius: float = 1.0,
    center: ArrayLike | None = None,
    duplicates: ArrayLike | None = None,
    tolerance: float = 1e-9,
) -> Certificate:
    """Certify, exactly, a diagram computed by any program, for example scipy's.

    ``points``, ``radii``, ``radius`` and ``center`` give the caps as for
    :class:`SphericalLaguerreVoronoi` (``radii=None``: the ordinary Voronoi diagram, which
    ``scipy.spatial.SphericalVoronoi`` computes). ``vertices`` (V, 3) and ``regions`` (one
    list of vertex indices per point, in cyclic order, ``[]`` for an empty region) are the
    claimed diagram, as scipy's ``vertices`` and ``regions`` after
    ``sort_vertices_of_regions()``. Regions may run either way round; each is turned
    counter-clockwise first. ``duplicates`` lists rows ``[k, i]`` where point ``k`` repeats the
    earlier point ``i`` (none by default). A given vertex must lie within ``tolerance`` of the
    exact vertex (distance on the unit sphere).

    Returns the :class:`Certificate` when the diagram is proven right; raises
    :class:`CertificateError` naming the first violations when it is not, and
    ``ValueError`` for malformed input (bad shapes, NaN points, a vertex index out of range).
    """
    points = np.array(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {points.shape}")
    radius = _sphere_radius(radius)
    center = _center(center)
    radii = _per_row(radii, len(points), "radii")
    vertices = np.asarray(vertices, dtype=np.float64)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise ValueError(f"vertices must have shape (V, 3), got {vertices.shape}")
    if len(regions) != len(points):
        raise ValueError(
            f"regions must have one entry per point ({len(points)}), got {len(regions)}"
        )
    lengths = np.fromiter((len(r) for r in regions), dtype=np.int64, count=len(regions))
    indptr = np.zeros(len(regions) + 1, dtype=np.int64)
    np.cumsum(lengths, out=indptr[1:])
    indices = np.fromiter(
        (int(w) for r in regions for w in r), dtype=np.int64, count=int(indptr[-1])
    )
    if duplicates is None:
        duplicates = np.zeros((0, 2), dtype=np.int64)
    duplicates = np.asarray(duplicates, dtype=np.int64).reshape(-1, 2)
    tolerance = float(tolerance)
    if not (np.isfinite(tolerance) and tolerance >= 0.0):
        raise ValueError(f"tolerance must be finite and not negative, got {tolerance}")
    certificate = _certificate(
        _native.certify_regions(
            points,
            radii,
            tuple(center),
            radius,
            vertices,
            indptr,
            indices,
            duplicates,
            tolerance,
        )
    )
    if not certificate.certified:
        raise CertificateError(certificate)
    return certificate


class SphericalLaguerreVoronoi:
    """The spherical Laguerre (power) Voronoi diagram of caps on a sphere.

    Parameters
    ----------
    points : array_like, (N, 3)
        The cap centres, on (or around) the sphere of ``radius`` around ``center``. Each
        direction ``points[i] - center`` is normalised once in float64; its length does
        not matter (unlike scipy, points off the sphere are not rejected).
    radii : array_like (N,) or float, optional
        The caps' angular radii in radians, ``0 <= radii[i] < pi/2``. ``None`` (the
        default) means all equal: the ordinary spherical Voronoi diagram.
    radius : float, optional
        Radius of the sphere (as in scipy): vertices are scaled by it and areas by its
        square. Default 1.
    center : array_like (3,), optional
        Centre of the sphere (as in scipy). Default the origin.
    method : {"clip", "hull"}, optional
        The construction algorithm: clipping a polytope by the caps' half-spaces, or the
        convex hull of the dual points. Both give the same diagram (see :meth:`check`).

    Raises
    ------
    ValueError
        For an array of the wrong shape, and for a bad row, naming its index and the
        reason: a NaN or infinite coordinate, a zero direction (a point equal to
        ``center``), a negative radius or one of ``pi/2`` or more.

    Notes
    -----
    Differences from scipy's ``SphericalVoronoi``: the second positional parameter is
    ``radii`` (pass ``radius=`` by keyword); generators may be arbitrarily close, lie in one
    hemisphere or on one great circle; repeated rows are accepted and reported in
    :attr:`duplicates` (the first of them owns the cell, the others get empty regions); a
    cap hidden by the others has an empty region too. Regions are always sorted
    counter-clockwise seen from outside the sphere. The construction releases the GIL.
    """

    points: NDArray[np.float64]
    """(N, 3) the input points, as given (a float64 copy)."""
    radii: NDArray[np.float64]
    """(N,) the caps' angular radii in radians (zeros for the ordinary diagram)."""
    radius: float
    """Radius of the sphere."""
    center: NDArray[np.float64]
    """(3,) centre of the sphere."""
    method: str
    """The construction algorithm, "clip" or "hull"."""
    vertices: NDArray[np.float64]
    """(V, 3) the Voronoi vertices, on the sphere of ``radius`` around ``center``."""

    def __init__(
        self,
        points: ArrayLike,
        radii: ArrayLike | float | None = None,
        radius: float = 1.0,
        center: ArrayLike | None = None,
        *,
        method: str = "clip",
    ) -> None:
        points = np.array(points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3:
            raise ValueError(f"points must have shape (N, 3), got {points.shape}")
        radius = _sphere_radius(radius)
        center = _center(center)
        radii = _per_row(radii, len(points), "radii")
        native = _native.Diagram.from_points(points, radii, tuple(center), method)
        self._init(native, points, radius, center, EARTH_RADIUS_KM)

    @classmethod
    def from_lonlat(
        cls,
        lon: ArrayLike,
        lat: ArrayLike,
        radii_km: ArrayLike | float | None = None,
        *,
        sphere_radius_km: float = EARTH_RADIUS_KM,
        method: str = "clip",
    ) -> SphericalLaguerreVoronoi:
        """The diagram of caps given by longitude and latitude in degrees, radii in km.

        The sphere has radius ``sphere_radius_km`` (default the mean Earth radius), so
        :attr:`vertices` and :attr:`points` are in kilometres around the Earth's centre and
        :meth:`calculate_areas` returns km². The caps are converted exactly as the ``slvd``
        command line converts ``lon,lat,radius`` rows with ``--radius-unit km``.

        Raises ``ValueError`` naming the row for a NaN, a latitude outside [-90, 90], or a
        radius that is negative or at least a quarter of a great circle.
        """
        lon = _vector(lon, "lon")
        lat = _vector(lat, "lat")
        radius = _sphere_radius(sphere_radius_km)
        radii = _per_row(radii_km, len(lon), "radii_km")
        native = _native.Diagram.from_lon_lat(lon, lat, radii, radius, method)
        self = cls.__new__(cls)
        self._init(native, native.centres() * radius, radius, np.zeros(3), radius)
        return self

    def _init(
        self,
        native: _native.Diagram,
        points: NDArray[np.float64],
        radius: float,
        center: NDArray[np.float64],
        sphere_radius_km: float,
    ) -> None:
        self._native = native
        self._sphere_radius_km = sphere_radius_km
        self.points = points
        self.radii = native.radii()
        self.radius = radius
        self.center = center
        self.method = native.method
        self.vertices = native.vertices(radius, tuple(center))

    def __len__(self) -> int:
        return len(self._native)

    def __repr__(self) -> str:
        return (
            f"SphericalLaguerreVoronoi({len(self)} caps, {len(self.vertices)} vertices, "
            f"{int(np.count_nonzero(~self.empty))} non-empty cells, method={self.method!r})"
        )

    @cached_property
    def regions(self) -> list[list[int]]:
        """For each point, its region's vertex indices, counter-clockwise seen from outside.

        ``[]`` for an empty region (a hidden cap or a duplicate row), and also for the two
        kinds of non-empty region without vertices: the whole sphere (a single non-empty
        region) and a hemisphere (exactly two); :attr:`empty` tells them apart. Built on
        first access; for large N :attr:`regions_indptr` and :attr:`regions_indices` are
        faster.
        """
        return self._native.regions()

    @cached_property
    def _regions_csr(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        return self._native.regions_csr()

    @property
    def regions_indptr(self) -> NDArray[np.int64]:
        """(N + 1,) region ``i`` is ``regions_indices[regions_indptr[i]:regions_indptr[i + 1]]``."""
        return self._regions_csr[0]

    @property
    def regions_indices(self) -> NDArray[np.int64]:
        """The vertex indices of all regions, concatenated in point order (see :attr:`regions_indptr`)."""
        return self._regions_csr[1]

    @cached_property
    def _ridges(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        return self._native.ridges()

    @property
    def ridge_points(self) -> NDArray[np.int64]:
        """(E, 2) for each edge (ridge) the two points whose regions share it, ``[i, j]`` with ``i < j``, sorted."""
        return self._ridges[0]

    @property
    def ridge_vertices(self) -> NDArray[np.int64]:
        """(E, 2) the two end vertices of each edge, counter-clockwise around region ``ridge_points[e, 0]``.

        An edge without vertices is a whole great circle (when exactly two regions are
        non-empty, each a hemisphere); its row is ``[-1, -1]``.
        """
        return self._ridges[1]

    @cached_property
    def duplicates(self) -> NDArray[np.int64]:
        """(K, 2) rows ``[k, i]``: point ``k`` repeats the earlier point ``i`` (same cap), and ``i`` owns the region."""
        return self._native.duplicates()

    @cached_property
    def empty(self) -> NDArray[np.bool_]:
        """(N,) whether each region is empty: a cap hidden by the others, or a duplicate row."""
        return self._native.empty()

    def calculate_areas(self) -> NDArray[np.float64]:
        """(N,) the area of each region (``radius**2`` times steradians; 0 for empty regions).

        The areas sum to the sphere's area ``4 pi radius**2`` up to rounding.
        """
        areas = self._native.areas()
        if self.radius != 1.0:
            areas *= self.radius * self.radius
        return areas

    def sort_vertices_of_regions(self) -> None:
        """Does nothing: regions are always sorted counter-clockwise (kept for scipy compatibility)."""

    def locate(self, q: ArrayLike) -> tuple[NDArray[np.int64] | int, NDArray[np.bool_] | bool]:
        """The region owning each query direction, and whether it lies in the union of the caps.

        ``q`` is (M, 3) (or a single (3,) point); each direction ``q[i] - center`` is
        normalised once. Returns ``(cell, inside)``: the index of the point whose region
        contains it (on an edge or a vertex, the smallest such index among non-empty regions;
        never a duplicate row), and whether it lies in a closed cap. Both are exact.
        Raises ``ValueError`` naming the row for a NaN or a zero direction.
        """
        q = np.asarray(q, dtype=np.float64)
        single = q.shape == (3,)
        if single:
            q = q.reshape(1, 3)
        if q.ndim != 2 or q.shape[1] != 3:
            raise ValueError(f"q must have shape (M, 3) or (3,), got {q.shape}")
        cell, inside = self._native.locate(q, tuple(self.center))
        if single:
            return int(cell[0]), bool(inside[0])
        return cell, inside

    def union(self) -> UnionBoundary:
        """The union of the closed caps: its area and its boundary arcs (see :class:`UnionBoundary`)."""
        return UnionBoundary(*self._native.union(self.radius, tuple(self.center)))

    def components(self) -> tuple[int, NDArray[np.int64]]:
        """The connected components of the union of the closed caps (tangent caps meet).

        Returns ``(count, labels)``, ``labels[i]`` the component of point ``i``, numbered in
        order of first appearance (``labels[0] == 0``); decided exactly.
        """
        return self._native.components()

    def centroids(self) -> NDArray[np.float64]:
        """(N, 3) the spherical centroid of each region, on the sphere of ``radius`` around ``center``.

        The centroid is the direction of the region's vector area (the integral of the unit
        normal over the region). NaN rows for empty regions and for a region that is the whole
        sphere.
        """
        return self._native.centroids(self.radius, tuple(self.center))

    def to_geojson(
        self,
        kind: str = "diagram",
        properties: Mapping[str, Sequence[Any] | NDArray[Any]] | None = None,
        *,
        sphere_radius_km: float | None = None,
        delaunay: bool = True,
    ) -> str:
        """The diagram, the union of the caps or its components as GeoJSON (RFC 7946), a str.

        The text is the one the command line writes for the same caps
        (``slvd diagram|union|components FILE --format geojson``), from the same code: a
        FeatureCollection in longitude/latitude degrees, boundaries densified along great
        circles and circles, cut at the antimeridian, outer rings counter-clockwise.

        Parameters
        ----------
        kind : {"diagram", "union", "components"}
            ``"diagram"``: one Polygon or MultiPolygon feature per non-empty region with
            properties ``kind="cell"``, ``cell`` (the point's index), ``area_sr`` and
            ``area_km2``, then (with ``delaunay``) one LineString or MultiLineString feature
            per Delaunay edge between two cap centres, ``kind="delaunay"``,
            ``cells=[i, j]``. ``"union"``: one feature, the union of the caps, with
            ``area_sr``, ``area_km2`` and ``covered_fraction``. ``"components"``: one
            MultiPolygon feature per connected component of the union, with ``component``,
            ``caps`` (the number of points in it), ``area_sr`` and ``area_km2``.
        properties : mapping of str to sequence, optional
            Extra properties of the regions (``kind="diagram"`` only), as ``slvd`` carries an
            input's other columns: ``{name: values}`` with one value per point, written on
            that point's region before the other properties. A column of str values is
            written as strings (as from a CSV input); other values as JSON (numbers, bools,
            ``None`` as null, lists, dicts; numpy scalars and arrays are converted), as from
            a GeoJSON input. A name equal to one of the properties above gets the prefix
            ``input_``.
        sphere_radius_km : float, optional
            The sphere's radius for ``area_km2``, as ``--sphere-radius-km``. Default: the
            ``sphere_radius_km`` given to :meth:`from_lonlat`, otherwise the mean Earth
            radius :data:`EARTH_RADIUS_KM` (the command line's default).
        delaunay : bool, optional
            Whether ``kind="diagram"`` includes the Delaunay edges (default True, as the
            command line does).

        Coordinates come from the directions ``points[i] - center``; ``radius`` and
        ``center`` do not change them. Raises ``ValueError`` for an unknown ``kind``, a bad
        ``sphere_radius_km``, properties with another kind, and a property column of the
        wrong length or with a value that has no JSON form (NaN, infinity, an arbitrary
        object), naming the column and the row. The GIL is released while writing.
        """
        if sphere_radius_km is None:
            sphere_radius_km = self._sphere_radius_km
        sphere_radius_km = _sphere_radius(sphere_radius_km)
        names, columns, text = _property_columns(properties, len(self))
        return self._native.geojson(
            kind, names, columns, text, sphere_radius_km, bool(delaunay)
        )

    def certify(self) -> Certificate:
        """The exact certificate of this diagram (see :class:`Certificate`); it never raises."""
        return _certificate(self._native.certify())

    def check(self) -> Check:
        """Build the diagram with the other method too and compare the two (see :class:`Check`)."""
        differences, violations = self._native.check()
        return Check(not differences, not violations, differences, violations)


def lonlat_to_xyz(lon: ArrayLike, lat: ArrayLike) -> NDArray[np.float64]:
    """(N, 3) unit vectors of longitudes and latitudes in degrees (exact at multiples of 90).

    Raises ``ValueError`` naming the row for a NaN or a latitude outside [-90, 90].
    """
    return _native.lon_lat_to_xyz(_vector(lon, "lon"), _vector(lat, "lat"))


def xyz_to_lonlat(xyz: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Longitudes in (-180, 180] and latitudes in [-90, 90], degrees, of (N, 3) directions."""
    xyz = np.asarray(xyz, dtype=np.float64)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise ValueError(f"xyz must have shape (N, 3), got {xyz.shape}")
    x, y, z = xyz.T
    lon = np.degrees(np.arctan2(y, x))
    lat = np.degrees(np.arctan2(z, np.hypot(x, y)))
    return lon, lat


def km_to_radians(km: ArrayLike, sphere_radius_km: float = EARTH_RADIUS_KM) -> NDArray[np.float64]:
    """Angular radii in radians of distances in km along a sphere of ``sphere_radius_km``."""
    return np.asarray(km, dtype=np.float64) / _sphere_radius(sphere_radius_km)


def _json_default(value: Any) -> Any:
    """The plain Python value of a numpy scalar or array, for ``json.dumps``."""
    if isinstance(value, (np.generic, np.ndarray)):
        return value.tolist()
    raise TypeError(f"a {type(value).__name__} has no JSON form")


def _property_columns(
    properties: Mapping[str, Sequence[Any] | NDArray[Any]] | None, n: int
) -> tuple[list[str], list[list[str]], list[bool]]:
    """The names, per column its ``n`` values as text or JSON, and which columns are text."""
    names: list[str] = []
    columns: list[list[str]] = []
    text: list[bool] = []
    if properties is None:
        return names, columns, text
    if not isinstance(properties, Mapping):
        raise ValueError(
            f"properties must be a mapping of names to sequences, got {type(properties).__name__}"
        )
    for name, values in properties.items():
        if not isinstance(name, str):
            raise ValueError(f"property names must be str, got {name!r}")
        if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
            raise ValueError(
                f"properties[{name!r}] must be a sequence of {n} values (one per point), "
                f"got {type(values).__name__}"
            )
        if isinstance(values, np.ndarray):
            if values.ndim != 1:
                raise ValueError(
                    f"properties[{name!r}] must have shape ({n},) (one per point), "
                    f"got {values.shape}"
                )
            values = values.tolist()
        values = list(values)
        if len(values) != n:
            raise ValueError(
                f"properties[{name!r}] has {len(values)} values, expected {n} (one per point)"
            )
        if all(isinstance(v, str) for v in values):
            column = values
            is_text = True
        else:
            column = []
            for row, value in enumerate(values):
                try:
                    column.append(json.dumps(value, allow_nan=False, default=_json_default))
                except (TypeError, ValueError) as error:
                    raise ValueError(
                        f"properties[{name!r}][{row}] has no JSON form: {error}"
                    ) from None
            is_text = False
        names.append(name)
        columns.append(column)
        text.append(is_text)
    return names, columns, text


def _sphere_radius(radius: float) -> float:
    radius = float(radius)
    if not (np.isfinite(radius) and radius > 0.0):
        raise ValueError(f"radius must be finite and positive, got {radius}")
    return radius


def _center(center: ArrayLike | None) -> NDArray[np.float64]:
    if center is None:
        return np.zeros(3)
    center = np.array(center, dtype=np.float64)
    if center.shape != (3,):
        raise ValueError(f"center must have shape (3,), got {center.shape}")
    if not np.all(np.isfinite(center)):
        raise ValueError(f"center must be finite, got {center}")
    return center


def _vector(values: ArrayLike, name: str) -> NDArray[np.float64]:
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 1:
        raise ValueError(f"{name} must have shape (N,), got {values.shape}")
    return values


def _per_row(values: ArrayLike | None, n: int, name: str) -> NDArray[np.float64] | None:
    """``None``, or one float64 per row (a scalar is repeated)."""
    if values is None:
        return None
    values = np.asarray(values, dtype=np.float64)
    if values.ndim == 0:
        return np.full(n, float(values))
    if values.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},) (one per point), got {values.shape}")
    return values
