"""Drawing primitives for the shape library generator.

Every shape is drawn in a free design space (roughly 100 units across, y up) as
a union of simple parts; `finish` turns that union into the shipped outline.
"""

import math

from shapely import affinity
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from shapely.geometry.polygon import orient
from shapely.ops import unary_union

QUAD = 24  # quarter-circle segments for every round primitive


def E(cx, cy, rx, ry=None, angle=0.0):
    """Ellipse centred at (cx, cy), rotated by `angle` degrees."""
    ry = rx if ry is None else ry
    e = affinity.scale(Point(0, 0).buffer(1.0, quad_segs=QUAD), rx, ry)
    e = affinity.rotate(e, angle, origin=(0, 0))
    return affinity.translate(e, cx, cy)


def P(pts):
    """Polygon with sharp corners."""
    return Polygon(pts).buffer(0)


def C(p, q, r):
    """Capsule of radius r around segment pq."""
    return LineString([p, q]).buffer(r, quad_segs=QUAD)


def T(p, q, r1, r2):
    """Tapered capsule: convex hull of a circle of radius r1 at p and r2 at q."""
    return unary_union([Point(p).buffer(r1, quad_segs=QUAD), Point(q).buffer(r2, quad_segs=QUAD)]).convex_hull


def _cr_point(p0, p1, p2, p3, t, alpha=0.5):
    """Centripetal Catmull-Rom between p1 and p2 (no cusps, no self-loops)."""

    def tj(ti, a, b):
        d = math.hypot(b[0] - a[0], b[1] - a[1])
        return ti + max(d, 1e-9) ** alpha

    t0 = 0.0
    t1 = tj(t0, p0, p1)
    t2 = tj(t1, p1, p2)
    t3 = tj(t2, p2, p3)
    u = t1 + (t2 - t1) * t

    def lerp(a, b, ta, tb):
        w = (u - ta) / (tb - ta)
        return (a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w)

    a1 = lerp(p0, p1, t0, t1)
    a2 = lerp(p1, p2, t1, t2)
    a3 = lerp(p2, p3, t2, t3)
    b1 = lerp(a1, a2, t0, t2)
    b2 = lerp(a2, a3, t1, t3)
    return lerp(b1, b2, t1, t2)


def spline(pts, closed=False, per_seg=16):
    """Smooth curve through pts; returns the sampled points."""
    pts = [tuple(map(float, p)) for p in pts]
    n = len(pts)
    out = []
    if closed:
        for i in range(n):
            p0, p1, p2, p3 = pts[i - 1], pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
            for k in range(per_seg):
                out.append(_cr_point(p0, p1, p2, p3, k / per_seg))
    else:
        ext = [(2 * pts[0][0] - pts[1][0], 2 * pts[0][1] - pts[1][1])] + pts
        ext += [(2 * pts[-1][0] - pts[-2][0], 2 * pts[-1][1] - pts[-2][1])]
        for i in range(1, n):
            p0, p1, p2, p3 = ext[i - 1], ext[i], ext[i + 1], ext[i + 2]
            for k in range(per_seg):
                out.append(_cr_point(p0, p1, p2, p3, k / per_seg))
        out.append(pts[-1])
    return out


def S(pts, per_seg=16):
    """Smooth closed blob through the given points."""
    return Polygon(spline(pts, closed=True, per_seg=per_seg)).buffer(0)


def tube(pts, radii, per_seg=12):
    """A smooth limb: a spline through pts, radius interpolated between the given radii."""
    if not isinstance(radii, (list, tuple)):
        radii = [radii] * len(pts)
    assert len(radii) == len(pts)
    curve = spline(pts, closed=False, per_seg=per_seg)
    rs = []
    for i in range(len(pts) - 1):
        for k in range(per_seg):
            w = k / per_seg
            rs.append(radii[i] * (1 - w) + radii[i + 1] * w)
    rs.append(radii[-1])
    parts = [T(curve[i], curve[i + 1], rs[i], rs[i + 1]) for i in range(len(curve) - 1)]
    return unary_union(parts)


def arc_pts(cx, cy, r, a0, a1, n=24):
    """Points on a circular arc from angle a0 to a1 (degrees)."""
    return [
        (cx + r * math.cos(math.radians(a0 + (a1 - a0) * i / n)), cy + r * math.sin(math.radians(a0 + (a1 - a0) * i / n)))
        for i in range(n + 1)
    ]


def bulge(a, b, depth, n=12):
    """Points from a to b along a circular arc whose sagitta is `depth` (left of a->b when positive)."""
    (ax, ay), (bx, by) = a, b
    mx, my = (ax + bx) / 2, (ay + by) / 2
    dx, dy = bx - ax, by - ay
    L = math.hypot(dx, dy)
    nx, ny = -dy / L, dx / L
    out = []
    for i in range(n + 1):
        t = i / n
        s = 4 * depth * t * (1 - t)  # parabola is close enough to an arc here
        out.append((ax + dx * t + nx * s, ay + dy * t + ny * s))
    return out


def mirror_x(g, x0=50.0):
    return affinity.scale(g, -1, 1, origin=(x0, 0))


def sym(g, x0=50.0):
    """g united with its mirror image about x = x0."""
    return unary_union([g, mirror_x(g, x0)])


def U(*parts):
    flat = []
    for p in parts:
        if isinstance(p, (list, tuple)):
            flat.extend(p)
        else:
            flat.append(p)
    return unary_union(flat)


def polar(center, pairs):
    """Polygon from (angle clockwise from up in degrees, radius) pairs."""
    cx, cy = center
    return P([(cx + r * math.sin(math.radians(a)), cy + r * math.cos(math.radians(a))) for a, r in pairs])


def largest(g, warn=False):
    if isinstance(g, MultiPolygon):
        if warn:
            small = sorted(p.area for p in g.geoms)[:-1]
            if max(small) > 1.0:
                print(f"  warning: dropped detached pieces of area {small}")
        g = max(g.geoms, key=lambda p: p.area)
    if warn and g.interiors:
        holes = [Polygon(h).area for h in g.interiors]
        if max(holes) > 1.0:
            print(f"  warning: filled holes of area {[round(h) for h in holes]}")
    return Polygon(g.exterior)


def finish(g, close=1.2, open_=1.0):
    """Union -> one simple outline: fill hairline gaps, drop spikes and holes, keep the biggest piece."""
    g = largest(unary_union(g).buffer(0), warn=True)
    if close > 0:
        g = largest(g.buffer(close, quad_segs=QUAD).buffer(-close, quad_segs=QUAD))
    if open_ > 0:
        g = largest(g.buffer(-open_, quad_segs=QUAD).buffer(open_, quad_segs=QUAD))
    return orient(g, 1.0)
