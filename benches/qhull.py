#!/usr/bin/env python3
"""Time Qhull (through scipy) on the caps of one benchmark input, for comparison with slvd.

    qhull.py CAPS.csv [--reps K]

CAPS.csv has the columns x,y,z,radius (radius in radians), as `slvd gen` writes them. Qhull
gets the work of `slvd diagram --method hull|clip`: the convex hull of the dual points
c / cos r (scipy's ConvexHull), and the intersection of the half-spaces c . x <= cos r
(scipy's HalfspaceIntersection, from the origin, which is inside each of them). The
intersection is bounded only when no closed hemisphere holds all the centres, that is when the
origin is strictly inside their convex hull; otherwise it is not timed, and the output says
why. Reading the file is not timed. Prints one JSON line with the median and the fastest of K
runs (default 3) of each.
"""
import json
import sys
import time

import numpy as np

# Least distance (unit centres) between the origin and every face of the centres' hull for the
# half-space intersection to be timed: Qhull needs its interior point clearly inside.
MARGIN = 1e-9


def seconds(run, reps):
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    times.sort()
    return {"median_s": times[len(times) // 2], "min_s": times[0]}


def repetitions(argv):
    if "--reps" not in argv:
        return 3
    at = argv.index("--reps")
    try:
        reps = int(argv[at + 1])
    except (IndexError, ValueError):
        sys.exit("--reps needs a whole number")
    if reps < 1:
        sys.exit("--reps needs at least 1")
    return reps


def main(argv):
    if not argv or argv[0].startswith("-"):
        sys.exit(__doc__)
    reps = repetitions(argv)
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    table = np.loadtxt(argv[0], delimiter=",", skiprows=1, ndmin=2)
    centres, cosines = table[:, :3], np.cos(table[:, 3])
    dual_points = centres / cosines[:, None]
    result = {"input": argv[0], "caps": len(table), "reps": reps,
              "qhull_convex_hull": seconds(lambda: ConvexHull(dual_points), reps)}
    # Hull facets satisfy normal . x + offset <= 0 inside, with unit normals: the origin's
    # distance to a face is -offset.
    hull = ConvexHull(centres)
    if np.all(hull.equations[:, 3] < -MARGIN):
        halfspaces = np.column_stack([centres, -cosines])
        result["qhull_halfspace_intersection"] = seconds(
            lambda: HalfspaceIntersection(halfspaces, np.zeros(3)), reps)
    else:
        result["qhull_halfspace_intersection"] = None
        result["skipped"] = "the centres lie in a closed hemisphere: the intersection is unbounded"
    print(json.dumps(result))


if __name__ == "__main__":
    main(sys.argv[1:])
