"""``to_geojson()``: the structure of the FeatureCollection (the regions' polygons measured
independently, by spherical excess, against ``calculate_areas()``), the carried properties,
bad arguments, and byte equality with the ``slvd`` command line's ``--format geojson``.

The command-line tests need the binary: $SLVD, else target/release/slvd (built by
``cargo build --release``); without it they are skipped.
"""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

from conftest import sphere_sample
from spherical_laguerre import EARTH_RADIUS_KM, SphericalLaguerreVoronoi, xyz_to_lonlat

ROOT = pathlib.Path(__file__).resolve().parents[2]
SLVD = pathlib.Path(os.environ.get("SLVD", ROOT / "target" / "release" / "slvd"))
needs_slvd = pytest.mark.skipif(
    not SLVD.is_file(), reason=f"the slvd binary ({SLVD}) is not built; set SLVD"
)


def weighted(n, seed):
    rng = np.random.default_rng(seed)
    return sphere_sample(n, seed), rng.uniform(0.0, 0.3, n)


def unit(lon_lat):
    """Unit vectors of (K, 2) longitudes and latitudes in degrees."""
    lon, lat = np.radians(np.asarray(lon_lat, dtype=float)).T
    return np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], 1)


def ring_area(ring, o):
    """Signed area of a ring with geodesic sides, as triangles from ``o`` (tangent formula),
    modulo 4 pi: the area on the ring's left."""
    a = unit(ring)
    b = np.roll(a, -1, axis=0)
    numerator = np.einsum("ij,j->i", np.cross(a, b), o)
    denominator = 1.0 + a @ o + np.einsum("ij,ij->i", a, b) + b @ o
    return float(np.sum(2.0 * np.arctan2(numerator, denominator)))


def polygons(geometry):
    if geometry["type"] == "Polygon":
        return [geometry["coordinates"]]
    assert geometry["type"] == "MultiPolygon"
    return geometry["coordinates"]


def geometry_area(geometry, o):
    """The area of a (Multi)Polygon on the unit sphere: per polygon its rings' signed areas."""
    total = 0.0
    for rings in polygons(geometry):
        for ring in rings:
            assert ring[0] == ring[-1], "every ring closes on its first position"
            assert len(ring) >= 4
        total += sum(ring_area(ring[:-1], o) for ring in rings) % (4.0 * math.pi)
    return total


def cells_and_edges(text):
    collection = json.loads(text)
    assert collection["type"] == "FeatureCollection"
    for f in collection["features"]:
        assert f["type"] == "Feature" and set(f) == {"type", "properties", "geometry"}
    cells = [f for f in collection["features"] if f["properties"]["kind"] == "cell"]
    edges = [f for f in collection["features"] if f["properties"]["kind"] == "delaunay"]
    assert len(cells) + len(edges) == len(collection["features"])
    return cells, edges


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_diagram_structure_and_areas(seed):
    points, radii = weighted(60, seed)
    sv = SphericalLaguerreVoronoi(points, radii)
    cells, edges = cells_and_edges(sv.to_geojson())
    areas = sv.calculate_areas()
    # One feature per non-empty region, in point order.
    assert [f["properties"]["cell"] for f in cells] == list(np.flatnonzero(~sv.empty))
    total_km2 = 0.0
    far = sphere_sample(1, 100 + seed)[0]
    for f in cells:
        i = f["properties"]["cell"]
        assert f["properties"]["area_sr"] == areas[i]
        total_km2 += f["properties"]["area_km2"]
        assert math.isclose(f["properties"]["area_km2"], areas[i] * EARTH_RADIUS_KM**2)
        # The polygons, measured on their own, bound the region's area.
        assert abs(geometry_area(f["geometry"], far) - areas[i]) < 1e-9, i
        for rings in polygons(f["geometry"]):
            for lon, lat in (p for ring in rings for p in ring):
                assert -180.0 <= lon <= 180.0 and -90.0 <= lat <= 90.0
    assert math.isclose(total_km2, 4.0 * math.pi * EARTH_RADIUS_KM**2, rel_tol=1e-12)
    # One line per Delaunay edge, the pairs of regions that share an edge.
    pairs = {tuple(f["properties"]["cells"]) for f in edges}
    assert len(pairs) == len(edges)
    assert pairs == {tuple(p) for p in sv.ridge_points.tolist()}
    for f in edges:
        assert f["geometry"]["type"] in ("LineString", "MultiLineString")


def test_ordinary_diagram_areas_sum_to_the_sphere_on_another_radius():
    sv = SphericalLaguerreVoronoi(sphere_sample(200, 7), radius=3.0)
    cells, edges = cells_and_edges(sv.to_geojson(sphere_radius_km=1737.4, delaunay=False))
    assert edges == [] and len(cells) == 200
    total = sum(f["properties"]["area_km2"] for f in cells)
    assert math.isclose(total, 4.0 * math.pi * 1737.4**2, rel_tol=1e-12)


def test_from_lonlat_uses_its_sphere_radius_and_cells_across_the_antimeridian():
    lon = np.array([179.0, -179.0, 0.0, 90.0, -90.0])
    lat = np.array([0.0, 10.0, 89.0, -89.0, 0.0])
    sv = SphericalLaguerreVoronoi.from_lonlat(lon, lat, 100.0, sphere_radius_km=3389.5)
    cells, _ = cells_and_edges(sv.to_geojson())
    areas = sv.calculate_areas()  # km^2 on that sphere
    for f in cells:
        assert math.isclose(f["properties"]["area_km2"], areas[f["properties"]["cell"]])
        assert abs(geometry_area(f["geometry"], unit([[45.0, 45.0]])[0]) * 3389.5**2
                   - areas[f["properties"]["cell"]]) < 1e-6 * 3389.5**2
    # The cells of the caps by the antimeridian are cut there.
    assert {f["geometry"]["type"] for f in cells[:2]} == {"MultiPolygon"}


def test_properties_are_carried_in_order_with_reserved_names_prefixed():
    points, radii = weighted(12, 3)
    # A hidden cap and a duplicate row: no region, so no feature for them.
    points = np.vstack([points, points[0], points[1]])
    radii = np.concatenate([radii, [radii[0], 0.0]])
    radii[1] = 0.3
    sv = SphericalLaguerreVoronoi(points, radii)
    n = len(points)
    names = [f"p{i}" for i in range(n)]
    props = {
        "name": names,
        "kind": np.arange(n, dtype=np.int64),  # reserved: written as input_kind
        "score": np.linspace(0.0, 1.0, n),
        "flag": [i % 2 == 0 for i in range(n)],
        "extra": [None if i % 3 else {"a": [i, "x"]} for i in range(n)],
    }
    cells, _ = cells_and_edges(sv.to_geojson(properties=props))
    assert sv.empty[n - 1] and sv.empty[n - 2]
    assert len(cells) == int(np.count_nonzero(~sv.empty))
    for f in cells:
        p = f["properties"]
        i = p["cell"]
        assert list(p) == [
            "name", "input_kind", "score", "flag", "extra", "kind", "cell", "area_sr", "area_km2"
        ]
        assert p["name"] == names[i] and p["input_kind"] == i and p["kind"] == "cell"
        assert p["score"] == props["score"][i] and p["flag"] == (i % 2 == 0)
        assert p["extra"] == (None if i % 3 else {"a": [i, "x"]})


def test_strings_are_escaped_as_json():
    sv = SphericalLaguerreVoronoi(sphere_sample(3, 4))
    odd = ['a "quoted"\\ name', "line\nbreak\ttab\x01", "Zürich ☃"]
    cells, _ = cells_and_edges(sv.to_geojson(properties={"név": odd}))
    assert [f["properties"]["név"] for f in cells] == odd


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"kind": "cells"}, "kind must be"),
        ({"sphere_radius_km": 0.0}, "radius must be finite and positive"),
        ({"sphere_radius_km": float("nan")}, "radius must be finite and positive"),
        ({"sphere_radius_km": 1e200}, "at most 1e150"),
        ({"properties": {"a": [1, 2]}}, r"properties\['a'\] has 2 values, expected 4"),
        ({"properties": {"a": "abcd"}}, r"properties\['a'\] must be a sequence"),
        ({"properties": {"a": np.zeros((4, 2))}}, r"must have shape \(4,\)"),
        ({"properties": {"a": [1.0, float("nan"), 2.0, 3.0]}}, r"properties\['a'\]\[1\]"),
        ({"properties": {"a": [1, 2, object(), 4]}}, r"properties\['a'\]\[2\] has no JSON form"),
        ({"properties": {3: [1, 2, 3, 4]}}, "names must be str"),
        ({"properties": [1, 2, 3, 4]}, "must be a mapping"),
        ({"kind": "union", "properties": {"a": [1, 2, 3, 4]}}, "kind=\"diagram\" only"),
    ],
)
def test_bad_arguments_raise_value_error(kwargs, message):
    sv = SphericalLaguerreVoronoi(sphere_sample(4, 5))
    with pytest.raises(ValueError, match=message):
        sv.to_geojson(**kwargs)


def test_union_and_components_structure():
    lon = np.array([0.0, 8.0, 16.0, 120.0, 125.0, -60.0])
    lat = np.array([0.0, 0.0, 0.0, 40.0, 42.0, -30.0])
    sv = SphericalLaguerreVoronoi.from_lonlat(lon, lat, 600.0)
    union = json.loads(sv.to_geojson("union"))["features"]
    assert len(union) == 1 and union[0]["properties"]["kind"] == "union"
    area = sv.union().area
    assert math.isclose(union[0]["properties"]["area_km2"], area, rel_tol=1e-12)
    assert math.isclose(
        union[0]["properties"]["covered_fraction"], area / (4 * math.pi * EARTH_RADIUS_KM**2)
    )
    count, labels = sv.components()
    parts = json.loads(sv.to_geojson("components"))["features"]
    assert count == 3 and [f["properties"]["component"] for f in parts] == [0, 1, 2]
    assert [f["properties"]["caps"] for f in parts] == np.bincount(labels).tolist()
    assert all(f["geometry"]["type"] == "MultiPolygon" for f in parts)
    total = sum(f["properties"]["area_km2"] for f in parts)
    assert math.isclose(total, area, rel_tol=1e-12)


# --- byte equality with the command line ------------------------------------------------


def slvd(*args):
    done = subprocess.run([str(SLVD), *args], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return done.stdout


def caps_lonlat(n, seed):
    rng = np.random.default_rng(seed)
    lon, lat = xyz_to_lonlat(sphere_sample(n, seed))
    # A few caps across the antimeridian and at a pole.
    lon[:3], lat[:3] = [180.0, -179.5, 30.0], [5.0, -20.0, 90.0]
    return lon, lat, rng.uniform(50.0, 1500.0, n)


@needs_slvd
@pytest.mark.parametrize("seed", [10, 11])
def test_csv_input_matches_slvd_byte_for_byte(tmp_path, seed):
    lon, lat, km = caps_lonlat(80, seed)
    names = [f"site {i}, \"q\"" for i in range(len(lon))]
    path = tmp_path / "caps.csv"
    quoted = ['"' + name.replace('"', '""') + '"' for name in names]
    columns = zip(lon.tolist(), lat.tolist(), km.tolist(), quoted)
    rows = "".join(f"{x!r},{y!r},{r!r},{q}\n" for x, y, r, q in columns)
    path.write_text("lon,lat,radius_km,name\n" + rows)
    sv = SphericalLaguerreVoronoi.from_lonlat(lon, lat, km)
    expected = slvd("diagram", str(path), "--format", "geojson")
    assert sv.to_geojson(properties={"name": names}) == expected
    assert json.loads(expected)["features"][0]["properties"]["name"] == names[0]
    for kind in ("union", "components"):
        assert sv.to_geojson(kind) == slvd(kind, str(path), "--format", "geojson"), kind


@needs_slvd
def test_xyz_input_and_sphere_radius_match_slvd(tmp_path):
    points, radii = weighted(70, 12)
    points = points * np.random.default_rng(13).uniform(0.5, 3.0, (70, 1))
    path = tmp_path / "caps.csv"
    path.write_text(
        "x,y,z,radius_rad\n" + "".join(f"{x!r},{y!r},{z!r},{r!r}\n" for (x, y, z), r in
                                       zip(points.tolist(), radii.tolist()))
    )
    sv = SphericalLaguerreVoronoi(points, radii)
    assert sv.to_geojson() == slvd("diagram", str(path), "--format", "geojson")
    assert sv.to_geojson(sphere_radius_km=1000.0) == slvd(
        "diagram", str(path), "--format", "geojson", "--sphere-radius-km", "1000"
    )


@needs_slvd
def test_geojson_input_properties_match_slvd(tmp_path):
    lon, lat, km = caps_lonlat(40, 14)
    n = len(lon)
    props = {
        "name": [f"n{i}" for i in range(n)],
        "population": [int(i * 1000 + 7) for i in range(n)],
        "score": [float(s) for s in np.random.default_rng(15).normal(size=n) * 1e-5],
        "open": [i % 2 == 0 for i in range(n)],
        "note": [None if i % 3 else ["x", i, {"k": 1.5}] for i in range(n)],
    }
    features = [
        {
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [lon[i], lat[i]]},
            "properties": {"radius_km": km[i], **{k: v[i] for k, v in props.items()}},
        }
        for i in range(n)
    ]
    path = tmp_path / "caps.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    sv = SphericalLaguerreVoronoi.from_lonlat(lon, lat, km)
    assert sv.to_geojson(properties=props) == slvd("diagram", str(path), "--format", "geojson")
