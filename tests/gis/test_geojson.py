"""The GeoJSON output of `slvd` read by GIS libraries (shapely, pyproj).

Every input is generated here with a fixed seed and written as CSV with a `name` column. For
each one the checks are independent of slvd's own geometry code:
- every polygon is valid for shapely, and outer rings run counter-clockwise;
- pyproj's geodesic area on a sphere of the same radius agrees with slvd's `area_km2` to
  1e-6 relative (cells, the union, components);
- a random point lies in the cell polygon of the cell `slvd locate` names, and in the union
  polygon exactly when locate says `inside`, for points at least MARGIN degrees away from
  every boundary on the map;
- the `name` column comes back as a property.

The binary is $SLVD, or target/release/slvd (built by `cargo build --release`).
"""

import json
import math
import os
import pathlib
import random
import subprocess

import pytest
import shapely
import shapely.validation
from pyproj import Geod
from shapely.geometry import Point, mapping, shape

ROOT = pathlib.Path(__file__).resolve().parents[2]
SLVD = os.environ.get("SLVD", str(ROOT / "target" / "release" / "slvd"))
RADIUS_KM = 6371.0088
GEOD = Geod(a=RADIUS_KM * 1000.0, f=0.0)
MARGIN = 0.02  # degrees on the lon/lat map
REL = 1e-6
SPHERE_KM2 = 4.0 * math.pi * RADIUS_KM**2


def slvd(*args, stdin=None):
    done = subprocess.run(
        [SLVD, *args], input=stdin, capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def random_direction(rng):
    z = rng.uniform(-1.0, 1.0)
    lon = rng.uniform(-180.0, 180.0)
    return lon, math.degrees(math.asin(z))


def antimeridian(rng):
    caps = []
    for _ in range(60):
        lon = 180.0 + rng.uniform(-15.0, 15.0)
        lon = lon - 360.0 if lon > 180.0 else lon
        caps.append((lon, rng.uniform(-70.0, 70.0), rng.uniform(1.0, 12.0)))
    caps += [(180.0, 0.0, 5.0), (-180.0, 30.0, 6.0), (179.999, -20.0, 4.0)]
    return caps


def poles(rng):
    caps = [(0.0, 90.0, 5.0), (40.0, -90.0, 8.0)]
    for _ in range(40):
        lat = rng.choice([1, -1]) * rng.uniform(60.0, 89.9)
        caps.append((rng.uniform(-180.0, 180.0), lat, rng.uniform(2.0, 10.0)))
    return caps


def polar_cells(rng):
    # No cap at a pole: the cells around each pole contain it.
    caps = []
    for k in range(5):
        caps.append((k * 72.0 + 10.0, 70.0, 9.0))
        caps.append((k * 72.0 - 20.0, -65.0, 12.0))
    for _ in range(20):
        lon, lat = random_direction(rng)
        caps.append((lon, max(-50.0, min(50.0, lat)), rng.uniform(3.0, 15.0)))
    return caps


def tiny(rng):
    caps = []
    for _ in range(80):
        caps.append(
            (
                10.0 + rng.uniform(-0.5, 0.5),
                45.0 + rng.uniform(-0.5, 0.5),
                rng.uniform(0.005, 0.05),
            )
        )
    caps += [(-60.0, -20.0, 30.0), (120.0, 10.0, 40.0), (100.0, -60.0, 20.0)]
    return caps


def hemispheres(rng):
    return [(0.0, 0.0, 60.0), (120.0, 30.0, 70.0), (240.0, -10.0, 50.0), (30.0, 80.0, 10.0)]


def global_random(rng):
    return [(*random_direction(rng), rng.uniform(1.0, 20.0)) for _ in range(300)]


def two_caps(rng):
    return [(10.0, 20.0, 30.0), (-170.0, -20.0, 30.0)]


CASES = {
    "antimeridian": antimeridian,
    "poles": poles,
    "polar_cells": polar_cells,
    "tiny": tiny,
    "hemispheres": hemispheres,
    "global": global_random,
    "two_caps": two_caps,
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request, tmp_path_factory):
    rng = random.Random(sum(map(ord, request.param)))
    caps = CASES[request.param](rng)
    directory = tmp_path_factory.mktemp(request.param)
    caps_file = directory / "caps.csv"
    with open(caps_file, "w") as f:
        f.write("name,lon,lat,radius\n")
        for k, (lon, lat, r) in enumerate(caps):
            f.write(f"site-{k},{lon!r},{lat!r},{r!r}\n")
    points = [random_direction(rng) for _ in range(3000)]
    points_file = directory / "points.csv"
    with open(points_file, "w") as f:
        f.write("lon,lat\n")
        for lon, lat in points:
            f.write(f"{lon!r},{lat!r}\n")
    # The same caps as GeoJSON Points written by shapely, the radius unit in the name.
    geojson_file = directory / "caps.geojson"
    features = [
        {
            "type": "Feature",
            "geometry": mapping(Point(lon, lat)),
            "properties": {"name": f"site-{k}", "radius_deg": r},
        }
        for k, (lon, lat, r) in enumerate(caps)
    ]
    with open(geojson_file, "w") as f:
        json.dump({"type": "FeatureCollection", "features": features}, f)
    located = slvd("locate", str(caps_file), str(points_file)).splitlines()
    assert located[0].startswith("cell,inside")
    rows = [line.split(",") for line in located[1:]]
    return {
        "caps": caps,
        "file": str(caps_file),
        "geojson": str(geojson_file),
        "points": points,
        "cells": [int(r[0]) for r in rows],
        "inside": [r[1] == "true" for r in rows],
    }


def geodesic_area_km2(geometry):
    """pyproj's geodesic area, taken modulo the sphere's area: Karney's algorithm reports
    the area of a polygon in (-S/2, S/2] for the sphere's area S, so a polygon larger than a
    hemisphere comes back as its area minus S. An orientation error would still show: a
    clockwise outer ring gives S minus the area."""
    area, _ = GEOD.geometry_area_perimeter(geometry)
    return (area / 1e6) % SPHERE_KM2


def check_polygons(geometry):
    assert geometry.geom_type in ("Polygon", "MultiPolygon")
    assert geometry.is_valid, shapely.validation.explain_validity(geometry)
    parts = geometry.geoms if geometry.geom_type == "MultiPolygon" else [geometry]
    for polygon in parts:
        assert polygon.exterior.is_ccw
        assert list(polygon.exterior.coords)[0] == list(polygon.exterior.coords)[-1]
        for hole in polygon.interiors:
            assert not hole.is_ccw
        for x, y in polygon.exterior.coords:
            assert -180.0 <= x <= 180.0 and -90.0 <= y <= 90.0


def relative(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def test_cells(case):
    collection = json.loads(slvd("diagram", case["file"], "--format", "geojson"))
    assert collection["type"] == "FeatureCollection"
    diagram = json.loads(slvd("diagram", case["file"]))
    cells = [f for f in collection["features"] if f["properties"]["kind"] == "cell"]
    edges = [f for f in collection["features"] if f["properties"]["kind"] == "delaunay"]
    assert len(cells) == sum(c is not None for c in diagram["cells"])
    assert sorted(tuple(e["properties"]["cells"]) for e in edges) == sorted(
        tuple(d) for d in diagram["delaunay"]
    )
    total = 0.0
    polygons = {}
    for feature in cells:
        props = feature["properties"]
        i = props["cell"]
        assert props["name"] == f"site-{i}"
        geometry = shape(feature["geometry"])
        check_polygons(geometry)
        area = geodesic_area_km2(geometry)
        assert relative(area, props["area_km2"]) < REL, (i, area, props["area_km2"])
        assert relative(props["area_sr"], diagram["cells"][i]["area"]) == 0.0
        total += area
        polygons[i] = geometry
    assert relative(total, 4.0 * math.pi * RADIUS_KM**2) < REL
    for e in edges:
        line = shape(e["geometry"])
        assert line.geom_type in ("LineString", "MultiLineString") and line.is_valid

    boundaries = shapely.union_all([g.boundary for g in polygons.values()])
    checked = 0
    for (lon, lat), owner in zip(case["points"], case["cells"]):
        p = Point(lon, lat)
        if boundaries.distance(p) < MARGIN:
            continue
        holders = [i for i, g in polygons.items() if g.contains(p)]
        assert holders == [owner], (lon, lat, holders, owner)
        checked += 1
    assert checked > len(case["points"]) // 2


def test_union(case):
    collection = json.loads(slvd("union", case["file"], "--format", "geojson"))
    union = json.loads(slvd("union", case["file"]))
    [feature] = collection["features"]
    props = feature["properties"]
    assert relative(props["area_sr"], union["area"]) == 0.0
    assert relative(props["covered_fraction"], union["area"] / (4 * math.pi)) < 1e-15
    geometry = shape(feature["geometry"])
    check_polygons(geometry)
    assert relative(geodesic_area_km2(geometry), props["area_km2"]) < REL
    boundary = geometry.boundary
    checked = 0
    for (lon, lat), inside in zip(case["points"], case["inside"]):
        p = Point(lon, lat)
        if boundary.distance(p) < MARGIN:
            continue
        assert geometry.contains(p) == inside, (lon, lat, inside)
        checked += 1
    assert checked > len(case["points"]) // 2


def test_components(case):
    collection = json.loads(slvd("components", case["file"], "--format", "geojson"))
    components = json.loads(slvd("components", case["file"]))
    union = json.loads(slvd("union", case["file"]))
    features = collection["features"]
    assert len(features) == components["count"]
    total = 0.0
    for k, feature in enumerate(features):
        props = feature["properties"]
        assert props["component"] == k
        assert props["caps"] == components["component"].count(k)
        geometry = shape(feature["geometry"])
        assert geometry.geom_type == "MultiPolygon"
        if props["area_sr"] == 0.0:
            continue
        check_polygons(geometry)
        assert relative(geodesic_area_km2(geometry), props["area_km2"]) < REL
        total += props["area_sr"]
    assert relative(total, union["area"]) < 1e-12


def test_geojson_input_round_trip(case):
    """Caps read from GeoJSON Points (written by shapely) give the same cells as from CSV,
    and the `name` property comes back on each cell."""
    from_csv = json.loads(slvd("diagram", case["file"], "--format", "geojson"))
    from_geojson = json.loads(slvd("diagram", case["geojson"], "--format", "geojson"))
    assert from_geojson == from_csv
    for feature in from_geojson["features"]:
        props = feature["properties"]
        if props["kind"] == "cell":
            assert props["name"] == f"site-{props['cell']}"
            assert "radius_deg" not in props
            check_polygons(shape(feature["geometry"]))
    union = json.loads(slvd("union", case["geojson"]))
    assert union == json.loads(slvd("union", case["file"]))
