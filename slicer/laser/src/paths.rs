//! Cut paths: kerf-compensated, in an order that cuts inner before outer with
//! short travel, and the bridge widths measured on them.
use dualtile_geom::{Join, Point, Polygon, Region, point_segment_distance};
use serde::Serialize;

use crate::design::{BRIDGE_ARC_ERROR_MM, Bridge};

/// Interior cuts are clipped this far inside the outline cut, then their ends
/// are put onto it, so that no interior cut retraces the outline.
pub const OUTLINE_CLEARANCE_MM: f64 = 0.01;

/// What the laser does along a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Operation {
    Engrave,
    Score,
    Cut,
}

impl Operation {
    pub const ALL: [Operation; 3] = [Operation::Engrave, Operation::Score, Operation::Cut];

    pub fn name(self) -> &'static str {
        match self {
            Self::Engrave => "engrave",
            Self::Score => "score",
            Self::Cut => "cut",
        }
    }
}

/// One path of the beam centre.
#[derive(Debug, Clone, PartialEq)]
pub struct CutPath {
    pub operation: Operation,
    pub points: Vec<Point>,
    pub closed: bool,
}

impl CutPath {
    pub fn length(&self) -> f64 {
        let open: f64 = self.points.windows(2).map(|w| w[0].distance(w[1])).sum();
        match (self.closed, self.points.first(), self.points.last()) {
            (true, Some(a), Some(b)) => open + a.distance(*b),
            _ => open,
        }
    }

    pub fn start(&self) -> Point {
        self.points[0]
    }

    /// Where the beam is when the path is done.
    pub fn end(&self) -> Point {
        if self.closed { self.points[0] } else { *self.points.last().expect("paths are not empty") }
    }

    fn as_polygon(&self) -> Polygon {
        Polygon::from_points_unchecked(self.points.clone())
    }
}

fn outline(w: f64, h: f64, grow: f64) -> Vec<Point> {
    vec![
        Point::new(-grow, -grow),
        Point::new(w + grow, -grow),
        Point::new(w + grow, h + grow),
        Point::new(-grow, h + grow),
    ]
}

/// The beam paths that cut `solid` (nominal) out of a `w`×`h` sheet with a
/// kerf of `kerf`: half a kerf outside the solid piece and outside the sheet.
pub fn cut_paths(solid: &Region, [w, h]: [f64; 2], kerf: f64) -> Vec<CutPath> {
    let half = kerf / 2.0;
    let beam =
        if half > 0.0 { solid.offset(half, Join::Round { max_error_mm: BRIDGE_ARC_ERROR_MM }) } else { solid.clone() };
    let inside_outline = half - OUTLINE_CLEARANCE_MM;
    let clip = Region::from_polygon(&Polygon::from_points_unchecked(outline(w, h, inside_outline)));
    let strictly_inside = |p: Point| p.x > 0.0 && p.x < w && p.y > 0.0 && p.y < h;
    let mut paths = Vec::new();
    for ring in beam.rings() {
        let pts = ring.points();
        let all_inside = pts.iter().all(|p| {
            p.x > -inside_outline && p.x < w + inside_outline && p.y > -inside_outline && p.y < h + inside_outline
        });
        if all_inside {
            paths.push(CutPath { operation: Operation::Cut, points: pts.to_vec(), closed: true });
            continue;
        }
        // Start the walk at a point outside the clip so no piece wraps around the ring's seam.
        let seam = pts.iter().position(|p| !clip.contains(*p)).unwrap_or(0);
        let mut walk: Vec<Point> = pts[seam..].iter().chain(&pts[..seam]).copied().collect();
        walk.push(walk[0]);
        for mut piece in clip.clip_polyline(&walk) {
            if !piece.iter().any(|p| strictly_inside(*p)) {
                continue; // a corner round of the offset outside the sheet
            }
            for end in [0, piece.len() - 1] {
                piece[end] = onto_outline(piece[end], w, h, half);
            }
            paths.push(CutPath { operation: Operation::Cut, points: piece, closed: false });
        }
    }
    paths.push(CutPath { operation: Operation::Cut, points: outline(w, h, half), closed: true });
    paths
}

/// A point just inside the outline cut, moved onto it (the nearest side).
fn onto_outline(p: Point, w: f64, h: f64, half: f64) -> Point {
    let sides = [(p.x + half).abs(), (w + half - p.x).abs(), (p.y + half).abs(), (h + half - p.y).abs()];
    let nearest = (0..4).min_by(|&a, &b| sides[a].total_cmp(&sides[b])).expect("four sides");
    if sides[nearest] > 2.0 * OUTLINE_CLEARANCE_MM + 1e-6 {
        return p; // not an end on the outline
    }
    match nearest {
        0 => Point::new(-half, p.y),
        1 => Point::new(w + half, p.y),
        2 => Point::new(p.x, -half),
        _ => Point::new(p.x, h + half),
    }
}

/// Orders paths: scoring and engraving before cutting (a cut part may shift),
/// a path inside a closed path before it (parts stay held by the sheet until
/// their outer cut), and otherwise the nearest next start, with closed paths
/// entered at their nearest vertex and open ones from their nearer end.
pub fn order(paths: Vec<CutPath>) -> Vec<CutPath> {
    let n = paths.len();
    let polygons: Vec<Option<Polygon>> = paths.iter().map(|p| p.closed.then(|| p.as_polygon())).collect();
    // inside[i] = the closed paths that contain path i.
    let inside: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| {
                    j != i
                        && polygons[j].as_ref().is_some_and(|poly| {
                            poly.contains(paths[i].points[0]) && paths[i].points.iter().all(|p| poly.contains(*p))
                        })
                })
                .collect()
        })
        .collect();
    let mut done = vec![false; n];
    let mut at = Point::ZERO;
    let mut out = Vec::with_capacity(n);
    let mut paths: Vec<Option<CutPath>> = paths.into_iter().map(Some).collect();
    for _ in 0..n {
        // Ready: nothing uncut lies inside it. Lowest operation first.
        let ready = |k: usize| !done[k] && (0..n).all(|i| done[i] || i == k || !inside[i].contains(&k));
        let op = (0..n).filter(|&k| ready(k)).filter_map(|k| paths[k].as_ref().map(|p| p.operation)).min();
        let mut best: Option<(usize, f64)> = None;
        for k in (0..n).filter(|&k| ready(k)) {
            let path = paths[k].as_ref().expect("not yet taken");
            if Some(path.operation) != op {
                continue;
            }
            let d = if path.closed {
                path.points.iter().map(|p| p.distance(at)).fold(f64::INFINITY, f64::min)
            } else {
                path.start().distance(at).min(path.end().distance(at))
            };
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((k, d));
            }
        }
        let (k, _) = best.expect("a containment order always has a ready path");
        let mut path = paths[k].take().expect("not yet taken");
        done[k] = true;
        if path.closed {
            let start = (0..path.points.len())
                .min_by(|&a, &b| path.points[a].distance(at).total_cmp(&path.points[b].distance(at)))
                .expect("paths are not empty");
            path.points.rotate_left(start);
        } else if path.end().distance(at) < path.start().distance(at) {
            path.points.reverse();
        }
        at = path.end();
        out.push(path);
    }
    out
}

/// Head moves between paths, from the origin and back to it.
pub fn travel_length(paths: &[CutPath]) -> f64 {
    let mut at = Point::ZERO;
    let mut total = 0.0;
    for p in paths {
        total += at.distance(p.start());
        at = p.end();
    }
    total + at.distance(Point::ZERO)
}

/// Each bridge's width through its vertex: twice the clearance from the vertex
/// to the nearest kerf edge (beam centre distance minus half a kerf).
pub fn measure_bridges(bridges: &[Bridge], paths: &[CutPath], kerf: f64) -> Vec<Bridge> {
    let segments: Vec<(Point, Point)> = paths
        .iter()
        .flat_map(|p| {
            let n = p.points.len();
            let count = if p.closed { n } else { n - 1 };
            (0..count).map(move |i| (p.points[i], p.points[(i + 1) % n]))
        })
        .collect();
    bridges
        .iter()
        .map(|b| {
            let at = Point::new(b.at[0], b.at[1]);
            let clearance =
                segments.iter().map(|&(s, e)| point_segment_distance(at, s, e)).fold(f64::INFINITY, f64::min);
            Bridge { width_mm: 2.0 * (clearance - kerf / 2.0), ..*b }
        })
        .collect()
}
