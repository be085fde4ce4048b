//! Travel that avoids crossing perimeters (PrusaSlicer's "avoid crossing
//! perimeters"): a travel inside one island whose straight line would leave
//! the part, over a hole or past a concave edge, is routed around inside the
//! island instead, so nothing oozes over open air and no string is drawn
//! across a hole. Only when the detour is longer than
//! [`crate::SliceOptions::max_detour_ratio`] times the straight line does the
//! travel go straight, retracted and lifted. Travels between islands cannot
//! stay inside: they retract and cross the gap once, straight.
//!
//! Routing: the island's outline shrunk by a quarter line spacing is the
//! travel boundary. That keeps the nozzle inside the model's outline, over
//! the outer half of the external perimeter at worst, while every perimeter,
//! gap-fill and infill point (half a spacing or more inside) lies strictly
//! inside the boundary. The straight line's crossings with the boundary's
//! rings come in pairs, out of and back into the boundary through the same
//! ring; each pair is replaced by the shorter way along that ring, and the
//! path is then pulled tight where a shortcut stays inside.
use dualtile_geom::{BoundingBox, Join, Point, Region};

/// One leg of a travel: where to, and whether to retract (and lift) first.
pub type Leg = (Point, bool);

/// How many shortcut checks one route may spend on pulling itself tight.
const SHORTCUT_BUDGET: usize = 96;

/// The travel boundary of one island, with its edges bucketed for crossing queries.
#[derive(Debug)]
pub struct Boundary {
    region: Region,
    rings: Vec<Vec<Point>>,
    /// Arc length from each ring's vertex 0 to each vertex, and the ring's length last.
    along: Vec<Vec<f64>>,
    grid: EdgeGrid,
}

/// Where a straight line crosses a boundary ring.
#[derive(Debug, Clone, Copy)]
struct Crossing {
    t: f64,
    ring: usize,
    edge: usize,
    at: Point,
}

impl Boundary {
    /// The travel boundary inside `outline` (one island), `inset` mm in.
    pub fn new(outline: &Region, inset: f64) -> Self {
        let region = crate::outline::offset(outline, -inset, Join::Miter { min_angle_rad: 0.3 });
        let rings: Vec<Vec<Point>> = region.rings().map(|r| r.points().to_vec()).collect();
        let along = rings
            .iter()
            .map(|ring| {
                let mut acc = Vec::with_capacity(ring.len() + 1);
                let mut s = 0.0;
                acc.push(0.0);
                for i in 0..ring.len() {
                    s += ring[i].distance(ring[(i + 1) % ring.len()]);
                    acc.push(s);
                }
                acc
            })
            .collect();
        let grid = EdgeGrid::new(&rings, region.bbox());
        Self { region, rings, along, grid }
    }

    pub fn is_empty(&self) -> bool {
        self.rings.is_empty()
    }

    /// Whether the straight travel from `a` to `b` crosses the boundary.
    pub fn crosses(&self, a: Point, b: Point) -> bool {
        let mut any = false;
        self.grid.visit(a, b, &self.rings, |_, _, _| {
            any = true;
            false
        });
        any
    }

    fn crossings(&self, a: Point, b: Point) -> Vec<Crossing> {
        let mut out = Vec::new();
        self.grid.visit(a, b, &self.rings, |ring, edge, t| {
            out.push(Crossing { t, ring, edge, at: a + (b - a) * t });
            true
        });
        // An edge spanning several cells is found once per cell.
        out.sort_by(|x, y| x.t.total_cmp(&y.t).then(x.ring.cmp(&y.ring)).then(x.edge.cmp(&y.edge)));
        out.dedup_by(|x, y| x.ring == y.ring && x.edge == y.edge);
        out
    }

    /// A path from `a` to `b` inside the boundary (both ends excluded from
    /// the result but `b`, which is its last point), or `None` when `a` or
    /// `b` is not inside or the crossings do not pair up.
    pub fn route(&self, a: Point, b: Point) -> Option<Vec<Point>> {
        let crossings = self.crossings(a, b);
        if crossings.is_empty() {
            return Some(vec![b]);
        }
        if crossings.len() % 2 != 0 || !self.region.contains(a) {
            return None;
        }
        let mut path = vec![a];
        for pair in crossings.chunks(2) {
            let (out, back) = (pair[0], pair[1]);
            if out.ring != back.ring {
                return None;
            }
            self.walk(out, back, &mut path);
        }
        path.push(b);
        Some(self.pull_tight(&path).into_iter().skip(1).collect())
    }

    /// Appends the shorter way along the ring from one crossing to the other.
    fn walk(&self, from: Crossing, to: Crossing, path: &mut Vec<Point>) {
        let ring = &self.rings[from.ring];
        let along = &self.along[from.ring];
        let n = ring.len();
        let length = along[n];
        let position = |c: Crossing| along[c.edge] + ring[c.edge].distance(c.at);
        let forward = (position(to) - position(from)).rem_euclid(length);
        path.push(from.at);
        if forward <= length - forward {
            // Vertices edge+1, edge+2, … up to the vertex that starts `to`'s edge.
            let mut i = (from.edge + 1) % n;
            let stop = (to.edge + 1) % n;
            while i != stop {
                path.push(ring[i]);
                i = (i + 1) % n;
            }
        } else {
            let mut i = from.edge;
            while i != to.edge {
                path.push(ring[i]);
                i = (i + n - 1) % n;
            }
        }
        path.push(to.at);
    }

    /// Drops corners that a straight shortcut inside the boundary makes
    /// unnecessary: from each kept point, the farthest later point found by
    /// doubling steps that is still in sight.
    fn pull_tight(&self, path: &[Point]) -> Vec<Point> {
        let mut budget = SHORTCUT_BUDGET;
        let mut out = vec![path[0]];
        let mut i = 0;
        while i + 1 < path.len() {
            let mut best = i + 1;
            let mut step = 2;
            while budget > 0 && i + step < path.len() {
                budget -= 1;
                if self.in_sight(path[i], path[i + step]) {
                    best = i + step;
                    step *= 2;
                } else {
                    break;
                }
            }
            if budget > 0 && best + 1 < path.len() {
                budget -= 1;
                if self.in_sight(path[i], path[path.len() - 1]) {
                    best = path.len() - 1;
                }
            }
            out.push(path[best]);
            i = best;
        }
        out
    }

    /// Whether the segment stays inside: no edge crossed and its middle inside.
    fn in_sight(&self, p: Point, q: Point) -> bool {
        !self.crosses(p, q) && self.region.contains((p + q) * 0.5)
    }
}

/// The travel legs from `from` to `to` inside one island's boundary, none
/// retracted, or `None` when there is no such route or it is longer than
/// `max_ratio` times the straight line (the caller then travels straight and
/// retracts where that leaves the part).
pub fn legs_within(boundary: &Boundary, from: Point, to: Point, max_ratio: f64) -> Option<Vec<Leg>> {
    let route = boundary.route(from, to)?;
    let mut length = 0.0;
    let mut at = from;
    for &p in &route {
        length += at.distance(p);
        at = p;
    }
    (route.len() == 1 || length <= max_ratio * from.distance(to))
        .then(|| route.into_iter().map(|p| (p, false)).collect())
}

/// Boundary edges bucketed on a uniform grid over the boundary's box,
/// stored flat (cell offsets into one list) so building it allocates little.
#[derive(Debug, Default)]
struct EdgeGrid {
    origin: Point,
    cell: f64,
    nx: usize,
    ny: usize,
    starts: Vec<u32>,
    edges: Vec<(u32, u32)>,
}

impl EdgeGrid {
    fn new(rings: &[Vec<Point>], bbox: BoundingBox) -> Self {
        let count: usize = rings.iter().map(Vec::len).sum();
        if count == 0 || bbox.is_empty() {
            return Self::default();
        }
        let size = bbox.size();
        // About one edge per cell along a ring: sqrt(n) cells a side.
        let cell = (size.x.max(size.y) / (count as f64).sqrt().max(1.0)).max(0.25);
        let nx = (size.x / cell).floor() as usize + 1;
        let ny = (size.y / cell).floor() as usize + 1;
        let mut grid = Self { origin: bbox.min, cell, nx, ny, starts: Vec::new(), edges: Vec::new() };
        let cells_of_edges = |f: &mut dyn FnMut(usize, u32, u32)| {
            for (r, ring) in rings.iter().enumerate() {
                for e in 0..ring.len() {
                    let (a, b) = (ring[e], ring[(e + 1) % ring.len()]);
                    let (lo, hi) = (grid.cell_of(a.min(b)), grid.cell_of(a.max(b)));
                    for cy in lo.1..=hi.1 {
                        for cx in lo.0..=hi.0 {
                            f(cy * nx + cx, r as u32, e as u32);
                        }
                    }
                }
            }
        };
        let mut starts = vec![0u32; nx * ny + 1];
        cells_of_edges(&mut |c, _, _| starts[c + 1] += 1);
        for c in 0..nx * ny {
            starts[c + 1] += starts[c];
        }
        let mut fill = starts.clone();
        let mut edges = vec![(0, 0); starts[nx * ny] as usize];
        cells_of_edges(&mut |c, r, e| {
            edges[fill[c] as usize] = (r, e);
            fill[c] += 1;
        });
        grid.starts = starts;
        grid.edges = edges;
        grid
    }

    fn cell_of(&self, p: Point) -> (usize, usize) {
        let c = (p - self.origin) / self.cell;
        (
            (c.x.floor().max(0.0) as usize).min(self.nx.saturating_sub(1)),
            (c.y.floor().max(0.0) as usize).min(self.ny.saturating_sub(1)),
        )
    }

    /// Calls `f(ring, edge, t)` for every edge the open segment `a`–`b`
    /// properly crosses, at parameter `t` along it, until `f` says stop. The
    /// cells are walked along the segment (a little widened, so an edge in a
    /// cell the segment only grazes is not missed).
    fn visit(&self, a: Point, b: Point, rings: &[Vec<Point>], mut f: impl FnMut(usize, usize, f64) -> bool) {
        if self.edges.is_empty() {
            return;
        }
        let length = a.distance(b);
        let steps = (length / (0.5 * self.cell)).ceil().max(1.0) as usize;
        let mut last_cell = usize::MAX;
        let mut seen: Vec<usize> = Vec::new();
        for k in 0..=steps {
            let p = a + (b - a) * (k as f64 / steps as f64);
            let (cx, cy) = self.cell_of(p);
            for dy in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
                for dx in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                    let c = dy * self.nx + dx;
                    if c == last_cell || seen.contains(&c) {
                        continue;
                    }
                    seen.push(c);
                    for &(r, e) in &self.edges[self.starts[c] as usize..self.starts[c + 1] as usize] {
                        let ring = &rings[r as usize];
                        let (c0, d0) = (ring[e as usize], ring[(e as usize + 1) % ring.len()]);
                        if let Some(t) = proper_crossing(a, b, c0, d0) {
                            if !f(r as usize, e as usize, t) {
                                return;
                            }
                        }
                    }
                }
            }
            last_cell = cy * self.nx + cx;
            // Only the neighbourhood of the last few cells can repeat.
            if seen.len() > 32 {
                seen.drain(..seen.len() - 18);
            }
        }
    }
}

/// Where segment `a`–`b` crosses ring edge `c`–`d`, as the parameter along
/// `a`–`b`: strictly between `a` and `b`, and half-open on the edge (a ring
/// vertex exactly on the line counts for one of its two edges when the ring
/// passes through the line there, for none or both when it only touches), so
/// that crossings still pair up when the line runs through a vertex.
pub(crate) fn proper_crossing(a: Point, b: Point, c: Point, d: Point) -> Option<f64> {
    let o = |p: Point, q: Point, r: Point| (q - p).perp_dot(r - p);
    let (d1, d2, d3, d4) = (o(c, d, a), o(c, d, b), o(a, b, c), o(a, b, d));
    if d1 * d2 < 0.0 && (d3 > 0.0) != (d4 > 0.0) { Some(d1 / (d1 - d2)) } else { None }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_geom::Polygon;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Region {
        Region::from_polygon(
            &Polygon::new(vec![Point::new(x0, y0), Point::new(x1, y0), Point::new(x1, y1), Point::new(x0, y1)])
                .unwrap(),
        )
    }

    fn inside_all_along(region: &Region, from: Point, legs: &[Leg]) -> bool {
        let mut at = from;
        legs.iter().all(|&(p, _)| {
            let ok = region.contains_segment(at, p);
            at = p;
            ok
        })
    }

    #[test]
    fn a_travel_across_a_hole_goes_round_it_inside_the_part() {
        let plate = rect(0.0, 0.0, 30.0, 20.0).difference(&rect(10.0, 5.0, 20.0, 15.0));
        let boundary = Boundary::new(&plate, 0.1);
        let (from, to) = (Point::new(5.0, 10.0), Point::new(25.0, 10.0));
        assert!(boundary.crosses(from, to));
        let legs = legs_within(&boundary, from, to, 2.0).expect("a route");
        assert!(legs.iter().all(|&(_, retract)| !retract));
        assert!(inside_all_along(&plate, from, &legs), "{legs:?}");
        assert_eq!(legs.last().unwrap().0, to);
        // Round the hole's nearer side, pulled tight to its corners: 2 × √(5² + 5.1²) + 10.
        let length: f64 = std::iter::once(from)
            .chain(legs.iter().map(|l| l.0))
            .collect::<Vec<_>>()
            .windows(2)
            .map(|w| w[0].distance(w[1]))
            .sum();
        assert!(length < 2.0 * (5.0f64.hypot(5.2)) + 10.5, "{length}");
    }

    #[test]
    fn a_detour_beyond_the_ratio_retracts_instead() {
        // A long thin slot: going round it is far longer than across.
        let plate = rect(0.0, 0.0, 60.0, 10.0).difference(&rect(5.0, 4.0, 55.0, 6.0));
        let boundary = Boundary::new(&plate, 0.1);
        let (from, to) = (Point::new(30.0, 2.0), Point::new(30.0, 8.0));
        assert_eq!(legs_within(&boundary, from, to, 2.0), None);
        // With no limit the same travel goes round the slot.
        let legs = legs_within(&boundary, from, to, f64::INFINITY).expect("a route");
        assert!(legs.len() > 1 && inside_all_along(&plate, from, &legs), "{legs:?}");
    }

    #[test]
    fn a_concave_outline_is_followed_round_its_notch() {
        // A U shape: travel from one arm to the other must go down and round.
        let u = rect(0.0, 0.0, 30.0, 30.0).difference(&rect(10.0, 10.0, 20.0, 31.0));
        let boundary = Boundary::new(&u, 0.1);
        let (from, to) = (Point::new(5.0, 25.0), Point::new(25.0, 25.0));
        let legs = legs_within(&boundary, from, to, 3.0).expect("a route");
        assert!(legs.iter().all(|&(_, retract)| !retract), "{legs:?}");
        assert!(inside_all_along(&u, from, &legs), "{legs:?}");
    }

    #[test]
    fn a_line_through_hole_corners_still_goes_round() {
        // The diagonal of the plate runs exactly through two corners of the hole.
        let plate = rect(0.0, 0.0, 30.0, 30.0).difference(&rect(10.0, 10.0, 20.0, 20.0));
        let boundary = Boundary::new(&plate, 0.0);
        let (from, to) = (Point::new(5.0, 5.0), Point::new(25.0, 25.0));
        let legs = legs_within(&boundary, from, to, 2.0).expect("a route");
        assert!(legs.len() > 1 && inside_all_along(&plate, from, &legs), "{legs:?}");
    }

    #[test]
    fn a_straight_travel_inside_stays_one_leg() {
        let plate = rect(0.0, 0.0, 30.0, 20.0);
        let boundary = Boundary::new(&plate, 0.1);
        let to = Point::new(25.0, 15.0);
        assert_eq!(legs_within(&boundary, Point::new(1.0, 1.0), to, 2.0), Some(vec![(to, false)]));
    }
}
