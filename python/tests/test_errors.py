"""Bad input raises ValueError naming the row and the reason, before anything is built."""

import math

import numpy as np
import pytest
from conftest import sphere_sample

from spherical_laguerre import SphericalLaguerreVoronoi, km_to_radians, lonlat_to_xyz

P = sphere_sample(6, 0)


def with_row(k, row):
    p = P.copy()
    p[k] = row
    return p


@pytest.mark.parametrize(
    "points,match",
    [
        (with_row(2, [np.nan, 0, 1]), r"row 2: x is not a finite number"),
        (with_row(4, [0, np.inf, 1]), r"row 4: y is not a finite number"),
        (with_row(0, [0, 1, -np.inf]), r"row 0: z is not a finite number"),
        (with_row(5, [0, 0, 0]), r"row 5: .*zero vector"),
        (np.zeros((0, 3)), r"empty"),
        (P[:, :2], r"shape \(N, 3\)"),
        (P.reshape(2, 3, 3), r"shape \(N, 3\)"),
        (P[0], r"shape \(N, 3\)"),
        ([[1, 0, 0], [0, 1]], r"inhomogeneous|sequence"),
        ([["a", "b", "c"]], r"could not convert"),
    ],
)
def test_bad_points(points, match):
    with pytest.raises(ValueError, match=match):
        SphericalLaguerreVoronoi(points)


@pytest.mark.parametrize(
    "k,radius,match",
    [
        (1, -0.1, r"row 1: radius -0.1 is negative"),
        (3, math.pi / 2, r"row 3: radius .* not below a quarter circle"),
        (0, 2.0, r"row 0: radius 2 rad is not below a quarter circle"),
        (5, np.nan, r"row 5: radius is not a finite number"),
        (2, np.inf, r"row 2: radius is not a finite number"),
    ],
)
def test_bad_radii(k, radius, match):
    radii = np.full(len(P), 0.1)
    radii[k] = radius
    with pytest.raises(ValueError, match=match):
        SphericalLaguerreVoronoi(P, radii)


def test_bad_radii_shape_and_scalar():
    with pytest.raises(ValueError, match=r"radii must have shape \(6,\)"):
        SphericalLaguerreVoronoi(P, np.full(5, 0.1))
    with pytest.raises(ValueError, match=r"radii must have shape \(6,\)"):
        SphericalLaguerreVoronoi(P, np.full((6, 1), 0.1))
    with pytest.raises(ValueError, match=r"row 0: radius 3 rad"):
        SphericalLaguerreVoronoi(P, 3.0)


def test_point_at_the_center():
    center = np.array([1.0, 2.0, 3.0])
    points = P + center
    points[3] = center
    with pytest.raises(ValueError, match=r"row 3: points\[3\] - center is the zero vector"):
        SphericalLaguerreVoronoi(points, center=center)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"radius": 0.0}, r"radius must be finite and positive"),
        ({"radius": -1.0}, r"radius must be finite and positive"),
        ({"radius": np.nan}, r"radius must be finite and positive"),
        ({"center": [0, 0]}, r"center must have shape \(3,\)"),
        ({"center": [0, np.nan, 0]}, r"center must be finite"),
        ({"method": "qhull"}, r'method must be "clip" or "hull"'),
    ],
)
def test_bad_sphere_and_method(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SphericalLaguerreVoronoi(P, **kwargs)


@pytest.mark.parametrize(
    "lon,lat,km,match",
    [
        ([0, 10], [0, 91], None, r"row 1: latitude 91 is outside"),
        ([0, np.nan], [0, 0], None, r"row 1: longitude is not a finite number"),
        ([0, 10], [np.nan, 0], None, r"row 0: latitude is not a finite number"),
        ([0, 10], [0, 0], [100, 20000], r"row 1: radius 20000 km is not below a quarter circle"),
        ([0, 10], [0, 0], [-5, 1], r"row 0: radius -5 is negative"),
        ([0, 10], [0], None, r"lat must have one entry per point"),
        ([[0, 10]], [[0, 0]], None, r"lon must have shape \(N,\)"),
    ],
)
def test_bad_lonlat(lon, lat, km, match):
    with pytest.raises(ValueError, match=match):
        SphericalLaguerreVoronoi.from_lonlat(lon, lat, km)


def test_bad_lonlat_helpers():
    with pytest.raises(ValueError, match=r"row 0: latitude -90.5 is outside"):
        lonlat_to_xyz([0.0], [-90.5])
    with pytest.raises(ValueError, match=r"radius must be finite and positive"):
        km_to_radians([1.0], sphere_radius_km=0.0)
    with pytest.raises(ValueError, match=r"radius must be finite and positive"):
        SphericalLaguerreVoronoi.from_lonlat([0.0], [0.0], sphere_radius_km=-1.0)


@pytest.mark.parametrize(
    "q,match",
    [
        ([[1, 0, 0], [np.nan, 0, 0]], r"row 1: x is not a finite number"),
        ([[0, 0, 0]], r"row 0: q\[0\] - center is .* no direction"),
        ([[1, 0]], r"q must have shape \(M, 3\)"),
        (np.ones((2, 2, 3)), r"q must have shape \(M, 3\)"),
    ],
)
def test_bad_queries(q, match):
    sv = SphericalLaguerreVoronoi(P)
    with pytest.raises(ValueError, match=match):
        sv.locate(q)
