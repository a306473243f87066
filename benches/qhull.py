#!/usr/bin/env python3
"""Time Qhull (through scipy) on the caps of one benchmark input, for comparison with slvd.

    qhull.py CAPS.csv [--reps K]

CAPS.csv has the columns x,y,z,radius (radius in radians), as `slvd gen` writes them. Qhull
gets the same work as `slvd diagram --method hull|clip`: the convex hull of the dual points
c / cos r (scipy's ConvexHull), and the intersection of the half-spaces c . x <= cos r around
the origin (scipy's HalfspaceIntersection, only when the origin is inside every half-space's
bounded intersection, i.e. when the centres are not all in one hemisphere). Reading the file is
not timed. Prints one JSON line with the median and the fastest of K runs (default 3) of each.
"""
import json
import sys
import time

import numpy as np


def seconds(run, reps):
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    times.sort()
    return {"median_s": times[len(times) // 2], "min_s": times[0]}


def main(argv):
    if not argv or argv[0].startswith("-"):
        sys.exit(__doc__)
    reps = int(argv[argv.index("--reps") + 1]) if "--reps" in argv else 3
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    table = np.loadtxt(argv[0], delimiter=",", skiprows=1, ndmin=2)
    centres, cosines = table[:, :3], np.cos(table[:, 3])
    dual_points = centres / cosines[:, None]
    result = {"input": argv[0], "caps": len(table), "reps": reps,
              "qhull_convex_hull": seconds(lambda: ConvexHull(dual_points), reps)}
    # The intersection is bounded, with the origin inside, when the origin is strictly inside
    # the hull of the centres; Qhull's own hull of them says whether it is.
    hull = ConvexHull(centres)
    if np.all(hull.equations[:, 3] < 0):
        halfspaces = np.column_stack([centres, -cosines])
        result["qhull_halfspace_intersection"] = seconds(
            lambda: HalfspaceIntersection(halfspaces, np.zeros(3)), reps)
    print(json.dumps(result))


if __name__ == "__main__":
    main(sys.argv[1:])
