#!/usr/bin/env python3
"""Convert scipy's SphericalVoronoi output to the caps CSV and diagram JSON that
`slvd verify` certifies.

scipy computes the ordinary spherical Voronoi diagram of points: the Laguerre diagram of caps
with equal radii. The caps are written as `x,y,z,radius` with radius 0 and every coordinate
printed so that it reads back to the same double. The diagram is written in slvd's JSON format
(`n`, `vertices`, `cells` with `vertices` and `neighbors`, `edges`, `duplicates`); scipy reports
no areas or edge normals, and the certificate needs none.

scipy's sorted regions are cyclic, but not all in one sense: the converter turns each one
counter-clockwise seen from outside the sphere (slvd's convention) by the sign of its area
around its generator, in floating point. Nothing else is changed, and a wrong choice here
could only make the certificate fail, never pass: the certificate decides everything itself,
exactly. The neighbour across
the edge from vertex a to vertex b of a region is the region that runs from b to a; when no
region does (scipy's output is then inconsistent), the region is given itself as neighbour,
which the certificate reports.

Usage as a program (points: CSV with a header and columns x,y,z):

    python3 scripts/scipy_to_slvd.py POINTS.csv CAPS.csv DIAGRAM.json
    slvd verify CAPS.csv DIAGRAM.json

or from Python: `caps_csv, diagram = to_slvd(points, sv.vertices, sv.regions)`.
"""

import csv
import json
import sys


def to_slvd(points, vertices, regions):
    """The caps CSV text and the diagram (a dict for json.dump) of scipy's output.

    `points` are the generators (n x 3), `vertices` the Voronoi vertices (m x 3) and `regions`
    the vertex indices of each generator's region, sorted (`sort_vertices_of_regions`).
    """
    n = len(points)
    cycles = [oriented([int(v) for v in region], points[i], vertices)
              for i, region in enumerate(regions)]
    owner = {}
    for i, cycle in enumerate(cycles):
        for k, a in enumerate(cycle):
            owner[(a, cycle[(k + 1) % len(cycle)])] = i
    cells = []
    edges = []
    for i, cycle in enumerate(cycles):
        m = len(cycle)
        neighbors = []
        for k in range(m):
            a, b = cycle[k], cycle[(k + 1) % m]
            j = owner.get((b, a), i)
            neighbors.append(j)
            if j > i:
                edges.append({"cells": [i, j], "vertices": [a, b]})
        cells.append({"vertices": cycle, "neighbors": neighbors})
    edges.sort(key=lambda e: e["cells"])
    diagram = {
        "n": n,
        "method": "scipy",
        "vertices": [[float(x) for x in v] for v in vertices],
        "cells": cells,
        "edges": edges,
        "delaunay": [e["cells"] for e in edges],
        "duplicates": [],
    }
    lines = ["x,y,z,radius"]
    lines += ["%r,%r,%r,0" % (float(p[0]), float(p[1]), float(p[2])) for p in points]
    return "\n".join(lines) + "\n", diagram


def oriented(cycle, generator, vertices):
    """`cycle` counter-clockwise seen from outside: its area around `generator` positive."""
    m = len(cycle)
    area = 0.0
    for k in range(m):
        a, b = vertices[cycle[k]], vertices[cycle[(k + 1) % m]]
        cross = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        area += sum(float(cross[j]) * float(generator[j]) for j in range(3))
    return cycle if area >= 0 else cycle[::-1]


def read_points(path):
    """The x,y,z columns of a CSV file with a header."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    header = [h.strip().lower() for h in rows[0]]
    try:
        columns = [header.index(c) for c in ("x", "y", "z")]
    except ValueError:
        sys.exit("%s: the header needs columns x, y, z" % path)
    return [[float(r[c]) for c in columns] for r in rows[1:]]


def main(argv):
    if len(argv) != 4:
        sys.exit("usage: scipy_to_slvd.py POINTS.csv CAPS.csv DIAGRAM.json")
    import numpy as np
    from scipy.spatial import SphericalVoronoi

    points = np.array(read_points(argv[1]), dtype=float)
    points /= np.linalg.norm(points, axis=1)[:, None]
    sv = SphericalVoronoi(points)
    sv.sort_vertices_of_regions()
    caps, diagram = to_slvd(points, sv.vertices, sv.regions)
    with open(argv[2], "w") as f:
        f.write(caps)
    with open(argv[3], "w") as f:
        json.dump(diagram, f)


if __name__ == "__main__":
    main(sys.argv)
