#!/usr/bin/env python3
"""Validate the shipped shape library (slicer/tiling/library/*.json).

    python3 tools/shapes/check.py [LIBRARY_DIR]

Exit status 0 when every shape passes, 1 otherwise; each failure names the file
and the rule. Needs shapely (pip install shapely). Maintainer's tool, not run by CI.
"""

import json
import math
import os
import re
import sys

from shapely.geometry import LinearRing, MultiPolygon, Polygon

# Tolerances, all in mm on the shipped outline (bounding-box diagonal 100 mm).
DIAGONAL_MM = 100.0
DIAGONAL_TOL_MM = 0.1
CENTROID_TOL_MM = 0.05
MIN_POINTS, MAX_POINTS = 120, 400
MAX_ASPECT = 2.5  # long side / short side of the bounding box
MAX_HULL_RATIO = 0.95  # area / convex-hull area: the tiling method needs concavities
SPACING_MAX_OVER_MEAN = 1.6  # points roughly evenly spaced along the outline
SPACING_MIN_OVER_MEAN = 0.4
SPIKE_WIDTH_MM = 1.0  # no spike (or slit) thinner than this ...
SPIKE_LENGTH_MM = 2.5  # ... that sticks out (or cuts in) further than this
THIN_WIDTH_MM = 4.0  # parts thinner than this are reported (advice only, not a failure)
NAME_RE = re.compile(r"^[a-z0-9]+(-[a-z0-9]+)*$")


def boundary_shift(a, b):
    """Hausdorff distance between the outlines of two polygonal areas."""
    return a.exterior.hausdorff_distance(b.boundary) if not b.is_empty else math.inf


def main_piece(g):
    if isinstance(g, MultiPolygon):
        return max(g.geoms, key=lambda p: p.area), len([p for p in g.geoms if p.area > 0.5])
    return g, (0 if g.is_empty else 1)


def opening_shift(poly, r):
    """How far the outline moves when everything thinner than 2r is removed."""
    opened = poly.buffer(-r, quad_segs=16).buffer(r, quad_segs=16)
    piece, pieces = main_piece(opened)
    return (math.inf if pieces == 0 else boundary_shift(poly, piece)), pieces


def closing_shift(poly, r):
    """How far the outline moves when every slit narrower than 2r is filled."""
    closed = poly.buffer(r, quad_segs=16).buffer(-r, quad_segs=16)
    piece, _ = main_piece(closed)
    return boundary_shift(poly, piece)


def check_file(path):
    """Return (errors, notes) for one shape file."""
    errs, notes = [], []
    stem = os.path.splitext(os.path.basename(path))[0]
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        return [f"not readable JSON: {e}"], notes
    if not isinstance(doc, dict) or set(doc) != {"name", "points"}:
        return ['top level must be exactly {"name": ..., "points": [...]}'], notes
    name, pts = doc["name"], doc["points"]
    if name != stem:
        errs.append(f"name {name!r} differs from file name {stem!r}")
    if not isinstance(name, str) or not NAME_RE.match(name):
        errs.append(f"name {name!r} is not lower-case words joined by hyphens")
    if not isinstance(pts, list) or not all(
        isinstance(p, list) and len(p) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in p)
        for p in pts
    ):
        return errs + ["points must be a list of [x, y] number pairs"], notes
    if not all(math.isfinite(v) for p in pts for v in p):
        return errs + ["a coordinate is not finite"], notes
    n = len(pts)
    if n < 8 or len({tuple(p) for p in pts}) < 8:
        return errs + [f"only {n} points (at least 8 distinct needed)"], notes
    if not MIN_POINTS <= n <= MAX_POINTS:
        errs.append(f"{n} points, expected {MIN_POINTS}..{MAX_POINTS}")
    if any(abs(v * 100 - round(v * 100)) > 1e-6 for p in pts for v in p):
        errs.append("coordinates are not rounded to 0.01 mm")
    if pts[0] == pts[-1]:
        errs.append("outline is closed (first point repeated at the end)")
    if len({tuple(p) for p in pts}) != n:
        errs.append("repeated points")
    edges = [math.dist(pts[i], pts[(i + 1) % n]) for i in range(n)]
    if min(edges) <= 0:
        errs.append("zero-length edge")
    mean = sum(edges) / n
    if max(edges) > SPACING_MAX_OVER_MEAN * mean or min(edges) < SPACING_MIN_OVER_MEAN * mean:
        errs.append(f"uneven spacing: edges {min(edges):.2f}..{max(edges):.2f} mm, mean {mean:.2f}")
    if not LinearRing(pts).is_simple:
        return errs + ["outline intersects itself"], notes
    poly = Polygon(pts)
    if not poly.is_valid:
        return errs + ["outline is not a valid simple polygon"], notes
    signed = sum(pts[i][0] * pts[(i + 1) % n][1] - pts[(i + 1) % n][0] * pts[i][1] for i in range(n)) / 2
    if signed <= 0:
        errs.append("outline is clockwise (signed area must be positive)")
    x0, y0, x1, y1 = poly.bounds
    diag = math.hypot(x1 - x0, y1 - y0)
    if abs(diag - DIAGONAL_MM) > DIAGONAL_TOL_MM:
        errs.append(f"bounding-box diagonal {diag:.3f} mm, expected {DIAGONAL_MM}")
    aspect = max(x1 - x0, y1 - y0) / max(min(x1 - x0, y1 - y0), 1e-9)
    if aspect > MAX_ASPECT:
        errs.append(f"bounding box aspect {aspect:.2f} exceeds {MAX_ASPECT}")
    c = poly.centroid
    if math.hypot(c.x, c.y) > CENTROID_TOL_MM:
        errs.append(f"area centroid at ({c.x:.3f}, {c.y:.3f}), expected the origin")
    hull = poly.area / poly.convex_hull.area
    if hull > MAX_HULL_RATIO:
        errs.append(f"nearly convex: area / hull area = {hull:.3f} > {MAX_HULL_RATIO}")
    spike, pieces = opening_shift(poly, SPIKE_WIDTH_MM / 2)
    if pieces > 1:
        errs.append(f"a neck thinner than {SPIKE_WIDTH_MM} mm splits the shape")
    if spike > SPIKE_LENGTH_MM:
        errs.append(f"a spike thinner than {SPIKE_WIDTH_MM} mm sticks out {spike:.1f} mm")
    slit = closing_shift(poly, SPIKE_WIDTH_MM / 2)
    if slit > SPIKE_LENGTH_MM:
        errs.append(f"a slit narrower than {SPIKE_WIDTH_MM} mm cuts in {slit:.1f} mm")
    thin, _ = opening_shift(poly, THIN_WIDTH_MM / 2)
    notes.append(f"{n:3d} pts  aspect {aspect:4.2f}  area/hull {hull:4.2f}  parts<{THIN_WIDTH_MM:g}mm stick out {thin:4.1f} mm")
    return errs, notes


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    lib = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "slicer", "tiling", "library")
    files = sorted(f for f in os.listdir(lib) if f.endswith(".json"))
    if not files:
        print(f"error: no shapes in {lib}")
        return 1
    failed = 0
    for f in files:
        errs, notes = check_file(os.path.join(lib, f))
        status = "FAIL" if errs else "ok  "
        print(f"{status} {f:22s} {' '.join(notes)}")
        for e in errs:
            print(f"     {f}: {e}")
        failed += bool(errs)
    readme = os.path.join(lib, "README.md")
    if os.path.exists(readme):
        text = open(readme, encoding="utf-8").read()
        missing = [f[:-5] for f in files if f"`{f[:-5]}`" not in text]
        if missing:
            print(f"FAIL README.md does not list: {', '.join(missing)}")
            failed += 1
    print(f"{len(files)} shapes, {failed} failing")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
