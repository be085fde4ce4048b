//! Shared helpers: procedural shapes and the independent tiling checks.
#![allow(dead_code)]
use dualtile_geom::tolerance::GRID_MM;
use dualtile_geom::{Point, Polygon, Region, point_segment_distance};

/// Points this close are the same point (far above f64 noise, far below the grid).
const TOUCH_MM: f64 = 1e-6;

use dualtile_tiling::{Shape, ShapeOptions, TileKind, Tiling};

/// A star-shaped blob r(t) = R·(1 + Σ aᵢ·sin(kᵢt + pᵢ)): always simple,
/// and with concavities when the harmonics are strong enough.
pub fn try_blob(name: &str, harmonics: &[(f64, f64, f64)], radius: f64) -> Result<Shape, dualtile_tiling::ShapeError> {
    let pts = (0..360)
        .map(|i| {
            let t = f64::from(i) * std::f64::consts::TAU / 360.0;
            let r = radius * (1.0 + harmonics.iter().map(|(a, k, p)| a * (k * t + p).sin()).sum::<f64>());
            Point::new(r * t.cos(), r * t.sin())
        })
        .collect();
    Shape::from_points(name, pts, &ShapeOptions::default())
}

pub fn blob(name: &str, harmonics: &[(f64, f64, f64)], radius: f64) -> Shape {
    try_blob(name, harmonics, radius).expect("procedural blob is valid")
}

/// A plus-shaped outline: a centre box with four arms of the given lengths,
/// turned by `angle`. Its arm corners are the sharp convex tips tiling
/// vertices need.
pub fn cross(name: &str, box_half: (f64, f64), arms: [f64; 4], angle: f64) -> Shape {
    let (w, h) = box_half;
    let [r, t, l, b] = arms;
    let pts = [
        (-w, -h - b),
        (w, -h - b),
        (w, -h),
        (w + r, -h),
        (w + r, h),
        (w, h),
        (w, h + t),
        (-w, h + t),
        (-w, h),
        (-w - l, h),
        (-w - l, -h),
        (-w, -h),
    ];
    let rot = dualtile_geom::DAffine2::from_angle(angle);
    let pts = pts.iter().map(|&(x, y)| rot.transform_point2(Point::new(x, y))).collect();
    Shape::from_points(name, pts, &ShapeOptions::default()).expect("a cross is valid")
}

pub fn polygons(tiling: &Tiling, range: std::ops::RangeInclusive<i32>) -> Vec<(TileKind, Polygon)> {
    tiling.patch(range)
}

/// Checks the four tiling invariants with geom booleans, independently of how
/// the tiling was made; returns a description of the first violation.
pub fn check_tiling(tiling: &Tiling) -> Result<(), String> {
    let period: Vec<(TileKind, Polygon)> = tiling.patch(0..=0);
    for (kind, p) in &period {
        if !p.is_simple() {
            return Err(format!("{kind:?} tile is not simple"));
        }
        if !p.is_ccw() {
            return Err(format!("{kind:?} tile is not counter-clockwise"));
        }
    }
    // No overlap and no gap over a 5×5 patch: the union's area equals the sum
    // of the tiles' areas, and the central lattice cell is covered entirely.
    let patch = tiling.patch(-2..=2);
    let polys: Vec<Polygon> = patch.iter().map(|(_, p)| p.clone()).collect();
    let union = Region::union_of(&polys);
    let sum: f64 = polys.iter().map(Polygon::area).sum();
    // Booleans snap to the 0.1 µm grid: each edge may move by half a step.
    let snap = GRID_MM * polys.iter().map(Polygon::perimeter).sum::<f64>();
    if (sum - union.area()).abs() > snap {
        return Err(format!("tiles overlap: sum of areas {sum} vs union {} (tolerance {snap})", union.area()));
    }
    let [a, b] = tiling.lattice.map(|[x, y]| Point::new(x, y));
    let centre = period.iter().map(|(_, p)| p.centroid()).sum::<Point>() / period.len() as f64;
    let o = centre - (a + b) * 0.5;
    let cell = Polygon::new(vec![o, o + a, o + a + b, o + b]).map_err(|e| e.to_string())?.to_ccw();
    let cell_area = cell.area();
    let covered = Region::from_polygon(&cell).intersection(&union).area();
    if (cell_area - covered).abs() > snap {
        return Err(format!("gap: cell {cell_area} covered only {covered}"));
    }
    if ((sum / 25.0) - cell_area).abs() > 1e-6 * cell_area {
        return Err(format!("one period's tiles ({}) do not fill one cell ({cell_area})", sum / 25.0));
    }
    // Hollow tiles touch only solid tiles: every edge of a central hollow
    // lies on the boundary of some solid.
    let near = tiling.patch(-1..=1);
    let solid_edges: Vec<(Point, Point)> =
        near.iter().filter(|(k, _)| *k == TileKind::Solid).flat_map(|(_, p)| p.edges().collect::<Vec<_>>()).collect();
    for (_, hollow) in period.iter().filter(|(k, _)| *k == TileKind::Hollow) {
        for (a, b) in hollow.edges() {
            let mid = (a + b) * 0.5;
            let d = solid_edges.iter().map(|&(p, q)| point_segment_distance(mid, p, q)).fold(f64::INFINITY, f64::min);
            if d > TOUCH_MM {
                return Err(format!("a hollow edge at {mid} borders no solid tile ({d} mm away)"));
            }
        }
    }
    // Solid tiles form one connected set: they meet at shared tiling vertices.
    let n = near.len();
    let mut adjacent = vec![Vec::new(); n];
    for i in 0..n {
        for j in i + 1..n {
            if near[i].0 != TileKind::Solid || near[j].0 != TileKind::Solid {
                continue;
            }
            if !near[i].1.bbox().expanded(TOUCH_MM).overlaps(&near[j].1.bbox()) {
                continue;
            }
            let touch = near[i].1.points().iter().any(|p| near[j].1.points().iter().any(|q| p.distance(*q) < TOUCH_MM));
            if touch {
                adjacent[i].push(j);
                adjacent[j].push(i);
            }
        }
    }
    let solids: Vec<usize> = (0..n).filter(|&i| near[i].0 == TileKind::Solid).collect();
    let mut seen = vec![false; n];
    let mut stack = vec![solids[0]];
    seen[solids[0]] = true;
    while let Some(i) = stack.pop() {
        for &j in &adjacent[i] {
            if !seen[j] && near[j].0 == TileKind::Solid {
                seen[j] = true;
                stack.push(j);
            }
        }
    }
    if let Some(&lost) = solids.iter().find(|&&i| !seen[i]) {
        return Err(format!("solid tile {lost} is not connected to the others"));
    }
    Ok(())
}
