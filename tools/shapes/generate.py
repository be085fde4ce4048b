#!/usr/bin/env python3
"""Regenerate the dualtile shape library (slicer/tiling/library/*.json) and its contact sheet.

Maintainer's tool, not run by CI. Needs: shapely, numpy, pillow.

    python3 tools/shapes/generate.py            # every shape + contact sheet
    python3 tools/shapes/generate.py cat dog    # only these (contact sheet still shows all)
    python3 tools/shapes/check.py               # validate what is on disk
"""

import json
import math
import os
import sys

import numpy as np
from PIL import Image, ImageDraw, ImageFont
from shapely.geometry import Polygon

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from shapes import SHAPES  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
LIB = os.path.join(ROOT, "slicer", "tiling", "library")

DIAGONAL_MM = 100.0
SPACING_MM = 1.5  # target distance between consecutive outline points
MIN_POINTS, MAX_POINTS = 140, 380


def resample(ring, n):
    """n points evenly spaced by arc length along a closed ring (first point not repeated)."""
    pts = np.asarray(ring, dtype=float)
    if np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    # Start at the rightmost point so the output does not depend on shapely's internal start vertex.
    start = int(np.argmax(pts[:, 0] * 1e6 + pts[:, 1]))
    pts = np.roll(pts, -start, axis=0)
    closed = np.vstack([pts, pts[:1]])
    seg = np.hypot(*np.diff(closed, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    targets = np.arange(n) * cum[-1] / n
    x = np.interp(targets, cum, closed[:, 0])
    y = np.interp(targets, cum, closed[:, 1])
    return np.column_stack([x, y])


def normalise(pts):
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pts = pts * (DIAGONAL_MM / math.hypot(*(hi - lo)))
    c = Polygon(pts).centroid
    return pts - np.array([c.x, c.y])


def build(name, fn):
    poly = fn()
    ring = np.asarray(poly.exterior.coords)
    # Scale first so the point count follows the real perimeter in mm.
    lo, hi = ring.min(axis=0), ring.max(axis=0)
    perim = poly.length * DIAGONAL_MM / math.hypot(*(hi - lo))
    n = int(min(MAX_POINTS, max(MIN_POINTS, round(perim / SPACING_MM))))
    pts = normalise(resample(ring, n))
    pts = np.round(pts, 2)
    if Polygon(pts).area < 0:  # cannot happen after orient(), kept as a guard
        pts = pts[::-1]
    return {"name": name, "points": [[float(f"{x:.2f}") + 0.0, float(f"{y:.2f}") + 0.0] for x, y in pts]}


def write(shape):
    path = os.path.join(LIB, shape["name"] + ".json")
    with open(path, "w") as f:
        # One point per line keeps diffs readable when a shape is redrawn.
        f.write('{"name": "%s", "points": [\n' % shape["name"])
        f.write(",\n".join("[%s, %s]" % (_num(x), _num(y)) for x, y in shape["points"]))
        f.write("\n]}\n")


def _num(v):
    s = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def contact_sheet(shapes, path, cols=8, cell=190, label=22):
    rows = math.ceil(len(shapes) / cols)
    img = Image.new("L", (cols * cell, rows * (cell + label)), 255)
    d = ImageDraw.Draw(img)
    try:
        font = ImageFont.load_default(size=15)
    except TypeError:
        font = ImageFont.load_default()
    pad = 12
    for i, s in enumerate(shapes):
        r, c = divmod(i, cols)
        x0, y0 = c * cell, r * (cell + label)
        pts = np.asarray(s["points"])
        scale = (cell - 2 * pad) / (pts.max(axis=0) - pts.min(axis=0)).max()
        mid = (pts.max(axis=0) + pts.min(axis=0)) / 2
        xy = [(x0 + cell / 2 + (x - mid[0]) * scale, y0 + cell / 2 - (y - mid[1]) * scale) for x, y in pts]
        d.polygon(xy, fill=30)
        d.rectangle([x0, y0, x0 + cell - 1, y0 + cell + label - 1], outline=200)
        w = d.textlength(s["name"], font=font)
        d.text((x0 + (cell - w) / 2, y0 + cell - 2), s["name"], fill=0, font=font)
    img.save(path, optimize=True)


README_HEAD = """# Shape library

Outlines shipped with dualtile: the tiling stage reads them as input shapes and, given one shape, searches them for
the best second shape. Every outline was drawn by the dualtile project itself from geometry (ellipses, capsules,
spline limbs and polygons, see `tools/shapes/shapes.py`); nothing is traced from fonts, clip-art, icon sets or data
sets. See `contact-sheet.png` for all of them at a glance.

## Licence

Drawn by the dualtile project; same licence as the project: MIT OR Apache-2.0, at your option.

## Format

One file per shape, `<name>.json`, exactly

```json
{"name": "camel", "points": [[x, y], [x, y], ...]}
```

- coordinates in millimetres, y pointing up (mathematical orientation), rounded to 0.01 mm;
- one simple polygon, counter-clockwise (positive signed area), not closed (the first point is not repeated);
- scaled so the bounding-box diagonal is 100 mm and translated so the area centroid is the origin;
- 120 to 400 points, evenly spaced along the outline (about 1.5 mm apart);
- no holes, no self-touching, no part much thinner than 4 mm, bounding box no longer than 2.5 times its width,
  and clearly non-convex (the tiling method needs concavities).

`name` equals the file name without `.json`: lower-case words joined by hyphens.

## Regenerate and check

Maintainer's tools, not run by CI (they need Python 3 with `pip install shapely numpy pillow`):

```sh
python3 tools/shapes/generate.py          # redraw every shape, this README's list and contact-sheet.png
python3 tools/shapes/generate.py cat dog  # redraw only these
python3 tools/shapes/check.py             # validate the files on disk; exit 1 and name the rule on failure
python3 tools/shapes/preview.py /tmp/p.png cat dog  # large preview of a few shapes, for redrawing
```

`check.py` verifies the format above: exact keys, name, point count, rounding, finiteness, no repeated points or
zero-length edges, even spacing, simplicity, orientation, diagonal, centroid, aspect ratio, area against the convex
hull (at most 0.95), and that no spike or slit thinner than 1 mm reaches further than 2.5 mm (morphological opening
and closing). It also reports, as advice, how far parts thinner than 4 mm stick out.

## Shapes

| name | what it shows |
| --- | --- |
"""


def write_readme():
    rows = []
    for name, fn in SHAPES.items():
        doc = " ".join((fn.__doc__ or "").split())
        rows.append(f"| `{name}` | {doc} |")
    with open(os.path.join(LIB, "README.md"), "w") as f:
        f.write(README_HEAD + "\n".join(rows) + "\n")


def main():
    os.makedirs(LIB, exist_ok=True)
    only = set(sys.argv[1:])
    unknown = only - set(SHAPES)
    if unknown:
        sys.exit("error: unknown shape(s): " + ", ".join(sorted(unknown)))
    for name, fn in SHAPES.items():
        if only and name not in only:
            continue
        shape = build(name, fn)
        write(shape)
        print(f"{name:14s} {len(shape['points'])} points")
    shapes = []
    for name in SHAPES:
        p = os.path.join(LIB, name + ".json")
        if os.path.exists(p):
            with open(p) as f:
                shapes.append(json.load(f))
    contact_sheet(shapes, os.path.join(LIB, "contact-sheet.png"))
    write_readme()


if __name__ == "__main__":
    main()
